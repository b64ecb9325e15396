"""Cancelling and pausing skill steps on the simulated cell: a cancelled step stays over, a paused
one holds and then reaches its goal."""

from __future__ import annotations

import numpy as np

from robots.interface import MotionStatus
from skills.kinematics import Kinematics
from skills.limits import MotionLimits
from skills.motion import READY_JOINTS, ArmMotions
from skills.steps import ConditionStep, HandMotionStep, SequenceStep, StepStatus


def advance(robot, seconds: float) -> None:
    for _ in range(round(seconds / robot.control_period)):
        robot.clock.advance(robot.control_period)


def poll_until_done(robot, step, seconds: float = 10.0):
    result = step.poll()
    for _ in range(round(seconds / robot.control_period)):
        if result.status is not StepStatus.RUNNING:
            break
        robot.clock.advance(robot.control_period)
        result = step.poll()
    return result


def test_a_cancelled_condition_stops_waiting_and_undoes_its_start(make_cell):
    robot = make_cell().robot
    events = []
    step = ConditionStep("wait", robot, lambda: False, 5.0, lambda: "never", on_start=lambda: events.append("start"),
                         on_cancel=lambda: events.append("cancel"))
    step.start()
    assert step.poll().status is StepStatus.RUNNING
    step.cancel()
    step.cancel()
    assert events == ["start", "cancel"]
    result = step.poll()
    assert result.status is StepStatus.FAILURE and result.message == "cancelled"


def test_a_paused_condition_does_not_count_the_pause_against_its_timeout(make_cell):
    robot = make_cell().robot
    step = ConditionStep("wait", robot, lambda: False, 1.0, lambda: "timed out")
    step.start()
    advance(robot, 0.5)
    step.pause()
    advance(robot, 2.0)
    assert step.poll().status is StepStatus.RUNNING, "paused: still waiting"
    step.resume()
    advance(robot, 0.4)
    assert step.poll().status is StepStatus.RUNNING, "0.9 s waited of 1.0"
    advance(robot, 0.2)
    assert step.poll().status is StepStatus.FAILURE


def test_a_cancelled_sequence_starts_no_later_step(make_cell):
    robot = make_cell().robot
    started = []
    first = ConditionStep("first", robot, lambda: False, 5.0, lambda: "", on_start=lambda: started.append(1))
    second = ConditionStep("second", robot, lambda: True, 5.0, lambda: "", on_start=lambda: started.append(2))
    sequence = SequenceStep("both", [first, second])
    sequence.start()
    sequence.cancel()
    assert sequence.poll().message == "cancelled" and started == [1]


def test_an_arm_motion_paused_midway_holds_then_reaches_its_goal(make_cell):
    robot = make_cell().robot
    motions = ArmMotions(robot, Kinematics(), MotionLimits.fast())
    goal = READY_JOINTS + np.array([0.6, 0.0, 0.0, 0.0, 0.0, 0.0])
    step = motions.to_joints("swing", goal)
    step.start()
    advance(robot, 0.3)
    assert np.abs(robot.arm.joint_velocities()).max() > 0.3
    step.pause()
    advance(robot, 0.5)
    assert np.abs(robot.arm.joint_velocities()).max() < 0.02 and step.poll().status is StepStatus.RUNNING
    held = robot.arm.joint_positions()
    advance(robot, 0.5)
    assert np.abs(robot.arm.joint_positions() - held).max() < 1e-3
    step.resume()
    assert poll_until_done(robot, step).status is StepStatus.SUCCESS
    assert np.abs(robot.arm.joint_positions() - goal).max() < 0.01


def test_a_cancelled_arm_motion_brakes_and_stays_over(make_cell):
    robot = make_cell().robot
    motions = ArmMotions(robot, Kinematics(), MotionLimits.fast())
    step = motions.to_joints("swing", READY_JOINTS + np.array([0.6, 0.0, 0.0, 0.0, 0.0, 0.0]))
    step.start()
    advance(robot, 0.3)
    step.cancel()
    advance(robot, 0.5)
    assert np.abs(robot.arm.joint_velocities()).max() < 0.02
    assert step.poll().message == "cancelled"


def test_a_paused_finger_motion_is_commanded_again_on_resume(make_cell):
    robot = make_cell().robot
    hand = robot.hand
    width = hand.geometry.finger_max_width
    step = HandMotionStep("close", lambda: hand.move_fingers(0.0), {MotionStatus.SUCCEEDED})
    assert hand.finger_width() > 0.9 * width, "the cell starts with the fingers open"
    step.start()
    advance(robot, 0.1)
    step.pause()
    advance(robot, 0.2)
    paused_at = hand.finger_width()
    advance(robot, 0.3)
    assert abs(hand.finger_width() - paused_at) < 1e-3 and 0.2 * width < paused_at < 0.95 * width, paused_at
    step.resume()
    assert poll_until_done(robot, step).status is StepStatus.SUCCESS
    assert hand.finger_width() < 0.002
