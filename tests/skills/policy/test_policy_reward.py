"""The push policy's reward: +1 when Φ rose by more than δ, else -1."""

from __future__ import annotations

from skills.policy.reward import push_reward


def test_push_reward_is_plus_one_only_when_phi_rose_by_more_than_delta():
    assert push_reward(0.5, 0.52) == 1.0
    assert push_reward(0.5, 0.505) == -1.0  # rose, by less than the default δ = 0.01
    assert push_reward(0.5, 0.4) == -1.0
    assert push_reward(0.5, 0.51, delta=0.0) == 1.0
    assert push_reward(0.5, 0.5, delta=0.0) == -1.0  # unchanged is not a rise
