"""The worked examples of cell/examples/: they do what their docstrings (and the README) say."""

from __future__ import annotations

from pathlib import Path

import tomllib

from cell import registry
from cell.commands.run import summary
from cell.registry import load_tree_factory
from cell.scenario import load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[2]
CUP_RADIUS_M = 0.016  # robots/description: the composite hand's cup rim radius


def test_the_goal_limited_sort_is_a_shipped_entry_point():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    declared = project["project"]["entry-points"][registry.ENTRY_POINT_GROUP]
    assert declared["sort_three_blue_green"] == "cell.examples.goal_limited:sort_three_blue_green"


def test_the_goal_limited_sort_stops_after_three_blue_or_green_objects(new_cell, monkeypatch):
    monkeypatch.setenv(registry.ALLOW_IMPORT_ENV, "1")
    scenario = load_scenario(ROOT / "scenarios/demo.yaml")
    tree = "cell.examples.goal_limited:sort_three_blue_green"
    scenario = type(scenario)(**{**scenario.__dict__, "tree": tree})
    load_tree_factory(tree, allow_import=True)
    with new_cell(scenario) as cell:
        report = cell.run()
    assert report["success"], report["stop_reason"]
    assert cell.record.reached is not None and cell.record.reached["event"] == "goal_reached"
    assert report["goal"] == "3 blue/green objects"
    placed = [o for o in report["objects"].values() if o["location"].startswith("bin")]
    assert len(placed) == 3 and {o["class"] for o in placed} <= {"blue", "green"}
    assert all(o["location"] == "workspace" for o in report["objects"].values() if o["class"] == "red")
    assert "success: goal reached, 3 blue/green objects" in summary(report)


def touching_pair(tree: str):
    """A red box touching a wider blue box of the same height: their tops make one flat surface."""
    return parse_scenario({
        "name": "touching pair", "tree": tree, "seed": 3, "policy": "none", "sort": {"red": "left", "blue": "right"},
        "objects": [
            {"name": "r", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, 0.0]},
            {"name": "b", "shape": "box", "class": "blue", "size": [0.08, 0.05, 0.05], "position": [0.5, 0.05]}]},
        "<touching pair>")


def lifts(new_cell, tree: str) -> tuple[list[dict], dict]:
    """The lift attempts of a whole run on the touching pair, and its report."""
    with new_cell(touching_pair(tree)) as cell:
        report = cell.run()
    return [e for e in cell.record.events if e["event"] == "lift_attempt"], report


def test_masking_before_the_lift_point_keeps_the_cup_on_the_red_object(new_cell, monkeypatch):
    monkeypatch.setenv(registry.ALLOW_IMPORT_ENV, "1")
    attempts, report = lifts(new_cell, "cell.examples.no_cross_class:sort_only_red_clear")
    assert report["success"] and attempts, report["stop_reason"]
    assert all(a["object_class"] == "red" for a in attempts), attempts
    assert report["objects"]["r"]["location"] == "bin:left" and report["objects"]["b"]["location"] == "workspace"
    lift = attempts[0]
    x, y, _ = lift["position"]
    assert lift["object_class"] == "red" and lift.get("mode") != "fingers", lift
    # the whole cup disc lies on the red top (x in 0.475..0.525, y in -0.025..0.025 m), clear of the blue box
    assert abs(x - 0.5) + CUP_RADIUS_M <= 0.025 + 0.002 and abs(y) + CUP_RADIUS_M <= 0.025 + 0.002, lift


def test_the_fingers_keep_to_the_goals_classes(new_cell, monkeypatch):
    """``sort_only_red`` masks its map to red only after scoring; where Φ then fails the fingers may
    pinch, but only an object of the goal's class: the blue box stays on the table."""
    monkeypatch.setenv(registry.ALLOW_IMPORT_ENV, "1")
    attempts, report = lifts(new_cell, "cell.examples.one_class:sort_only_red")
    assert attempts and all(a["object_class"] == "red" for a in attempts), attempts
    assert report["objects"]["b"]["location"] == "workspace", report["objects"]["b"]
