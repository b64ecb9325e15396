"""Who plays the episodes the push learner learns from: one environment in the learner's process,
N local worker processes, or N Ray actors.

The learner (:class:`cell.training.push_trainer.PushTrainer`) goes in *rounds*: it plans a round's
episodes (:class:`~cell.training.episodes.EpisodeTask` s), the collectors play them, and it learns
from their pushes in episode order.  Every collector has the same small surface
(:class:`Collectors`): ``play`` the tasks (the episodes in the order of the tasks), ``validate`` the
validation tasks with the learner's weights of the moment, ``set_weights`` (the weights the round is
played with), ``state``/``restore`` (what the checkpoint keeps) and ``close``.

- :class:`InlineCollector` (``--envs 1``, the default): one environment in the learner's process;
  a round is one episode, played *live*: each push is chosen by the learner itself (its own
  exploration and latest weights) and learned from before the next is chosen.  Its environment's
  generator goes on from episode to episode and is in the checkpoint.
- :class:`ProcessCollectors` (``--envs N``): N spawned processes, each with an environment and a copy
  of the learner's network, fed through pipes; a round is N * M episodes (``--round-episodes M``),
  each handed to the next free process.
- :class:`RayCollectors` (``--ray [ADDRESS] --actors N``): the same on Ray actors
  (:class:`cell.distributed.ActorPool`).

What a remote collector draws comes from seeds, never from a running generator: episode k resets its
environment with a seed from ``(seed, ENV_STREAM, k)`` and explores with a generator seeded from
``(seed, EXPLORE_STREAM, k)``, at the ε of the learner at the start of the round.  So the run does
not depend on which process plays which episode or on their timing, and ``--resume`` is exact.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import signal
import traceback
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch

from cell.distributed import ActorPool
from cell.envs.push_env import PushToPickEnv
from cell.hand_out import hand_out
from cell.training.episodes import EpisodeTask, LiveEpisode, PlayedEpisode, play_episode
from skills.policy.dqn import DQNAgent
from skills.policy.qnet import PushQNetwork
from skills.weights import load_torch

#: Entropy words (after the run's seed) of the seeds of episode k's scene and exploration.
ENV_STREAM, EXPLORE_STREAM = 2, 3
COLLECTOR_FORMAT = "pickcell.train-push.collectors/1"
#: The collection options of a checkpoint written before they existed.
OPTIONS_BEFORE = {"round_episodes": 1, "pipeline": False}

NetworkWeights = dict[str, np.ndarray]
EnvFactory = Callable[[], PushToPickEnv]


def seed_of(seed: int, stream: int, episode: int) -> int:
    """A 31-bit seed for episode ``episode`` of stream ``stream`` of the run seeded with ``seed``."""
    return int(np.random.SeedSequence((seed, stream, episode)).generate_state(1)[0] >> 1)


def weights_of(network: torch.nn.Module) -> NetworkWeights:
    """The network's parameters as plain arrays (what travels to the collectors)."""
    return {name: tensor.detach().cpu().numpy().copy() for name, tensor in network.state_dict().items()}


def network_from(weights: NetworkWeights, base_channels: int) -> PushQNetwork:
    """A CPU Q-network holding ``weights``."""
    network = PushQNetwork(base_channels=base_channels)
    network.load_state_dict({name: torch.from_numpy(array) for name, array in weights.items()})
    return network.eval()


@dataclass(frozen=True)
class CollectorSettings:
    """How experience is collected by remote collectors (saved in the checkpoint, except what names a
    place or a factory).

    Attributes:
        size: collectors (``--envs N`` or ``--actors N``).
        ray: collect with Ray actors instead of local processes.
        ray_address: the cluster to join (None or "": start a local Ray).
        weights_every: gradient steps between weight broadcasts to the collectors (checked before each round).
        prioritised: the learner replays by priority (:mod:`cell.training.prioritised`) instead of uniformly.
        round_episodes: episodes per collector in a round (``--round-episodes M``).
        pipeline: the collectors play the next round while the learner learns (``--pipeline``).
        env_factory: makes a collector's environment, where the validations play too (None: the run's
            scenes).
    """

    size: int
    ray: bool = False
    ray_address: str | None = None
    weights_every: int = 1
    prioritised: bool = False
    round_episodes: int = 1
    pipeline: bool = False
    env_factory: EnvFactory | None = None

    def state(self) -> dict:
        return {"format": COLLECTOR_FORMAT, "size": self.size, "ray": self.ray, "weights_every": self.weights_every,
                "prioritised": self.prioritised, "round_episodes": self.round_episodes, "pipeline": self.pipeline}

    @classmethod
    def from_state(cls, state: dict, ray_address: str | None = None) -> CollectorSettings:
        """The settings a checkpoint's collectors entry saved (options older checkpoints lack at their
        old values), joining the cluster at ``ray_address`` where they were Ray actors."""
        saved = {**OPTIONS_BEFORE, **state}
        return cls(size=saved["size"], ray=saved["ray"], ray_address=ray_address if saved["ray"] else None,
                   weights_every=saved["weights_every"], prioritised=saved["prioritised"],
                   round_episodes=saved["round_episodes"], pipeline=saved["pipeline"])

    def describe(self) -> str:
        """The command-line options that collect so."""
        how = f"with --ray --actors {self.size}" if self.ray else f"with --envs {self.size}"
        how += f" --round-episodes {self.round_episodes}" if self.round_episodes != 1 else ""
        how += " --pipeline" if self.pipeline else ""
        return how + (" --prioritised" if self.prioritised else "")


class Collectors(Protocol):
    """N collectors (see the module docstring)."""

    size: int
    #: Episodes each collector plays in a round.
    round_episodes: int

    def set_weights(self, weights: NetworkWeights) -> None: ...

    def play(self, tasks: Sequence[EpisodeTask]) -> Iterable[PlayedEpisode | LiveEpisode]: ...

    def validate(self, tasks: Sequence[EpisodeTask], weights: NetworkWeights) -> list[PlayedEpisode]: ...

    def state(self) -> dict: ...

    def restore(self, state: dict) -> None: ...

    def close(self) -> None: ...


# -- one environment in the learner's process -------------------------------------------------------------
class InlineCollector:
    """One environment in the learner's process, played live by the learner ``agent`` (module docstring).

    Args:
        agent: the learner: it chooses every push (``agent.act``), its online network plays the validations.
        env: the environment of the run's episodes.
        validation_env: where the validations play (made by ``env_factory`` when first needed), so
            that they leave the run's environment as it was.
        env_factory: makes the validation environment when none is given.
    """

    size = 1
    round_episodes = 1

    def __init__(self, agent: DQNAgent, env: PushToPickEnv, validation_env: PushToPickEnv | None,
                 env_factory: EnvFactory) -> None:
        self.agent, self.env = agent, env
        self._validation_env, self._factory = validation_env, env_factory

    def set_weights(self, weights: NetworkWeights) -> None:
        """Nothing to send: the learner plays its own episodes."""

    def play(self, tasks: Sequence[EpisodeTask]) -> list[LiveEpisode]:
        agent = self.agent
        return [LiveEpisode(self.env, lambda observation, mask: agent.act(observation, allowed=mask), task)
                for task in tasks]

    def validate(self, tasks: Sequence[EpisodeTask], weights: NetworkWeights) -> list[PlayedEpisode]:
        """The validation episodes one after the other, with the learner's own network."""
        if self._validation_env is None:
            self._validation_env = self._factory()
        return [play_episode(self._validation_env, self.agent.online, task) for task in tasks]

    def state(self) -> dict:
        return {"env_rng": self.env.np_random.bit_generator.state}

    def restore(self, state: dict) -> None:
        scene_rng = np.random.default_rng()
        scene_rng.bit_generator.state = state["env_rng"]
        self.env.np_random = scene_rng

    def close(self) -> None:
        self.env.close()
        if self._validation_env is not None:
            self._validation_env.close()


# -- the remote collectors' common part -----------------------------------------------------------------------
class _Remote:
    """What the process and Ray collectors share: the weights they hold, and the validations played
    with the learner's weights of the moment (the collectors get their round's weights back after)."""

    def __init__(self, settings: CollectorSettings) -> None:
        self.size, self.round_episodes = settings.size, settings.round_episodes
        self.sent: NetworkWeights | None = None

    def set_weights(self, weights: NetworkWeights) -> None:
        self.sent = weights
        self._send(weights)

    def validate(self, tasks: Sequence[EpisodeTask], weights: NetworkWeights) -> list[PlayedEpisode]:
        self._send(weights)
        try:
            return self.play(tasks)
        finally:
            if self.sent is not None:
                self._send(self.sent)

    def state(self) -> dict:
        return {}

    def restore(self, state: dict) -> None:
        pass

    def _send(self, weights: NetworkWeights) -> None:
        raise NotImplementedError

    def play(self, tasks: Sequence[EpisodeTask]) -> list[PlayedEpisode]:
        raise NotImplementedError


# -- local worker processes --------------------------------------------------------------------------------
def _worker(connection, env_factory: EnvFactory, base_channels: int) -> None:
    """A collector process: answers ("weights", w), ("play", task) and ("close", None) messages."""
    torch.set_num_threads(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the learner's: it finishes the round and saves
    env, network = None, None
    try:
        while True:
            kind, payload = connection.recv()
            if kind == "close":
                break
            try:
                if kind == "weights":
                    network = network_from(payload, base_channels)
                    connection.send(("ok", None))
                else:
                    env = env if env is not None else env_factory()
                    connection.send(("ok", play_episode(env, network, payload)))
            except Exception:  # noqa: BLE001 - the learner raises it with the worker's traceback
                connection.send(("error", traceback.format_exc()))
    except EOFError:
        pass  # the learner went away
    finally:
        if env is not None:
            env.close()


class ProcessCollectors(_Remote):
    """``settings.size`` collector processes (spawned: one simulator and blackboard each) fed through pipes.

    Args:
        settings: how many, and how they collect.
        env_factory: makes a collector's environment (picklable: a class or a ``functools.partial``).
        base_channels: width of the Q-network the weights belong to.
    """

    def __init__(self, settings: CollectorSettings, env_factory: EnvFactory, base_channels: int) -> None:
        super().__init__(settings)
        context = multiprocessing.get_context("spawn")
        self._connections, self._processes = [], []
        for _ in range(self.size):
            here, there = context.Pipe()
            process = context.Process(target=_worker, args=(there, env_factory, base_channels), daemon=True)
            process.start()
            there.close()
            self._connections.append(here)
            self._processes.append(process)

    def _send(self, weights: NetworkWeights) -> None:
        for connection in self._connections:
            connection.send(("weights", weights))
        for connection in self._connections:
            self._answer(connection)

    def play(self, tasks: Sequence[EpisodeTask]) -> list[PlayedEpisode]:
        """Every task, each sent to the next free process; the episodes in the order of the tasks."""
        connections = self._connections

        def start(worker: int, task: EpisodeTask) -> int:
            connections[worker].send(("play", task))
            return worker

        def finish_one(busy: list[int]) -> tuple[int, PlayedEpisode]:
            connection = multiprocessing.connection.wait([connections[i] for i in busy])[0]
            return connections.index(connection), self._answer(connection)

        return hand_out(tasks, range(self.size), start, finish_one)

    @staticmethod
    def _answer(connection) -> Any:
        """The payload of the next answer on ``connection``; RuntimeError when the collector failed."""
        try:
            status, payload = connection.recv()
        except EOFError:
            raise RuntimeError("a collector process died (see its error above)") from None
        if status == "error":
            raise RuntimeError(f"a collector failed:\n{payload}")
        return payload

    def close(self) -> None:
        for connection in self._connections:
            try:
                connection.send(("close", None))
            except (BrokenPipeError, OSError):
                pass
        for process in self._processes:
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
        self._connections, self._processes = [], []


# -- Ray actors ---------------------------------------------------------------------------------------------------
class _Collector:
    """A Ray actor's state: one environment and the Q-network of the last broadcast."""

    def __init__(self, env_factory: EnvFactory, base_channels: int) -> None:
        torch.set_num_threads(1)
        self.env_factory, self.base_channels = env_factory, base_channels
        self.env, self.network = None, None

    def set_weights(self, weights: NetworkWeights) -> None:
        self.network = network_from(weights, self.base_channels)

    def play(self, task: EpisodeTask) -> PlayedEpisode:
        if self.env is None:
            self.env = self.env_factory()
        return play_episode(self.env, self.network, task)

    def close(self) -> None:
        if self.env is not None:
            self.env.close()
            self.env = None


class RayCollectors(_Remote):
    """``settings.size`` Ray actors (one CPU each) that each own a cell, on the cluster at
    ``settings.ray_address``."""

    def __init__(self, settings: CollectorSettings, env_factory: EnvFactory, base_channels: int) -> None:
        super().__init__(settings)
        self._pool = ActorPool(_Collector, self.size, (env_factory, base_channels), settings.ray_address)

    def _send(self, weights: NetworkWeights) -> None:
        self._pool.call_all("set_weights", self._pool.put(weights))  # one copy in the object store

    def play(self, tasks: Sequence[EpisodeTask]) -> list[PlayedEpisode]:
        """Every task, each sent to the next free actor; the episodes in the order of the tasks."""
        return self._pool.map("play", tasks)

    def close(self) -> None:
        self._pool.close()


def remote_collectors(settings: CollectorSettings, env_factory: EnvFactory, base_channels: int) -> _Remote:
    """The processes or Ray actors ``settings`` asks for."""
    kind = RayCollectors if settings.ray else ProcessCollectors
    return kind(settings, env_factory, base_channels)


def checkpoint_collectors(path: Path) -> dict | None:
    """The collectors' entry of the checkpoint at ``path`` (None: a one-environment run)."""
    state = load_torch(path, "push training checkpoint")
    return state.get("collectors") if isinstance(state, dict) else None
