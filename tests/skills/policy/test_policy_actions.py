"""The 8 x 32 x 32 push action space: indices, mapping back to the image, push geometry."""

from __future__ import annotations

import numpy as np
import pytest

from skills.policy.actions import (
    NUM_ACTIONS,
    action_mask,
    decode_action,
    encode_action,
    epsilon_greedy,
    push_distance_m,
    push_vector_image,
    push_vector_world,
)
from skills.policy.patch import extract_patch


@pytest.fixture
def centred_patch(make_frame, affordance_at):
    return extract_patch(make_frame(), affordance_at((240, 320)), (240, 320))


def test_encode_decode_round_trip(centred_patch):
    assert NUM_ACTIONS == 8 * 32 * 32
    for index in range(NUM_ACTIONS):
        action = decode_action(index, centred_patch)
        assert encode_action(action.direction, *action.patch_rc) == index == action.index
    action = decode_action(encode_action(3, 7, 29), centred_patch)
    assert (action.direction, action.patch_rc, action.distance_px) == (3, (7, 29), 64)
    assert action.angle_rad == pytest.approx(3 * np.pi / 4)


def test_cells_map_back_to_the_crop(centred_patch):
    p_m = np.array(centred_patch.center_rc)
    for row in (15, 16):
        for col in (15, 16):
            start = np.array(decode_action(encode_action(0, row, col), centred_patch).image_rc)
            assert np.abs(start - p_m).max() == 2
    origin = np.array(centred_patch.origin_rc)
    far_corner = origin + centred_patch.size_px - 1
    assert np.abs(np.array(decode_action(encode_action(5, 0, 0), centred_patch).image_rc) - origin).max() <= 2
    last = np.array(decode_action(encode_action(5, 31, 31), centred_patch).image_rc)
    assert np.abs(last - far_corner).max() <= 2


def test_direction_convention_in_world_and_image(make_frame):
    frame = make_frame()
    # world: from +x toward +y; the cell's camera shows +x at the image top, +y at the left
    np.testing.assert_allclose(push_vector_world(0), (1, 0), atol=1e-12)
    np.testing.assert_allclose(push_vector_world(2), (0, 1), atol=1e-12)
    np.testing.assert_allclose(push_vector_image(0, frame.world_T_camera), (-1, 0), atol=1e-12)
    np.testing.assert_allclose(push_vector_image(2, frame.world_T_camera), (0, -1), atol=1e-12)
    table_depth = 0.70
    for direction in range(8):
        d_row, d_col = push_vector_image(direction, frame.world_T_camera)
        start = frame.deproject(240, 320, depth=table_depth)
        end = frame.deproject(240 + 50 * d_row, 320 + 50 * d_col, depth=table_depth)
        moved = (end - start)[:2] / np.linalg.norm((end - start)[:2])
        np.testing.assert_allclose(moved, push_vector_world(direction), atol=1e-9)


def test_push_distance_is_half_the_patch_on_the_table(make_frame, centred_patch):
    frame = make_frame()  # the box top under (240, 320) must not change the distance
    distance = push_distance_m(decode_action(0, centred_patch))
    assert distance == pytest.approx(64 * 0.70 / frame.intrinsics.fx)
    assert distance == pytest.approx(0.0774, abs=5e-4)
    start = frame.deproject(240, 320, depth=0.70)
    end = frame.deproject(240 - 64, 320, depth=0.70)
    assert np.linalg.norm(end - start) == pytest.approx(distance)


def test_action_mask_excludes_pushes_starting_off_image(make_frame, affordance_at, centred_patch):
    assert action_mask(centred_patch).all()
    corner = extract_patch(make_frame(), affordance_at((5, 5)), (5, 5))
    mask = action_mask(corner)
    for index in np.flatnonzero(mask)[::97]:
        row, col = decode_action(index, corner).image_rc
        assert 0 <= row < 480 and 0 <= col < 640
    for index in np.flatnonzero(~mask)[::97]:
        assert min(decode_action(index, corner).image_rc) < 0


def test_epsilon_greedy_respects_the_mask():
    q = np.arange(NUM_ACTIONS, dtype=np.float32)
    allowed = np.zeros(NUM_ACTIONS, bool)
    allowed[[3, 10, 20]] = True
    rng = np.random.default_rng(0)
    assert epsilon_greedy(q, 0.0, rng) == NUM_ACTIONS - 1
    assert epsilon_greedy(q, 0.0, rng, allowed) == 20
    assert {epsilon_greedy(q, 1.0, rng, allowed) for _ in range(50)} == {3, 10, 20}


def test_bad_indices_are_refused(centred_patch):
    with pytest.raises(ValueError, match="action index"):
        decode_action(NUM_ACTIONS, centred_patch)
    with pytest.raises(ValueError, match="direction"):
        encode_action(8, 0, 0)
    with pytest.raises(ValueError, match="grid"):
        encode_action(0, 32, 0)
