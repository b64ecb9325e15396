# pickcell — set-up and the main jobs.  `make demo` runs the default scenario, `make test` the checks
# (ruff, the import layers, the documentation's build, pytest), `make quick` the quick loop (every test
# that builds no simulator and starts no process), `make docs` the documentation site into site/.
PYTHON ?= python3
VENV   := .venv
# pytest's worker processes for `make test` (pytest-xdist): tests build their own simulators, ports
# and 127.0.0.x addresses, so they run side by side; 2 suits a 2-core machine, `make test WORKERS=1`
# runs them in one process.
WORKERS ?= 2
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test quick docs lint bench graphviz libusb clean

$(BIN)/python:
	@echo "== creating the virtual environment $(VENV) ($(PYTHON) -m venv) and upgrading pip"
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip

# Reinstall only when the dependency set changes.  pip shows what it collects and installs.
$(STAMP): $(BIN)/python pyproject.toml constraints.txt | libusb
	@echo "== installing pickcell (editable) and its dependencies, pinned by constraints.txt: torch (CPU),"
	@echo "   pybullet, pinocchio, py_trees, OpenCV, ur-rtde, pyrealsense2, ray, asyncua and the test tools"
	@echo "   (about 2.7 GB installed): about 3-5 minutes with pip's cache warm, longer when it downloads"
	$(BIN)/python -m pip install -c constraints.txt -e ".[dev,ur,camera,cluster,docs,line]"
	touch $(STAMP)
	@echo "== installed: $(BIN)/pickcell, $(BIN)/python -m pytest"

# `dot` renders trees to PNG (pickcell tree --format png, the run report).
graphviz:
	@command -v dot >/dev/null 2>&1 || { \
	  echo "graphviz (dot) not found: installing it with apt-get"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz >/dev/null) \
	  || echo "warning: could not install graphviz; tree PNGs will be skipped"; }

# `import pyrealsense2` (the camera extra) needs the system library libusb-1.0.
libusb:
	@{ ldconfig -p || /sbin/ldconfig -p; } 2>/dev/null | grep -q 'libusb-1\.0\.so' || { \
	  echo "libusb-1.0 not found: installing libusb-1.0-0 with apt-get"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0 >/dev/null) \
	  || echo "warning: could not install libusb-1.0-0; the RealSense camera tests will be skipped"; }

demo: $(STAMP) graphviz
	$(BIN)/pickcell run scenarios/demo.yaml --report reports/demo

test: $(STAMP) graphviz
	$(BIN)/ruff check .
	$(BIN)/lint-imports
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict --quiet --site-dir site
	$(BIN)/python -m pytest --numprocesses $(WORKERS)

# The documentation site (mkdocs.yml, docs/): a warning fails the build.  Open site/index.html.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict --site-dir site

# The quick loop while editing: lint, the import layers, and the tests not marked slow.  A test is slow
# when it uses a fixture that builds a simulated cell, runs one or starts processes (tests/conftest.py,
# SLOW_FIXTURES); every module is still imported (tests/test_every_module_imports.py).  Under a minute
# and a half on two idle cores; `make test` runs everything, as CI does.
quick: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -m "not slow"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports

bench: $(STAMP)
	for b in benchmarks/[!_]*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) reports site .pytest_cache .ruff_cache
