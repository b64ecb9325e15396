"""The push action space: 8 directions x 32 x 32 start cells of the local patch.

Paper, "Paralleled tiny U-Net": the robot pushes from one of 8 directions O_i = i * 45 deg
(i = 0..7) over a fixed distance, half the local patch: ``PUSH_DISTANCE_M`` (~0.077 m) on the table
whatever the camera's resolution (64 image pixels of the default camera at 640 x 480, 32 at
320 x 240).  The network scores every (direction, cell) pair; a flat action index is

    a = direction * cells**2 + row * cells + col        (cells = 32, so 0 <= a < 8192)

with (row, col) the cell in the patch grid (row down, col right).

Direction convention.  Direction i moves the closed fingers (and the object in front of them)
along the world angle ``theta_i = i * pi / 4`` measured in the table plane from world +x toward
world +y (counter-clockwise seen from above): ``push_vector_world(i) = (cos theta_i, sin theta_i)``.
In the image of the cell's camera (robots/layout.py: image top toward +x, image right toward -y)
direction 0 pushes toward the image top, 2 toward the left, 4 toward the bottom, 6 toward the
right: (d_row, d_col) = (-cos theta_i, -sin theta_i).  :func:`push_vector_image` gives the image
direction for any camera looking down at the table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from skills.push import LANDING_OFFSET, LANDING_RADIUS, sweep_height

from .patch import HEIGHT_UNIT_M, PATCH_CELLS, PATCH_SIDE_M, Patch

__all__ = [
    "NUM_ACTIONS",
    "NUM_DIRECTIONS",
    "PUSH_DISTANCE_M",
    "PushAction",
    "action_mask",
    "decode_action",
    "encode_action",
    "epsilon_greedy",
    "push_angle_rad",
    "push_touch_mask",
    "pushes_worth_making",
    "push_distance_m",
    "push_vector_image",
    "push_vector_world",
    "sample_action",
]

NUM_DIRECTIONS = 8
#: Size of the action space of the paper's patch: 8 x 32 x 32.
NUM_ACTIONS = NUM_DIRECTIONS * PATCH_CELLS * PATCH_CELLS
#: The push length on the table, metres: half the patch side (0.0773 m).
PUSH_DISTANCE_M = PATCH_SIDE_M / 2


@dataclass(frozen=True)
class PushAction:
    """One push, decoded from a flat action index.

    Attributes:
        index: the flat action index.
        direction: 0..7, the push direction O_i = i * 45 deg (module docstring).
        patch_rc: the start cell (row, col) in the patch grid.
        image_rc: the push start pixel (row, col) in the full image (centre of the cell); may lie
            outside the image when the patch does (see :func:`action_mask`).
        angle_rad: world angle of the push in the table plane, from +x toward +y, radians.
        distance_px: push length, image pixels (half the patch's side in pixels: depends on the
            camera's resolution).
        distance_m: push length on the table, metres (half the patch's side: does not).
    """

    index: int
    direction: int
    patch_rc: tuple[int, int]
    image_rc: tuple[int, int]
    angle_rad: float
    distance_px: int
    distance_m: float = PUSH_DISTANCE_M


def encode_action(direction: int, row: int, col: int, cells: int = PATCH_CELLS) -> int:
    """Flat index of pushing in ``direction`` from cell (``row``, ``col``) of a ``cells``-wide grid."""
    if not 0 <= direction < NUM_DIRECTIONS:
        raise ValueError(f"push direction {direction} is not in 0..{NUM_DIRECTIONS - 1}")
    if not (0 <= row < cells and 0 <= col < cells):
        raise ValueError(f"cell (row, col) = {(row, col)} is outside the {cells}x{cells} grid")
    return (direction * cells + row) * cells + col


def decode_action(index: int, patch: Patch) -> PushAction:
    """The push of flat ``index`` in ``patch``, with its start pixel in the full image."""
    cells = patch.cells
    if not 0 <= index < NUM_DIRECTIONS * cells * cells:
        raise ValueError(f"action index {index} is not in 0..{NUM_DIRECTIONS * cells * cells - 1}")
    direction, rest = divmod(int(index), cells * cells)
    row, col = divmod(rest, cells)
    image_row, image_col = patch.cell_center_rc(row, col)
    return PushAction(
        index=int(index),
        direction=direction,
        patch_rc=(row, col),
        image_rc=(image_row, image_col),
        angle_rad=push_angle_rad(direction),
        distance_px=patch.size_px // 2,
        distance_m=patch.side_m / 2,
    )


def action_mask(patch: Patch) -> np.ndarray:
    """bool (8 * cells**2,): True for the actions whose start pixel lies inside the image."""
    return np.tile(patch.valid_cells().ravel(), NUM_DIRECTIONS)


#: Height above the table (m) from which a patch cell counts as occupied by an object (sensor noise is below it).
OCCUPIED_HEIGHT_M = 0.01
#: Cells (4.8 mm each: the patch is in metres) the closed fingers reach to either side of the push line.
FINGER_REACH_CELLS = 2


def push_touch_mask(patch: Patch, world_T_camera: np.ndarray, min_height_m: float = OCCUPIED_HEIGHT_M,
                    reach_cells: int = FINGER_REACH_CELLS) -> np.ndarray:
    """bool (8 * cells**2,): True for the pushes that can touch something the patch shows.

    A push (:mod:`skills.push`) lands the closed fingers ``LANDING_OFFSET`` behind its start cell,
    at :func:`~skills.push.sweep_height` over whatever stands within ``LANDING_RADIUS`` of that
    point, and sweeps them from the start over half the patch (``cells / 2`` cells) along
    :func:`push_vector_image`.  It can touch something when a cell within ``reach_cells`` of that path
    stands higher than both the sweep and ``min_height_m`` above the table (the patch's height
    channel, in units of ``HEIGHT_UNIT_M``): a push that lands on top of a packed mass passes over it.
    Cells outside the patch count as empty table (the patch is all the observation shows).
    ``world_T_camera``: the pose of the camera the patch's frame came from.
    """
    cells = patch.cells
    height = np.maximum(patch.observation[3] * HEIGHT_UNIT_M, 0.0).astype(np.float32)
    side = 2 * reach_cells + 1
    reached = cv2.dilate(height, np.ones((side, side), np.uint8))  # tallest within the fingers' reach
    radius = max(1, int(round(LANDING_RADIUS / patch.cell_m)))
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1,) * 2)
    under_landing = cv2.dilate(height, disk)  # tallest within LANDING_RADIUS of each cell
    behind = LANDING_OFFSET / patch.cell_m
    steps = cells // 2
    rows, cols = np.mgrid[0:cells, 0:cells]
    masks = []
    for direction in range(NUM_DIRECTIONS):
        d_row, d_col = push_vector_image(direction, world_T_camera)
        land_r, land_c = np.rint(rows - behind * d_row).astype(int), np.rint(cols - behind * d_col).astype(int)
        inside = (land_r >= 0) & (land_r < cells) & (land_c >= 0) & (land_c < cells)
        landing = np.zeros((cells, cells), np.float32)
        landing[inside] = under_landing[land_r[inside], land_c[inside]]
        tallest_on_path = np.zeros((cells, cells), np.float32)
        for t in range(steps + 1):
            r, c = np.rint(rows + t * d_row).astype(int), np.rint(cols + t * d_col).astype(int)
            inside = (r >= 0) & (r < cells) & (c >= 0) & (c < cells)
            tallest_on_path[inside] = np.maximum(tallest_on_path[inside], reached[r[inside], c[inside]])
        masks.append((tallest_on_path > np.maximum(min_height_m, sweep_height(landing))).ravel())
    return np.concatenate(masks)


def pushes_worth_making(patch: Patch, world_T_camera: np.ndarray) -> np.ndarray:
    """bool (8 * cells**2,): the pushes a learned policy chooses among, in training and in the cell.

    Those that start inside the image (:func:`action_mask`) and can touch something
    (:func:`push_touch_mask`); when none can touch anything, all those starting inside the image.
    The Q-network is trained only on these, so its values elsewhere mean nothing.
    """
    inside = action_mask(patch)
    touching = inside & push_touch_mask(patch, world_T_camera)
    return touching if touching.any() else inside


def push_angle_rad(direction: int) -> float:
    """World angle of ``direction``, radians in [0, 2 pi), from world +x toward +y."""
    if not 0 <= direction < NUM_DIRECTIONS:
        raise ValueError(f"push direction {direction} is not in 0..{NUM_DIRECTIONS - 1}")
    return direction * 2.0 * math.pi / NUM_DIRECTIONS


def push_vector_world(direction: int) -> tuple[float, float]:
    """Unit (dx, dy) of ``direction`` in the world table plane."""
    angle = push_angle_rad(direction)
    return math.cos(angle), math.sin(angle)


def push_vector_image(direction: int, world_T_camera: np.ndarray) -> tuple[float, float]:
    """Unit (d_row, d_col) of ``direction`` in the image of a camera looking down at the table.

    Exact for an optical axis perpendicular to the table; for a tilted camera it is the direction
    at the image centre.
    """
    dx, dy = push_vector_world(direction)
    d_camera = world_T_camera[:3, :3].T @ np.array([dx, dy, 0.0])
    d_image = np.array([d_camera[1], d_camera[0]])  # optical y is image down, x is image right
    norm = float(np.linalg.norm(d_image))
    if norm < 1e-9:
        raise ValueError("the camera looks along the table plane; push directions have no image")
    return float(d_image[0] / norm), float(d_image[1] / norm)


def push_distance_m(action: PushAction) -> float:
    """The push length of ``action`` on the table, metres: half its patch's side (``PUSH_DISTANCE_M``,
    0.077 m, for every camera resolution and mount height)."""
    return float(action.distance_m)


def sample_action(allowed: np.ndarray, rng: np.random.Generator) -> int:
    """A uniformly random index among the ``allowed`` actions (bool, one entry per action)."""
    candidates = np.flatnonzero(allowed)
    if candidates.size == 0:
        raise ValueError("no push action is allowed")
    return int(candidates[rng.integers(candidates.size)])


def epsilon_greedy(
    q_values: np.ndarray, epsilon: float, rng: np.random.Generator, allowed: np.ndarray | None = None
) -> int:
    """With probability ``epsilon`` a random action, else the argmax of ``q_values`` (n_actions,).

    ``allowed`` (bool, n_actions; default all) restricts both choices.  Each call draws one
    ``rng.random()``, and one more number when it explores.
    """
    if allowed is None:
        allowed = np.ones(q_values.shape, bool)
    if rng.random() < epsilon:
        return sample_action(allowed, rng)
    if not allowed.any():
        raise ValueError("no push action is allowed")
    return int(np.argmax(np.where(allowed, q_values, -np.inf)))
