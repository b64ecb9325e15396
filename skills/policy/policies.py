"""Push policies: given a frame, its affordance map and p_M, choose the push to make.

Both policies look at the same local patch around p_M (:func:`~.patch.extract_patch`), choose in
the same 8 x 32 x 32 action space and never start a push from a cell whose centre lies outside
the image.  All randomness comes from the ``rng`` passed to :meth:`PushPolicy.choose`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from robots.interface import RGBDFrame

from .actions import PushAction, action_mask, decode_action, epsilon_greedy, sample_action
from .patch import extract_patch
from .qnet import PushQNetwork

__all__ = ["DQNPushPolicy", "PushPolicy", "RandomPushPolicy"]


@runtime_checkable
class PushPolicy(Protocol):
    """Chooses a push that should improve the affordance map around its best point."""

    #: Short name for reports ("random", "dqn").
    name: str

    def choose(
        self,
        frame: RGBDFrame,
        affordance: np.ndarray,
        p_max_rc: tuple[int, int],
        rng: np.random.Generator,
    ) -> PushAction:
        """The push for ``frame`` (affordance HxW in [0, 1], p_M as image pixel (row, col))."""
        ...


class RandomPushPolicy:
    """The paper's baseline: a uniformly random push among those starting inside the image."""

    name = "random"

    def choose(
        self,
        frame: RGBDFrame,
        affordance: np.ndarray,
        p_max_rc: tuple[int, int],
        rng: np.random.Generator,
    ) -> PushAction:
        patch = extract_patch(frame, affordance, p_max_rc)
        return decode_action(sample_action(action_mask(patch), rng), patch)


class DQNPushPolicy:
    """The push of highest Q-value, or with probability ``epsilon`` a random one.

    Inference runs under ``torch.inference_mode`` in the caller's thread settings; call
    ``torch.set_num_threads(1)`` in the process for a single-core cell (~4 ms per choice).
    """

    name = "dqn"

    def __init__(self, model: PushQNetwork, epsilon: float = 0.0) -> None:
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {epsilon}")
        self.model = model.eval()
        self.epsilon = epsilon

    def choose(
        self,
        frame: RGBDFrame,
        affordance: np.ndarray,
        p_max_rc: tuple[int, int],
        rng: np.random.Generator,
    ) -> PushAction:
        patch = extract_patch(frame, affordance, p_max_rc)
        q_values = self.model.q_values(patch.observation)
        return decode_action(epsilon_greedy(q_values, self.epsilon, rng, action_mask(patch)), patch)
