"""The servo stream of a UR arm in a process of its own, so that it keeps the control period.

A UR controller wants a servo target every control period (8 ms on a CB3).  In the cell's process
that cannot be promised: perception, planning and the tree share one interpreter lock, and
``ur-rtde`` 1.6.5 holds that lock while it waits for the controller (``servoStop`` alone takes
6-10 ms), so a streaming thread there was measured up to 7 ms late.  :class:`ServoStreamer`
therefore starts a child process (``multiprocessing`` spawn) that owns the arm's
``RTDEControlInterface`` and its own ``RTDEReceiveInterface``, and runs nothing but the period
loop:

1. sleep until the next period boundary (the last ``spin`` seconds busy-waited);
2. take the commands the cell sent (follow a trajectory, stop, a blocking call such as ``moveJ``);
3. check the controller's health (:func:`link_problem`) and report a change to the cell;
4. send this period's ``servoJ`` target of the trajectory being followed, or, after its last
   sample, wait for the joints to settle within :data:`GOAL_TOLERANCE` and end with
   ``servoStop``; report the motion's end to the cell.

The child asks for ``SCHED_FIFO`` scheduling at ``rt_priority`` (what ``ur-rtde``'s own threads
use on a real-time kernel); without the privilege (not root, no ``CAP_SYS_NICE``) it runs at normal
priority and :meth:`ServoStreamer.stats` says so.  It writes a heartbeat into shared memory each
period, so the cell sees a wedged child (a ``ur-rtde`` call stuck on a stalled controller) within
``stale_timeout``; if the child dies (``ur-rtde`` 1.6.5 can abort its process after a dropped link)
the cell's process carries on and reports the drop.

Messages (tuples over a ``multiprocessing`` pipe), cell to child: ``("follow", id, trajectory)``,
``("request", seq, name, args)`` with name ``stop``, ``stats``, ``reset_stats``, ``close`` or a
method of ``RTDEControlInterface``; child to cell: ``("ready", realtime)``, ``("error", text)``,
``("reply", seq, ok, value)``, ``("motion", id, status, message)``, ``("health", problem)``.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from robots.interface import JointTrajectory

__all__ = ["GOAL_TOLERANCE", "RUNTIME_PLAYING", "ServoStreamSettings", "ServoStreamer", "link_problem"]

log = logging.getLogger("robots.ur")

#: A trajectory ends once every joint is this close to its final sample, rad.
GOAL_TOLERANCE = 2e-3
#: runtime_state of a playing program.
RUNTIME_PLAYING = 2


@dataclass(frozen=True)
class ServoStreamSettings:
    """How the streaming child sends servoJ targets to the controller (all times in seconds).

    Args:
        host: controller address.
        period: control period (the controller's RTDE period), s.
        frequency: RTDE frequency for the interfaces, Hz (-1: the client's default).
        lookahead_time: servoJ lookahead, s (0.03-0.2: smoother but later).
        gain: servoJ proportional gain (100-2000).
        stop_deceleration: joint deceleration of ``servoStop``, rad/s^2.
        settle_time: time allowed after the last sample to reach :data:`GOAL_TOLERANCE`, s.
        stale_timeout: RTDE data (or a child heartbeat) older than this means a stall, s.
        rt_priority: ``SCHED_FIFO`` priority of the child (1-99), or None for normal scheduling.
        spin: the last ``spin`` seconds before a boundary are busy-waited, s.
    """

    host: str
    period: float
    frequency: float = -1.0
    lookahead_time: float = 0.1
    gain: float = 300.0
    stop_deceleration: float = 10.0
    settle_time: float = 1.0
    stale_timeout: float = 0.1
    rt_priority: int | None = 40
    spin: float = 0.0005


def link_problem(receive: Any, control: Any, host: str, last_stamp: list[float], stale_timeout: float) -> str:
    """Why the controller cannot execute motions now ("" when it can).

    ``last_stamp`` is ``[rtde_timestamp, perf_counter_when_it_changed]``, updated here: a timestamp
    that has not advanced for ``stale_timeout`` seconds is a stalled controller.
    """
    if not receive.isConnected() or not control.isConnected():
        return f"connection to the UR controller {host} dropped"
    stamp, now = receive.getTimestamp(), time.perf_counter()
    if stamp != last_stamp[0]:
        last_stamp[:] = [stamp, now]
    elif now - last_stamp[1] > stale_timeout:
        return (f"UR controller {host} stalled: no RTDE data for {now - last_stamp[1]:.3f} s "
                f"(limit {stale_timeout:g} s)")
    if receive.isEmergencyStopped():
        problem = "emergency stop on the UR controller"
    elif receive.isProtectiveStopped():
        problem = "protective stop on the UR controller"
    elif receive.getRuntimeState() != RUNTIME_PLAYING:
        problem = "the RTDE control script is not running on the UR controller"
    else:
        return ""
    # ur-rtde can clear its state a moment before isConnected() turns false: name a drop as a drop
    time.sleep(0.005)
    if not receive.isConnected() or not control.isConnected():
        return f"connection to the UR controller {host} dropped"
    return problem


# ---------------------------------------------------------------------------------------------- child
class _Stream:
    """The child's state: the interfaces, the followed trajectory and the timing record."""

    def __init__(self, s: ServoStreamSettings, conn: Any, heartbeat: Any) -> None:
        from robots.ur.connection import open_control, open_receive

        self.s, self.conn, self.heartbeat = s, conn, heartbeat
        self.receive = open_receive(s.host, s.frequency)
        self.control = open_control(s.host, s.frequency)
        self.stamp = [-1.0, time.perf_counter()]
        self.problem = ""
        self.motion: tuple[int, JointTrajectory, float] | None = None  # id, trajectory, start time
        self.settle_deadline: float | None = None
        self.last_servo: float | None = None  # perf_counter of the stream's last servoJ (None: no stream)
        self.gaps: deque[float] = deque(maxlen=1 << 17)  # s between consecutive servoJ of a stream (recent)
        self.gap_max = 0.0
        self.servo_count = 0
        self.lateness_max = 0.0
        self.work_max = 0.0  # longest period's work after its boundary, s
        self.servo_call_max = 0.0  # longest servoJ call (ur-rtde waits for the controller's answer), s
        self.periods = 0
        self.overruns = 0
        self.realtime = False  # whether the period loop got SCHED_FIFO

    # -- commands from the cell
    def handle(self, message: tuple) -> bool:
        """Act on one message; False on ``close``."""
        if message[0] == "follow":
            _, motion_id, trajectory = message
            if self.motion is not None:
                self.end_motion("CANCELLED", "replaced by a new trajectory")
            self.motion, self.settle_deadline = (motion_id, trajectory, time.perf_counter()), None
            return True
        _, seq, name, args = message
        try:
            value = self.request(name, args)
        except Exception as exc:  # noqa: BLE001 -- every failure goes back to the caller
            self.conn.send(("reply", seq, False, f"{type(exc).__name__}: {exc}"))
        else:
            self.conn.send(("reply", seq, True, value))
        return name != "close"

    def request(self, name: str, args: tuple) -> Any:
        if name == "stop":
            if self.motion is not None:
                self.end_motion("CANCELLED", "stopped")
            if not self.problem:
                self.servo_stop()
            return None
        if name == "stats":
            return self.stats()
        if name == "reset_stats":
            self.gaps.clear()
            self.last_servo = None
            self.gap_max = self.lateness_max = self.work_max = self.servo_call_max = 0.0
            self.servo_count = self.periods = self.overruns = 0
            return None
        if name == "close":
            self.close()
            return None
        if name.startswith("_") or not hasattr(self.control, name):
            raise AttributeError(f"RTDEControlInterface has no method {name!r}")
        return getattr(self.control, name)(*args)

    def stats(self) -> dict:
        return {"servo_count": self.servo_count, "gap_max": self.gap_max if self.gaps else None,
                "gap_p99": float(np.percentile(self.gaps, 99)) if self.gaps else None,
                "lateness_max": self.lateness_max, "work_max": self.work_max,
                "servo_call_max": self.servo_call_max, "periods": self.periods,
                "overruns": self.overruns, "realtime": self.realtime}

    # -- the period's work
    def tick(self) -> None:
        problem = link_problem(self.receive, self.control, self.s.host, self.stamp, self.s.stale_timeout)
        if problem != self.problem:
            self.problem = problem
            self.conn.send(("health", problem))
        if self.motion is None:
            return
        if problem:
            self.end_motion("FAILED", problem)
            return
        try:
            self.stream()
        except RuntimeError as exc:  # ur-rtde raises when the link drops between the check and the command
            self.end_motion("FAILED", f"connection to the UR controller {self.s.host} dropped ({exc})")

    def stream(self) -> None:
        _, traj, t0 = self.motion
        period, now = self.s.period, time.perf_counter()
        t = now - t0
        if t <= traj.duration + period:
            q, _ = traj.sample(t + period)  # the target for the end of this period
            if self.servo_j(q) is False:
                self.end_motion("FAILED", "servoJ refused by the UR controller (script not running or stopped)")
            return
        if self.settle_deadline is None:
            self.settle_deadline = now + self.s.settle_time
        error = float(np.max(np.abs(np.asarray(self.receive.getActualQ()) - traj.positions[-1])))
        if error <= GOAL_TOLERANCE:
            self.servo_stop()
            self.end_motion("SUCCEEDED", "")
        elif now > self.settle_deadline:
            self.servo_stop()
            self.end_motion("FAILED", f"joints {error:.4f} rad from the goal {self.s.settle_time:g} s after the "
                                      "trajectory's end")
        else:
            self.servo_j(traj.positions[-1])

    def servo_j(self, q: np.ndarray) -> Any:
        s = self.s
        sent = time.perf_counter()
        ok = self.control.servoJ([float(v) for v in q], 0.0, 0.0, s.period, s.lookahead_time, s.gain)
        now = time.perf_counter()
        self.servo_call_max = max(self.servo_call_max, now - sent)
        if self.last_servo is not None:
            self.gaps.append(now - self.last_servo)
            self.gap_max = max(self.gap_max, now - self.last_servo)
        self.last_servo = now
        self.servo_count += 1
        return ok

    def servo_stop(self) -> None:
        self.control.servoStop(self.s.stop_deceleration)
        self.last_servo = None  # the stream ends here

    def end_motion(self, status: str, message: str) -> None:
        if self.motion is not None:
            self.conn.send(("motion", self.motion[0], status, message))
        self.motion = None

    def close(self) -> None:
        """servoStop and stop the script where the link allows it, then disconnect (see ``connection``)."""
        from robots.ur.connection import release

        stalled = "stalled" in self.problem
        link_ok = not (stalled or self.problem.startswith("connection"))
        if link_ok:
            try:
                self.servo_stop()
                if self.receive.getRuntimeState() == RUNTIME_PLAYING:
                    self.control.stopScript()
            except RuntimeError as exc:
                log.warning("UR arm %s: stopping at close failed: %s", self.s.host, exc)
        release(self.control, link_ok or (not stalled and not self.control.isConnected()), f"{self.s.host} control")
        release(self.receive, not stalled, f"{self.s.host} receive")


def _serve(conn: Any, settings: ServoStreamSettings, heartbeat: Any) -> None:
    """The child's main: connect, report ready, run the period loop until ``close`` or the pipe ends."""
    logging.basicConfig(level=logging.WARNING, format=f"servo[{settings.host}] %(levelname)s %(message)s")
    try:
        stream = _Stream(settings, conn, heartbeat)
    except Exception as exc:  # noqa: BLE001 -- the cell raises it with its own type
        conn.send(("error", str(exc)))
        return
    # only this thread: ur-rtde's receive threads (made above) poll their sockets, and at real-time
    # priority they would take the CPU from everything else until the kernel throttles all of them
    if settings.rt_priority is not None and hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(threading.get_native_id(), os.SCHED_FIFO, os.sched_param(settings.rt_priority))
            stream.realtime = True
        except (OSError, ValueError):
            pass
    conn.send(("ready", stream.realtime))
    period, spin = settings.period, settings.spin
    boundary = time.perf_counter()
    running = True
    try:
        while running:
            late = time.perf_counter() - boundary
            if late < -spin:
                time.sleep(-late - spin)
            while (late := time.perf_counter() - boundary) < 0:
                pass
            stream.lateness_max = max(stream.lateness_max, late)
            stream.periods += 1
            if late > period:
                stream.overruns += 1
                boundary = time.perf_counter()  # skip the missed boundaries: stale targets would jerk
            heartbeat.value = time.perf_counter()
            while running and conn.poll():
                running = stream.handle(conn.recv())
            if running:
                stream.tick()
            stream.work_max = max(stream.work_max, time.perf_counter() - boundary)
            boundary += period
    except (EOFError, BrokenPipeError):  # the cell's process went away: stop the arm and leave
        stream.close()


# ---------------------------------------------------------------------------------------------- cell side
class ServoStreamer:
    """The cell's end of the streaming child (see the module docstring).

    Args:
        settings: host, period and servo parameters.
        on_motion_end: called as ``(motion_id, status, message)`` from the receiving thread when
            the child reports that a followed trajectory ended (status SUCCEEDED, FAILED or
            CANCELLED).
        on_exit: called with the reason from the receiving thread when the child is gone (it
            crashed, was killed, or closed).
        start_timeout: longest wait for the child to connect, s.

    Raises:
        URConnectionError: the child could not connect (with the client's message) or did not
            answer within ``start_timeout``.
    """

    def __init__(self, settings: ServoStreamSettings, on_motion_end: Callable[[int, str, str], None],
                 on_exit: Callable[[str], None], start_timeout: float = 15.0) -> None:
        from robots.ur.connection import URConnectionError

        self.settings = settings
        self._on_motion_end, self._on_exit = on_motion_end, on_exit
        ctx = mp.get_context("spawn")
        self._conn, child_conn = ctx.Pipe()
        self._heartbeat = ctx.Value("d", time.perf_counter(), lock=False)
        self._process = ctx.Process(target=_serve, args=(child_conn, settings, self._heartbeat),
                                    name=f"ur-servo-{settings.host}", daemon=True)
        self._process.start()
        child_conn.close()
        self._send_lock = threading.Lock()
        self._replies: dict[int, tuple[bool, Any]] = {}
        self._replied = threading.Condition()
        self._seq = 0
        self.problem = ""
        self.exited = ""
        if not self._conn.poll(start_timeout):
            self._kill()
            raise URConnectionError(f"UR controller {settings.host}: the servo process did not connect "
                                    f"within {start_timeout:g} s")
        try:
            first = self._conn.recv()
        except EOFError:
            self._kill()
            raise URConnectionError(f"UR controller {settings.host}: the servo process exited while "
                                    "connecting") from None
        if first[0] == "error":
            self._kill()
            raise URConnectionError(first[1])
        self.realtime = bool(first[1])
        self._receiver = threading.Thread(target=self._receive, name=f"ur-servo-{settings.host}-events",
                                          daemon=True)
        self._receiver.start()

    # -- messages
    def _receive(self) -> None:
        try:
            while True:
                message = self._conn.recv()
                kind = message[0]
                if kind == "reply":
                    with self._replied:
                        self._replies[message[1]] = (message[2], message[3])
                        self._replied.notify_all()
                elif kind == "motion":
                    self._on_motion_end(message[1], message[2], message[3])
                elif kind == "health":
                    self.problem = message[1]
        except (EOFError, OSError):
            code = self._process.exitcode
            self.exited = (f"connection to the UR controller {self.settings.host} dropped "
                           f"(the servo process exited{'' if code is None else f' with code {code}'})")
            with self._replied:
                self._replied.notify_all()
            self._on_exit(self.exited)

    def _send(self, message: tuple) -> None:
        with self._send_lock:
            self._conn.send(message)

    def follow(self, motion_id: int, trajectory: JointTrajectory) -> None:
        """Start streaming ``trajectory`` at the child's next period boundary."""
        self._send(("follow", motion_id, trajectory))

    def request(self, name: str, *args: Any, timeout: float = 2.0) -> Any:
        """Run ``name`` in the child at its next period boundary and return its value.

        Raises RuntimeError with the child's message when it failed, when the child is gone, or
        after ``timeout`` seconds (a blocking ``moveJ`` needs a longer one).
        """
        if self.exited:
            raise RuntimeError(self.exited)
        with self._replied:
            self._seq += 1
            seq = self._seq
        try:
            self._send(("request", seq, name, args))
        except (OSError, ValueError) as exc:
            raise RuntimeError(f"servo process of {self.settings.host}: {exc}") from exc
        deadline = time.monotonic() + timeout
        with self._replied:
            while seq not in self._replies:
                left = deadline - time.monotonic()
                if self.exited:
                    raise RuntimeError(self.exited)
                if left <= 0:
                    raise RuntimeError(f"servo process of {self.settings.host}: no answer to {name} "
                                       f"within {timeout:g} s")
                self._replied.wait(min(left, 0.05))
            ok, value = self._replies.pop(seq)
        if not ok:
            raise RuntimeError(value)
        return value

    def link_problem(self) -> str:
        """The child's last health verdict, or why the child itself cannot be trusted ("" if fine)."""
        if self.exited or not self._process.is_alive():
            return self.exited or f"connection to the UR controller {self.settings.host} dropped (servo process gone)"
        silent = time.perf_counter() - self._heartbeat.value
        if silent > self.settings.stale_timeout + self.settings.period:
            return (f"UR controller {self.settings.host} stalled: the servo process has not completed a "
                    f"period for {silent:.3f} s (limit {self.settings.stale_timeout:g} s)")
        return self.problem

    def stats(self) -> dict:
        """The child's timing record: ``servo_count``, ``gap_max``/``gap_p99`` between consecutive
        servoJ within a stream (s), ``lateness_max`` of its period boundaries (s), ``work_max`` (the
        longest period's commands, health check and servoJ after its boundary, s), ``periods``,
        ``overruns`` and ``realtime``."""
        return self.request("stats")

    def close(self, timeout: float = 3.0) -> None:
        """Ask the child to stop the arm and disconnect, then end it (idempotent)."""
        if self._process.is_alive() and not self.exited:
            try:
                self.request("close", timeout=timeout)
            except RuntimeError as exc:
                log.warning("servo process of %s: close: %s", self.settings.host, exc)
        self._process.join(timeout)
        self._kill()

    def _kill(self) -> None:
        if self._process.is_alive():
            self._process.kill()
            self._process.join(2.0)
        self._conn.close()
