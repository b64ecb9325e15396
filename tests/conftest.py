"""Shared fixtures: one torch thread per test, simulated cells closed after each test, and the
``slow`` mark derived from the fixtures a test uses.

The quick loop, ``make quick`` (``pytest -m "not slow"``), leaves out every test that uses, directly
or through another fixture, one of :data:`SLOW_FIXTURES`: the fixtures that build a simulated cell,
run one, or start processes (an emulator, Ray, the command line in a child process).  A new test
that needs one of those gets it from such a fixture and is slow by that alone; a new fixture that
builds one belongs in the set.  ``make test`` runs every test.
"""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")

#: Fixtures (by name, wherever they are defined) whose tests are ``slow``.
SLOW_FIXTURES = frozenset({
    "make_cell",  # simulated cells (robots.pybullet.build_sim_cell), here
    "cells",  # the same, in tests/behaviours
    "emulate_ur_until_asked",  # pickcell emulate-ur in a thread, here
    "emulator", "arm_on", "emu",  # UR controller emulators (child processes), tests/robots/ur
    "local_ray",  # a Ray cluster, tests/cell/test_ray.py
    "tiny_run",  # training scenes' labels from the simulator, tests/cell/test_train_affordance.py
    "plain_check_s",  # pickcell check in child processes, tests/cell/test_check_models.py
    "report_dir",  # a whole run with its report, tests/cell/test_pictures.py
    "sim_frames",  # the simulated camera, tests/robots/test_realsense.py
})


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark ``slow`` every test that uses one of :data:`SLOW_FIXTURES`."""
    for item in items:
        if SLOW_FIXTURES.intersection(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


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


@pytest.fixture
def emulate_ur_until_asked(capsys):
    """Run ``pickcell emulate-ur`` with these arguments in a thread, ask its dashboard for the robot
    mode (it must answer RUNNING), stop it, and return what it printed (its exit status must be 0)."""
    import re
    import socket
    import threading
    import time

    from cell.cli import build_parser
    from cell.commands.emulate import emulate_command  # what the CLI runs

    def serve(argv: list[str], start_limit: float = 5.0) -> str:
        args = build_parser().parse_args(["emulate-ur", *argv])
        stop = threading.Event()
        result: list[int] = []
        t = threading.Thread(target=lambda: result.append(emulate_command(args, stop)))
        t.start()
        try:
            deadline, out = time.monotonic() + start_limit, ""
            while "dashboard" not in out and time.monotonic() < deadline and t.is_alive():
                time.sleep(0.05)
                out += capsys.readouterr().out
            port = int(re.search(r"dashboard (\d+)", out).group(1))
            with socket.create_connection(("127.0.0.1", port), timeout=2.0) as s:
                s.sendall(b"robotmode\n")
                f = s.makefile("rb")
                assert f.readline().startswith(b"Connected: Universal Robots Dashboard Server")
                assert f.readline().strip() == b"Robotmode: RUNNING"
        finally:
            stop.set()
            t.join(5.0)
        assert result == [0]
        return out

    return serve
