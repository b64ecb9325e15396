"""Push policies: given a frame, its affordance map and p_M, choose the push to make.

Every policy looks at the same local patch around p_M (:func:`~.patch.extract_patch`) and chooses
in the same 8 x 32 x 32 action space.  The random policy (the paper's baseline) never starts a push
from a cell whose centre lies outside the image; the DQN chooses among the pushes it was trained on,
those that also can touch something (:func:`~.actions.pushes_worth_making`); the external policy
makes whatever push its host asks for.
All randomness comes from the ``rng`` passed to :meth:`PushPolicy.choose`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from robots.interface import RGBDFrame
from skills.workspace import table_point

from .actions import (
    NUM_ACTIONS,
    NUM_DIRECTIONS,
    PushAction,
    action_mask,
    decode_action,
    epsilon_greedy,
    pushes_worth_making,
    sample_action,
)
from .patch import Patch, extract_patch
from .qnet import PushQNetwork

__all__ = ["DQNPushPolicy", "ExternalPushPolicy", "PushPolicy", "PushRequest", "RandomPushPolicy"]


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
    ) -> PushAction | None:
        """The push for ``frame`` (affordance HxW in [0, 1], p_M as image pixel (row, col)); None
        while the decision is not made yet (the tree waits and asks again at its next tick)."""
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
    """The push of highest Q-value, or with probability ``epsilon`` a random one, among the pushes
    worth making (:func:`~.actions.pushes_worth_making`: the set the trainer chooses from).

    A greedy Q-network sees nearly the same patch after a push that changed nothing and would make
    the same push again until the budget runs out; on a real depth camera the patch is never
    exactly the same twice (noise, p_M moving by a pixel), so the memory is kept on the table, not in
    the image: a push in the same direction starting within ``TRIED_RADIUS`` cells (~1.5 cm) of one
    of the last ``TRIED_MEMORY`` pushes is ruled out and the next best is taken (unless nothing
    else is left).

    Given the cell's ``workspace`` ((x_min, y_min), (x_max, y_max), m), the pushes that would carry
    an object past its edge are not worth making (:func:`~.actions.push_keeps_inside_mask`).

    Inference runs under ``torch.inference_mode`` in the caller's thread settings; call
    ``torch.set_num_threads(1)`` in the process for a single-core cell (~4 ms per choice).
    """

    name = "dqn"
    #: Cells (4.8 mm each) around a recent push's start, in its direction, that are ruled out.
    TRIED_RADIUS = 3
    #: How many recent pushes are remembered (one per direction).
    TRIED_MEMORY = NUM_DIRECTIONS

    def __init__(self, model: PushQNetwork, epsilon: float = 0.0,
                 workspace: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {epsilon}")
        self.model = model.eval()
        self.epsilon = epsilon
        self.workspace = workspace
        self._tried: deque[tuple[np.ndarray, int]] = deque(maxlen=self.TRIED_MEMORY)  # (world x, y, z; direction)

    def choose(
        self,
        frame: RGBDFrame,
        affordance: np.ndarray,
        p_max_rc: tuple[int, int],
        rng: np.random.Generator,
    ) -> PushAction:
        patch = extract_patch(frame, affordance, p_max_rc)
        allowed = pushes_worth_making(patch, frame.world_T_camera, self.workspace)
        fresh = allowed & ~self._recently_tried(frame, patch)
        if fresh.any():
            allowed = fresh
        index = epsilon_greedy(self.model.q_values(patch.observation), self.epsilon, rng, allowed)
        action = decode_action(index, patch)
        self._tried.append((table_point(frame, action.image_rc), action.direction))
        return action

    def _recently_tried(self, frame: RGBDFrame, patch: Patch) -> np.ndarray:
        """bool (8192,): the pushes of ``patch`` near one of the remembered ones (same direction)."""
        cells, r = patch.cells, self.TRIED_RADIUS
        ruled_out = np.zeros((NUM_DIRECTIONS, cells, cells), bool)
        (r0, c0), scale = patch.origin_rc, patch.scale
        for start, direction in self._tried:
            row, col = frame.project(start)
            cell_row, cell_col = int(np.floor((row - r0) / scale)), int(np.floor((col - c0) / scale))
            if -r <= cell_row < cells + r and -r <= cell_col < cells + r:
                rows = slice(max(0, cell_row - r), cell_row + r + 1)
                cols = slice(max(0, cell_col - r), cell_col + r + 1)
                ruled_out[direction, rows, cols] = True
        return ruled_out.ravel()


@dataclass(frozen=True, eq=False)
class PushRequest:
    """One push decision the cell asked an :class:`ExternalPushPolicy` for.

    Attributes:
        frame: the capture the decision is about.
        affordance: its affordance map, float HxW in [0, 1].
        p_max_rc: image pixel (row, col) the patch is centred on: p_M, or the centre of what occupies
            the workspace when the map is zero everywhere.
        patch: the local patch; ``patch.observation`` (5 x 32 x 32 float32) is the Q-network's input.
    """

    frame: RGBDFrame
    affordance: np.ndarray
    p_max_rc: tuple[int, int]
    patch: Patch

    @property
    def observation(self) -> np.ndarray:
        """float32 (5, 32, 32): the patch the action index refers to."""
        return self.patch.observation

    @property
    def action_mask(self) -> np.ndarray:
        """bool (8192,): the actions starting inside the image (the others are refused or clipped)."""
        return action_mask(self.patch)


class ExternalPushPolicy:
    """Pushes decided outside the tree, by a host: a training environment, an operator, a remote planner.

    The tree calls :meth:`choose` when it needs a push; the policy records the :class:`PushRequest`
    (frame, map, patch) and returns the action the host gave with :meth:`set_action`, decoded
    against that request's patch, or None while the host has given none (``ChoosePush`` then stays
    RUNNING and asks again on the next tick, so the cell waits without blocking).  An action is
    used once.  A host loop::

        while not cell.done:
            cell.tick()
            if policy.waiting:
                policy.set_action(choose_index(policy.request.observation))
    """

    name = "external"

    def __init__(self) -> None:
        self.request: PushRequest | None = None
        self._action: int | None = None
        self._waiting = False

    @property
    def waiting(self) -> bool:
        """True while the latest request is unanswered (the tree is waiting for :meth:`set_action`)."""
        return self._waiting

    def set_action(self, index: int) -> None:
        """Make the flat action ``index`` (0 <= index < 8192) the answer to the next :meth:`choose`."""
        if not 0 <= int(index) < NUM_ACTIONS:
            raise ValueError(f"action index {index} is not in 0..{NUM_ACTIONS - 1}")
        self._action = int(index)

    def choose(
        self,
        frame: RGBDFrame,
        affordance: np.ndarray,
        p_max_rc: tuple[int, int],
        rng: np.random.Generator,
    ) -> PushAction | None:
        request = self.request
        if request is None or request.frame is not frame or request.p_max_rc != tuple(p_max_rc):
            request = PushRequest(frame, affordance, tuple(p_max_rc), extract_patch(frame, affordance, p_max_rc))
            self.request = request
        if self._action is None:
            self._waiting = True
            return None
        index, self._action, self._waiting = self._action, None, False
        return decode_action(index, request.patch)
