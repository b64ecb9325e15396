"""`pickcell check` and the CLI's dispatch: exit 0 on valid files, 2 with a clear message (no traceback) otherwise."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from cell import cli
from cell.errors import UserError

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "scenarios").rglob("*.yaml"))
BAD = """\
name: bad
tree: active_pick_and_sort
objects:
  - {name: a, shape: cube, class: red, size: [0.05, 0.05, 0.05], position: [0.5, 0.0]}
sort: {red: left}
"""


@pytest.fixture
def bad_file(tmp_path) -> Path:
    path = tmp_path / "bad.yaml"
    path.write_text(BAD)
    return path


def test_check_passes_every_shipped_scenario(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    assert cli.main(["check", *SHIPPED]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines() == [f"ok  {path}" for path in SHIPPED]
    assert err == ""


def test_check_reports_a_bad_file_and_keeps_checking(bad_file, capsys):
    assert cli.main(["check", str(bad_file), str(ROOT / "scenarios" / "demo.yaml")]) == 2
    out, err = capsys.readouterr()
    assert out == f"ok  {ROOT / 'scenarios' / 'demo.yaml'}\n"
    assert err == (f"{bad_file}: objects['a'].shape: unknown shape 'cube' (expected one of: box, cylinder, prism, "
                   "model)\n")


def test_the_installed_command_exits_2_without_a_traceback(child_process, bad_file):
    command = Path(sys.executable).with_name("pickcell")
    if not command.exists():
        pytest.skip("pickcell is not installed in this environment")
    result = child_process(command, "check", bad_file, timeout=60)
    assert result.returncode == 2
    # the installed command runs the installed copy of pickcell, which may word the key path differently
    assert result.stderr.startswith(f"{bad_file}: objects[") and "unknown shape 'cube'" in result.stderr
    assert "Traceback" not in result.stderr + result.stdout


def test_a_command_whose_module_is_not_written_says_so(monkeypatch, capsys):
    monkeypatch.setitem(cli.HANDLERS, "run", "cell.no_such_module:run_command")
    assert cli.main(["run", "scenarios/demo.yaml"]) == 2
    assert capsys.readouterr().err == "pickcell run is not available yet (cell.no_such_module is not written)\n"


def write_handler(tmp_path: Path, monkeypatch, body: str) -> None:
    (tmp_path / "fake_jobs.py").write_text(body)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "fake_jobs", raising=False)
    for command in cli.HANDLERS:
        if command != "check":
            monkeypatch.setitem(cli.HANDLERS, command, f"fake_jobs:{command.replace('-', '_')}")


def test_each_command_gets_its_arguments(tmp_path, monkeypatch):
    write_handler(tmp_path, monkeypatch, "calls = []\n" + "".join(
        f"def {name}(args):\n    calls.append(args)\n    return 0\n"
        for name in ("run", "tree", "eval", "train_affordance", "train_push")))
    assert cli.main(["run", "s.yaml", "--seed", "3", "--report", "out", "--gui"]) == 0
    assert cli.main(["tree", "s.yaml", "--format", "dot"]) == 0
    assert cli.main(["eval", "a.yaml", "b.yaml", "--policy", "dqn", "--policy", "random", "--episodes", "4",
                     "--protocol", "paper-real", "--out", "o"]) == 0
    assert cli.main(["train-push", "--resume", "--out", "ckpt"]) == 0
    import fake_jobs

    run, tree, evaluate, train = fake_jobs.calls
    assert (run.scenario, run.seed, run.report, run.gui) == ("s.yaml", 3, "out", True)
    assert (tree.scenario, tree.format) == ("s.yaml", "dot")
    assert (evaluate.scenarios, evaluate.policy, evaluate.episodes, evaluate.protocol, evaluate.out) == (
        ["a.yaml", "b.yaml"], ["dqn", "random"], 4, "paper-real", "o")
    assert (train.resume, train.out, train.scenarios) == (True, "ckpt", [])


def test_a_user_error_in_a_command_exits_2_with_its_message(tmp_path, monkeypatch, capsys):
    write_handler(tmp_path, monkeypatch, "from cell.errors import UserError\n"
                  "def run(args):\n    raise UserError('weights.pt: missing (train them with pickcell train-push)')\n")
    assert cli.main(["run", "s.yaml"]) == 2
    assert capsys.readouterr().err == "weights.pt: missing (train them with pickcell train-push)\n"


def test_bad_arguments_are_usage_errors(capsys):
    with pytest.raises(SystemExit) as caught:
        cli.main(["eval", "a.yaml", "--policy", "dqn", "--episodes", "0", "--protocol", "paper-sim"])
    assert caught.value.code == 2
    assert "--episodes: expected a whole number >= 1, got 0" in capsys.readouterr().err
    with pytest.raises(SystemExit) as caught:
        cli.main(["train-push", "--epsilon-start", "1.5"])
    assert caught.value.code == 2
    assert "--epsilon-start: expected a number from 0 to 1, got 1.5" in capsys.readouterr().err
    with pytest.raises(SystemExit) as caught:
        cli.main(["train-push", "--init-weights", "skills/perception/weights/affordance_convnet.pt"])
    assert caught.value.code == 2 and "an affordance ConvNet's weights, not a push policy's" in capsys.readouterr().err


def test_user_error_is_the_base_of_scenario_errors():
    from cell.scenario import ScenarioError

    assert issubclass(ScenarioError, UserError) and issubclass(ScenarioError, ValueError)


EVAL = ["eval", "s.yaml", "--policy", "dqn", "--episodes", "1", "--protocol", "paper-sim"]


@pytest.mark.parametrize("command", [["run", "s.yaml"], ["tree", "s.yaml"], ["check", "s.yaml"], EVAL])
def test_allow_import_is_an_option_of_each_scenario_command(tmp_path, monkeypatch, command):
    from cell import registry

    # setenv, not delenv: monkeypatch restores (removes) only a variable it set, and --allow-import sets it
    monkeypatch.setenv(registry.ALLOW_IMPORT_ENV, "0")
    write_handler(tmp_path, monkeypatch, "calls = []\n" + "".join(
        f"def {name}(args):\n    calls.append(args)\n    return 0\n" for name in ("run", "tree", "eval")))
    monkeypatch.setitem(cli.HANDLERS, "check", "fake_jobs:run")
    assert cli.main(command) == 0
    assert not registry.imports_allowed()
    assert cli.main([*command, "--allow-import"]) == 0
    assert registry.imports_allowed()  # and so the worker processes an eval starts
