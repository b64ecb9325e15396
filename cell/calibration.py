"""Camera-to-robot calibration (``pickcell calibrate``): where the camera is, from views of a chessboard on the flange.

The arm carries a chessboard fixed to ``tool0`` through N poses in front of the camera; at each
it stops, the camera takes a picture, and the board's corners are found (views where the whole
board is not seen are skipped and counted).  :func:`skills.calibration.solve_eye_to_hand` solves
for the camera in the base frame; the calibration file (YAML: ``world_T_camera``, residuals,
date, board) is written atomically and the residuals are printed.

Poses (:func:`calibration_poses`): the board's centre is put 0.32-0.45 m in front of the camera's
rough pose and up to 6 cm off its axis, facing it, turned up to 40 degrees about the view axis and
tilted 15-30 degrees about an axis of random direction; the flange follows from the board's mount.
The rough pose is the cell file's camera mount: a few centimetres and degrees off do not matter,
only the board staying in view.  All choices come from one seeded generator.

In the simulated cell the board is a textured rectangle fixed 0.15 m beside the flange (along
tool0's x, printed face toward -z of tool0, i.e. up when the hand points down: clear of the wrist
and of the hand below it), and the true camera pose is known, so the command also prints the
error of the solution.  ``--backend ur-emulated`` runs the same collection through the real
``ur-rtde`` client against the emulated controller (the board is drawn in the camera's replica of
the scene), the true pose still known.  ``--backend ur`` runs it on a real cell: mount the board
on the flange as :data:`BOARD_CENTRE_IN_TOOL` says (about 0.15 m beside it along tool0's x,
printed face along tool0's -z; its exact pose on the flange is solved, not measured), keep the
table clear, and the arm moves to the seeded poses inside the workspace box (a pose outside it
is refused and skipped).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cell.backends import backend, build_backend
from robots.interface import CameraIntrinsics, Robot
from robots.layout import CellLayout
from skills.calibration import (
    BoardView,
    CalibrationResult,
    Chessboard,
    find_corners,
    solve_eye_to_hand,
)
from skills.kinematics import Kinematics
from skills.motion import ArmMotions
from skills.steps import run_steps

#: The board's centre in tool0 (m): beside the flange along x, 5 mm toward the wrist.
BOARD_CENTRE_IN_TOOL = np.array([0.15, 0.0, -0.005])
#: Seconds the arm rests at a pose before the picture (lets it settle).
SETTLE_S = 0.3


def board_mount(board: Chessboard, centre_in_tool: np.ndarray = BOARD_CENTRE_IN_TOOL) -> np.ndarray:
    """tool0_T_board (4x4) of a board parallel to the flange with its corner centre at ``centre_in_tool``
    (board x, y, z along tool0's: the printed face looks along tool0's -z)."""
    t = np.eye(4)
    t[:3, 3] = np.asarray(centre_in_tool, float) - board.centre()
    return t


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def calibration_poses(n: int, base_T_camera_rough: np.ndarray, tool_T_board: np.ndarray, board: Chessboard,
                      rng: np.random.Generator, distance: tuple[float, float] = (0.32, 0.45),
                      off_axis: float = 0.06, yaw: float = math.radians(40.0),
                      tilt: tuple[float, float] = (math.radians(15.0), math.radians(30.0))) -> list[np.ndarray]:
    """``n`` flange targets base_T_tool (4x4) that show the board to the camera (see the module doc).

    The board faces the camera when tool0's z is the camera's optical z (looking away from it) and
    tool0's x its image up (-y); each pose then turns by a yaw in [-``yaw``, ``yaw``] about that
    axis and tilts by an angle in ``tilt`` (rad) about a horizontal axis of the board at a uniform
    random direction.
    """
    cam = np.asarray(base_T_camera_rough, float)
    facing = np.column_stack((-cam[:3, 1], cam[:3, 0], cam[:3, 2]))
    board_centre = np.r_[board.centre(), 1.0]
    targets = []
    for _ in range(n):
        d = rng.uniform(*distance)
        lateral = rng.uniform(-off_axis, off_axis, size=2)
        centre = cam[:3, 3] + d * cam[:3, 2] + lateral[0] * cam[:3, 0] + lateral[1] * cam[:3, 1]
        direction = rng.uniform(0.0, 2 * math.pi)
        rotation = (facing @ _rotation([0.0, 0.0, 1.0], rng.uniform(-yaw, yaw))
                    @ _rotation([math.cos(direction), math.sin(direction), 0.0], rng.uniform(*tilt)))
        tool = np.eye(4)
        tool[:3, :3] = rotation
        tool[:3, 3] = centre - (rotation @ (tool_T_board @ board_centre)[:3])
        targets.append(tool)
    return targets


@dataclass(frozen=True)
class Collection:
    """The views taken, and the poses skipped with why."""

    views: list[BoardView]
    skipped: list[str]


def collect_views(robot: Robot, kinematics: Kinematics, board: Chessboard, targets: Sequence[np.ndarray],
                  settle: float = SETTLE_S) -> Collection:
    """Move through ``targets`` (base_T_tool) and take a view at each; unreachable poses and pictures
    without the whole board are skipped.  The flange pose of a view is the forward kinematics of the
    joints measured at the picture."""
    motions = ArmMotions(robot, kinematics)
    views, skipped = [], []
    for i, target in enumerate(targets, 1):
        report = run_steps(robot, [motions.to_pose(f"calibration pose {i}", target, "tool0")])
        if not report.success:  # unreachable (the planner's reason) or stopped on the way
            skipped.append(report.message)
            continue
        robot.clock.advance(settle)
        frame = robot.camera.capture()
        corners = find_corners(frame.rgb, board)
        if corners is None:
            skipped.append(f"pose {i}: the whole board is not in the picture")
            continue
        views.append(BoardView(kinematics.fk(robot.arm.joint_positions(), "tool0"), corners))
    return Collection(views, skipped)


@dataclass(frozen=True)
class CalibrationOutcome:
    """The outcome of a calibration: the solution, the pose it gives, and the pose to compare it
    with -- the camera's true pose where the backend knows it (``truth_known``), else the layout's
    nominal mount."""

    result: CalibrationResult
    world_T_camera: np.ndarray
    true_world_T_camera: np.ndarray
    collection: Collection
    world_T_base: np.ndarray
    intrinsics: CameraIntrinsics
    truth_known: bool

    @property
    def position_error_m(self) -> float:
        return float(np.linalg.norm(self.world_T_camera[:3, 3] - self.true_world_T_camera[:3, 3]))

    @property
    def rotation_error_rad(self) -> float:
        r = self.true_world_T_camera[:3, :3].T @ self.world_T_camera[:3, :3]
        return float(np.arccos(np.clip((np.trace(r) - 1) / 2, -1.0, 1.0)))


def calibrate_robot(robot: Robot, layout: CellLayout, board: Chessboard, poses: int, seed: int = 0,
                    rough_offset: np.ndarray | None = None,
                    true_world_T_camera: np.ndarray | None = None) -> CalibrationOutcome:
    """Collect ``poses`` views of ``board`` (mounted as :func:`board_mount` says) with ``robot`` and solve.

    The targets are planned from the layout's camera mount (moved by ``rough_offset``, 4x4, if
    given); ``true_world_T_camera`` is the truth to compare with where one is known (simulation,
    emulation), else the layout's mount is reported in its place."""
    tool_T_board = board_mount(board)
    nominal = layout.camera.world_T_camera()
    base_T_world = np.linalg.inv(robot.world_T_base)
    rough = base_T_world @ nominal @ (np.eye(4) if rough_offset is None else rough_offset)
    targets = calibration_poses(poses, rough, tool_T_board, board, np.random.default_rng(seed))
    collection = collect_views(robot, Kinematics(), board, targets)
    result = solve_eye_to_hand(collection.views, board, robot.camera.intrinsics)
    return CalibrationOutcome(result, robot.world_T_base @ result.base_T_camera,
                              nominal if true_world_T_camera is None else true_world_T_camera, collection,
                              robot.world_T_base.copy(), robot.camera.intrinsics, true_world_T_camera is not None)


def calibrate_cell(scenario: Any, poses: int, seed: int = 0, board: Chessboard | None = None,
                   rough_offset: np.ndarray | None = None) -> CalibrationOutcome:
    """Calibrate the scenario's cell on its backend (``scenario.backend``): the backend shows the
    board to its camera (drawn in a simulated camera's view, or mounted by hand on a real cell) and
    says the camera's true pose where it knows it (``cell.backends.Backend.show_board``).

    ``rough_offset`` (4x4) moves the rough camera pose the targets are planned from (default: none)."""
    board = board or Chessboard()
    layout = scenario.layout()
    plugin = backend(scenario.backend.kind)
    parts = build_backend(scenario, seed, calibrating=True)
    try:
        truth = None
        if plugin.show_board is not None:
            truth = plugin.show_board(parts, layout, board.image(), board.size, board_mount(board))
        return calibrate_robot(parts.robot, layout, board, poses, seed, rough_offset, truth)
    finally:
        parts.closer()
