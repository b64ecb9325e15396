"""What the emulated controller drives: the arm's joints, the hand on its I/O, the gripper.

The controller (``robots.ur.emulator.controller``) turns client commands into a joint position
set-point every control period and hands it to a :class:`World`.  :class:`JointSpaceWorld` is the
simple model (ideal joint tracking, an explicit hand model); a physics-backed world (the PyBullet
cell) implements the same protocol and may raise protective stops through :meth:`World.safety_fault`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from robots.ur.io_map import IOMap

#: Contact force on one arm or hand link against one body that raises a protective stop, N.  Above
#: a grasp (the fingers squeeze with at most 40 N each in the trees) and the rod's 25 N, below what
#: the arm's joint servos push into the table with (the demo run on ur-emulated peaks at about 46 N).
DEFAULT_FORCE_LIMIT = 250.0

__all__ = ["GripperModel", "HandModel", "JointSpaceWorld", "World"]


class GripperModel:
    """A Robotiq 2F-style gripper as its URCap socket exposes it (registers, 0-255 counts).

    Position counts run from 0 (open, ``max_width`` metres between the pads) to 255 (closed, 0 m),
    linearly.  Speed 0-255 maps to ``min_speed``..``max_speed`` counts per second.  Closing on an
    object of ``object_width`` metres stops the fingers there (``OBJ`` 2).

    Registers (URCap names): ``ACT`` activation request, ``GTO`` go-to, ``PRE`` echo of the
    requested position, ``POS`` measured position, ``SPE`` speed, ``FOR`` force, ``STA`` status
    (0 reset, 1 activating, 3 active), ``OBJ`` (0 moving, 1 stopped on an object while opening,
    2 stopped on an object while closing, 3 at the requested position), ``FLT`` fault (0 none).
    """

    WRITABLE = ("ACT", "GTO", "POS", "SPE", "FOR")

    def __init__(self, max_width: float = 0.085, activation_time: float = 0.3,
                 min_speed: float = 40.0, max_speed: float = 400.0) -> None:
        self.max_width = max_width
        self.activation_time = activation_time
        self.min_speed, self.max_speed = min_speed, max_speed
        self.object_width: float | None = None
        self.act = self.gto = self.pre = self.spe = self.force = 0
        self.sta, self.obj, self.flt = 0, 3, 0
        self.position = 0.0  # counts, float for smooth motion
        self._activating = 0.0

    def width(self) -> float:
        """Opening between the pads, metres."""
        return self.max_width * (1.0 - self.position / 255.0)

    def set(self, name: str, value: int) -> None:
        """Write one register (``ValueError`` for an unknown name or a value outside 0-255)."""
        if name not in self.WRITABLE:
            raise ValueError(f"gripper register {name!r} is not writable (writable: {', '.join(self.WRITABLE)})")
        if not 0 <= value <= 255:
            raise ValueError(f"gripper register {name} value {value} is outside 0..255")
        if name == "ACT":
            if value and not self.act:
                self.sta, self._activating = 1, self.activation_time
            elif not value:
                self.sta, self.gto = 0, 0
            self.act = value
        elif name == "GTO":
            self.gto = value
        elif name == "POS":
            self.pre = value
        elif name == "SPE":
            self.spe = value
        else:
            self.force = value
        if self.sta == 3 and self.gto and name in ("GTO", "POS"):
            self.obj = 0

    def get(self, name: str) -> int:
        """Read one register (``ValueError`` for an unknown name)."""
        values = {"ACT": self.act, "GTO": self.gto, "PRE": self.pre, "POS": int(round(self.position)),
                  "SPE": self.spe, "FOR": self.force, "STA": self.sta, "OBJ": self.obj, "FLT": self.flt}
        if name not in values:
            raise ValueError(f"unknown gripper register {name!r}")
        return values[name]

    def step(self, dt: float) -> None:
        """Advance activation and finger motion by ``dt`` seconds."""
        if self.sta == 1:
            self._activating -= dt
            if self._activating <= 0:
                self.sta = 3
            return
        if self.sta != 3 or not self.gto or self.obj != 0:
            return
        rate = self.min_speed + (self.max_speed - self.min_speed) * self.spe / 255.0
        goal = float(self.pre)
        closing = goal > self.position
        step = rate * dt
        stop_at = None
        if closing and self.object_width is not None:
            stop_at = 255.0 * (1.0 - self.object_width / self.max_width)
        if closing and stop_at is not None and stop_at < goal and self.position + step >= stop_at:
            self.position, self.obj = max(self.position, stop_at), 2
        elif abs(goal - self.position) <= step:
            self.position, self.obj = goal, 3
        else:
            self.position += step if closing else -step


@dataclass
class HandModel:
    """The composite hand's pneumatics as the controller's I/O sees them.

    The rod cylinder moves at ``rod_travel / rod_stroke_time`` towards its valve's position and
    stops early at ``rod_obstacle`` metres (a surface under the cup).  The vacuum switch reads on
    while the vacuum valve is open and ``object_under_cup`` is set (a seal), after
    ``seal_time`` seconds of the valve being open.
    """

    io: IOMap
    rod_travel: float = 0.075
    rod_stroke_time: float = 0.3
    seal_time: float = 0.05
    object_under_cup: bool = False
    rod_obstacle: float | None = None
    rod: float = 0.0
    _valve_open_for: float = 0.0

    def step(self, dt: float, outputs: int) -> None:
        """Move the rod and build up vacuum for ``dt`` seconds with the ``outputs`` bit field."""
        goal = self.rod_travel if self.io.rod_valve.logical(outputs) else 0.0
        if goal > self.rod and self.rod_obstacle is not None:
            goal = min(goal, max(self.rod, self.rod_obstacle))
        v = self.rod_travel / self.rod_stroke_time * dt
        self.rod = float(np.clip(goal, self.rod - v, self.rod + v))
        self._valve_open_for = self._valve_open_for + dt if self.io.vacuum_valve.logical(outputs) else 0.0

    def inputs(self) -> int:
        """The input bit field the hand's switches produce (only the mapped bits)."""
        sealed = self.object_under_cup and self._valve_open_for >= self.seal_time
        bits = 0
        for signal, on in ((self.io.vacuum_switch, sealed),
                           (self.io.rod_extended_switch, self.rod >= self.rod_travel - 1e-4),
                           (self.io.rod_retracted_switch, self.rod <= 1e-4)):
            if signal.level(on):
                bits |= 1 << signal.bit
        return bits


@runtime_checkable
class World(Protocol):
    """The emulated cell behind the controller.  All calls come from the controller's one thread."""

    def step(self, dt: float) -> None:
        """Let ``dt`` seconds pass with the latest joint targets and outputs."""
        ...

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        """The controller's joint position (rad) and velocity (rad/s) set-point for this period."""
        ...

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured joint positions (rad) and velocities (rad/s)."""
        ...

    def digital_out(self, bits: int) -> None:
        """The controller's digital output bit field (0-7 standard, 8-15 configurable, 16-17 tool)."""
        ...

    def digital_in(self) -> int:
        """The digital input bit field the world's sensors produce (same layout)."""
        ...

    @property
    def gripper(self) -> GripperModel:
        """The gripper the URCap socket talks to."""
        ...

    def safety_fault(self) -> str | None:
        """A reason to raise a protective stop now (e.g. a contact force above its limit), or None."""
        ...


class JointSpaceWorld:
    """Ideal joint tracking plus :class:`HandModel` and :class:`GripperModel`; no geometry, no contacts.

    Args:
        q0: initial joint positions, rad.
        io: the hand's wiring.
        extra_inputs: input bits held high regardless of the hand (e.g. a door switch).
    """

    def __init__(self, q0: np.ndarray | None = None, io: IOMap | None = None, extra_inputs: int = 0) -> None:
        self._q = np.zeros(6) if q0 is None else np.asarray(q0, float).copy()
        self._qd = np.zeros(6)
        self.hand = HandModel(io or IOMap())
        self._gripper = GripperModel()
        self.outputs = 0
        self.extra_inputs = extra_inputs
        self.fault: str | None = None

    def step(self, dt: float) -> None:
        self.hand.step(dt, self.outputs)
        self._gripper.step(dt)

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        self._q, self._qd = np.asarray(q, float).copy(), np.asarray(qd, float).copy()

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self._q.copy(), self._qd.copy()

    def digital_out(self, bits: int) -> None:
        self.outputs = bits

    def digital_in(self) -> int:
        return self.hand.inputs() | self.extra_inputs

    @property
    def gripper(self) -> GripperModel:
        return self._gripper

    def safety_fault(self) -> str | None:
        fault, self.fault = self.fault, None
        return fault
