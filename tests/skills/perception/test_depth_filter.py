"""Depth preprocessing: each step does its one job, and perception holds under a D435-like sensor."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robots.interface import RGBDFrame
from robots.layout import CameraMount
from robots.sensor_model import D435, IDEAL, pose_error_transform
from skills.lift_point import GraspError, lift_point_from_pixel
from skills.perception.analytic import analytic_affordance
from skills.perception.depth_filter import (
    DEFAULT_FILTER,
    NO_FILTER,
    fill_holes,
    fit_table_plane,
    guided_smooth,
    prepared,
    remove_flying_pixels,
)
from skills.perception.geometry import height_above_table
from skills.perception.synthetic import box_on_table, render_boxes

MOUNT = CameraMount()
BOX = (0.06, 0.06, 0.05)  # m
CUP_RADIUS = 0.016  # m


def noisy(frame: RGBDFrame, model=D435, seed: int = 0, world_T_camera: np.ndarray | None = None) -> RGBDFrame:
    depth, rgb = model.apply(frame.depth, frame.rgb, frame.intrinsics.fx, np.random.default_rng(seed))
    pose = frame.world_T_camera if world_T_camera is None else world_T_camera
    return RGBDFrame(rgb, depth, frame.intrinsics, pose)


def step_image() -> np.ndarray:
    depth = np.full((60, 80), 0.70, np.float32)
    depth[:, 40:] = 0.65
    return depth


def test_flying_pixels_between_two_surfaces_are_removed_and_the_surfaces_kept():
    depth = step_image()
    depth[:, 39] = 0.675  # a column of mixed readings on the edge
    out = remove_flying_pixels(depth, 0.01, 0.004)
    assert (out[:, 39] == 0).all()
    assert np.array_equal(out[:, :39], depth[:, :39]) and np.array_equal(out[:, 40:], depth[:, 40:])


def test_holes_are_filled_from_their_surface_and_edge_holes_from_the_background():
    depth = step_image()
    depth[10:13, 60:63] = 0  # on the top face
    depth[30:50, 36:40] = 0  # a shadow left of the step, on the table
    out = fill_holes(depth, 0.01, 12)
    np.testing.assert_allclose(out[10:13, 60:63], 0.65, atol=1e-6)
    np.testing.assert_allclose(out[30:50, 36:40], 0.70, atol=1e-6)


def test_guided_smoothing_lowers_the_noise_and_keeps_the_edge():
    rng = np.random.default_rng(0)
    depth = step_image() + rng.normal(0, 0.002, (60, 80)).astype(np.float32)
    out = guided_smooth(depth, 5, 3 * 0.002)
    flat = out[10:50, 5:30] - 0.70
    assert float(flat.std()) < 0.5 * 0.002
    assert abs(float(np.median(out[:, 42])) - 0.65) < 0.002  # two pixels inside the top face
    assert abs(float(np.median(out[:, 37])) - 0.70) < 0.002


def test_the_table_plane_absorbs_a_calibration_error_that_a_fixed_height_does_not():
    clean = render_boxes([box_on_table(0.45, 0.05, BOX), box_on_table(0.58, -0.06, BOX)], MOUNT, 0)
    error = pose_error_transform(2.0, 0.3, np.random.default_rng(1))
    frame = noisy(clean, D435, 0, clean.world_T_camera @ error)
    table = height_above_table(clean) < 0.001
    plane = fit_table_plane(frame)
    assert plane is not None and plane.inliers > 0.6
    fixed = height_above_table(frame)[table]
    fitted = height_above_table(prepared(frame))[table]
    assert np.nanpercentile(np.abs(fixed), 90) > 2 * np.nanpercentile(np.abs(fitted), 90)
    assert abs(np.nanmedian(fitted)) < 0.0002 < abs(np.nanmedian(fixed))
    # the measured noise floor is the preset's sigma at the table's range (0.70 m)
    assert prepared(frame).meta["depth_noise_m"] == pytest.approx(float(D435.axial_sigma(0.70)), rel=0.2)
    assert prepared(frame).meta["filtered_noise_m"] < 0.6 * prepared(frame).meta["depth_noise_m"]


def test_prepared_is_computed_once_per_frame_and_can_be_switched_off():
    frame = noisy(render_boxes([box_on_table(0.5, 0.0, BOX)], MOUNT, 0))
    assert prepared(frame) is prepared(frame)
    assert prepared(prepared(frame)) is prepared(frame)
    assert prepared(frame, NO_FILTER) is frame
    off = dataclasses.replace(DEFAULT_FILTER, smooth=False)
    assert prepared(frame, off) is not prepared(frame)


def test_lift_point_on_a_noisy_top_is_level_and_at_the_right_height():
    clean = render_boxes([box_on_table(0.5, 0.0, BOX)], MOUNT, 0)
    row, col = (int(round(v)) for v in clean.project(np.array([0.5, 0.0, BOX[2]])))
    tilts, heights, pixel_heights = [], [], []
    for seed in range(8):
        frame = noisy(clean, D435, seed)
        lift = lift_point_from_pixel(frame, (row, col), CUP_RADIUS, np.radians(30))
        tilts.append(np.degrees(np.arccos(lift.normal[2])))
        heights.append(lift.position[2] - BOX[2])
        pixel_heights.append(frame.deproject(row, col)[2] - BOX[2])
    # correlated noise of ~1.5 mm over a 16 mm cup tips the fitted plane by a couple of degrees
    assert np.median(tilts) < 3.0 and max(tilts) < 5.0
    assert max(np.abs(heights)) < 0.002
    assert np.median(np.abs(heights)) < 0.5 * np.median(np.abs(pixel_heights))  # better than the pixel's reading


def test_the_seal_margin_check_refuses_a_cup_over_an_edge():
    clean = render_boxes([box_on_table(0.5, 0.0, BOX)], MOUNT, 0)
    frame = noisy(clean, D435, 0)
    row, col = (int(round(v)) for v in clean.project(np.array([0.5 + BOX[0] / 2 - 0.004, 0.0, BOX[2]])))
    with pytest.raises(GraspError, match="would not rest on one surface"):
        lift_point_from_pixel(frame, (row, col), CUP_RADIUS, np.radians(30))
    ideal = noisy(clean, IDEAL, 0)
    centre = tuple(int(round(v)) for v in clean.project(np.array([0.5, 0.0, BOX[2]])))
    lift_point_from_pixel(ideal, centre, CUP_RADIUS, np.radians(30))  # the middle of the face seals


def test_the_map_peaks_on_a_box_top_under_d435_noise_not_on_the_table():
    boxes = [box_on_table(0.45, 0.06, BOX), box_on_table(0.57, -0.05, (0.05, 0.05, 0.04), yaw=0.5)]
    clean = render_boxes(boxes, MOUNT, 0)
    top = height_above_table(clean) > 0.03
    for seed in range(3):
        frame = noisy(clean, dataclasses.replace(D435, subpixel_rms=0.16), seed)  # twice the D435's noise
        affordance = analytic_affordance(frame)
        assert top.flat[int(np.argmax(affordance))]
        assert affordance.max() > 0.8
        assert not (affordance[~top] > 0.5).any()
