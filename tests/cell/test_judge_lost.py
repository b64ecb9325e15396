"""The judge names the operation that moved an object out of the workspace, and the DQN's action
mask rules out the push that would have done it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from cell.cell import Cell
from cell.judge import SimJudge, lost_objects
from cell.scenario import parse_scenario
from skills.policy.actions import decode_action, encode_action, pushes_worth_making
from skills.policy.patch import extract_patch
from skills.policy.policies import RandomPushPolicy


@dataclass
class State:
    name: str
    cls: str
    pose: np.ndarray
    location: str


class ScriptedOracle:
    """Ground truth that changes when the test says so."""

    def __init__(self) -> None:
        self.locations = {"a": "workspace", "b": "workspace", "c": "workspace"}

    def ground_truth(self) -> list[State]:
        return [State(name, "red", np.eye(4), where) for name, where in self.locations.items()]

    def remove_object(self, name: str) -> None:
        self.locations[name] = "removed"


def test_each_lost_object_names_the_operation_during_which_it_left():
    oracle = ScriptedOracle()
    judge = SimJudge(oracle)
    judge.observe({"t": 1.0, "event": "lift_attempt", "mode": "suction", "position": [0.5, 0.0, 0.05]})
    judge.observe({"t": 2.0, "event": "phi", "phi": 0.3})
    oracle.locations["a"] = "table"  # knocked off the workspace during the lift
    judge.observe({"t": 3.0, "event": "push", "direction": 2, "start": [0.5, 0.1], "distance": 0.077})
    oracle.locations["b"] = "fallen"  # shoved off the table by the push
    judge.observe({"t": 4.0, "event": "lift_attempt", "mode": "fingers", "position": [0.4, 0.0, 0.03]})
    judge.observe({"t": 5.0, "event": "stopped", "reason": "budget"})
    rows = judge.object_accounting(lambda cls: "left")
    assert rows["a"]["verdict"] == "out of the workspace"
    assert rows["a"]["moved_out_by"] == {"operation": 1, "event": "lift_attempt", "t": 1.0, "mode": "suction",
                                         "position": [0.5, 0.0, 0.05], "from": [0.0, 0.0]}
    assert rows["b"]["verdict"] == "dropped"
    assert rows["b"]["moved_out_by"]["operation"] == 2 and rows["b"]["moved_out_by"]["event"] == "push"
    assert rows["b"]["moved_out_by"]["direction"] == 2
    assert "moved_out_by" not in rows["c"]
    assert [row["object"] for row in lost_objects(rows)] == ["a", "b"]


def test_an_object_out_before_the_first_operation_is_blamed_on_the_settle_and_the_last_one_at_the_report():
    oracle = ScriptedOracle()
    oracle.locations["c"] = "table"
    judge = SimJudge(oracle)
    judge.observe({"t": 1.0, "event": "push", "direction": 0, "start": [0.5, 0.0], "distance": 0.077})
    oracle.locations["a"] = "table"  # during the last push; no event follows before the report
    rows = judge.object_accounting(lambda cls: "left")
    assert rows["c"]["moved_out_by"] == {"operation": 0, "event": "settle"}
    assert rows["a"]["moved_out_by"]["operation"] == 1


class OracleThatSeesSurfaces(ScriptedOracle):
    """Ground truth whose object "b" is under every point (a long carton lifted near its end)."""

    def object_under(self, point):
        return "b"


def test_the_paper_sim_removal_takes_the_object_under_the_point_where_the_oracle_can_say():
    far_from_every_centre = np.array([0.2, 0.2, 0.05])  # the states' centres are at the origin
    assert SimJudge(ScriptedOracle()).remove_object_at(far_from_every_centre) is None
    oracle = OracleThatSeesSurfaces()
    assert SimJudge(oracle).remove_object_at(far_from_every_centre) == "b"
    assert oracle.locations["b"] == "removed"


def row_of_cubes() -> dict:
    """Two touching 5 cm cubes of two colours in a row along +y, the last one's face at the workspace's edge
    (the paper-sim protocol: Φ is low over two colours, so the first operation is a push)."""
    cubes = [{"name": n, "shape": "box", "class": c, "size": [0.05, 0.05, 0.05], "position": [0.5, y]}
             for n, c, y in (("first", "green", 0.149), ("last", "red", 0.199))]
    return {"name": "row", "tree": "active_pick_and_sort", "policy": "dqn", "protocol": "paper-sim",
            "objects": cubes, "sort": {"red": "left", "green": "right", "blue": "right", "yellow": "left"},
            "limits": {"max_operations": 1}}


class ShoveTowardTheEdge(RandomPushPolicy):
    """A host's policy that pushes the row along itself, toward the workspace's +y edge, from behind."""

    name = "shove"

    def choose(self, frame, affordance, p_max_rc, rng):
        patch = extract_patch(frame, affordance, p_max_rc)
        behind = np.array([0.5, 0.11])  # 1.5 cm behind the first cube
        cell = np.unravel_index(np.argmin(np.linalg.norm(patch.table_xy - behind, axis=-1)), patch.table_xy.shape[:2])
        self.action = decode_action(encode_action(2, *map(int, cell)), patch)  # direction 2: toward +y
        self.patch = patch
        self.frame = frame
        return self.action


@pytest.mark.slow
def test_the_push_that_shoves_an_object_out_is_named_and_the_mask_rules_it_out():
    policy = ShoveTowardTheEdge()
    scenario = parse_scenario(row_of_cubes(), "row of cubes")
    with Cell(scenario, policy=policy) as cell:
        report = cell.run()
        workspace = cell.services.layout.workspace_bounds()
    assert report["pushes"] == 1
    lost = {row["object"]: row for row in lost_objects(report["objects"])}
    assert "last" in lost, report["objects"]
    assert lost["last"]["moved_out_by"]["event"] == "push" and lost["last"]["moved_out_by"]["operation"] == 1
    assert report["objects_lost"] == len(lost)
    # the push the DQN may make: not that one, with the workspace given; without it, it is worth making
    index = policy.action.index
    assert pushes_worth_making(policy.patch, policy.frame.world_T_camera)[index]
    assert not pushes_worth_making(policy.patch, policy.frame.world_T_camera, workspace)[index]
