"""What the camera says about the workspace: occupied pixels and table-plane points.

The masks work on the prepared frame (:func:`skills.perception.depth_filter.prepared`): holes filled,
depth denoised, heights measured from the fitted table plane, and a point counts as an object only
above both ``min_height`` and ``NOISE_MARGIN`` times the depth noise the plane fit measured.
"""

from __future__ import annotations

import cv2
import numpy as np

from robots.camera_geometry import deproject_to_world, ray_plane_depth, table_pixel_footprint
from robots.interface import RGBDFrame
from robots.layout import CellLayout
from skills.perception.depth_filter import prepared
from skills.perception.geometry import height_above_table

#: A point this high above the table (m) is an object, not the table.
OBJECT_MIN_HEIGHT = 0.008
#: ... and this many depth-noise sigmas above it.
NOISE_MARGIN = 4.0


def workspace_mask(frame: RGBDFrame, layout: CellLayout) -> np.ndarray:
    """HxW bool: pixels whose point lies over the workspace (False where depth is missing)."""
    points = prepared(frame).point_cloud()
    lo, hi = layout.workspace_bounds()
    with np.errstate(invalid="ignore"):
        return (points[..., 0] >= lo[0]) & (points[..., 0] <= hi[0]) & (points[..., 1] >= lo[1]) & (
            points[..., 1] <= hi[1])


def occupied_mask(frame: RGBDFrame, layout: CellLayout, min_height: float = OBJECT_MIN_HEIGHT) -> np.ndarray:
    """HxW bool: pixels seeing something above the table inside the workspace."""
    frame = prepared(frame)
    threshold = max(min_height, NOISE_MARGIN * frame.meta.get("depth_noise_m", 0.0))
    with np.errstate(invalid="ignore"):
        above = height_above_table(frame) > threshold
    if frame.meta.get("depth_noise_m", 0.0) > 0:  # noise: drop speckles of a pixel or two
        speck = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
        above = cv2.morphologyEx(above.astype(np.uint8), cv2.MORPH_OPEN, speck).astype(bool)
    return workspace_mask(frame, layout) & above


def tallest_in(frame: RGBDFrame, bounds: tuple[np.ndarray, np.ndarray]) -> float:
    """Height above the table, m, of the highest point the prepared frame shows over the world
    rectangle ``bounds`` ((x_min, y_min), (x_max, y_max), m); 0 where it shows nothing.  Computed
    once per frame and rectangle, then taken from ``frame.meta`` (the grasp choice computes it on the
    executor; the observation pose's check on the tick then finds it there)."""
    key = tuple(float(v) for corner in bounds for v in corner)
    cache = frame.meta.setdefault("_tallest", {})
    if key not in cache:
        points = prepared(frame).point_cloud()[::2, ::2].reshape(-1, 3)
        lo, hi = bounds
        with np.errstate(invalid="ignore"):
            inside = np.all((points[:, :2] >= lo) & (points[:, :2] <= hi), axis=1) & np.isfinite(points[:, 2])
        cache[key] = float(max(0.0, points[inside, 2].max())) if inside.any() else 0.0
    return cache[key]


def occupied_area(frame: RGBDFrame, layout: CellLayout) -> float:
    """Table area covered by objects in the workspace, m² (pixel footprints at the table plane)."""
    pixel_area = table_pixel_footprint(frame.intrinsics, float(frame.world_T_camera[2, 3]))
    return float(occupied_mask(frame, layout).sum()) * pixel_area


def table_point(frame: RGBDFrame, pixel: tuple[float, float], table_z: float = 0.0) -> np.ndarray:
    """World point (3,) where the ray through ``pixel`` (row, col) meets the table plane z = table_z.

    Raises:
        ValueError: the ray runs parallel to the table or meets it behind the camera.
    """
    row, col = pixel
    depth = ray_plane_depth(frame.intrinsics, frame.world_T_camera, row, col, table_z)
    return deproject_to_world(frame.intrinsics, frame.world_T_camera, row, col, depth)
