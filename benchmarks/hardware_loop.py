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
- ``client_servo_gap_max_ms``, ``client_servo_gap_p99_ms``: the gaps where the client's streaming
  process (``robots.ur.streamer``) sends them (within each motion), largest and 99th percentile, ms;
- ``servo_lateness_max_ms``, ``servo_overrun_frac``: how late that process woke at its period
  boundaries (largest, ms), its longest period's work (commands, health check, servoJ; ms) and
  the share of periods it started more than a period late;
- ``servo_process_realtime``: whether it got ``SCHED_FIFO`` (root or ``CAP_SYS_NICE``);
- ``emulator_loop_late_max_ms``: how late the emulated controller's own control loop (Python and
  PyBullet physics in its process) ran at worst; ur-rtde's ``servoJ`` waits for the controller's
  answer to the previous command, so a late emulator delays the client's next command too (a real
  controller's loop is hard real-time; demo run only);
- ``bare_loop_lateness_max_ms``: the largest wake-up lateness of a bare period loop at the same
  priority run beside the demo (the machine's own floor: on a loaded virtual machine the host can
  hold a vCPU for 10-20 ms, and nothing in the guest is more punctual than that; demo run only);
- ``control_period_ms``: the controller's RTDE period, ms (CB3: 8 ms at 125 Hz);
- ``tick_overrun_frac``: share of control periods the cell process's device clock (the hand's
  polls, ``robots.ur.clock``) started more than one period late;
- ``servo_gap_ok``: ``servo_gap_max_ms <= 1.5 * control_period_ms``;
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
import subprocess
import sys
import time

import numpy as np

from robots.interface import JointTrajectory, MotionStatus
from robots.ur.arm import URArm
from robots.ur.clock import WallClock
from robots.ur.emulator import EmulatorProcess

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


#: A bare period loop at the streaming process's priority, run beside the benchmark: how late this
#: machine wakes a real-time process with nothing to do (a virtual machine's host can hold a vCPU
#: for tens of milliseconds, and no program in the guest can be more punctual than this).
BARE_LOOP = """
import os, select, sys, time
try:
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(40))
except OSError:
    pass
period, boundary, worst = float(sys.argv[1]), time.perf_counter(), 0.0
while not select.select([sys.stdin], [], [], 0)[0]:
    late = time.perf_counter() - boundary
    if late < -0.0005:
        time.sleep(-late - 0.0005)
    while (late := time.perf_counter() - boundary) < 0:
        pass
    worst = max(worst, late)
    boundary = max(boundary + period, time.perf_counter() - period)
print(worst)
"""


class BareLoop:
    """:data:`BARE_LOOP` in a child process from construction to :meth:`worst_ms`."""

    def __init__(self, period: float) -> None:
        self._proc = subprocess.Popen([sys.executable, "-c", BARE_LOOP, str(period)], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, text=True)

    def worst_ms(self) -> float:
        """Stop the loop; its largest wake-up lateness, ms."""
        out, _ = self._proc.communicate("stop\n", timeout=10)
        return round(1e3 * float(out.strip()), 3)


def client_figures(stats: dict) -> dict:
    """The streaming process's own record (see ``robots.ur.streamer.ServoStreamer.stats``), in ms."""
    def ms(seconds: float | None) -> float | None:
        return None if seconds is None else round(1e3 * seconds, 3)

    return {"client_servo_gap_max_ms": ms(stats["gap_max"]), "client_servo_gap_p99_ms": ms(stats["gap_p99"]),
            "servo_lateness_max_ms": ms(stats["lateness_max"]), "servo_work_max_ms": ms(stats["work_max"]),
            "servo_call_max_ms": ms(stats["servo_call_max"]),
            "servo_overrun_frac":
            round(stats["overruns"] / max(stats["periods"], 1), 5), "servo_process_realtime": stats["realtime"]}


def demo_run(path: str) -> dict:
    """The scenario's run on ur-emulated, with the loop's numbers."""
    from cell.cell import Cell
    from cell.scenario import load_scenario

    cell = Cell.from_scenario(load_scenario(path), backend="ur-emulated")
    bare = BareLoop(cell.robot.clock.period)
    try:
        emu, clock = cell.parts.emulator, cell.robot.clock
        emu.reset_servo_stats()
        clock.ticks = clock.overruns = 0
        cell.robot.arm.reset_servo_stats()
        longest = 0.0
        while not cell.done:
            start = time.perf_counter()
            cell.tick()
            longest = max(longest, time.perf_counter() - start)
        report = cell.report()
        state = emu.state()
        client = cell.robot.arm.servo_stats()
    finally:
        cell.close()
        bare_ms = bare.worst_ms()
    period_ms = 1e3 * clock.period
    return {
        "servo_gap_max_ms": round(1e3 * state["servo_gap_max"], 3),
        **client_figures(client),
        "bare_loop_lateness_max_ms": bare_ms,
        "emulator_loop_late_max_ms": round(1e3 * state["max_late"], 3),
        "control_period_ms": round(period_ms, 3),
        "tick_overrun_frac": round(clock.overrun_fraction, 5),
        "servo_gap_ok": bool(1e3 * state["servo_gap_max"] <= 1.5 * period_ms),
        "tick_wall_max_ms": round(1e3 * longest, 3),
        "servo_commands": state["servo_count"],
        "success": report["success"],
        "objects_sorted_correctly": report["objects_sorted_correctly"],
        "objects_total": report["objects_total"],
        "run_seconds": report["clock_seconds"],  # the robot clock (wall time): sim_seconds is null there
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
        arm.reset_servo_stats()
        t_end = time.monotonic() + args.seconds
        while time.monotonic() < t_end:
            goal = POSES[(motions + 1) % 2]
            handle = arm.follow(smooth(arm.joint_positions(), goal, 1.5))
            while not handle.done():
                clock.advance(RUNNER_TICK)
            motions += 1
            succeeded += handle.status is MotionStatus.SUCCEEDED
        state = emu.state()
        client = arm.servo_stats()
        arm.close()
        clock.close()
    finally:
        emu.close()
    period_ms = 1e3 * clock.period
    result = {
        "servo_gap_max_ms": round(1e3 * state["servo_gap_max"], 3),
        **client_figures(client),
        "control_period_ms": round(period_ms, 3),
        "tick_overrun_frac": round(clock.overrun_fraction, 5),
        "servo_gap_ok": bool(1e3 * state["servo_gap_max"] <= 1.5 * period_ms),
        "motions": motions,
        "motions_succeeded": int(succeeded),
        "servo_commands": state["servo_count"],
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
