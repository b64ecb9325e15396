"""The finger grasp behaviours and the active tree's choice between suction, fingers and pushes."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from behaviours.base import (
    FAILED_GRASP_SPOTS,
    FAILED_LIFTS,
    FAILED_SUCTION_SPOTS,
    FINGER_GRASP,
    LAST_FAILED_LIFT,
    PUSHES_SINCE_LIFT,
)
from behaviours.finger import FINGER_GRASP_THRESHOLD, FingerGraspGood
from behaviours.lifting import AbortLift, BeginLift, ChooseGrasp
from behaviours.perception import Capture, MoveToObservePose
from cell.scenario import Scenario, parse_scenario
from tests.behaviours.ticking import run

THIN = {"name": "thin", "shape": "box", "class": "red", "size": [0.025, 0.10, 0.05], "position": [0.48, -0.03],
        "yaw_deg": 20}
LYING_CAN = {"name": "can", "shape": "cylinder", "class": "blue", "size": [0.045, 0.045, 0.09],
             "position": [0.56, 0.07, 0.0225], "rpy_deg": [90, 0, 30]}
BOX = {"name": "box", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, 0.0]}


def finger_scenario(objects, policy="random") -> Scenario:
    data = {"name": "finger test", "tree": "active_pick_and_sort", "sort": {"red": "left", "default": "right"},
            "objects": objects, "policy": policy, "limits": {"max_operations": 8}}
    return parse_scenario(data, "<test>")


@pytest.fixture
def cells(new_cell):
    """Factory: ``cells(objects, policy="random")``, a cell of ``objects`` on the active tree."""
    return lambda objects, **kwargs: new_cell(finger_scenario(objects, **kwargs))


def test_the_active_tree_pinches_what_the_cup_cannot_seal_on(cells):
    cell = cells([THIN, LYING_CAN])
    report = cell.run()
    assert report["success"], report["stop_reason"]
    assert report["lift_attempts_by_mode"] == {"suction": 0, "fingers": 2}
    assert report["lifts_succeeded_by_mode"] == {"suction": 0, "fingers": 2}
    assert report["pushes"] == 0 and report["operations"] == 2
    assert {o["verdict"] for o in report["objects"].values()} == {"in its bin"}
    attempts = [e for e in report["events"] if e["event"] == "lift_attempt"]
    assert [e["object_class"] for e in attempts] and all(e["mode"] == "fingers" for e in attempts)


def test_a_box_the_cup_can_take_is_still_lifted_by_suction(cells):
    report = cells([BOX]).run()
    assert report["success"]
    assert report["lift_attempts_by_mode"] == {"suction": 1, "fingers": 0}
    assert not any(e["event"] == "finger_grasp" for e in report["events"]), "Φ passed: no finger map needed"


def test_finger_grasp_good_needs_the_threshold_and_no_failed_lift_there_since_the_last_push(cells):
    cell = cells([THIN])
    for behaviour in (MoveToObservePose(), Capture()):
        assert run(cell, behaviour) is Status.SUCCESS
    assert run(cell, ChooseGrasp("fingers")) is Status.SUCCESS
    bb = cell.blackboard
    grasp = bb.get(FINGER_GRASP)
    assert grasp.score >= FINGER_GRASP_THRESHOLD
    assert run(cell, FingerGraspGood()) is Status.SUCCESS
    assert run(cell, FingerGraspGood(threshold=min(1.0, grasp.score + 0.01))) is Status.FAILURE
    # a pinch that failed (counted by the abort) is not tried again at the same place before a push
    assert run(cell, BeginLift("fingers")) is Status.SUCCESS
    assert run(cell, AbortLift("fingers")) is Status.SUCCESS
    assert bb.get(FAILED_LIFTS) == 1
    failed = [e for e in cell.record.events if e["event"] == "lift_failed"]
    assert failed and failed[-1]["mode"] == "fingers"
    assert run(cell, FingerGraspGood()) is Status.FAILURE
    bb.set(LAST_FAILED_LIFT, grasp.position + [0.05, 0.0, 0.0])  # a failed lift elsewhere
    assert run(cell, FingerGraspGood()) is Status.SUCCESS
    bb.set(LAST_FAILED_LIFT, grasp.position.copy())
    bb.set(PUSHES_SINCE_LIFT, 1)
    assert run(cell, FingerGraspGood()) is Status.SUCCESS


def test_after_a_failed_pinch_the_next_one_goes_to_another_object_until_a_push_or_a_success_there(cells):
    cell = cells([THIN, LYING_CAN])
    for behaviour in (MoveToObservePose(), Capture()):
        assert run(cell, behaviour) is Status.SUCCESS
    bb = cell.blackboard
    assert run(cell, ChooseGrasp("fingers")) is Status.SUCCESS
    first = bb.get(FINGER_GRASP)
    assert run(cell, BeginLift("fingers")) is Status.SUCCESS
    assert run(cell, AbortLift("fingers")) is Status.SUCCESS
    assert len(bb.get(FAILED_GRASP_SPOTS)) == 1 and bb.get(FAILED_SUCTION_SPOTS) == ()
    assert run(cell, ChooseGrasp("fingers")) is Status.SUCCESS
    second = bb.get(FINGER_GRASP)
    assert np.linalg.norm((second.position - first.position)[:2]) >= cell.services.same_object_radius
    assert run(cell, FingerGraspGood()) is Status.SUCCESS, "the other object is not where the lift failed"
    radius = cell.services.same_object_radius
    for _ in range(8):  # each failure rules out its place, until none is left
        assert run(cell, BeginLift("fingers")) is Status.SUCCESS
        assert run(cell, AbortLift("fingers")) is Status.SUCCESS
        chooser = ChooseGrasp("fingers")
        if run(cell, chooser) is Status.FAILURE:
            break
        chosen = bb.get(FINGER_GRASP).position
        assert all(np.linalg.norm((chosen - spot)[:2]) >= radius for spot in bb.get(FAILED_GRASP_SPOTS))
    assert chooser.feedback_message == "no finger grasp away from where finger lifts failed since the last push"
    bb.set(FAILED_GRASP_SPOTS, ())  # as a push leaves them (ExecutePush)
    assert run(cell, ChooseGrasp("fingers")) is Status.SUCCESS


def test_a_block_as_wide_as_the_opening_is_not_pinched(cells):
    wide = {"name": "wide", "shape": "box", "class": "red", "size": [0.10, 0.10, 0.03], "position": [0.5, 0.0]}
    cell = cells([wide])
    for behaviour in (MoveToObservePose(), Capture()):
        assert run(cell, behaviour) is Status.SUCCESS
    run(cell, ChooseGrasp("fingers"))
    assert run(cell, FingerGraspGood()) is Status.FAILURE
