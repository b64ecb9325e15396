"""The metric Φ on synthetic maps: flatness, interpeak intervals, weights, robustness to any input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from skills.perception.phi import (
    PhiConfig,
    PixelBox,
    evaluate_phi,
    phi_separation,
    push_reward,
    sanitize_affordance,
)

ROWS, COLS = 120, 160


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
    result = evaluate_phi(hump((60, 80), 12))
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
    result = evaluate_phi(two)
    assert len(result.other_peaks) == 1
    other = result.other_peaks[0]
    assert other[0] == 60 and min(abs(other[1] - 70), abs(other[1] - 70 - distance)) <= 1
    assert result.phi_d < most
    assert result.phi < evaluate_phi(hump((60, 70), 8)).phi


def test_far_peaks_are_listed_but_do_not_lower_the_interval():
    result = evaluate_phi(np.maximum(hump((60, 40), 8), 0.8 * hump((60, 120), 8)))
    assert result.other_peaks == ((60, 120),)
    assert result.phi_d == 1.0


def test_bumps_on_one_hump_are_not_other_peaks():
    noisy = hump((60, 80), 15) + np.random.default_rng(0).normal(0, 0.01, (ROWS, COLS))
    result = evaluate_phi(noisy)
    assert result.other_peaks == ()
    assert result.phi_d == 1.0


@pytest.mark.parametrize("directional", [ridge((60, 80), 30, 6), skewed((60, 60), 8)])
def test_directional_shapes_are_less_flat_than_a_round_hump(directional):
    round_phi_f = evaluate_phi(hump((60, 80), 10)).phi_f
    assert evaluate_phi(directional).phi_f < round_phi_f - 0.01


def test_sigma_readings_differ_by_the_bounding_box_area():
    shape = ridge((60, 80), 20, 6)
    rms = evaluate_phi(shape, PhiConfig(sigma_mode="rms"))
    paper = evaluate_phi(shape, PhiConfig(sigma_mode="paper"))
    box = rms.region_box
    assert paper.sigma == pytest.approx(rms.sigma / math.sqrt(box.height * box.width))
    assert paper.phi_f == pytest.approx(math.exp(-paper.sigma))


def test_phi_is_the_weighted_sum_of_its_terms():
    config = PhiConfig(lambda_f=0.5, lambda_d=0.3, lambda_v=0.2)
    r = evaluate_phi(0.7 * np.maximum(hump((60, 70), 8), hump((60, 84), 8)), config)
    assert r.phi == pytest.approx(0.5 * r.phi_f + 0.3 * r.phi_d + 0.2 * r.v_max)
    assert r.v_max == pytest.approx(0.7)


def test_threshold_decides_above():
    m = 0.6 * hump((60, 80), 10)
    r = evaluate_phi(m)
    assert evaluate_phi(m, PhiConfig(threshold=r.phi - 1e-6)).above_threshold
    assert not evaluate_phi(m, PhiConfig(threshold=r.phi)).above_threshold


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
    ],
)
def test_invalid_config_is_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PhiConfig(**kwargs)


def test_push_reward():
    assert push_reward(0.5, 0.52) == 1.0
    assert push_reward(0.5, 0.505) == -1.0
    assert push_reward(0.5, 0.4) == -1.0
    assert push_reward(0.5, 0.51, delta=0.0) == 1.0


@pytest.mark.parametrize(
    "empty", [np.zeros((0, 0)), np.zeros((0, 7)), np.zeros((5, 6)), np.full((4, 4), -3.0)]
)
def test_maps_with_nothing_to_lift_score_zero(empty):
    r = evaluate_phi(empty)
    assert (r.phi, r.phi_f, r.phi_d, r.v_max) == (0.0, 0.0, 0.0, 0.0)
    assert r.p_max is None and r.region_box is None and r.other_peaks == ()
    assert r.sigma == math.inf and not r.above_threshold


def test_constant_single_pixel_and_saturated_maps():
    constant = evaluate_phi(np.full((30, 40), 0.7))
    assert constant.region_box == PixelBox(0, 0, 30, 40) and 0 <= constant.phi <= 1
    single = evaluate_phi(np.array([[0.4]]))
    assert single.p_max == (0, 0) and single.phi_d == 1.0 and 0 <= single.phi <= 1
    saturated = evaluate_phi(np.where(hump((60, 80), 10) > 0.5, np.inf, -np.inf))
    assert saturated.v_max == 1.0 and saturated.p_max is not None


def test_sanitize_replaces_nan_and_clips():
    s = sanitize_affordance(np.array([[np.nan, np.inf, -np.inf], [-0.5, 0.25, 7.0]]))
    assert s.dtype == np.float32
    np.testing.assert_array_equal(s, [[0, 1, 0], [0, 0.25, 1]])
    with pytest.raises(ValueError, match="2D"):
        sanitize_affordance(np.zeros((2, 2, 3)))


def test_nan_holes_do_not_break_the_fit():
    holed = hump((60, 80), 12)
    holed[55:58, 70:90] = np.nan
    r = evaluate_phi(holed)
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
    r = evaluate_phi(values)
    for term in (r.phi, r.phi_f, r.phi_d, r.v_max):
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
)
def test_phi_is_in_unit_interval_for_mixtures_of_humps(humps, sigma_mode):
    m = sum(amplitude * hump((r, c), spread) for r, c, spread, amplitude in humps)
    result = evaluate_phi(m, PhiConfig(sigma_mode=sigma_mode))
    assert 0.0 <= result.phi <= 1.0 and 0.0 <= result.phi_f <= 1.0 and 0.0 <= result.phi_d <= 1.0


def test_phi_separation_ranks_round_above_directional():
    good = [hump((60, 80), s) for s in (8, 10, 12)]
    bad = [ridge((60, 80), 25, 6), skewed((60, 60), 8)]
    assert phi_separation(good, bad, component="phi_f") == 1.0
    assert phi_separation(bad, good, component="phi_f") == 0.0
    with pytest.raises(ValueError, match="at least one"):
        phi_separation(good, [])
