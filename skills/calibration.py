"""Camera-to-robot (eye-to-hand) calibration from views of a chessboard carried by the flange.

The camera is fixed in the cell and a chessboard is fixed to ``tool0``.  Each view pairs the
flange's pose in the arm's base frame (forward kinematics of the measured joints) with the
board's inner corners found in the colour image.  Two poses are unknown and constant: the camera
in the base frame (``base_T_camera``, what the cell needs) and the board on the flange
(``tool_T_board``, which nobody has to measure).  For view i::

    camera_T_board_i = inverse(base_T_camera) @ base_T_tool_i @ tool_T_board

:func:`solve_eye_to_hand` gets a first estimate from OpenCV's ``cv2.calibrateRobotWorldHandEye``
(its AX = ZB with A = board_T_camera_i from ``solvePnP``, B = tool_T_base_i; X = camera_T_base,
Z = board_T_tool), then refines both poses by Levenberg-Marquardt on the reprojection error of
every corner of every view (the maximum-likelihood estimate for pixel noise), and reports the
residuals: reprojection RMS and maximum in pixels, and the per-view disagreement of the PnP pose
with the solved chain (board centre position, metres, and rotation, radians).

Conditioning: views must rotate the board about at least two different axes (tilts of 15-30
degrees in varied directions) and move it through the field of view; pure translations leave the
problem unsolvable.  The camera is treated as a pinhole of intrinsics K without distortion (the
interface's model); a lens with strong distortion should be undistorted first.

The board frame is the one :mod:`robots.pybullet.board` prints: origin at the board image's
top-left corner, x along its columns, y along its rows, the printed face looking along -z.
:meth:`Chessboard.image` draws black cells where (row + column) is even, so the cell diagonally
before the first inner corner is black; with one even and one odd number of squares the board has
no 180-degree symmetry, and :func:`find_corners` uses that cell to order the corners the same way
in every view.
"""

from __future__ import annotations

import datetime
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml

from robots.interface import CameraIntrinsics
from skills.weights import atomic_write

__all__ = [
    "BoardView",
    "CalibrationError",
    "CalibrationResult",
    "Chessboard",
    "find_corners",
    "read_calibration",
    "solve_eye_to_hand",
    "write_calibration",
]


class CalibrationError(ValueError):
    """The views cannot give a calibration (too few, degenerate motions, unreadable file)."""


@dataclass(frozen=True)
class Chessboard:
    """A printed chessboard.

    Attributes:
        squares: (columns, rows) of squares; one must be even and the other odd.
        square: side of a square, metres.
        margin: white border around the squares, in squares.
    """

    squares: tuple[int, int] = (9, 6)
    square: float = 0.016
    margin: int = 1

    def __post_init__(self) -> None:
        cols, rows = self.squares
        if min(cols, rows) < 3 or (cols + rows) % 2 == 0:
            raise ValueError(f"chessboard of {cols} x {rows} squares: need at least 3 each, one even and one odd "
                             "(else it looks the same turned by 180 degrees)")
        if self.square <= 0 or self.margin < 1:
            raise ValueError(f"chessboard square {self.square} m, margin {self.margin}: need square > 0, margin >= 1")

    @property
    def inner_corners(self) -> tuple[int, int]:
        """(per row, rows) of inner corners, OpenCV's ``patternSize``."""
        return self.squares[0] - 1, self.squares[1] - 1

    @property
    def size(self) -> tuple[float, float]:
        """(width along x, height along y) of the whole board with its margin, metres."""
        return ((self.squares[0] + 2 * self.margin) * self.square, (self.squares[1] + 2 * self.margin) * self.square)

    def object_points(self) -> np.ndarray:
        """(N, 3) board-frame positions (m) of the inner corners, row by row as :func:`find_corners` orders them."""
        nx, ny = self.inner_corners
        j, i = np.meshgrid(np.arange(nx), np.arange(ny))
        offset = self.margin + 1
        return np.c_[(j.ravel() + offset) * self.square, (i.ravel() + offset) * self.square, np.zeros(nx * ny)]

    def centre(self) -> np.ndarray:
        """Board-frame position (3,) of the centre of the inner corners, metres."""
        return self.object_points().mean(axis=0)

    def image(self, pixels_per_square: int = 64) -> np.ndarray:
        """uint8 grey image of the board (black 0, white 255), ``pixels_per_square`` per square."""
        cols, rows = self.squares
        m, p = self.margin, pixels_per_square
        img = np.full(((rows + 2 * m) * p, (cols + 2 * m) * p), 255, np.uint8)
        for r in range(rows):
            for c in range(cols):
                if (r + c) % 2 == 0:
                    img[(r + m) * p:(r + m + 1) * p, (c + m) * p:(c + m + 1) * p] = 0
        return img

    def to_dict(self) -> dict:
        return {"type": "chessboard", "squares": list(self.squares), "square_m": self.square, "margin": self.margin}


def find_corners(rgb: np.ndarray, board: Chessboard) -> np.ndarray | None:
    """(N, 2) float pixel positions (x = column, y = row, OpenCV's order) of the board's inner
    corners in an RGB image, refined to sub-pixel, ordered as :meth:`Chessboard.object_points`;
    None when the whole board is not found."""
    grey = cv2.cvtColor(np.ascontiguousarray(rgb, np.uint8), cv2.COLOR_RGB2GRAY)
    pattern = board.inner_corners
    found, corners = cv2.findChessboardCorners(grey, pattern, flags=cv2.CALIB_CB_ADAPTIVE_THRESH
                                               | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not found:
        return None
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    corners = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1), criteria).reshape(pattern[1], pattern[0], 2)
    # Seen from the front, the board's x (along a row) then y (down the rows) turn clockwise in the
    # image (x right, y down): a mirrored ordering reverses each row.
    ax, ay = corners[0, 1] - corners[0, 0], corners[1, 0] - corners[0, 0]
    if ax[0] * ay[1] - ax[1] * ay[0] < 0:
        corners = corners[:, ::-1]
        ax, ay = corners[0, 1] - corners[0, 0], corners[1, 0] - corners[0, 0]
    # the cell diagonally before the first corner is black; its neighbour along x is white
    before = _sample(grey, corners[0, 0] - ax / 2 - ay / 2)
    beside = _sample(grey, corners[0, 0] + ax / 2 - ay / 2)
    if before > beside:
        corners = corners[::-1, ::-1]
    return corners.reshape(-1, 2).astype(np.float64)


def _sample(grey: np.ndarray, xy: np.ndarray) -> float:
    """Mean grey level of the 3 x 3 pixels around image point ``xy`` (clamped to the image)."""
    col = int(np.clip(round(float(xy[0])), 1, grey.shape[1] - 2))
    row = int(np.clip(round(float(xy[1])), 1, grey.shape[0] - 2))
    return float(grey[row - 1:row + 2, col - 1:col + 2].mean())


@dataclass(frozen=True)
class BoardView:
    """One calibration view: the flange pose (4x4, base frame, m) and the board's corners (N, 2) px."""

    base_T_tool: np.ndarray
    corners: np.ndarray


@dataclass(frozen=True)
class CalibrationResult:
    """A solved eye-to-hand calibration.

    Attributes:
        base_T_camera: 4x4 pose of the camera's optical frame in the arm's base frame.
        tool_T_board: 4x4 pose of the board on the flange (a by-product).
        views: how many views were used.
        reprojection_rms_px, reprojection_max_px: corner reprojection error of the solution, pixels.
        position_rms_m, rotation_rms_rad: RMS over views of the disagreement between each view's own
            PnP pose of the board and the solved chain (board centre, metres; rotation angle, radians).
    """

    base_T_camera: np.ndarray
    tool_T_board: np.ndarray
    views: int
    reprojection_rms_px: float
    reprojection_max_px: float
    position_rms_m: float
    rotation_rms_rad: float

    def summary(self) -> str:
        """One line of the residuals, for people."""
        return (f"{self.views} views: reprojection RMS {self.reprojection_rms_px:.3f} px (max "
                f"{self.reprojection_max_px:.3f} px), per-view pose residual RMS {self.position_rms_m * 1000:.2f} mm, "
                f"{math.degrees(self.rotation_rms_rad):.3f} deg")


#: The fewest views the eye-to-hand solution takes.
MIN_VIEWS = 3


def solve_eye_to_hand(views: Sequence[BoardView], board: Chessboard, intrinsics: CameraIntrinsics) -> CalibrationResult:
    """Solve for the camera in the base frame (and the board on the flange) from ``views``.

    Raises CalibrationError with fewer than :data:`MIN_VIEWS` views or when the flange rotations span
    less than two axes."""
    if len(views) < MIN_VIEWS:
        raise CalibrationError(f"{len(views)} usable views: the eye-to-hand calibration needs at least {MIN_VIEWS}")
    K = np.asarray(intrinsics.K, float)
    objects = board.object_points()
    base_T_tool = [np.asarray(v.base_T_tool, float) for v in views]
    corners = [np.asarray(v.corners, float).reshape(-1, 2) for v in views]
    _check_rotations(base_T_tool)
    camera_T_board = [_pnp(objects, c, K) for c in corners]

    board_T_camera = [_inverse(t) for t in camera_T_board]
    tool_T_base = [_inverse(t) for t in base_T_tool]
    r_x, t_x, r_z, t_z = cv2.calibrateRobotWorldHandEye(
        [t[:3, :3] for t in board_T_camera], [t[:3, 3:4] for t in board_T_camera],
        [t[:3, :3] for t in tool_T_base], [t[:3, 3:4] for t in tool_T_base])
    base_T_camera = _inverse(_matrix(r_x, t_x))  # X = camera_T_base
    tool_T_board = _inverse(_matrix(r_z, t_z))  # Z = board_T_tool

    base_T_camera, tool_T_board = _refine(base_T_camera, tool_T_board, base_T_tool, corners, objects, K)
    residuals = _reprojection(base_T_camera, tool_T_board, base_T_tool, corners, objects, K)
    errors = np.linalg.norm(residuals.reshape(-1, 2), axis=1)
    centre = np.r_[board.centre(), 1.0]
    positions, angles = [], []
    for measured, tool in zip(camera_T_board, base_T_tool, strict=True):
        predicted = _inverse(base_T_camera) @ tool @ tool_T_board
        positions.append(np.linalg.norm((measured @ centre - predicted @ centre)[:3]))
        angles.append(_angle(measured[:3, :3].T @ predicted[:3, :3]))
    return CalibrationResult(
        base_T_camera=base_T_camera, tool_T_board=tool_T_board, views=len(views),
        reprojection_rms_px=float(np.sqrt(np.mean(errors ** 2))), reprojection_max_px=float(errors.max()),
        position_rms_m=float(np.sqrt(np.mean(np.square(positions)))),
        rotation_rms_rad=float(np.sqrt(np.mean(np.square(angles)))),
    )


def _check_rotations(base_T_tool: Sequence[np.ndarray]) -> None:
    """The relative flange rotations must turn about at least two distinct axes."""
    axes = []
    for a, b in zip(base_T_tool[:-1], base_T_tool[1:], strict=True):
        rvec, _ = cv2.Rodrigues(a[:3, :3].T @ b[:3, :3])
        if np.linalg.norm(rvec) > math.radians(2.0):
            axes.append(rvec.ravel() / np.linalg.norm(rvec))
    if len(axes) < 2 or np.linalg.matrix_rank(np.array(axes), tol=math.sin(math.radians(5.0))) < 2:
        raise CalibrationError("the views do not rotate the board about two different axes: tilt the flange "
                               "15-30 degrees in varied directions between views")


def _pnp(objects: np.ndarray, corners: np.ndarray, K: np.ndarray) -> np.ndarray:
    ok, rvec, tvec = cv2.solvePnP(objects, corners, K, None, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise CalibrationError("solvePnP found no board pose for a view")
    rvec, tvec = cv2.solvePnPRefineLM(objects, corners, K, None, rvec, tvec)
    return _matrix(cv2.Rodrigues(rvec)[0], tvec)


def _matrix(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = np.asarray(translation, float).ravel()
    return t


def _inverse(t: np.ndarray) -> np.ndarray:
    inv = np.eye(4)
    inv[:3, :3] = t[:3, :3].T
    inv[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return inv


def _angle(rotation: np.ndarray) -> float:
    """Rotation angle (rad) of a 3x3 rotation."""
    return float(np.arccos(np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)))


def _perturbed(t: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """``t`` moved by a small local increment (rotation vector rad, translation m) in its own frame."""
    return t @ _matrix(cv2.Rodrigues(np.asarray(delta[:3], float))[0], delta[3:])


def _reprojection(base_T_camera, tool_T_board, base_T_tool, corners, objects, K) -> np.ndarray:
    """Stacked (projected - detected) pixel residuals of every corner of every view."""
    camera_T_base = _inverse(base_T_camera)
    points = np.c_[objects, np.ones(len(objects))]
    out = []
    for tool, detected in zip(base_T_tool, corners, strict=True):
        p = (camera_T_base @ tool @ tool_T_board @ points.T)[:3]
        uv = (K @ p)[:2] / p[2]
        out.append((uv.T - detected).ravel())
    return np.concatenate(out)


def _refine(base_T_camera, tool_T_board, base_T_tool, corners, objects, K, iterations: int = 30):
    """Levenberg-Marquardt on the reprojection error over both poses (local increments, numeric Jacobian)."""
    def residual(x, bc, tb):
        return _reprojection(_perturbed(bc, x[:6]), _perturbed(tb, x[6:]), base_T_tool, corners, objects, K)

    r = residual(np.zeros(12), base_T_camera, tool_T_board)
    cost, damping, eps = float(r @ r), 1e-3, 1e-7
    for _ in range(iterations):
        J = np.empty((len(r), 12))
        for k in range(12):
            step = np.zeros(12)
            step[k] = eps
            J[:, k] = (residual(step, base_T_camera, tool_T_board) - r) / eps
        A, g = J.T @ J, J.T @ r
        improved = False
        while damping < 1e8:
            dx = -np.linalg.solve(A + damping * np.diag(np.diag(A) + 1e-12), g)
            bc, tb = _perturbed(base_T_camera, dx[:6]), _perturbed(tool_T_board, dx[6:])
            r_new = residual(np.zeros(12), bc, tb)
            if float(r_new @ r_new) < cost:
                base_T_camera, tool_T_board, r = bc, tb, r_new
                previous, cost = cost, float(r_new @ r_new)
                damping = max(damping / 10, 1e-9)
                improved = True
                break
            damping *= 10
        if not improved or previous - cost < 1e-12 * max(previous, 1.0):
            break
    return base_T_camera, tool_T_board


def write_calibration(path: str | Path, result: CalibrationResult, world_T_base: np.ndarray, board: Chessboard,
                      intrinsics: CameraIntrinsics, when: datetime.datetime | None = None) -> Path:
    """Write the calibration file (YAML) atomically: ``world_T_camera`` (4x4, what a backend reads),
    ``base_T_camera``, ``tool_T_board``, ``residuals``, ``date`` (ISO 8601, UTC), ``board`` and ``camera``."""
    world_T_camera = np.asarray(world_T_base, float) @ result.base_T_camera
    data = {
        "world_T_camera": _rows(world_T_camera),
        "base_T_camera": _rows(result.base_T_camera),
        "tool_T_board": _rows(result.tool_T_board),
        "residuals": {
            "views": result.views,
            "reprojection_rms_px": round(result.reprojection_rms_px, 4),
            "reprojection_max_px": round(result.reprojection_max_px, 4),
            "position_rms_mm": round(result.position_rms_m * 1000, 4),
            "rotation_rms_deg": round(math.degrees(result.rotation_rms_rad), 5),
        },
        "date": (when or datetime.datetime.now(datetime.timezone.utc)).isoformat(timespec="seconds"),
        "board": board.to_dict(),
        "camera": {"width": intrinsics.width, "height": intrinsics.height, "K": _rows(intrinsics.K)},
    }
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None).encode()  # matrices: a row a line
    atomic_write(path, lambda f: f.write(text))
    return Path(path)


def read_calibration(path: str | Path) -> np.ndarray:
    """``world_T_camera`` (4x4) of a calibration file; CalibrationError naming the file and key otherwise."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as error:
        raise CalibrationError(f"{path}: cannot read the calibration file: {error}") from None
    value = data.get("world_T_camera") if isinstance(data, dict) else None
    try:
        t = np.array(value, dtype=float)
    except (TypeError, ValueError):
        t = np.zeros(0)
    if t.shape != (4, 4) or not np.allclose(t[3], [0, 0, 0, 1]) or not np.allclose(t[:3, :3] @ t[:3, :3].T, np.eye(3),
                                                                                   atol=1e-6):
        raise CalibrationError(f"{path}: world_T_camera: expected a 4x4 rigid transform (rows of 4 numbers)")
    return t


def _rows(m: np.ndarray) -> list[list[float]]:
    return [[float(round(v, 9)) for v in row] for row in np.asarray(m, float)]
