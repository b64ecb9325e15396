"""Does a tick stay within the control period while heavy work runs on the thread executor?

Run from the repository root: ``python benchmarks/tick_budget.py [SCENARIO] [--seed N]``
(default ``scenarios/demo.yaml``).  It runs the scenario in simulation with
:class:`skills.executor.ThreadExecutor` (what a hardware backend uses), so capture, affordance,
Φ, the push policy, the grasp maps and the arm-motion planning run on worker threads, and measures
the wall time of every tree tick (``BehaviourTree.tick``, the part of a runner's period the tree
takes; the simulator's physics step after it is not the tree's).  The run is paced in real time
(one tick per control period of wall time, as on hardware; ``--unpaced``: as fast as the
simulator goes).  It is not deterministic (a job finishes after however many ticks its wall time
spans) and takes more simulated time per operation than the inline run, which does each job
inside one tick.

The last line is one JSON object:

- ``tick_max_ms``, ``tick_p99_ms``, ``tick_median_ms``: tree tick wall times, ms;
- ``control_period_ms``: the robot's control period, ms;
- ``tick_overrun_frac``: share of ticks longer than one control period;
- ``tick_max_ms_by_job``: the longest tick while each kind of job was in flight ("none": no job),
  which shows what stalls a tick (in simulation PyBullet's ``getCameraImage`` holds the GIL for
  its whole render, so ticks overlapping a ``Capture`` wait for it; a hardware camera's
  ``wait_for_frames`` releases it);
- ``tick_max_ms_without_capture``, ``tick_p99_ms_without_capture``: the same over the ticks while no
  capture was in flight;
- ``ticks``, ``jobs``: counts; ``success``, ``operations``, ``sim_seconds``: the run's outcome;
- ``inline_tick_max_ms``, ``inline_tick_p99_ms``, ``inline_tick_overrun_frac``, ``inline_success``:
  the same run on the inline executor (the work done inside the ticks), for comparison
  (``--no-baseline`` skips it).

Numbers from a loaded shared machine include the ticking thread being descheduled (a tick with no
job in flight, ``"none"``, shows how much).
"""

from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from cell.cell import Cell
from skills.executor import Executor, InlineExecutor, JobHandle, ThreadExecutor

ROOT = Path(__file__).resolve().parents[1]


class CountingExecutor(ThreadExecutor):
    """A :class:`ThreadExecutor` that counts its jobs."""

    def __init__(self) -> None:
        super().__init__()
        self.jobs = 0

    def submit(self, job, name: str = "job") -> JobHandle:
        self.jobs += 1
        return super().submit(job, name)


def kind(name: str) -> str:
    """A job's kind: the behaviour's name, or "plan" for every arm-motion plan."""
    return "plan" if name.startswith("plan ") else name


def run_paced(cell: Cell) -> dict:
    """Run ``cell`` in real time: each tick starts one control period of wall time after the one
    before (sleeping in between), as a hardware clock paces the runner, so that a job spans as
    many ticks as it would on a real cell (unpaced, the simulation runs some 30 times faster than
    real time and every job costs 30 times its wall time in simulated time)."""
    period = cell.robot.control_period
    next_tick = time.perf_counter()
    while not cell.done:
        cell.tick()
        next_tick = max(next_tick + period, time.perf_counter() - period)  # late: no catching up
        time.sleep(max(0.0, next_tick - time.perf_counter()))
    return cell.report()


class Measurement:
    """Tree tick wall times of one run of a scenario on ``executor`` and what was in flight."""

    def __init__(self, scenario: str, seed: int | None, executor: Executor, paced: bool = False) -> None:
        self.durations: list[float] = []
        self.by_job: dict[str, float] = defaultdict(float)
        self.capturing: list[bool] = []  # per tick: a capture was in flight
        running = executor.running if isinstance(executor, ThreadExecutor) else list
        cell = Cell.from_scenario(scenario, seed=seed, executor=executor)
        started, in_flight = [0.0], [[]]

        def before(_tree) -> None:
            in_flight[0] = running()
            started[0] = time.perf_counter()

        def after(_tree) -> None:
            dt = time.perf_counter() - started[0]
            self.durations.append(dt)
            kinds = {kind(n) for n in in_flight[0] + running()} or {"none"}
            self.capturing.append("Capture" in kinds)
            for name in kinds:
                self.by_job[name] = max(self.by_job[name], dt)

        cell.tree.add_pre_tick_handler(before)
        cell.tree.add_post_tick_handler(after)
        try:
            self.report = run_paced(cell) if paced else cell.run()
        finally:
            cell.close()
        self.period = cell.robot.control_period
        self.ticks = np.array(self.durations)

    def stats(self, ticks: np.ndarray | None = None) -> tuple[float, float, float]:
        """Max and p99 (ms) of ``ticks`` (default all), and their share over one control period."""
        ticks = self.ticks if ticks is None else ticks
        if ticks.size == 0:
            return float("nan"), float("nan"), float("nan")
        return (round(float(ticks.max()) * 1e3, 2), round(float(np.percentile(ticks, 99)) * 1e3, 2),
                round(float((ticks > self.period).mean()), 5))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios" / "demo.yaml"))
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--unpaced", action="store_true", help="run the thread-executor run as fast as the simulator "
                        "goes (default: in real time, one tick per control period)")
    parser.add_argument("--no-baseline", action="store_true", help="skip the inline run (the ticks doing the work)")
    args = parser.parse_args()
    executor = CountingExecutor()
    run = Measurement(args.scenario, args.seed, executor, paced=not args.unpaced)
    tick_max, tick_p99, overrun = run.stats()
    no_capture_max, no_capture_p99, _ = run.stats(run.ticks[~np.array(run.capturing, bool)])
    result = {
        "tick_max_ms": tick_max,
        "tick_p99_ms": tick_p99,
        "tick_median_ms": round(float(np.median(run.ticks)) * 1e3, 3),
        "control_period_ms": round(run.period * 1e3, 2),
        "tick_overrun_frac": overrun,
        "tick_max_ms_by_job": {k: round(v * 1e3, 2) for k, v in sorted(run.by_job.items())},
        "tick_max_ms_without_capture": no_capture_max,
        "tick_p99_ms_without_capture": no_capture_p99,
        "ticks": int(run.ticks.size),
        "jobs": executor.jobs,
        "success": bool(run.report["success"]),
        "operations": run.report["operations"],
        "sim_seconds": run.report["sim_seconds"],
    }
    if not args.no_baseline:
        inline = Measurement(args.scenario, args.seed, InlineExecutor())
        result["inline_tick_max_ms"], result["inline_tick_p99_ms"], result["inline_tick_overrun_frac"] = inline.stats()
        result["inline_success"] = bool(inline.report["success"])
    print(json.dumps(result))


if __name__ == "__main__":
    main()
