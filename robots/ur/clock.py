"""Wall-clock time for a hardware cell: a streaming thread keeps the control period, ``advance`` waits.

On hardware the world does not wait for the runner, and a UR controller wants a servo target every
control period (8 ms on a CB3, 2 ms on an e-Series) whatever the tree is doing.  :class:`WallClock`
therefore runs its own thread, ``servo-clock``, that wakes at every period boundary and calls the
registered tick callbacks -- the arm streams its next servo target there, the hand polls its
switches.  The runner's ``advance(dt)`` does not drive those ticks any more; it only waits until
the clock has passed ``dt`` more seconds (at least the next boundary), so a tree tick that takes
15 ms delays the runner, never the servo stream.

Concurrency: the callbacks run holding :attr:`WallClock.lock` (re-entrant); a device's methods that
the tree calls (``follow``, ``stop``, ``set_vacuum``, ...) take the same lock, so a command never
interleaves with a tick.  When the thread itself comes back late (more than a period) the missed
boundaries are not replayed: it counts an overrun and carries on from now, because a burst of stale
servo targets would only jerk the arm.

The thread asks the kernel for real-time scheduling (``SCHED_FIFO`` at ``rt_priority``, as
``ur-rtde``'s own threads do on a real-time kernel) so that a busy machine does not delay it by a
scheduler quantum; without the privilege (not root, no ``CAP_SYS_NICE``) it runs at normal priority
and :attr:`WallClock.realtime` says so.

Python threads share one interpreter lock: a thread that wakes while another holds it waits for the
holder's switch interval (5 ms by default, most of a CB3 period).  While the clock streams it lowers
the process's switch interval to :data:`SWITCH_INTERVAL` and restores it at :meth:`WallClock.close`.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from collections.abc import Callable

__all__ = ["SWITCH_INTERVAL", "WallClock"]

log = logging.getLogger("robots.ur")

#: The interpreter's thread switch interval while a clock streams, s (``sys.setswitchinterval``).
SWITCH_INTERVAL = 0.0005


class WallClock:
    """The :class:`robots.interface.Clock` of a real cell.

    The streaming thread starts at the first :meth:`advance` (or :meth:`start`): until then no
    callback runs, so a device can be set up with blocking calls first.

    Args:
        period: control period, seconds (the controller's RTDE period, e.g. 1/125 s on a CB3).
        sleep: the sleeping function (``time.sleep``).
        spin: the last ``spin`` seconds before a boundary are busy-waited, because ``sleep`` may
            oversleep by a scheduler quantum on a loaded machine (0 disables).
        wait_limit: longest wall time :meth:`advance` waits for the thread beyond the time asked for
            before it raises, s (a dead or wedged thread never hangs the runner).
        rt_priority: ``SCHED_FIFO`` priority of the streaming thread (1-99), or None for normal
            scheduling.
    """

    def __init__(self, period: float, sleep: Callable[[float], None] = time.sleep, spin: float = 0.0005,
                 wait_limit: float = 2.0, rt_priority: int | None = 20) -> None:
        if period <= 0:
            raise ValueError(f"control period must be positive, got {period}")
        self.period = period
        self._sleep = sleep
        self._spin = spin
        self._wait_limit = wait_limit
        self._rt_priority = rt_priority
        #: Whether the streaming thread got real-time scheduling (known once it runs).
        self.realtime = False
        self._t0 = time.perf_counter()
        self._next = 0.0  # clock time of the next period boundary, s
        self._target = 0.0  # clock time advance() has been asked to reach, s
        self._callbacks: list[Callable[[float], None]] = []
        #: Held while the callbacks run; devices take it around the commands the tree sends.
        self.lock = threading.RLock()
        self._ticked = threading.Condition()
        self._stopping = threading.Event()
        self._thread: threading.Thread | None = None
        self._switch_interval: float | None = None
        self.ticks = 0
        self.overruns = 0
        self.max_lateness = 0.0

    def now(self) -> float:
        """Seconds since the clock was made (wall time)."""
        return time.perf_counter() - self._t0

    def on_tick(self, callback: Callable[[float], None]) -> None:
        """Call ``callback(now)`` at every control period boundary (in the clock's thread)."""
        with self.lock:
            self._callbacks.append(callback)

    def remove(self, callback: Callable[[float], None]) -> None:
        with self.lock:
            if callback in self._callbacks:
                self._callbacks.remove(callback)

    # ------------------------------------------------------------------ the streaming thread
    @property
    def running(self) -> bool:
        """Whether the streaming thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        """Start the streaming thread (no-op when it runs; refused after :meth:`close`)."""
        if self.running:
            return
        if self._stopping.is_set():
            raise RuntimeError("this WallClock was closed; make a new one")
        self._switch_interval = sys.getswitchinterval()
        sys.setswitchinterval(min(self._switch_interval, SWITCH_INTERVAL))
        self._next = max(self._next, self.now())
        self._thread = threading.Thread(target=self._run, name="servo-clock", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        if self._rt_priority is not None and hasattr(os, "sched_setscheduler"):
            try:
                os.sched_setscheduler(threading.get_native_id(), os.SCHED_FIFO, os.sched_param(self._rt_priority))
                self.realtime = True
            except (OSError, ValueError) as exc:
                log.info("servo clock: no real-time scheduling (%s); running at normal priority", exc)
        while not self._stopping.is_set():
            late = self.now() - self._next
            if late < -self._spin:
                self._sleep(-late - self._spin)
            while (late := self.now() - self._next) < 0:
                pass
            self.max_lateness = max(self.max_lateness, late)
            if late > self.period:
                self.overruns += 1
                self._next = self.now()  # skip the boundaries already missed
            now = self.now()
            with self.lock:
                for callback in list(self._callbacks):
                    try:
                        callback(now)
                    except Exception:  # noqa: BLE001 -- one device's bug must not stop the others' stream
                        log.exception("servo clock: tick callback %r raised", callback)
            with self._ticked:
                self.ticks += 1
                self._next += self.period
                self._ticked.notify_all()

    def close(self) -> None:
        """Stop the streaming thread and restore the switch interval (idempotent)."""
        self._stopping.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)
        if self._switch_interval is not None:
            sys.setswitchinterval(self._switch_interval)
            self._switch_interval = None

    # ------------------------------------------------------------------ the runner's side
    def advance(self, dt: float) -> None:
        """Wait until ``dt`` more seconds have passed on the clock (at least the next boundary).

        Raises RuntimeError when the streaming thread is not ticking (closed, or wedged for
        ``wait_limit`` seconds past the time asked for).
        """
        self.start()
        with self._ticked:
            self._target = max(self._target + dt, self._next)
            deadline = time.perf_counter() + max(self._target - self.now(), 0.0) + self._wait_limit
            while self._next <= self._target + 1e-9:
                if not self.running:
                    raise RuntimeError("the servo clock's thread is not running (the clock was closed)")
                left = deadline - time.perf_counter()
                if left <= 0:
                    raise RuntimeError(f"the servo clock has not ticked for {self._wait_limit:g} s "
                                       f"past the time asked for")
                self._ticked.wait(min(left, 0.05))

    @property
    def overrun_fraction(self) -> float:
        """Share of ticks that started more than one period late."""
        return self.overruns / self.ticks if self.ticks else 0.0
