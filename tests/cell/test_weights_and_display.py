"""``--policy-weights`` / ``--affordance-weights`` (and ``Cell.from_scenario(weights=...)``), and ``--gui`` on a display
that does not answer."""

from __future__ import annotations

import shutil
import socket
import threading
import time
from pathlib import Path

import pytest

from cell.cli import main
from cell.errors import UserError
from cell.scenario import WeightFiles, load_scenario
from robots.display import display_problem

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "scenarios/demo.yaml"
DQN = ROOT / "skills/policy/weights/push_dqn.pt"


def test_a_missing_weight_file_is_a_one_line_usage_error(capsys):
    for command in (["run", str(DEMO)], ["eval", str(DEMO), "--policy", "dqn", "--episodes", "1",
                                         "--protocol", "paper-sim"]):
        with pytest.raises(SystemExit) as exited:
            main([*command, "--policy-weights", "/no/such/push.pt"])
        assert exited.value.code == 2
        assert "argument --policy-weights: /no/such/push.pt: no such file" in capsys.readouterr().err


def test_the_cell_loads_the_weight_files_it_is_given(new_cell, tmp_path):
    not_weights = tmp_path / "notes.pt"
    not_weights.write_text("these are not weights\n")
    scenario = load_scenario(DEMO)
    with pytest.raises(UserError, match=r"notes\.(pt|json)"):
        new_cell.from_scenario(scenario, policy="dqn", weights=WeightFiles(policy=not_weights))
    with pytest.raises(UserError, match=r"notes\.(pt|json)"):
        new_cell.from_scenario(scenario, affordance="convnet", weights=WeightFiles(affordance=not_weights))
    copy = tmp_path / "copy.pt"
    shutil.copy(DQN, copy)
    shutil.copy(DQN.with_suffix(".json"), copy.with_suffix(".json"))
    with new_cell.from_scenario(scenario, policy="dqn", weights=WeightFiles(policy=copy)) as cell:
        assert cell.scenario.perception.weights.policy == copy
        assert cell.scenario.perception.weights.affordance == scenario.perception.weights.affordance


def test_the_cli_hands_the_weight_files_to_the_cell(run_command, tmp_path, capsys):
    not_weights = tmp_path / "fake.pt"
    not_weights.write_text("version https://git-lfs.github.com/spec/v1\n")
    with pytest.raises(SystemExit) as refused:  # refused by the command line's parser, before any cell is built
        run_command("run", DEMO, "--affordance", "convnet", "--affordance-weights", not_weights)
    assert refused.value.code == 2
    err = capsys.readouterr().err
    assert "fake.pt: not a weight file: it is a Git LFS pointer" in err and len(err.strip().splitlines()) == 1


def _listener(reply: bytes | None) -> tuple[socket.socket, int]:
    """A TCP 'X server' on 127.0.0.1:6000+n that answers ``reply`` (None: accepts and stays silent)."""
    for number in range(60, 100):
        server = socket.socket()
        try:
            server.bind(("127.0.0.1", 6000 + number))
        except OSError:
            server.close()
            continue
        server.listen(1)

        def serve(server: socket.socket = server) -> None:
            try:
                peer, _ = server.accept()
                peer.recv(12)
                if reply is not None:
                    peer.sendall(reply)
                time.sleep(3)
                peer.close()
            except OSError:
                pass
        threading.Thread(target=serve, daemon=True).start()
        return server, number
    pytest.skip("no free port 6060..6099")


def test_the_display_probe():
    assert display_problem(None) == "DISPLAY is not set"
    assert "not of the form" in display_problem("nonsense")
    assert "no X server answers on DISPLAY=:4242" in display_problem(":4242")
    server, number = _listener(b"\x01")
    try:
        assert display_problem(f"127.0.0.1:{number}.0") is None
    finally:
        server.close()
    server, number = _listener(None)
    try:
        started = time.monotonic()
        assert "no X server answers" in display_problem(f"127.0.0.1:{number}", timeout_s=0.5)
        assert time.monotonic() - started < 2.0
    finally:
        server.close()


def test_gui_on_a_display_nobody_answers_fails_fast(child_process):
    env = {"DISPLAY": ":4242", "PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)}
    started = time.monotonic()
    done = child_process.python("-m", "cell.cli", "run", DEMO, "--gui", cwd=ROOT, env=env, timeout=60)
    assert done.returncode == 2, done.stderr
    assert "--gui needs a display (no X server answers on DISPLAY=:4242" in done.stderr
    assert "Traceback" not in done.stderr and time.monotonic() - started < 30
