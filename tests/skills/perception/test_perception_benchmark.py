"""The perception benchmark's hooks for the simulator: top-1 precision, the ROC AUC, and the σ-reading separation."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks import perception as benchmark
from skills.perception.analytic import analytic_affordance
from skills.perception.phi import PhiConfig
from skills.perception.synthetic import box_on_table, render_boxes


def test_top1_precision_counts_maxima_inside_the_success_mask():
    def scenes(i: int):
        frame = render_boxes([box_on_table(0.5, 0.0, (0.07, 0.07, 0.05))])
        top = frame.depth < 0.68  # the box's top face, depth 0.65 m
        return frame, top if i == 0 else ~top

    assert benchmark.top1_precision(analytic_affordance, scenes, 2) == 0.5
    with pytest.raises(ValueError, match="at least one scene"):
        benchmark.top1_precision(analytic_affordance, scenes, 0)


def test_roc_auc_is_the_share_of_good_bad_pairs_ranked_right_ties_half():
    assert benchmark.roc_auc(np.array([3.0, 2.0]), np.array([1.0, 0.0])) == 1.0
    assert benchmark.roc_auc(np.array([1.0, 0.0]), np.array([3.0, 2.0])) == 0.0
    # pairs (good, bad): (2, 1) right, (2, 2) tie, (0, 1) wrong, (0, 2) wrong -> (1 + 0.5) / 4
    assert benchmark.roc_auc(np.array([2.0, 0.0]), np.array([1.0, 2.0])) == 0.375
    assert benchmark.roc_auc(np.array([1.0, 2.0]), np.array([2.0, 0.0])) == 0.625  # the complement


def test_phi_separation_ranks_lone_humps_above_merged_and_skewed_ones():
    good, bad = benchmark.blob_maps(np.random.default_rng(0), 3)
    rms = PhiConfig(sigma_mode="rms")
    assert benchmark.phi_separation(good, bad, rms) == 1.0
    assert benchmark.phi_separation(bad, good, rms) == 0.0
    with pytest.raises(ValueError, match="at least one"):
        benchmark.phi_separation(good, [])


def test_sigma_separation_reports_both_readings_and_the_printed_one_separates_worse():
    good, bad = benchmark.blob_maps(np.random.default_rng(0), 3)
    result = benchmark.sigma_separation(good, bad)
    assert set(result) == {"paper", "rms"}
    for scores in result.values():
        assert set(scores) == {"auc_phi", "auc_phi_f", "balanced_accuracy"}
    # The printed σ divides the RMS by sqrt(m·n), so Φ_f is ~1 for every map and Φ ranks by v_M and
    # Φ_d alone (module docstring of skills.perception.phi): some bad maps tie or beat good ones.
    assert result["rms"]["auc_phi"] == 1.0
    assert result["paper"]["auc_phi"] < 0.9
