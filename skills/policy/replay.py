"""The replay memory of the DQN learner: transitions in a fixed-size ring, sampled uniformly.

The buffer owns its sampling generator and saves it with the transitions
(:meth:`ReplayBuffer.state_dict`), so a resumed run draws the same batches.  Each transition keeps
the actions the policy may take in its next observation (``next_allowed``, the environment's action
mask), so that the learner's target takes its maximum over those only: the Q-network is trained on
them alone, and its values elsewhere mean nothing (:func:`skills.policy.actions.pushes_worth_making`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from skills.policy.actions import NUM_ACTIONS

__all__ = ["ReplayBuffer", "Transition", "TransitionBatch"]


@dataclass(frozen=True)
class Transition:
    """One push: observation (C, 32, 32) float32, action index, reward, next observation, done, and
    ``next_allowed``: bool (actions,) of the actions the policy may take in the next observation
    (None: every action)."""

    observation: np.ndarray
    action: int
    reward: float
    next_observation: np.ndarray
    done: bool
    next_allowed: np.ndarray | None = None


@dataclass(frozen=True)
class TransitionBatch:
    """B transitions: observations and next_observations float32 (B, C, 32, 32), actions int64
    (B,), rewards float32 (B,), dones bool (B,), next_allowed bool (B, actions) (None: every action)."""

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_observations: np.ndarray
    dones: np.ndarray
    next_allowed: np.ndarray | None = None


class ReplayBuffer:
    """A fixed-size ring of transitions, sampled uniformly (with replacement).

    Memory: 2 x capacity x prod(obs_shape) x 4 bytes (40 kB a transition for the 5 x 32 x 32
    patch, 80 MB for 2000), and the next observation's allowed actions as bits (1 kB for 8192).
    """

    _ARRAYS = ("observations", "actions", "rewards", "next_observations", "dones", "next_allowed_bits")

    def __init__(self, capacity: int, obs_shape: tuple[int, ...], seed: int | np.random.SeedSequence,
                 num_actions: int = NUM_ACTIONS) -> None:
        if capacity < 1:
            raise ValueError(f"replay capacity must be at least 1, got {capacity}")
        self.capacity = capacity
        self.obs_shape = tuple(obs_shape)
        self.rng = np.random.default_rng(seed)
        self.observations = np.zeros((capacity, *self.obs_shape), np.float32)
        self.actions = np.zeros(capacity, np.int64)
        self.rewards = np.zeros(capacity, np.float32)
        self.next_observations = np.zeros((capacity, *self.obs_shape), np.float32)
        self.dones = np.zeros(capacity, bool)
        self.num_actions = num_actions
        self.next_allowed_bits = np.zeros((capacity, (num_actions + 7) // 8), np.uint8)
        self._every_action = np.packbits(np.ones(num_actions, bool))
        self._next = 0
        self._size = 0

    def __len__(self) -> int:
        return self._size

    def add(self, transition: Transition) -> None:
        """Store ``transition``, overwriting the oldest one when full."""
        i = self._next
        self.observations[i] = transition.observation
        self.actions[i] = transition.action
        self.rewards[i] = transition.reward
        self.next_observations[i] = transition.next_observation
        self.dones[i] = transition.done
        allowed = transition.next_allowed
        if allowed is not None and np.shape(allowed) != (self.num_actions,):
            raise ValueError(f"next_allowed has shape {np.shape(allowed)}, not ({self.num_actions},)")
        self.next_allowed_bits[i] = self._every_action if allowed is None else np.packbits(allowed)
        self._next = (i + 1) % self.capacity
        self._size = min(self._size + 1, self.capacity)

    def sample(self, batch_size: int) -> TransitionBatch:
        """``batch_size`` transitions drawn uniformly with replacement (copies)."""
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        idx = self.rng.integers(self._size, size=batch_size)
        return self._batch(idx)

    def _batch(self, idx: np.ndarray) -> TransitionBatch:
        """The transitions in slots ``idx`` (copies)."""
        arrays = {name: getattr(self, name)[idx] for name in self._ARRAYS}
        bits = arrays.pop("next_allowed_bits")
        allowed = np.unpackbits(bits, axis=1, count=self.num_actions).astype(bool)
        return TransitionBatch(**arrays, next_allowed=allowed)

    def state_dict(self) -> dict:
        """The stored transitions (as tensors), the ring position and the sampling generator."""
        state = {name: torch.from_numpy(getattr(self, name)[: self._size].copy()) for name in self._ARRAYS}
        return {
            **state,
            "capacity": self.capacity,
            "obs_shape": list(self.obs_shape),
            "next": self._next,
            "size": self._size,
            "rng": self.rng.bit_generator.state,
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore what :meth:`state_dict` returned, into a buffer of the same capacity and shape."""
        if state["capacity"] != self.capacity or tuple(state["obs_shape"]) != self.obs_shape:
            raise ValueError(
                f"replay state of capacity {state['capacity']} x {tuple(state['obs_shape'])} does not fit "
                f"a buffer of capacity {self.capacity} x {self.obs_shape}"
            )
        size = int(state["size"])
        for name in self._ARRAYS:
            array = getattr(self, name)
            array[:] = 0
            if name == "next_allowed_bits" and name not in state:  # saved before the masks were kept:
                array[:size] = self._every_action  # the maximum over every action, as those runs learnt
                continue
            array[:size] = state[name].numpy()
        self._next, self._size = int(state["next"]), size
        self.rng.bit_generator.state = state["rng"]
