"""Kinematics of the UR5 + composite hand: FK against PyBullet, Jacobians, IK."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from robots.description import (
    ARM_JOINTS,
    CUP_TIP_FRAME,
    FINGER_MID_FRAME,
    FINGER_TIP_FRAME,
    ROD_JOINT,
    TOOL_FRAME,
    arm_with_hand_urdf,
)
from robots.layout import CellLayout
from robots.pybullet.bullet import pb as p
from skills.kinematics import HAND_FRAMES, Kinematics

ROD_EXTENSION = 0.05  # m


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics()


def random_configurations(kin: Kinematics, n: int, seed: int) -> np.ndarray:
    """(n, 6) configurations inside 90 % of the joint ranges, rad."""
    lower, upper = kin.limits
    return np.random.default_rng(seed).uniform(0.9 * lower, 0.9 * upper, size=(n, 6))


def pose_errors(a_T: np.ndarray, b_T: np.ndarray) -> tuple[float, float]:
    """(position m, rotation rad) between two 4x4 poses."""
    a_M_b = pin.SE3(a_T).actInv(pin.SE3(b_T))
    return float(np.linalg.norm(a_M_b.translation)), float(np.linalg.norm(pin.log3(a_M_b.rotation)))


def cup_down_pose(x: float, y: float, z: float) -> np.ndarray:
    """The cup face at (x, y, z) in the world, its z axis pointing down at the table."""
    pose = np.eye(4)
    pose[:3, :3] = np.diag([1.0, -1.0, -1.0])
    pose[:3, 3] = [x, y, z]
    return pose


def test_fk_matches_pybullet_link_frames(kin: Kinematics) -> None:
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(arm_with_hand_urdf()), useFixedBase=True, physicsClientId=client)
        index = {}
        for j in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, j, physicsClientId=client)
            index[info[1].decode()] = index[info[12].decode()] = j
        p.resetJointState(body, index[ROD_JOINT], ROD_EXTENSION, physicsClientId=client)
        worst = 0.0
        for q in random_configurations(kin, 20, seed=1):
            for name, value in zip(ARM_JOINTS, q, strict=True):
                p.resetJointState(body, index[name], value, physicsClientId=client)
            for frame in HAND_FRAMES:
                state = p.getLinkState(body, index[frame], computeForwardKinematics=True, physicsClientId=client)
                bullet_T = np.eye(4)
                bullet_T[:3, :3] = np.reshape(p.getMatrixFromQuaternion(state[5]), (3, 3))
                bullet_T[:3, 3] = state[4]
                position_error, rotation_error = pose_errors(kin.fk(q, frame, ROD_EXTENSION), bullet_T)
                assert rotation_error < 1e-4, (frame, q)
                worst = max(worst, position_error)
        assert worst < 0.5e-3
    finally:
        p.disconnect(client)


def test_cup_tip_moves_along_tool_z_with_the_rod(kin: Kinematics) -> None:
    q = random_configurations(kin, 1, seed=2)[0]
    tool_T = kin.fk(q, TOOL_FRAME)
    for extension in (0.0, 0.075):
        cup_in_tool = np.linalg.inv(tool_T) @ kin.fk(q, CUP_TIP_FRAME, extension)
        np.testing.assert_allclose(cup_in_tool[:3, 3], [0.0, 0.0, 0.040 + extension], atol=1e-9)
    finger_in_tool = np.linalg.inv(tool_T) @ kin.fk(q, FINGER_MID_FRAME, 0.075)
    np.testing.assert_allclose(finger_in_tool[:3, 3], [0.0, 0.0, 0.0675], atol=1e-9)


@pytest.mark.parametrize("frame", [TOOL_FRAME, CUP_TIP_FRAME, FINGER_TIP_FRAME])
def test_jacobian_matches_finite_differences(kin: Kinematics, frame: str) -> None:
    q = random_configurations(kin, 1, seed=3)[0]
    start_T = kin.fk(q, frame, ROD_EXTENSION)
    numeric = np.empty((6, 6))
    eps = 1e-7
    for i in range(6):
        moved_T = kin.fk(q + eps * np.eye(6)[i], frame, ROD_EXTENSION)
        numeric[:3, i] = (moved_T[:3, 3] - start_T[:3, 3]) / eps
        numeric[3:, i] = pin.log3(moved_T[:3, :3] @ start_T[:3, :3].T) / eps
    np.testing.assert_allclose(kin.jacobian(q, frame, ROD_EXTENSION), numeric, atol=1e-5)


def test_ik_reaches_random_reachable_poses(kin: Kinematics) -> None:
    rng = np.random.default_rng(4)
    for q_true in random_configurations(kin, 30, seed=5):
        target_T = kin.fk(q_true, CUP_TIP_FRAME, ROD_EXTENSION)
        result = kin.ik(target_T, q_true + rng.normal(0.0, 0.1, 6), rod_extension=ROD_EXTENSION)
        assert result.success, result.message
        position_error, rotation_error = pose_errors(kin.fk(result.q, CUP_TIP_FRAME, ROD_EXTENSION), target_T)
        assert position_error < 1e-3 and rotation_error < np.radians(0.5)
        assert position_error == pytest.approx(result.position_error, abs=1e-9)
        lower, upper = kin.limits
        assert np.all(result.q >= lower) and np.all(result.q <= upper)


def test_ik_reports_an_unreachable_target_with_its_residual(kin: Kinematics) -> None:
    home = np.array(CellLayout().home_joints)
    result = kin.ik(cup_down_pose(2.5, 0.0, 0.3), home)
    assert not result.success
    assert result.position_error > 1.0
    assert "no IK solution" in result.message and "mm" in result.message


def test_ik_follows_nearby_targets_without_wrist_flips(kin: Kinematics) -> None:
    angles = np.linspace(0.0, 2 * np.pi, 64)  # 10 mm steps round a 0.1 m circle over the workspace
    targets = [cup_down_pose(0.5 + 0.1 * np.cos(a), 0.1 * np.sin(a), 0.1 + 0.03 * np.sin(3 * a)) for a in angles]
    q = kin.ik(targets[0], np.array(CellLayout().home_joints)).q
    for target_T in targets[1:]:
        result = kin.ik(target_T, q)
        assert result.success, result.message
        assert result.iterations <= 3, "a warm-started nearby solve takes a few iterations"
        assert np.abs(result.q - q).max() < 0.1
        q = result.q


def test_free_yaw_keeps_the_seed_spin_and_matches_the_cup_axis(kin: Kinematics) -> None:
    home = np.array(CellLayout().home_joints)
    seed = kin.ik(cup_down_pose(0.5, 0.1, 0.1), home).q
    turned_T = kin.fk(seed, CUP_TIP_FRAME) @ pin.SE3(pin.utils.rotate("z", 1.0), np.zeros(3)).homogeneous
    free = kin.ik(turned_T, seed, free_yaw=True)
    assert free.success and free.iterations == 0
    np.testing.assert_allclose(free.q, seed, atol=1e-9)
    assert abs(kin.ik(turned_T, seed).q[5] - seed[5]) == pytest.approx(1.0, abs=1e-3)

    tilted_T = turned_T @ pin.SE3(pin.utils.rotate("x", 0.2), np.array([0.02, -0.03, 0.01])).homogeneous
    result = kin.ik(tilted_T, seed, free_yaw=True)
    assert result.success, result.message
    reached_T = kin.fk(result.q, CUP_TIP_FRAME)
    assert np.linalg.norm(reached_T[:3, 3] - tilted_T[:3, 3]) < 1e-4
    assert np.arccos(np.clip(reached_T[:3, 2] @ tilted_T[:3, 2], -1.0, 1.0)) < np.radians(0.1)
    assert np.abs(result.q - seed).max() < 0.5


def test_nearest_equivalent_is_the_same_pose_nearest_the_seed(kin: Kinematics) -> None:
    lower, upper = kin.limits
    qs = random_configurations(kin, 50, seed=6)
    seeds = random_configurations(kin, 50, seed=7)
    for q, seed in zip(qs, seeds, strict=True):
        nearest = kin.nearest_equivalent(q, seed)
        turns = (nearest - q) / (2 * np.pi)
        np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
        assert np.all(nearest >= lower) and np.all(nearest <= upper)
        assert np.all(np.abs(nearest - seed) <= np.abs(q - seed) + 1e-12)


def test_bad_frame_or_rod_extension_is_a_clear_error(kin: Kinematics) -> None:
    q = np.zeros(6)
    with pytest.raises(ValueError, match="unknown frame 'wrist'"):
        kin.fk(q, "wrist")
    with pytest.raises(ValueError, match="rod_extension"):
        kin.fk(q, CUP_TIP_FRAME, 0.1)
