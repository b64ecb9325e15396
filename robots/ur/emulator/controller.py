"""The emulated UR controller: registers, RTDE inputs and outputs, the program's life cycle, time.

One :class:`Controller` is shared by the network servers (under :attr:`Controller.lock`) and
advanced one control period at a time by :meth:`Controller.tick`: the control script's loop
(``robots.ur.emulator.program``), the joint motion (``robots.ur.emulator.motion``), the world
(``robots.ur.emulator.world``), the safety check (``robots.ur.emulator.safety``).
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from robots.ur.emulator.motion import JointMotion
from robots.ur.emulator.program import RtdeControlProgram, read_control_script
from robots.ur.emulator.rtde_protocol import OUTPUT_TYPES
from robots.ur.emulator.safety import RobotMode, Safety
from robots.ur.emulator.world import World

__all__ = ["Controller", "ControllerConfig"]

log = logging.getLogger("robots.ur.emulator")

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


class Controller:
    """Registers, I/O, the running program and the time of one emulated UR controller.

    Its parts: :attr:`motion` (``robots.ur.emulator.motion``), :attr:`safety`
    (``robots.ur.emulator.safety``), :attr:`program` (``robots.ur.emulator.program``), the world it
    drives (``robots.ur.emulator.world``).
    """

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
        self.safety = Safety(self.config.protective_stop_holdoff)
        self.program: RtdeControlProgram | None = None
        self.last_program: tuple[str, str] | None = None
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
        try:
            name, *offsets = read_control_script(text, source)
        except ValueError as exc:
            self.error(str(exc))
            return
        if not self.safety.ready:
            self.error(f"cannot start '{name}': {self.safety.describe()}")
            return
        if self.program is not None:
            self.stop_program("replaced by a newly uploaded program")
        self.last_program = (text, source)
        self.program = RtdeControlProgram(self, name, *offsets, stop_deceleration=self.config.max_joint_acceleration)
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
        """Halt the joints at once and stop the program (nothing happens while a stop is in force)."""
        if not self.safety.protective_stop(self.t, reason):
            return
        self.motion.halt()
        self.event(f"PROTECTIVE STOP: {reason}")
        self.text_messages.append((f"protective stop: {reason}", 1))
        self._end_program("protective stop")

    def emergency_stop(self, reason: str) -> None:
        """Halt the joints, stop the program and power the arm off."""
        self.safety.emergency_stop(reason)
        self.motion.halt()
        self.event(f"EMERGENCY STOP: {reason}")
        self._end_program("emergency stop")

    def _end_program(self, why: str) -> None:
        """Drop the program at once (a stop has halted the joints already)."""
        if self.program is not None:
            self.event(f"program '{self.program.name}' stopped: {why}")
            self.program = None

    def release_emergency_stop(self) -> None:
        if self.safety.release_emergency_stop():
            self.event("emergency stop released (arm stays powered off until 'power on' and 'brake release')")

    def unlock_protective_stop(self) -> str:
        """Dashboard ``unlock protective stop``: the real controller's answers."""
        unlocked, answer = self.safety.unlock_protective_stop(self.t)
        if unlocked:
            self.event("protective stop unlocked")
        return answer

    # ------------------------------------------------------------------ RTDE inputs and outputs
    @property
    def runtime_state(self) -> int:
        return RUNTIME_PLAYING if self.program is not None else RUNTIME_STOPPED

    def robot_status_bits(self) -> int:
        bits = 0
        if self.safety.powered:
            bits |= 1 << STATUS_BIT_POWER_ON
        if self.program is not None:
            bits |= 1 << STATUS_BIT_PROGRAM_RUNNING
        return bits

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
            "robot_mode": lambda: self.safety.robot_mode, "safety_mode": lambda: self.safety.mode,
            "safety_status": lambda: self.safety.mode,
            "runtime_state": lambda: self.runtime_state,
            "robot_status_bits": self.robot_status_bits, "safety_status_bits": self.safety.status_bits,
            "actual_digital_input_bits": lambda: world.digital_in(),
            "actual_digital_output_bits": lambda: self.digital_outputs,
            "speed_scaling": lambda: 1.0, "target_speed_fraction": lambda: 1.0,
            "joint_mode": lambda: (253,) * 6 if self.safety.robot_mode == RobotMode.RUNNING else (236,) * 6,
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
        assert self.program is not None
        lapse = self.program.watchdog_lapse(self.t, self._input_written)
        if lapse is not None:
            self.error(lapse)
            self.stop_program("RTDE input watchdog expired")
