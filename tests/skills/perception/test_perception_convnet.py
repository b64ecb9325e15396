"""The Affordance ConvNet: shapes and ranges, size, weight files and their errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from skills.perception.convnet import (
    AffordanceConvNet,
    ConvNetConfig,
    WeightsError,
    load_weights,
    preprocess,
    save_weights,
    sidecar_path,
)
from skills.perception.synthetic import box_on_table, render_boxes


@pytest.fixture(scope="module")
def frame():
    scene = render_boxes([box_on_table(0.5, 0.0, (0.07, 0.07, 0.05))])
    scene.depth[:5, :5] = np.nan
    return scene


@pytest.fixture(scope="module")
def model():
    torch.manual_seed(0)
    return AffordanceConvNet().eval()


def test_preprocess_is_rgb_and_height_at_the_reduced_resolution(frame):
    x = preprocess(frame)
    assert x.shape == (1, 4, 120, 160) and x.dtype == torch.float32
    assert 0.0 <= float(x.min()) and float(x.max()) <= 1.0
    height = x[0, 3]
    assert float(height[60, 80]) == pytest.approx(0.05 / 0.30, abs=1e-3)  # box top
    assert float(height[0, 0]) == 0.0 and float(height[110, 10]) == pytest.approx(0.0, abs=1e-4)


def test_predict_gives_a_map_at_the_camera_resolution(model, frame):
    affordance = model.predict(frame)
    assert affordance.shape == frame.shape and affordance.dtype == np.float32
    assert np.isfinite(affordance).all() and affordance.min() >= 0.0 and affordance.max() <= 1.0


def test_predict_restores_the_training_mode(frame):
    net = AffordanceConvNet().train()
    net.predict(frame)
    assert net.training


def test_weights_are_small():
    n_bytes = sum(p.numel() * p.element_size() for p in AffordanceConvNet().state_dict().values())
    assert n_bytes < 10e6


def test_save_load_round_trip(model, frame, tmp_path):
    path = save_weights(tmp_path / "affordance.pt", model, {"episodes": 0, "note": "untrained"})
    meta = json.loads(sidecar_path(path).read_text())
    assert meta["config"]["input_rows"] == 120 and meta["training"] == {"episodes": 0, "note": "untrained"}
    loaded = load_weights(path)
    assert not loaded.training and loaded.config == model.config
    np.testing.assert_array_equal(loaded.predict(frame), model.predict(frame))


def test_missing_files_are_named(model, tmp_path):
    with pytest.raises(WeightsError, match="nothing.pt: weight file not found"):
        load_weights(tmp_path / "nothing.pt")
    path = save_weights(tmp_path / "w.pt", model, {})
    sidecar_path(path).unlink()
    with pytest.raises(WeightsError, match=r"w\.pt: no sidecar w\.json beside it"):
        load_weights(path)


def test_corrupt_files_are_named(model, tmp_path):
    path = save_weights(tmp_path / "w.pt", model, {})
    path.write_bytes(b"not a torch file")
    with pytest.raises(WeightsError, match=r"w\.pt: not a weight file: it is not a PyTorch file"):
        load_weights(path)
    path = save_weights(tmp_path / "w.pt", model, {})
    sidecar_path(path).write_text("{ broken")
    with pytest.raises(WeightsError, match=r"w\.json: not a readable weight sidecar file \(Expecting property name"):
        load_weights(path)


def test_mismatched_weights_are_refused(tmp_path):
    path = save_weights(tmp_path / "w.pt", AffordanceConvNet(ConvNetConfig(width=8)), {})
    meta = json.loads(sidecar_path(path).read_text())
    meta["config"]["width"] = 16
    sidecar_path(path).write_text(json.dumps(meta))
    with pytest.raises(WeightsError, match=r"w\.pt: weights do not fit AffordanceConvNet"):
        load_weights(path)


@pytest.mark.parametrize("kwargs", [{"input_rows": 122}, {"width": 0}, {"height_scale": 0.0}])
def test_invalid_config_is_refused(kwargs):
    with pytest.raises(ValueError, match="ConvNetConfig"):
        ConvNetConfig(**kwargs)
