"""The analytic suction affordance: high where a suction cup would sit on a flat, upward-facing patch.

This is the hand-made baseline of Zeng et al. (the paper's reference [affordance]) that the
Affordance ConvNet replaces.  It works on the prepared frame (:func:`skills.perception.depth_filter.prepared`:
flying pixels removed, holes filled, depth denoised, the table found by a plane fit).  Per pixel:

1. surface normals from the deprojected point cloud (cross product of Sobel tangents, camera frame);
2. flatness: the mean of the unit normals over a window inside the cup's rim has length ~1 on a
   flat patch and less where the window straddles an edge or a curved surface; on a noisy frame the
   shortfall the table shows (flat, so it is the noise's) is taken off first, so that the seal
   margin is judged against the noise floor rather than against a perfect depth image;
3. uprightness: the angle between the mean normal and the world's vertical;
4. foreground: only points higher than ``min_height`` above the table -- and than ``noise_margin``
   depth-noise sigmas, so that noise on the table does not read as objects -- can be lifted, in
   patches wider than a speckle (a morphological opening);
5. the score weighted by the distance to the edge of its flat face, then a Gaussian blur, so the
   map peaks in the middle of a face, where the rim has the most margin and the object's centre
   is nearest (a broad face gives a broad hump, not a plateau);
6. each blob of the blurred map is scaled back up to the best score inside it, so that the blur
   shapes a small face (a 40 mm cube top: the cup fits with 4 mm to spare) without flattening it
   (without this step its peak falls to ~0.1 while the seal model seals it).

It sees geometry only, so two touching boxes of equal height form one flat surface and the map
peaks on their junction, the middle of that surface: the paper's "gathering" failure, on purpose.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np

from robots.interface import RGBDFrame
from skills.perception.depth_filter import DEFAULT_FILTER, DepthFilterConfig, prepared
from skills.perception.geometry import height_above_table, ray_slopes, valid_depth, world_up_in_camera


@dataclass(frozen=True)
class AnalyticConfig:
    """Parameters of :func:`analytic_affordance` (SI units).

    Attributes:
        cup_radius: suction cup rim radius, metres; sets the flatness window.
        window: radius of the round flatness window in cup radii.  Round, so a face scores the
            same at any yaw; a little inside the rim, since the depth blur and the normals' stencil
            bend the normals within ~3 mm of an edge: a 40 mm face (the cup fits with 4 mm to
            spare) scores ~1 and a 30 mm one 0.
        table_height: world z of the table top, metres.
        min_height: height above the table a point needs to count as an object, metres.
        flatness_tolerance: the value of 1 - |mean normal| at which flatness reaches 0 (a window half
            on each side of a 36° fold has 1 - |mean normal| = 0.05).
        max_tilt: surface tilt from horizontal at which the uprightness score reaches 0, radians
            (the composite hand seals up to 30°).
        smoothing: Gaussian blur sigma of the score as a fraction of the cup radius in pixels.
        depth_blur: Gaussian blur sigma of the depth before the normals, metres on the objects
            (suppresses sensor noise; also fills holes narrower than the blur).
        keep_peaks: scale each blob of the blurred map back up to the best unblurred score in it
            (step 6 of the module docstring).
        centre_faces: before the blur, weight each pixel by its distance to the edge of its flat
            face, so the map peaks where the rim has the most margin (step 5).
        noise_margin: the foreground threshold is at least this many times the depth noise floor
            the table plane fit measured (step 4).
        depth_filter: the depth preprocessing (``NO_FILTER``: the raw frame and the table at
            ``table_height``).
    """

    cup_radius: float = 0.016
    window: float = 0.85
    table_height: float = 0.0
    min_height: float = 0.005
    flatness_tolerance: float = 0.05
    max_tilt: float = np.radians(30.0)
    smoothing: float = 0.35
    depth_blur: float = 0.002
    keep_peaks: bool = True
    centre_faces: bool = True
    noise_margin: float = 3.0
    depth_filter: DepthFilterConfig = DEFAULT_FILTER


def analytic_affordance(frame: RGBDFrame, config: AnalyticConfig = AnalyticConfig(),
                        stage_ms: dict[str, float] | None = None) -> np.ndarray:
    """Suction affordance of every pixel of ``frame``, float32 HxW in [0, 1] (0 on the table and
    where depth is missing).

    ``stage_ms``, when given, receives the milliseconds each stage took (keys ``preprocess``,
    ``foreground``, ``smooth``, ``normals``, ``flatness``, ``score``, ``shape``), added to what it holds,
    so a caller can sum over frames; the benchmark prints them.

    Cost: the stages that the table's noise floor needs (depth blur, normals, window means) run on
    the whole frame; the score only at the foreground's pixels (it is 0 elsewhere), and its shaping
    only on boxes around groups of foreground with a margin wider than the blur's reach
    (:func:`_regions`), which gives the same map as the whole frame would.
    """
    clock = _StageClock(stage_ms)
    frame = prepared(frame, config.depth_filter)
    clock.lap("preprocess")
    depth = np.asarray(frame.depth, dtype=np.float32)
    clean = bool(frame.meta.get("prepared"))  # prepared depth is finite and >= 0 (0: no reading)
    valid = depth > 0 if clean else valid_depth(depth)
    height = height_above_table(frame, config.table_height)
    noise = frame.meta.get("depth_noise_m", 0.0)
    min_height = max(config.min_height, config.noise_margin * noise)
    with np.errstate(invalid="ignore"):
        foreground = valid & (height > min_height)
    if noise > 0:
        speck = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
        foreground = cv2.morphologyEx(foreground.view(np.uint8), cv2.MORPH_OPEN, speck).view(bool)
    corners = _pieces(foreground)
    if len(corners) == 0:
        return np.zeros(depth.shape, np.float32)
    x0, y0 = corners[:, :2].min(axis=0)
    x1, y1 = corners[:, 2:].max(axis=0)
    inner = np.s_[y0:y1, x0:x1]
    px_per_metre = _px_per_metre(frame, depth[inner][foreground[inner]])  # the same readings, in the same order
    cup_radius_px = px_per_metre * config.cup_radius
    blur_sigma = config.smoothing * cup_radius_px
    regions = _regions(corners, _gaussian_reach(blur_sigma) + 2 * _CLOSE_REACH + 1, depth.shape)
    clock.lap("foreground")

    smooth = _smooth_depth(depth if clean else np.where(valid, depth, np.float32(0)), valid,
                           max(0.5, px_per_metre * config.depth_blur))
    clock.lap("smooth")
    normals, has_normal = _surface_normals(frame, smooth)
    clock.lap("normals")
    means = _disk_means([*normals, has_normal], cup_radius_px * config.window)
    noise_deficit = np.float32(0)
    if noise > 0:
        pick = np.s_[::4, ::4]
        with np.errstate(invalid="ignore"):
            table = valid[pick] & ~foreground[pick] & (height[pick] < min_height)
        noise_deficit = _noise_deficit([_every_fourth(m, depth.shape) for m in means], table)
    clock.lap("flatness")

    up = world_up_in_camera(frame)
    out = np.zeros(depth.shape, np.float32)
    for region in regions:
        inside = foreground[region]
        score = _face_score([_upsampled(m, region, depth.shape) for m in means], inside, noise_deficit, up, config)
        clock.lap("score")
        if config.smoothing > 0:
            shaped = score * _distance_inside(score > 0.5) if config.centre_faces else score
            blurred = cv2.GaussianBlur(shaped, (0, 0), blur_sigma)
            score = _restore_peaks(blurred, score) if config.keep_peaks else blurred
        out[region] = np.clip(score, 0, 1, out=score)
        out[region] *= inside
        clock.lap("shape")
    return out


def _face_score(means: list[np.ndarray], foreground: np.ndarray, noise_deficit: np.float32, up: np.ndarray,
                config: AnalyticConfig) -> np.ndarray:
    """Flatness times uprightness (steps 2-4 of the module docstring) from the window means (x, y, z,
    count) over a region, at its ``foreground`` pixels; 0 elsewhere."""
    pixels = np.nonzero(foreground)  # the score is 0 elsewhere: computed on these only
    sx, sy, sz, count = (m[pixels] for m in means)
    length = np.sqrt(sx * sx + sy * sy + sz * sz)
    with np.errstate(divide="ignore", invalid="ignore"):
        deficit = 1.0 - length / count
        deficit -= noise_deficit
        flatness = 1.0 - deficit / np.float32(config.flatness_tolerance)
        cos_tilt = (up[0] * sx + up[1] * sy + up[2] * sz) / length
    cos_max = np.float32(np.cos(config.max_tilt))
    upright = (cos_tilt - cos_max) / (np.float32(1.0) - cos_max)
    score = np.zeros(foreground.shape, np.float32)
    score[pixels] = _unit(flatness) * _unit(upright)
    return score


#: Side, pixels, of the cells :func:`_pieces` finds the foreground's pieces on.
_PIECE_CELL = 4


def _pieces(foreground: np.ndarray) -> np.ndarray:
    """Boxes (N, 4: x0, y0, x1, y1, pixels, ends exclusive) that hold the pieces of ``foreground``
    (bool HxW), each to the cell of :data:`_PIECE_CELL` pixels: the 8-connected components of the
    cells that hold any foreground (a component's statistics cost 10x less on the cells)."""
    cell = _PIECE_CELL
    h, w = foreground.shape
    mask = foreground.view(np.uint8)
    if h % cell or w % cell:
        mask = cv2.copyMakeBorder(mask, 0, -h % cell, 0, -w % cell, cv2.BORDER_CONSTANT, value=0)
    # each cell's maximum: dilate toward the cell's corner, then take the corner's pixel
    anyone = cv2.dilate(mask, np.ones((cell, cell), np.uint8), anchor=(0, 0), borderType=cv2.BORDER_CONSTANT,
                        borderValue=0)
    cells = cv2.resize(anyone, (mask.shape[1] // cell, mask.shape[0] // cell), interpolation=cv2.INTER_NEAREST)
    count, _, stats, _ = cv2.connectedComponentsWithStats(cells, connectivity=8)
    corners = np.concatenate([stats[1:, :2], stats[1:, :2] + stats[1:, 2:4]], axis=1) * cell
    return np.minimum(corners, [w, h, w, h])


#: More pieces of foreground than this and :func:`_regions` gives their joint box without sorting them.
_MAX_REGIONS = 48


def _regions(corners: np.ndarray, margin: int, shape: tuple[int, int]) -> list[tuple[slice, slice]]:
    """Disjoint boxes (row and column slices within ``shape``) that hold every piece of foreground
    (``corners``: x0, y0, x1, y1 of each, pixels, ends exclusive) with ``margin`` pixels around it.

    Grown boxes that overlap are merged, until none does.  Pieces in boxes apart are then more than
    two margins apart, so nothing of one (blur, blob, closing) reaches the other, and each box gives
    what the whole frame would.
    """
    grown = np.concatenate([corners[:, :2] - margin, corners[:, 2:] + margin], axis=1)
    grown = np.clip(grown, 0, [shape[1], shape[0], shape[1], shape[0]]).tolist()
    if len(grown) > _MAX_REGIONS:
        grown = [[min(b[0] for b in grown), min(b[1] for b in grown), max(b[2] for b in grown),
                  max(b[3] for b in grown)]]
    boxes: list[list[int]] = []
    for box in grown:
        while True:  # absorb every kept box this one overlaps, then keep it
            hit = next((i for i, b in enumerate(boxes)
                        if b[0] < box[2] and box[0] < b[2] and b[1] < box[3] and box[1] < b[3]), None)
            if hit is None:
                break
            b = boxes.pop(hit)
            box = [min(b[0], box[0]), min(b[1], box[1]), max(b[2], box[2]), max(b[3], box[3])]
        boxes.append(box)
    return [(slice(y0, y1), slice(x0, x1)) for x0, y0, x1, y1 in boxes]


#: Reach, pixels, of each of the two steps (dilation, erosion) of the closing in :func:`_distance_inside`
#: (its 5x5 disk).
_CLOSE_REACH = 2


def _gaussian_reach(sigma_px: float) -> int:
    """Half width, pixels, of the kernel ``cv2.GaussianBlur(..., (0, 0), sigma_px)`` uses on float32
    images (OpenCV's size rule: 2 * round(4 sigma) + 1, made odd)."""
    return (int(round(sigma_px * 4 * 2 + 1)) | 1) // 2


def _unit(values: np.ndarray) -> np.ndarray:
    """``values`` clipped to [0, 1], NaN read as 0 (in place)."""
    return np.minimum(np.fmax(values, 0, out=values), 1, out=values)


class _StageClock:
    """Adds the milliseconds since the previous lap to ``laps[name]`` (nothing when ``laps`` is None)."""

    def __init__(self, laps: dict[str, float] | None) -> None:
        self.laps = laps
        self.last = time.perf_counter() if laps is not None else 0.0

    def lap(self, name: str) -> None:
        if self.laps is not None:
            now = time.perf_counter()
            self.laps[name] = self.laps.get(name, 0.0) + 1e3 * (now - self.last)
            self.last = now


def _noise_deficit(means: list[np.ndarray], table: np.ndarray) -> np.float32:
    """The flatness deficit 1 - |mean normal| that depth noise alone gives: its median over the
    table, which is flat.  ``means``: the window means (x, y, z, count) and ``table`` (bool) at the
    pixels sampled (every 4th pixel of every 4th row)."""
    x, y, z, n = (m[table] for m in means)
    with np.errstate(divide="ignore", invalid="ignore"):
        sample = 1.0 - np.sqrt(x * x + y * y + z * z) / n
    sample = sample[np.isfinite(sample)]
    return np.float32(max(0.0, float(np.median(sample)))) if sample.size > 100 else np.float32(0)


def _distance_inside(mask: np.ndarray) -> np.ndarray:
    """float32 HxW: the distance, pixels, from each pixel of ``mask`` to the nearest pixel outside it
    (0 outside).  Holes of a few pixels (missing depth readings) are closed first, so that they do
    not pull the peak off the middle of a face."""
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
    closed = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, disk)
    return cv2.distanceTransform(closed, cv2.DIST_L2, 3)


#: Blurred scores below this belong to no blob (:func:`_restore_peaks`).
BLOB_FLOOR = 0.01


#: Up to this many blobs :func:`_restore_peaks` scales each in its own bounding box (a blob is a
#: face or two; a cluttered scene has a dozen), beyond it all at once.
_BLOBS_ONE_BY_ONE = 64


def _restore_peaks(blurred: np.ndarray, sharp: np.ndarray) -> np.ndarray:
    """``blurred`` with each of its blobs (8-connected, above ``BLOB_FLOOR``) scaled so that its
    maximum equals the maximum of ``sharp`` inside the blob (``sharp`` >= 0)."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats((blurred > BLOB_FLOOR).view(np.uint8),
                                                               connectivity=8)
    if count <= 1:
        return blurred
    if count > _BLOBS_ONE_BY_ONE:
        flat = labels.ravel()
        blurred_max = np.zeros(count, np.float32)
        sharp_max = np.zeros(count, np.float32)
        np.maximum.at(blurred_max, flat, blurred.ravel())
        np.maximum.at(sharp_max, flat, sharp.ravel())
        gain = np.divide(sharp_max, blurred_max, out=np.zeros(count, np.float32), where=blurred_max > 0)
        gain[0] = 1.0  # below the floor: left as it is
        return blurred * gain[labels]
    out = blurred.copy()
    for blob in range(1, count):
        x, y, w, h = stats[blob, :4]
        box = np.s_[y:y + h, x:x + w]
        inside = labels[box] == blob
        blurred_max = np.float32(cv2.minMaxLoc(blurred[box], inside.view(np.uint8))[1])  # > BLOB_FLOOR
        gain = np.float32(cv2.minMaxLoc(sharp[box], inside.view(np.uint8))[1]) / blurred_max
        np.multiply(blurred[box], gain, out=out[box], where=inside)
    return out


def _disk_means(channels: list[np.ndarray], radius_px: float) -> list[np.ndarray]:
    """The mean of each of ``channels`` (float32 HxW) over the disk of ``radius_px`` around every
    pixel (zero outside the image), at half resolution (H/2 x W/2; :func:`_upsampled` and
    :func:`_every_fourth` read it at full resolution).

    Half resolution: 4x fewer pixels and a 4x smaller kernel; the window is smooth, so little is
    lost.  The disk is a sum of separable filters, one per distinct width of its rows (a box along
    the row times the rows of that width), which costs a third of a direct 2-D convolution (an FFT
    one, at this size).
    """
    h, w = channels[0].shape
    size = (max(1, w // 2), max(1, h // 2))
    radius = max(radius_px / 2, 1.0)
    reach = int(np.ceil(radius))
    r = np.arange(-reach, reach + 1, dtype=np.float32)
    widths = (r[:, None] ** 2 + r[None, :] ** 2 <= radius**2).sum(axis=1)
    scale = np.float32(1.0 / widths.sum())
    parts = [((widths == width).astype(np.float32), np.full(width, scale, np.float32))
             for width in np.unique(widths[widths > 0])]
    out = []
    part = None
    for channel in channels:
        half = cv2.resize(channel, size, interpolation=cv2.INTER_AREA)
        means = cv2.sepFilter2D(half, -1, parts[0][1], parts[0][0], borderType=cv2.BORDER_CONSTANT)
        for rows, row_box in parts[1:]:
            part = cv2.sepFilter2D(half, -1, row_box, rows, dst=part, borderType=cv2.BORDER_CONSTANT)
            means += part
        out.append(means)
    return out


def _is_half(half: np.ndarray, shape: tuple[int, int]) -> bool:
    """True when ``shape`` is exactly twice ``half``'s (even sides), so the upsampling is a 2x one."""
    return shape[0] % 2 == 0 and shape[1] % 2 == 0 and half.shape == (shape[0] // 2, shape[1] // 2)


def _upsampled(half: np.ndarray, roi: tuple[slice, slice], shape: tuple[int, int]) -> np.ndarray:
    """``cv2.resize(half, (W, H), INTER_LINEAR)[roi]`` for ``shape`` (H, W), computed on the ROI only:
    resizing the crop of ``half`` under the ROI, one pixel wider each side, by 2 gives the very
    same pixels (the pixel grids line up; the crop's edge pixels, where resize clamps, are cut off)."""
    h, w = shape
    if not _is_half(half, shape):
        return cv2.resize(half, (w, h), interpolation=cv2.INTER_LINEAR)[roi]
    rows, cols = roi
    r0, c0 = max(0, rows.start // 2 - 1), max(0, cols.start // 2 - 1)
    r1, c1 = min(h // 2, rows.stop // 2 + 2), min(w // 2, cols.stop // 2 + 2)
    big = cv2.resize(half[r0:r1, c0:c1], (2 * (c1 - c0), 2 * (r1 - r0)), interpolation=cv2.INTER_LINEAR)
    return big[rows.start - 2 * r0:rows.stop - 2 * r0, cols.start - 2 * c0:cols.stop - 2 * c0]


def _every_fourth(half: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """``cv2.resize(half, (W, H), INTER_LINEAR)[::4, ::4]`` for ``shape`` (H, W) without the full
    image: full-resolution pixel 4i lies at 2i - 1/4 of a half-resolution grid (clamped at 0), which
    ``cv2.remap`` interpolates to the same values (a quarter of a pixel is exact in its weights)."""
    h, w = shape
    if not _is_half(half, shape):
        return cv2.resize(half, (w, h), interpolation=cv2.INTER_LINEAR)[::4, ::4]
    cols = np.maximum(np.arange(0, w, 4, dtype=np.float32) / 2 - np.float32(0.25), 0)
    rows = np.maximum(np.arange(0, h, 4, dtype=np.float32) / 2 - np.float32(0.25), 0)
    map_x, map_y = np.meshgrid(cols, rows)
    return cv2.remap(half, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def _px_per_metre(frame: RGBDFrame, object_depths: np.ndarray) -> float:
    """Pixels per metre across the image at the objects' typical (median) depth."""
    return frame.intrinsics.fx / float(np.median(object_depths[:: max(1, object_depths.size // 4096)]))


def _smooth_depth(depth: np.ndarray, valid: np.ndarray, sigma_px: float) -> np.ndarray:
    """``depth`` (0 where ``valid`` is not) blurred by a Gaussian of ``sigma_px`` over its readings
    only (normalised convolution), which also fills holes narrower than the blur; 0 where no reading
    is near."""
    total = cv2.GaussianBlur(depth, (0, 0), sigma_px)
    weight = cv2.GaussianBlur(valid.view(np.uint8).astype(np.float32), (0, 0), sigma_px)
    out = np.zeros_like(total)
    with np.errstate(divide="ignore", invalid="ignore"):
        np.divide(total, weight, out=out, where=weight > 0.05)
    return out


def _surface_normals(frame: RGBDFrame, depth: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """Unit normals in the camera frame, pointing toward the camera, as three float32 HxW components
    (0 where unknown), and the float32 HxW mask (1, else 0) of pixels that have one: those whose 3x3
    neighbourhood has depth (``depth`` > 0).

    The normal is the cross product of the point cloud's tangents dP/drow x dP/dcol.  With
    P = z * (a, b, 1), a = x/z of the column and b = y/z of the row, it is proportional to
    (fx dz/dcol, fy dz/drow, -(z + a fx dz/dcol + b fy dz/drow)).  The Sobel stencils reach the
    3x3 neighbourhood, so a pixel has a normal where all of it has depth (``depth``: finite, 0 where
    missing); there the length is at least z > 0.
    """
    k = frame.intrinsics
    z = depth
    a, b = ray_slopes(k, z.shape)
    nx = cv2.Sobel(z, cv2.CV_32F, 1, 0, ksize=3, scale=np.float32(k.fx) / 8)
    ny = cv2.Sobel(z, cv2.CV_32F, 0, 1, ksize=3, scale=np.float32(k.fy) / 8)
    # the stencils reach the 3x3 neighbourhood: a normal where all of it has depth
    has_normal = cv2.erode((z > 0).view(np.uint8), np.ones((3, 3), np.uint8)).astype(np.float32)
    nz = a * nx
    nz += z
    nz += b * ny
    np.negative(nz, out=nz)
    length = nx * nx
    length += ny * ny
    length += nz * nz
    np.sqrt(length, out=length)
    length += 1 - has_normal  # >= 1 where there is no normal, unchanged where there is
    inverse = np.divide(has_normal, length, out=length)  # 0 where there is no normal
    for c in (nx, ny, nz):
        c *= inverse
    return [nx, ny, nz], has_normal
