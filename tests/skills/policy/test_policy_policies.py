"""The random and DQN push policies."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from skills.policy.actions import action_mask, decode_action, pushes_worth_making
from skills.policy.patch import extract_patch
from skills.policy.policies import DQNPushPolicy, RandomPushPolicy
from skills.policy.qnet import PushQNetwork


@pytest.fixture
def scene(make_frame, affordance_at):
    return make_frame(), affordance_at((240, 320)), (240, 320)


@pytest.fixture
def dqn_policy() -> DQNPushPolicy:
    torch.manual_seed(0)
    return DQNPushPolicy(PushQNetwork(base_channels=4))


def test_both_policies_answer_with_a_push_of_the_patch_that_starts_inside_the_image(scene, dqn_policy):
    patch = extract_patch(*scene)
    for policy, name in ((RandomPushPolicy(), "random"), (dqn_policy, "dqn")):
        assert policy.name == name  # what reports call it
        push = policy.choose(*scene, np.random.default_rng(0))
        assert push == decode_action(push.index, patch)  # one of the patch's 8 x 32 x 32 pushes
        assert action_mask(patch)[push.index], f"{name}: the push starts outside the image"


def test_random_policy_is_seeded(scene):
    policy = RandomPushPolicy()

    def indices(seed: int) -> list[int]:
        rng = np.random.default_rng(seed)
        return [policy.choose(*scene, rng).index for _ in range(20)]

    assert indices(7) == indices(7)
    assert indices(7) != indices(8)
    assert len({policy.choose(*scene, np.random.default_rng(s)).direction for s in range(40)}) == 8


def test_random_policy_starts_inside_the_image_at_the_border(make_frame, affordance_at):
    frame, p_m = make_frame(), (3, 636)
    affordance, rng = affordance_at(p_m), np.random.default_rng(0)
    for _ in range(100):
        row, col = RandomPushPolicy().choose(frame, affordance, p_m, rng).image_rc
        assert 0 <= row < 480 and 0 <= col < 640


def test_dqn_policy_is_greedy_on_the_q_values(scene, dqn_policy):
    frame, affordance, p_m = scene
    patch = extract_patch(frame, affordance, p_m)
    q = dqn_policy.model(torch.from_numpy(patch.observation)[None]).detach().numpy().ravel()
    allowed = pushes_worth_making(patch, frame.world_T_camera)
    expected = decode_action(int(np.argmax(np.where(allowed, q, -np.inf))), patch)
    assert dqn_policy.choose(*scene, np.random.default_rng(0)) == expected


class _PrefersEmptyTable(PushQNetwork):
    """A Q-network whose highest value is a push over empty table (the values a trained network has
    for actions it never learned about can be anything)."""

    def __init__(self, best: int) -> None:
        super().__init__(base_channels=4)
        self.best = best

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        q = np.zeros(8192, np.float32)
        q[self.best] = 10.0
        return q


def test_dqn_policy_chooses_only_among_the_pushes_it_was_trained_on(make_frame, affordance_at):
    frame, p_m = make_frame(), (240, 320)
    affordance = affordance_at(p_m)
    patch = extract_patch(frame, affordance, p_m)
    worth = pushes_worth_making(patch, frame.world_T_camera)
    idle = np.flatnonzero(action_mask(patch) & ~worth)  # inside the image, touching nothing
    assert worth.any() and idle.size
    push = DQNPushPolicy(_PrefersEmptyTable(int(idle[0]))).choose(frame, affordance, p_m, np.random.default_rng(0))
    assert worth[push.index]


def test_dqn_policy_explores_with_epsilon(scene, dqn_policy):
    explorer = DQNPushPolicy(dqn_policy.model, epsilon=1.0)
    rng = np.random.default_rng(0)
    assert len({explorer.choose(*scene, rng).index for _ in range(10)}) > 1
    with pytest.raises(ValueError, match="epsilon"):
        DQNPushPolicy(dqn_policy.model, epsilon=1.5)


def test_dqn_policy_does_not_repeat_a_push_that_changed_nothing(scene, dqn_policy, make_frame, affordance_at):
    rng = np.random.default_rng(0)
    first = dqn_policy.choose(*scene, rng)
    second = dqn_policy.choose(*scene, rng)  # the same patch again: the push changed nothing
    assert second.index != first.index
    assert second.direction != first.direction or max(
        abs(a - b) for a, b in zip(second.patch_rc, first.patch_rc, strict=True)) > DQNPushPolicy.TRIED_RADIUS
    # elsewhere on the table the pushes tried here rule out nothing
    moved = make_frame(((120, 140, 20, 0.05),)), affordance_at((120, 140)), (120, 140)
    fresh = DQNPushPolicy(dqn_policy.model)
    assert dqn_policy.choose(*moved, rng) == fresh.choose(*moved, rng)


def test_dqn_policy_does_not_repeat_itself_on_a_noisy_camera(dqn_policy, make_frame, affordance_at):
    """Every frame of a real depth camera differs (2 mm noise here) and p_M wanders by a pixel: the
    memory of recent pushes is on the table, so the same push is not made again and again."""
    noise, rng = np.random.default_rng(1), np.random.default_rng(0)
    chosen = []
    for k in range(DQNPushPolicy.TRIED_MEMORY):
        frame = make_frame()
        frame.depth[:] += noise.normal(0.0, 0.002, frame.depth.shape).astype(np.float32)
        p_m = (240 + k % 2, 320 - k % 3)
        push = dqn_policy.choose(frame, affordance_at(p_m), p_m, rng)
        start = frame.deproject(*push.image_rc, frame.depth[push.image_rc])
        chosen.append((push.direction, start))
    for i, (direction, start) in enumerate(chosen):
        for other_direction, other in chosen[:i]:
            assert direction != other_direction or np.linalg.norm((start - other)[:2]) > 0.01
