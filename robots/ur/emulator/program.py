"""The ``ur-rtde`` control script, as the emulated controller runs it.

The uploaded control script (``def rtde_control(): ...``) is not interpreted as URScript;
:class:`RtdeControlProgram` executes its *register protocol* in Python, as the script's main loop
does on a real controller:

- ``output_int_register_0`` (plus the script's ``reg_offset_int``) = 1 "ready for a command",
  2 "command done".  The client writes a command code to ``input_int_register_0`` with its
  parameters in ``input_double_register_*`` / ``input_int_register_*``.
- Realtime codes (servoJ 11, speedJ 9, speedL 10, force mode 6, ...) are processed every period
  and answered "ready" at once; any other code runs once while it stays in the register, is
  answered "done" when it finishes (moveJ waits for the motion unless ``input_int_register_1`` asks
  for async), and the client clears the register to 0 to get "ready" again.
- Codes: moveJ 1, speedJ 9, servoJ 11 (doubles 0-5 q, 8 time, 9 lookahead, 10 gain), speedStop 15,
  servoStop 16 (double 0 deceleration), triggerProtectiveStop 31, stopL 33 / stopJ 34 (double 0
  deceleration, int 1 async), watchdog 35 (double 0 minimum frequency, stops the program when
  ``input_int_register_0`` is not written for a period), stopScript 255.  Any other code is an
  emulator gap: it is logged as an error, recorded in the controller's errors and stops the
  program (so the client sees "control script not running" instead of silent success).

:func:`read_control_script` tells the control script from any other program text.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Protocol

import numpy as np

from robots.ur.emulator.motion import JointMotion

__all__ = ["RtdeControlProgram", "ScriptHost", "read_control_script"]


class ScriptHost(Protocol):
    """What the control script runs on: the controller's registers, its joint motion, and its events
    and stops (``robots.ur.emulator.controller.Controller``)."""

    input_int: list[int]
    input_double: list[float]
    output_int: list[int]
    motion: JointMotion

    def event(self, text: str) -> None: ...

    def program_error(self, text: str) -> None: ...

    def protective_stop(self, reason: str) -> None: ...

    def stop_program(self, reason: str) -> None: ...


def read_control_script(text: str, source: str) -> tuple[str, int, int]:
    """(program name, ``reg_offset_int``, ``reg_offset_float``) of the ``ur-rtde`` control script
    ``text`` received from ``source``; ValueError with the reason when it is not a program or not
    that script (the emulator runs only that one)."""
    match = re.search(r"^def\s+(\w+)\s*\(\s*\)\s*:", text, re.MULTILINE)
    if match is None:
        raise ValueError(f"script from {source} is not a program (no 'def name():'): {text[:60]!r}")
    name = match.group(1)
    if name != "rtde_control" or "rtde_cmd" not in text:
        raise ValueError(f"program '{name}' from {source} is not the ur-rtde control script; "
                         "the emulator runs only that")
    int_offset, float_offset = (int(m) if m else 0 for m in (
        _first(r"reg_offset_int\s*=\s*(\d+)", text), _first(r"reg_offset_float\s*=\s*(\d+)", text)))
    return name, int_offset, float_offset


class RtdeControlProgram:
    """The ``ur-rtde`` control script's main loop, executed on the controller's registers.

    Args:
        ctrl: the controller it runs on (its registers, joint motion, events and stops).
        name: the program name from ``def name():``.
        int_offset, float_offset: the script's ``reg_offset_int`` / ``reg_offset_float`` (24 when the
            client uses the upper register range).
        stop_deceleration: rad/s^2 of a stop command that gives none (the joints' acceleration limit).
    """

    REALTIME = frozenset({24, 11, 9, 10, 6, 25, 26, 27, 38, 58, 66, 67, 68, 69, 70, 71})
    MOVEJ, SPEEDJ, SERVOJ, SPEED_STOP, SERVO_STOP = 1, 9, 11, 15, 16
    PROTECTIVE_STOP, STOPL, STOPJ, WATCHDOG, STOP_SCRIPT = 31, 33, 34, 35, 255

    def __init__(self, ctrl: ScriptHost, name: str, int_offset: int = 0, float_offset: int = 0,
                 stop_deceleration: float = 40.0) -> None:
        self.ctrl, self.name = ctrl, name
        self.stop_deceleration = stop_deceleration
        self.io, self.fo = int_offset, float_offset
        self.executing = False
        self._waiting_move = False
        self.watchdog_frequency = 0.0
        self._async_count = 0
        self._async_id = 0
        self.commands_seen: dict[int, int] = {}

    # register helpers, offsets applied as the script's read_input_*_reg do
    def _in_int(self, i: int) -> int:
        return self.ctrl.input_int[i + self.io]

    def _in_double(self, i: int) -> float:
        return self.ctrl.input_double[i + self.fo]

    def _q(self, first: int) -> np.ndarray:
        return np.array([self._in_double(first + k) for k in range(6)])

    def _out_int(self, i: int, value: int) -> None:
        self.ctrl.output_int[i + self.io] = int(value)

    def _signal_ready(self) -> None:
        self._out_int(0, 1)

    def _signal_done(self) -> None:
        self._out_int(0, 2)

    def _async_progress(self, value: int) -> None:
        """``write_async_progress_register``: change count, operation id, running bit, progress."""
        self._async_count = (self._async_count + 1) % 128
        if value == 0:
            self._async_id = (self._async_id + 1) % 128
        reg = self._async_count * 65536 + self._async_id * 16777216
        if value >= 0:
            reg += min(value, 32767) + 32768
        self._out_int(2, reg)

    def watchdog_lapse(self, t: float, last_written: Mapping[str, float]) -> str | None:
        """Why the RTDE input watchdog (command 35) stops the program at controller time ``t`` (s), or
        None: the command register was written within one period of the watchdog's minimum
        frequency (``last_written``: input field -> controller time it was last written)."""
        if self.watchdog_frequency <= 0:
            return None
        field = f"input_int_register_{self.io}"
        last = last_written.get(field, t)
        if t - last <= 1.0 / self.watchdog_frequency:
            return None
        return f"RTDE watchdog: {field} not updated for {t - last:.3f} s (minimum {self.watchdog_frequency:g} Hz)"

    def start(self) -> None:
        self._async_progress(-1)
        self._signal_ready()

    def tick(self) -> None:
        """One pass of the script's main loop (called once per control period)."""
        if self._waiting_move:
            if self.ctrl.motion.mode == "move":
                return
            self._waiting_move = False
            self._signal_done()
        cmd = self._in_int(0)
        if cmd in self.REALTIME:
            self._process(cmd)
            self._signal_ready()
        elif cmd == 0:
            self.executing = False
            self._signal_ready()
        elif not self.executing:
            self.executing = True
            self._process(cmd)

    def _process(self, cmd: int) -> None:
        self.commands_seen[cmd] = self.commands_seen.get(cmd, 0) + 1
        motion = self.ctrl.motion
        if cmd == self.SERVOJ:
            motion.servo(self._q(0), self._in_double(9))
            return
        if cmd == self.SPEEDJ:
            motion.speed(self._q(0), self._in_double(6))
            return
        if cmd in self.REALTIME:
            self.ctrl.program_error(f"realtime command code {cmd} is not emulated")
            return
        if cmd == self.MOVEJ:
            motion.move(self._q(0), self._in_double(6), self._in_double(7))
            self.ctrl.event(f"moveJ to {np.round(self._q(0), 4).tolist()}")
            if self._in_int(1) == 1:
                self._async_progress(0)
                self._signal_done()
            else:
                self._waiting_move = True
            return
        if cmd in (self.SERVO_STOP, self.SPEED_STOP, self.STOPJ, self.STOPL):
            decel = self._in_double(0)
            motion.stop(decel if decel > 0 else self.stop_deceleration)
            self.ctrl.event(f"stop command {cmd} with deceleration {decel:.3f} rad/s^2")
        elif cmd == self.PROTECTIVE_STOP:
            self.ctrl.protective_stop("triggered by the control script (triggerProtectiveStop)")
            return
        elif cmd == self.WATCHDOG:
            self.watchdog_frequency = self._in_double(0)
            self.ctrl.event(f"watchdog on input_int_register_{self.io} at {self.watchdog_frequency:.1f} Hz")
        elif cmd == self.STOP_SCRIPT:
            self.ctrl.stop_program("the client sent stopScript (255)")
            return
        else:
            self.ctrl.program_error(f"unknown command code {cmd} in input_int_register_{self.io}")
            return
        self._signal_done()


def _first(pattern: str, text: str) -> str | None:
    m = re.search(pattern, text)
    return m.group(1) if m else None
