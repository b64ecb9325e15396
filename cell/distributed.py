"""Ray for more than one machine: ``pickcell eval --ray`` and ``pickcell train-push --ray``.

Ray (the ``cluster`` extra: ``pip install .[cluster]``) schedules the work; nothing here is a
scheduler of its own.

- ``pickcell eval ... --ray [ADDRESS]``: every episode of :func:`cell.evaluation.plan_episodes` is
  one Ray task running :func:`cell.evaluation.run_episode` (one CPU each), with the seeds of a local
  run; the rows come back in the order of the episodes, so ``summary.json`` and ``episodes.json``
  are those of a local run (apart from the wall-clock seconds).
- ``pickcell train-push --ray [ADDRESS] --actors N``: N Ray actors each own a cell
  (:class:`~cell.envs.push_env.PushToPickEnv`) and play episodes with the weights the learner last
  broadcast; the learner (the command's process, the Ray driver) keeps the replay, learns, and
  broadcasts its weights every ``--weights-every`` gradient steps (Ape-X's actors and learner; the
  rounds, seeds and the exact resume are those of :mod:`cell.training.collect`, so a Ray run with
  N actors is the same run as ``--envs N`` on one machine).

``ADDRESS`` is what ``ray.init`` takes: ``auto`` (the cluster this machine joined with
``ray start``), ``HOST:6379`` or ``ray://HOST:10001``; without it a Ray is started on this machine
for the command and stopped after it (its workers import this checkout of pickcell).  On a cluster
every node needs pickcell and its dependencies installed (the same version as the driver).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path

from cell.errors import UserError
from cell.evaluation import Episode, _one_thread, run_episode
from cell.training.collect import EpisodeTask, PlayedEpisode, Weights, hand_out, network_from, play_episode

_ROOT = str(Path(__file__).resolve().parents[1])


def _ray():
    try:
        import ray
    except ModuleNotFoundError:
        raise UserError("--ray needs Ray: pip install 'pickcell[cluster]' (or pip install ray)") from None
    return ray


def connect(address: str | None) -> bool:
    """Join the cluster at ``address`` (None or "": start a local Ray) unless Ray is already up in
    this process; True when this call started or joined it (then :func:`disconnect` ends it)."""
    ray = _ray()
    if ray.is_initialized():
        return False
    env_vars = {"OMP_NUM_THREADS": "1"}
    if not address:  # a Ray of this machine: its workers import this checkout
        env_vars["PYTHONPATH"] = os.pathsep.join(p for p in (_ROOT, os.environ.get("PYTHONPATH")) if p)
    try:
        ray.init(address=address or None, include_dashboard=False, logging_level="warning",
                 runtime_env={"env_vars": env_vars})
    except (ConnectionError, RuntimeError, ValueError) as error:
        raise UserError(f"--ray {address or '(local)'}: cannot start or join Ray ({str(error).splitlines()[0]})") \
            from None
    return True


def disconnect(started: bool) -> None:
    """End what :func:`connect` started."""
    if started:
        _ray().shutdown()


def _run_episode_task(episode: Episode) -> dict:
    _one_thread()
    return run_episode(episode)


def evaluate_on_ray(episodes: Sequence[Episode], address: str | None, show_progress: bool = True) -> list[dict]:
    """Run ``episodes`` as Ray tasks (one CPU each); the rows in the order of ``episodes``."""
    from tqdm import tqdm

    ray = _ray()
    started = connect(address)
    try:
        task = ray.remote(num_cpus=1)(_run_episode_task)
        pending = [task.remote(episode) for episode in episodes]
        with tqdm(total=len(pending), unit="test", desc="eval (ray)", disable=not show_progress) as bar:
            waiting = list(pending)
            while waiting:
                ready, waiting = ray.wait(waiting, num_returns=1)
                bar.update(len(ready))
        return ray.get(pending)
    finally:
        disconnect(started)


class _Collector:
    """A Ray actor's state: one environment and the Q-network of the last broadcast."""

    def __init__(self, env_factory: Callable, base_channels: int) -> None:
        _one_thread()
        self.env_factory, self.base_channels = env_factory, base_channels
        self.env, self.network = None, None

    def set_weights(self, weights: Weights) -> None:
        self.network = network_from(weights, self.base_channels)

    def play(self, task: EpisodeTask) -> PlayedEpisode:
        if self.env is None:
            self.env = self.env_factory()
        return play_episode(self.env, self.network, task)

    def close(self) -> None:
        if self.env is not None:
            self.env.close()
            self.env = None


class RayCollectors:
    """``size`` Ray actors (one CPU each) that each own a cell (:class:`cell.training.collect.Collectors`)."""

    def __init__(self, size: int, env_factory: Callable, base_channels: int, address: str | None) -> None:
        ray = self._ray = _ray()
        self._started = connect(address)
        actor = ray.remote(num_cpus=1)(_Collector)
        self.size = size
        self._actors = [actor.remote(env_factory, base_channels) for _ in range(size)]

    def set_weights(self, weights: Weights) -> None:
        reference = self._ray.put(weights)  # one copy in the object store, read by every actor
        self._ray.get([a.set_weights.remote(reference) for a in self._actors])

    def play(self, tasks: Sequence[EpisodeTask]) -> list[PlayedEpisode]:
        """Every task, each sent to the next free actor; the episodes in the order of the tasks."""
        ray = self._ray

        def finish_one(running: list) -> tuple[object, PlayedEpisode]:
            (done,), _ = ray.wait(running, num_returns=1)
            return done, ray.get(done)

        return hand_out(tasks, self._actors, lambda actor, task: actor.play.remote(task), finish_one)

    def close(self) -> None:
        ray = self._ray
        try:
            ray.get([a.close.remote() for a in self._actors], timeout=30)
        except Exception:  # noqa: BLE001 - an actor that died has nothing left to close
            pass
        for a in self._actors:
            ray.kill(a)
        self._actors = []
        disconnect(self._started)
