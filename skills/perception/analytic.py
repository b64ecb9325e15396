"""The analytic suction affordance: high where a suction cup would sit on a flat, upward-facing patch.

This is the hand-made baseline of Zeng et al. (the paper's reference [affordance]) that the
Affordance ConvNet replaces.  Per pixel:

1. surface normals from the deprojected point cloud (cross product of Sobel tangents, camera frame);
2. flatness: the mean of the unit normals over a window the size of the cup has length ~1 on a
   flat patch and less where the window straddles an edge or a curved surface;
3. uprightness: the angle between the mean normal and the world's vertical;
4. foreground: only points higher than ``min_height`` above the table can be lifted;
5. a Gaussian blur so the score falls off smoothly toward the edges and peaks in the middle of a face.

It sees geometry only, so two touching boxes of equal height form one flat surface and their
junction scores as high as the middle of a box: the paper's "gathering" failure, on purpose.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from robots.interface import RGBDFrame
from skills.perception.geometry import height_above_table, ray_slopes, valid_depth, world_up_in_camera


@dataclass(frozen=True)
class AnalyticConfig:
    """Parameters of :func:`analytic_affordance` (SI units).

    Attributes:
        cup_radius: suction cup rim radius, metres; sets the flatness window.
        table_height: world z of the table top, metres.
        min_height: height above the table a point needs to count as an object, metres.
        flatness_tolerance: the value of 1 - |mean normal| at which flatness reaches 0 (a window half
            on each side of a 36° fold has 1 - |mean normal| = 0.05).
        max_tilt: surface tilt from horizontal at which the uprightness score reaches 0, radians
            (the composite hand seals up to 30°).
        smoothing: Gaussian blur sigma of the score as a fraction of the cup radius in pixels.
        depth_blur: Gaussian blur sigma of the depth before the normals, metres on the objects
            (suppresses sensor noise; also fills holes narrower than the blur).
    """

    cup_radius: float = 0.016
    table_height: float = 0.0
    min_height: float = 0.005
    flatness_tolerance: float = 0.05
    max_tilt: float = np.radians(30.0)
    smoothing: float = 0.35
    depth_blur: float = 0.002


def analytic_affordance(frame: RGBDFrame, config: AnalyticConfig = AnalyticConfig()) -> np.ndarray:
    """Suction affordance of every pixel of ``frame``, float32 HxW in [0, 1] (0 on the table and
    where depth is missing)."""
    depth = np.asarray(frame.depth, dtype=np.float32)
    valid = valid_depth(depth)
    height = height_above_table(frame, config.table_height)
    foreground = valid & (height > config.min_height)
    if not foreground.any():
        return np.zeros(depth.shape, np.float32)
    px_per_metre = _px_per_metre(frame, depth[foreground])
    cup_radius_px = px_per_metre * config.cup_radius
    # A square of the cup's area (side sqrt(pi) r): the box filter stands in for the cup's disk.
    window = 2 * max(1, round(cup_radius_px * np.sqrt(np.pi) / 2)) + 1

    smooth = _smooth_depth(depth, valid, max(0.5, px_per_metre * config.depth_blur))
    normals, has_normal = _surface_normals(frame, smooth)
    box = (window, window)
    sx, sy, sz = (cv2.boxFilter(c, -1, box, normalize=False) for c in normals)
    count = cv2.boxFilter(has_normal.astype(np.float32), -1, box, normalize=False)
    length = np.sqrt(sx * sx + sy * sy + sz * sz)
    up = world_up_in_camera(frame)
    with np.errstate(divide="ignore", invalid="ignore"):
        flatness = 1.0 - (1.0 - length / count) / np.float32(config.flatness_tolerance)
        cos_tilt = (up[0] * sx + up[1] * sy + up[2] * sz) / length
    cos_max = np.float32(np.cos(config.max_tilt))
    upright = (cos_tilt - cos_max) / (np.float32(1.0) - cos_max)
    score = np.clip(np.nan_to_num(flatness, nan=0.0), 0, 1) * np.clip(np.nan_to_num(upright, nan=0.0), 0, 1)
    score *= foreground
    if config.smoothing > 0:
        score = cv2.GaussianBlur(score, (0, 0), config.smoothing * cup_radius_px)
    return np.clip(score * foreground, 0, 1).astype(np.float32, copy=False)


def _px_per_metre(frame: RGBDFrame, object_depths: np.ndarray) -> float:
    """Pixels per metre across the image at the objects' typical (median) depth."""
    return frame.intrinsics.fx / float(np.median(object_depths[:: max(1, object_depths.size // 4096)]))


def _smooth_depth(depth: np.ndarray, valid: np.ndarray, sigma_px: float) -> np.ndarray:
    """``depth`` blurred by a Gaussian of ``sigma_px`` over its readings only (normalised convolution),
    which also fills holes narrower than the blur; 0 where no reading is near."""
    known = np.where(valid, depth, 0).astype(np.float32)
    total = cv2.GaussianBlur(known, (0, 0), sigma_px)
    weight = cv2.GaussianBlur(valid.astype(np.float32), (0, 0), sigma_px)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(weight > 0.05, total / weight, 0).astype(np.float32)


def _surface_normals(frame: RGBDFrame, depth: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """Unit normals in the camera frame, pointing toward the camera, as three float32 HxW components
    (0 where unknown), and the bool HxW mask of pixels that have one.

    The normal is the cross product of the point cloud's tangents dP/drow x dP/dcol.  With
    P = z * (a, b, 1), a = x/z of the column and b = y/z of the row, it is proportional to
    (fx dz/dcol, fy dz/drow, -(z + a fx dz/dcol + b fy dz/drow)).
    """
    k = frame.intrinsics
    z = np.where(depth > 0, depth, np.float32(np.nan)).astype(np.float32)
    a, b = ray_slopes(k, z.shape)
    nx = cv2.Sobel(z, cv2.CV_32F, 1, 0, ksize=3, scale=np.float32(k.fx) / 8)
    ny = cv2.Sobel(z, cv2.CV_32F, 0, 1, ksize=3, scale=np.float32(k.fy) / 8)
    nz = -(z + a * nx + b * ny)
    length = np.sqrt(nx * nx + ny * ny + nz * nz)
    has_normal = np.isfinite(length) & (length > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        inverse = np.where(has_normal, np.float32(1) / length, np.float32(0))
    return [np.nan_to_num(c * inverse, nan=0.0) for c in (nx, ny, nz)], has_normal
