"""Every command the documentation shows is run here, as written or in a quick form, so it cannot drift.

:data:`COMMANDS` maps each command shown in a shell block of docs/*.md, README.md or
scenarios/README.md (as :func:`pages.commands` normalises it) to how this test runs it:

- :data:`AS_WRITTEN`: the command itself, from the repository root;
- :class:`Quick`: shorter commands that exercise the same subcommand and options (fewer episodes,
  steps, poses or scenes, one operation per run, output in a temporary folder);
- :class:`NotRun`: not run, with the reason (a real arm, a cluster, a measurement of minutes); the
  ``pickcell`` ones are still parsed by the real argument parser, so an option that no longer
  exists fails here too.

A command a page shows that is not in the table fails :func:`test_every_documented_command_has_an_entry`.

Placeholders in quick forms: ``{tmp}`` a temporary folder; ``{quick:PATH}`` a copy of scenario
PATH whose run ends after one operation (its folder's ``*.py`` files copied beside it);
``{isolated}`` five lone cubes for the paper-sim protocol (five removals in five operations);
``pickcell`` commands run in this process through ``cell.cli.main``, the others (``python``, ``make``) in a
process of their own.  The ``--ray`` commands share one local Ray (started once for them, as
``tests/cell/test_ray.py`` does), which their ``--ray`` joins the way ``--ray auto`` joins a cluster.
"""

from __future__ import annotations

import glob
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from cell.registry import ALLOW_IMPORT_ENV
from tests.conftest import ctrl_c_as_a_terminal_sends_it
from tests.docs.pages import DOCS, ROOT, documented_commands


@dataclass(frozen=True)
class Quick:
    """Run these commands instead (in order; each must exit 0), then check what they wrote and said."""

    steps: tuple[str, ...]
    writes: tuple[str, ...] = ()  # files under {tmp} that must exist afterwards
    says: str = ""  # text the last step must print
    check: Callable[[Path], None] | None = None  # more checks of what was written under {tmp}


@dataclass(frozen=True)
class NotRun:
    """Not run by the tests, and why."""

    reason: str


AS_WRITTEN = Quick(())
HARDWARE = "needs a real UR arm at the cell file's address, its I/O wired and a RealSense camera"
RAY_DAEMON = ("starts or joins a Ray cluster's daemons (other machines); the quick forms of the --ray commands "
              "below start a local Ray for themselves instead")
BENCHMARK = "a measurement of {} on a 2-core machine with no option to make it smaller; `make bench` runs it"
TRAIN_QUICK = "--steps 2 --validation-every 0 --resolution 160x120"
SERVES = ("serves until SIGINT or SIGTERM; tests/line/test_line_serve.py serves the scenario on a free 127.0.0.x and "
          "drives it with the asyncua client, and the page's asyncua block runs against one "
          "(tests/docs/test_python_blocks.py)")


def quick(*steps: str, writes: tuple[str, ...] = (), says: str = "",
          check: Callable[[Path], None] | None = None) -> Quick:
    return Quick(steps, writes, says, check)


def documented_keys(page: str, heading: str) -> set[str]:
    """The keys in the first column of the table under ``heading`` of ``page`` (`a`, `b` -> {a, b})."""
    text = (DOCS / page).read_text(encoding="utf-8").split(heading, 1)[1]
    table = re.search(r"((?:^\|[^\n]*\n)+)", text, re.M).group(1)
    return {key for row in table.splitlines()[2:] for key in re.findall(r"`(\w+)`", row.split("|")[1])}


def report_has_the_documented_keys(tmp: Path) -> None:
    keys = documented_keys("getting-started.md", "### `report.json`")
    report = json.loads((tmp / "demo" / "report.json").read_text())
    assert keys and keys <= set(report), f"docs/getting-started.md lists keys report.json lacks: {keys - set(report)}"


def summary_has_the_documented_keys(tmp: Path) -> None:
    keys = documented_keys("experiments.md", "## What `summary.json` holds")
    summary = json.loads((tmp / "eval" / "summary.json").read_text())
    assert {"protocol", "sensor", "resolution", "rows"} <= set(summary)
    row = summary["rows"][0]
    assert keys and keys <= set(row), f"docs/experiments.md lists keys a summary row lacks: {keys - set(row)}"
    episode = json.loads((tmp / "eval" / "episodes.json").read_text())
    episode = episode[0] if isinstance(episode, list) else episode["rows"][0]
    assert {"policy", "scenario", "seed", "success", "operations", "objects_picked", "stop_reason"} <= set(episode)



def paper_real_eval(scene: str, jitter: bool = False) -> Quick:
    """The quick form of a paper-real evaluation of both trees: one test of ``scene``, its summary written."""
    return quick(f"pickcell eval {{quick:{scene}}} --protocol paper-real {'--jitter ' if jitter else ''}"
                 "--policy static --policy dqn --episodes 1 --out {tmp}/eval", writes=("eval/summary.json",))

COMMANDS: dict[str, Quick | NotRun] = {
    # -- set-up and the checks ------------------------------------------------------------------------------------
    "make demo": quick("make -n demo", says="pickcell run scenarios/demo.yaml --report reports/demo"),
    "make test": NotRun("it is what CI runs (.ci/run), this test among the rest; "
                        "test_the_makefile_runs_ruff_the_docs_build_and_pytest checks its recipe"),
    "make quick": quick("make -n quick", says='pytest -m "not slow"'),
    "make docs": quick("python -m mkdocs build --strict --site-dir {tmp}/site", writes=("site/index.html",)),
    # -- running, looking, checking -------------------------------------------------------------------------------
    "pickcell run scenarios/demo.yaml --report reports/demo": quick(
        "pickcell run {quick:scenarios/demo.yaml} --report {tmp}/demo",
        writes=("demo/report.json", "demo/phi.png", "demo/run.gif", "demo/overlays/decision_000.png"),
        check=report_has_the_documented_keys),
    "pickcell run scenarios/failure_gathering.yaml --policy none": quick(
        "pickcell run {quick:scenarios/failure_gathering.yaml} --policy none", says="no push policy"),
    "pickcell run scenarios/demo.yaml --sensor d435": quick("pickcell run {quick:scenarios/demo.yaml} --sensor d435"),
    "pickcell run scenarios/demo.yaml --seed 3": quick("pickcell run {quick:scenarios/demo.yaml} --seed 3",
                                                       says="seed 3"),
    "pickcell run scenarios/mixed_tight/mixed_tight_05.yaml --policy none --report reports/mixed_tight_05": quick(
        "pickcell run {quick:scenarios/mixed_tight/mixed_tight_05.yaml} --policy none --report {tmp}/mt",
        writes=("mt/report.json",)),
    "pickcell tree scenarios/demo.yaml": quick("pickcell tree scenarios/demo.yaml", says="active pick and sort"),
    "pickcell tree scenarios/demo.yaml --format png --output tree.png": quick(
        "pickcell tree scenarios/demo.yaml --format png --output {tmp}/tree.png", writes=("tree.png",)),
    "pickcell reference": quick("pickcell reference", says="### Building blocks"),
    "pickcell check scenarios/*.yaml scenarios/*/*.yaml": AS_WRITTEN,
    "pickcell check scenarios/mixed_tight/*.yaml": AS_WRITTEN,
    "pickcell check scenarios/everyday/*.yaml": AS_WRITTEN,
    "pickcell run scenarios/everyday/everyday_02.yaml --report reports/everyday_02": quick(
        "pickcell run {quick:scenarios/everyday/everyday_02.yaml} --report {tmp}/ev", writes=("ev/report.json",)),
    # -- trees of your own ----------------------------------------------------------------------------------------
    "pickcell check --allow-import docs/examples/blue_only.yaml": AS_WRITTEN,
    'pickcell run scenarios/demo.yaml --tree sort_only_red --goal "2 red"': quick(
        'pickcell run {quick:scenarios/demo.yaml} --tree sort_only_red --goal "1 red"',
        says="tree sort_only_red"),
    "pickcell run docs/examples/blue_only.yaml --allow-import --report reports/blue_only": quick(
        "pickcell run docs/examples/blue_only.yaml --allow-import --report {tmp}/blue_only",
        writes=("blue_only/report.json",), says="success: goal reached, every blue object"),
    # -- real cells -----------------------------------------------------------------------------------------------
    "pickcell run my_cell.yaml --backend ur --report reports/real": NotRun(HARDWARE),
    "pickcell calibrate my_cell.yaml --backend ur --poses 12 --out calibration.yaml": NotRun(HARDWARE),
    "pickcell run scenarios/demo.yaml --backend ur-emulated": quick(
        "pickcell run {quick:scenarios/demo.yaml} --backend ur-emulated", says="clock"),  # the wall clock
    "pickcell emulate-ur --host 127.0.0.2 --scenario scenarios/demo.yaml": NotRun(
        "runs until Ctrl-C; test_the_foreground_emulator_answers_the_ur_rtde_client runs it on a free 127.0.0.x"),
    "pickcell calibrate scenarios/demo.yaml --poses 12 --out calibration.yaml": quick(
        "pickcell calibrate scenarios/demo.yaml --poses 4 --out {tmp}/calibration.yaml", writes=("calibration.yaml",),
        says="error against the true camera pose"),
    "pickcell calibrate scenarios/demo.yaml --backend ur-emulated --poses 12 --out calibration.yaml": quick(
        "pickcell calibrate scenarios/demo.yaml --backend ur-emulated --poses 4 --out {tmp}/calibration.yaml",
        writes=("calibration.yaml",)),
    # -- the line (pickcell serve) ----------------------------------------------------------------------------------
    "pickcell serve scenarios/line/toy_blocks.yaml": NotRun(SERVES),
    "pickcell serve scenarios/line/toy_blocks.yaml --opcua opc.tcp://127.0.0.1:4841 --speed max": NotRun(SERVES),
    "pickcell serve --make-certificate": quick(
        "pickcell serve --make-certificate --certificate {tmp}/opcua/cert.der --private-key {tmp}/opcua/key.pem",
        writes=("opcua/cert.der", "opcua/key.pem"), says="wrote"),
    "pickcell serve scenarios/line/toy_blocks.yaml --opcua opc.tcp://0.0.0.0:4840 --users users.yaml": NotRun(
        "listens on every address of the machine (a plant server); tests/line/test_line_serve.py serves with --users "
        "on a loopback address, tests/line/test_line_security.py checks what a plant address needs"),
    # -- the paper's experiments ----------------------------------------------------------------------------------
    "pickcell eval scenarios/challenging/*.yaml --protocol paper-sim --policy random --policy dqn --episodes 36 "
    "--jitter --workers 2 --out reports/eval_paper_sim": quick(
        "pickcell eval {isolated} --protocol paper-sim --policy random --policy dqn --episodes 2 --jitter --workers 2 "
        "--out {tmp}/eval", writes=("eval/summary.json", "eval/episodes.json", "eval/phi.png"),
        check=summary_has_the_documented_keys),
    "pickcell eval scenarios/challenging/*.yaml --protocol paper-sim --policy random --policy dqn --episodes 36 "
    "--jitter --workers 2 --sensor d435 --out reports/eval_paper_sim_d435": quick(
        "pickcell eval {isolated} --protocol paper-sim --policy random --policy dqn --episodes 1 --jitter "
        "--sensor d435 --out {tmp}/eval", writes=("eval/summary.json",)),
    "pickcell eval scenarios/situations/*.yaml --protocol paper-sim --policy random --policy dqn --episodes 36 "
    "--jitter --workers 2": quick(
        "pickcell eval {isolated} --protocol paper-sim --policy random --policy dqn --episodes 1 --jitter"),
    "pickcell eval scenarios/clutter10/*.yaml --protocol paper-real --policy static --policy dqn --episodes 24 "
    "--workers 2 --out reports/eval_paper_real": paper_real_eval("scenarios/clutter10/bricks.yaml"),
    "pickcell eval scenarios/mixed_tight/*.yaml --protocol paper-real --jitter --policy static --policy dqn "
    "--episodes 48 --workers 2 --out reports/eval_mixed_tight":
        paper_real_eval("scenarios/mixed_tight/mixed_tight_01.yaml", jitter=True),
    "pickcell eval scenarios/everyday/*.yaml --protocol paper-real --jitter --policy static --policy dqn "
    "--episodes 40 --workers 2 --out reports/eval_everyday":
        paper_real_eval("scenarios/everyday/everyday_01.yaml", jitter=True),
    "pickcell eval scenarios/everyday/*.yaml --protocol paper-real --jitter --policy static --policy dqn "
    "--episodes 20 --workers 2 --out reports/eval_everyday":
        paper_real_eval("scenarios/everyday/everyday_03.yaml", jitter=True),
    "pickcell eval scenarios/challenging/*.yaml --protocol paper-sim --policy dqn --episodes 36 --jitter --workers 2 "
    "--policy-weights runs/push_mask35_s0/best.pt": quick(
        f"pickcell train-push --out {{tmp}}/push {TRAIN_QUICK}",
        "pickcell eval {isolated} --protocol paper-sim --policy dqn --episodes 1 --jitter "
        "--policy-weights {tmp}/push/push_dqn.pt"),
    # -- training -------------------------------------------------------------------------------------------------
    "pickcell train-affordance --out runs/affordance": quick(
        "pickcell train-affordance --out {tmp}/affordance --scenes 2 --heldout-scenes 1 --steps 2",
        writes=("affordance/affordance_convnet.pt", "affordance/affordance_convnet.json")),
    "pickcell train-push --out runs/push": quick(f"pickcell train-push --out {{tmp}}/push {TRAIN_QUICK}",
                                                 writes=("push/push_dqn.pt", "push/push_dqn.json")),
    "pickcell train-push --out runs/push --resume": quick(f"pickcell train-push --out {{tmp}}/push {TRAIN_QUICK}",
                                                          "pickcell train-push --out {tmp}/push --resume"),
    "pickcell train-push --out runs/push_p3 --steps 5000 --seed 0 --envs 2 --sensors ideal,d415,d435": quick(
        f"pickcell train-push --out {{tmp}}/p3 --seed 0 --envs 2 --sensors ideal,d415,d435 {TRAIN_QUICK}",
        writes=("p3/push_dqn.pt",)),
    "pickcell train-push --out runs/push_mask35_s0 --steps 3500 --seed 0 --envs 2 --round-episodes 2 --pipeline "
    "--validation-every 500 --sensors ideal,d415,d435": quick(
        "pickcell train-push --out {tmp}/p35 --seed 0 --envs 2 --round-episodes 2 --pipeline "
        f"--sensors ideal,d415,d435 {TRAIN_QUICK}", writes=("p35/push_dqn.pt",)),
    "pickcell train-push --out runs/tune --steps 1500 --init-weights skills/policy/weights/push_dqn.pt "
    "--epsilon-start 0.5 --envs 2 --round-episodes 2 --pipeline --validation-every 250 --sensors ideal,d415,d435":
        quick("pickcell train-push --out {tmp}/tune --init-weights skills/policy/weights/push_dqn.pt "
              f"--epsilon-start 0.5 --envs 2 --round-episodes 2 --pipeline --sensors ideal,d415,d435 {TRAIN_QUICK}",
              writes=("tune/push_dqn.pt",)),
    "pickcell train-push --out runs/tune_s0 --steps 1500 --seed 0 --init-weights skills/policy/weights/push_dqn.pt "
    "--epsilon-start 0.5 --validation-every 500 --validation-scenes 6 --sensors ideal,d415,d435":
        quick("pickcell train-push --out {tmp}/tune --seed 0 --init-weights skills/policy/weights/push_dqn.pt "
              f"--epsilon-start 0.5 --sensors ideal,d415,d435 {TRAIN_QUICK}", writes=("tune/push_dqn.pt",)),
    # -- clusters -------------------------------------------------------------------------------------------------
    "ray start --head --port 6379": NotRun(RAY_DAEMON),
    "ray start --address HEAD:6379": NotRun(RAY_DAEMON),
    "pickcell eval scenarios/challenging/*.yaml --protocol paper-sim --policy dqn --episodes 720 --jitter --ray auto "
    "--out reports/paper_sim": quick(
        "pickcell eval {isolated} --protocol paper-sim --policy dqn --episodes 1 --jitter --ray --out {tmp}/ray",
        writes=("ray/summary.json",)),
    "pickcell train-push --ray auto --actors 16 --prioritised --out runs/push": quick(
        f"pickcell train-push --ray --actors 2 --prioritised --out {{tmp}}/ray_push {TRAIN_QUICK}",
        writes=("ray_push/push_dqn.pt",)),
    # -- objects --------------------------------------------------------------------------------------------------
    "python -m robots.pybullet.decomposition everyday:test random_urdfs:test": quick(
        "python -m robots.pybullet.decomposition everyday:boxes:170 random_urdfs:850"),
    # -- benchmarks -----------------------------------------------------------------------------------------------
    "python benchmarks/sim.py": quick("python benchmarks/sim.py", says='"physics_rtf"'),
    "python benchmarks/motion.py": quick("python benchmarks/motion.py", says='"pick_sim_s"'),
    "python benchmarks/perception.py": quick(
        "python benchmarks/perception.py --scenes 2 --top1-scenes 1 --sensor-scenes 1", says='"top1_analytic"'),
    "python benchmarks/policy.py": NotRun(BENCHMARK.format("about 95 s")),
    "python benchmarks/scaling.py": NotRun(BENCHMARK.format("about 70 s")),
    "python benchmarks/tick_budget.py": quick(
        "python benchmarks/tick_budget.py {quick:scenarios/demo.yaml} --unpaced --no-baseline", says='"tick_max_ms"'),
    "python benchmarks/object_build.py --repeats 5": quick("python benchmarks/object_build.py --repeats 1",
                                                           says='"ratio"'),
    "python benchmarks/hardware_loop.py": quick("python benchmarks/hardware_loop.py {quick:scenarios/demo.yaml}",
                                                says='"servo_gap_max_ms"'),
    "python benchmarks/hardware_loop.py --synthetic": quick(
        "python benchmarks/hardware_loop.py --synthetic --seconds 1", says='"servo_gap_max_ms"'),
    "python benchmarks/phi_calibration.py": quick("python benchmarks/phi_calibration.py --scenes 1 --kinds isolated",
                                                  says='"lifted_at_threshold"'),
    "python benchmarks/phi_calibration.py --affordance convnet": quick(
        "python benchmarks/phi_calibration.py --affordance convnet --scenes 1 --kinds isolated",
        says='"lifted_at_threshold"'),
    "python benchmarks/phi_calibration.py --depth-noise 0.001 --scenes 6": quick(
        "python benchmarks/phi_calibration.py --depth-noise 0.001 --scenes 1 --kinds isolated",
        says='"lifted_at_threshold"'),
    "python benchmarks/shift.py --picks 200": quick("python benchmarks/shift.py --picks 2", says='"picks_per_hour"'),
    "python benchmarks/resolution.py --maps 100": quick("python benchmarks/resolution.py --maps 1",
                                                        says='"lift_point_agreement"'),
    "python benchmarks/resolution.py --maps 100 --low 160x120 --peak-tie 0.1": quick(
        "python benchmarks/resolution.py --maps 1 --low 160x120 --peak-tie 0.1", says='"lift_point_agreement"'),
    "python benchmarks/seeds.py skills/policy/weights/push_dqn.pt runs/push_p3_s1/best.pt runs/push_p3_s2/best.pt":
        NotRun("needs the weights of two training runs of an hour each, then runs 108 episodes per weight file "
               "(about 3 min each); tests/cell/test_seeds_benchmark.py runs it on two episodes"),
}

RUN_ALL = sorted(command for command, how in COMMANDS.items() if isinstance(how, Quick))
RAY = [command for command in RUN_ALL if any("--ray" in step for step in COMMANDS[command].steps)]
RUN = [command for command in RUN_ALL if command not in RAY]
NOT_RUN = sorted(command for command, how in COMMANDS.items() if isinstance(how, NotRun))


def short_id(command: str) -> str:
    """A test id a shell accepts: the command's words, globs and paths flattened."""
    return re.sub(r"[^\w.,=-]+", "_", command)[:200]


def test_every_documented_command_has_an_entry():
    shown = documented_commands()
    missing = {command: pages for command, pages in shown.items() if command not in COMMANDS}
    assert not missing, ("commands the docs show that no test runs: give each an entry in COMMANDS "
                         f"(tests/docs/test_commands.py): {missing}")


def test_every_entry_is_still_documented():
    stale = sorted(set(COMMANDS) - set(documented_commands()))
    assert not stale, f"COMMANDS has entries no page shows any more (remove them): {stale}"


@pytest.mark.parametrize("command", [c for c in NOT_RUN if c.startswith("pickcell ")], ids=short_id)
def test_a_command_not_run_still_parses(command):
    """The real parser accepts what the page shows (an option that is gone fails here)."""
    from cell.cli import build_parser

    argv = shlex.split(command)[1:]
    assert build_parser().parse_args(argv).command == argv[0]


def test_the_makefile_runs_ruff_the_docs_build_and_pytest():
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    recipes = {match.group(1): match.group(2) for match in re.finditer(r"^([\w.-]+):[^\n]*\n((?:\t[^\n]*\n)+)",
                                                                         makefile, re.M)}
    test = recipes["test"]
    assert test.index("ruff check .") < test.index("lint-imports") < test.index("mkdocs build --strict") < test.index(
        "pytest")
    assert "mkdocs build --strict" in recipes["docs"]
    assert "pickcell run scenarios/demo.yaml --report reports/demo" in recipes["demo"]
    assert "make test" in (ROOT / ".ci" / "run").read_text(encoding="utf-8"), "CI runs the README's test command"
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    first_block = readme.split("```sh\n", 1)[1].split("```", 1)[0]
    assert first_block.splitlines()[:2] and [line.split("#")[0].strip() for line in first_block.splitlines()[:2]] \
        == ["make demo", "make test"], "README.md starts with the two set-up commands"
    assert "site/" in (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()


# -- running them -------------------------------------------------------------------------------------------------
ISOLATED = """\
name: five_lone_cubes
description: five lone cubes (the docs' quick paper-sim scene; each passes Φ at once)
seed: 0
tree: active_pick_and_sort
objects:
  - {name: a, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.38, -0.12]}
  - {name: b, shape: box, class: green, size: [0.05, 0.05, 0.05], position: [0.38, 0.12]}
  - {name: c, shape: box, class: blue, size: [0.05, 0.05, 0.05], position: [0.5, 0.0]}
  - {name: d, shape: box, class: yellow, size: [0.05, 0.05, 0.05], position: [0.62, -0.12]}
  - {name: e, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.62, 0.12]}
sort: {red: left, green: left, blue: right, yellow: right}
protocol: paper-sim
"""


def quick_copy(path: str, folder: Path) -> Path:
    """A copy of scenario ``path`` in ``folder`` whose runs end after one operation (its folder's
    ``*.py`` files beside it, so a ``module:function`` tree is still found)."""
    source = ROOT / path
    data = yaml.safe_load(source.read_text(encoding="utf-8"))
    data.setdefault("limits", {})["max_operations"] = 1
    target = folder / source.parent.relative_to(ROOT) / source.name
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    for module in source.parent.glob("*.py"):
        shutil.copy(module, target.parent / module.name)
    return target


def expand(step: str, tmp: Path) -> str:
    def placeholder(match: re.Match) -> str:
        name, _, argument = match.group(1).partition(":")
        if name == "tmp":
            return str(tmp)
        if name == "quick":
            return str(quick_copy(argument, tmp / "quick"))
        if name == "isolated":
            path = tmp / "five_lone_cubes.yaml"
            path.write_text(ISOLATED, encoding="utf-8")
            return str(path)
        raise KeyError(f"unknown placeholder {{{name}}} in {step!r}")

    return re.sub(r"\{([a-z]+(?::[^}]+)?)\}", placeholder, step)


def argv_of(step: str) -> list[str]:
    """The words of ``step`` with shell globs expanded as the shell would (from the repository root)."""
    words = []
    for word in shlex.split(step):
        matches = sorted(glob.glob(word, root_dir=ROOT)) if any(c in word for c in "*?[") else []
        words.extend(matches or [word])
    return words


def run_step(step: str, monkeypatch, capsys) -> str:
    """Run one command from the repository root; fail unless it exits 0; return what it printed."""
    argv = argv_of(step)
    if argv[0] == "pickcell":
        from cell import cli

        monkeypatch.chdir(ROOT)
        allowed = os.environ.pop(ALLOW_IMPORT_ENV, None)
        capsys.readouterr()
        try:
            code = cli.main(argv[1:])
        finally:  # --allow-import sets it (for the workers): it must not outlive the command
            os.environ.pop(ALLOW_IMPORT_ENV, None)
            if allowed is not None:
                os.environ[ALLOW_IMPORT_ENV] = allowed
        out, err = capsys.readouterr()
        assert code in (0, None), f"{step}: exit {code}\n{out}\n{err}"
        return out
    if argv[0] == "python":
        argv = [sys.executable, *argv[1:]]
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
           "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{step}: exit {done.returncode}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def assert_documented_command_runs(command: str, tmp: Path, monkeypatch, capsys) -> None:
    """Run ``command`` (or its quick form) and assert what COMMANDS says of it: the files it writes,
    what it prints, its own check."""
    how = COMMANDS[command]
    out = ""
    for step in how.steps or (command,):
        out = run_step(expand(step, tmp), monkeypatch, capsys)
    for name in how.writes:
        assert (tmp / name).is_file(), f"{command}: {name} was not written"
    assert how.says in out, f"{command}: its output lacks {how.says!r}:\n{out[-3000:]}"
    if how.check is not None:
        how.check(tmp)


@pytest.mark.slow
@pytest.mark.parametrize("command", RUN, ids=short_id)
def test_a_documented_command_runs(command, tmp_path, monkeypatch, capsys):
    if "--format png" in command and shutil.which("dot") is None:
        pytest.skip("Graphviz (dot) is not installed: make installs it")
    assert_documented_command_runs(command, tmp_path, monkeypatch, capsys)


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, logging_level="warning",
             runtime_env={"env_vars": {"PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}})
    yield
    ray.shutdown()


@pytest.mark.slow
@pytest.mark.parametrize("command", RAY, ids=short_id)
def test_a_documented_ray_command_runs(command, local_ray, tmp_path, monkeypatch, capsys):
    assert_documented_command_runs(command, tmp_path, monkeypatch, capsys)


@pytest.mark.slow
def test_the_foreground_emulator_answers_the_ur_rtde_client():
    """``pickcell emulate-ur --host 127.0.0.x --scenario scenarios/demo.yaml`` as the page shows it, on a
    free loopback address: the real ur-rtde client reads the simulated arm's joints, Ctrl-C stops it."""
    rtde_receive = pytest.importorskip("rtde_receive")
    from robots.ur.emulator.remote import free_loopback_host

    host = free_loopback_host()
    emulator = subprocess.Popen([sys.executable, "-m", "cell.cli", "emulate-ur", "--host", host, "--scenario",
                                 "scenarios/demo.yaml"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, preexec_fn=ctrl_c_as_a_terminal_sends_it)
    try:
        lines = []
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            line = emulator.stdout.readline()
            if not line:
                break
            lines.append(line)
            if line.startswith("emulated UR controller on"):
                break
        assert lines and lines[-1].startswith("emulated UR controller on"), "".join(lines)
        client = rtde_receive.RTDEReceiveInterface(host)
        joints = client.getActualQ()
        client.disconnect()
        assert len(joints) == 6
        emulator.send_signal(signal.SIGINT)
        assert emulator.wait(timeout=30) == 130, "Ctrl-C: the interrupted status, as for every command"
    finally:
        if emulator.poll() is None:
            emulator.kill()
            emulator.wait()
