"""Camera-to-robot calibration in the simulated cell: the camera sees a textured chessboard fixed to
tool0 at seeded arm poses, and the solved camera pose matches the true one within 2 mm and 0.2 deg."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
import yaml

from cell import cli
from cell.calibration import board_mount, calibrate_cell
from cell.scenario import load_scenario
from skills.calibration import Chessboard, find_corners, read_calibration


def _errors(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    r = a[:3, :3].T @ b[:3, :3]
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), math.degrees(math.acos(np.clip((np.trace(r) - 1) / 2, -1, 1)))


def test_board_on_the_flange_is_rendered_and_follows_it(make_cell):
    from robots.description import TOOL_FRAME
    from robots.pybullet.board import attach_board

    board = Chessboard()
    sim = make_cell(settle=0.0)
    attached = attach_board(sim.world, sim.robot_body, sim.links[TOOL_FRAME], board.image(), board.size,
                            board_mount(board))
    before = attached.pose()
    q = sim.robot.arm.joint_positions()
    from skills.kinematics import Kinematics
    from skills.motion import ArmMotions, pose
    from skills.steps import run_steps

    motions = ArmMotions(sim.robot, Kinematics())
    target = pose(np.array([0.35, 0.0, 0.30]))
    assert run_steps(sim.robot, [motions.to_pose("over the table", target, "tool0")]).success
    after = attached.pose()
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) > 0.1 and not np.allclose(q, sim.robot.arm.joint_positions())
    np.testing.assert_allclose(np.linalg.inv(attached.link_pose()) @ after, board_mount(board), atol=1e-9)
    frame = sim.robot.camera.capture()
    corners = find_corners(frame.rgb, board)
    assert corners is not None  # the texture is drawn: the tiny renderer shows the chessboard
    # the corners are where the board's true pose projects them
    points = np.c_[board.object_points(), np.ones(len(corners))]
    camera_T_board = np.linalg.inv(frame.world_T_camera) @ after
    p = (camera_T_board @ points.T)[:3]
    uv = ((frame.intrinsics.K @ p)[:2] / p[2]).T
    assert np.abs(uv - corners).max() < 1.0


def test_calibration_recovers_the_camera_pose_from_a_rough_guess(simulation):
    rough = np.eye(4)
    rough[:3, :3] = cv2.Rodrigues(np.radians([2.0, -3.0, 4.0]))[0]
    rough[:3, 3] = [0.02, -0.03, 0.01]
    outcome = calibrate_cell(load_scenario("scenarios/demo.yaml"), poses=10, seed=4, rough_offset=rough)
    assert len(outcome.collection.views) >= 8, outcome.collection.skipped
    assert outcome.position_error_m < 2e-3
    assert math.degrees(outcome.rotation_error_rad) < 0.2
    assert outcome.result.reprojection_rms_px < 0.5


def test_calibrate_command_writes_the_file_the_backend_reads(run_command, tmp_path, capsys):
    out = tmp_path / "calib.yaml"
    assert run_command("calibrate", "scenarios/demo.yaml", "--poses", 8, "--out", out) == 0
    printed = capsys.readouterr().out
    assert "reprojection RMS" in printed and str(out) in printed
    truth = load_scenario("scenarios/demo.yaml").layout().camera.world_T_camera()
    position, angle = _errors(read_calibration(out), truth)
    assert position < 2e-3 and angle < 0.2
    data = yaml.safe_load(out.read_text())
    assert data["board"]["squares"] == [9, 6] and data["residuals"]["views"] >= 6 and "date" in data


def test_calibrate_command_refuses_too_few_poses(tmp_path, capsys):
    out = tmp_path / "calib.yaml"
    assert cli.main(["calibrate", "scenarios/demo.yaml", "--poses", "2", "--out", str(out)]) == 2
    assert "at least 3" in capsys.readouterr().err and not out.exists()


def test_calibrate_on_the_emulated_ur_through_the_real_client(run_command, tmp_path, capsys):
    """The real-cell procedure, dry-run: ur-rtde streams the arm to each pose on the emulated
    controller, the emulated camera sees the board on the flange, the solution is within 2 mm / 0.2 deg."""
    pytest.importorskip("rtde_control")
    out = tmp_path / "calib.yaml"
    assert run_command("calibrate", "scenarios/demo.yaml", "--backend", "ur-emulated", "--poses", 8,
                       "--out", out) == 0
    printed = capsys.readouterr().out
    assert "emulated cell, error against the true camera pose" in printed
    truth = load_scenario("scenarios/demo.yaml").layout().camera.world_T_camera()
    position, angle = _errors(read_calibration(out), truth)
    assert position < 2e-3 and angle < 0.2
