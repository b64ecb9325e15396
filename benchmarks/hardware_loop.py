"""Does the hardware control loop keep its period?  Servo streaming through the emulated UR.

Run from the repository root: ``python benchmarks/hardware_loop.py [SCENARIO.yaml]`` (default
``scenarios/demo.yaml``).  It runs the scenario's tree on the ``ur-emulated`` backend -- the real
``ur-rtde`` client against the emulated UR controller (``robots.ur.emulator``) whose world is the
PyBullet cell, in a child process on a free 127.0.0.x address -- and measures the control loop over
the whole run.  ``--synthetic [--seconds S]`` instead streams smooth joint trajectories back and
forth through :class:`robots.ur.arm.URArm` while a runner-like loop calls ``Clock.advance(0.02)``
(the loop alone, without a tree or perception).

The last line is one JSON object:

- ``servo_gap_max_ms``: the largest wall-clock gap between two consecutive servoJ packets as the
  emulated controller received them, ms (goal <= 1.5 x ``control_period_ms``);
- ``client_servo_gap_max_ms``, ``client_servo_gap_p99_ms``: the gaps where the client sends them
  (within each motion), largest and 99th percentile, ms;
- ``control_period_ms``: the controller's RTDE period, ms (CB3: 8 ms at 125 Hz);
- ``tick_overrun_frac``: share of control periods the clock started more than one period late;
- ``servo_gap_ok``: ``servo_gap_max_ms <= 1.5 * control_period_ms``;
- ``servo_thread_realtime``: whether the client's streaming thread got ``SCHED_FIFO`` (root or
  ``CAP_SYS_NICE``; see ``robots.ur.clock``);
- ``tick_wall_max_ms``: the longest cell tick (tree tick + one period), ms (demo run only);
- ``success``, ``objects_sorted_correctly``, ``objects_total``, ``run_seconds``: the demo run's
  outcome (demo run only);
- ``motions``, ``motions_succeeded``: trajectories streamed and how many reached their goal
  (``--synthetic`` only).
"""

from __future__ import annotations

import argparse
import json
import socket
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robots.interface import JointTrajectory, MotionStatus  # noqa: E402
from robots.ur.arm import URArm  # noqa: E402
from robots.ur.clock import WallClock  # noqa: E402
from robots.ur.emulator import EmulatorProcess  # noqa: E402

RUNNER_TICK = 0.02  # s, the runner's control period in simulation
POSES = (np.array([0.0, -1.2, 1.4, -1.8, -1.57, 0.0]), np.array([0.6, -1.0, 1.1, -1.6, -1.57, 0.4]))


def free_host() -> str:
    for x in range(200, 250):
        host = f"127.0.0.{x}"
        try:
            with socket.socket() as s:
                s.bind((host, 30004))
            return host
        except OSError:
            continue
    raise RuntimeError("no free 127.0.0.x address")


def smooth(q0: np.ndarray, q1: np.ndarray, duration: float) -> JointTrajectory:
    t = np.arange(0.0, duration + RUNNER_TICK / 2, RUNNER_TICK)
    s = (1 - np.cos(np.pi * t / duration)) / 2
    sd = np.pi / (2 * duration) * np.sin(np.pi * t / duration)
    return JointTrajectory(t, q0 + s[:, None] * (q1 - q0), sd[:, None] * (q1 - q0))


def client_gaps(times: list[float]) -> list[float]:
    """Gaps between consecutive servoJ calls within each stream, s (the arm marks a servoStop with NaN)."""
    gaps = np.diff(times)
    return gaps[np.isfinite(gaps)].tolist()


def demo_run(path: str) -> dict:
    """The scenario's run on ur-emulated, with the loop's numbers."""
    from cell.cell import Cell
    from cell.scenario import load_scenario

    cell = Cell(load_scenario(path), backend="ur-emulated")
    try:
        emu, clock = cell.parts.emulator, cell.robot.clock
        emu.reset_servo_stats()
        clock.ticks = clock.overruns = 0
        cell.robot.arm.servo_times.clear()
        longest = 0.0
        while not cell.done:
            start = time.perf_counter()
            cell.tick()
            longest = max(longest, time.perf_counter() - start)
        report = cell.report()
        state = emu.state()
        gaps = client_gaps(cell.robot.arm.servo_times)
    finally:
        cell.close()
    period_ms = 1e3 * clock.period
    return {
        "servo_gap_max_ms": round(1e3 * state["servo_gap_max"], 3),
        "client_servo_gap_max_ms": round(1e3 * max(gaps), 3) if gaps else None,
        "client_servo_gap_p99_ms": round(1e3 * float(np.percentile(gaps, 99)), 3) if gaps else None,
        "control_period_ms": round(period_ms, 3),
        "tick_overrun_frac": round(clock.overrun_fraction, 5),
        "servo_gap_ok": bool(1e3 * state["servo_gap_max"] <= 1.5 * period_ms),
        "servo_thread_realtime": clock.realtime,
        "tick_wall_max_ms": round(1e3 * longest, 3),
        "servo_commands": state["servo_count"],
        "success": report["success"],
        "objects_sorted_correctly": report["objects_sorted_correctly"],
        "objects_total": report["objects_total"],
        "run_seconds": report["sim_seconds"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="scenarios/demo.yaml", help="the scenario to run (demo run)")
    parser.add_argument("--synthetic", action="store_true", help="stream synthetic trajectories instead of a run")
    parser.add_argument("--seconds", type=float, default=6.0, help="--synthetic streaming time (default 6 s)")
    args = parser.parse_args()
    if not args.synthetic:
        print(json.dumps(demo_run(args.scenario)))
        return
    emu = EmulatorProcess(free_host(), q0=POSES[0])
    try:
        clock = WallClock(1 / 125)
        arm = URArm(emu.host, clock)
        clock.ticks = clock.overruns = 0
        emu.reset_servo_stats()
        motions = succeeded = 0
        gaps: list[float] = []
        t_end = time.monotonic() + args.seconds
        while time.monotonic() < t_end:
            goal = POSES[(motions + 1) % 2]
            handle = arm.follow(smooth(arm.joint_positions(), goal, 1.5))
            arm.servo_times.clear()
            while not handle.done():
                clock.advance(RUNNER_TICK)
            gaps += client_gaps(arm.servo_times)
            motions += 1
            succeeded += handle.status is MotionStatus.SUCCEEDED
        state = emu.state()
        arm.close()
        clock.close()
    finally:
        emu.close()
    period_ms = 1e3 * clock.period
    result = {
        "servo_gap_max_ms": round(1e3 * state["servo_gap_max"], 3),
        "client_servo_gap_max_ms": round(1e3 * max(gaps), 3) if gaps else None,
        "client_servo_gap_p99_ms": round(1e3 * float(np.percentile(gaps, 99)), 3) if gaps else None,
        "control_period_ms": round(period_ms, 3),
        "tick_overrun_frac": round(clock.overrun_fraction, 5),
        "servo_gap_ok": bool(1e3 * state["servo_gap_max"] <= 1.5 * period_ms),
        "servo_thread_realtime": clock.realtime,
        "motions": motions,
        "motions_succeeded": int(succeeded),
        "servo_commands": state["servo_count"],
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
