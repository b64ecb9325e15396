"""Prioritised replay on the learner (Schaul et al. 2016, as Ape-X's learner keeps it).

``pickcell train-push --prioritised`` (with ``--envs N`` or ``--ray``): a transition is drawn with
probability proportional to ``priority ** alpha``, where its priority is its last absolute TD error
plus ``epsilon``; a new transition gets the largest priority seen so far, so it is replayed soon.
Each gradient step weights its samples by ``(size * P(i)) ** -beta`` over the largest such weight
(the importance correction of the non-uniform draw).  The priorities are saved with the buffer, so a
resumed run draws the same batches.  Sampling a proportional draw over the whole buffer costs
O(size) numpy work a step (about 0.1 ms for 5000 transitions), below a gradient step's cost, so no
sum tree.
"""

from __future__ import annotations

import numpy as np
import torch

from skills.policy.replay import ReplayBuffer, Transition, TransitionBatch

#: Schaul et al.'s proportional variant: alpha, beta (constant here), epsilon.
ALPHA, BETA, EPSILON = 0.6, 0.4, 1e-3


class PrioritisedReplay(ReplayBuffer):
    """A :class:`~skills.policy.replay.ReplayBuffer` drawn by priority.

    Make one with :meth:`replacing` (the agent's buffer's size and sampling generator).  After
    :meth:`sample`, ``last_indices`` and ``last_weights`` are the draw's slots and importance weights;
    give the TD errors back with :meth:`update_priorities`.
    """

    def __init__(self, capacity: int, obs_shape: tuple[int, ...], seed, alpha: float = ALPHA, beta: float = BETA,
                 epsilon: float = EPSILON) -> None:
        super().__init__(capacity, obs_shape, seed)
        self.alpha, self.beta, self.epsilon = alpha, beta, epsilon
        self.priorities = np.zeros(capacity, np.float64)
        self.max_priority = 1.0
        self.last_indices: np.ndarray | None = None
        self.last_weights: np.ndarray | None = None

    @classmethod
    def replacing(cls, replay: ReplayBuffer) -> PrioritisedReplay:
        """An empty prioritised buffer of ``replay``'s capacity and shape, drawing from its generator."""
        if len(replay):
            raise ValueError("replace the replay buffer before it holds transitions")
        buffer = cls(replay.capacity, replay.obs_shape, 0)
        buffer.rng = replay.rng
        return buffer

    def add(self, transition: Transition) -> None:
        self.priorities[self._next] = self.max_priority
        super().add(transition)

    def sample(self, batch_size: int) -> TransitionBatch:
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        scaled = self.priorities[: self._size] ** self.alpha
        probabilities = scaled / scaled.sum()
        idx = self.rng.choice(self._size, size=batch_size, p=probabilities)
        weights = (self._size * probabilities[idx]) ** -self.beta
        self.last_indices, self.last_weights = idx, (weights / weights.max()).astype(np.float32)
        return self._batch(idx)

    def update_priorities(self, indices: np.ndarray, td_errors: np.ndarray) -> None:
        """The new priorities of the slots ``indices``: their absolute TD errors plus epsilon."""
        priorities = np.abs(np.asarray(td_errors, np.float64)) + self.epsilon
        self.priorities[indices] = priorities
        self.max_priority = max(self.max_priority, float(priorities.max()))

    def state_dict(self) -> dict:
        return {**super().state_dict(), "priorities": torch.from_numpy(self.priorities[: self._size].copy()),
                "max_priority": self.max_priority}

    def load_state_dict(self, state: dict) -> None:
        if "priorities" not in state:
            raise ValueError("the replay state has no priorities (the run did not use prioritised replay)")
        super().load_state_dict(state)
        self.priorities[:] = 0.0
        self.priorities[: self._size] = state["priorities"].numpy()
        self.max_priority = float(state["max_priority"])
