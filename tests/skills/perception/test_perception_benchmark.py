"""The perception benchmark's hooks for the simulator: top-1 precision and the σ-reading separation."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from skills.perception.analytic import analytic_affordance
from skills.perception.synthetic import box_on_table, render_boxes

_PATH = Path(__file__).resolve().parents[3] / "benchmarks" / "perception.py"


@pytest.fixture(scope="module")
def benchmark():
    spec = importlib.util.spec_from_file_location("perception_benchmark", _PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_top1_precision_counts_maxima_inside_the_success_mask(benchmark):
    def scenes(i: int):
        frame = render_boxes([box_on_table(0.5, 0.0, (0.07, 0.07, 0.05))])
        top = frame.depth < 0.68  # the box's top face, depth 0.65 m
        return frame, top if i == 0 else ~top

    assert benchmark.top1_precision(analytic_affordance, scenes, 2) == 0.5
    with pytest.raises(ValueError, match="at least one scene"):
        benchmark.top1_precision(analytic_affordance, scenes, 0)


def test_sigma_separation_reports_both_readings(benchmark):
    good, bad = benchmark.blob_maps(np.random.default_rng(0), 3)
    result = benchmark.sigma_separation(good, bad)
    assert set(result) == {"paper", "rms"}
    for scores in result.values():
        assert set(scores) == {"auc_phi", "auc_phi_f", "balanced_accuracy"}
        assert all(0.0 <= v <= 1.0 for v in scores.values())
