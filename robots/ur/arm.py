"""The UR arm over ``ur-rtde``: measured state from RTDE, trajectories streamed with servoJ.

:class:`URArm` implements :class:`robots.interface.Arm`.  ``follow`` returns at once; the motion
progresses at every control period of the :class:`~robots.ur.clock.WallClock`, in the clock's
streaming thread (whatever the runner's tick is doing), where the arm checks the controller's
health and sends the trajectory's sample for that instant with ``servoJ`` (``time`` = one period,
so the controller interpolates between two targets).  After the last sample the arm waits for the
joints to settle within :data:`GOAL_TOLERANCE` (or fails after ``settle_time``), then ends servoing
with ``servoStop``.

Failure detection, checked every period before any command (so no handle waits for ever):

- protective stop / emergency stop: ``safety_status_bits`` bits 2 / 7 (RTDEReceiveInterface);
- the control script stopped: ``runtime_state`` != PLAYING;
- the connection dropped: either interface reports not connected;
- the controller stalled: the RTDE ``timestamp`` has not advanced for ``stale_timeout`` seconds.

Any of these ends the running motion FAILED with the reason; nothing restarts by itself.
:meth:`URArm.recover_protective_stop` is the explicit recovery (dashboard ``unlock protective
stop``, ``close safety popup``, script re-upload).
"""

from __future__ import annotations

import logging
import socket
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from robots.interface import JointTrajectory, MotionStatus
from robots.motion import DeviceMotion
from robots.ur.clock import WallClock
from robots.ur.connection import open_control, open_receive, release

__all__ = ["GOAL_TOLERANCE", "URArm", "URArmError", "dashboard_command"]

log = logging.getLogger("robots.ur")

#: The UR5's joints, base to wrist (the simulated arm's names).
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
              "wrist_3_joint")
#: A trajectory ends once every joint is this close to its final sample, rad.
GOAL_TOLERANCE = 2e-3
#: runtime_state of a playing program.
RUNTIME_PLAYING = 2
#: Largest distance between the measured joints and a trajectory's first sample, rad; more would
#: make servoJ jump.
START_TOLERANCE = 0.05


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
        clock: the cell's wall clock; its period should be the controller's RTDE period.
        lookahead_time: servoJ lookahead, s (0.03-0.2: smoother but later).
        gain: servoJ proportional gain (100-2000).
        stop_deceleration: joint deceleration of :meth:`stop`, rad/s^2.
        settle_time: time allowed after the last sample to reach :data:`GOAL_TOLERANCE`, s.
        stale_timeout: RTDE data older than this means a stalled controller, s.
        frequency: RTDE frequency, Hz (-1: the client's default, 125 on CB3, 500 on e-Series).
    """

    def __init__(self, host: str, clock: WallClock, lookahead_time: float = 0.1, gain: float = 300.0,
                 stop_deceleration: float = 10.0, settle_time: float = 1.0, stale_timeout: float = 0.1,
                 frequency: float = -1.0) -> None:
        self.host, self.clock = host, clock
        self.lookahead_time, self.gain = lookahead_time, gain
        self.stop_deceleration, self.settle_time, self.stale_timeout = stop_deceleration, settle_time, stale_timeout
        self.frequency = frequency
        self.receive: Any = open_receive(host, frequency)
        try:
            self.control: Any = open_control(host, frequency)
        except BaseException:
            release(self.receive, True, f"{host} receive")
            raise
        self._motion: DeviceMotion | None = None
        self._trajectory: JointTrajectory | None = None
        self._t0 = 0.0
        self._settle_deadline: float | None = None
        self._last_stamp = (-1.0, time.perf_counter())
        #: perf_counter() of every servoJ sent, s; NaN where a stream ended (servoStop).
        self.servo_times: list[float] = []
        self.fault = ""
        clock.on_tick(self._tick)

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
        r = self.receive
        if not r.isConnected() or not self.control.isConnected():
            return f"connection to the UR controller {self.host} dropped"
        stamp = r.getTimestamp()
        now = time.perf_counter()
        if stamp != self._last_stamp[0]:
            self._last_stamp = (stamp, now)
        elif now - self._last_stamp[1] > self.stale_timeout:
            return (f"UR controller {self.host} stalled: no RTDE data for {now - self._last_stamp[1]:.3f} s "
                    f"(limit {self.stale_timeout:g} s)")
        if r.isEmergencyStopped():
            problem = "emergency stop on the UR controller"
        elif r.isProtectiveStopped():
            problem = "protective stop on the UR controller"
        elif r.getRuntimeState() != RUNTIME_PLAYING:
            problem = "the RTDE control script is not running on the UR controller"
        else:
            return ""
        # ur-rtde can clear its state a moment before isConnected() turns false: name a drop as a drop
        time.sleep(0.005)
        if not r.isConnected() or not self.control.isConnected():
            return f"connection to the UR controller {self.host} dropped"
        return problem

    # ------------------------------------------------------------------ motion
    def follow(self, trajectory: JointTrajectory) -> DeviceMotion:
        with self.clock.lock:  # never between two servo commands of the clock's thread
            return self._follow(trajectory)

    def _follow(self, trajectory: JointTrajectory) -> DeviceMotion:
        if self._motion is not None and not self._motion.done():
            self._motion.finish(MotionStatus.CANCELLED, "replaced by a new trajectory")
        motion = DeviceMotion(on_cancel=self.stop)
        self._motion, self._trajectory, self._settle_deadline = motion, trajectory, None
        problem = self.health()
        if problem:
            motion.finish(MotionStatus.FAILED, problem)
            return motion
        start_error = float(np.max(np.abs(trajectory.positions[0] - self.joint_positions())))
        if start_error > START_TOLERANCE:
            motion.finish(MotionStatus.FAILED, f"trajectory starts {start_error:.3f} rad from the measured joints "
                                               f"(limit {START_TOLERANCE} rad); servoJ would jump")
            return motion
        self._t0 = self.clock.now()
        return motion

    def stop(self) -> None:
        """Stop servoing and hold: ``servoStop`` with :attr:`stop_deceleration`."""
        with self.clock.lock:
            self._stop()

    def _stop(self) -> None:
        if self._motion is not None and not self._motion.done():
            self._motion.finish(MotionStatus.CANCELLED, "stopped")
        self._trajectory = None
        if not self.health():
            try:
                self._servo_stop()
            except RuntimeError as exc:  # the link dropped just now: nothing more to stop through it
                log.error("UR arm %s: servoStop failed: %s", self.host, exc)

    def _servo_stop(self) -> None:
        self.control.servoStop(self.stop_deceleration)
        self.servo_times.append(float("nan"))

    def _fail(self, message: str) -> None:
        self.fault = message
        if self._motion is not None:
            self._motion.finish(MotionStatus.FAILED, message)
        self._trajectory = None
        log.error("UR arm %s: %s", self.host, message)

    def _tick(self, now: float) -> None:
        if self._trajectory is None or self._motion is None or self._motion.done():
            return
        problem = self.health()
        if problem:
            self._fail(problem)
            return
        try:
            self._stream(now)
        except RuntimeError as exc:  # ur-rtde raises when the link drops between health() and the command
            self._fail(f"connection to the UR controller {self.host} dropped ({exc})")

    def _stream(self, now: float) -> None:
        """Send this period's command of the followed trajectory (servoJ, or servoStop at its end)."""
        traj = self._trajectory
        t = now - self._t0
        if t <= traj.duration + self.clock.period:
            q, _ = traj.sample(t + self.clock.period)  # the target for the end of this period
            ok = self.control.servoJ(q.tolist(), 0.0, 0.0, self.clock.period, self.lookahead_time, self.gain)
            self.servo_times.append(time.perf_counter())
            if ok is False:
                self._fail("servoJ refused by the UR controller (script not running or stopped)")
            return
        if self._settle_deadline is None:
            self._settle_deadline = now + self.settle_time
        error = float(np.max(np.abs(self.joint_positions() - traj.positions[-1])))
        if error <= GOAL_TOLERANCE:
            self._servo_stop()
            self._trajectory = None
            self._motion.finish(MotionStatus.SUCCEEDED)
        elif now > self._settle_deadline:
            self._servo_stop()
            self._fail(f"joints {error:.4f} rad from the goal {self.settle_time:g} s after the trajectory's end")
        else:
            q = traj.positions[-1]
            self.control.servoJ(q.tolist(), 0.0, 0.0, self.clock.period, self.lookahead_time, self.gain)
            self.servo_times.append(time.perf_counter())

    def move_joints(self, q: np.ndarray, speed: float = 1.05, acceleration: float = 1.4) -> None:
        """A blocking ``moveJ`` (set-up moves outside a tree run); URArmError if the controller refuses."""
        if problem := self.health():
            raise URArmError(problem)
        if not self.control.moveJ(list(map(float, q)), speed, acceleration):
            raise URArmError(f"moveJ refused by the UR controller {self.host}: {self.health() or 'unknown reason'}")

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
        if not self.control.reuploadScript():
            raise URArmError(f"re-uploading the control script to {self.host} failed")
        deadline = time.monotonic() + 2.0
        while self.receive.getRuntimeState() != RUNTIME_PLAYING:
            if time.monotonic() > deadline:
                raise URArmError(f"control script on {self.host} not running 2 s after the re-upload")
            time.sleep(0.01)
        with self.clock.lock:
            self.fault = ""

    def close(self) -> None:
        """Stop servoing and disconnect (an interface on a dropped or stalled link is left alone)."""
        if self.control is None:
            return
        self.clock.remove(self._tick)
        problem = self.health()
        stalled = "stalled" in problem
        link_ok = not (stalled or problem.startswith("connection"))
        if link_ok:
            try:
                self.control.servoStop(self.stop_deceleration)
                if self.receive.getRuntimeState() == RUNTIME_PLAYING:
                    self.control.stopScript()
            except RuntimeError as exc:
                log.warning("UR arm %s: stopping at close failed: %s", self.host, exc)
        release(self.control, link_ok or (not stalled and not self.control.isConnected()), f"{self.host} control")
        release(self.receive, not stalled, f"{self.host} receive")
        self.control = self.receive = None
