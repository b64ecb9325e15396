"""The local patch around the lift point p_M: the observation of the push Q-network.

Paper, "Local patch": crop the RGB-D frame 128 x 128 px around p_M = argmax(I_aff) and resize it
to 32 x 32 (a quarter of the resolution).  The cell keeps the patch in metres, not pixels: it is
``PATCH_SIDE_M`` of table (the paper's 128 px seen by the default camera, 0.70 m over the table
with fx ~ 579 px at 640 x 480: about 0.155 m, one cell ~ 4.8 mm), converted to image pixels with
the frame's intrinsics and the depth of the table under p_M.  So a policy trained at one camera
resolution (``cell.camera.width/height``) or mount height sees the same table area, in the same
32 x 32 cells, at another: 128 px -> 4 px per cell at 640 x 480, 64 px -> 2 px per cell at
320 x 240.  The crop's side is rounded to whole pixels (at most half a pixel off).

The observation has ``NUM_CHANNELS`` = 5 float32 channels, in the order of ``CHANNELS``:

- red, green, blue: the colour scaled to [0, 1];
- height: height above the table top (world z, from the frame's depth and camera pose) in units of
  ``HEIGHT_UNIT_M`` (0.1 m), so the objects of the cell read ~0..1 like the other channels;
- affordance: the affordance map, [0, 1].

Where the crop leaves the image it is padded with an empty table: colour 0, height 0,
affordance 0.  Pixels without a depth reading (0 or NaN) inside the image take the median height
of the crop's valid readings (0 when none), a neutral value that neither invents a gap between
objects nor a new object.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from robots.camera_geometry import deproject_to_world, ray_plane_depth, world_height_of_depth
from robots.interface import RGBDFrame
from robots.layout import CameraMount
from skills.push import LANDING_OFFSET, LANDING_RADIUS

__all__ = [
    "CHANNELS",
    "HEIGHT_UNIT_M",
    "NUM_CHANNELS",
    "PATCH_CELLS",
    "PATCH_PX",
    "PATCH_SIDE_M",
    "TABLE_Z_M",
    "Patch",
    "extract_patch",
    "patch_centre_with_room",
    "patch_side_px",
]

IntOrArray = int | np.ndarray

#: Side of the paper's crop around p_M, image pixels of the default camera at 640 x 480 (paper: 128).
PATCH_PX = 128
#: Side of the observation, cells (paper: 32 = 128 / 4).
PATCH_CELLS = 32
CHANNELS = ("red", "green", "blue", "height", "affordance")
NUM_CHANNELS = len(CHANNELS)
#: World z of the table top, metres (robots/layout.py: the world origin is on the table top).
TABLE_Z_M = 0.0
_PAPER_CAMERA = CameraMount()  # 640 x 480, fov_y 45 deg, 0.70 m over the table
#: Side of the crop on the table, metres: ``PATCH_PX`` pixels of the default camera at the table's
#: depth (0.1546 m); the committed Q-network was trained on this area.
PATCH_SIDE_M = PATCH_PX * _PAPER_CAMERA.height / float(_PAPER_CAMERA.intrinsics_matrix()[0, 0])
#: The height channel is the height above the table divided by this, metres.
HEIGHT_UNIT_M = 0.1


@dataclass(frozen=True)
class Patch:
    """The observation of one push decision and the crop it came from.

    Attributes:
        observation: float32 (NUM_CHANNELS, cells, cells), channels as in ``CHANNELS``.
        origin_rc: image pixel (row, col) of the crop's top-left corner; negative or beyond the
            image where the crop leaves it.
        scale: image pixels per cell along each axis (crop side / cells: 4.0 for the default camera
            at 640 x 480, 2.0 at 320 x 240; not always whole).
        center_rc: image pixel (row, col) the crop is centred on (p_M).
        image_shape: (height, width) of the frame, pixels.
        side_m: side of the crop on the table, metres (``PATCH_SIDE_M`` unless asked otherwise).
        table_xy: float (cells, cells, 2): world (x, y), m, where the ray through each cell's centre
            pixel meets the table (:meth:`cell_center_rc`; cells outside the image too), or None (a
            patch made by hand): where each push of the cell starts on the table.
    """

    observation: np.ndarray
    origin_rc: tuple[int, int]
    scale: float
    center_rc: tuple[int, int]
    image_shape: tuple[int, int]
    side_m: float = PATCH_SIDE_M
    table_xy: np.ndarray | None = None

    @property
    def cells(self) -> int:
        """Side of the observation, cells."""
        return int(self.observation.shape[-1])

    @property
    def size_px(self) -> int:
        """Side of the crop, image pixels."""
        return int(round(self.scale * self.cells))

    @property
    def cell_m(self) -> float:
        """Side of one cell on the table, metres (~4.8 mm for ``PATCH_SIDE_M``)."""
        return self.side_m / self.cells

    def cell_center_rc(self, row: IntOrArray, col: IntOrArray) -> tuple[IntOrArray, IntOrArray]:
        """Image pixel (row, col) at the centre of cell (``row``, ``col``) (ints or int arrays).

        The centre of a cell an even number of pixels wide falls between pixels; this is the pixel
        just below and right of it (half a pixel, ~0.6 mm at 640 x 480, off).
        """
        r0, c0 = self.origin_rc
        r = np.floor(r0 + (np.asarray(row) + 0.5) * self.scale).astype(int)
        c = np.floor(c0 + (np.asarray(col) + 0.5) * self.scale).astype(int)
        return (int(r), int(c)) if r.ndim == 0 and c.ndim == 0 else (r, c)

    def valid_cells(self) -> np.ndarray:
        """bool (cells, cells): True where the cell's centre pixel lies inside the image."""
        h, w = self.image_shape
        rows, cols = self.cell_center_rc(np.arange(self.cells), np.arange(self.cells))
        return ((rows >= 0) & (rows < h))[:, None] & ((cols >= 0) & (cols < w))[None, :]


def extract_patch(
    frame: RGBDFrame,
    affordance: np.ndarray,
    center_rc: tuple[int, int],
    side_m: float = PATCH_SIDE_M,
    out_px: int = PATCH_CELLS,
) -> Patch:
    """Crop ``side_m`` x ``side_m`` metres of table around ``center_rc`` and resize to ``out_px`` cells.

    Args:
        frame: the capture (rgb uint8 HxWx3, depth float32 HxW metres).
        affordance: float HxW in [0, 1], the affordance map of ``frame``.
        center_rc: image pixel (row, col) of p_M; must lie inside the image.
        side_m: side of the crop on the table plane, metres; :func:`patch_side_px` converts it.
        out_px: side of the observation, cells.

    Returns:
        The :class:`Patch`; the resize averages the pixels of each cell (cv2.INTER_AREA: exactly
        each ``scale`` x ``scale`` block where the crop is a whole multiple of ``out_px``).
    """
    h, w = frame.shape
    if affordance.shape != (h, w):
        raise ValueError(f"affordance map is {affordance.shape}, the frame is {(h, w)}")
    row, col = int(center_rc[0]), int(center_rc[1])
    if not (0 <= row < h and 0 <= col < w):
        raise ValueError(f"patch centre (row, col) = {(row, col)} lies outside the {h}x{w} image")
    patch_px = patch_side_px(frame, (row, col), side_m)

    r0, c0 = row - patch_px // 2, col - patch_px // 2
    rows = slice(max(r0, 0), min(r0 + patch_px, h))
    cols = slice(max(c0, 0), min(c0 + patch_px, w))
    inside = (slice(rows.start - r0, rows.stop - r0), slice(cols.start - c0, cols.stop - c0))

    crop = np.zeros((patch_px, patch_px, NUM_CHANNELS), np.float32)  # the empty-table padding
    crop[inside + (slice(0, 3),)] = frame.rgb[rows, cols] / np.float32(255.0)
    crop[inside + (3,)] = _filled_height(frame, rows, cols) / HEIGHT_UNIT_M
    crop[inside + (4,)] = np.nan_to_num(affordance[rows, cols], nan=0.0)

    # cv2 resizes at most 4 channels at a non-whole ratio: colour and height + affordance apart
    small = np.concatenate([cv2.resize(crop[..., part], (out_px, out_px), interpolation=cv2.INTER_AREA).reshape(
        out_px, out_px, -1) for part in (slice(0, 3), slice(3, NUM_CHANNELS))], axis=-1)
    patch = Patch(
        observation=np.ascontiguousarray(small.transpose(2, 0, 1), dtype=np.float32),
        origin_rc=(r0, c0),
        scale=patch_px / out_px,
        center_rc=(row, col),
        image_shape=(h, w),
        side_m=float(side_m),
    )
    return replace(patch, table_xy=_cells_on_table(frame, patch))


def _cells_on_table(frame: RGBDFrame, patch: Patch) -> np.ndarray:
    """float (cells, cells, 2): world (x, y), m, of each cell's centre pixel's ray on the table plane."""
    grid = np.arange(patch.cells)
    rows, cols = patch.cell_center_rc(grid[:, None].repeat(patch.cells, 1), grid[None, :].repeat(patch.cells, 0))
    depth = ray_plane_depth(frame.intrinsics, frame.world_T_camera, rows, cols, TABLE_Z_M)
    points = deproject_to_world(frame.intrinsics, frame.world_T_camera, rows, cols, depth)
    return np.ascontiguousarray(points[..., :2])


def patch_side_px(frame: RGBDFrame, center_rc: tuple[int, int], side_m: float = PATCH_SIDE_M) -> int:
    """Side (whole image pixels, >= 1) of ``side_m`` metres of table seen around ``center_rc``.

    The scale is the table plane's under the pixel (depth of its ray to z = ``TABLE_Z_M`` over fx),
    not the object top's seen there, so every patch covers the same table area: 128 px for the
    default camera at 640 x 480, 64 px at 320 x 240.
    """
    if not side_m > 0:
        raise ValueError(f"patch side must be > 0 m, got {side_m}")
    row, col = center_rc
    table_depth = float(ray_plane_depth(frame.intrinsics, frame.world_T_camera, row, col, TABLE_Z_M))
    return max(1, int(round(side_m * frame.intrinsics.fx / table_depth)))


def patch_centre_with_room(frame: RGBDFrame, occupied: np.ndarray, center_rc: tuple[int, int],
                           side_m: float = PATCH_SIDE_M) -> tuple[int, int]:
    """Where to centre the push patch: ``center_rc`` (p_M), unless no push of that patch can land on the table.

    A push lands the fingers ``LANDING_OFFSET`` behind its start and needs ``LANDING_RADIUS`` of
    free table there, or it sweeps over the top of what it lands on (:mod:`skills.push`).  Where a
    mass of touching objects is wider than the patch (``side_m``, 0.155 m), every start of the patch
    around p_M lands on the mass and no push can split it.  When the landing spots (free pixels at
    least ``LANDING_RADIUS`` from anything ``occupied``) within reach of the patch's starts cover
    less than LANDING_RADIUS x LANDING_RADIUS, the patch moves toward the nearest spot until that
    spot lies on its border, where starts a little inside it land there and sweep into the mass.

    Args:
        frame: the capture the patch is cut from.
        occupied: HxW bool, the pixels that see an object (``skills.workspace.occupied_mask``).
        center_rc: image pixel (row, col) of p_M.
        side_m: the patch's side on the table, m.

    Returns:
        Image pixel (row, col) of the patch's centre, inside the image.
    """
    h, w = occupied.shape
    row, col = int(center_rc[0]), int(center_rc[1])
    px_per_m = patch_side_px(frame, (row, col), 1.0)
    free_reach = cv2.distanceTransform((~occupied).astype(np.uint8), cv2.DIST_L2, 5)
    spots = free_reach >= LANDING_RADIUS * px_per_m
    half = patch_side_px(frame, (row, col), side_m) / 2.0
    reach = int(np.ceil(half + LANDING_OFFSET * px_per_m))
    window = spots[max(0, row - reach):row + reach + 1, max(0, col - reach):col + reach + 1]
    if window.sum() >= (LANDING_RADIUS * px_per_m) ** 2 or not spots.any():  # room: 2 x 2 cm of landing spots
        return row, col
    free_rows, free_cols = np.nonzero(spots)
    nearest = int(np.argmin((free_rows - row) ** 2 + (free_cols - col) ** 2))
    spot = np.array([free_rows[nearest], free_cols[nearest]], float)
    toward_p_m = np.array([row, col], float) - spot
    centre = spot + half * toward_p_m / np.linalg.norm(toward_p_m)
    return int(np.clip(round(centre[0]), 0, h - 1)), int(np.clip(round(centre[1]), 0, w - 1))


def _filled_height(frame: RGBDFrame, rows: slice, cols: slice) -> np.ndarray:
    """Height above the table, metres, of the pixels ``rows`` x ``cols``, missing readings filled.

    The height is the world z of each deprojected pixel (any camera pose) minus ``TABLE_Z_M``;
    pixels with depth 0, NaN or inf take the median of the valid heights (0 when none is valid).
    """
    depth = frame.depth[rows, cols].astype(np.float64)
    valid = np.isfinite(depth) & (depth > 0)
    r = np.arange(rows.start, rows.stop)[:, None]
    c = np.arange(cols.start, cols.stop)[None, :]
    with np.errstate(invalid="ignore"):  # inf depth times a zero slope; those pixels are filled below
        height = world_height_of_depth(frame.intrinsics, frame.world_T_camera, r, c, depth, TABLE_Z_M)
    fill = float(np.median(height[valid])) if valid.any() else 0.0
    return np.where(valid, height, fill)
