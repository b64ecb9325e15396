"""Whole episodes of the push environment played with a Q-network: what a collector plays for the
learner (ε-greedy, from seeds) and what a validation plays (greedy).

An :class:`EpisodeTask` says everything an episode depends on (the reset seed, the exploration
seed and ε), so the same task gives the same :class:`PlayedEpisode` in any process, Ray actor or
order; :func:`play_episode` plays one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from cell.envs.push_env import PushToPickEnv
from skills.policy.actions import epsilon_greedy
from skills.policy.dqn import Transition
from skills.policy.qnet import PushQNetwork

#: ``max_transitions`` of a task the environment's operation budget alone ends.
UNLIMITED = 2**31 - 1


@dataclass(frozen=True)
class EpisodeTask:
    """Episode ``episode`` of the run: reset with ``env_seed``, explore with ``explore_seed`` at
    ``epsilon``, stop after ``max_transitions`` stored pushes (what is left of the run's steps)."""

    episode: int
    env_seed: int
    explore_seed: int
    epsilon: float
    max_transitions: int


def validation_task(index: int, env_seed: int) -> EpisodeTask:
    """Validation episode ``index`` on the scene of ``env_seed``: greedy (ε = 0: the argmax of Q
    among the allowed pushes), to the end of the test.  Its ``episode`` is negative: no run's."""
    return EpisodeTask(-1 - index, env_seed, 0, 0.0, UNLIMITED)


@dataclass(frozen=True)
class PlayedPush:
    """One push of an episode: the transition and the environment's info after it (trimmed)."""

    transition: Transition
    phi: float
    phi_after: float | None
    success: bool
    done: bool


@dataclass(frozen=True)
class PlayedEpisode:
    """What a collector sends back: the task, its pushes in order, the collector's seconds, and the
    objects removed and operations spent when it stopped."""

    task: EpisodeTask
    pushes: list[PlayedPush]
    seconds: float
    removed: int
    operations: int

    @property
    def success(self) -> bool:
        """The test was won: its last push ended it with the removals done."""
        return bool(self.pushes) and self.pushes[-1].done and self.pushes[-1].success


def play_episode(env: PushToPickEnv, network: PushQNetwork | None, task: EpisodeTask) -> PlayedEpisode:
    """Play ``task`` in ``env`` with ε-greedy pushes on ``network`` (None: every push random, whatever ε)."""
    started = time.perf_counter()
    rng = np.random.default_rng(task.explore_seed)
    observation, info = env.reset(seed=task.env_seed)
    pushes: list[PlayedPush] = []
    stored, done = 0, False
    while not done and stored < task.max_transitions:
        mask = info["action_mask"]
        if network is None:
            q_values, epsilon = np.zeros(mask.shape, np.float32), 1.0
        else:
            q_values, epsilon = network.q_values(observation), task.epsilon
        action = epsilon_greedy(q_values, epsilon, rng, mask)
        next_observation, reward, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        stored += info["phi_after"] is not None
        pushes.append(PlayedPush(Transition(observation, action, float(reward), next_observation, bool(terminated),
                                            info["action_mask"]),
                                 float(info["phi"]), info["phi_after"], bool(info["success"]), done))
        observation = next_observation
    return PlayedEpisode(task, pushes, time.perf_counter() - started, int(info["removed"]), int(info["operations"]))
