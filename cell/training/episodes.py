"""Whole episodes of the push environment: what a collector plays for the learner (ε-greedy, from
seeds), what a validation plays (greedy), and what the one-environment run plays with the learner
itself.

An :class:`EpisodeTask` says everything an episode depends on (the reset seed, the exploration
seed and ε), so the same task gives the same :class:`PlayedEpisode` in any process, Ray actor or
order; :func:`play_episode` plays one.  A task without seeds is the one-environment run's: the
environment's own generator goes on from the last episode, and the learner chooses each push with
its own exploration and its latest weights (:class:`LiveEpisode`, whose pushes are made one by one
as the learner asks for them, so it learns after each before the next is chosen).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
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
    """Episode ``episode`` of the run: reset with ``env_seed`` (None: the environment's generator goes
    on), explore with ``explore_seed`` at ``epsilon`` (None: the learner's own exploration, see
    :class:`LiveEpisode`), stop after ``max_transitions`` stored pushes (what is left of the run's steps)."""

    episode: int
    env_seed: int | None
    explore_seed: int | None
    epsilon: float
    max_transitions: int

    @property
    def validation(self) -> bool:
        """A validation episode (negative ``episode``): its scene is drawn from the validation set."""
        return self.episode < 0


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


Choose = Callable[[np.ndarray, np.ndarray], int]  # (observation, allowed pushes) -> push


def _pushes(env: PushToPickEnv, choose: Choose, task: EpisodeTask, end: dict) -> Iterator[PlayedPush]:
    """The pushes of ``task`` in ``env``, each chosen by ``choose`` when it is asked for; ``end``
    receives the removals and operations when the episode stops."""
    observation, info = env.reset(seed=task.env_seed, options={"validation": True} if task.validation else None)
    stored, done = 0, False
    while not done and stored < task.max_transitions:
        action = choose(observation, info["action_mask"])
        next_observation, reward, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        stored += info["phi_after"] is not None
        end.update(removed=int(info["removed"]), operations=int(info["operations"]))
        yield PlayedPush(Transition(observation, action, float(reward), next_observation, bool(terminated),
                                    info["action_mask"]), float(info["phi"]), info["phi_after"], bool(info["success"]),
                         done)
        observation = next_observation
    end.update(removed=int(info["removed"]), operations=int(info["operations"]))


def play_episode(env: PushToPickEnv, network: PushQNetwork | None, task: EpisodeTask) -> PlayedEpisode:
    """Play ``task`` in ``env`` with ε-greedy pushes on ``network`` (None: every push random, whatever ε)."""
    started = time.perf_counter()
    rng = np.random.default_rng(task.explore_seed)

    def choose(observation: np.ndarray, mask: np.ndarray) -> int:
        if network is None:
            return epsilon_greedy(np.zeros(mask.shape, np.float32), 1.0, rng, mask)
        return epsilon_greedy(network.q_values(observation), task.epsilon, rng, mask)

    end: dict = {}
    pushes = list(_pushes(env, choose, task, end))
    return PlayedEpisode(task, pushes, time.perf_counter() - started, end["removed"], end["operations"])


class LiveEpisode:
    """An episode of the one-environment run: each push is chosen by the learner
    (``act(observation, allowed)``: its own exploration, its latest weights) when :attr:`pushes` is
    asked for the next one, so it learns from a push before the next is chosen.  ``removed`` and
    ``operations`` are known once the pushes are exhausted."""

    def __init__(self, env: PushToPickEnv, act: Choose, task: EpisodeTask) -> None:
        self.task = task
        self._end: dict = {}
        self.pushes: Iterator[PlayedPush] = _pushes(env, act, task, self._end)

    @property
    def removed(self) -> int:
        return self._end["removed"]

    @property
    def operations(self) -> int:
        return self._end["operations"]
