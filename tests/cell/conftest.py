"""Fixtures of the cell tests: a scene of two boxes apart (the one ``benchmarks/scaling.py`` evaluates), as a
scenario file."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmarks.scaling import TWO_BOXES  # the scene the evaluation timings run on


@pytest.fixture
def two_boxes(tmp_path: Path) -> Path:
    """``TWO_BOXES`` written to ``two_boxes.yaml`` in the test's folder."""
    path = tmp_path / "two_boxes.yaml"
    path.write_text(TWO_BOXES)
    return path
