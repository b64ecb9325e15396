"""Depth preprocessing of the kind real cells run before perception, and the table found by a plane fit.

:func:`prepared` turns a raw :class:`RGBDFrame` into the frame perception works on, once per frame
(the result is cached in the raw frame's ``meta``, so the affordance map, the workspace masks and the
lift point share it).  The steps, each switchable in :class:`DepthFilterConfig`:

1. **flying-pixel removal**: where the depth within a 3x3 window spans more than ``edge_jump_m``
   (a depth edge), a reading farther than a tolerance from both the nearest and the farthest
   reading of the window belongs to neither surface (a mixed pixel) and is dropped;
2. **hole filling** along the image rows (the baseline's direction): a gap of up to
   ``max_hole_px`` between readings of one surface is interpolated, one at a depth edge takes the
   farther reading -- holes at a depth edge are the projector's shadow on the background;
3. **the table plane**: a RANSAC fit of the deprojected cloud (world frame, hypotheses within
   ``plane_max_tilt`` of horizontal, seeded), refined by least squares on its inliers; the robust
   standard deviation of the inliers' residuals is the depth noise floor.  Heights above the table
   (:func:`skills.perception.geometry.height_above_table`) are then distances to this plane, so a
   calibration error in the camera pose or a table that is not at z = 0 no longer reads as objects;
4. **edge-preserving denoising**: a guided filter (He, Sun & Tang, "Guided image filtering", 2010)
   of the depth by itself, box radius ``smooth_radius_px``, with ``eps = (smooth_eps_sigmas *
   noise)^2``: windows whose depth varies less than the noise are averaged, windows across an edge
   or over a curved surface are kept.

The prepared frame's ``meta`` holds ``table_plane`` (:class:`TablePlane`), ``depth_noise_m`` (noise
floor of the raw depth, m), ``filtered_noise_m`` (of the filtered depth) and ``prepared`` (True).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import cv2
import numpy as np

from robots.interface import RGBDFrame


@dataclass(frozen=True)
class DepthFilterConfig:
    """Switches and parameters of :func:`prepared` (SI units; pixels where said).

    Attributes:
        remove_flying: step 1.  fill_holes: step 2.  fit_table: step 3.  smooth: step 4.
        edge_jump_m: depth spread in a window that makes it a depth edge, m.
        flying_tolerance_m: a reading within this of the near or the far side of an edge is kept, m
            (at least 3 noise sigmas and a quarter of the jump are allowed too).
        max_hole_px: widest gap along a row that is filled, pixels.
        plane_samples: cloud points the RANSAC draws its hypotheses from and scores them on.
        plane_hypotheses: RANSAC hypotheses.
        plane_inlier_m: RANSAC inlier distance, m.
        plane_max_tilt: largest tilt of the table plane from the world horizontal, rad.
        smooth_radius_px: box radius of the guided filter, pixels.
        smooth_eps_sigmas: the guided filter's eps in noise sigmas (see the module docstring).
        smooth_eps_min_m: the least eps, as a depth, m (so that an ideal image is left as it is).
        seed: seeds the RANSAC draws.
    """

    remove_flying: bool = True
    fill_holes: bool = True
    fit_table: bool = True
    smooth: bool = True
    edge_jump_m: float = 0.01
    flying_tolerance_m: float = 0.004
    max_hole_px: int = 12
    plane_samples: int = 3000
    plane_hypotheses: int = 48
    plane_inlier_m: float = 0.006
    plane_max_tilt: float = np.radians(10.0)
    smooth_radius_px: int = 5
    smooth_eps_sigmas: float = 3.0
    smooth_eps_min_m: float = 0.0005
    seed: int = 0

    @property
    def enabled(self) -> bool:
        """True when any step runs."""
        return self.remove_flying or self.fill_holes or self.fit_table or self.smooth


#: Every step on: what the cell uses.
DEFAULT_FILTER = DepthFilterConfig()
#: Every step off: the raw frame (for measuring what the steps buy).
NO_FILTER = DepthFilterConfig(remove_flying=False, fill_holes=False, fit_table=False, smooth=False)


@dataclass(frozen=True)
class TablePlane:
    """The table top in the world frame: height(p) = normal . p - offset (metres, normal pointing up).

    Attributes:
        normal: unit (3,) normal, world frame, z > 0.
        offset: normal . p of the points on the plane, m.
        inliers: fraction of the sampled cloud within the inlier distance.
        inlier_m: the inlier distance the fit ended with (at least 3 noise sigmas), m.
    """

    normal: np.ndarray
    offset: float
    inliers: float
    inlier_m: float

    def height(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of world points (..., 3) above the plane, m."""
        return points @ self.normal - self.offset


def prepared(frame: RGBDFrame, config: DepthFilterConfig = DEFAULT_FILTER) -> RGBDFrame:
    """The frame perception works on: ``frame`` with its depth filtered and its table plane found
    (module docstring); computed once per frame and config, then taken from ``frame.meta``."""
    if frame.meta.get("prepared") or not config.enabled:
        return frame
    cache = frame.meta.setdefault("_prepared", {})
    if config not in cache:
        cache[config] = _prepare(frame, config)
    return cache[config]


def _prepare(frame: RGBDFrame, config: DepthFilterConfig) -> RGBDFrame:
    depth = _readings(np.asarray(frame.depth, dtype=np.float32))
    if config.remove_flying:  # in place: depth is this function's own copy (each copy costs a pass)
        remove_flying_pixels(depth, config.edge_jump_m, config.flying_tolerance_m, in_place=True)
    if config.fill_holes:
        fill_holes(depth, config.edge_jump_m, config.max_hole_px, in_place=True)
    meta: dict = {"prepared": True, "sensor": frame.meta.get("sensor")}
    noise, plane = 0.0, None
    if config.fit_table:
        raw = RGBDFrame(frame.rgb, depth, frame.intrinsics, frame.world_T_camera)
        points = _world_points(raw, config.plane_samples)
        plane = _fit_plane(points, config)
        if plane is not None:
            noise = _noise_about(points, plane)
            meta |= {"table_plane": plane, "depth_noise_m": noise}
    if config.smooth:
        eps = max(config.smooth_eps_min_m, config.smooth_eps_sigmas * noise)
        depth = guided_smooth(depth, config.smooth_radius_px, eps, in_place=True)
    out = RGBDFrame(frame.rgb, depth, frame.intrinsics, frame.world_T_camera, frame.t, meta)
    if plane is not None:
        meta["filtered_noise_m"] = plane_noise(out, plane, config) if config.smooth else noise
    return out


def _readings(depth: np.ndarray) -> np.ndarray:
    """A copy of ``depth`` (float32 HxW, m) with NaN, inf and values <= 0 set to 0 (no reading):
    ``np.where((depth > 0) & (depth < inf), depth, 0)`` in three OpenCV passes (a fifth of the cost)."""
    out = cv2.threshold(depth, 0, 0, cv2.THRESH_TOZERO)[1]  # <= 0 -> 0 (NaN stays)
    cv2.threshold(out, float(np.finfo(np.float32).max), 0, cv2.THRESH_TOZERO_INV, dst=out)  # inf -> 0
    cv2.patchNaNs(out, 0)
    return out


def remove_flying_pixels(depth: np.ndarray, edge_jump_m: float, tolerance_m: float, *,
                         in_place: bool = False) -> np.ndarray:
    """``depth`` (float32 HxW, m, 0 = none) with the readings that lie between the two sides of a
    depth edge set to 0 (step 1 of the module docstring); ``in_place``: ``depth`` itself, changed."""
    kernel = np.ones((3, 3), np.uint8)
    far = cv2.dilate(depth, kernel)
    near = cv2.erode(np.where(depth > 0, depth, np.float32(np.inf)), kernel)
    edge = np.flatnonzero(far - near > edge_jump_m)  # no readings nearby: 0 - inf, no edge
    z, lo, hi = depth.ravel()[edge], near.ravel()[edge], far.ravel()[edge]
    tolerance = np.maximum(np.float32(tolerance_m), np.float32(0.25) * (hi - lo))
    flying = edge[(z > 0) & (z - lo > tolerance) & (hi - z > tolerance)]
    out = depth if in_place else depth.copy()
    out.ravel()[flying] = 0
    return out


def fill_holes(depth: np.ndarray, edge_jump_m: float, max_width_px: int, *, in_place: bool = False) -> np.ndarray:
    """``depth`` with its missing readings (0) filled along the image rows -- the baseline's direction,
    along which the projector's shadows run (step 2): a gap between two readings of one surface
    (closer than ``edge_jump_m``) is interpolated between them, a gap at a depth edge takes the
    farther reading (the shadow lies on the background).  Gaps wider than ``max_width_px`` stay 0.
    ``in_place``: ``depth`` (float32) itself, filled."""
    out = depth if in_place else depth.astype(np.float32, copy=True)
    valid = out > 0
    w = out.shape[1]
    holes = np.flatnonzero(~valid)
    if holes.size == 0 or holes.size == out.size:
        return out
    rows, cols = np.divmod(holes, w)
    left = _nearest_reading(valid, rows, cols, -1, max_width_px)
    right = _nearest_reading(valid, rows, cols, 1, max_width_px)
    has_left, has_right = left >= 0, right < w
    d_left = out[rows, np.maximum(left, 0)]
    d_right = out[rows, np.minimum(right, w - 1)]
    both = has_left & has_right
    with np.errstate(divide="ignore", invalid="ignore"):
        across = d_left + (d_right - d_left) * ((cols - left) / (right - left)).astype(np.float32)
    far = np.where(both, np.maximum(d_left, d_right), np.where(has_left, d_left, d_right))
    fill = np.where(both & (np.abs(d_right - d_left) < edge_jump_m), across, far)
    # a gap closed on both sides, or running from a reading to the image's border, no wider than allowed
    ok = (both & (right - left - 1 <= max_width_px)) | (has_left & ~has_right & (w - 1 - left <= max_width_px)) | (
        has_right & ~has_left & (right <= max_width_px))
    out[rows[ok], cols[ok]] = fill[ok]
    return out


def _nearest_reading(valid: np.ndarray, rows: np.ndarray, cols: np.ndarray, direction: int,
                     reach: int) -> np.ndarray:
    """Column of the nearest reading in ``direction`` (-1 left, +1 right) of each pixel (rows, cols)
    within ``reach + 1`` pixels; -1 (left) or the image width (right) where there is none that near.
    O(holes x reach), not O(image)."""
    w = valid.shape[1]
    found = np.full(rows.shape, -1 if direction < 0 else w, dtype=np.int64)
    pending = np.arange(rows.size)
    for step in range(1, reach + 2):
        c = cols[pending] + direction * step
        inside = (c >= 0) & (c < w)
        hit = np.zeros(pending.size, bool)
        hit[inside] = valid[rows[pending[inside]], c[inside]]
        found[pending[hit]] = c[hit]
        pending = pending[~hit & inside]
        if pending.size == 0:
            break
    return found


def guided_smooth(depth: np.ndarray, radius_px: int, eps_m: float, *, in_place: bool = False) -> np.ndarray:
    """Self-guided filter of ``depth`` (float32 HxW, m, 0 = none; step 4): edge-preserving, O(1) per
    pixel (box filters).  Missing readings stay 0 and do not pull their neighbours.  ``in_place``:
    ``depth`` is used up as scratch (the result is a new array either way).

    The filter's coefficients are computed at half resolution and interpolated back (He & Sun's
    "fast guided filter", 2015): the box windows are smooth, so little is lost, at a quarter of the cost.
    """
    valid = depth > 0
    if not valid.any():
        return depth
    h, w = depth.shape
    centre = np.float32(np.median(depth[::8, ::8][valid[::8, ::8]])) if valid[::8, ::8].any() else np.float32(0)
    weight = valid.view(np.uint8).astype(np.float32)
    i = depth if in_place else depth.copy()
    i -= centre  # centred: float32 keeps the variance
    i *= weight  # 0 (or -0) where there is no reading
    half = (max(1, w // 2), max(1, h // 2))
    i_s, w_s = (cv2.resize(x, half, interpolation=cv2.INTER_AREA) for x in (i, weight))
    r = max(1, int(round(radius_px / 2)))
    size = (2 * r + 1, 2 * r + 1)

    def box(x: np.ndarray) -> np.ndarray:
        return cv2.boxFilter(x, -1, size, normalize=True, borderType=cv2.BORDER_REFLECT)

    count = np.maximum(box(w_s), np.float32(1e-3))
    with np.errstate(divide="ignore", invalid="ignore"):
        i_n = np.where(w_s > 0, i_s / np.maximum(w_s, np.float32(1e-3)), 0).astype(np.float32)
    mean = box(i_n * w_s) / count
    var = np.maximum(box(i_n * i_n * w_s) / count - mean * mean, 0)
    a = var / (var + np.float32(eps_m * eps_m))
    b = mean - a * mean
    out = cv2.resize(box(a), (w, h), interpolation=cv2.INTER_LINEAR)
    out *= i
    out += cv2.resize(box(b), (w, h), interpolation=cv2.INTER_LINEAR)
    out += centre
    out *= weight  # missing readings stay 0
    return out


def _world_points(frame: RGBDFrame, samples: int) -> np.ndarray:
    """World points (N, 3) of the valid pixels of a regular grid of about ``samples`` pixels."""
    h, w = frame.shape
    step = max(1, int(np.sqrt(h * w / max(1, samples))))
    rows, cols = np.mgrid[step // 2:h:step, step // 2:w:step]
    z = frame.depth[rows, cols].astype(np.float64)
    keep = np.isfinite(z) & (z > 0)
    rows, cols, z = rows[keep], cols[keep], z[keep]
    k = frame.intrinsics
    cam = np.stack([(cols - k.cx) * z / k.fx, (rows - k.cy) * z / k.fy, z], axis=1)
    return cam @ frame.world_T_camera[:3, :3].T + frame.world_T_camera[:3, 3]


def fit_table_plane(frame: RGBDFrame, config: DepthFilterConfig = DEFAULT_FILTER) -> TablePlane | None:
    """The table top: the near-horizontal plane with the most cloud points within
    ``plane_inlier_m`` (RANSAC over ``plane_samples`` points), refined by least squares on its
    inliers; None when the frame has too few readings."""
    return _fit_plane(_world_points(frame, config.plane_samples), config)


def _fit_plane(points: np.ndarray, config: DepthFilterConfig) -> TablePlane | None:
    """:func:`fit_table_plane` of the world points (N, 3)."""
    if len(points) < 50:
        return None
    triples = points[_hypothesis_draws(config.seed, len(points), config.plane_hypotheses)]
    normals = np.cross(triples[:, 1] - triples[:, 0], triples[:, 2] - triples[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    ok = lengths > 1e-9
    normals = normals[ok] / lengths[ok, None]
    normals *= np.sign(normals[:, 2:3] + 1e-12)
    upright = normals[:, 2] >= np.cos(config.plane_max_tilt)
    if not upright.any():
        return None
    normals, anchors = normals[upright], triples[ok][upright, 0]
    residuals = np.abs(points @ normals.T - np.sum(normals * anchors, axis=1))
    counts = (residuals < config.plane_inlier_m).sum(axis=0)
    best = int(np.argmax(counts))
    threshold = config.plane_inlier_m
    normal, offset = normals[best], float(normals[best] @ anchors[best])
    for _ in range(2):  # least squares on the inliers, then on the inliers of the refined plane
        residual = points @ normal - offset
        threshold = max(config.plane_inlier_m, 3.0 * _robust_sigma(residual[np.abs(residual) < 3 * threshold]))
        inliers = points[np.abs(residual) < threshold]
        centroid = inliers.mean(axis=0)
        normal = np.linalg.svd(inliers - centroid, full_matrices=False)[2][2]
        normal = normal if normal[2] > 0 else -normal
        offset = float(normal @ centroid)
    share = float(np.mean(np.abs(points @ normal - offset) < threshold))
    return TablePlane(normal, offset, share, threshold)


@functools.lru_cache(maxsize=64)
def _hypothesis_draws(seed: int, points: int, hypotheses: int) -> np.ndarray:
    """(hypotheses, 3) indices into ``points`` cloud points: the RANSAC's draws, seeded.  The same
    seed and sizes give the same draws, so they are kept (making a Generator costs more than the
    fit's arithmetic); read-only."""
    draws = np.random.default_rng(seed).integers(0, points, (hypotheses, 3))
    draws.flags.writeable = False
    return draws


def _robust_sigma(values: np.ndarray) -> float:
    """1.4826 x the median absolute deviation (the standard deviation of Gaussian values), 0 if empty."""
    if values.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(values - np.median(values))))


def plane_noise(frame: RGBDFrame, plane: TablePlane, config: DepthFilterConfig = DEFAULT_FILTER) -> float:
    """Robust standard deviation (1.4826 x median absolute residual) of the table's points about
    ``plane``, m: the depth noise floor at the table's range."""
    return _noise_about(_world_points(frame, config.plane_samples), plane)


def _noise_about(points: np.ndarray, plane: TablePlane) -> float:
    """:func:`plane_noise` of the world points (N, 3)."""
    residual = plane.height(points)
    return _robust_sigma(residual[np.abs(residual) < plane.inlier_m])
