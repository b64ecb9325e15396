"""The UR arm over ``ur-rtde``: measured state from RTDE, trajectories streamed with servoJ.

:class:`URArm` implements :class:`robots.interface.Arm`.  ``follow`` returns at once; the
trajectory is streamed by a :class:`~robots.ur.streamer.ServoStreamer`, a child process that owns
the arm's ``RTDEControlInterface`` and sends one ``servoJ`` target per control period (``time`` =
one period, so the controller interpolates between two targets) whatever the cell's process is
doing.  After the last sample the child waits for the joints to settle within
:data:`GOAL_TOLERANCE` (or fails after ``settle_time``), then ends servoing with ``servoStop``.
The cell's process keeps an ``RTDEReceiveInterface`` of its own for the measured state.

Failure detection, checked by the child every period before any command (so no handle waits for
ever), and by :meth:`URArm.health` before every new motion:

- protective stop / emergency stop: ``safety_status_bits`` bits 2 / 7 (RTDEReceiveInterface);
- the control script stopped: ``runtime_state`` != PLAYING;
- the connection dropped: either interface reports not connected, or the child exited;
- the controller stalled: the RTDE ``timestamp`` has not advanced for ``stale_timeout`` seconds, or
  the child has not completed a period for that long.

Any of these ends the running motion FAILED with the reason; nothing restarts by itself.
:meth:`URArm.recover_protective_stop` is the explicit recovery (dashboard ``unlock protective
stop``, ``close safety popup``, script re-upload).
"""

from __future__ import annotations

import itertools
import logging
import socket
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from robots.interface import JointTrajectory, MotionStatus
from robots.motion import DeviceMotion
from robots.ur.clock import WallClock
from robots.ur.connection import open_receive, release
from robots.ur.streamer import GOAL_TOLERANCE, RUNTIME_PLAYING, ServoStreamer, ServoStreamSettings

__all__ = ["GOAL_TOLERANCE", "URArm", "URArmError", "dashboard_command"]

log = logging.getLogger("robots.ur")

#: The UR5's joints, base to wrist (the simulated arm's names).
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
              "wrist_3_joint")
#: Largest distance between the measured joints and a trajectory's first sample with the arm at
#: rest, rad; more would make servoJ jump.  While the arm moves -- a blended handoff starts where the
#: trajectory before was commanded at its via point, and a trajectory that starts where the one
#: before just stopped finds the arm still closing in on that command -- servoJ's tracking lags the
#: command by about the speed times the lookahead, so the first sample may be that much farther (the
#: faster of the trajectory's start and the measured joints), at most twice START_TOLERANCE in all.
START_TOLERANCE = 0.05


def start_tolerance(trajectory: JointTrajectory, lookahead_time: float,
                    measured_velocities: np.ndarray | None = None) -> float:
    """How far (rad) ``trajectory``'s first sample may lie from the measured joints: START_TOLERANCE,
    plus the fastest joint speed (of its start, or of the arm now: ``measured_velocities``, rad/s)
    times ``lookahead_time`` (s), at most 2 * START_TOLERANCE."""
    speed = float(np.max(np.abs(trajectory.velocities[0])))
    if measured_velocities is not None:
        speed = max(speed, float(np.max(np.abs(measured_velocities))))
    return START_TOLERANCE + min(speed * lookahead_time, START_TOLERANCE)


class URArmError(RuntimeError):
    """A UR arm operation failed (one line with the controller's answer)."""


def dashboard_command(host: str, command: str, timeout: float = 2.0, port: int = 29999) -> str:
    """Send one dashboard command and return the answer line (the welcome line is skipped)."""
    with socket.create_connection((host, port), timeout=timeout) as s:
        f = s.makefile("rwb", buffering=0)
        f.readline()
        f.write(command.encode() + b"\n")
        answer = f.readline()
    if not answer:
        raise URArmError(f"dashboard {host}: no answer to {command!r}")
    return answer.decode(errors="replace").strip()


class URArm:
    """A UR arm as :class:`robots.interface.Arm`.

    Args:
        host: controller address.
        clock: the cell's wall clock; its period is the servo stream's (the controller's RTDE period).
        lookahead_time: servoJ lookahead, s (0.03-0.2: smoother but later).
        gain: servoJ proportional gain (100-2000).
        stop_deceleration: joint deceleration of :meth:`stop`, rad/s^2.
        settle_time: time allowed after the last sample to reach :data:`GOAL_TOLERANCE`, s.
        stale_timeout: RTDE data older than this means a stalled controller, s.
        frequency: RTDE frequency, Hz (-1: the client's default, 125 on CB3, 500 on e-Series).
        rt_priority: ``SCHED_FIFO`` priority of the streaming process, or None (see ``robots.ur.streamer``).
    """

    def __init__(self, host: str, clock: WallClock, lookahead_time: float = 0.1, gain: float = 300.0,
                 stop_deceleration: float = 10.0, settle_time: float = 1.0, stale_timeout: float = 0.1,
                 frequency: float = -1.0, rt_priority: int | None = 40) -> None:
        self.host, self.clock = host, clock
        self.stop_deceleration = stop_deceleration
        self.lookahead_time = lookahead_time
        self.receive: Any = open_receive(host, frequency)
        self._lock = threading.Lock()
        self._motion: DeviceMotion | None = None
        self._motion_id = 0
        self._ids = itertools.count(1)
        self.fault = ""
        settings = ServoStreamSettings(host, clock.period, frequency, lookahead_time, gain, stop_deceleration,
                                  settle_time, stale_timeout, rt_priority)
        try:
            self.streamer: ServoStreamer | None = ServoStreamer(settings, self._motion_ended, self._streamer_gone)
        except BaseException:
            release(self.receive, True, f"{host} receive")
            raise

    # ------------------------------------------------------------------ state
    @property
    def joint_names(self) -> tuple[str, ...]:
        return UR5_JOINTS

    def joint_positions(self) -> np.ndarray:
        return np.array(self.receive.getActualQ())

    def joint_velocities(self) -> np.ndarray:
        return np.array(self.receive.getActualQd())

    def health(self) -> str:
        """Why the controller cannot execute motions now ("" when it can)."""
        if self.streamer is None:
            return f"the UR arm {self.host} was closed"
        if not self.receive.isConnected():
            return f"connection to the UR controller {self.host} dropped"
        return self.streamer.link_problem()

    # ------------------------------------------------------------------ motion
    def follow(self, trajectory: JointTrajectory) -> DeviceMotion:
        with self._lock:
            if self._motion is not None and not self._motion.done():
                self._motion.finish(MotionStatus.CANCELLED, "replaced by a new trajectory")
            motion = DeviceMotion(on_cancel=self.stop)
            self._motion, self._motion_id = motion, next(self._ids)
            problem = self.health()
            if problem:
                motion.finish(MotionStatus.FAILED, problem)
                return motion
            start_error = float(np.max(np.abs(trajectory.positions[0] - self.joint_positions())))
            limit = start_tolerance(trajectory, self.lookahead_time, self.joint_velocities())
            if start_error > limit:
                motion.finish(MotionStatus.FAILED, f"trajectory starts {start_error:.3f} rad from the measured "
                                                   f"joints (limit {limit:.3f} rad); servoJ would jump")
                return motion
            try:
                self.streamer.follow(self._motion_id, trajectory)
            except (OSError, ValueError) as exc:
                motion.finish(MotionStatus.FAILED, f"connection to the UR controller {self.host} dropped ({exc})")
            return motion

    def _motion_ended(self, motion_id: int, status: str, message: str) -> None:
        """The streamer's report (its receiving thread): finish the handle it belongs to."""
        with self._lock:
            if motion_id != self._motion_id or self._motion is None or self._motion.done():
                return
            self._motion.finish(MotionStatus[status], message)
            if status == "FAILED":
                self.fault = message
                log.error("UR arm %s: %s", self.host, message)

    def _streamer_gone(self, reason: str) -> None:
        """The streaming process is gone: whatever was running cannot end well."""
        with self._lock:
            if self._motion is not None and not self._motion.done():
                self._motion.finish(MotionStatus.FAILED, reason)
                self.fault = reason
                log.error("UR arm %s: %s", self.host, reason)

    def stop(self) -> None:
        """Stop servoing and hold: ``servoStop`` with :attr:`stop_deceleration` (returns once it is sent)."""
        with self._lock:
            if self._motion is not None and not self._motion.done():
                self._motion.finish(MotionStatus.CANCELLED, "stopped")
            self._motion_id = next(self._ids)  # a late report of the stopped motion finds no handle
        if self.streamer is not None and not self.health():
            try:
                self.streamer.request("stop")
            except RuntimeError as exc:  # the link dropped just now: nothing more to stop through it
                log.error("UR arm %s: servoStop failed: %s", self.host, exc)

    def move_joints(self, q: np.ndarray, speed: float = 1.05, acceleration: float = 1.4,
                    timeout: float = 30.0) -> None:
        """A blocking ``moveJ`` (set-up moves outside a tree run); URArmError if the controller refuses."""
        if problem := self.health():
            raise URArmError(problem)
        try:
            ok = self.streamer.request("moveJ", list(map(float, q)), speed, acceleration, timeout=timeout)
        except RuntimeError as exc:
            raise URArmError(f"moveJ on the UR controller {self.host}: {exc}") from exc
        if not ok:
            raise URArmError(f"moveJ refused by the UR controller {self.host}: {self.health() or 'unknown reason'}")

    def command(self, name: str, *args: Any, timeout: float = 30.0) -> Any:
        """Call ``RTDEControlInterface.name(*args)`` in the streaming process and return its answer
        (for commands this class does not wrap; RuntimeError with the client's message)."""
        if self.streamer is None:
            raise RuntimeError(f"the UR arm {self.host} was closed")
        return self.streamer.request(name, *args, timeout=timeout)

    def servo_stats(self) -> dict:
        """The streaming process's timing record (see :meth:`ServoStreamer.stats`)."""
        return self.streamer.stats()

    def reset_servo_stats(self) -> None:
        self.streamer.request("reset_stats")

    # ------------------------------------------------------------------ recovery and shutdown
    def recover_protective_stop(self, command: Callable[[str, str], str] = dashboard_command) -> None:
        """Unlock a protective stop, close the popup and upload the control script again.

        Never called automatically: the cause of a protective stop must be understood first.  Raises
        URArmError with the dashboard's answer (a real controller refuses within 5 s of the stop).
        """
        answer = command(self.host, "unlock protective stop")
        if answer != "Protective stop releasing":
            raise URArmError(f"dashboard refused 'unlock protective stop': {answer}")
        command(self.host, "close safety popup")
        try:
            uploaded = self.streamer.request("reuploadScript", timeout=5.0)
        except RuntimeError as exc:
            raise URArmError(f"re-uploading the control script to {self.host} failed: {exc}") from exc
        if not uploaded:
            raise URArmError(f"re-uploading the control script to {self.host} failed")
        deadline = time.monotonic() + 2.0
        while self.receive.getRuntimeState() != RUNTIME_PLAYING or self.health():
            if time.monotonic() > deadline:
                raise URArmError(f"control script on {self.host} not running 2 s after the re-upload: "
                                 f"{self.health() or 'runtime state not PLAYING'}")
            time.sleep(0.01)
        self.fault = ""

    def close(self) -> None:
        """Stop servoing and disconnect (an interface on a dropped or stalled link is left alone)."""
        if self.streamer is None:
            return
        stalled = "stalled" in self.health()
        streamer, self.streamer = self.streamer, None
        streamer.close()
        release(self.receive, not stalled, f"{self.host} receive")
        self.receive = None
