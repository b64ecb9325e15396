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
- :class:`ThreadExecutor` (hardware): each job runs on its own daemon thread, so the tick returns
  at once and the runner goes on streaming servo targets every control period while the job
  works.  The jobs of one executor run one at a time, in the order submitted (a cancelled job
  still finishing delays the next one instead of running beside it), because they share models
  and the kinematics' work buffers that are not safe to use from two threads at once.  Jobs must
  only read what they were given (values captured when the job was made) and the devices'
  thread-safe calls; they never write the blackboard or send events -- their caller does that
  with the result, on the ticking thread.

Cancelling cannot stop Python code under way: a cancelled job's thread runs to the end of the
job and exits, and its result (or exception) is dropped, never delivered.  Jobs should therefore
be bounded (every device call has a timeout).  :meth:`ThreadExecutor.shutdown` waits for the
threads still finishing.

A caveat measured in simulation: a C extension that holds the GIL for the whole call (PyBullet's
``getCameraImage``, about 75 ms per frame) stalls the ticking thread as well, whatever thread it
runs on; numpy, OpenCV, torch and ``time.sleep`` release it.
"""

from __future__ import annotations

import itertools
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

__all__ = ["ClockedExecutor", "Executor", "InlineExecutor", "Job", "JobCancelled", "JobHandle", "ThreadExecutor"]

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
        way on a thread runs to its end (Python code cannot be interrupted) and its thread exits."""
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


class _ClockedHandle(JobHandle):
    """A job that ran inline and is done once the simulated clock reaches ``ready_at`` (s)."""

    def __init__(self, name: str, clock, period: float) -> None:
        super().__init__(name)
        self._clock, self._period, self.ready_at = clock, period, 0.0

    def done(self) -> bool:
        return self.cancelled or self._clock.now() + self._period >= self.ready_at - 1e-9


class ClockedExecutor(Executor):
    """Runs each job inside :meth:`submit`, as :class:`InlineExecutor`, but charges the wall time it
    took to the simulated clock: the job is done only once the clock has passed the moment it
    would have ended on a cell that computes while the arm waits (a simulated cell whose rate
    counts perception and decisions, e.g. a shift: ``benchmarks/shift.py``).

    The jobs run one after another, as on :class:`ThreadExecutor`: a job submitted at clock time
    ``t`` ends at ``max(t, end of the job before) + its wall time``, and is done in the tick whose
    control period (``period``, s) covers that moment, so a job shorter than what is left of the
    period (an arm motion's planning, a few ms) is done in the tick that submitted it, as inline.
    Runs are not deterministic: the wall times are measured.

    Args:
        clock: the cell's clock (``now()`` in s), advanced by the runner.
        period: the runner's control period, s.

    Attributes:
        charged: the simulated seconds charged for compute so far (the sum of the jobs' wall times).
    """

    inline = False

    def __init__(self, clock, period: float) -> None:
        self._clock, self._period = clock, float(period)
        self._busy_until = 0.0
        self.charged = 0.0

    def submit(self, job: Job, name: str = "job") -> JobHandle:
        handle = _ClockedHandle(name, self._clock, self._period)
        start = time.perf_counter()
        handle._run(job)
        took = time.perf_counter() - start
        self.charged += took
        handle.ready_at = self._busy_until = max(self._clock.now(), self._busy_until) + took
        return handle


class ThreadExecutor(Executor):
    """Runs each job on its own daemon thread (named ``pickcell-job-N: <name>``), so that the tick
    that submits it returns at once (hardware); the jobs run one at a time, in submission order."""

    inline = False

    def __init__(self) -> None:
        self._numbers = itertools.count(1)
        self._lock = threading.Lock()
        self._turn = threading.Condition()  # serves the jobs in submission order
        self._serving = 1  # number of the job whose turn it is
        self._threads: dict[threading.Thread, JobHandle] = {}

    def submit(self, job: Job, name: str = "job") -> JobHandle:
        handle = JobHandle(name)
        number = next(self._numbers)
        thread = threading.Thread(target=self._work, args=(handle, job, number), daemon=True,
                                  name=f"pickcell-job-{number}: {name}")
        with self._lock:
            self._threads[thread] = handle
        thread.start()
        return handle

    def _work(self, handle: JobHandle, job: Job, number: int) -> None:
        try:
            with self._turn:
                self._turn.wait_for(lambda: self._serving == number)
            try:
                handle._run(job)
            finally:
                with self._turn:
                    self._serving += 1
                    self._turn.notify_all()
        finally:
            with self._lock:
                self._threads.pop(threading.current_thread(), None)

    def running(self) -> list[str]:
        """Names of the jobs whose threads are still running (cancelled ones finishing included)."""
        with self._lock:
            return [handle.name for handle in self._threads.values()]

    def threads(self) -> list[threading.Thread]:
        """The job threads still alive."""
        with self._lock:
            return [thread for thread in self._threads if thread.is_alive()]

    def shutdown(self, timeout: float = 5.0) -> None:
        """Cancel every job still running and wait up to ``timeout`` s in all for their threads."""
        deadline = time.monotonic() + timeout
        with self._lock:
            pending = list(self._threads.items())
        for thread, handle in pending:
            handle.cancel()
            thread.join(max(0.0, deadline - time.monotonic()))
