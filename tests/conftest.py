"""Shared fixtures: one torch thread per test, and simulated cells closed after each test."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture(autouse=True)
def one_torch_thread():
    """Every test on one torch thread: the machines are shared, and results do not depend on it."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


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
