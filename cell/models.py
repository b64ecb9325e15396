"""The learned and analytic models a scenario names: affordance models and push policies.

Weight files are committed under the packages that use them (:data:`CONVNET_WEIGHTS`,
:data:`DQN_WEIGHTS`); :func:`make_affordance` and :func:`make_policy` take another file instead.
Files are read with ``torch.load(..., weights_only=True)`` after a check that they are weights
(:mod:`skills.weights`); a missing, corrupt or placeholder file (a Git LFS pointer, say) is a
:class:`UserError` naming the file, what it is and how to get the real one.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from behaviours.services import AffordanceModel
from cell.errors import UserError
from cell.registry import AFFORDANCES, POLICIES
from robots.interface import RGBDFrame
from skills.perception.analytic import analytic_affordance
from skills.policy.policies import DQNPushPolicy, PushPolicy, RandomPushPolicy
from skills.weights import AFFORDANCE_CONVNET_WEIGHTS, PUSH_DQN_WEIGHTS, WeightsError

#: Committed weights of the Affordance ConvNet and of the push DQN.
CONVNET_WEIGHTS = AFFORDANCE_CONVNET_WEIGHTS
DQN_WEIGHTS = PUSH_DQN_WEIGHTS

#: The affordance models' names (:data:`cell.registry.AFFORDANCES`).
AFFORDANCE_MODELS = AFFORDANCES


@functools.lru_cache(maxsize=4)
def _convnet(path: str):
    from skills.perception.convnet import load_weights

    try:
        return load_weights(path)
    except WeightsError as exc:
        raise UserError(f"affordance model 'convnet': {exc} (train one with `pickcell train-affordance`)") from None


@functools.lru_cache(maxsize=4)
def _dqn(path: str):
    from skills.policy.qnet import load_weights

    try:
        return load_weights(path)
    except WeightsError as exc:
        raise UserError(f"push policy 'dqn': {exc} (train one with `pickcell train-push`)") from None


def make_affordance(name: str, weights: Path | None = None) -> AffordanceModel:
    """The affordance model called ``name`` ("analytic" or "convnet"); ``weights`` is the ConvNet's
    weight file (default :data:`CONVNET_WEIGHTS`; its sidecar ``.json`` lies beside it).

    Raises:
        UserError: an unknown name, or weights that are missing or unreadable (the message says why).
    """
    if name == "analytic":
        return analytic_affordance
    if name == "convnet":
        model = _convnet(str(weights or CONVNET_WEIGHTS))

        def convnet_affordance(frame: RGBDFrame) -> np.ndarray:
            return model.predict(frame)

        return convnet_affordance
    raise UserError(f"unknown affordance model {name!r} (one of {', '.join(AFFORDANCE_MODELS)})")


def make_policy(name: str, weights: Path | None = None,
                workspace: tuple[np.ndarray, np.ndarray] | None = None) -> PushPolicy | None:
    """The push policy called ``name``: "dqn", "random" or "none" (static affordance: None);
    ``weights`` is the DQN's weight file (default :data:`DQN_WEIGHTS`, sidecar beside it);
    ``workspace`` the cell's ((x_min, y_min), (x_max, y_max), m): the DQN makes no push that would
    carry an object past its edge.

    Raises:
        UserError: an unknown name, or weights that are missing or unreadable (the message says why).
    """
    if name == "none":
        return None
    if name == "random":
        return RandomPushPolicy()
    if name == "dqn":
        return DQNPushPolicy(_dqn(str(weights or DQN_WEIGHTS)), workspace=workspace)
    raise UserError(f"unknown push policy {name!r} (one of {', '.join(POLICIES)})")
