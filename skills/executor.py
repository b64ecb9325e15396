"""Where heavy work runs: an executor the tick hands jobs to, so the control loop keeps its period.

A *job* is a callable without arguments (capture a frame, infer an affordance map, evaluate Φ,
ask the push policy, plan an arm motion); :meth:`Executor.submit` returns a :class:`JobHandle`
the caller polls (:meth:`JobHandle.done`) from later ticks and reads (:meth:`JobHandle.result`,
which raises what the job raised), or cancels (:meth:`JobHandle.cancel`).

Two executors, chosen by the backend:

- :class:`InlineExecutor` (simulation): the job runs inside ``submit``, so it is done before
  ``submit`` returns.  A simulated tick costs no simulated time, so the run is exactly what it
  would be with the work done in the tick itself: same scenario + seed, same events, same
  simulated time per operation.
- :class:`ThreadExecutor` (hardware): the jobs run on one worker thread fed by a queue, so the
  tick returns at once and the runner goes on streaming servo targets every control period while
  a job works.  The jobs of one executor run one at a time, in the order submitted (a cancelled
  job still finishing delays the next one instead of running beside it), because they share
  models and the kinematics' work buffers that are not safe to use from two threads at once.
  Jobs must only read what they were given (values captured when the job was made) and the
  devices' thread-safe calls; they never write the blackboard or send events -- their caller
  does that with the result, on the ticking thread.

Cancelling cannot stop Python code under way: a cancelled job under way runs to its end and its
result (or exception) is dropped, never delivered; a cancelled job still waiting in the queue
never runs.  Jobs should therefore be bounded (every device call has a timeout).
:meth:`ThreadExecutor.shutdown` cancels every job and waits for the worker to end.

A caveat measured in simulation: a C extension that holds the GIL for the whole call (PyBullet's
``getCameraImage``, about 75 ms per frame) stalls the ticking thread as well, whatever thread it
runs on; numpy, OpenCV, torch and ``time.sleep`` release it.
"""

from __future__ import annotations

import threading
import time
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable
from typing import Any

__all__ = ["Executor", "InlineExecutor", "Job", "JobCancelled", "JobHandle", "ThreadExecutor"]

Job = Callable[[], Any]


class JobCancelled(RuntimeError):
    """:meth:`JobHandle.result` of a cancelled job."""


class JobHandle:
    """One submitted job: poll :meth:`done`, then read :meth:`result`; or :meth:`cancel` it.

    Attributes:
        name: what the job is (shown in errors and by :meth:`ThreadExecutor.running`).
        submitted, finished: ``time.perf_counter()`` seconds when it was submitted and when it ended
            (None while it runs); wall time, for the tick budget.
    """

    def __init__(self, name: str) -> None:
        self.name = name
        self.submitted = time.perf_counter()
        self.finished: float | None = None
        self._event = threading.Event()
        self._lock = threading.Lock()
        self._value: Any = None
        self._error: BaseException | None = None
        self._cancelled = False

    def _run(self, job: Job) -> None:
        """Run ``job`` and keep its result unless the handle was cancelled meanwhile (cancelled
        before it started, it does not run at all)."""
        if self._cancelled:
            self.finished = time.perf_counter()
            self._event.set()
            return
        try:
            value, error = job(), None
        except BaseException as exc:  # noqa: BLE001 - handed to the caller by result()
            value, error = None, exc
        with self._lock:
            if not self._cancelled:
                self._value, self._error = value, error
            self.finished = time.perf_counter()
        self._event.set()

    def done(self) -> bool:
        """True once the job ended (or was cancelled): :meth:`result` no longer waits."""
        return self._cancelled or self._event.is_set()

    @property
    def cancelled(self) -> bool:
        return self._cancelled

    def result(self, timeout: float | None = 0.0) -> Any:
        """The job's return value; raises what the job raised, :class:`JobCancelled` after
        :meth:`cancel`, or :class:`TimeoutError` if it has not ended within ``timeout`` seconds
        (default 0: never waits; None: waits as long as it takes)."""
        if self._cancelled:
            raise JobCancelled(f"{self.name}: cancelled")
        if not self._event.wait(timeout):
            raise TimeoutError(f"{self.name}: still running")
        if self._error is not None:
            raise self._error
        return self._value

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the job's code has ended (also after :meth:`cancel`); True if it has."""
        return self._event.wait(timeout)

    def cancel(self) -> None:
        """Drop the job: its result is never delivered, :meth:`done` is True at once.  A job under
        way on the worker thread runs to its end (Python code cannot be interrupted); one still waiting
        never runs."""
        with self._lock:
            self._cancelled = True
            self._value = self._error = None


class Executor(ABC):
    """Runs jobs for the behaviours of a cell; ``inline`` says whether ``submit`` finishes them."""

    inline: bool = False

    @abstractmethod
    def submit(self, job: Job, name: str = "job") -> JobHandle:
        """Start ``job``; the handle reports when it is done."""

    def shutdown(self, timeout: float = 5.0) -> None:  # noqa: B027 - the inline one has nothing to wait for
        """Wait up to ``timeout`` seconds for the jobs still running (default: nothing runs)."""


class InlineExecutor(Executor):
    """Runs the job inside :meth:`submit` (simulation: deterministic, no simulated time spent)."""

    inline = True

    def submit(self, job: Job, name: str = "job") -> JobHandle:
        handle = JobHandle(name)
        handle._run(job)
        return handle


class ThreadExecutor(Executor):
    """Runs the jobs on one daemon worker thread, one at a time in submission order, so that the
    tick that submits one returns at once (hardware).

    The worker (named ``pickcell-jobs: <the job's name>`` while it runs one) starts with the first
    job and ends once the queue is empty; the next :meth:`submit` starts a fresh one, so an idle
    executor leaves no thread behind.
    """

    inline = False

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._queue: deque[tuple[JobHandle, Job]] = deque()
        self._current: JobHandle | None = None  # the job under way (cancelled or not)
        self._worker: threading.Thread | None = None  # the worker that takes the next job
        self._workers: list[threading.Thread] = []  # started and maybe still alive (one ending, one new)

    def submit(self, job: Job, name: str = "job") -> JobHandle:
        handle = JobHandle(name)
        with self._lock:
            self._queue.append((handle, job))
            if self._worker is None:
                self._worker = threading.Thread(target=self._work, daemon=True, name="pickcell-jobs")
                self._workers = [t for t in self._workers if t.is_alive()] + [self._worker]
                self._worker.start()
        return handle

    def _work(self) -> None:
        me = threading.current_thread()
        while True:
            with self._lock:
                if not self._queue:  # under the lock: a submit now starts a fresh worker
                    self._current = self._worker = None
                    return
                handle, job = self._queue.popleft()
                self._current = handle
            me.name = f"pickcell-jobs: {handle.name}"
            handle._run(job)  # a handle cancelled while it waited returns at once without running

    def running(self) -> list[str]:
        """Names of the job under way (a cancelled one finishing included) and of the jobs waiting
        for it (cancelled ones left out: they never run), in the order they run."""
        with self._lock:
            current = [] if self._current is None else [self._current.name]
            return current + [handle.name for handle, _ in self._queue if not handle.cancelled]

    def threads(self) -> list[threading.Thread]:
        """The worker threads still alive (none once the queue is empty and the worker has ended)."""
        with self._lock:
            return [thread for thread in self._workers if thread.is_alive()]

    def shutdown(self, timeout: float = 5.0) -> None:
        """Cancel every job (under way or waiting) and wait up to ``timeout`` s for the worker to end."""
        deadline = time.monotonic() + timeout
        with self._lock:
            handles = [handle for handle, _ in self._queue]
            if self._current is not None:
                handles.append(self._current)
            workers = list(self._workers)
        for handle in handles:
            handle.cancel()
        for thread in workers:
            thread.join(max(0.0, deadline - time.monotonic()))
