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
from collections.abc import Callable
from typing import Any

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")

#: Fixtures (by name, wherever they are defined) whose tests are ``slow``.
SLOW_FIXTURES = frozenset({
    "make_cell",  # simulated cells (robots.pybullet.build_sim_cell), here
    "new_cell",  # cells (cell.cell.Cell) on the simulated backend, here
    "make_env",  # push environments (cell.envs.PushToPickEnv), each a simulated cell, here
    "settle",  # scenes built and settled in the simulator (cell.scenes.settle), here
    "child_process",  # a child process (the command line as a user runs it), here
    "run_command",  # pickcell's commands that run, evaluate or train cells, in this process, here
    "run_scenario",  # a whole run of a scenario with its report (cell.commands.run), here
    "push_trainer",  # the push DQN's trainer: its environments or collector processes, here
    "run_benchmark",  # a benchmark's measurement, here
    "simulation",  # code under test that builds simulated cells itself (and must close them), here
    "emulate_ur_until_asked",  # pickcell emulate-ur in a thread, here
    "emulator", "arm_on", "emu",  # UR controller emulators (child processes), tests/robots/ur
    "local_ray",  # a Ray cluster, tests/cell/test_ray.py
    "tiny_run",  # training scenes' labels from the simulator, tests/cell/test_train_affordance.py
    "plain_check_s",  # pickcell check in child processes, tests/cell/test_check_models.py
    "report_dir",  # a whole run with its report, tests/cell/test_pictures.py
    "sim_frames",  # the simulated camera, tests/robots/test_realsense.py
    "counted_vhacd",  # V-HACD decompositions from a fresh cache, tests/robots/test_model_bodies.py
    "every_identity_mesh",  # every object identity's mesh generated, tests/robots/test_object_library.py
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


class Closing:
    """A factory that keeps what it builds and closes it all at the end (a fixture's teardown).

    ``Closing(build, **alternates)(...)`` is ``build(...)``; ``Closing(...).NAME(...)`` is
    ``alternates[NAME](...)``; :meth:`close_all` calls ``close()`` on each in turn."""

    def __init__(self, build: Callable[..., Any], **alternates: Callable[..., Any]) -> None:
        self._build, self._made = build, []
        for name, alternate in alternates.items():
            setattr(self, name, lambda *args, _build=alternate, **kwargs: self._keep(_build(*args, **kwargs)))

    def _keep(self, made: Any) -> Any:
        self._made.append(made)
        return made

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self._keep(self._build(*args, **kwargs))

    def close_all(self) -> None:
        for made in self._made:
            made.close()


@pytest.fixture
def make_cell():
    """Factory for simulated cells (``make_cell(objects=[...], **kwargs)``, ``robots.pybullet.build_sim_cell``),
    all closed at teardown."""
    from robots.pybullet import build_sim_cell

    factory = Closing(build_sim_cell)
    yield factory
    factory.close_all()


@pytest.fixture
def new_cell():
    """Factory for cells: ``new_cell(scenario, seed, **kwargs)`` is ``cell.cell.Cell(...)`` and
    ``new_cell.from_scenario(path, seed, **options)`` is ``Cell.from_scenario(...)``; every cell it
    built is closed at teardown (closing twice is harmless, so ``with new_cell(...) as cell:`` too)."""
    from cell.cell import Cell

    factory = Closing(Cell, from_scenario=Cell.from_scenario)
    yield factory
    factory.close_all()


@pytest.fixture
def make_env():
    """Factory for push environments: ``make_env(scenes, **kwargs)`` is
    ``cell.envs.PushToPickEnv(...)``, ``make_env.registered(**kwargs)`` the registered one
    (``gymnasium.make``, its wrappers around it); every one closed at teardown."""
    import gymnasium

    from cell.envs import PUSH_TO_PICK_ID, PushToPickEnv

    factory = Closing(PushToPickEnv, registered=lambda **kwargs: gymnasium.make(PUSH_TO_PICK_ID, **kwargs))
    yield factory
    factory.close_all()


@pytest.fixture
def settle():
    """``settle(specs, layout=None, seed=0)``: the scene built in the simulator and let settle, as
    :func:`cell.scenes.settle.settle_check` does (its problems: ``.problems()``)."""
    from cell.scenes.settle import settle_check

    return settle_check


def ctrl_c_as_a_terminal_sends_it() -> None:
    """In a child before it starts: SIGINT back to its default, so that the child's Python turns it
    into KeyboardInterrupt as under a terminal.  A suite started in the background of a shell script
    (``make test &``) inherits SIGINT ignored, and a child then never sees the Ctrl-C a test sends."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def child_process():
    """``child_process(program, *args, timeout=120, **kwargs)``: ``program ARGS`` in a child process,
    its output captured as text (a :class:`subprocess.CompletedProcess`); ``child_process.python(*args,
    ...)`` runs this interpreter (``python ARGS``), as a user runs pickcell; ``child_process.popen(*args,
    **kwargs)`` starts ``python ARGS`` without waiting (a :class:`subprocess.Popen`, killed at teardown
    if it still runs; SIGINT reaches it as from a terminal: :func:`ctrl_c_as_a_terminal_sends_it`)."""
    import subprocess
    import sys

    started: list[subprocess.Popen] = []

    def run(program, *args, timeout: float = 120.0, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run([str(program), *(str(arg) for arg in args)], capture_output=True, text=True,
                              timeout=timeout, **kwargs)

    def popen(*args, **kwargs) -> subprocess.Popen:
        kwargs.setdefault("preexec_fn", ctrl_c_as_a_terminal_sends_it)
        started.append(subprocess.Popen([sys.executable, *(str(arg) for arg in args)], **kwargs))
        return started[-1]

    run.python = lambda *args, **kwargs: run(sys.executable, *args, **kwargs)
    run.popen = popen
    yield run
    for process in started:
        if process.poll() is None:
            process.kill()
            process.wait()


@pytest.fixture
def run_command():
    """``run_command(*argv)``: ``pickcell ARGV`` in this process (``cell.cli.main``), its exit status;
    for the commands that run, evaluate or train cells (a command that only reads files needs none)."""
    from cell.cli import main

    return lambda *argv: main([str(arg) for arg in argv])


@pytest.fixture
def run_scenario():
    """:func:`cell.commands.run.run_scenario`: a whole run of a scenario, its report written."""
    from cell.commands.run import run_scenario

    return run_scenario


@pytest.fixture
def push_trainer():
    """Factory for push trainers: ``push_trainer(config, out, collection=None, **kwargs)`` is
    ``cell.training.push_trainer.PushTrainer(...)`` (``push_trainer.resume(out, ...)`` its resume);
    every one closed at teardown (its environments, its collector processes)."""
    from cell.training.push_trainer import PushTrainer

    factory = Closing(PushTrainer, resume=PushTrainer.resume)
    yield factory
    factory.close_all()


@pytest.fixture
def run_benchmark(capsys):
    """``run_benchmark(module, argv)``: a benchmark's ``main(argv)`` (``benchmarks.NAME``) in this
    process; the one JSON object it printed on its last line (the benchmarks' contract), as a dict."""
    import json

    def run(module, argv: list[str]) -> dict:
        module.main([str(arg) for arg in argv])
        last = capsys.readouterr().out.splitlines()[-1]
        printed = json.loads(last)
        assert isinstance(printed, dict), last
        return printed

    return run


def _pybullet_clients() -> set[int]:
    from robots.pybullet.bullet import pb

    return {client for client in range(256) if pb.isConnected(physicsClientId=client)}


@pytest.fixture
def simulation():
    """For a test whose code under test builds simulated cells itself (an evaluation, a benchmark's
    measurement, a decision compared at two resolutions): after the test, every PyBullet client it
    connected must be disconnected again (a cell left open holds its physics server)."""
    before = _pybullet_clients()
    yield
    left = _pybullet_clients() - before
    assert not left, f"the test left {len(left)} PyBullet client(s) connected: {sorted(left)}"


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
