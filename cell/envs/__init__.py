"""Gymnasium environments of the cell.

Importing this package registers ``pickcell/PushToPick-v0`` (:class:`~cell.envs.push_env.PushToPickEnv`,
the paper's simulation experiment, one step per push)::

    import gymnasium as gym
    import cell.envs  # noqa: F401  (registers the environment)

    env = gym.make("pickcell/PushToPick-v0", scenes="procedural")
    observation, info = env.reset(seed=0)

or, without the import (Gymnasium imports the module named before the colon)::

    env = gym.make("cell.envs:pickcell/PushToPick-v0", scenes="procedural")

Gymnasium 1.x loads no environments from entry points, so the plain id needs the import.
"""

import gymnasium

from cell.envs.push_env import PushToPickEnv
from cell.scenes.sources import ProceduralClutter, SceneJitter, SceneSource, ShippedScenes, make_scene_source

PUSH_TO_PICK_ID = "pickcell/PushToPick-v0"

gymnasium.register(id=PUSH_TO_PICK_ID, entry_point="cell.envs.push_env:PushToPickEnv")

__all__ = ["PUSH_TO_PICK_ID", "ProceduralClutter", "PushToPickEnv", "SceneJitter", "SceneSource", "ShippedScenes",
           "make_scene_source"]
