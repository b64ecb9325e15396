# pickcell — set-up and the two main jobs.  `make demo` runs the default scenario, `make test` the suite.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint bench graphviz libusb clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

# Reinstall only when the dependency set changes.
$(STAMP): $(BIN)/python pyproject.toml constraints.txt | libusb
	$(BIN)/python -m pip install -q -c constraints.txt -e ".[dev,ur,camera,cluster,line]"
	touch $(STAMP)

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
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check .

bench: $(STAMP)
	for b in benchmarks/*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) reports .pytest_cache .ruff_cache
