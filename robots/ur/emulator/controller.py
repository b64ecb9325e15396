"""The emulated UR controller's state: registers, I/O, safety, the running program, joint motion.

One :class:`Controller` is shared by the network servers (under :attr:`Controller.lock`) and
advanced one control period at a time by :meth:`Controller.tick`.

The uploaded ``ur-rtde`` control script (``def rtde_control(): ...``) is not interpreted as
URScript; :class:`RtdeControlProgram` executes its *register protocol* in Python, as the script's
main loop does on a real controller:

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
  emulator gap: it is logged as an error, recorded in :attr:`Controller.errors` and stops the
  program (so the client sees "control script not running" instead of silent success).

Modelled safety: a protective stop halts the joints at once, stops the program and is unlocked from
the dashboard no sooner than ``protective_stop_holdoff`` seconds after it happened (5 s on a real
controller); an emergency stop also powers the arm off until it is released and powered on.
"""

from __future__ import annotations

import logging
import re
import threading
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from robots.ur.emulator.rtde_protocol import OUTPUT_TYPES
from robots.ur.emulator.world import World

__all__ = ["Controller", "ControllerConfig", "JointMotion", "RobotMode", "RtdeControlProgram", "SafetyMode"]

log = logging.getLogger("robots.ur.emulator")


class RobotMode:
    """``robot_mode`` values (RTDE guide)."""

    POWER_OFF = 3
    POWER_ON = 4
    IDLE = 5
    RUNNING = 7
    NAMES = {3: "POWER_OFF", 4: "POWER_ON", 5: "IDLE", 7: "RUNNING"}


class SafetyMode:
    """``safety_mode`` values and the ``safety_status_bits`` bit each one sets."""

    NORMAL = 1
    PROTECTIVE_STOP = 3
    ROBOT_EMERGENCY_STOP = 7
    NAMES = {1: "NORMAL", 3: "PROTECTIVE_STOP", 7: "ROBOT_EMERGENCY_STOP"}


#: safety_status_bits bits: 0 normal, 2 protective stopped, 6 robot emergency stopped, 7 emergency stopped.
SAFETY_BIT_NORMAL, SAFETY_BIT_PROTECTIVE, SAFETY_BIT_ROBOT_ESTOP, SAFETY_BIT_ESTOPPED = 0, 2, 6, 7
#: robot_status_bits bits: 0 power on, 1 program running.
STATUS_BIT_POWER_ON, STATUS_BIT_PROGRAM_RUNNING = 0, 1
#: runtime_state values.
RUNTIME_STOPPED, RUNTIME_PLAYING = 1, 2


@dataclass(frozen=True)
class ControllerConfig:
    """Parameters of the emulated controller.

    Attributes:
        version: controller software (major, minor, bugfix, build); major 3 is a CB3 (125 Hz RTDE),
            5 an e-Series (500 Hz).  ``ur-rtde`` picks its default frequency from this.
        frequency: control and RTDE base rate, Hz (None: 125 for major <= 3, else 500).
        max_joint_speed: joint speed limit, rad/s (UR5: pi).
        max_joint_acceleration: joint acceleration limit of moveJ/stopJ, rad/s^2.
        protective_stop_holdoff: seconds before a protective stop may be unlocked.
        serial_number: what the dashboard reports.
        remote_control: the dashboard's ``is in remote control`` answer (e-Series >= 5.6 checks it).
        model: the dashboard's ``get robot model`` answer.
    """

    version: tuple[int, int, int, int] = (3, 15, 7, 106331)
    frequency: float | None = None
    max_joint_speed: float = np.pi
    max_joint_acceleration: float = 40.0
    protective_stop_holdoff: float = 5.0
    serial_number: str = "20195500001"
    remote_control: bool = True
    model: str = "UR5"

    @property
    def rate(self) -> float:
        """Control frequency, Hz."""
        if self.frequency is not None:
            return float(self.frequency)
        return 125.0 if self.version[0] <= 3 else 500.0


class JointMotion:
    """Joint-space motion generator: servoJ lookahead filter, speedJ, trapezoidal moveJ, stopJ.

    servoJ: every period the set-point moves towards the latest target with the velocity
    ``(target - q) / lookahead_time``, clipped to the joint speed limit -- a first-order filter
    whose time constant is the lookahead time, which is how the real ``servoj`` trades lag for
    smoothness.
    """

    def __init__(self, q: np.ndarray, max_speed: float, max_acc: float) -> None:
        self.q = np.asarray(q, float).copy()
        self.qd = np.zeros_like(self.q)
        self.max_speed, self.max_acc = max_speed, max_acc
        self.mode = "idle"
        self._target = self.q.copy()
        self._lookahead = 0.1
        self._acc = max_acc
        self._move: tuple[np.ndarray, np.ndarray, float, float, float, float] | None = None
        self._t = 0.0

    @property
    def moving(self) -> bool:
        return self.mode != "idle"

    def servo(self, target: np.ndarray, lookahead: float) -> None:
        self.mode, self._target = "servo", np.asarray(target, float).copy()
        self._lookahead = float(np.clip(lookahead, 0.03, 0.2))

    def speed(self, qd: np.ndarray, acc: float) -> None:
        self.mode, self._target, self._acc = "speed", np.asarray(qd, float).copy(), max(acc, 1e-3)

    def move(self, q: np.ndarray, speed: float, acc: float) -> None:
        """Start a synchronised trapezoidal move to ``q`` with peak ``speed`` and ``acc``."""
        q = np.asarray(q, float)
        delta = q - self.q
        d = float(np.max(np.abs(delta)))
        v, a = min(max(speed, 1e-3), self.max_speed), min(max(acc, 1e-3), self.max_acc)
        if d < 1e-9:
            self.mode = "idle"
            self.qd[:] = 0
            return
        if d < v * v / a:  # triangular profile
            v = float(np.sqrt(d * a))
        t_acc = v / a
        duration = d / v + t_acc
        self.mode, self._move, self._t = "move", (self.q.copy(), delta / d, d, v, a, duration), 0.0

    def stop(self, decel: float) -> None:
        """Decelerate every joint to rest at ``decel`` rad/s^2."""
        if self.mode != "idle":
            self.mode, self._acc = "stop", max(decel, 1e-3)

    def halt(self) -> None:
        """Stop at once (a protective or emergency stop)."""
        self.mode = "idle"
        self.qd[:] = 0

    def step(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``dt`` seconds; the new (q, qd) set-point."""
        if self.mode == "servo":
            qd = np.clip((self._target - self.q) / max(self._lookahead, dt), -self.max_speed, self.max_speed)
            self.q, self.qd = self.q + qd * dt, qd
        elif self.mode == "speed":
            dv = np.clip(self._target - self.qd, -self._acc * dt, self._acc * dt)
            self.qd = np.clip(self.qd + dv, -self.max_speed, self.max_speed)
            self.q = self.q + self.qd * dt
        elif self.mode == "stop":
            mag = np.abs(self.qd)
            new = np.maximum(mag - self._acc * dt, 0.0)
            self.qd = np.sign(self.qd) * new
            self.q = self.q + self.qd * dt
            if not np.any(new > 0):
                self.mode = "idle"
        elif self.mode == "move" and self._move is not None:
            q0, direction, d, v, a, duration = self._move
            self._t = t = min(self._t + dt, duration)
            t_acc = v / a
            if t < t_acc:
                s, sd = 0.5 * a * t * t, a * t
            elif t < duration - t_acc:
                s, sd = 0.5 * a * t_acc * t_acc + v * (t - t_acc), v
            else:
                r = duration - t
                s, sd = d - 0.5 * a * r * r, a * r
            self.q, self.qd = q0 + direction * s, direction * sd
            if t >= duration:
                self.mode, self.qd = "idle", np.zeros_like(self.q)
        return self.q.copy(), self.qd.copy()


class RtdeControlProgram:
    """The ``ur-rtde`` control script's main loop, executed on the controller's registers.

    Args:
        ctrl: the controller it runs on.
        name: the program name from ``def name():``.
        int_offset, float_offset: the script's ``reg_offset_int`` / ``reg_offset_float`` (24 when the
            client uses the upper register range).
    """

    REALTIME = frozenset({24, 11, 9, 10, 6, 25, 26, 27, 38, 58, 66, 67, 68, 69, 70, 71})
    MOVEJ, SPEEDJ, SERVOJ, SPEED_STOP, SERVO_STOP = 1, 9, 11, 15, 16
    PROTECTIVE_STOP, STOPL, STOPJ, WATCHDOG, STOP_SCRIPT = 31, 33, 34, 35, 255

    def __init__(self, ctrl: Controller, name: str, int_offset: int = 0, float_offset: int = 0) -> None:
        self.ctrl, self.name = ctrl, name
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
            motion.stop(decel if decel > 0 else self.ctrl.config.max_joint_acceleration)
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


class Controller:
    """Registers, I/O, safety and program state of one emulated UR controller."""

    def __init__(self, world: World, config: ControllerConfig | None = None) -> None:
        self.config = config or ControllerConfig()
        self.world = world
        self.lock = threading.RLock()
        self.t = 0.0
        self.input_int = [0] * 48
        self.input_double = [0.0] * 48
        self.input_bits = [False] * 128
        self.output_int = [0] * 48
        self.output_double = [0.0] * 48
        self.output_bits = [False] * 128
        self.digital_outputs = 0
        self.robot_mode = RobotMode.RUNNING
        self.safety_mode = SafetyMode.NORMAL
        self.program: RtdeControlProgram | None = None
        self.last_program: tuple[str, str] | None = None
        self.protective_stop_at: float | None = None
        self.stop_reason = ""
        self.popup_open = False
        q0, _ = world.joint_state()
        self.motion = JointMotion(q0, self.config.max_joint_speed, self.config.max_joint_acceleration)
        self.errors: list[str] = []
        self.events: deque[str] = deque(maxlen=500)
        self._input_written: dict[str, float] = {}
        self.text_messages: deque[tuple[str, int]] = deque(maxlen=50)
        self._outputs = self._output_getters()
        self.servo_gap_max = 0.0
        self.servo_count = 0
        self._last_servo: float | None = None

    def reset_servo_stats(self) -> None:
        """Forget the servo-command timing (e.g. after the client's start-up)."""
        self.servo_gap_max, self.servo_count, self._last_servo = 0.0, 0, None

    def _note_command(self, code: int, now: float) -> None:
        """Wall-clock gaps between the arrivals of consecutive servoJ packets (``now``: this one's
        arrival, s; a stream ends at any other command).  Arrival is stamped by the network thread
        before it waits for the controller's lock, so the emulator's own physics and rendering do
        not count as the client's lateness."""
        if code != RtdeControlProgram.SERVOJ:
            self._last_servo = None
            return
        if self._last_servo is not None:
            self.servo_gap_max = max(self.servo_gap_max, now - self._last_servo)
        self._last_servo = now
        self.servo_count += 1

    # ------------------------------------------------------------------ logging
    def event(self, text: str) -> None:
        self.events.append(f"{self.t:9.3f} {text}")
        log.info("%s", text)

    def error(self, text: str) -> None:
        self.errors.append(text)
        self.events.append(f"{self.t:9.3f} ERROR {text}")
        self.text_messages.append((text, 1))
        log.error("%s", text)

    # ------------------------------------------------------------------ program life cycle
    def load_script(self, text: str, source: str) -> None:
        """Start a program received on a script port (only the ``ur-rtde`` control script runs)."""
        match = re.search(r"^def\s+(\w+)\s*\(\s*\)\s*:", text, re.MULTILINE)
        if match is None:
            self.error(f"script from {source} is not a program (no 'def name():'): {text[:60]!r}")
            return
        name = match.group(1)
        if name != "rtde_control" or "rtde_cmd" not in text:
            self.error(f"program '{name}' from {source} is not the ur-rtde control script; the emulator runs only that")
            return
        if self.robot_mode != RobotMode.RUNNING or self.safety_mode != SafetyMode.NORMAL:
            self.error(f"cannot start '{name}': robot mode {RobotMode.NAMES.get(self.robot_mode)}, "
                       f"safety {SafetyMode.NAMES.get(self.safety_mode)}")
            return
        offsets = [int(m) if m else 0 for m in (
            _first(r"reg_offset_int\s*=\s*(\d+)", text), _first(r"reg_offset_float\s*=\s*(\d+)", text))]
        if self.program is not None:
            self.stop_program("replaced by a newly uploaded program")
        self.last_program = (text, source)
        self.program = RtdeControlProgram(self, name, *offsets)
        self.program.start()
        self.event(f"program '{name}' started from {source} ({len(text)} bytes, register offsets {offsets})")

    def stop_program(self, reason: str) -> None:
        if self.program is None:
            return
        self.event(f"program '{self.program.name}' stopped: {reason}")
        self.program = None
        self.motion.stop(self.config.max_joint_acceleration)

    def program_error(self, text: str) -> None:
        """An emulator gap or script runtime error: loud, and the program stops."""
        self.error(text)
        self.stop_program(f"runtime error: {text}")

    # ------------------------------------------------------------------ safety
    def protective_stop(self, reason: str) -> None:
        if self.safety_mode != SafetyMode.NORMAL:
            return
        self.safety_mode, self.protective_stop_at, self.stop_reason = SafetyMode.PROTECTIVE_STOP, self.t, reason
        self.popup_open = True
        self.motion.halt()
        self.event(f"PROTECTIVE STOP: {reason}")
        self.text_messages.append((f"protective stop: {reason}", 1))
        if self.program is not None:
            self.event(f"program '{self.program.name}' stopped: protective stop")
            self.program = None

    def emergency_stop(self, reason: str) -> None:
        self.safety_mode, self.stop_reason = SafetyMode.ROBOT_EMERGENCY_STOP, reason
        self.robot_mode = RobotMode.POWER_OFF
        self.popup_open = True
        self.motion.halt()
        self.event(f"EMERGENCY STOP: {reason}")
        if self.program is not None:
            self.event(f"program '{self.program.name}' stopped: emergency stop")
            self.program = None

    def release_emergency_stop(self) -> None:
        if self.safety_mode == SafetyMode.ROBOT_EMERGENCY_STOP:
            self.safety_mode = SafetyMode.NORMAL
            self.event("emergency stop released (arm stays powered off until 'power on' and 'brake release')")

    def unlock_protective_stop(self) -> str:
        """Dashboard ``unlock protective stop``: the real controller's answers."""
        if self.safety_mode != SafetyMode.PROTECTIVE_STOP:
            return "Protective stop releasing"
        since = self.t - (self.protective_stop_at if self.protective_stop_at is not None else -1e9)
        if since < self.config.protective_stop_holdoff:
            return (f"Cannot unlock protective stop until {self.config.protective_stop_holdoff:g}s after occurrence. "
                    "Always inspect cause of protective stop before unlocking")
        self.safety_mode, self.protective_stop_at = SafetyMode.NORMAL, None
        self.event("protective stop unlocked")
        return "Protective stop releasing"

    # ------------------------------------------------------------------ RTDE inputs and outputs
    @property
    def runtime_state(self) -> int:
        return RUNTIME_PLAYING if self.program is not None else RUNTIME_STOPPED

    def robot_status_bits(self) -> int:
        bits = 0
        if self.robot_mode in (RobotMode.POWER_ON, RobotMode.IDLE, RobotMode.RUNNING):
            bits |= 1 << STATUS_BIT_POWER_ON
        if self.program is not None:
            bits |= 1 << STATUS_BIT_PROGRAM_RUNNING
        return bits

    def safety_status_bits(self) -> int:
        if self.safety_mode == SafetyMode.NORMAL:
            return 1 << SAFETY_BIT_NORMAL
        if self.safety_mode == SafetyMode.PROTECTIVE_STOP:
            return 1 << SAFETY_BIT_PROTECTIVE
        return (1 << SAFETY_BIT_ROBOT_ESTOP) | (1 << SAFETY_BIT_ESTOPPED)

    def apply_inputs(self, names: list[str], values: list[object], received: float | None = None) -> None:
        """Values of one client data package (masks before values, as the controller applies them).

        ``received``: ``time.perf_counter()`` when the package's bytes arrived (default: now).
        """
        given = dict(zip(names, values, strict=True))
        for reg in ("input_int_register_0", "input_int_register_24"):
            if reg in given:
                self._note_command(int(given[reg]), time.perf_counter() if received is None else received)
        for name in names:
            self._input_written[name] = self.t
        for group, shift in (("standard", 0), ("configurable", 8), ("tool", 16)):
            mask = given.get(f"{group}_digital_output_mask")
            if mask:
                value = int(given.get(f"{group}_digital_output", 0))  # type: ignore[arg-type]
                mask = int(mask)  # type: ignore[arg-type]
                before = self.digital_outputs
                self.digital_outputs = (before & ~(mask << shift)) | ((value & mask) << shift)
                if self.digital_outputs != before:
                    self.event(f"digital outputs {before:#07x} -> {self.digital_outputs:#07x}")
        for name, value in given.items():
            if name.startswith("input_int_register_"):
                self.input_int[int(name.rsplit("_", 1)[1])] = int(value)  # type: ignore[arg-type]
            elif name.startswith("input_double_register_"):
                self.input_double[int(name.rsplit("_", 1)[1])] = float(value)  # type: ignore[arg-type]
            elif name.startswith("input_bit_register_"):
                self.input_bits[int(name.rsplit("_", 1)[1])] = bool(value)
            elif name in ("input_bit_registers0_to_31", "input_bit_registers32_to_63"):
                base = 0 if name.endswith("31") else 32
                for k in range(32):
                    self.input_bits[base + k] = bool((int(value) >> k) & 1)  # type: ignore[arg-type]

    def _output_getters(self) -> dict[str, object]:
        zeros6 = (0.0,) * 6
        world = self.world

        def q() -> tuple:
            return tuple(world.joint_state()[0])

        def qd() -> tuple:
            return tuple(world.joint_state()[1])

        getters: dict[str, object] = {
            "timestamp": lambda: self.t,
            "actual_q": q, "target_q": lambda: tuple(self.motion.q), "actual_qd": qd,
            "target_qd": lambda: tuple(self.motion.qd),
            "robot_mode": lambda: self.robot_mode, "safety_mode": lambda: self.safety_mode,
            "safety_status": lambda: self.safety_mode,
            "runtime_state": lambda: self.runtime_state,
            "robot_status_bits": self.robot_status_bits, "safety_status_bits": self.safety_status_bits,
            "actual_digital_input_bits": lambda: world.digital_in(),
            "actual_digital_output_bits": lambda: self.digital_outputs,
            "speed_scaling": lambda: 1.0, "target_speed_fraction": lambda: 1.0,
            "joint_mode": lambda: (253,) * 6 if self.robot_mode == RobotMode.RUNNING else (236,) * 6,
            "actual_main_voltage": lambda: 48.0, "actual_robot_voltage": lambda: 48.0,
            "actual_joint_voltage": lambda: (48.0,) * 6, "joint_temperatures": lambda: (30.0,) * 6,
            "actual_execution_time": lambda: 0.5,
        }
        for i in range(48):
            getters[f"output_int_register_{i}"] = (lambda i=i: self.output_int[i])
            getters[f"output_double_register_{i}"] = (lambda i=i: self.output_double[i])
            getters[f"input_int_register_{i}"] = (lambda i=i: self.input_int[i])
            getters[f"input_double_register_{i}"] = (lambda i=i: self.input_double[i])
        for i in range(64, 128):
            getters[f"output_bit_register_{i}"] = (lambda i=i: self.output_bits[i])
            getters[f"input_bit_register_{i}"] = (lambda i=i: self.input_bits[i])
        for prefix in ("output", "input"):
            bits = self.output_bits if prefix == "output" else self.input_bits
            getters[f"{prefix}_bit_registers0_to_31"] = (lambda b=bits: sum(1 << k for k in range(32) if b[k]))
            getters[f"{prefix}_bit_registers32_to_63"] = (lambda b=bits: sum(1 << k for k in range(32) if b[32 + k]))
        defaults = {"DOUBLE": 0.0, "VECTOR6D": zeros6, "VECTOR3D": (0.0,) * 3, "VECTOR6INT32": (0,) * 6,
                    "VECTOR6UINT32": (0,) * 6, "BOOL": False}
        for name, kind in OUTPUT_TYPES.items():
            if name not in getters:
                value = defaults.get(kind, 0)
                getters[name] = (lambda v=value: v)
        return getters

    def output_values(self, names: list[str]) -> list[object]:
        """Current values of the output ``names`` (call under :attr:`lock`)."""
        return [self._outputs[n]() for n in names]  # type: ignore[operator]

    # ------------------------------------------------------------------ time
    def tick(self, dt: float) -> None:
        """One control period: run the program's loop, move the joints, step the world, check safety."""
        with self.lock:
            if self.program is not None:
                self._check_watchdog()
            if self.program is not None:
                self.program.tick()
            q, qd = self.motion.step(dt)
            self.world.set_joint_targets(q, qd)
            self.world.digital_out(self.digital_outputs)
            self.world.step(dt)
            fault = self.world.safety_fault()
            if fault:
                self.protective_stop(fault)
            self.t += dt

    def _check_watchdog(self) -> None:
        prog = self.program
        assert prog is not None
        if prog.watchdog_frequency <= 0:
            return
        field = f"input_int_register_{prog.io}"
        last = self._input_written.get(field, self.t)
        if self.t - last > 1.0 / prog.watchdog_frequency:
            self.error(f"RTDE watchdog: {field} not updated for {self.t - last:.3f} s "
                       f"(minimum {prog.watchdog_frequency:g} Hz)")
            self.stop_program("RTDE input watchdog expired")


def _first(pattern: str, text: str) -> str | None:
    m = re.search(pattern, text)
    return m.group(1) if m else None

