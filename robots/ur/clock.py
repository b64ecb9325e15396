"""Wall-clock time for a hardware cell: a thread keeps the control period, ``advance`` waits.

On hardware the world does not wait for the runner.  :class:`WallClock` runs its own thread,
``device-clock``, that wakes at every period boundary and calls the registered tick callbacks --
the hand polls its vacuum and rod switches and its gripper there -- so a device's state is sampled
every period whatever the tree tick is doing.  (The arm's servo stream needs a harder guarantee
than a thread of this process can give and runs in a process of its own, see
``robots.ur.streamer``; it uses this clock's period.)  The runner's ``advance(dt)`` does not drive
the ticks; it waits until the clock has passed ``dt`` more seconds (at least the next boundary).

Concurrency: the callbacks run holding :attr:`WallClock.lock` (re-entrant); a device's methods that
the tree calls (``set_vacuum``, ``move_rod``, ...) take the same lock, so a command never
interleaves with a tick.  When the thread comes back late (more than a period) the missed
boundaries are not replayed: it counts an overrun and carries on from now.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable

__all__ = ["WallClock"]

log = logging.getLogger("robots.ur")

class WallClock:
    """The :class:`robots.interface.Clock` of a real cell.

    The clock's thread starts at the first :meth:`advance` (or :meth:`start`): until then no
    callback runs, so a device can be set up with blocking calls first.

    Args:
        period: control period, seconds (the controller's RTDE period, e.g. 1/125 s on a CB3).
        sleep: the sleeping function (``time.sleep``).
        spin: the last ``spin`` seconds before a boundary are busy-waited, because ``sleep`` may
            oversleep by a scheduler quantum on a loaded machine (0 disables).
        wait_limit: longest wall time :meth:`advance` waits for the thread beyond the time asked for
            before it raises, s (a dead or wedged thread never hangs the runner).
    """

    def __init__(self, period: float, sleep: Callable[[float], None] = time.sleep, spin: float = 0.0005,
                 wait_limit: float = 2.0) -> None:
        if period <= 0:
            raise ValueError(f"control period must be positive, got {period}")
        self.period = period
        self._sleep = sleep
        self._spin = spin
        self._wait_limit = wait_limit
        self._t0 = time.perf_counter()
        self._next = 0.0  # clock time of the next period boundary, s
        self._target = 0.0  # clock time advance() has been asked to reach, s
        self._callbacks: list[Callable[[float], None]] = []
        #: Held while the callbacks run; devices take it around the commands the tree sends.
        self.lock = threading.RLock()
        self._ticked = threading.Condition()
        self._stopping = threading.Event()
        self._thread: threading.Thread | None = None
        self.ticks = 0
        self.overruns = 0
        self.max_lateness = 0.0

    #: Its time is wall time, not simulated (:class:`robots.interface.Clock`).
    simulated = False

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

    # ------------------------------------------------------------------ the clock's thread
    @property
    def running(self) -> bool:
        """Whether the clock's thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        """Start the clock's thread (no-op when it runs; refused after :meth:`close`)."""
        if self.running:
            return
        if self._stopping.is_set():
            raise RuntimeError("this WallClock was closed; make a new one")
        self._next = max(self._next, self.now())
        self._thread = threading.Thread(target=self._run, name="device-clock", daemon=True)
        self._thread.start()

    def _run(self) -> None:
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
                        log.exception("device clock: tick callback %r raised", callback)
            with self._ticked:
                self.ticks += 1
                self._next += self.period
                self._ticked.notify_all()

    def close(self) -> None:
        """Stop the thread (idempotent)."""
        self._stopping.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)

    # ------------------------------------------------------------------ the runner's side
    def advance(self, dt: float) -> None:
        """Wait until ``dt`` more seconds have passed on the clock (at least the next boundary).

        Raises RuntimeError when the clock's thread is not ticking (closed, or wedged for
        ``wait_limit`` seconds past the time asked for).
        """
        self.start()
        with self._ticked:
            self._target = max(self._target + dt, self._next)
            deadline = time.perf_counter() + max(self._target - self.now(), 0.0) + self._wait_limit
            while self._next <= self._target + 1e-9:
                if not self.running:
                    raise RuntimeError("the device clock's thread is not running (the clock was closed)")
                left = deadline - time.perf_counter()
                if left <= 0:
                    raise RuntimeError(f"the device clock has not ticked for {self._wait_limit:g} s "
                                       f"past the time asked for")
                self._ticked.wait(min(left, 0.05))

    @property
    def overrun_fraction(self) -> float:
        """Share of ticks that started more than one period late."""
        return self.overruns / self.ticks if self.ticks else 0.0
