"""Scenario files written to break pickcell: each gets exit 2, one line per problem, no traceback, quickly,
and `check` imports no module unless the user allows it.  The CLI runs in a subprocess, as a user runs it."""

from __future__ import annotations

import json
import os
import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
GOOD = """\
name: hostile
tree: {tree}
objects:
  - {{name: a, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.5, 0.0]}}
sort: {{red: left}}
"""
#: Runs pickcell's CLI in-process in a fresh interpreter and reports, as JSON on the last stdout line, the
#: exit status, the seconds main() took, and which of the watched modules got imported.
CHILD = """\
import json, sys, time
from cell.cli import main
start = time.perf_counter()
status = main(sys.argv[2:])
took = time.perf_counter() - start
print(json.dumps({"status": status, "seconds": took,
                  "imported": [m for m in sys.argv[1].split(",") if m in sys.modules]}))
"""


@pytest.fixture
def pickcell(child_process) -> Callable[..., tuple[dict, str, str]]:
    """``pickcell(*args, watch=("this",), pythonpath="", allow_env=False)``: (report, stdout without the
    report, stderr) of ``pickcell ARGS`` run in a child process."""

    def run(*args: str, watch: tuple[str, ...] = ("this",), pythonpath: str = "",
            allow_env: bool = False) -> tuple[dict, str, str]:
        env = {k: v for k, v in os.environ.items() if k not in ("PICKCELL_ALLOW_IMPORT", "PYTHONPATH")}
        env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), pythonpath) if p)
        if allow_env:
            env["PICKCELL_ALLOW_IMPORT"] = "1"
        result = child_process.python("-c", CHILD, ",".join(watch), *args, cwd=ROOT, env=env)
        assert "Traceback" not in result.stderr, result.stderr
        *out, report = result.stdout.splitlines() or [""]
        return json.loads(report), "\n".join(out), result.stderr

    return run


def assert_one_line_exit_2(report: dict, stderr: str, *expected: str) -> str:
    assert report["status"] == 2, (report, stderr)
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    for text in expected:
        assert text in lines[0], lines[0]
    assert len(lines[0]) < 400, lines[0]
    return lines[0]


def test_an_alias_bomb_is_refused_at_once(pickcell, tmp_path):
    rows = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    rows += [f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]" for p, c in zip("abcdefgh", "bcdefghi",
                                                                                               strict=True)]
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(rows) + "\nname: *i\ntree: active_pick_and_sort\nsort: {red: left}\n")
    report, _, err = pickcell("check", str(path))
    assert_one_line_exit_2(report, err, f"{path}: line 1, column 4: invalid YAML: anchors (&a) are not allowed")
    assert report["seconds"] < 1.0


def test_an_alias_without_an_anchor_of_its_own_is_refused(tmp_path):
    from cell.errors import ScenarioError
    from cell.yaml_safe import parse_yaml

    with pytest.raises(ScenarioError, match="aliases .*a.* are not allowed"):
        parse_yaml("name: *a\n")


def test_a_50_mb_file_is_refused_without_reading_it(pickcell, tmp_path):
    path = tmp_path / "huge.yaml"
    with path.open("w") as stream:
        stream.write(GOOD.format(tree="active_pick_and_sort"))
        block = "# " + "x" * 1021 + "\n"
        for _ in range(50_000):
            stream.write(block)
    assert path.stat().st_size > 50e6
    report, _, err = pickcell("check", str(path))
    assert_one_line_exit_2(report, err, f"{path}: larger than 1000 kB")
    assert report["seconds"] < 1.0


@pytest.mark.parametrize(("text", "reason"), [
    ("name: " + "[" * 100_000, "nested more than 32 levels deep"),
    ("name: x\nseed: " + "9" * 5000 + "\n", "invalid YAML: Exceeds the limit (4300 digits)"),
    ("name: !!python/object/apply:os.system [echo hi]\n", "could not determine a constructor"),
    (b"name: \xff\xfe\n", "not a text (UTF-8) file"),
], ids=["deep nesting", "huge integer", "python tag", "not utf-8"])
def test_other_hostile_yaml_gets_one_line(pickcell, tmp_path, text, reason):
    path = tmp_path / "bad.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    report, out, err = pickcell("check", str(path))
    assert_one_line_exit_2(report, err, f"{path}: ", reason)
    assert report["seconds"] < 1.0 and "hi" not in out


def test_huge_values_are_quoted_short(tmp_path):
    from cell.errors import ScenarioError
    from cell.scenario import load_scenario

    path = tmp_path / "long.yaml"
    path.write_text(GOOD.format(tree="active_pick_and_sort") + f"seed: {'x' * 500_000}\n? {'k' * 300_000}\n: 1\n"
                    + f"policy: {list(range(10_000))}\n" + "".join(f"k{i}: 1\n" for i in range(200)))
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    lines = str(caught.value).splitlines()
    assert max(len(line) for line in lines) < len(str(path)) + 250
    problems = caught.value.problems
    assert problems[0].startswith("'kkkkk") and "...: unknown key (expected one of: name, description, seed, " \
        "tree, cell, objects, random_objects, sort, perception, policy, protocol, goal, limits, " in problems[0]
    assert len(problems[0]) < 300, "the key is quoted short, the known keys listed once"
    assert "seed: expected a whole number in [0, 4294967295], got 'xxxxxx" in problems[-2]
    assert "policy: unknown policy [0, 1, 2, 3, 4, 5, ...] (expected one of: dqn, random, none)" in problems[-1]
    assert lines[-1] == f"{path}: ... and {len(caught.value.problems) - 50} more problems"
    assert len(lines) == 51


@pytest.mark.parametrize("tree", ["this:x", "os:system"])
def test_check_imports_no_module_a_file_names(pickcell, tmp_path, tree):
    path = tmp_path / "import.yaml"
    path.write_text(GOOD.format(tree=tree))
    report, out, err = pickcell("check", str(path), watch=("this",))
    assert_one_line_exit_2(report, err, f"{path}: tree: '{tree}' names a module to import, which runs its code; "
                                 "pass --allow-import (or set PICKCELL_ALLOW_IMPORT=1)")
    assert report["imported"] == [] and "Beautiful is better than ugly" not in out + err
    assert report["seconds"] < 1.0


def test_run_refuses_a_module_tree_without_permission(pickcell, tmp_path):
    path = tmp_path / "import.yaml"
    path.write_text(GOOD.format(tree="this:x"))
    report, out, err = pickcell("run", str(path), watch=("this", "pybullet"))
    assert_one_line_exit_2(report, err, "names a module to import")
    assert report["imported"] == [] and "Beautiful" not in out


def scenario_with_module(tmp_path: Path, body: str, function: str = "make") -> Path:
    """A scenario in its own folder naming ``mytrees:function``, with ``mytrees.py`` (``body``) beside it."""
    folder = tmp_path / "scene"
    folder.mkdir()
    (folder / "mytrees.py").write_text(textwrap.dedent(body))
    path = folder / "scene.yaml"
    path.write_text(GOOD.format(tree=f"mytrees:{function}"))
    return path


FACTORIES = {
    "raises": ("def make(goal_objects=None):\n    raise ValueError('no tree for you')\n",
               "tree 'mytrees:make': the factory raised ValueError: no tree for you"),
    "returns something else": ("def make(goal_objects=None):\n    return 42\n",
                               "tree 'mytrees:make' returned 42 (a int), not a py_trees behaviour"),
    "lacks goal_objects": ("from py_trees.behaviours import Success\ndef make():\n    return Success('s')\n",
                           "tree 'mytrees:make': the factory must take a goal_objects parameter"),
    "fails on import": ("raise RuntimeError('broken module')\n",
                        "tree 'mytrees:make': cannot import module 'mytrees' (RuntimeError: broken module)"),
    "has no such function": ("def other(goal_objects=None):\n    pass\n",
                             "tree 'mytrees:make': module 'mytrees' has no 'make'"),
}


@pytest.mark.parametrize("case", list(FACTORIES))
def test_a_bad_factory_gives_one_line_at_check(pickcell, tmp_path, case):
    body, reason = FACTORIES[case]
    path = scenario_with_module(tmp_path, body)
    report, _, err = pickcell("check", "--allow-import", str(path), watch=("mytrees",))
    assert_one_line_exit_2(report, err, f"{path}: {reason}")


def test_a_bad_factory_gives_one_line_at_tree(pickcell, tmp_path):
    path = scenario_with_module(tmp_path, FACTORIES["returns something else"][0])
    report, _, err = pickcell("tree", str(path), allow_env=True)
    assert_one_line_exit_2(report, err, "not a py_trees behaviour")


GOOD_FACTORY = """\
from cell.trees import active_pick_and_sort
IMPORTED = True
def make(goal_objects=None):
    return active_pick_and_sort(goal_objects)
"""


def test_a_module_beside_the_scenario_is_found_with_permission(pickcell, tmp_path):
    path = scenario_with_module(tmp_path, GOOD_FACTORY)
    report, out, err = pickcell("check", "--allow-import", str(path), watch=("mytrees",))
    assert (report["status"], out, err) == (0, f"ok  {path}", "")
    assert report["imported"] == ["mytrees"]
    report, out, err = pickcell("tree", "--allow-import", str(path))
    assert report["status"] == 0 and "active pick and sort" in out, err


def test_a_module_nowhere_says_where_it_looked(pickcell, tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(GOOD.format(tree="nowhere_trees:make"))
    report, _, err = pickcell("check", "--allow-import", str(path))
    assert_one_line_exit_2(report, err, "no module 'nowhere_trees'", "put it beside the scenario file", "PYTHONPATH")


def fake_package(tmp_path: Path) -> Path:
    """A folder holding an installed-looking package that declares the tree ``shipped_tree``."""
    site = tmp_path / "site"
    info = site / "faketrees-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: faketrees\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[pickcell.trees]\nshipped_tree = faketrees:make\n")
    (site / "faketrees.py").write_text(GOOD_FACTORY)
    return site


def test_an_installed_tree_is_found_by_name(pickcell, tmp_path):
    site = fake_package(tmp_path)
    path = tmp_path / "scene.yaml"
    path.write_text(GOOD.format(tree="shipped_tree"))
    report, out, err = pickcell("check", str(path), watch=("faketrees",), pythonpath=str(site))
    assert (report["status"], out, err) == (0, f"ok  {path}", "")
    assert report["imported"] == ["faketrees"]  # check builds it (an installed package is trusted)


def test_listing_installed_trees_imports_none(pickcell, tmp_path):
    site = fake_package(tmp_path)
    path = tmp_path / "scene.yaml"
    path.write_text(GOOD.format(tree="shiped_tree"))
    report, _, err = pickcell("check", str(path), watch=("faketrees",), pythonpath=str(site))
    assert_one_line_exit_2(report, err, "tree: unknown tree 'shiped_tree' (did you mean 'shipped_tree'?)")
    assert report["imported"] == []
