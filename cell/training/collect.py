"""Experience from several cells at once for ``pickcell train-push --envs N`` (and ``--ray``).

One learner, N collectors.  Each collector owns a :class:`~cell.envs.push_env.PushToPickEnv` (a
whole simulated cell) in its own process and plays whole episodes with a copy of the learner's
Q-network; the learner (the command's process) keeps the replay, learns and writes the log and the
checkpoints.  A run goes in *rounds* of M episodes per collector (``--round-episodes M``, default
1): round r is the episodes ``k = r * N * M ... (r + 1) * N * M - 1``, handed out in that order,
each to the next collector that is free (so a long episode holds up one collector, not all of
them); then the learner takes their pushes in episode order, each exactly as the one-environment
trainer takes a push (store, ``updates_per_step`` gradient steps, one log row), until ``--steps``
transitions are stored.  Before a round the collectors get the learner's weights when
``weights_every`` gradient steps were taken since they last got them (the Ape-X actors' periodic
weight broadcast).

What a collector draws comes from seeds, never from a running generator: episode k resets its
environment with a seed from ``(seed, ENV_STREAM, k)`` and explores with a generator seeded from
``(seed, EXPLORE_STREAM, k)``, at the ε of the learner at the start of the round.  So the run does
not depend on which process plays which episode or on their timing, and ``--resume`` is exact: a
run stopped between rounds and resumed gives the same log, weights and metrics as the same run never
stopped, with the same N and M (the checkpoint keeps them, the collectors' weights and when they got
them; resuming with another N or M is refused).  Another N or M is another run: the learner sees
the episodes in rounds of N * M and the collectors act with weights up to a round old.  With
``--pipeline`` the collectors play round r + 1 while the learner learns from round r: round r + 1
is planned (its ε, the weights sent) from the learner as it is before it learns from round r, so
the collectors act with weights up to two rounds old and neither side waits for the other; the
checkpoint keeps the round in flight and a resume plays it again.  ``--envs 1``
is not this module: it is the one-environment trainer of :mod:`cell.training.push`, which acts
with the latest weights.

Collectors run in local worker processes (:class:`ProcessCollectors`, multiprocessing pipes) or as
Ray actors (:class:`cell.distributed.RayCollectors`); both play episodes with
:func:`cell.training.episodes.play_episode`.  They play the validations too: the validation scenes,
greedy, with the learner's weights of the moment, N at once.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import functools
import multiprocessing
import multiprocessing.connection
import signal
import traceback
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, TypeVar

import numpy as np
import torch

from cell.envs.push_env import PushToPickEnv
from cell.errors import UserError
from cell.training.episodes import EpisodeTask, PlayedEpisode, PlayedPush, play_episode
from cell.training.prioritised import PrioritisedReplay
from cell.training.push import PushTrainer, PushTrainingConfig
from skills.policy.files import load_torch_file
from skills.policy.qnet import PushQNetwork

__all__ = ["CollectorSettings", "EpisodeTask", "ParallelPushTrainer", "PlayedEpisode", "PlayedPush",
           "ProcessCollectors", "hand_out", "play_episode", "seed_of", "trainer_class"]

#: Entropy words (after the run's seed) of the seeds of episode k's scene and exploration.
ENV_STREAM, EXPLORE_STREAM = 2, 3
COLLECTOR_FORMAT = "pickcell.train-push.collectors/1"
#: The collection options of a checkpoint written before they existed.
OPTIONS_BEFORE = {"round_episodes": 1, "pipeline": False}

Weights = dict[str, np.ndarray]
W, H = TypeVar("W"), TypeVar("H")  # a collector and the handle of the task it plays (hand_out)


# -- what a collector does --------------------------------------------------------------------------------
def seed_of(seed: int, stream: int, episode: int) -> int:
    """A 31-bit seed for episode ``episode`` of stream ``stream`` of the run seeded with ``seed``."""
    return int(np.random.SeedSequence((seed, stream, episode)).generate_state(1)[0] >> 1)


def weights_of(network: torch.nn.Module) -> Weights:
    """The network's parameters as plain arrays (what travels to the collectors)."""
    return {name: tensor.detach().cpu().numpy().copy() for name, tensor in network.state_dict().items()}


def network_from(weights: Weights, base_channels: int) -> PushQNetwork:
    """A CPU Q-network holding ``weights``."""
    network = PushQNetwork(base_channels=base_channels)
    network.load_state_dict({name: torch.from_numpy(array) for name, array in weights.items()})
    return network.eval()


def hand_out(tasks: Sequence[EpisodeTask], workers: Iterable[W], start: Callable[[W, EpisodeTask], H],
             finish_one: Callable[[list[H]], tuple[H, PlayedEpisode]]) -> list[PlayedEpisode]:
    """Play ``tasks`` on ``workers``, each task on the next worker that is free; the episodes in the
    order of the tasks.  ``start(worker, task)`` begins a task and returns a handle for it;
    ``finish_one(handles)`` waits until one of the running handles is done and returns it with its episode."""
    played: list[PlayedEpisode | None] = [None] * len(tasks)
    free, running = list(workers), {}  # handle -> (worker, task index)

    def collect() -> None:
        handle, episode = finish_one(list(running))
        worker, index = running.pop(handle)
        played[index] = episode
        free.append(worker)

    for index, task in enumerate(tasks):
        if not free:
            collect()
        worker = free.pop(0)
        running[start(worker, task)] = (worker, index)
    while running:
        collect()
    return played


class Collectors(Protocol):
    """N collectors: ``play`` runs every task, each on the next collector that is free, and returns
    the episodes in the order of the tasks; ``set_weights`` gives all of them new weights."""

    size: int

    def set_weights(self, weights: Weights) -> None: ...

    def play(self, tasks: Sequence[EpisodeTask]) -> list[PlayedEpisode]: ...

    def close(self) -> None: ...


# -- local worker processes --------------------------------------------------------------------------------
def _worker(connection, env_factory: Callable[[], PushToPickEnv], base_channels: int) -> None:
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


class ProcessCollectors:
    """``size`` collector processes (spawned: one simulator and blackboard each) fed through pipes.

    Args:
        size: processes.
        env_factory: makes a collector's environment (picklable: a class or a ``functools.partial``).
        base_channels: width of the Q-network the weights belong to.
    """

    def __init__(self, size: int, env_factory: Callable[[], PushToPickEnv], base_channels: int) -> None:
        context = multiprocessing.get_context("spawn")
        self.size = size
        self._connections, self._processes = [], []
        for _ in range(size):
            here, there = context.Pipe()
            process = context.Process(target=_worker, args=(there, env_factory, base_channels), daemon=True)
            process.start()
            there.close()
            self._connections.append(here)
            self._processes.append(process)

    def _ask(self, messages: Sequence[tuple[str, object]]) -> list:
        for connection, message in zip(self._connections, messages, strict=False):
            connection.send(message)
        return [self._answer(connection) for connection, _ in zip(self._connections, messages, strict=False)]

    def set_weights(self, weights: Weights) -> None:
        self._ask([("weights", weights)] * self.size)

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
    def _answer(connection) -> object:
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


# -- the learner --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CollectorSettings:
    """How experience is collected (saved in the checkpoint, except what names a place or a factory).

    Attributes:
        size: collectors (``--envs N`` or ``--actors N``).
        ray: collect with Ray actors (:mod:`cell.distributed`) instead of local processes.
        ray_address: the cluster to join (None or "": start a local Ray).
        weights_every: gradient steps between weight broadcasts to the collectors (checked before each round).
        prioritised: the learner replays by priority (:mod:`cell.training.prioritised`) instead of uniformly.
        round_episodes: episodes per collector in a round (``--round-episodes M``).
        pipeline: the collectors play the next round while the learner learns (``--pipeline``).
        env_factory: makes a collector's environment, where the validations play too (None: the run's
            scenes, see :func:`default_env_factory`).
    """

    size: int
    ray: bool = False
    ray_address: str | None = None
    weights_every: int = 1
    prioritised: bool = False
    round_episodes: int = 1
    pipeline: bool = False
    env_factory: Callable[[], PushToPickEnv] | None = None

    def state(self) -> dict:
        return {"format": COLLECTOR_FORMAT, "size": self.size, "ray": self.ray, "weights_every": self.weights_every,
                "prioritised": self.prioritised, "round_episodes": self.round_episodes, "pipeline": self.pipeline}


@dataclass(frozen=True)
class RoundPlan:
    """One round: its first episode, the ε it is played at and the stored pushes the run has left."""

    first: int
    epsilon: float
    left: int

    def tasks(self, seed: int, count: int) -> list[EpisodeTask]:
        """The round's ``count`` episodes of the run seeded with ``seed``."""
        return [EpisodeTask(k, seed_of(seed, ENV_STREAM, k), seed_of(seed, EXPLORE_STREAM, k), self.epsilon,
                            self.left) for k in range(self.first, self.first + count)]


def default_env_factory(config: PushTrainingConfig) -> Callable[[], PushToPickEnv]:
    """The environment the one-environment trainer makes for ``config``, as a picklable factory."""
    return functools.partial(PushToPickEnv, **config.env_arguments())


class ParallelPushTrainer(PushTrainer):
    """:class:`~cell.training.push.PushTrainer` whose episodes are played by N collectors in rounds.

    Make it with :meth:`with_settings` (the subclass bound to the collectors' settings); its
    ``train``, ``resume``, checkpoints and results are the parent's, one round standing for one episode.
    """

    settings: CollectorSettings = CollectorSettings(size=2)

    @classmethod
    def with_settings(cls, settings: CollectorSettings) -> type[ParallelPushTrainer]:
        return type(cls.__name__, (cls,), {"settings": settings})

    def __init__(self, config: PushTrainingConfig, out: Path, env: PushToPickEnv | None = None,
                 validation_env: PushToPickEnv | None = None) -> None:
        factory = self.settings.env_factory or default_env_factory(config)
        # the learner's env is never reset: it only keeps the checkpoint's keys
        super().__init__(config, out, env, validation_env)
        if self.settings.prioritised:
            self.agent.replay = PrioritisedReplay.replacing(self.agent.replay)
        self._factory = factory
        self._collectors: Collectors | None = None
        self._sent_weights: Weights | None = None  # what the collectors hold
        self._sent_at = 0  # the learner's gradient steps when they got it
        self._ahead: RoundPlan | None = None  # the round planned before the one being learned from (--pipeline)
        self._playing: concurrent.futures.Future | None = None  # the collectors' work on it
        self._dispatcher = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="collect")

    # -- checkpoint ----------------------------------------------------------------------------------------
    def _extra_state(self) -> dict:
        sent = None if self._sent_weights is None else {k: torch.from_numpy(v) for k, v in self._sent_weights.items()}
        ahead = None if self._ahead is None else dataclasses.asdict(self._ahead)
        return {"collectors": {**self.settings.state(), "sent_weights": sent, "sent_at": self._sent_at,
                               "ahead": ahead}}

    @classmethod
    def resume(cls, out: Path, steps: int | None = None, env: PushToPickEnv | None = None,
               validation_env: PushToPickEnv | None = None) -> ParallelPushTrainer:
        state = checkpoint_collectors(out)
        saved = None if state is None else {**OPTIONS_BEFORE, **state}  # runs from before these options
        if saved is None or any(saved[key] != getattr(cls.settings, key)
                                for key in ("size", "ray", "prioritised", "round_episodes", "pipeline")):
            raise UserError(f"{out / 'checkpoint.pt'}: the run was collected {_describe(saved)}; resume it the same "
                            f"way (it was asked {_describe(cls.settings.state())})")
        trainer = super().resume(out, steps, env, validation_env)
        if state["sent_weights"] is not None:
            trainer._sent_weights = {k: v.numpy().copy() for k, v in state["sent_weights"].items()}
        trainer._sent_at = int(state["sent_at"])
        if state.get("ahead") is not None:  # the round in flight at the checkpoint: played again
            trainer._ahead = RoundPlan(**state["ahead"])
        return trainer

    # -- one round -------------------------------------------------------------------------------------------
    def _episode(self, log, bar) -> None:
        """Play one round (N * M episodes, N at once) and learn from its pushes in episode order; with
        ``--pipeline``, plan and start the next round first."""
        config, agent = self.config, self.agent
        count = self.settings.size * self.settings.round_episodes
        self._start_collectors()
        if self._ahead is None:
            self._ahead = self._plan_round(self.progress.episodes)
        plan = self._ahead
        if self._playing is None:  # not started ahead (the first round, a resumed one, no --pipeline)
            self._playing = self._dispatcher.submit(self._collectors.play, plan.tasks(config.seed, count))
        rounds = self._playing.result()
        self._ahead = self._playing = None
        stored = sum(push.phi_after is not None for played in rounds for push in played.pushes)
        if self.settings.pipeline and agent.env_steps + stored < config.steps:  # the run needs another round
            self._ahead = self._plan_round(plan.first + count)
            self._playing = self._dispatcher.submit(self._collectors.play, self._ahead.tasks(config.seed, count))
        for played in rounds:
            if agent.env_steps >= config.steps:
                break
            episode_return, last = 0.0, None  # the last push learned from
            for push in played.pushes:
                if agent.env_steps >= config.steps:
                    break
                episode_return += push.transition.reward
                self._learn_from_push(log, bar, push.transition, {"phi_after": push.phi_after, "phi": push.phi},
                                      push.done, plan.epsilon)
                last = push
            done = last is not None and last.done
            self._end_episode(done, episode_return, {"success": done and last.success})

    def _plan_round(self, first: int) -> RoundPlan:
        """The round starting at episode ``first``, at the learner's ε and steps left now; the
        collectors (none busy) get the learner's weights first when ``weights_every`` steps passed."""
        agent = self.agent
        collectors = self._start_collectors()
        if self._sent_weights is None or agent.updates - self._sent_at >= self.settings.weights_every:
            self._sent_weights, self._sent_at = weights_of(agent.online), agent.updates
            collectors.set_weights(self._sent_weights)
        return RoundPlan(first, agent.epsilon, self.config.steps - agent.env_steps)

    def _play_validation(self, tasks: list[EpisodeTask]) -> list[PlayedEpisode]:
        """The validation episodes played by the collectors, N at once, with the learner's weights of now.

        The round in flight (``--pipeline``) ends first, with the weights it was planned with; after
        the validation the collectors get those back, so the run goes on as if nothing had happened
        (a validation changes only ``best.pt`` and ``validation.csv``)."""
        if self._playing is not None:
            concurrent.futures.wait([self._playing])  # its episodes wait for the learner in the future
        collectors = self._start_collectors()
        collectors.set_weights(weights_of(self.agent.online))
        try:
            return collectors.play(tasks)
        finally:
            if self._sent_weights is not None:
                collectors.set_weights(self._sent_weights)

    def _learn(self) -> float | None:
        """As the parent's, drawing by priority and giving the TD errors back when the replay is prioritised."""
        agent, replay = self.agent, self.agent.replay
        if not isinstance(replay, PrioritisedReplay):
            return super()._learn()
        if len(replay) < max(agent.config.batch_size, agent.config.learning_starts):
            return None
        batch = replay.sample(agent.config.batch_size)
        loss = agent.train_on_batch(self.symmetries.apply(batch) if self.config.symmetries else batch,
                                    replay.last_weights)
        replay.update_priorities(replay.last_indices, agent.last_td_errors)
        return loss

    def _start_collectors(self) -> Collectors:
        if self._collectors is None:
            settings = self.settings
            if settings.ray:
                from cell.distributed import RayCollectors

                self._collectors = RayCollectors(settings.size, self._factory, self.config.base_channels,
                                                 settings.ray_address)
            else:
                self._collectors = ProcessCollectors(settings.size, self._factory, self.config.base_channels)
            if self._sent_weights is not None:  # a resumed run: the collectors act with the weights they had
                self._collectors.set_weights(self._sent_weights)
        return self._collectors

    def close(self) -> None:
        if self._playing is not None:  # the round in flight ends first (the checkpoint plans it again)
            concurrent.futures.wait([self._playing])
            self._playing = None
        self._dispatcher.shutdown()
        if self._collectors is not None:
            self._collectors.close()
            self._collectors = None
        super().close()


def checkpoint_collectors(out: Path) -> dict | None:
    """The collectors' entry of the checkpoint in ``out`` (None: a one-environment run)."""
    state = load_torch_file(out / "checkpoint.pt", "push training checkpoint")
    return state.get("collectors") if isinstance(state, dict) else None


def _describe(state: dict | None) -> str:
    if state is None:
        return "with one environment (no --envs, no --ray)"
    how = f"with --ray --actors {state['size']}" if state["ray"] else f"with --envs {state['size']}"
    rounds = state.get("round_episodes", 1)
    how += f" --round-episodes {rounds}" if rounds != 1 else ""
    how += " --pipeline" if state.get("pipeline") else ""
    return how + (" --prioritised" if state.get("prioritised") else "")


def trainer_class(args: argparse.Namespace, out: Path) -> type[PushTrainer]:
    """The trainer ``pickcell train-push`` runs: the one-environment :class:`PushTrainer`, or the
    parallel one for ``--envs N`` (N > 1) or ``--ray [ADDRESS]`` (``--actors N``).  With ``--resume``
    the checkpoint says how the run was collected; ``--envs`` and ``--actors`` may be left out then."""
    ray = getattr(args, "ray", None)
    envs, actors = getattr(args, "envs", None), getattr(args, "actors", None)
    asked = None
    if ray is not None or (envs or 1) > 1:
        size = (actors or 2) if ray is not None else envs
        asked = CollectorSettings(size=size, ray=ray is not None, ray_address=ray or None,
                                  weights_every=int(getattr(args, "weights_every", None) or 1),
                                  prioritised=bool(getattr(args, "prioritised", False)),
                                  round_episodes=int(getattr(args, "round_episodes", None) or 1),
                                  pipeline=bool(getattr(args, "pipeline", False)))
    if asked is None and getattr(args, "prioritised", False):
        raise UserError("--prioritised: prioritised replay is the parallel learner's; add --envs N (N > 1) or --ray")
    path = out / "checkpoint.pt"
    resuming = args.resume and path.is_file()
    rounds, pipeline = getattr(args, "round_episodes", None), bool(getattr(args, "pipeline", False))
    for option, given in (("--round-episodes", rounds is not None), ("--pipeline", pipeline)):
        if asked is None and given and not resuming:
            raise UserError(f"{option}: rounds are the parallel learner's; add --envs N (N > 1) or --ray")
    if resuming:
        saved = checkpoint_collectors(out)
        if saved is None and asked is None:
            return PushTrainer
        saved = None if saved is None else {**OPTIONS_BEFORE, **saved}
        if saved is None or (asked is None and saved["ray"]) or (asked is not None and (
                asked.ray != saved["ray"] or ((envs if ray is None else actors) or saved["size"]) != saved["size"])
                ) or (rounds or saved["round_episodes"]) != saved["round_episodes"] or (
                pipeline and not saved["pipeline"]):
            raise UserError(f"{path}: the run was collected {_describe(saved)}; resume it the same way "
                            f"(asked: {_describe(None if asked is None else asked.state())})")
        asked = CollectorSettings(size=saved["size"], ray=saved["ray"], ray_address=ray or None,
                                  weights_every=saved["weights_every"], prioritised=saved["prioritised"],
                                  round_episodes=saved["round_episodes"], pipeline=saved["pipeline"])
    return PushTrainer if asked is None else ParallelPushTrainer.with_settings(asked)
