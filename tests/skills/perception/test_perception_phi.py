"""The metric Φ on synthetic maps: flatness, interpeak intervals, weights, robustness to any input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from robots.layout import CameraMount
from skills.perception.analytic import analytic_affordance
from skills.perception.phi import (
    VARIANTS,
    PhiConfig,
    PixelBox,
    evaluate_phi,
    sanitize_affordance,
)
from skills.perception.synthetic import box_on_table, render_boxes

ROWS, COLS = 120, 160
PAPER = PhiConfig(variant="paper")
TIED = PhiConfig(variant="paper", peak_tie=0.1)


def hump(center: tuple[float, float], spread_rows: float, spread_cols: float | None = None) -> np.ndarray:
    """An axis-aligned Gaussian hump of peak 1 on a ROWS x COLS map, spreads in pixels."""
    rows, cols = np.mgrid[0:ROWS, 0:COLS].astype(np.float32)
    spread_cols = spread_rows if spread_cols is None else spread_cols
    return np.exp(-0.5 * (((rows - center[0]) / spread_rows) ** 2 + ((cols - center[1]) / spread_cols) ** 2))


def ridge(center: tuple[float, float], half_length: float, spread: float) -> np.ndarray:
    """A flat-topped ridge along the columns: constant 1 over ``half_length`` px each side of the centre."""
    rows, cols = np.mgrid[0:ROWS, 0:COLS].astype(np.float32)
    along = np.maximum(0, np.abs(cols - center[1]) - half_length)
    return np.exp(-0.5 * (((rows - center[0]) / spread) ** 2 + (along / spread) ** 2))


def skewed(center: tuple[float, float], spread: float) -> np.ndarray:
    """A hump cut steeply on its left and stretched to the right (a directional distribution)."""
    rows, cols = np.mgrid[0:ROWS, 0:COLS].astype(np.float32)
    right = np.where(cols > center[1], 3.0, 1.0) * spread
    return np.exp(-0.5 * (((rows - center[0]) / spread) ** 2 + ((cols - center[1]) / right) ** 2))


def test_round_gaussian_is_flat_and_lone():
    result = evaluate_phi(hump((60, 80), 12), PAPER)
    assert result.phi_f > 0.9
    assert result.phi_d == 1.0 and result.other_peaks == ()
    assert result.p_max == (60, 80)
    assert result.v_max == pytest.approx(1.0)
    assert result.above_threshold
    box = result.region_box
    assert box.center == pytest.approx((60, 80), abs=0.5)
    # The region_level·v_M level of a Gaussian lies at sqrt(-2 ln level) spreads from its centre.
    level = PhiConfig().region_level
    assert box.height == pytest.approx(2 * np.sqrt(-2 * np.log(level)) * 12, abs=2)
    assert result.region_mask.shape == (box.height, box.width) and result.region_mask.dtype == bool


# Two humps of spread 8 px in one region: Φ_d = distance / a with a ≈ distance/2 + 2.4 spreads, so
# peaks closer than the humps are wide score well below 1.  Summed humps only part beyond 2 spreads.
@pytest.mark.parametrize(
    ("combine", "distance", "most"), [(np.maximum, 14, 0.6), (lambda a, b: (a + b) / 2, 21, 0.8)]
)
def test_two_close_peaks_give_a_small_interval(combine, distance, most):
    two = combine(hump((60, 70), 8), hump((60, 70 + distance), 8))
    result = evaluate_phi(two, PAPER)
    assert len(result.other_peaks) == 1
    other = result.other_peaks[0]
    assert other[0] == 60 and min(abs(other[1] - 70), abs(other[1] - 70 - distance)) <= 1
    assert result.phi_d < most
    assert result.phi < evaluate_phi(hump((60, 70), 8), PAPER).phi


def test_far_peaks_are_listed_but_do_not_lower_the_interval():
    result = evaluate_phi(np.maximum(hump((60, 40), 8), 0.8 * hump((60, 120), 8)), PAPER)
    assert result.other_peaks == ((60, 120),)
    assert result.phi_d == 1.0


def test_bumps_on_one_hump_are_not_other_peaks():
    noisy = hump((60, 80), 15) + np.random.default_rng(0).normal(0, 0.01, (ROWS, COLS))
    result = evaluate_phi(noisy, PAPER)
    assert result.other_peaks == ()
    assert result.phi_d == 1.0


def test_tied_peaks_choose_the_one_nearest_the_middle_and_the_plain_argmax_does_not():
    # Two faces within peak_tie (0.1) of each other; the lower one is nearer the image's middle (col 79.5).
    far, near = (60, 30), (60, 95)
    faces = np.maximum(hump(far, 6), 0.95 * hump(near, 6))
    assert evaluate_phi(faces, TIED).p_max == near
    assert evaluate_phi(faces, PAPER).p_max == far
    # Out of the tie, the maximum wins wherever it is.
    assert evaluate_phi(np.maximum(hump(far, 6), 0.85 * hump(near, 6)), TIED).p_max == far


def test_the_choice_of_tied_faces_turns_on_position_not_on_rounding():
    # The same two faces at two resolutions, each time with the other one higher by a rounding's worth:
    # the plain argmax flips between them, the tie-break lifts the same face at both.
    for scale, (a, b) in ((1, (1.0, 0.9999)), (2, (0.9999, 1.0))):
        rows, cols = np.mgrid[0:ROWS // scale, 0:COLS // scale].astype(np.float32) * scale
        faces = np.maximum(a * np.exp(-0.5 * (((rows - 40) / 6) ** 2 + ((cols - 20) / 6) ** 2)),
                           b * np.exp(-0.5 * (((rows - 70) / 6) ** 2 + ((cols - 100) / 6) ** 2)))
        chosen = evaluate_phi(faces, TIED).p_max
        assert (chosen[0] * scale, chosen[1] * scale) == (70, 100)
        argmax = evaluate_phi(faces, PAPER).p_max
        assert (argmax[0] * scale, argmax[1] * scale) == ((40, 20) if scale == 1 else (70, 100))


def test_p_max_is_the_middle_of_a_broad_top_and_its_top_is_no_other_peak():
    top = ridge((60, 80), 25, 6)  # exactly 1 over 51 columns: the argmax is its first pixel
    assert evaluate_phi(top, PAPER).p_max == (60, 55)
    result = evaluate_phi(top, TIED)
    assert result.p_max == (60, 80)
    assert result.other_peaks == () and result.phi_d == 1.0


def test_of_tied_faces_the_highest_wins_before_the_one_nearest_the_middle():
    # A 5 cm cube near the middle of the view and a 9 cm one off to the side: both tops score ~1.
    frame = render_boxes([box_on_table(0.5, 0.0, (0.05, 0.05, 0.05)), box_on_table(0.42, 0.12, (0.05, 0.05, 0.09))])
    affordance = analytic_affordance(frame)
    tall = evaluate_phi(affordance, TIED, frame).p_max
    assert frame.point_cloud()[tall][2] == pytest.approx(0.09, abs=0.005)
    # Without the frame (no heights) the one nearest the middle wins.
    middle = evaluate_phi(affordance, TIED).p_max
    assert frame.point_cloud()[middle][2] == pytest.approx(0.05, abs=0.005)


@pytest.mark.parametrize("directional", [ridge((60, 80), 30, 6), skewed((60, 60), 8)])
def test_directional_shapes_are_less_flat_than_a_round_hump(directional):
    round_phi_f = evaluate_phi(hump((60, 80), 10), PAPER).phi_f
    assert evaluate_phi(directional, PAPER).phi_f < round_phi_f - 0.01


def test_sigma_readings_differ_by_the_bounding_box_area():
    shape = ridge((60, 80), 20, 6)
    rms = evaluate_phi(shape, PhiConfig(variant="paper", sigma_mode="rms"))
    paper = evaluate_phi(shape, PhiConfig(variant="paper", sigma_mode="paper"))
    box = rms.region_box
    assert paper.sigma == pytest.approx(rms.sigma / math.sqrt(box.height * box.width))
    assert paper.phi_f == pytest.approx(math.exp(-paper.sigma))


def test_phi_is_the_weighted_sum_of_its_terms():
    config = PhiConfig(variant="paper", lambda_f=0.5, lambda_d=0.3, lambda_v=0.2)
    r = evaluate_phi(0.7 * np.maximum(hump((60, 70), 8), hump((60, 84), 8)), config)
    assert r.phi == pytest.approx(0.5 * r.phi_f + 0.3 * r.phi_d + 0.2 * r.v_max)
    assert r.v_max == pytest.approx(0.7)


def test_threshold_decides_above():
    m = 0.6 * hump((60, 80), 10)
    r = evaluate_phi(m, PAPER)
    assert evaluate_phi(m, PhiConfig(variant="paper", threshold=r.phi - 1e-6)).above_threshold
    assert not evaluate_phi(m, PhiConfig(variant="paper", threshold=r.phi)).above_threshold


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"lambda_f": 0.8}, "sum to 1"),
        ({"lambda_f": 1.2, "lambda_d": -0.2, "lambda_v": 0.0}, "lambda_d"),
        ({"lambda_v": float("nan")}, "lambda_v"),
        ({"threshold": 1.5}, "threshold"),
        ({"region_level": 0.0}, "region_level"),
        ({"sigma_mode": "std"}, "sigma_mode"),
        ({"peak_window": 4}, "peak_window"),
        ({"peak_tie": 1.0}, "peak_tie"),
        ({"peak_tie": -0.1}, "peak_tie"),
        ({"variant": "fancy"}, "variant"),
        ({"colour_step": 0.0}, "colour_step"),
        ({"depth_step": float("inf")}, "depth_step"),
    ],
)
def test_invalid_config_is_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PhiConfig(**kwargs)


@pytest.mark.parametrize(
    "empty", [np.zeros((0, 0)), np.zeros((0, 7)), np.zeros((5, 6)), np.full((4, 4), -3.0)]
)
def test_maps_with_nothing_to_lift_score_zero(empty):
    r = evaluate_phi(empty, PAPER)
    assert (r.phi, r.phi_f, r.phi_d, r.v_max) == (0.0, 0.0, 0.0, 0.0)
    assert r.p_max is None and r.region_box is None and r.other_peaks == ()
    assert r.sigma == math.inf and not r.above_threshold


def test_constant_single_pixel_and_saturated_maps():
    constant = evaluate_phi(np.full((30, 40), 0.7), PAPER)
    assert constant.region_box == PixelBox(0, 0, 30, 40) and 0 <= constant.phi <= 1
    single = evaluate_phi(np.array([[0.4]]), PAPER)
    assert single.p_max == (0, 0) and single.phi_d == 1.0 and 0 <= single.phi <= 1
    disk = hump((60, 80), 10) > 0.5
    saturated = evaluate_phi(np.where(disk, np.inf, -np.inf), PAPER)  # +inf reads 1, -inf reads 0
    assert saturated.v_max == 1.0
    assert saturated.p_max == tuple(np.argwhere(disk)[0])  # the argmax: the disk's first pixel, row-major


def test_sanitize_replaces_nan_and_clips():
    s = sanitize_affordance(np.array([[np.nan, np.inf, -np.inf], [-0.5, 0.25, 7.0]]))
    assert s.dtype == np.float32
    np.testing.assert_array_equal(s, [[0, 1, 0], [0, 0.25, 1]])
    with pytest.raises(ValueError, match="2D"):
        sanitize_affordance(np.zeros((2, 2, 3)))


def test_nan_holes_do_not_break_the_fit():
    holed = hump((60, 80), 12)
    holed[55:58, 70:90] = np.nan
    r = evaluate_phi(holed, PAPER)
    assert math.isfinite(r.phi) and r.phi_f > 0.5


@settings(max_examples=150, deadline=None)
@given(
    hnp.arrays(
        dtype=st.sampled_from([np.float32, np.float64]),
        shape=hnp.array_shapes(min_dims=2, max_dims=2, min_side=0, max_side=24),
        elements=st.floats(allow_nan=True, allow_infinity=True, width=32),
    )
)
def test_phi_is_in_unit_interval_for_any_map(values):
    for variant in VARIANTS:
        r = evaluate_phi(values, PhiConfig(variant=variant))
        for term in (r.phi, r.phi_f, r.phi_d, r.v_max, r.boundary):
            assert 0.0 <= term <= 1.0  # also false for NaN
        assert not math.isnan(r.sigma)
        assert r.above_threshold == (r.phi > PhiConfig().threshold)
        for row, col in r.other_peaks:
            assert 0 <= row < values.shape[0] and 0 <= col < values.shape[1]


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0, ROWS - 1), st.floats(0, COLS - 1), st.floats(2, 30), st.floats(0.05, 1)),
        min_size=1,
        max_size=5,
    ),
    st.sampled_from(["paper", "rms"]),
    st.sampled_from(VARIANTS),
)
def test_phi_is_in_unit_interval_for_mixtures_of_humps(humps, sigma_mode, variant):
    m = sum(amplitude * hump((r, c), spread) for r, c, spread, amplitude in humps)
    result = evaluate_phi(m, PhiConfig(variant=variant, sigma_mode=sigma_mode))
    assert 0.0 <= result.phi <= 1.0 and 0.0 <= result.phi_f <= 1.0 and 0.0 <= result.phi_d <= 1.0


# --- the "boundary" variant: the region in its own axes, cut where the frame shows a boundary ----------

BOUNDARY = PhiConfig(variant="boundary")


def turned_ridge(angle: float, half_length: float = 22.0, spread: float = 6.0) -> np.ndarray:
    """:func:`ridge` turned by ``angle`` (rad) about the map's centre, computed at that angle (no
    resampling): the map of an oblong face at another yaw."""
    rows, cols = np.mgrid[0:ROWS, 0:COLS].astype(np.float32)
    r, c = rows - 60, cols - 80
    along = c * np.cos(angle) + r * np.sin(angle)
    across = -c * np.sin(angle) + r * np.cos(angle)
    beyond = np.maximum(0, np.abs(along) - half_length)
    return np.exp(-0.5 * ((across / spread) ** 2 + (beyond / spread) ** 2))


def test_boundary_variant_is_rotation_invariant():
    phis = [evaluate_phi(turned_ridge(np.radians(15 * k)), BOUNDARY).phi for k in range(12)]
    assert max(phis) - min(phis) < 0.01
    # The paper's variant judges the same ridge by its axis-aligned box, so the yaw changes Φ.
    paper = [evaluate_phi(turned_ridge(np.radians(15 * k)), PAPER).phi for k in range(12)]
    assert max(paper) - min(paper) > 0.05


def brick(yaw: float, colours=((200, 60, 50), (200, 60, 50)), heights=(0.05, 0.05), depth_noise=0.0):
    """A frame of a 10 x 5 cm face turned ``yaw`` (rad): two touching 5 x 5 cm boxes, of ``colours``
    and ``heights`` (m); equal ones render exactly as one 10 x 5 x 5 cm brick."""
    along = np.array([-np.sin(yaw), np.cos(yaw)]) * 0.025
    boxes = [box_on_table(0.5 + sign * along[0], sign * along[1], (0.05, 0.05, height), yaw, color=colour)
             for sign, colour, height in zip((-1, 1), colours, heights, strict=True)]
    return render_boxes(boxes, CameraMount(depth_noise=depth_noise, missing_depth=0.005 if depth_noise else 0.0), 1)


@pytest.mark.parametrize("degrees", [0, 15, 30, 45, 60, 75, 90])
def test_a_lone_oblong_face_passes_at_any_yaw(degrees):
    frame = brick(np.radians(degrees))
    result = evaluate_phi(analytic_affordance(frame), BOUNDARY, frame)
    assert result.boundary == 1.0
    assert result.phi > BOUNDARY.threshold, f"{degrees}°: Φ {result.phi:.3f}"


@pytest.mark.parametrize("degrees", [10, 30, 45])
@pytest.mark.parametrize(
    ("what", "colours", "heights"),
    [
        ("depth step", ((200, 60, 50),) * 2, (0.05, 0.046)),
        ("colour edge", ((200, 60, 50), (40, 80, 200)), (0.05, 0.05)),
    ],
)
def test_two_faces_in_the_region_fail_where_one_face_of_that_outline_passes(degrees, what, colours, heights):
    yaw = np.radians(degrees)
    one_face = brick(yaw)
    two_faces = brick(yaw, colours, heights)
    # The same map for both (a map that merges the two faces, as a learned map may): only the frame differs.
    affordance = analytic_affordance(one_face)
    single = evaluate_phi(affordance, BOUNDARY, one_face)
    split = evaluate_phi(affordance, BOUNDARY, two_faces)
    assert single.phi > BOUNDARY.threshold
    assert split.phi < BOUNDARY.threshold, f"{what} at {degrees}°: Φ {split.phi:.3f}"
    assert 0.3 < split.boundary < 0.7  # about half the region's mass on each face
    assert split.p_max == single.p_max


def test_sensor_noise_does_not_cut_one_face():
    frame = brick(np.radians(30), depth_noise=0.001)
    result = evaluate_phi(analytic_affordance(frame), BOUNDARY, frame)
    assert result.boundary > 0.95 and result.above_threshold


def test_without_a_frame_the_boundary_variant_reads_the_map_alone():
    frame = brick(np.radians(30), ((200, 60, 50), (40, 80, 200)))
    affordance = analytic_affordance(frame)
    alone = evaluate_phi(affordance, BOUNDARY)
    assert alone.boundary == 1.0 and alone.p_max == evaluate_phi(affordance, PAPER).p_max
    assert evaluate_phi(affordance, PAPER, frame).phi == evaluate_phi(affordance, PAPER).phi  # paper: no frame
    with pytest.raises(ValueError, match="differ in size"):
        evaluate_phi(affordance[:-1], BOUNDARY, frame)
