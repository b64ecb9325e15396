"""The local patch around p_M: crop, resize, channels, padding at the image border."""

from __future__ import annotations

import numpy as np
import pytest

from robots.layout import CameraMount
from skills.policy.patch import (
    CHANNELS,
    HEIGHT_UNIT_M,
    NUM_CHANNELS,
    extract_patch,
    patch_centre_with_room,
    patch_side_px,
)

HEIGHT = CHANNELS.index("height")
AFFORDANCE = CHANNELS.index("affordance")


def test_patch_shape_origin_and_channels(make_frame, affordance_at):
    frame = make_frame()  # a 40 px, 5 cm box centred at (240, 320)
    patch = extract_patch(frame, affordance_at((240, 320)), (240, 320))

    assert patch.observation.shape == (NUM_CHANNELS, 32, 32)
    assert patch.observation.dtype == np.float32
    assert patch.origin_rc == (176, 256) and patch.scale == 4 and patch.size_px == 128
    rgb = patch.observation[:3]
    assert rgb.min() >= 0.0 and rgb.max() <= 1.0
    assert rgb[:, 0, 0] == pytest.approx([128 / 255] * 3)  # table corner
    height = patch.observation[HEIGHT] * HEIGHT_UNIT_M
    assert height[16, 16] == pytest.approx(0.05, abs=1e-5)  # box top
    assert height[0, 0] == pytest.approx(0.0, abs=1e-5)  # table
    assert np.unravel_index(patch.observation[AFFORDANCE].argmax(), (32, 32)) in {
        (15, 15),
        (15, 16),
        (16, 15),
        (16, 16),
    }
    assert patch.valid_cells().all()


def test_height_is_measured_from_the_table_not_the_camera(make_frame, affordance_at):
    frame = make_frame(mount=CameraMount(height=1.0))
    patch = extract_patch(frame, affordance_at((240, 320)), (240, 320))
    assert patch.observation[HEIGHT, 16, 16] * HEIGHT_UNIT_M == pytest.approx(0.05, abs=1e-5)


def test_border_patch_is_padded_with_empty_table(make_frame, affordance_at):
    frame = make_frame(boxes=((20, 20, 15, 0.04),))
    affordance = affordance_at((5, 5))
    corner = extract_patch(frame, affordance, (5, 5))  # origin (-59, -59): 14 cells fully outside
    inner = extract_patch(frame, affordance, (69, 69))  # origin (5, 5): cell j of it = cell j + 16

    assert corner.origin_rc == (-59, -59)
    np.testing.assert_array_equal(corner.observation[:, :14, :], 0.0)
    np.testing.assert_array_equal(corner.observation[:, :, :14], 0.0)
    np.testing.assert_allclose(corner.observation[:, 16:, 16:], inner.observation[:, :16, :16], atol=1e-6)
    valid = corner.valid_cells()
    assert not valid[:15].any() and not valid[:, :15].any() and valid[15:, 15:].all()


def test_missing_depth_is_filled_with_the_crop_median(make_frame, affordance_at):
    frame = make_frame(boxes=())
    frame.depth[200:230, 300:330] = np.nan
    frame.depth[250:260, 300:330] = 0.0
    patch = extract_patch(frame, affordance_at((240, 320)), (240, 320))
    assert np.isfinite(patch.observation).all()
    np.testing.assert_allclose(patch.observation[HEIGHT], 0.0, atol=1e-5)

    frame.depth[:] = np.nan  # no reading at all: the table
    patch = extract_patch(frame, affordance_at((240, 320)), (240, 320))
    np.testing.assert_array_equal(patch.observation[HEIGHT], 0.0)


def test_bad_inputs_are_refused_with_a_reason(make_frame, affordance_at):
    frame = make_frame()
    with pytest.raises(ValueError, match="outside"):
        extract_patch(frame, affordance_at((0, 0)), (480, 10))
    with pytest.raises(ValueError, match="affordance map"):
        extract_patch(frame, np.zeros((10, 10)), (240, 320))
    with pytest.raises(ValueError, match="patch side"):
        extract_patch(frame, affordance_at((0, 0)), (240, 320), side_m=0.0)


def test_the_patch_side_is_metres_on_the_table_for_any_resolution_and_mount(make_frame):
    from robots.layout import CameraMount
    from skills.policy.patch import PATCH_SIDE_M, patch_side_px

    assert PATCH_SIDE_M == pytest.approx(0.1546, abs=1e-4)
    for mount, side_px in ((CameraMount(), 128), (CameraMount(width=320, height_px=240), 64),
                           (CameraMount(width=160, height_px=120), 32), (CameraMount(height=1.0), 90)):
        frame = make_frame(boxes=(), mount=mount)
        centre = (mount.height_px // 2, mount.width // 2)
        assert patch_side_px(frame, centre) == side_px  # 0.1546 m * fx / table depth, rounded
        patch = extract_patch(frame, np.zeros(frame.shape, np.float32), centre)
        assert patch.observation.shape == (NUM_CHANNELS, 32, 32) and patch.size_px == side_px
        corners = [frame.deproject(*patch.cell_center_rc(i, j), depth=mount.height) for i, j in ((0, 0), (31, 31))]
        assert np.linalg.norm(corners[1] - corners[0]) / np.sqrt(2) == pytest.approx(31 / 32 * PATCH_SIDE_M, rel=0.03)


def _occupied(shape: tuple[int, int], boxes) -> np.ndarray:
    mask = np.zeros(shape, bool)
    for row, col, half, _ in boxes:
        mask[row - half:row + half, col - half:col + half] = True
    return mask


def test_the_push_patch_stays_on_p_m_while_its_pushes_can_land_on_the_table(make_frame):
    boxes = ((240, 320, 20, 0.05),)  # 5 cm: the patch around it shows table all round
    frame = make_frame(boxes)
    assert patch_centre_with_room(frame, _occupied(frame.shape, boxes), (240, 320)) == (240, 320)


def test_the_push_patch_moves_to_the_edge_of_a_mass_wider_than_itself(make_frame):
    boxes = ((240, 300, 110, 0.05),)  # 27 cm square: the patch around its middle is all mass
    frame = make_frame(boxes)
    occupied = _occupied(frame.shape, boxes)
    row, col = patch_centre_with_room(frame, occupied, (250, 300))
    half = patch_side_px(frame, (row, col)) // 2
    window = occupied[row - half:row + half, col - half:col + half]
    assert (row, col) != (250, 300) and window.any() and not window.all()  # the mass's edge and table beside it
    assert row > 250 and abs(col - 300) < 10  # toward the nearest free table: the bottom edge (row 350)
