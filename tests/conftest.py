"""Shared fixtures: a fresh simulated cell per test, closed afterwards."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture
def make_cell():
    """Factory for simulated cells (``make_cell(objects=[...], **kwargs)``), all closed at teardown."""
    from robots.pybullet import build_sim_cell

    cells = []

    def factory(*args, **kwargs):
        cell = build_sim_cell(*args, **kwargs)
        cells.append(cell)
        return cell

    yield factory
    for cell in cells:
        cell.close()
