"""Ray-cast synthetic frames agree with the camera model."""

from __future__ import annotations

import numpy as np
import pytest

from robots.layout import CameraMount
from skills.perception.geometry import height_above_table
from skills.perception.synthetic import box_on_table, render_boxes


def test_depth_of_table_and_box_top():
    frame = render_boxes([box_on_table(0.55, 0.05, (0.06, 0.08, 0.04), yaw=0.3)])
    row, col = (int(round(v)) for v in frame.project(np.array([0.55, 0.05, 0.04])))
    assert frame.depth[row, col] == pytest.approx(0.70 - 0.04, abs=1e-5)
    assert tuple(frame.rgb[row, col]) == (200, 120, 60)
    height = height_above_table(frame)
    assert height[row, col] == pytest.approx(0.04, abs=1e-5)
    assert np.abs(height[:20, :20]).max() < 1e-5  # bare table
    np.testing.assert_allclose(frame.deproject(row, col), [0.55, 0.05, 0.04], atol=2e-3)


def test_tilted_box_rests_on_the_table():
    box = box_on_table(0.5, 0.0, (0.06, 0.06, 0.04), tilt=np.radians(20))
    corners = (
        np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * np.array(box.size) / 2
    )
    assert (corners @ box.rotation.T + box.center)[:, 2].min() == pytest.approx(0.0, abs=1e-12)


def test_noise_and_holes_follow_the_mount_and_seed():
    mount = CameraMount(depth_noise=0.002, missing_depth=0.1)
    a, b = render_boxes([], mount, seed=1), render_boxes([], mount, seed=1)
    np.testing.assert_array_equal(a.depth, b.depth)
    assert np.mean(a.depth == 0) == pytest.approx(0.1, abs=0.01)
    assert np.std(a.depth[a.depth > 0]) > 0.001
