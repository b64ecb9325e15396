"""Ruckig motions: joint moves, Cartesian lines and stops stay within their limits."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from ruckig import InputParameter, Ruckig, Trajectory

from robots.description import CUP_TIP_FRAME
from robots.interface import JointTrajectory
from skills.kinematics import Kinematics
from skills.limits import MotionLimits
from skills.trajectory import (
    MotionPlanningError,
    plan_cartesian_line,
    plan_joint_move,
    plan_stop,
    plan_stop_during,
)

#: Cup face pointing down at (0.5, 0, 0.15) over the workspace centre, rad.
PICK_Q = np.array([-0.2201, -1.3843, 2.0250, -2.2115, -1.5708, -1.7909])
LIMITS = MotionLimits()
FINE_DT = 1e-3  # s, for checking limits between control periods
TOLERANCE = 1e-6  # relative, on the limits


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics()


def assert_within_joint_limits(trajectory: JointTrajectory, limits: MotionLimits) -> None:
    """Velocity samples and finite-difference accelerations never beyond the limits."""
    assert np.all(np.abs(trajectory.velocities) <= limits.joint_velocity * (1 + TOLERANCE))
    accelerations = np.diff(trajectory.velocities, axis=0) / np.diff(trajectory.times)[:, None]
    assert np.abs(accelerations).max() <= limits.joint_acceleration * (1 + TOLERANCE)


def test_joint_move_starts_and_ends_at_the_requested_states() -> None:
    q_goal = PICK_Q + np.array([1.0, -0.5, 0.3, 0.8, -1.2, 2.0])
    v_start = np.array([0.5, -0.2, 0.0, 0.3, 0.0, -0.4])
    a_start = np.array([1.0, 0.0, -2.0, 0.0, 3.0, 0.0])
    trajectory = plan_joint_move(PICK_Q, q_goal, LIMITS, 0.02, v_start, a_start)
    np.testing.assert_allclose(trajectory.positions[0], PICK_Q, atol=1e-12)
    np.testing.assert_allclose(trajectory.velocities[0], v_start, atol=1e-12)
    np.testing.assert_allclose(trajectory.positions[-1], q_goal, atol=1e-9)
    np.testing.assert_allclose(trajectory.velocities[-1], 0.0, atol=1e-9)

    inp = InputParameter(6)
    inp.current_position, inp.current_velocity, inp.current_acceleration = PICK_Q, v_start, a_start
    inp.target_position = q_goal
    inp.max_velocity = LIMITS.joint_velocity
    inp.max_acceleration, inp.max_jerk = np.full(6, LIMITS.joint_acceleration), np.full(6, LIMITS.joint_jerk)
    reference = Trajectory(6)
    Ruckig(6).calculate(inp, reference)
    assert trajectory.duration == pytest.approx(reference.duration, abs=1e-12), "time-optimal duration"


def test_joint_move_samples_each_control_period_and_the_exact_end() -> None:
    trajectory = plan_joint_move(PICK_Q, PICK_Q + 0.7, LIMITS, 0.02)
    periods = np.diff(trajectory.times)
    np.testing.assert_allclose(periods[:-1], 0.02, atol=1e-12)
    assert 0.0 < periods[-1] <= 0.02 * (1 + 1e-3)
    assert plan_joint_move(PICK_Q, PICK_Q, LIMITS, 0.02).times.tolist() == [0.0]


@pytest.mark.parametrize("seed", range(5))
def test_joint_move_never_exceeds_its_limits(seed: int) -> None:
    rng = np.random.default_rng(seed)
    limits = MotionLimits(velocity_scale=rng.uniform(0.2, 1.0), joint_acceleration=rng.uniform(2.0, 10.0))
    q_start, q_goal = rng.uniform(-3.0, 3.0, (2, 6))
    trajectory = plan_joint_move(q_start, q_goal, limits, FINE_DT)
    assert_within_joint_limits(trajectory, limits)
    second_difference = np.diff(trajectory.velocities[:-1], n=2, axis=0)
    assert np.abs(second_difference).max() <= limits.joint_jerk * FINE_DT**2 * (1 + TOLERANCE)


def test_cartesian_line_stays_on_the_line_within_limits(kin: Kinematics) -> None:
    start_T = kin.fk(PICK_Q, CUP_TIP_FRAME)
    goal_T = start_T @ pin.SE3(pin.utils.rotate("z", 0.3), np.zeros(3)).homogeneous
    goal_T[:3, 3] += [0.08, -0.05, -0.10]
    trajectory = plan_cartesian_line(kin, PICK_Q, start_T, goal_T, CUP_TIP_FRAME, 0.0, LIMITS, 0.02)

    np.testing.assert_allclose(trajectory.positions[0], PICK_Q, atol=1e-12)
    assert np.all(trajectory.velocities[[0, -1]] == 0.0)
    assert np.all(np.abs(trajectory.velocities) <= LIMITS.joint_velocity)
    end_M = pin.SE3(kin.fk(trajectory.positions[-1], CUP_TIP_FRAME)).actInv(pin.SE3(goal_T))
    assert np.linalg.norm(end_M.translation) < 1e-4 and np.linalg.norm(pin.log3(end_M.rotation)) < 1e-3

    between = np.arange(0.0, trajectory.duration, 0.005)  # samples and the joint-space chords between them
    poses = np.array([kin.fk(trajectory.sample(t)[0], CUP_TIP_FRAME) for t in between])
    direction = (goal_T[:3, 3] - start_T[:3, 3]) / np.linalg.norm(goal_T[:3, 3] - start_T[:3, 3])
    offsets = poses[:, :3, 3] - start_T[:3, 3]
    off_line = offsets - np.outer(offsets @ direction, direction)
    assert np.linalg.norm(off_line, axis=1).max() < 1e-3
    axis = pin.log3(start_T[:3, :3].T @ goal_T[:3, :3])
    turns = np.array([pin.log3(start_T[:3, :3].T @ pose[:3, :3]) for pose in poses])
    assert np.linalg.norm(np.cross(turns, axis), axis=1).max() < np.radians(0.1), "one fixed rotation axis"

    sample_positions = np.array([kin.fk(q, CUP_TIP_FRAME)[:3, 3] for q in trajectory.positions])
    speeds = np.linalg.norm(np.diff(sample_positions, axis=0), axis=1) / np.diff(trajectory.times)
    assert speeds.max() <= LIMITS.cartesian_speed * (1 + 1e-3)


def test_cartesian_line_to_its_own_start_is_one_sample(kin: Kinematics) -> None:
    start_T = kin.fk(PICK_Q, CUP_TIP_FRAME)
    trajectory = plan_cartesian_line(kin, PICK_Q, start_T, start_T, CUP_TIP_FRAME, 0.0, LIMITS, 0.02)
    assert trajectory.times.tolist() == [0.0]
    np.testing.assert_array_equal(trajectory.positions[0], PICK_Q)


def test_cartesian_line_out_of_reach_names_the_failing_sample(kin: Kinematics) -> None:
    start_T = kin.fk(PICK_Q, CUP_TIP_FRAME)
    goal_T = start_T.copy()
    goal_T[0, 3] += 2.0
    with pytest.raises(MotionPlanningError, match=r"sample \d+ of \d+ .* unreachable: no IK solution"):
        plan_cartesian_line(kin, PICK_Q, start_T, goal_T, CUP_TIP_FRAME, 0.0, LIMITS, 0.02)


def test_a_cartesian_line_too_fast_for_the_joints_is_slowed_until_none_outruns_its_limit(kin: Kinematics) -> None:
    start_T = kin.fk(PICK_Q, CUP_TIP_FRAME, 0.03)
    goal_T = start_T.copy()
    goal_T[2, 3] -= 0.1
    slow_joints = MotionLimits(velocity_scale=0.02)
    fast = plan_cartesian_line(kin, PICK_Q, start_T, goal_T, CUP_TIP_FRAME, 0.03, LIMITS, 0.02)
    assert np.any(np.abs(fast.velocities) > slow_joints.joint_velocity), "at the Cartesian speed, too fast"
    slowed = plan_cartesian_line(kin, PICK_Q, start_T, goal_T, CUP_TIP_FRAME, 0.03, slow_joints, 0.02)
    assert np.all(np.abs(slowed.velocities) <= slow_joints.joint_velocity)
    assert slowed.times[-1] > 2 * fast.times[-1]
    np.testing.assert_allclose(kin.fk(slowed.positions[-1], CUP_TIP_FRAME, 0.03), goal_T, atol=1e-4)


def test_a_moving_start_already_too_fast_for_the_joints_names_the_joint(kin: Kinematics) -> None:
    start_T = kin.fk(PICK_Q, CUP_TIP_FRAME, 0.03)
    goal_T = start_T.copy()
    goal_T[2, 3] -= 0.1
    down = np.linalg.pinv(kin.jacobian(PICK_Q, CUP_TIP_FRAME, 0.03)) @ np.array([0.0, 0.0, -0.2, 0.0, 0.0, 0.0])
    slow_joints = MotionLimits(velocity_scale=0.02)
    assert np.any(np.abs(down) > slow_joints.joint_velocity)
    with pytest.raises(MotionPlanningError, match=r"_joint would move at .* rad/s at sample \d+"):
        plan_cartesian_line(kin, PICK_Q, start_T, goal_T, CUP_TIP_FRAME, 0.03, slow_joints, 0.02, v_start=down)


def test_cartesian_line_rejects_a_start_pose_that_is_not_q_start(kin: Kinematics) -> None:
    start_T = kin.fk(PICK_Q, CUP_TIP_FRAME)
    with pytest.raises(MotionPlanningError, match="away from the pose of q_start"):
        plan_cartesian_line(kin, PICK_Q, start_T, start_T, CUP_TIP_FRAME, 0.02, LIMITS, 0.02)


def test_stop_from_a_moving_state_ends_at_rest_within_limits() -> None:
    v = 0.8 * LIMITS.joint_velocity * np.array([1, -1, 1, -1, 1, -1])
    a = np.array([4.0, -4.0, 0.0, 2.0, -6.0, 0.0])
    trajectory = plan_stop(PICK_Q, v, a, LIMITS, FINE_DT)
    np.testing.assert_allclose(trajectory.positions[0], PICK_Q, atol=1e-12)
    np.testing.assert_allclose(trajectory.velocities[0], v, atol=1e-12)
    np.testing.assert_allclose(trajectory.velocities[-1], 0.0, atol=1e-9)
    assert_within_joint_limits(trajectory, LIMITS)


def test_joint_moves_carry_ruckig_accelerations() -> None:
    trajectory = plan_joint_move(PICK_Q, PICK_Q + 0.7, LIMITS, FINE_DT)
    assert trajectory.accelerations.shape == trajectory.positions.shape
    np.testing.assert_allclose(trajectory.accelerations[[0, -1]], 0.0, atol=1e-9)  # rest to rest
    assert np.abs(trajectory.accelerations).max() == pytest.approx(LIMITS.joint_acceleration, rel=1e-6)
    # the sampled accelerations are the derivative of the sampled velocities
    slopes = np.diff(trajectory.velocities, axis=0) / np.diff(trajectory.times)[:, None]
    np.testing.assert_allclose(slopes, (trajectory.accelerations[1:] + trajectory.accelerations[:-1]) / 2, atol=1e-2)
    _, _, a = trajectory.state(0.05)  # 50 ms into the ramp: a = jerk * t
    np.testing.assert_allclose(np.abs(a), LIMITS.joint_jerk * 0.05, rtol=1e-3)


def test_stopping_mid_move_starts_from_the_commanded_acceleration_and_keeps_jerk_limited() -> None:
    move = plan_joint_move(PICK_Q, PICK_Q + np.array([1.2, -0.8, 0.6, 1.0, -1.0, 0.4]), LIMITS, 0.02)
    elapsed = 0.1  # accelerating: |a| = jerk * t = 6 rad/s^2 on the joints that lead
    q, v, a = move.state(elapsed)
    assert np.abs(a).max() > 5.0
    stop = plan_stop_during(move, elapsed, q, v, LIMITS, FINE_DT)
    np.testing.assert_allclose(stop.positions[0], q, atol=1e-12)
    np.testing.assert_allclose(stop.velocities[0], v, atol=1e-12)
    np.testing.assert_allclose(stop.accelerations[0], a, atol=1e-9)  # continuous in acceleration
    np.testing.assert_allclose(stop.velocities[-1], 0.0, atol=1e-9)
    jerk = np.diff(stop.accelerations, axis=0) / np.diff(stop.times)[:, None]
    assert np.abs(jerk).max() <= LIMITS.joint_jerk * (1 + 1e-6)
    assert_within_joint_limits(stop, LIMITS)
    # a stop from zero acceleration (the old behaviour) jumps by |a| at its first sample
    from_rest = plan_stop(q, v, np.zeros(6), LIMITS, FINE_DT)
    assert np.abs(from_rest.accelerations[0] - a).max() > 5.0


def test_trajectories_without_accelerations_estimate_them_from_the_velocities() -> None:
    times = np.linspace(0.0, 1.0, 11)
    positions = np.outer(times**2, np.ones(6))  # a = 2 rad/s^2 everywhere
    trajectory = JointTrajectory(times, positions, np.outer(2 * times, np.ones(6)))
    np.testing.assert_allclose(trajectory.accelerations, 2.0, atol=1e-9)
    with pytest.raises(ValueError, match="accelerations"):
        JointTrajectory(times, positions, positions, np.zeros((3, 6)))


def test_motion_limits_reject_impossible_values() -> None:
    with pytest.raises(ValueError, match="velocity_scale"):
        MotionLimits(velocity_scale=1.5)
    with pytest.raises(ValueError, match="joint_jerk must be positive"):
        MotionLimits(joint_jerk=0.0)
