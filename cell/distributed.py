"""Ray for more than one machine: joining a cluster, a map of tasks, and a pool of actors.

Ray (the ``cluster`` extra: ``pip install .[cluster]``) schedules the work; nothing here is a
scheduler of its own, and nothing here knows what the work is: ``pickcell eval --ray`` maps its
episodes over Ray tasks (:func:`map_on_ray`), ``pickcell train-push --ray`` plays episodes on a pool
of actors that each own a cell (:class:`ActorPool`, used by ``cell.training.collectors``).

``ADDRESS`` is what ``ray.init`` takes: ``auto`` (the cluster this machine joined with
``ray start``), ``HOST:6379`` or ``ray://HOST:10001``; "" (no address) starts a Ray on this machine
for the command and stops it after (its workers import this checkout of pickcell).  On a cluster
every node needs pickcell and its dependencies installed (the same version as the driver).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

from cell.errors import UserError
from cell.hand_out import hand_out

_ROOT = str(Path(__file__).resolve().parents[1])
T, R = TypeVar("T"), TypeVar("R")


def ray_module() -> Any:
    """The ``ray`` package; UserError saying how to install it when it is missing."""
    try:
        import ray
    except ModuleNotFoundError:
        raise UserError("--ray needs Ray: pip install 'pickcell[cluster]' (or pip install ray)") from None
    return ray


def connect(address: str | None) -> bool:
    """Join the cluster at ``address`` (None or "": start a local Ray) unless Ray is already up in
    this process; True when this call started or joined it (then :func:`disconnect` ends it)."""
    ray = ray_module()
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
        ray_module().shutdown()


def map_on_ray(function: Callable[[T], R], items: Sequence[T], address: str | None, desc: str = "ray",
               show_progress: bool = True) -> list[R]:
    """``function(item)`` for every item as a Ray task (one CPU each), with a progress bar; the
    results in the order of ``items``."""
    from tqdm import tqdm

    ray = ray_module()
    started = connect(address)
    try:
        task = ray.remote(num_cpus=1)(function)
        pending = [task.remote(item) for item in items]
        with tqdm(total=len(pending), unit="task", desc=desc, disable=not show_progress) as bar:
            waiting = list(pending)
            while waiting:
                ready, waiting = ray.wait(waiting, num_returns=1)
                bar.update(len(ready))
        return ray.get(pending)
    finally:
        disconnect(started)


class ActorPool:
    """``size`` Ray actors of class ``actor_class`` (one CPU each), made with ``arguments``.

    :meth:`call_all` calls a method on every actor and waits; :meth:`map` runs one call per item,
    each on the next free actor, and returns the results in the order of the items.
    """

    def __init__(self, actor_class: type, size: int, arguments: tuple, address: str | None) -> None:
        ray = self._ray = ray_module()
        self._started = connect(address)
        remote = ray.remote(num_cpus=1)(actor_class)
        self.size = size
        self._actors = [remote.remote(*arguments) for _ in range(size)]

    def put(self, value: Any) -> Any:
        """``value`` in the object store (one copy every actor reads)."""
        return self._ray.put(value)

    def call_all(self, method: str, *arguments: Any) -> list:
        """``actor.method(*arguments)`` on every actor; their results."""
        return self._ray.get([getattr(actor, method).remote(*arguments) for actor in self._actors])

    def map(self, method: str, items: Sequence[Any]) -> list:
        """``actor.method(item)`` for every item, each on the next actor that is free (:func:`hand_out`)."""
        ray = self._ray

        def finish_one(running: list) -> tuple[Any, Any]:
            (done,), _ = ray.wait(running, num_returns=1)
            return done, ray.get(done)

        return hand_out(items, self._actors, lambda actor, item: getattr(actor, method).remote(item), finish_one)

    def close(self, method: str = "close") -> None:
        """Call ``method`` on every actor (an actor that died has nothing to close), then end them."""
        ray = self._ray
        try:
            ray.get([getattr(actor, method).remote() for actor in self._actors], timeout=30)
        except Exception:  # noqa: BLE001 - an actor that died has nothing left to close
            pass
        for actor in self._actors:
            ray.kill(actor)
        self._actors = []
        disconnect(self._started)
