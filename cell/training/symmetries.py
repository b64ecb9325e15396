"""The symmetries of the push patch: every replayed transition is seen under one of the 8 symmetries
of the square patch (4 turns, each optionally mirrored); the patch, the next patch and the push are
turned together, the reward is the same (Φ does not depend on the orientation of the scene)."""

from __future__ import annotations

import dataclasses

import numpy as np

from skills.policy.actions import NUM_ACTIONS, NUM_DIRECTIONS
from skills.policy.dqn import TransitionBatch
from skills.policy.patch import PATCH_CELLS

#: Second entropy word of the symmetry generator's seed (independent of the agent's streams).
SYMMETRY_STREAM = 1


def _turn(images: np.ndarray, symmetry: int) -> np.ndarray:
    """``images`` (..., H, W) turned by ``symmetry // 2`` quarter turns counter-clockwise, then
    mirrored left-right if ``symmetry`` is odd."""
    turned = np.rot90(images, symmetry // 2, axes=(-2, -1))
    return np.flip(turned, axis=-1) if symmetry % 2 else turned


def _turned_direction(direction: np.ndarray | int, symmetry: int) -> np.ndarray | int:
    """The push direction after :func:`_turn`: a quarter turn counter-clockwise moves an image
    direction two steps (up -> left, skills/policy/actions.py), a mirror maps i to -i."""
    turned = (direction + 2 * (symmetry // 2)) % NUM_DIRECTIONS
    return (-turned) % NUM_DIRECTIONS if symmetry % 2 else turned


def symmetry_tables() -> np.ndarray:
    """int64 (8, 8192): entry [s, a] is the action that does what ``a`` does, in the patch turned by ``s``."""
    grid = np.arange(NUM_ACTIONS).reshape(NUM_DIRECTIONS, PATCH_CELLS, PATCH_CELLS)
    tables = np.empty((8, NUM_ACTIONS), np.int64)
    for symmetry in range(8):
        moved = np.empty_like(grid)
        for direction in range(NUM_DIRECTIONS):
            moved[_turned_direction(direction, symmetry)] = _turn(grid[direction], symmetry)
        tables[symmetry, moved.ravel()] = np.arange(NUM_ACTIONS)
    return tables


class Symmetries:
    """Turns each transition of a batch by a random symmetry of the patch (its own generator)."""

    def __init__(self, seed: np.random.SeedSequence) -> None:
        self.rng = np.random.default_rng(seed)
        self.tables = symmetry_tables()

    def apply(self, batch: TransitionBatch) -> TransitionBatch:
        chosen = self.rng.integers(8, size=len(batch.actions))
        observations, next_observations = batch.observations.copy(), batch.next_observations.copy()
        actions = batch.actions.copy()
        allowed = None if batch.next_allowed is None else batch.next_allowed.copy()
        for symmetry in np.unique(chosen):
            rows = chosen == symmetry
            observations[rows] = _turn(batch.observations[rows], symmetry)
            next_observations[rows] = _turn(batch.next_observations[rows], symmetry)
            actions[rows] = self.tables[symmetry, batch.actions[rows]]
            if allowed is not None:  # action a of the patch is action tables[s, a] of the turned one
                turned = np.empty_like(allowed[rows])
                turned[:, self.tables[symmetry]] = batch.next_allowed[rows]
                allowed[rows] = turned
        return dataclasses.replace(batch, observations=observations, actions=actions,
                                   next_observations=next_observations, next_allowed=allowed)
