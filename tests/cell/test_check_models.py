"""`pickcell check` and `pickcell run` on a bad model: exit 2, one line naming the file, the key and the
reason, no traceback, and no slower than checking a plain scene (no mesh is decomposed to say no)."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: The target for the whole command (an idle machine), and the most seconds a refusal may take beyond
#: a plain `pickcell check` of the demo (the interpreter and the imports) on a busy one.  Both the
#: best of two runs: what is timed is the command, not the other processes of a shared machine.
TARGET_S, EXTRA_S = 1.0, 0.5
SCENE = """\
name: bad model
tree: active_pick_and_sort
objects:
  - {{name: thing, shape: model, model: {model}, class: red, position: [0.5, 0.0]}}
sort: {{red: left}}
"""
CASES = {
    "missing file": ("gone.obj", None, "objects['thing'].model: no file 'gone.obj' (looked in "),
    "not a mesh": ("notes.obj", "a shopping list\nmilk\n", "objects['thing'].model: notes.obj: not a mesh "
                                                            "(no triangles in it)"),
    "degenerate": ("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
                   "objects['thing'].model: flat.obj: a degenerate mesh (it bounds 0 mm^3"),
    "larger than the workspace": ("bunny.obj", None, "objects['thing'].model: 'pybullet_data:bunny.obj' is 0.926 x "
                                                     "1.443 m on the table, larger than the workspace"),
}


def _pickcell(*args: str) -> tuple[subprocess.CompletedProcess, float]:
    start = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "cell.cli", *args], capture_output=True, text=True, timeout=60,
                            cwd=ROOT)
    return result, time.perf_counter() - start


@pytest.fixture(scope="module")
def plain_check_s() -> float:
    """Seconds of `pickcell check scenarios/demo.yaml` on this machine now (the best of two)."""
    times = []
    for _ in range(2):
        result, seconds = _pickcell("check", "scenarios/demo.yaml")
        assert result.returncode == 0
        times.append(seconds)
    return min(times)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("command", ["check", "run"])
def test_a_bad_model_exits_2_in_one_line_quickly(tmp_path, plain_check_s, command, case):
    model, content, reason = CASES[case]
    if content is not None:
        (tmp_path / model).write_text(content)
    scene = tmp_path / "scene.yaml"
    scene.write_text(SCENE.format(model=model))
    args = [command, str(scene)] + (["--report", str(tmp_path / "report")] if command == "run" else [])
    result, seconds = _pickcell(*args)
    seconds = min(seconds, _pickcell(*args)[1])
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"{scene}: {reason}"), result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr + result.stdout
    assert seconds < max(TARGET_S, plain_check_s + EXTRA_S), f"{seconds:.2f} s (a plain check: {plain_check_s:.2f} s)"
