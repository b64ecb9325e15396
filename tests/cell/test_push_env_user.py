"""The push environment as an RL user meets it: made by id without a prior import, a reset that only
observes, an action mask without pushes over empty table."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from skills.policy.actions import (
    NUM_DIRECTIONS,
    encode_action,
    push_keeps_inside_mask,
    push_touch_mask,
    pushes_worth_making,
)
from skills.policy.patch import HEIGHT_UNIT_M, NUM_CHANNELS, PATCH_CELLS, PATCH_SIDE_M, Patch

ROOT = Path(__file__).resolve().parents[2]
STAIRCASE = "scenarios/situations/staircase.yaml"  # Φ starts at ~0.65: the first decision is a push
#: The cell's camera convention (robots/layout.py): looking down, image top toward +x, image right toward -y.
LOOKING_DOWN = np.array([[0.0, -1.0, 0.0, 0.5], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.7], [0, 0, 0, 1]])


def test_the_module_id_form_makes_the_environment_in_a_fresh_interpreter(child_process):
    code = ("import sys, gymnasium as gym\n"
            f"env = gym.make('cell.envs:pickcell/PushToPick-v0', scenes={STAIRCASE!r}, max_operations=2)\n"
            "observation, info = env.reset(seed=1)\n"
            "assert observation.shape == (5, 32, 32), observation.shape\n"
            "print('ok', info['operations'], type(env.unwrapped).__name__)\n")
    done = child_process.python("-c", code, cwd=ROOT, timeout=240)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split()[-3:] == ["ok", "0", "PushToPickEnv"]


def test_reset_only_observes(make_env):
    env = make_env("mixed")
    skipped = 0
    try:
        for seed in range(3):  # seed 0 draws a scene whose first decision would be a removal: it is skipped
            _, info = env.reset(seed=seed)
            skipped += info["skipped_scenes"]
            assert (info["operations"], info["removed"], info["pushes"]) == (0, 0, 0), info
            made = [e["event"] for e in env.cell.record.events if e["event"] in ("push", "lift_attempt", "removed")]
            assert not made and env.policy.waiting
        assert skipped >= 1
    finally:
        env.close()


def block_patch() -> Patch:
    """A patch of empty table with one 5 cm tall block over cells 14..18 x 14..18, centred on (0.5, 0)
    m of the table (image top toward +x, image right toward -y)."""
    observation = np.zeros((NUM_CHANNELS, PATCH_CELLS, PATCH_CELLS), np.float32)
    observation[3, 14:19, 14:19] = 0.05 / HEIGHT_UNIT_M
    cell_m = PATCH_SIDE_M / PATCH_CELLS
    rows, cols = np.mgrid[0:PATCH_CELLS, 0:PATCH_CELLS]
    table_xy = np.stack([0.5 + (15.5 - rows) * cell_m, (15.5 - cols) * cell_m], axis=-1)
    return Patch(observation, origin_rc=(176, 256), scale=4, center_rc=(240, 320), image_shape=(480, 640),
                 table_xy=table_xy)


def test_the_touch_mask_rules_out_pushes_over_empty_table():
    mask = push_touch_mask(block_patch(), LOOKING_DOWN)
    assert mask.shape == (NUM_DIRECTIONS * PATCH_CELLS**2,)
    assert mask[encode_action(0, 30, 16)]  # toward the image top from below the block: reaches it
    assert mask[encode_action(6, 16, 2)]  # toward the image right from its left
    assert not mask[encode_action(0, 5, 16)]  # above the block, away from it: empty all the way
    assert not mask[encode_action(4, 30, 16)]  # below it, toward the bottom: empty
    assert not mask[encode_action(2, 2, 2)]
    # landing on the block lifts the sweep over it: nothing of its height stands in the way
    assert not any(mask[encode_action(d, 16, 16)] for d in range(NUM_DIRECTIONS))
    assert 0 < mask.sum() < mask.size / 2


def test_a_push_landing_on_a_packed_mass_passes_over_it_unless_something_taller_stands_ahead():
    patch = block_patch()
    patch.observation[3, 14:19, 4:30] = 0.05 / HEIGHT_UNIT_M  # a wide mass of one height
    mask = push_touch_mask(patch, LOOKING_DOWN)
    assert mask[encode_action(6, 16, 0)]  # from the table at its left edge, into it
    assert not mask[encode_action(6, 16, 10)]  # lands on it: sweeps over its top
    patch.observation[3, 14:19, 20:24] = 0.09 / HEIGHT_UNIT_M  # a taller block on the path
    assert push_touch_mask(patch, LOOKING_DOWN)[encode_action(6, 16, 10)]


def test_a_push_that_would_carry_the_block_past_the_workspace_edge_is_not_worth_making():
    patch = block_patch()  # the block's +x face at x = 0.512 m
    toward_x, away = encode_action(0, 30, 16), encode_action(4, 2, 16)  # from below it toward +x; from above, -x
    roomy = (np.array([0.2, -0.3]), np.array([0.8, 0.3]))
    near = (np.array([0.2, -0.3]), np.array([0.58, 0.3]))  # +x edge 7 cm ahead of the block
    keeps_roomy, keeps_near = (push_keeps_inside_mask(patch, LOOKING_DOWN, w) for w in (roomy, near))
    assert keeps_roomy[toward_x] and keeps_roomy[away]
    assert not keeps_near[toward_x], "the sweep ends 4 cm short of the edge, the block's depth and slide carry it out"
    assert keeps_near[away]
    assert keeps_near[encode_action(2, 5, 16)], "a push that touches nothing carries nothing out"
    assert not keeps_near[encode_action(0, 5, 2)], "one that planning would refuse (shorter than MIN_PUSH) is no push"
    worth = pushes_worth_making(patch, LOOKING_DOWN, near)
    assert not worth[toward_x] and worth[away]
    assert np.array_equal(pushes_worth_making(patch, LOOKING_DOWN), push_touch_mask(patch, LOOKING_DOWN)
                          & pushes_worth_making(patch, LOOKING_DOWN))


def test_the_environment_mask_keeps_pushes_on_the_objects_only(make_env):
    env = make_env(STAIRCASE)
    try:
        _, info = env.reset(seed=1)
        request = env.policy.request
        mask, inside = info["action_mask"], request.action_mask
        assert not (mask & ~inside).any(), "a push starting outside the image is never marked"
        assert mask.sum() < inside.sum(), "some pushes inside the image cannot touch anything"
        touching = inside & push_touch_mask(request.patch, request.frame.world_T_camera)
        keeps = push_keeps_inside_mask(request.patch, request.frame.world_T_camera,
                                       env.cell.services.layout.workspace_bounds())
        assert np.array_equal(mask, touching & keeps)
        assert mask.any()
    finally:
        env.close()
