"""The push environment as an RL user meets it: made by id without a prior import, a reset that only
observes, an action mask without pushes over empty table."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from skills.policy.actions import NUM_DIRECTIONS, encode_action, push_touch_mask
from skills.policy.patch import HEIGHT_UNIT_M, NUM_CHANNELS, PATCH_CELLS, Patch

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
    """A patch of empty table with one 5 cm tall block over cells 14..18 x 14..18."""
    observation = np.zeros((NUM_CHANNELS, PATCH_CELLS, PATCH_CELLS), np.float32)
    observation[3, 14:19, 14:19] = 0.05 / HEIGHT_UNIT_M
    return Patch(observation, origin_rc=(176, 256), scale=4, center_rc=(240, 320), image_shape=(480, 640))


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


def test_the_environment_mask_keeps_pushes_on_the_objects_only(make_env):
    env = make_env(STAIRCASE)
    try:
        _, info = env.reset(seed=1)
        request = env.policy.request
        mask, inside = info["action_mask"], request.action_mask
        assert not (mask & ~inside).any(), "a push starting outside the image is never marked"
        assert mask.sum() < inside.sum(), "some pushes inside the image cannot touch anything"
        assert np.array_equal(mask, inside & push_touch_mask(request.patch, request.frame.world_T_camera))
        assert mask.any()
    finally:
        env.close()
