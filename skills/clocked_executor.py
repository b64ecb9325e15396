"""An executor for simulated cells whose rate must count the compute: the job's wall time is charged
to the simulated clock.

On :class:`skills.executor.InlineExecutor` a simulated cell's perception and decisions cost no
simulated time, so a simulated rate (picks per hour) is a bound a real cell never reaches.
:class:`ClockedExecutor` runs each job inline too, but the job counts as done only once the
simulated clock has passed the moment it would have ended on a cell that computes while the arm
waits (a worker thread beside the control loop): the simulated rate then includes the compute as a
real cell's would (a shift on a line, ``benchmarks/shift.py``).  Runs are not deterministic: the
charged times are measured.
"""

from __future__ import annotations

import time
from typing import Protocol

from skills.executor import Executor, Job, JobHandle

__all__ = ["ClockedExecutor"]


class _Clock(Protocol):
    def now(self) -> float: ...


class _ClockedHandle(JobHandle):
    """A job that ran inline and is done once the simulated clock reaches ``ready_at`` (s)."""

    def __init__(self, name: str, clock: _Clock, period: float) -> None:
        super().__init__(name)
        self._clock, self._period, self.ready_at = clock, period, 0.0

    def done(self) -> bool:
        return self.cancelled or self._clock.now() + self._period >= self.ready_at - 1e-9


class ClockedExecutor(Executor):
    """Runs each job inside :meth:`submit`, as :class:`~skills.executor.InlineExecutor`, but charges
    the wall time it took to the simulated clock (see the module docstring).

    The jobs run one after another, as on a worker thread: a job submitted at clock time ``t`` ends
    at ``max(t, end of the job before) + its wall time``, and is done in the tick whose control
    period (``period``, s) covers that moment, so a job shorter than what is left of the period (an
    arm motion's planning, a few ms) is done in the tick that submitted it, as inline.

    Args:
        clock: the cell's clock (``now()`` in s), advanced by the runner.
        period: the runner's control period, s.

    Attributes:
        charged: the simulated seconds charged for compute so far (the sum of the jobs' wall times).
    """

    inline = False

    def __init__(self, clock: _Clock, period: float) -> None:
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
