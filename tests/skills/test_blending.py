"""Blended arm motions (via points passed at speed) and steps run together (ParallelStep)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from robots.description import CUP_TIP_FRAME
from skills.executor import ThreadExecutor
from skills.kinematics import Kinematics
from skills.limits import MotionLimits
from skills.motion import READY_JOINTS, ArmMotions, pose
from skills.steps import ConditionStep, ParallelStep, SequenceStep, StepStatus, run_steps
from skills.trajectory import (
    NeedsRest,
    plan_cartesian_line,
    plan_joint_move,
    through_then_stop,
)

LIMITS = MotionLimits.fast()
DT = 0.02
DOWN = np.array([0.0, 0.0, -1.0])


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics()


def via_state(kin: Kinematics, speed: float):
    """A via point 5 cm above a line straight down, and the joint velocities moving the cup down it at ``speed``."""
    top = kin.fk(READY_JOINTS, CUP_TIP_FRAME)
    rates = np.linalg.lstsq(kin.jacobian(READY_JOINTS, CUP_TIP_FRAME), np.r_[speed * DOWN, 0, 0, 0], rcond=None)[0]
    return top, rates


def jerk(trajectory) -> np.ndarray:
    return np.diff(trajectory.accelerations, axis=0) / np.diff(trajectory.times)[:, None]


def test_a_move_through_a_via_point_passes_it_at_speed_then_stops_within_the_limits(kin):
    _, rates = via_state(kin, 0.4)
    start = READY_JOINTS + np.array([0.6, 0.2, -0.3, 0.1, 0.0, 0.5])
    move = plan_joint_move(start, READY_JOINTS, LIMITS, DT, v_goal=rates)
    assert move.duration / DT == pytest.approx(round(move.duration / DT), abs=1e-6), "a whole number of periods"
    assert move.velocities[-1] == pytest.approx(rates, abs=1e-6)
    through = through_then_stop(move, LIMITS, DT)
    trajectory = through.trajectory
    assert through.through == pytest.approx(move.duration)
    q, v, a = trajectory.state(through.through + DT / 2)  # the coast: same velocity, on course
    assert v == pytest.approx(rates, abs=1e-6) and np.abs(a).max() < 1e-6
    assert np.abs(trajectory.velocities[-1]).max() < 1e-6, "it ends at rest"
    assert np.all(np.abs(trajectory.velocities).max(axis=0) <= LIMITS.joint_velocity + 1e-6)
    assert np.abs(trajectory.accelerations).max() <= LIMITS.joint_acceleration * 1.001
    assert np.abs(jerk(trajectory)).max() <= LIMITS.joint_jerk * 1.01


def test_a_line_from_a_moving_start_continues_the_motion_and_one_moving_off_it_needs_rest(kin):
    top, rates = via_state(kin, 0.4)
    bottom = top.copy()
    bottom[:3, 3] += 0.05 * DOWN
    line = plan_cartesian_line(kin, READY_JOINTS, top, bottom, CUP_TIP_FRAME, 0.0, LIMITS, DT, v_start=rates)
    assert line.velocities[0] == pytest.approx(rates)
    assert np.abs(line.velocities[-1]).max() == 0.0
    rest_to_rest = plan_cartesian_line(kin, READY_JOINTS, top, bottom, CUP_TIP_FRAME, 0.0, LIMITS, DT)
    assert line.duration < rest_to_rest.duration - 0.03, "entering at speed is quicker"
    for q in line.positions:  # straight down
        assert kin.fk(q, CUP_TIP_FRAME)[:2, 3] == pytest.approx(top[:2, 3], abs=2e-4)
    with pytest.raises(NeedsRest):  # moving up, away from the goal
        plan_cartesian_line(kin, READY_JOINTS, top, bottom, CUP_TIP_FRAME, 0.0, LIMITS, DT, v_start=-rates)


def test_a_line_can_end_at_speed_for_the_next_motion(kin):
    top, _ = via_state(kin, 0.4)
    bottom = top.copy()
    bottom[:3, 3] += 0.05 * DOWN
    q_bottom = kin.ik(bottom, READY_JOINTS, CUP_TIP_FRAME).q
    line = plan_cartesian_line(kin, q_bottom, bottom, top, CUP_TIP_FRAME, 0.0, LIMITS, DT, end_speed=0.3)
    twist = kin.jacobian(line.positions[-1], CUP_TIP_FRAME) @ line.velocities[-1]
    assert twist[:3] == pytest.approx(-0.3 * DOWN, abs=1e-3), "leaving the top straight up at 0.3 m/s"


def approach_steps(motions: ArmMotions, speed: float):
    """Above a point at 0.4 m/s straight down, then the line down to it (5 cm lower)."""
    target = np.array([0.45, 0.05, 0.15])
    above = motions.to_pose("above", pose(target + [0, 0, 0.05]), CUP_TIP_FRAME, free_yaw=True,
                            through_velocity=speed * DOWN, stop_within=0.05)
    down = motions.line_to_position("down", target, CUP_TIP_FRAME)
    return above, down, target


def test_the_arm_does_not_stop_between_blended_segments_and_ends_where_it_should(make_cell, kin):
    robot = make_cell().robot
    motions = ArmMotions(robot, kin, LIMITS)
    above, down, target = approach_steps(motions, 0.4)
    speeds = []
    step = SequenceStep("approach", [above, down])
    step.start()
    while step.poll().status is StepStatus.RUNNING:
        robot.clock.advance(robot.control_period)
        speeds.append(float(np.abs(robot.arm.joint_velocities()).max()))
    assert step.poll().status is StepStatus.SUCCESS
    handoff = round(above.executed_duration / robot.control_period)
    assert min(speeds[handoff - 2:handoff + 3]) > 0.2, "the arm kept moving through the via point"
    assert kin.fk(robot.arm.joint_positions(), CUP_TIP_FRAME)[:3, 3] == pytest.approx(target, abs=2e-3)


def test_a_via_point_no_motion_takes_over_from_ends_in_a_jerk_limited_stop_short_of_the_bound(make_cell, kin):
    robot = make_cell().robot
    motions = ArmMotions(robot, kin, LIMITS)
    above, _, target = approach_steps(motions, 0.4)
    assert run_steps(robot, [above]).success
    assert motions.handoff.moving(), "past the via point the arm is still moving, on its stop"
    for _ in range(50):
        robot.clock.advance(robot.control_period)
    assert np.abs(robot.arm.joint_velocities()).max() < 0.02
    z = kin.fk(robot.arm.joint_positions(), CUP_TIP_FRAME)[2, 3]
    assert target[2] - 1e-3 <= z < target[2] + 0.05, "stopped below the via point, not past the bound"


def test_a_blend_planned_on_a_thread_falls_back_to_a_safe_start(make_cell, kin):
    """A plan from a moving state that arrives ticks later is made again from where the arm is by
    then; the line still ends at its absolute goal."""
    robot = make_cell().robot
    motions = ArmMotions(robot, kin, LIMITS)
    above, down, target = approach_steps(motions, 0.4)
    executor = ThreadExecutor()
    try:
        step = SequenceStep("approach", [above, down])
        step.use_executor(executor)
        step.start()
        for _ in range(500):
            if step.poll().status is not StepStatus.RUNNING:
                break
            time.sleep(0.002)  # the plan runs on its thread meanwhile
            robot.clock.advance(robot.control_period)
        assert step.poll().status is StepStatus.SUCCESS
    finally:
        executor.shutdown()
    assert kin.fk(robot.arm.joint_positions(), CUP_TIP_FRAME)[:3, 3] == pytest.approx(target, abs=2e-3)


def test_a_parallel_step_fails_at_the_first_failure_and_brakes_the_arm(make_cell, kin):
    robot = make_cell().robot
    motions = ArmMotions(robot, kin, LIMITS)
    goal = READY_JOINTS + np.array([1.5, 0.3, -0.3, 0.0, 0.0, 1.0])
    far = motions.to_joints("far", goal)
    fails = ConditionStep("sensor", robot, lambda: False, 0.2, lambda: "no signal")
    report = run_steps(robot, [ParallelStep("together", [far, fails])])
    assert not report.success and report.message == "sensor: no signal"
    assert report.duration == pytest.approx(0.2, abs=0.03), "it ends at the first failure"
    for _ in range(40):
        robot.clock.advance(robot.control_period)
    assert np.abs(robot.arm.joint_velocities()).max() < 0.02, "the arm motion was cancelled: it braked"
    assert np.abs(robot.arm.joint_positions() - goal).max() > 0.3, "stopped on the way"


def test_a_parallel_step_succeeds_once_every_member_has(make_cell):
    robot = make_cell().robot
    t0 = robot.clock.now()
    first = ConditionStep("first", robot, lambda: robot.clock.now() >= t0 + 0.3, 1.0, lambda: "late")
    second = ConditionStep("second", robot, lambda: robot.clock.now() >= t0 + 0.5, 1.0, lambda: "late")
    report = run_steps(robot, [ParallelStep("together", [first, second])])
    assert report.success
    assert report.duration == pytest.approx(0.5, abs=0.03), "as long as the longest, not the sum"
