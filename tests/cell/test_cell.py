"""The cell end to end: the demo sorts everything, runs are reproducible, hosts can drive it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cell.scenario import parse_scenario
from skills.policy.policies import RandomPushPolicy

DEMO = "scenarios/demo.yaml"
REPORT_KEYS = {"scenario", "seed", "policy", "affordance", "success", "operations", "pushes", "lift_attempts",
               "lifts_succeeded", "objects_total", "objects_picked", "objects_sorted_correctly", "objects_lost",
               "phi_history", "sim_seconds", "clock", "clock_seconds", "tree", "tree_pushes", "wall_seconds", "events"}


def small_scene(**extra) -> object:
    data = {"name": "two boxes", "tree": "active_pick_and_sort", "seed": 3, "policy": "random",
            "sort": {"red": "left", "blue": "right"},
            "objects": [{"name": "r", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05],
                         "position": [0.45, 0.05]},
                        {"name": "b", "shape": "cylinder", "class": "blue", "size": [0.05, 0.05, 0.05],
                         "position": [0.56, -0.07]}], **extra}
    return parse_scenario(data, "<two boxes>")


def test_demo_sorts_every_object_into_its_bin(run_scenario, tmp_path):
    report = run_scenario(DEMO, report_dir=tmp_path, live=False)
    assert report["success"], report["stop_reason"]
    assert report["objects_sorted_correctly"] == report["objects_total"] == 6
    assert report["objects_lost"] == 0
    assert REPORT_KEYS <= set(report)
    written = json.loads((tmp_path / "report.json").read_text())
    assert written["objects_sorted_correctly"] == 6
    for picture in ("phi.png", "run.gif", "overlays/decision_000.png"):
        assert (tmp_path / picture).stat().st_size > 1000, picture
    assert all({"t", "event"} <= set(e) for e in written["events"])


def test_same_seed_gives_the_same_report(new_cell):
    def run(seed):
        with new_cell(small_scene(), seed=seed) as cell:
            report = cell.run()
        return {k: v for k, v in report.items() if k not in ("wall_seconds",)}

    first, second = run(5), run(5)
    assert first == second


def test_a_host_drives_the_cell_tick_by_tick(new_cell):
    seen = []
    with new_cell(small_scene()) as cell:
        cell.on_event(seen.append)
        ticks = 0
        while not cell.done and ticks < 5000:
            cell.tick()
            ticks += 1
        report = cell.report()
        parked = cell.robot.arm.joint_positions()
        home = np.asarray(cell.scenario.layout().home_joints)
    assert report["success"] and report["stop_reason"] == ""
    assert [e["event"] for e in seen].count("placed") == 2
    assert [e["event"] for e in seen[-2:]] == ["workspace_empty", "goal_reached"]
    assert np.allclose(parked, home, atol=1e-3), "the run ends with the arm parked at its observation pose"
    settle = 1.0  # the scene settles before the first tick
    assert report["sim_seconds"] == pytest.approx(settle + ticks * 0.02, abs=0.01)
    assert report["clock"] == "simulated" and report["clock_seconds"] == report["sim_seconds"]


class CountingPolicy(RandomPushPolicy):
    """A host's own push policy: random pushes, counted."""

    name = "counting"

    def __init__(self) -> None:
        self.calls = 0

    def choose(self, frame, affordance, p_max_rc, rng):
        self.calls += 1
        return super().choose(frame, affordance, p_max_rc, rng)


def test_a_host_passes_its_own_push_policy(new_cell):
    gathered = [{"name": n, "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, y]}
                for n, y in (("a", -0.025), ("b", 0.025))]
    policy = CountingPolicy()
    with new_cell(small_scene(objects=gathered, limits={"max_operations": 2}), policy=policy) as cell:
        cell.run()
        report = cell.report()
    assert cell.services.policy is policy and report["policy"] == "counting"
    assert policy.calls == report["pushes"] >= 1, "a failed lift at the junction or a low Φ makes the cell push"


def test_every_object_is_accounted_for_when_the_budget_ends_the_run(new_cell):
    scene = small_scene(limits={"max_operations": 1})
    with new_cell(scene) as cell:
        report = cell.run()
    assert not report["success"]
    assert "budget" in report["stop_reason"]
    verdicts = {o["verdict"] for o in report["objects"].values()}
    assert verdicts <= {"in its bin", "in another bin", "on the table", "out of the workspace", "dropped",
                        "in the hand"}
    assert len(report["objects"]) == 2


def test_stopping_mid_motion_brakes_the_arm(new_cell):
    with new_cell(small_scene()) as cell:
        for _ in range(200):  # into the first pick
            cell.tick()
            if np.abs(cell.robot.arm.joint_velocities()).max() > 0.3:
                break
        assert np.abs(cell.robot.arm.joint_velocities()).max() > 0.3
        cell.stop()
        assert cell.done and cell.report()["stop_reason"] == "stopped by the host"
        assert np.abs(cell.robot.arm.joint_velocities()).max() < 0.02, "the stop waits until the arm is still"
        cell.robot.clock.advance(0.6)
        assert np.abs(cell.robot.arm.joint_velocities()).max() < 0.02
