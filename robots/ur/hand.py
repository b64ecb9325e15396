"""The composite hand on a UR controller's I/O: valves on digital outputs, switches on inputs, fingers on a driver.

:class:`URHand` implements :class:`robots.interface.Hand` for real wiring described by an
:class:`~robots.ur.io_map.IOMap`:

- vacuum: the valve output; a *seal* is the vacuum switch closing within ``seal_timeout`` seconds
  of opening the valve.  Hardware cannot tell why a seal did not form, so a refused attempt is
  reported as LEAK with the measured time, and a switch that opens while the valve is on as a
  lost seal (LEAK);
- push rod: a pneumatic cylinder on one 5/2 valve output with an end switch at each end.
  ``move_rod`` drives it to the end nearer the requested extension; it SUCCEEDS at the end switch,
  ends BLOCKED when the rod left its start position but did not reach the far end switch within
  ``rod_timeout`` (the cup met a surface), FAILED if it never left (no air).  Between the switches
  the extension is estimated from the time since the valve switched over ``rod_stroke_time``;
- fingers: any :class:`~robots.ur.gripper.FingerDriver` (a Robotiq 2F over its URCap socket by
  default); a move that stops on an object ends BLOCKED, the normal end of a grasp.

All motion progresses in the clock's tick callbacks (its streaming thread), like the arm's; the
commands take the clock's lock, so they never interleave with a tick.  Nothing here blocks.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

from robots.interface import HandGeometry, MotionStatus, SuctionAttempt, SuctionOutcome
from robots.motion import DeviceMotion
from robots.ur.clock import WallClock
from robots.ur.gripper import FingerDriver, FingerState, GripperError
from robots.ur.io_map import DigitalSignal, IOMap

__all__ = ["URHand"]

log = logging.getLogger("robots.ur")


class URHand:
    """The composite hand as :class:`robots.interface.Hand`.

    Args:
        clock: the cell's wall clock (the hand polls its inputs at every tick).
        receive: an ``RTDEReceiveInterface`` (digital inputs).
        io: an ``RTDEIOInterface`` (digital outputs).
        fingers: the finger driver (activated here).
        geometry: the hand's dimensions.
        io_map: the wiring.
        seal_timeout: longest wait for the vacuum switch after opening the valve, s.
        rod_stroke_time: nominal time of a full rod stroke, s (extension estimate between switches).
        rod_timeout: longest wait for the rod's far end switch, s.
        finger_timeout: longest finger move, s.
        max_grip_force: the gripper's force at ``FOR`` 255, N (2F-85: 235 N).
        link_health: the arm's :meth:`~robots.ur.arm.URArm.health` (or None): a dropped or stalled
            controller link fails the running rod and finger motions with its reason instead of
            letting them time out on stale inputs.
    """

    def __init__(self, clock: WallClock, receive: Any, io: Any, fingers: FingerDriver, geometry: HandGeometry,
                 io_map: IOMap | None = None, seal_timeout: float = 0.5, rod_stroke_time: float = 0.3,
                 rod_timeout: float = 1.0, finger_timeout: float = 3.0, max_grip_force: float = 235.0,
                 link_health: Callable[[], str] | None = None) -> None:
        self.clock, self.receive, self.io, self.fingers = clock, receive, io, fingers
        self._geometry = geometry
        self.io_map = io_map or IOMap()
        self.seal_timeout, self.rod_stroke_time, self.rod_timeout = seal_timeout, rod_stroke_time, rod_timeout
        self.finger_timeout, self.max_grip_force = finger_timeout, max_grip_force
        self._link_health = link_health
        self._vacuum = False
        self._vacuum_since = 0.0
        self._sealed = False
        self._attempt_reported = False
        self._last: SuctionAttempt | None = None
        self._rod_out = False
        self._rod_since = -1e9
        self._rod_motion: DeviceMotion | None = None
        self._finger_motion: DeviceMotion | None = None
        self._finger_deadline = 0.0
        self._finger_state = FingerState.ARRIVED
        fingers.activate()
        self._write(self.io_map.vacuum_valve, False)
        self._write(self.io_map.rod_valve, False)
        clock.on_tick(self._tick)

    @property
    def geometry(self) -> HandGeometry:
        return self._geometry

    # ------------------------------------------------------------------ I/O
    def _write(self, signal: DigitalSignal, on: bool) -> None:
        level = signal.level(on)
        if signal.bit < 8:
            ok = self.io.setStandardDigitalOut(signal.bit, level)
        elif signal.bit < 16:
            ok = self.io.setConfigurableDigitalOut(signal.bit - 8, level)
        else:
            ok = self.io.setToolDigitalOut(signal.bit - 16, level)
        if ok is False:
            raise RuntimeError(f"UR I/O: setting output bit {signal.bit} to {level} was refused")

    def _input(self, signal: DigitalSignal) -> bool:
        return signal.logical(int(self.receive.getActualDigitalInputBits()))

    # ------------------------------------------------------------------ vacuum
    def set_vacuum(self, on: bool) -> None:
        """Open or close the vacuum valve.  On a dropped RTDE link the command cannot reach the
        controller: it is logged, not raised (the arm's health reports the drop and the cell stops;
        a real controller switches its outputs off when the link goes)."""
        with self.clock.lock:  # never in the middle of a tick of the clock's thread
            try:
                self._set_vacuum(on)
            except RuntimeError as exc:
                log.error("UR hand: vacuum %s not sent: %s", "on" if on else "off", exc)

    def _set_vacuum(self, on: bool) -> None:
        if on == self._vacuum:
            return
        self._write(self.io_map.vacuum_valve, on)
        now = self.clock.now()
        if on:
            self._vacuum, self._vacuum_since, self._sealed, self._attempt_reported = True, now, False, False
        else:
            self._vacuum = False
            if self._sealed:
                self._last = SuctionAttempt(now, SuctionOutcome.RELEASED, "vacuum valve closed")
            self._sealed = False

    def vacuum_on(self) -> bool:
        return self._vacuum

    def vacuum_sealed(self) -> bool:
        return self._vacuum and self._input(self.io_map.vacuum_switch)

    def last_suction(self) -> SuctionAttempt | None:
        return self._last

    def _tick_vacuum(self, now: float) -> None:
        if not self._vacuum:
            return
        switch = self._input(self.io_map.vacuum_switch)
        if switch and not self._sealed:
            self._sealed, self._attempt_reported = True, True
            self._last = SuctionAttempt(now, SuctionOutcome.SEALED,
                                        f"vacuum switch closed {now - self._vacuum_since:.3f} s after the valve opened")
        elif not switch and self._sealed:
            self._sealed = False
            self._last = SuctionAttempt(now, SuctionOutcome.LEAK,
                                        "vacuum switch opened while the valve was on (seal lost)")
        elif not switch and not self._attempt_reported and now - self._vacuum_since > self.seal_timeout:
            self._attempt_reported = True
            self._last = SuctionAttempt(now, SuctionOutcome.LEAK,
                                        f"vacuum switch still open {self.seal_timeout:g} s after the valve opened "
                                        "(no seal; the cause is not observable)")

    # ------------------------------------------------------------------ rod
    def move_rod(self, extension: float) -> DeviceMotion:
        with self.clock.lock:  # never in the middle of a tick of the clock's thread
            try:
                return self._move_rod(extension)
            except RuntimeError as exc:  # a dropped RTDE link: the handle says so
                self._rod_motion.finish(MotionStatus.FAILED, f"hand I/O: rod command not sent: {exc}")
                return self._rod_motion

    def _move_rod(self, extension: float) -> DeviceMotion:
        out = extension > self._geometry.rod_travel / 2
        if self._rod_motion is not None and not self._rod_motion.done():
            self._rod_motion.finish(MotionStatus.CANCELLED, "replaced by a new rod command")
        motion = DeviceMotion(on_cancel=None)
        self._rod_motion = motion
        if out != self._rod_out:
            self._write(self.io_map.rod_valve, out)
            self._rod_out, self._rod_since = out, self.clock.now()
        return motion

    def rod_extension(self) -> float:
        travel = self._geometry.rod_travel
        if self._input(self.io_map.rod_extended_switch):
            return travel
        if self._input(self.io_map.rod_retracted_switch):
            return 0.0
        frac = min(max((self.clock.now() - self._rod_since) / self.rod_stroke_time, 0.0), 1.0)
        return travel * (frac if self._rod_out else 1.0 - frac)

    def _tick_rod(self, now: float) -> None:
        m = self._rod_motion
        if m is None or m.done():
            return
        target = self.io_map.rod_extended_switch if self._rod_out else self.io_map.rod_retracted_switch
        start = self.io_map.rod_retracted_switch if self._rod_out else self.io_map.rod_extended_switch
        if self._input(target):
            m.finish(MotionStatus.SUCCEEDED)
        elif now - self._rod_since > self.rod_timeout:
            if self._input(start):
                m.finish(MotionStatus.FAILED, f"rod did not leave its end switch within {self.rod_timeout:g} s "
                                              "(air supply or valve wiring?)")
            else:
                m.finish(MotionStatus.BLOCKED, f"rod stopped before its end switch ({self.rod_timeout:g} s)")

    # ------------------------------------------------------------------ fingers
    def finger_width(self) -> float:
        return self.fingers.width()

    def move_fingers(self, width: float, max_force: float = 40.0) -> DeviceMotion:
        with self.clock.lock:  # never in the middle of a tick of the clock's thread
            return self._move_fingers(width, max_force)

    def _move_fingers(self, width: float, max_force: float = 40.0) -> DeviceMotion:
        if self._finger_motion is not None and not self._finger_motion.done():
            self._finger_motion.finish(MotionStatus.CANCELLED, "replaced by a new finger command")
        motion = DeviceMotion()
        self._finger_motion = motion
        try:
            self.fingers.move(width, 1.0, max_force / self.max_grip_force)
        except GripperError as exc:
            motion.finish(MotionStatus.FAILED, str(exc))
            return motion
        self._finger_state = FingerState.MOVING
        self._finger_deadline = self.clock.now() + self.finger_timeout
        return motion

    def holding(self) -> bool:
        return self._finger_state == FingerState.BLOCKED and self.fingers.width() > 1e-3

    def _tick_fingers(self, now: float) -> None:
        m = self._finger_motion
        if m is None or m.done():
            return
        try:
            state = self.fingers.state()
        except GripperError as exc:
            m.finish(MotionStatus.FAILED, str(exc))
            return
        self._finger_state = state
        if state == FingerState.ARRIVED:
            m.finish(MotionStatus.SUCCEEDED)
        elif state == FingerState.BLOCKED:
            m.finish(MotionStatus.BLOCKED, f"fingers stopped on an object at {self.fingers.width() * 1e3:.1f} mm")
        elif now > self._finger_deadline:
            m.finish(MotionStatus.FAILED, f"fingers still moving {self.finger_timeout:g} s after the command")

    # ------------------------------------------------------------------ time
    def _tick(self, now: float) -> None:
        running = [m for m in (self._rod_motion, self._finger_motion) if m is not None and not m.done()]
        if running and self._link_health is not None:
            problem = self._link_health()
            if "dropped" in problem or "stalled" in problem:
                for m in running:
                    m.finish(MotionStatus.FAILED, problem)
                return
        try:
            self._tick_vacuum(now)
            self._tick_rod(now)
            self._tick_fingers(now)
        except RuntimeError as exc:  # a dropped RTDE link: fail what runs, never raise into the clock
            for m in (self._rod_motion, self._finger_motion):
                if m is not None:
                    m.finish(MotionStatus.FAILED, f"hand I/O: {exc}")
            log.error("UR hand: %s", exc)

    def close(self) -> None:
        """Close the valves (vacuum off, rod retracted) and the finger driver."""
        self.clock.remove(self._tick)
        try:
            self._write(self.io_map.vacuum_valve, False)
            self._write(self.io_map.rod_valve, False)
        except RuntimeError as exc:
            log.warning("UR hand: closing the valves failed: %s", exc)
        self.fingers.close()
