"""What a push training run does (``pickcell train-push``): its scenes, size and schedule, and the
learner's hyper-parameters sized from them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from skills.policy.dqn import DQNConfig


@dataclass(frozen=True)
class PushTrainingConfig:
    """What a training run does (everything but the output folder).

    Attributes:
        steps: pushes to learn from (stored transitions).
        scenes: a procedural scene source name (:data:`cell.scenes.sources.PROCEDURAL_SOURCES`), or
            scenario paths of the user's own (never the shipped ``scenarios/``).
        seed: seeds the scenes, the cells, the networks, exploration and replay sampling (below 2**31:
            the validation scenes' seeds start there).
        updates_per_step: gradient steps after each push.
        symmetries: replay each transition under a random symmetry of the patch.
        checkpoint_every: pushes between checkpoints (taken at the next end of an episode).
        base_channels: width of the Q-network (8 fits two cores; see skills/policy/qnet.py).
        batch_size, learning_starts, target_sync_every: as in :class:`~skills.policy.dqn.DQNConfig`.
        validation_every: gradient updates between validations (0: no validation, no best.pt).
        validation_scenes: scenes of each validation.
        sensors: depth-camera presets drawn one per scene, for training and validation alike (None:
            the scenes' own, ``ideal``); see :class:`~cell.envs.push_env.PushToPickEnv`.
        resolution: (width, height) px the cells decide at, for training and validation alike (None:
            the scenes' own, 640 x 480); the fast path is 160 x 120 (``pickcell train-push --resolution``).
        init_weights: a push policy's weight file the networks start from (fine-tuning; None: a fresh
            initialisation from ``seed``); its architecture must be ``base_channels``'.
        epsilon_start: exploration at the first push (decays to 0.2 by half the run; a fine-tuning run
            starts lower, e.g. 0.5, since its policy already knows what to push).
    """

    steps: int = 5000
    scenes: str | tuple[str, ...] = "world"
    seed: int = 0
    updates_per_step: int = 1
    symmetries: bool = True
    checkpoint_every: int = 500
    base_channels: int = 8
    batch_size: int = 16
    learning_starts: int = 200
    target_sync_every: int = 250
    validation_every: int = 1000
    validation_scenes: int = 6
    sensors: tuple[str, ...] | None = None
    resolution: tuple[int, int] | None = None
    init_weights: str | None = None
    epsilon_start: float = 1.0

    def env_arguments(self) -> dict:
        """The keyword arguments of every :class:`~cell.envs.push_env.PushToPickEnv` of the run."""
        return {"scenes": scene_spec(self.scenes), "sensors": self.sensors, "resolution": self.resolution}

    def dqn(self) -> DQNConfig:
        """The learner's hyper-parameters: the paper's, with the decays sized to ``steps``.

        ε reaches 0.2 at half the run; the learning rate reaches 2.5e-4 at the last update; the
        replay keeps the whole run (40 kB a push: 200 MB for 5000).  5000 pushes take about an hour
        on two busy cores (~1.4 pushes per second with the learning).
        """
        return DQNConfig(
            learning_rate_decay_updates=self.steps * self.updates_per_step,
            epsilon_start=self.epsilon_start,
            epsilon_decay_steps=max(1, self.steps // 2),
            batch_size=self.batch_size,
            learning_starts=min(self.learning_starts, self.steps),
            replay_capacity=self.steps,
            target_sync_every=self.target_sync_every,
            base_channels=self.base_channels,
        )



def scene_spec(scenes: str | list[str] | tuple[str, ...]) -> str | list[str]:
    """The scenes as the checkpoint and the sidecars keep them (a name, or a list of paths)."""
    return scenes if isinstance(scenes, str) else list(scenes)


def config_state(config: PushTrainingConfig) -> dict:
    """``config`` as JSON-ready data (the checkpoint, the sidecars)."""
    state = dataclasses.asdict(config)
    state["scenes"] = scene_spec(config.scenes)
    state["sensors"] = None if config.sensors is None else list(config.sensors)
    state["resolution"] = None if config.resolution is None else list(config.resolution)
    return state


def config_from_state(saved: dict) -> PushTrainingConfig:
    """The config :func:`config_state` wrote."""
    return PushTrainingConfig(**{**saved, "scenes": saved["scenes"] if isinstance(saved["scenes"], str)
                                 else tuple(saved["scenes"]),
                                 "sensors": None if saved.get("sensors") is None else tuple(saved["sensors"]),
                                 "resolution": None if saved.get("resolution") is None
                                 else tuple(saved["resolution"])})
