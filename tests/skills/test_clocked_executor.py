"""ClockedExecutor: jobs run inline, their wall time charged to the simulated clock, one after another."""

from __future__ import annotations

import time

from skills.clocked_executor import ClockedExecutor


class SteppedClock:
    """A runner's clock advanced by hand (s)."""

    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


def test_a_job_is_done_once_the_clock_passed_its_wall_time_and_jobs_queue():
    clock = SteppedClock()
    executor = ClockedExecutor(clock, period=0.02)
    quick = executor.submit(lambda: "plan", name="plan")
    assert quick.done() and quick.result() == "plan"  # well within the period: done in its own tick
    slow = executor.submit(lambda: time.sleep(0.05) or "map", name="map")
    after = executor.submit(lambda: time.sleep(0.03) or "phi", name="phi")
    assert not slow.done() and not after.done()
    ticks = 0
    while not slow.done():
        clock.t += 0.02
        ticks += 1
    assert ticks >= 2 and not after.done()  # the second waits for the first (one worker)
    while not after.done():
        clock.t += 0.02
    assert after.result() == "phi" and clock.t >= 0.07
    assert 0.08 <= executor.charged < 1.0
