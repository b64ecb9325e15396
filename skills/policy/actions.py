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

from skills.push import EDGE_MARGIN, END_MARGIN, LANDING_OFFSET, LANDING_RADIUS, MIN_PUSH, sweep_height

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
    "push_keeps_inside_mask",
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
    heights = _patch_heights(patch, reach_cells)
    return np.concatenate([np.isfinite(_first_contact(patch, heights, world_T_camera, direction, patch.cells // 2,
                                                      min_height_m)[0]).ravel()
                           for direction in range(NUM_DIRECTIONS)])


def _patch_heights(patch: Patch, reach_cells: int) -> tuple[np.ndarray, np.ndarray]:
    """(the tallest height within ``reach_cells`` of each cell, the tallest within LANDING_RADIUS of
    each), m above the table, float32 (cells, cells)."""
    height = np.maximum(patch.observation[3] * HEIGHT_UNIT_M, 0.0).astype(np.float32)
    side = 2 * reach_cells + 1
    reached = cv2.dilate(height, np.ones((side, side), np.uint8))
    radius = max(1, int(round(LANDING_RADIUS / patch.cell_m)))
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1,) * 2)
    return reached, cv2.dilate(height, disk)


def _first_contact(patch: Patch, heights: tuple[np.ndarray, np.ndarray], world_T_camera: np.ndarray, direction: int,
                   steps: int | np.ndarray, min_height_m: float, ahead: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Where the sweep of ``direction`` from each start cell first meets something, and where that
    something ends ahead of it: (contact, end), float (cells, cells), in cells along the push from
    its start (inf: no contact within ``steps`` cells -- an int, or one per start cell).  ``heights``:
    :func:`_patch_heights` of the patch.  The contact is the first cell of the path (the fingers'
    band) that stands
    higher than the sweep (:func:`~skills.push.sweep_height` over the landing) and ``min_height_m``;
    the end, the first cell after it, at most ``ahead`` cells past ``steps``, where the band holds
    nothing above ``min_height_m`` (only looked for with ``ahead`` > 0; inf otherwise)."""
    cells = patch.cells
    reached, under_landing = heights
    d_row, d_col = push_vector_image(direction, world_T_camera)
    rows, cols = np.mgrid[0:cells, 0:cells]
    behind = LANDING_OFFSET / patch.cell_m
    land_r, land_c = np.rint(rows - behind * d_row).astype(int), np.rint(cols - behind * d_col).astype(int)
    inside = (land_r >= 0) & (land_r < cells) & (land_c >= 0) & (land_c < cells)
    landing = np.zeros((cells, cells), np.float32)
    landing[inside] = under_landing[land_r[inside], land_c[inside]]
    level = np.maximum(min_height_m, sweep_height(landing))
    steps = np.broadcast_to(np.asarray(steps, float), (cells, cells))
    contact = np.full((cells, cells), np.inf)
    end = np.full((cells, cells), np.inf)
    last = int(np.ceil(steps.max())) + (ahead if ahead > 0 else 0)
    for t in range(last + 1):
        r, c = np.rint(rows + t * d_row).astype(int), np.rint(cols + t * d_col).astype(int)
        inside = (r >= 0) & (r < cells) & (c >= 0) & (c < cells)
        here = np.zeros((cells, cells), np.float32)
        here[inside] = reached[r[inside], c[inside]]
        contact[np.isinf(contact) & (here > level) & (t <= steps)] = t
        if ahead > 0:
            end[np.isfinite(contact) & np.isinf(end) & (here <= min_height_m)] = t
    if ahead > 0:
        end[np.isfinite(contact) & np.isinf(end)] = last + 1
    return contact, end


#: How far (m) a struck object goes on past where the fingers stop: the sweep runs at the arm's
#: Cartesian speed, and a 5 cm cube struck by it slides on by about 5 cm.
SLIDE_M = 0.05


def push_keeps_inside_mask(patch: Patch, world_T_camera: np.ndarray, workspace: tuple[np.ndarray, np.ndarray],
                           min_height_m: float = OCCUPIED_HEIGHT_M, reach_cells: int = FINGER_REACH_CELLS
                           ) -> np.ndarray:
    """bool (8 * cells**2,): False for the pushes that would carry something past the workspace's edge.

    Each push is planned as :func:`skills.push.plan_push` plans it: its start (the cell's point on
    the table, ``patch.table_xy``) clipped into the workspace less ``EDGE_MARGIN``, its end clipped
    to the workspace less ``END_MARGIN`` (a push left shorter than ``MIN_PUSH`` is refused: not worth
    making either).  What the sweep first meets (:func:`push_touch_mask`'s contact) is carried to the
    sweep's end, and whatever stands touching it ahead along the push with it (the patch's occupied
    cells, contiguous from the contact on), so their front ends up at the sweep's end plus their
    depth from the contact; it then slides on by ``SLIDE_M``.  A push keeps everything inside when
    that point lies inside ``workspace`` ((x_min, y_min), (x_max, y_max), m) or it touches nothing.
    Cells beyond the patch count as empty table (the patch is all the observation shows), so the
    carried depth is at most what the patch holds.
    """
    if patch.table_xy is None:
        raise ValueError("the patch has no table positions (table_xy): cut it with extract_patch")
    lo, hi = (np.asarray(b, float) for b in workspace)
    start_lo, start_hi = lo + EDGE_MARGIN, hi - EDGE_MARGIN
    end_lo, end_hi = lo + END_MARGIN, hi - END_MARGIN
    start = np.clip(patch.table_xy, start_lo, start_hi)
    heights = _patch_heights(patch, reach_cells)
    masks = []
    for direction in range(NUM_DIRECTIONS):
        v = np.array(push_vector_world(direction))
        end = np.clip(start + patch.side_m / 2 * v, end_lo, end_hi)
        length = (end - start) @ v
        contact, ahead_end = _first_contact(patch, heights, world_T_camera, direction,
                                            np.maximum(length, 0.0) / patch.cell_m, min_height_m, ahead=patch.cells)
        touches = np.isfinite(contact)
        depth = np.subtract(ahead_end, contact, out=np.zeros_like(contact), where=touches) * patch.cell_m
        front = start + (length + depth + SLIDE_M)[..., None] * v
        inside = np.all((front >= lo) & (front <= hi), axis=-1)
        masks.append(((length >= MIN_PUSH) & (inside | ~touches)).ravel())
    return np.concatenate(masks)


def pushes_worth_making(patch: Patch, world_T_camera: np.ndarray,
                        workspace: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """bool (8 * cells**2,): the pushes a learned policy chooses among, in training and in the cell.

    Those that start inside the image (:func:`action_mask`), can touch something
    (:func:`push_touch_mask`) and, given the ``workspace`` ((x_min, y_min), (x_max, y_max), m), carry
    nothing past its edge (:func:`push_keeps_inside_mask`).  When none is left, the pushes starting
    inside the image that carry nothing out (touching nothing: a push that only wastes an operation
    rather than one that loses an object).  The Q-network is trained only on these, so its values
    elsewhere mean nothing.
    """
    inside = action_mask(patch)
    touching = inside & push_touch_mask(patch, world_T_camera)
    if workspace is None:
        return touching if touching.any() else inside
    keeps = push_keeps_inside_mask(patch, world_T_camera, workspace)
    safe = touching & keeps
    return safe if safe.any() else inside & keeps if (inside & keeps).any() else inside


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
