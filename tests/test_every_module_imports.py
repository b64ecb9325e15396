"""Every module of the packages imports on its own: the quick loop (``make quick``) touches each one
even where its own tests are slow, and a module that only a slow path loads cannot rot unnoticed."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("robots", "skills", "behaviours", "cell", "benchmarks")
#: Optional extras (pyproject.toml): a module needing one that is not installed is skipped, not failed.
OPTIONAL = {"ray": "cluster", "rtde_control": "ur", "rtde_receive": "ur", "rtde_io": "ur", "pyrealsense2": "camera"}


def module_names() -> list[str]:
    """Every module of :data:`PACKAGES`, found on disk (nothing is imported to list them)."""
    names = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def test_the_list_holds_every_layer_and_the_modules_split_by_job():
    names = set(module_names())
    assert {"skills.perception.peaks", "skills.policy.reward", "robots.ur.emulator.safety",
            "robots.ur.emulator.wire", "benchmarks.perception"} <= names
    assert all(any(n == p or n.startswith(p + ".") for p in PACKAGES) for n in names)


@pytest.mark.parametrize("name", module_names())
def test_the_module_imports(name):
    try:
        assert importlib.import_module(name).__name__ == name
    except ModuleNotFoundError as missing:
        extra = OPTIONAL.get((missing.name or "").partition(".")[0])
        if extra is None:
            raise
        pytest.skip(f"{name} needs {missing.name} (the '{extra}' extra)")
