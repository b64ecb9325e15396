"""Handing tasks to workers: each task to the next worker that is free, the results in task order.

The local collector processes of push training and the Ray actors (``cell.distributed.ActorPool``)
both hand out their episodes this way, so a long episode holds up one worker, not all of them.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import TypeVar

T, W, H, R = TypeVar("T"), TypeVar("W"), TypeVar("H"), TypeVar("R")


def hand_out(tasks: Sequence[T], workers: Iterable[W], start: Callable[[W, T], H],
             finish_one: Callable[[list[H]], tuple[H, R]]) -> list[R]:
    """Run ``tasks`` on ``workers``, each task on the next worker that is free; the results in the
    order of the tasks.  ``start(worker, task)`` begins a task and returns a handle for it;
    ``finish_one(handles)`` waits until one of the running handles is done and returns it with its
    result."""
    results: list[R | None] = [None] * len(tasks)
    free, running = list(workers), {}  # handle -> (worker, task index)

    def collect() -> None:
        handle, result = finish_one(list(running))
        worker, index = running.pop(handle)
        results[index] = result
        free.append(worker)

    for index, task in enumerate(tasks):
        if not free:
            collect()
        worker = free.pop(0)
        running[start(worker, task)] = (worker, index)
    while running:
        collect()
    return results
