"""The peaks of a map on their own: p_M (argmax or the tied plateaus) and the other peaks."""

from __future__ import annotations

import numpy as np

from skills.perception.peaks import choose_peak, other_peaks


def two_tops(rows: int = 40, cols: int = 60) -> np.ndarray:
    """A map with two separate square tops: 1.0 at the left (col 10), 0.95 at the right (col 45)."""
    s = np.zeros((rows, cols), np.float32)
    s[18:23, 8:13] = 1.0
    s[18:23, 43:48] = 0.95
    return s


def test_without_a_tie_p_m_is_the_first_argmax_and_its_plateau_that_pixel():
    p_max, plateau = choose_peak(two_tops(), 0.0)
    assert p_max == (18, 8)  # row-major first of the 1.0 square
    assert plateau.sum() == 1 and plateau[18, 8]


def test_tied_tops_choose_the_one_nearest_the_middle_and_its_middle_pixel():
    p_max, plateau = choose_peak(two_tops(), 0.1)  # 0.95 ties 1.0; the right one is nearer col 29.5
    assert p_max == (20, 45)
    assert plateau[18:23, 43:48].all() and not plateau[:, :30].any()


def test_the_other_top_is_an_other_peak_and_a_floor_above_it_hides_it():
    s = two_tops()
    p_max, plateau = choose_peak(s, 0.0)
    region = s > 0.5
    assert other_peaks(s, p_max, plateau, region, window=7, floor=0.3, dip=0.1) == ((20, 45),)
    assert other_peaks(s, p_max, plateau, region, window=7, floor=0.99, dip=0.1) == ()


def test_a_peak_in_the_same_region_counts_only_past_a_dip():
    s = two_tops()
    s[18:23, 13:43] = 0.9  # a saddle joining the tops: one region, the map dips by 0.05 at most
    p_max, plateau = choose_peak(s, 0.0)
    region = s > 0.5
    assert other_peaks(s, p_max, plateau, region, window=7, floor=0.3, dip=0.1) == ()
    assert other_peaks(s, p_max, plateau, region, window=7, floor=0.3, dip=0.01) == ((20, 45),)
