"""Each behaviour on the simulated cell: it reads and writes the blackboard, runs its skill, and
stops its motion when interrupted."""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.common import Status

from behaviours.base import (
    AFFORDANCE,
    FAILED_LIFTS,
    FRAME,
    LIFT_POINT,
    OBJECT_CLASS,
    PHI,
    PUSH_ACTION,
    PUSHES_SINCE_LIFT,
)
from behaviours.goal import Goal
from behaviours.guards import EnoughObjects, LiftFailureGuard, OperationsBudget
from behaviours.lifting import AbortLift, BeginLift, CarryToBin, ChooseGrasp, LiftSucceeded, Release, pick_stages
from behaviours.perception import (
    Capture,
    EvaluatePhi,
    MoveToObservePose,
    PhiAboveThreshold,
    ScoreAffordance,
    WorkspaceEmpty,
)
from behaviours.pushing import ChoosePush, ExecutePush, LiftFailedSincePush, NoPushPolicy, PushesWithoutLiftPoint
from cell.scenario import parse_scenario
from robots.description import CUP_TIP_FRAME
from skills.kinematics import Kinematics
from skills.motion import pose, yaw_down
from skills.policy.actions import decode_action, encode_action
from skills.policy.patch import extract_patch
from skills.workspace import table_point
from tests.behaviours.ticking import run


def scenario(objects, **extra):
    data = {"name": "behaviour test", "tree": "active_pick_and_sort", "sort": {"red": "left", "default": "right"},
            "objects": objects, "policy": "random", **extra}
    return parse_scenario(data, "<test>")


BOX = {"name": "box", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, 0.0]}
PAIR = [{"name": "a", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, -0.025]},
        {"name": "b", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, 0.025]}]
# The same pair turned by 10 deg, the second box blue: the colour edge between them is what tells Φ
# two faces from one 10 x 5 cm brick (Φ ~0.56; one-colour, the pair looks like a brick: ~0.90).
TURNED_PAIR = [{**PAIR[0], "position": [0.5043, -0.0246], "yaw_deg": 10},
               {**PAIR[1], "class": "blue", "position": [0.4957, 0.0246], "yaw_deg": 10}]


@pytest.fixture
def cells(new_cell):
    """Factory: ``cells(objects, **extra)``, a cell of ``objects`` on the active tree."""
    return lambda objects, **extra: new_cell(scenario(objects, **extra))


def observe(cell) -> None:
    for behaviour in (MoveToObservePose(), Capture(), ScoreAffordance(), EvaluatePhi()):
        assert run(cell, behaviour) is Status.SUCCESS, behaviour.feedback_message


def test_the_observation_pose_is_skipped_where_the_arm_hides_no_part_of_the_workspace(cells):
    cell = cells([BOX])
    kin, home = Kinematics(), np.asarray(cell.scenario.layout().home_joints)

    def joints_at(xyz):
        return kin.ik(pose(np.asarray(xyz, float), yaw_down(0.0)), home, frame=CUP_TIP_FRAME).q

    beside, over = joints_at((0.25, -0.42, 0.15)), joints_at((0.5, 0.0, 0.25))  # over the right bin; the box
    cell.sim.arm.reset(beside)
    assert run(cell, MoveToObservePose()) is Status.SUCCESS
    assert np.allclose(cell.robot.arm.joint_positions(), home, atol=1e-3), "no frame yet: the arm goes"
    observe(cell)
    for q, goes in ((beside, False), (over, True)):
        cell.sim.arm.reset(q)
        start = cell.robot.clock.now()
        assert run(cell, MoveToObservePose()) is Status.SUCCESS
        assert np.allclose(cell.robot.arm.joint_positions(), home if goes else q, atol=1e-3)
        assert (cell.robot.clock.now() - start > 0.2) is goes
    cell.sim.arm.reset(beside)
    assert run(cell, MoveToObservePose(when_in_view=False)) is Status.SUCCESS
    assert np.allclose(cell.robot.arm.joint_positions(), home, atol=1e-3), "parking always goes"


def test_perception_behaviours_fill_the_blackboard(cells):
    cell = cells([BOX])
    observe(cell)
    bb = cell.blackboard
    assert bb.get(FRAME).rgb.shape == (480, 640, 3)
    affordance = bb.get(AFFORDANCE)
    assert affordance.shape == (480, 640) and 0.5 < affordance.max() <= 1.0
    phi = bb.get(PHI)
    assert phi.p_max is not None and cell.record.phi_history == [round(phi.phi, 4)]
    assert run(cell, PhiAboveThreshold()) is Status.SUCCESS, "an isolated box is a good map"
    assert run(cell, ChooseGrasp("suction")) is Status.SUCCESS
    assert bb.get(LIFT_POINT).position == pytest.approx([0.5, 0.0, 0.05], abs=0.01)
    assert bb.get(OBJECT_CLASS) == "red"
    assert run(cell, WorkspaceEmpty()) is Status.FAILURE


def test_gathered_pair_is_below_the_threshold(cells):
    cell = cells(TURNED_PAIR)
    observe(cell)
    assert run(cell, PhiAboveThreshold()) is Status.FAILURE


def test_grasp_behaviours_pick_and_place_a_box(cells):
    cell = cells([BOX])
    observe(cell)
    run(cell, ChooseGrasp("suction"))
    sequence = [BeginLift("suction"), *pick_stages("suction"), LiftSucceeded("suction"), CarryToBin("suction"),
                Release("suction")]
    for behaviour in sequence:
        assert run(cell, behaviour) is Status.SUCCESS, f"{behaviour.name}: {behaviour.feedback_message}"
    cell.robot.clock.advance(1.0)
    record = cell.record
    assert (record.operations, record.lift_attempts, record.lifts_succeeded) == (1, 1, 1)
    assert record.placed == {"left": ["red"]}
    assert cell.object_accounting()["box"]["verdict"] == "in its bin"


def test_check_seal_fails_with_the_reason_and_abort_counts_it(cells):
    cell = cells(PAIR)
    observe(cell)
    run(cell, ChooseGrasp("suction"))
    move, extend, vacuum, check, _ = pick_stages("suction")
    assert [b.name for b in (move, extend, vacuum, check)] == ["MoveToLiftPoint", "ExtendSuction", "VacuumOn",
                                                                "CheckSeal"]
    for behaviour in (move, extend, vacuum):
        assert run(cell, behaviour) is Status.SUCCESS
    assert run(cell, check) is Status.FAILURE
    assert "rim over two objects" in check.feedback_message
    assert run(cell, AbortLift("suction")) is Status.SUCCESS
    assert cell.blackboard.get(FAILED_LIFTS) == 1
    assert not cell.robot.hand.vacuum_on()
    assert cell.robot.hand.rod_extension() < 0.005


def aimed_push(cell, start_xy, direction: int):
    """The push of the policy's action space (around p_M) in ``direction`` starting nearest ``start_xy`` (m)."""
    frame, affordance = cell.blackboard.get(FRAME), cell.blackboard.get(AFFORDANCE)
    patch = extract_patch(frame, affordance, cell.blackboard.get(PHI).p_max)
    cells = patch.cells
    actions = [decode_action(encode_action(direction, r, c, cells), patch) for r in range(cells) for c in range(cells)
               if patch.valid_cells()[r, c]]
    return min(actions, key=lambda a: np.linalg.norm(table_point(frame, a.image_rc)[:2] - start_xy))


def test_push_behaviours_move_the_scene(cells):
    cell = cells(PAIR)
    observe(cell)
    assert run(cell, NoPushPolicy()) is Status.FAILURE
    assert run(cell, ChoosePush()) is Status.SUCCESS, "the random policy chooses a push"
    # then a push along +x from 4 cm behind box "b": it must move
    cell.blackboard.set(PUSH_ACTION, aimed_push(cell, np.array([0.435, 0.025]), direction=0))
    before = {s.name: s.pose[:3, 3].copy() for s in cell.sim.ground_truth()}
    push = ExecutePush()
    assert run(cell, push, timeout=15) is Status.SUCCESS, push.feedback_message
    assert cell.record.pushes == 1 and cell.record.operations == 1
    assert cell.blackboard.get(PUSHES_SINCE_LIFT) == 1
    assert [e["event"] for e in cell.record.events].count("push") == 1
    after = {s.name: s.pose[:3, 3] for s in cell.sim.ground_truth()}
    moved = max(float(np.linalg.norm(after[name][:2] - before[name][:2])) for name in before)
    assert moved > 0.01, f"the push moved no object more than {moved * 1e3:.1f} mm"


def test_interrupting_a_motion_stops_the_arm(cells):
    cell = cells([BOX])
    observe(cell)
    # go somewhere far, then interrupt mid-motion as a parent's guard would
    run(cell, ChooseGrasp("suction"))
    behaviour = pick_stages("suction")[0]
    behaviour.setup(services=cell.services)
    behaviour.tick_once()
    for _ in range(10):
        cell.robot.clock.advance(cell.robot.control_period)
        behaviour.tick_once()
    assert behaviour.status is Status.RUNNING
    assert np.abs(cell.robot.arm.joint_velocities()).max() > 0.1
    behaviour.stop(Status.INVALID)
    assert behaviour.status is Status.INVALID and behaviour.feedback_message == "interrupted"
    cell.robot.clock.advance(0.6)
    assert np.abs(cell.robot.arm.joint_velocities()).max() < 0.02
    behaviour.tick_once()  # ticked again, it starts a new motion: the cancelled one is not taken up
    assert behaviour.status is Status.RUNNING and cell.record.events[-1]["event"] != "step_failed"


def test_guards(cells):
    cell = cells([BOX], limits={"max_operations": 2, "max_failed_lifts_same_object": 3})
    record = cell.record
    assert run(cell, OperationsBudget()) is Status.SUCCESS
    cell.services.emit("push", direction=0, start=[0.5, 0.0], distance=0.05)
    assert run(cell, OperationsBudget()) is Status.SUCCESS and not cell.done
    cell.services.emit("lift_attempt", mode="suction", position=[0.5, 0.0, 0.05], pixel=[0, 0], object_class="red")
    assert record.operations == 2
    assert run(cell, OperationsBudget()) is Status.FAILURE
    assert "budget of 2" in record.stop_reason and cell.done
    assert record.events[-1]["event"] == "stopped"
    guard = LiftFailureGuard()
    cell.blackboard.set(FAILED_LIFTS, 2)
    assert run(cell, guard) is Status.SUCCESS
    cell.blackboard.set(FAILED_LIFTS, 3)
    assert run(cell, guard) is Status.FAILURE and "3 consecutive failed lifts" in guard.feedback_message + \
        record.events[-1]["reason"]


def test_enough_objects_counts_the_goal_s_classes(cells):
    cell = cells([BOX])
    record = cell.record
    assert run(cell, EnoughObjects(1)) is Status.FAILURE
    assert run(cell, EnoughObjects()) is Status.FAILURE, "the default goal counts no objects"
    cell.services.goal = Goal(objects=1, classes=("blue",))
    cell.services.emit("placed", bin="left", object_class="red")
    assert run(cell, EnoughObjects()) is Status.FAILURE, "a red object does not count toward a blue goal"
    cell.services.emit("placed", bin="right", object_class="blue")
    assert run(cell, EnoughObjects()) is Status.SUCCESS and record.finished
    reached = record.events[-1]
    assert reached["event"] == "goal_reached" and reached["goal"] == "1 blue object" and reached["achieved"] == 1


def test_lift_failed_since_push_until_the_next_push(cells):
    cell = cells([BOX])
    bb = cell.blackboard
    assert run(cell, LiftFailedSincePush()) is Status.FAILURE, "no lift yet"
    bb.set(FAILED_LIFTS, 1)
    assert run(cell, LiftFailedSincePush()) is Status.SUCCESS
    bb.set(PUSHES_SINCE_LIFT, 1)
    assert run(cell, LiftFailedSincePush()) is Status.FAILURE, "a push came after the failed lift"


def test_twice_the_push_cap_without_a_lift_stops_the_run(cells):
    cell = cells([BOX])
    limit = cell.services.max_pushes_before_lift
    cell.blackboard.set(PUSHES_SINCE_LIFT, 2 * limit - 1)
    assert run(cell, PushesWithoutLiftPoint()) is Status.SUCCESS and not cell.done
    cell.blackboard.set(PUSHES_SINCE_LIFT, 2 * limit)
    assert run(cell, PushesWithoutLiftPoint()) is Status.FAILURE
    assert cell.done and "no lift point" in cell.record.stop_reason
