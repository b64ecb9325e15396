"""Fixtures of the cell tests: a scene of two boxes apart, as a scenario file."""

from __future__ import annotations

from pathlib import Path

import pytest

TWO_BOXES = """
name: two_boxes
tree: active_pick_and_sort
objects:
  - {name: a, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.42, -0.08]}
  - {name: b, shape: box, class: blue, size: [0.05, 0.05, 0.04], position: [0.58, 0.08], yaw_deg: 20}
sort: {red: left, blue: right}
"""


@pytest.fixture
def two_boxes(tmp_path: Path) -> Path:
    """``TWO_BOXES`` written to ``two_boxes.yaml`` in the test's folder."""
    path = tmp_path / "two_boxes.yaml"
    path.write_text(TWO_BOXES)
    return path
