"""The replay memory of the DQN learner: transitions in a fixed-size ring, sampled uniformly.

The buffer owns its sampling generator and saves it with the transitions
(:meth:`ReplayBuffer.state_dict`), so a resumed run draws the same batches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

__all__ = ["ReplayBuffer", "Transition", "TransitionBatch"]


@dataclass(frozen=True)
class Transition:
    """One push: observation (C, 32, 32) float32, action index, reward, next observation, done."""

    observation: np.ndarray
    action: int
    reward: float
    next_observation: np.ndarray
    done: bool


@dataclass(frozen=True)
class TransitionBatch:
    """B transitions: observations and next_observations float32 (B, C, 32, 32), actions int64
    (B,), rewards float32 (B,), dones bool (B,)."""

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_observations: np.ndarray
    dones: np.ndarray


class ReplayBuffer:
    """A fixed-size ring of transitions, sampled uniformly (with replacement).

    Memory: 2 x capacity x prod(obs_shape) x 4 bytes (40 kB a transition for the 5 x 32 x 32
    patch, 80 MB for 2000).
    """

    _ARRAYS = ("observations", "actions", "rewards", "next_observations", "dones")

    def __init__(self, capacity: int, obs_shape: tuple[int, ...], seed: int | np.random.SeedSequence) -> None:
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
        self._next = (i + 1) % self.capacity
        self._size = min(self._size + 1, self.capacity)

    def sample(self, batch_size: int) -> TransitionBatch:
        """``batch_size`` transitions drawn uniformly with replacement (copies)."""
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        idx = self.rng.integers(self._size, size=batch_size)
        return TransitionBatch(**{name: getattr(self, name)[idx] for name in self._ARRAYS})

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
            array[:size] = state[name].numpy()
        self._next, self._size = int(state["next"]), size
        self.rng.bit_generator.state = state["rng"]
