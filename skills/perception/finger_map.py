"""Finger grasp quality from the depth image: where the two parallel fingers can pinch an object.

The suction map asks "is there a flat face the cup can seal on"; this one asks "is there a pair of
opposite faces the fingers can close on".  It reads the geometry from depth, and the colour
image only for boundaries between objects (numpy and cv2).

From the frame's point cloud, a top-down height map of the workspace is made (cells of
:data:`CELL` metres, the highest point per cell).  For each of :data:`ORIENTATIONS` closing
directions over 180° the map is rotated so that the closing axis runs along its columns, and for
each grip height in :data:`GRIP_LEVELS` (the height of the finger tips above the table at the
grasp) every run of cells taller than the grip height along a row is a candidate: the part of an
object the fingers would close on, held across that row.  A candidate's score in [0, 1] is the
product of

- **fit**: the object's width between the contact points, plus :data:`MIN_MARGIN` on each side,
  fits the fingers' opening (``HandGeometry.finger_max_width``), otherwise 0; 0.5 when it just
  fits, 1 with room for :data:`OPEN_MARGIN` each side (a grip with room to spare misses less);
- **clearance**: where the finger pads come down beside the object (the pad footprint,
  :data:`PAD_THICKNESS` x :data:`PAD_WIDTH`, at the open width, and the gap they close over) no
  cell reaches :data:`TIP_CLEARANCE` below the grip height: 1 when free, 0 when
  :data:`CLEAR_TOLERANCE` of it or more is taken (a neighbour in the way);
- **antipodality**: the two faces the pads meet are square to the closing axis: 1 for faces at
  right angles, falling to 0 at the friction angle :data:`FRICTION_ANGLE`;
- **one object**: the depth steps of :data:`STEP_HEIGHT` or more inside the part held, along the
  closing axis, are none, or only rise before they fall (a raised middle: a bottle's neck and cap
  over its shoulder, a lid): a single step is two touching objects of different heights, a fall
  and then a rise a gap between two; and no colour edge inside it (two touching objects of
  different colours, :func:`colour_edges`); otherwise 0.  A hollow the object's walls enclose (a
  mug's or a tray's inside, a handle's eye) belongs to the part held: the pads close on the walls
  round it, and its steps are not counted;
- **depth**: the pads cover enough of the object's side: no grasp below :data:`MIN_OVERLAP` of
  overlap (its top minus the grip height) or above :data:`MAX_OVERLAP` (the top would reach the
  retracted suction cup), 0.5 at MIN_OVERLAP rising to 1 at :data:`FULL_OVERLAP`;
- **centring**: the pads close near the middle of the object's extent along them (an end grip
  tips the object when lifted): 1 at the middle, 0.5 at the end.

The finger dimensions are those of ``robots/description/composite_hand.urdf``.  The camera is
assumed to look down at the table (as the cell's mount does); what it cannot see (behind tall
objects) is filled from its lowest neighbour, else taken as free table.  Two touching objects of
the same height and colour look like one object here: the fingers may take both at once (into the
bin of their common colour).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from robots.interface import HandGeometry, RGBDFrame

#: Side of a height-map cell, m (the camera's pixel is about 1.2 mm on the table).
CELL = 0.003
#: Closing directions tried over 180° (the fingers are symmetric): 11.25° apart.
ORIENTATIONS = 16
#: Finger-tip heights above the table at which a grasp is tried, m.  Consecutive levels are closer
#: than the window [MIN_OVERLAP, MAX_OVERLAP], so every object top from 1.7 to 15.7 cm has one (a
#: standing bottle is taken by its neck and cap: its top must stay off the retracted cup).
GRIP_LEVELS = (0.005, 0.018, 0.031, 0.044, 0.057, 0.070, 0.083, 0.096, 0.109, 0.122)
#: Finger pad: thickness along the closing axis, width across it, length along the hand axis, m
#: (the finger boxes of composite_hand.urdf).
PAD_THICKNESS = 0.012
PAD_WIDTH = 0.030
PAD_LENGTH = 0.045
#: Least gap (m) between an open pad and the object face: the opening must leave it on both sides.
MIN_MARGIN = 0.005
#: Gap the fingers are opened to on each side of the object before descending, m.
OPEN_MARGIN = 0.015
#: A cell counts as in the fingers' way when it is higher than the grip height minus this, m.
TIP_CLEARANCE = 0.003
#: Fraction of the pad footprint and gap taken by obstacles at which clearance reaches 0.
CLEAR_TOLERANCE = 0.10
#: Largest angle between a face normal and the closing axis the grip still holds at, rad
#: (atan of the friction coefficient of the pads on an object, about 0.7).
FRICTION_ANGLE = float(np.arctan(0.7))
#: Height jump between neighbouring cells along the closing axis read as two objects, m (not
#: counted at the two ends of the held part, where a curved side falls steeply too).
STEP_HEIGHT = 0.01
#: Chromaticity change (r or g over r + g + b) read as the boundary between two objects.
COLOUR_EDGE = 0.08
#: Cells at each end of the held part where colour edges are the object's own outline.
EDGE_BORDER = 2
#: Pad overlap with the object's side, m: below MIN_OVERLAP no grasp, from FULL_OVERLAP full score,
#: at most MAX_OVERLAP (the pads are PAD_LENGTH long; the rest keeps the top off the cup).
MIN_OVERLAP = 0.012
FULL_OVERLAP = 0.025
MAX_OVERLAP = 0.035
#: Narrowest object the fingers try to pinch, m.
MIN_WIDTH = 0.008


@dataclass(frozen=True)
class FingerGrasp:
    """One finger grasp.

    Attributes:
        pixel: (row, col) of the grasp centre at the object's top in the frame.
        position: world (x, y, z) of the grasp centre, z the object's top, m.
        yaw: world angle of the closing axis from +x toward +y, rad in [-pi/2, pi/2): the hand's
            x axis (``skills.motion.yaw_down``).
        width: distance between the two contact points, m.
        open_width: opening to approach with (width plus OPEN_MARGIN each side, capped), m.
        tip_height: finger-tip height above the table at the grasp, m.
        score: quality in [0, 1].
        length: the part held's extent across the closing axis (along the pads), m (None: not known).
        clear_height: the tallest thing the camera saw in the workspace, m above the table: the
            lift raises the object above it before the carry (:func:`skills.grasp.lift_distance`).
    """

    pixel: tuple[int, int]
    position: np.ndarray
    yaw: float
    width: float
    open_width: float
    tip_height: float
    score: float
    length: float | None = None
    clear_height: float = 0.0

    @property
    def top_height(self) -> float:
        """Height of the object's top above the table, m."""
        return float(self.position[2])


@dataclass(frozen=True)
class FingerGraspMap:
    """Every scored candidate of one frame (arrays of equal length) and the best one."""

    xy: np.ndarray  # (N, 2) world grasp centres, m
    yaw: np.ndarray  # (N,) rad
    width: np.ndarray  # (N,) m
    tip_height: np.ndarray  # (N,) m
    top_height: np.ndarray  # (N,) m
    score: np.ndarray  # (N,) in [0, 1]
    best: FingerGrasp | None
    frame: RGBDFrame | None = None  # what was scored (to place candidates in the image)
    max_width: float = 0.0  # the fingers' opening, m
    length: np.ndarray | None = None  # (N,) extent across the closing axis, m

    def grasp(self, i: int) -> FingerGrasp:
        """Candidate ``i`` as a :class:`FingerGrasp` (its pixel from the frame's projection)."""
        position = np.array([self.xy[i, 0], self.xy[i, 1], self.top_height[i]])
        row, col = self.frame.project(position)
        open_width = float(min(self.width[i] + 2 * OPEN_MARGIN, self.max_width))
        length = None if self.length is None else float(self.length[i])
        return FingerGrasp((int(round(row)), int(round(col))), position, float(self.yaw[i]), float(self.width[i]),
                           open_width, float(self.tip_height[i]), float(self.score[i]), length)

    def best_where(self, accept: Callable[[FingerGrasp], bool], tries: int = 32) -> FingerGrasp | None:
        """The best-scoring candidate that ``accept`` takes (e.g. one on an object of the wanted
        classes), among the ``tries`` best with a score above 0; None if none is taken."""
        for i in np.argsort(-self.score, kind="stable")[:tries]:
            if self.score[i] <= 0:
                break
            candidate = self.grasp(int(i))
            if accept(candidate):
                return candidate
        return None


def colour_edges(rgb: np.ndarray) -> np.ndarray:
    """HxW bool: pixels on either side of a change of chromaticity (r, g over r + g + b, blind to
    shading) of :data:`COLOUR_EDGE` or more toward the next pixel across or down: the boundaries
    between objects of different colours."""
    rgb = rgb.astype(np.float32)
    chroma = rgb[..., :2] / np.maximum(rgb.sum(axis=-1, keepdims=True), 1.0)
    edge = np.zeros(rgb.shape[:2], bool)
    across = np.abs(chroma[:, 1:] - chroma[:, :-1]).max(axis=-1) >= COLOUR_EDGE
    down = np.abs(chroma[1:, :] - chroma[:-1, :]).max(axis=-1) >= COLOUR_EDGE
    edge[:, 1:] |= across
    edge[:, :-1] |= across
    edge[1:, :] |= down
    edge[:-1, :] |= down
    return edge


def sample_stride(frame: RGBDFrame, cell: float = CELL) -> int:
    """Every how many pixels the height map samples the frame: the most whose step on the table
    (camera height over fx) stays within one ``cell`` -- 2 at 640 x 480 (2.4 mm < 3 mm), 1 at
    320 x 240 -- so that every cell is sampled at any camera resolution."""
    pixel_m = abs(float(frame.world_T_camera[2, 3])) / float(frame.intrinsics.fx)
    return max(1, int(cell / pixel_m))


def top_view(frame: RGBDFrame, lo: np.ndarray, hi: np.ndarray, cell: float = CELL) -> tuple[np.ndarray, np.ndarray]:
    """Top-down height map and colour-edge map over the world rectangle ``lo``..``hi`` ((x, y), m).

    Cell [i, j] covers x = lo_x + (i + 0.5) cell, y = lo_y + (j + 0.5) cell.  The height map holds
    the highest point seen in it (m above the table); cells the camera did not see (beside tall
    objects) take the lowest of their 8 neighbours, else 0: objects do not grow into their
    shadows.  The edge map (bool) is True where a pixel of :func:`colour_edges` falls in the cell.
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    shape = tuple(int(np.ceil(v)) for v in (hi - lo) / cell)
    stride = sample_stride(frame, cell)
    points = frame.point_cloud()[::stride, ::stride].reshape(-1, 3)
    edges = colour_edges(frame.rgb[::stride, ::stride]).ravel()  # between the sampled pixels
    ij = np.floor((points[:, :2] - lo) / cell)
    keep = np.isfinite(points[:, 2]) & np.all(ij >= 0, axis=1) & (ij[:, 0] < shape[0]) & (ij[:, 1] < shape[1])
    ij, z, edges = ij[keep].astype(np.int64), points[keep, 2].astype(np.float32), edges[keep]
    grid = np.full(shape, -np.inf, np.float32)
    np.maximum.at(grid, (ij[:, 0], ij[:, 1]), z)
    seen = np.isfinite(grid)
    grid[~seen] = np.inf
    lowest_near = cv2.erode(grid, np.ones((3, 3), np.uint8))
    grid[~seen] = np.where(np.isfinite(lowest_near[~seen]), lowest_near[~seen], 0.0)
    edge_grid = np.zeros(shape, bool)
    edge_grid[ij[edges, 0], ij[edges, 1]] = True
    return np.maximum(grid, 0.0), edge_grid


def finger_grasp_map(frame: RGBDFrame, bounds: tuple[np.ndarray, np.ndarray], geometry: HandGeometry,
                     orientations: int = ORIENTATIONS, cell: float = CELL) -> FingerGraspMap:
    """Score finger grasps whose centre lies in ``bounds`` ((x_min, y_min), (x_max, y_max)), m.

    The height map covers the bounds plus the reach of an open finger, so that pads beside an
    object at the edge are checked too.
    """
    lo, hi = np.asarray(bounds[0], float), np.asarray(bounds[1], float)
    reach = geometry.finger_max_width / 2 + PAD_THICKNESS
    grid, edges = top_view(frame, lo - reach, hi + reach, cell)
    # only the occupied part of the map matters: crop to it (plus the reach) for speed
    occupied = np.argwhere(grid > GRIP_LEVELS[0] + MIN_OVERLAP)
    empty = FingerGraspMap(np.zeros((0, 2)), *(np.zeros(0) for _ in range(5)), None)
    if occupied.size == 0:
        return empty
    margin = int(np.ceil(reach / cell)) + 1
    a0, b0 = np.maximum(occupied.min(axis=0) - margin, 0)
    a1, b1 = np.minimum(occupied.max(axis=0) + margin + 1, grid.shape)
    crop = np.ascontiguousarray(grid[a0:a1, b0:b1])
    crop_edges = np.ascontiguousarray(edges[a0:a1, b0:b1]).astype(np.uint8)
    origin = lo - reach + cell * np.array([a0, b0])  # world (x, y) of the crop's corner
    tops = crop[crop > 0]
    levels = [z for z in GRIP_LEVELS if np.any((tops >= z + MIN_OVERLAP) & (tops <= z + MAX_OVERLAP))]
    parts = []
    for k in range(orientations):
        parts.extend(_score_orientation(crop, crop_edges, 180.0 * k / orientations, levels, geometry, cell))
    if not parts:
        return empty
    xy_cell, yaw, width, tip, top, score, length = (np.concatenate([p[i] for p in parts]) for i in range(7))
    xy = origin + cell * (xy_cell + 0.5)
    inside = np.all((xy >= lo) & (xy <= hi), axis=1)
    xy, yaw, width, tip, top, score, length = (a[inside] for a in (xy, yaw, width, tip, top, score, length))
    scored = FingerGraspMap(xy, yaw, width, tip, top, score, None, frame, geometry.finger_max_width, length)
    if score.size and score.max() > 0:
        scored = dataclasses.replace(scored, best=scored.grasp(int(np.argmax(score))))
    return scored


def best_finger_grasp(frame: RGBDFrame, bounds: tuple[np.ndarray, np.ndarray],
                      geometry: HandGeometry) -> FingerGrasp | None:
    """The best-scoring finger grasp in ``bounds`` (see :func:`finger_grasp_map`), None if none scores."""
    return finger_grasp_map(frame, bounds, geometry).best


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The runs of True along the rows of ``mask``: (label, line, start, end) where ``label`` (HxW
    int32) is 1 + the index of the run each cell lies in (0 outside), and run i lies in row
    ``line[i]`` over columns ``start[i]`` to ``end[i] - 1``."""
    h, w = mask.shape
    padded = np.zeros((h, w + 2), np.int8)
    padded[:, 1:-1] = mask
    change = np.diff(padded, axis=1)
    lines, cols = np.nonzero(change)  # in row-major order: a start, then its end
    line, start, end = lines[::2], cols[::2], cols[1::2]
    label = np.cumsum(change[:, :-1] > 0, dtype=np.int32).reshape(h, w) * mask
    return label, line, start, end


def _enclosed(mask: np.ndarray) -> np.ndarray:
    """bool like ``mask``: the cells outside it that it encloses (not 4-connected to the border
    through cells outside it): a hollow inside an object's walls."""
    h, w = mask.shape
    free = np.zeros((h + 2, w + 2), np.uint8)
    free[1:-1, 1:-1] = ~mask
    free[0, :] = free[-1, :] = free[:, 0] = free[:, -1] = 1
    cv2.floodFill(free, None, (0, 0), 2, flags=4)
    return free[1:-1, 1:-1] == 1


def _one_surface(jump: np.ndarray, hollow: np.ndarray, rows: np.ndarray, start: np.ndarray,
                 end: np.ndarray) -> np.ndarray:
    """bool (N,): the jumps ``jump[row, start:end]`` (height changes from each cell to the next, m)
    of STEP_HEIGHT or more, those within a cell of a ``hollow`` cell left out (the cells at a
    hollow's rim see part of its inner wall), are none, or rise before they fall (the "one object"
    factor of the module docstring)."""
    near_hollow = cv2.dilate(hollow.view(np.uint8), np.ones((3, 3), np.uint8)).view(bool)
    counted = ~near_hollow
    counted[:, :-1] &= ~near_hollow[:, 1:]
    up = (jump >= STEP_HEIGHT) & counted
    down = (jump <= -STEP_HEIGHT) & counted
    zero = np.zeros((len(jump), 1), np.int64)
    ups, downs = (np.concatenate([zero, np.cumsum(a, axis=1)], axis=1) for a in (up, down))
    n_up, n_down = ups[rows, end] - ups[rows, start], downs[rows, end] - downs[rows, start]
    # the first fall at or after each cell (the row's width where none)
    width = jump.shape[1]
    at = np.where(down, np.arange(width)[None, :], width)
    first_fall = np.minimum.accumulate(at[:, ::-1], axis=1)[:, ::-1]
    fall = first_fall[rows, np.minimum(start, width - 1)]
    after = np.minimum(fall + 1, end)
    rise_after_fall = (fall < end) & (ups[rows, end] - ups[rows, after] > 0)
    return ~rise_after_fall & ((n_up == 0) == (n_down == 0))


def _box_sum(integral: np.ndarray, r0: np.ndarray, r1: np.ndarray, c0: np.ndarray, c1: np.ndarray) -> np.ndarray:
    """Sum over rows r0..r1-1 and columns c0..c1-1 from a cv2 integral image (bounds clipped)."""
    h, w = integral.shape[0] - 1, integral.shape[1] - 1
    r0, r1 = np.clip(r0, 0, h), np.clip(r1, 0, h)
    c0, c1 = np.clip(c0, 0, w), np.clip(c1, 0, w)
    return integral[r1, c1] - integral[r0, c1] - integral[r1, c0] + integral[r0, c0]


def _score_orientation(grid: np.ndarray, edges: np.ndarray, angle_deg: float, levels: list[float],
                       geometry: HandGeometry, cell: float) -> list[tuple[np.ndarray, ...]]:
    """Candidates with the closing axis along the columns of ``grid`` (heights) and ``edges``
    (colour edges, uint8) rotated by ``angle_deg``: a list of (xy in grid cells (N, 2), yaw, width,
    tip height, top height, score, length across the closing axis) per grip level."""
    h, w = grid.shape
    c, s = abs(np.cos(np.radians(angle_deg))), abs(np.sin(np.radians(angle_deg)))
    cw, ch = int(np.ceil(w * c + h * s)) + 2, int(np.ceil(w * s + h * c)) + 2  # the turned crop's box
    rotate = cv2.getRotationMatrix2D(((w - 1) / 2, (h - 1) / 2), angle_deg, 1.0)
    rotate[:, 2] += [(cw - w) / 2, (ch - h) / 2]
    canvas = cv2.warpAffine(grid, rotate, (cw, ch), flags=cv2.INTER_NEAREST, borderValue=0.0)
    back = cv2.invertAffineTransform(rotate)  # canvas (col, row) -> grid (col, row)
    # world direction of the canvas's column axis: grid rows run along world x, grid columns along y
    d_col, d_row = back[:, 0]
    yaw = float((np.arctan2(d_col, d_row) + np.pi / 2) % np.pi - np.pi / 2)
    half_pad = int(round(PAD_WIDTH / 2 / cell))
    offsets = np.arange(-half_pad, half_pad + 1)
    pad_cells = int(round(PAD_THICKNESS / cell))
    jump = np.zeros((ch, cw), np.float32)  # jump[r, c]: from cell c to cell c + 1
    jump[:, :-1] = canvas[:, 1:] - canvas[:, :-1]
    turned_edges = cv2.warpAffine(edges, rotate, (cw, ch), flags=cv2.INTER_NEAREST, borderValue=0)
    edge_sums = np.concatenate([np.zeros((ch, 1), np.int64), np.cumsum(turned_edges, axis=1)], axis=1)
    out = []
    for level in levels:
        hollow = _enclosed(canvas > level)
        mask = (canvas > level) | hollow
        label, rows, starts, ends = _runs(mask)  # starts and ends pair up in row-major order
        if rows.size == 0:
            continue
        first, last = np.r_[cw, starts], np.r_[-1, ends - 1]  # by label
        v_label, _, v_starts, v_ends = _runs(np.ascontiguousarray(mask.T))
        v_label = v_label.T
        top_row, bottom_row = np.r_[0, v_starts], np.r_[0, v_ends - 1]
        flat = np.concatenate([canvas, np.zeros((ch, 1), np.float32)], axis=1).ravel()
        bounds = np.stack([rows * (cw + 1) + starts, rows * (cw + 1) + ends], axis=1).ravel()
        top = np.maximum.reduceat(flat, bounds)[::2]
        overlap = top - level
        keep = (overlap >= MIN_OVERLAP) & (overlap <= MAX_OVERLAP)
        keep &= overlap <= geometry.finger_tip_z - geometry.cup_tip_z_retracted - 0.005
        # the contacts span at least the run: a run too long already does not fit
        keep &= (ends - starts) * cell + 2 * MIN_MARGIN <= geometry.finger_max_width
        rows, starts, ends, top, overlap = rows[keep], starts[keep], ends[keep], top[keep], overlap[keep]
        if rows.size == 0:
            continue
        mid = (starts + ends - 1) // 2
        # the rows the pads span, kept while connected to the centre row through the object
        pad_rows = np.clip(rows[:, None] + offsets[None, :], 0, ch - 1)
        inside = mask[pad_rows, mid[:, None]]
        up = np.cumprod(inside[:, half_pad::-1], axis=1)[:, ::-1]
        down = np.cumprod(inside[:, half_pad:], axis=1)
        connected = np.concatenate([up[:, :half_pad], down], axis=1).astype(bool)
        lefts = np.where(connected, first[label[pad_rows, mid[:, None]]], cw)
        rights = np.where(connected, last[label[pad_rows, mid[:, None]]], -1)
        left, right = lefts.min(axis=1), rights.max(axis=1)
        width = (right - left + 1) * cell
        # face tilt: slope of the contact column against the row over the connected rows
        count = connected.sum(axis=1)
        x = np.where(connected, offsets[None, :], 0.0)
        x_mean = x.sum(axis=1) / count
        dx = np.where(connected, offsets[None, :] - x_mean[:, None], 0.0)
        var = (dx ** 2).sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            slope_l = np.where(var > 0, (dx * np.where(connected, lefts, 0)).sum(axis=1) / var, 0.0)
            slope_r = np.where(var > 0, (dx * np.where(connected, rights, 0)).sum(axis=1) / var, 0.0)
        tilt = np.arctan(np.maximum(np.abs(slope_l), np.abs(slope_r)))
        antipodal = np.clip(1.0 - tilt / FRICTION_ANGLE, 0.0, 1.0)
        room = (geometry.finger_max_width - width - 2 * MIN_MARGIN) / (2 * (OPEN_MARGIN - MIN_MARGIN))
        fit = (width >= MIN_WIDTH) * np.where(room >= 0, 0.5 + 0.5 * np.clip(room, 0.0, 1.0), 0.0)
        open_width = np.minimum(width + 2 * OPEN_MARGIN, geometry.finger_max_width)
        gap = np.round((open_width - width) / 2 / cell).astype(np.int64)
        obstacle = (canvas > level - TIP_CLEARANCE).astype(np.uint8)
        integral = cv2.integral(obstacle)
        r0, r1 = rows - half_pad, rows + half_pad + 1
        left_area = _box_sum(integral, r0, r1, left - gap - pad_cells, left)
        right_area = _box_sum(integral, r0, r1, right + 1, right + 1 + gap + pad_cells)
        area = (r1 - r0) * np.maximum(gap + pad_cells, 1)
        taken = np.maximum(left_area, right_area) / area
        clearance = np.clip(1.0 - taken / CLEAR_TOLERANCE, 0.0, 1.0)
        # jumps between cells start+1 .. end-2: the outermost pair at each end may be a curved side
        inner_from, inner_to = starts + 1, np.maximum(ends - 2, starts + 1)
        one_object = _one_surface(jump, hollow, rows, inner_from, inner_to)
        # colour edges inside, EDGE_BORDER cells in from the ends (the object's own outline)
        edge_from, edge_to = starts + EDGE_BORDER, np.maximum(ends - EDGE_BORDER, starts + EDGE_BORDER)
        one_object &= (edge_sums[rows, edge_to] - edge_sums[rows, edge_from]) == 0
        depth = np.clip((overlap - MIN_OVERLAP) / (FULL_OVERLAP - MIN_OVERLAP), 0.0, 1.0) * 0.5 + 0.5
        extent_top, extent_bottom = top_row[v_label[rows, mid]], bottom_row[v_label[rows, mid]]
        half_extent = (extent_bottom - extent_top + 1) / 2
        off_centre = np.abs(rows - (extent_top + extent_bottom) / 2) / half_extent
        centring = 1.0 - 0.5 * np.clip(off_centre, 0.0, 1.0)
        score = fit * clearance * antipodal * one_object * depth * centring
        good = score > 0
        if not np.any(good):
            continue
        centre_col = (left + right) / 2
        canvas_pts = np.stack([centre_col[good], rows[good].astype(float), np.ones(int(good.sum()))], axis=1)
        grid_cr = canvas_pts @ back.T  # (col, row) in the grid
        n = int(good.sum())
        out.append((grid_cr[:, ::-1], np.full(n, yaw), width[good], np.full(n, level), top[good], score[good],
                    2 * half_extent[good] * cell))
    return out
