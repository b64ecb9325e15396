"""The push policy's reward (Deng et al. 2019, "Reward function"): did the push raise Φ?

Φ is the metric of the affordance map (``skills.perception.phi``); the DQN learns to push where the
next map's Φ comes out higher, i.e. where objects are parted so that one can be lifted.
"""

from __future__ import annotations

__all__ = ["push_reward"]


def push_reward(phi_prev: float, phi_now: float, delta: float = 0.01) -> float:
    """The push policy's reward: +1 if Φ rose by more than ``delta`` (Φ_i > Φ_{i-1} + δ), else -1."""
    return 1.0 if phi_now > phi_prev + delta else -1.0
