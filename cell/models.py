"""The learned and analytic models a scenario names: affordance models and push policies.

Weight files are committed under the packages that use them and loaded with
``torch.load(..., weights_only=True)``; a missing or corrupt file is a :class:`UserError` naming
the file and the reason.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from behaviours.services import AffordanceModel
from cell.errors import UserError
from robots.interface import RGBDFrame
from skills.perception.analytic import analytic_affordance
from skills.policy.policies import DQNPushPolicy, PushPolicy, RandomPushPolicy

#: Committed weights of the Affordance ConvNet and of the push DQN.
CONVNET_WEIGHTS = Path(__file__).resolve().parents[1] / "skills" / "perception" / "weights" / "affordance_convnet.pt"
DQN_WEIGHTS = Path(__file__).resolve().parents[1] / "skills" / "policy" / "weights" / "push_dqn.pt"

AFFORDANCE_MODELS = ("analytic", "convnet")
POLICIES = ("dqn", "random", "none")


@functools.lru_cache(maxsize=4)
def _convnet(path: str):
    from skills.perception.convnet import WeightsError, load_weights

    try:
        return load_weights(path)
    except WeightsError as exc:
        raise UserError(f"affordance model 'convnet': {exc} (train one with `pickcell train-affordance`)") from None


@functools.lru_cache(maxsize=4)
def _dqn(path: str):
    from skills.policy.files import PolicyFileError
    from skills.policy.qnet import load_weights

    try:
        return load_weights(path)
    except PolicyFileError as exc:
        raise UserError(f"push policy 'dqn': {exc} (train one with `pickcell train-push`)") from None


def make_affordance(name: str, weights: Path | None = None) -> AffordanceModel:
    """The affordance model called ``name`` ("analytic" or "convnet")."""
    if name == "analytic":
        return analytic_affordance
    if name == "convnet":
        model = _convnet(str(weights or CONVNET_WEIGHTS))

        def convnet_affordance(frame: RGBDFrame) -> np.ndarray:
            return model.predict(frame)

        return convnet_affordance
    raise UserError(f"unknown affordance model {name!r} (one of {', '.join(AFFORDANCE_MODELS)})")


def make_policy(name: str, weights: Path | None = None) -> PushPolicy | None:
    """The push policy called ``name``: "dqn", "random" or "none" (static affordance: None)."""
    if name == "none":
        return None
    if name == "random":
        return RandomPushPolicy()
    if name == "dqn":
        return DQNPushPolicy(_dqn(str(weights or DQN_WEIGHTS)))
    raise UserError(f"unknown push policy {name!r} (one of {', '.join(POLICIES)})")
