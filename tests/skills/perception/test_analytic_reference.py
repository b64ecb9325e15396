"""The fast analytic affordance says what a plain whole-frame computation of the same map says.

``reference_affordance`` is the map written without any of the shortcuts that make
:func:`skills.perception.analytic.analytic_affordance` fast (whole frame instead of the foreground's
box, a direct 2-D disk convolution, full-resolution window means, one ``ufunc.at`` pass for the blob
peaks); on ray-cast scenes of boxes seen by an ideal and by a D435-like camera both give the same
map to float rounding and the same top-1 pixel.
"""

from __future__ import annotations

import time

import cv2
import numpy as np
import pytest

from robots.interface import RGBDFrame
from robots.layout import CameraMount
from robots.sensor_model import D435, IDEAL
from skills.perception import analytic
from skills.perception.analytic import BLOB_FLOOR, AnalyticConfig, analytic_affordance
from skills.perception.depth_filter import prepared
from skills.perception.geometry import height_above_table, ray_slopes, valid_depth, world_up_in_camera
from skills.perception.synthetic import box_on_table, render_boxes

MOUNT = CameraMount()  # 640 x 480, 0.70 m above the table


def reference_affordance(frame: RGBDFrame) -> np.ndarray:
    """The analytic map of the default :class:`AnalyticConfig`, every step on the whole frame (the
    module docstring of :mod:`skills.perception.analytic`, steps 1-6)."""
    config = AnalyticConfig()
    frame = prepared(frame, config.depth_filter)
    depth = np.asarray(frame.depth, np.float32)
    valid = valid_depth(depth)
    height = height_above_table(frame, config.table_height)
    noise = frame.meta.get("depth_noise_m", 0.0)
    min_height = max(config.min_height, config.noise_margin * noise)
    with np.errstate(invalid="ignore"):
        foreground = valid & (height > min_height)
    if noise > 0:
        speck = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
        foreground = cv2.morphologyEx(foreground.astype(np.uint8), cv2.MORPH_OPEN, speck).astype(bool)
    with np.errstate(invalid="ignore"):
        table = valid & ~foreground & (height < min_height)
    if not foreground.any():
        return np.zeros(depth.shape, np.float32)
    object_depths = depth[foreground]
    px_per_metre = frame.intrinsics.fx / float(np.median(object_depths[:: max(1, object_depths.size // 4096)]))
    cup_px = px_per_metre * config.cup_radius

    # normalised Gaussian blur of the depth, then normals from Sobel tangents
    sigma = max(0.5, px_per_metre * config.depth_blur)
    total = cv2.GaussianBlur(np.where(valid, depth, 0).astype(np.float32), (0, 0), sigma)
    weight = cv2.GaussianBlur(valid.astype(np.float32), (0, 0), sigma)
    with np.errstate(divide="ignore", invalid="ignore"):
        smooth = np.where(weight > 0.05, total / weight, 0).astype(np.float32)
    k = frame.intrinsics
    z = np.where(smooth > 0, smooth, np.float32(np.nan)).astype(np.float32)
    a, b = ray_slopes(k, z.shape)
    nx = cv2.Sobel(z, cv2.CV_32F, 1, 0, ksize=3, scale=np.float32(k.fx) / 8)
    ny = cv2.Sobel(z, cv2.CV_32F, 0, 1, ksize=3, scale=np.float32(k.fy) / 8)
    nz = -(z + a * nx + b * ny)
    length = np.sqrt(nx * nx + ny * ny + nz * nz)
    has_normal = np.isfinite(length) & (length > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        inverse = np.where(has_normal, np.float32(1) / length, np.float32(0))
    channels = [np.nan_to_num(c * inverse, nan=0.0) for c in (nx, ny, nz)] + [has_normal.astype(np.float32)]

    # disk means at half resolution, read back at full resolution
    h, w = depth.shape
    radius = max(cup_px * config.window / 2, 1.0)
    reach = int(np.ceil(radius))
    r = np.arange(-reach, reach + 1, dtype=np.float32)
    disk = (r[:, None] ** 2 + r[None, :] ** 2 <= radius**2).astype(np.float32)
    sx, sy, sz, count = (
        cv2.resize(cv2.filter2D(cv2.resize(c, (w // 2, h // 2), interpolation=cv2.INTER_AREA), -1, disk / disk.sum(),
                                borderType=cv2.BORDER_CONSTANT), (w, h), interpolation=cv2.INTER_LINEAR)
        for c in channels)
    length = np.sqrt(sx * sx + sy * sy + sz * sz)
    up = world_up_in_camera(frame)
    with np.errstate(divide="ignore", invalid="ignore"):
        deficit = 1.0 - length / count
        if noise > 0:
            sample = deficit[::4, ::4][table[::4, ::4]]
            sample = sample[np.isfinite(sample)]
            deficit -= np.float32(max(0.0, float(np.median(sample)))) if sample.size > 100 else np.float32(0)
        flatness = 1.0 - deficit / np.float32(config.flatness_tolerance)
        cos_tilt = (up[0] * sx + up[1] * sy + up[2] * sz) / length
    cos_max = np.float32(np.cos(config.max_tilt))
    upright = (cos_tilt - cos_max) / (np.float32(1.0) - cos_max)
    score = np.clip(np.nan_to_num(flatness, nan=0.0), 0, 1) * np.clip(np.nan_to_num(upright, nan=0.0), 0, 1)
    score *= foreground

    # centre the faces, blur, give each blob back its best sharp score
    closed = cv2.morphologyEx((score > 0.5).astype(np.uint8), cv2.MORPH_CLOSE,
                              cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5)))
    blurred = cv2.GaussianBlur(score * cv2.distanceTransform(closed, cv2.DIST_L2, 3), (0, 0), config.smoothing * cup_px)
    blobs, labels = cv2.connectedComponents((blurred > BLOB_FLOOR).astype(np.uint8), connectivity=8)
    blurred_max, sharp_max = np.zeros(blobs, np.float32), np.zeros(blobs, np.float32)
    np.maximum.at(blurred_max, labels.ravel(), blurred.ravel())
    np.maximum.at(sharp_max, labels.ravel(), score.ravel())
    gain = np.divide(sharp_max, blurred_max, out=np.zeros(blobs, np.float32), where=blurred_max > 0)
    gain[0] = 1.0
    return np.clip(blurred * gain[labels] * foreground, 0, 1).astype(np.float32)


def scene(seed: int) -> RGBDFrame:
    """Four to seven boxes of 40-80 mm on the table, some touching, some tilted, at random (seeded);
    odd seeds put them in two groups far apart (near two corners of the image)."""
    rng = np.random.default_rng(seed)
    boxes = []
    for i in range(int(rng.integers(4, 8))):
        size = (rng.uniform(0.04, 0.08), rng.uniform(0.04, 0.08), rng.uniform(0.03, 0.07))
        if seed % 2:
            x, y = (0.38, -0.2) if i % 2 else (0.62, 0.2)
            x, y = x + rng.uniform(-0.05, 0.05), y + rng.uniform(-0.04, 0.04)
        else:
            x, y = rng.uniform(0.35, 0.65), rng.uniform(-0.18, 0.18)
        tilt = rng.choice([0.0, 0.0, rng.uniform(0.1, 0.5)])
        boxes.append(box_on_table(x, y, size, yaw=rng.uniform(0, np.pi), tilt=tilt,
                                  color=tuple(int(c) for c in rng.integers(40, 255, 3))))
    return render_boxes(boxes, MOUNT, rng)


def seen_by(frame: RGBDFrame, model, seed: int) -> RGBDFrame:
    depth, rgb = model.apply(frame.depth, frame.rgb, frame.intrinsics.fx, np.random.default_rng(seed))
    return RGBDFrame(rgb, depth, frame.intrinsics, frame.world_T_camera)


FRAMES = [(sensor.name, seed) for sensor in (IDEAL, D435) for seed in range(6)]


@pytest.fixture(scope="module")
def maps() -> list[tuple[str, np.ndarray, np.ndarray]]:
    out = []
    for name, seed in FRAMES:
        clean = scene(seed)
        frame = seen_by(clean, {"ideal": IDEAL, "d435": D435}[name], seed)
        fast = analytic_affordance(frame)
        plain = reference_affordance(RGBDFrame(frame.rgb, frame.depth, frame.intrinsics, frame.world_T_camera))
        out.append((f"{name}/{seed}", fast, plain))
    return out


def test_the_map_is_the_whole_frame_computation(maps):
    for label, fast, plain in maps:
        assert plain.max() > 0.5, label  # something to lift in every scene
        assert fast.shape == plain.shape and fast.dtype == np.float32
        np.testing.assert_allclose(fast, plain, atol=1e-4, err_msg=label)


def test_the_top_lift_point_is_the_same_pixel(maps):
    for label, fast, plain in maps:
        top_fast = np.unravel_index(np.argmax(fast), fast.shape)
        top_plain = np.unravel_index(np.argmax(plain), plain.shape)
        # ties on a plateau may pick another pixel of the same peak: within 2 px, at the same score
        assert np.hypot(*np.subtract(top_fast, top_plain)) <= 2.0 or plain[top_fast] == pytest.approx(
            plain[top_plain], abs=1e-5), label


def test_stage_times_cover_the_call():
    frame = seen_by(scene(0), D435, 0)
    laps: dict[str, float] = {}
    started = time.perf_counter()
    analytic_affordance(frame, stage_ms=laps)
    call_ms = 1e3 * (time.perf_counter() - started)
    assert set(laps) == {"preprocess", "foreground", "smooth", "normals", "flatness", "score", "shape"}
    assert all(v > 0 for v in laps.values()), laps  # every stage does work
    assert sum(laps.values()) <= call_ms  # the stages are parts of the call, not more
    again = dict(laps)
    analytic_affordance(frame, stage_ms=laps)  # adds up; the preprocessing is cached on the frame now
    assert all(laps[k] >= again[k] for k in laps)


def test_the_roi_readback_is_the_full_resize():
    rng = np.random.default_rng(1)
    half = rng.random((240, 320), dtype=np.float32)
    full = cv2.resize(half, (640, 480), interpolation=cv2.INTER_LINEAR)
    for _ in range(200):
        r0, c0 = int(rng.integers(0, 480)), int(rng.integers(0, 640))
        roi = np.s_[r0:int(rng.integers(r0 + 1, 481)), c0:int(rng.integers(c0 + 1, 641))]
        assert np.array_equal(analytic._upsampled(half, roi, (480, 640)), full[roi])
    assert np.array_equal(analytic._every_fourth(half, (480, 640)), full[::4, ::4])
    odd = rng.random((60, 81), dtype=np.float32)  # not a 2x grid: the plain resize
    roi = np.s_[3:40, 10:70]
    assert np.array_equal(analytic._upsampled(odd, roi, (121, 163)),
                          cv2.resize(odd, (163, 121), interpolation=cv2.INTER_LINEAR)[roi])


def test_blob_peaks_one_by_one_equal_all_at_once(monkeypatch):
    rng = np.random.default_rng(2)
    sharp = np.zeros((120, 160), np.float32)
    for _ in range(12):
        r, c = int(rng.integers(10, 110)), int(rng.integers(10, 150))
        sharp[r - 4:r + 4, c - 5:c + 5] = rng.uniform(0.3, 1.0)
    blurred = cv2.GaussianBlur(sharp, (0, 0), 3.0)
    one_by_one = analytic._restore_peaks(blurred, sharp)
    monkeypatch.setattr(analytic, "_BLOBS_ONE_BY_ONE", 0)
    np.testing.assert_array_equal(one_by_one, analytic._restore_peaks(blurred, sharp))
    assert one_by_one.max() == pytest.approx(sharp.max())


def test_regions_are_disjoint_boxes_around_the_pieces():
    # pieces (x0, y0, x1, y1): two close ones, a third apart, a fourth whose grown box overlaps both
    # groups (it comes last, so the merge has to absorb two kept boxes), one far away at the border
    corners = np.array([[10, 10, 20, 20], [24, 12, 30, 18], [60, 10, 70, 20], [30, 22, 58, 30], [200, 100, 218, 128]])
    boxes = analytic._regions(corners, 6, (130, 220))
    spans = sorted((cols.start, rows.start, cols.stop, rows.stop) for rows, cols in boxes)
    assert spans == [(4, 4, 76, 36), (194, 94, 220, 130)]
    apart = [(slice(4, 26), slice(4, 36)), (slice(4, 26), slice(54, 76))]
    assert analytic._regions(corners[:3], 6, (130, 220)) == apart
    many = np.array([[i, 0, i + 1, 1] for i in range(0, 600, 10)])  # more pieces than worth sorting
    assert len(analytic._regions(many, 2, (480, 640))) == 1


def test_the_scenes_have_groups_apart_so_that_the_regions_are_exercised(monkeypatch):
    counted = []
    original = analytic._regions
    monkeypatch.setattr(analytic, "_regions", lambda *args: counted.append(original(*args)) or counted[-1])
    for seed in (1, 3, 5):
        analytic_affordance(seen_by(scene(seed), D435, seed))
    assert min(len(boxes) for boxes in counted) >= 2


@pytest.mark.parametrize("shape", [(480, 640), (121, 163)])
def test_pieces_hold_each_connected_piece_of_foreground(shape):
    rng = np.random.default_rng(4)
    for _ in range(20):
        foreground = np.zeros(shape, bool)
        for _ in range(int(rng.integers(1, 6))):
            r, c = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
            foreground[r:r + int(rng.integers(1, 30)), c:c + int(rng.integers(1, 30))] = True
        corners = analytic._pieces(foreground)
        assert ((corners[:, :2] < corners[:, 2:]) & (corners[:, 2:] <= [shape[1], shape[0]])).all()
        count, labels = cv2.connectedComponents(foreground.view(np.uint8), connectivity=8)
        for piece in range(1, count):
            rows, cols = np.nonzero(labels == piece)
            assert any(x0 <= cols.min() and cols.max() < x1 and y0 <= rows.min() and rows.max() < y1
                       for x0, y0, x1, y1 in corners)
    assert len(analytic._pieces(np.zeros(shape, bool))) == 0


def test_the_preprocessing_leaves_the_raw_frame_as_it_was():
    frame = seen_by(scene(1), D435, 1)
    frame.depth[5:9, 5:9] = np.nan  # no reading, as some cameras report it
    raw = frame.depth.copy()
    out = prepared(frame)
    assert np.array_equal(frame.depth, raw, equal_nan=True)
    assert np.isfinite(out.depth).all() and (out.depth >= 0).all() and out.depth is not frame.depth


@pytest.mark.parametrize("size", [(320, 240), (321, 243)])
def test_other_image_sizes_give_the_whole_frame_map_too(size):
    mount = CameraMount(width=size[0], height_px=size[1])
    clean = render_boxes([box_on_table(0.45, 0.05, (0.06, 0.06, 0.05)), box_on_table(0.58, -0.08, (0.05, 0.07, 0.04))],
                         mount, 0)
    frame = seen_by(clean, D435, 0)
    plain = reference_affordance(RGBDFrame(frame.rgb, frame.depth, frame.intrinsics, frame.world_T_camera))
    assert plain.max() > 0.5
    np.testing.assert_allclose(analytic_affordance(frame), plain, atol=1e-4)
