"""Settings the UR backends share (``ur`` and ``ur-emulated``): motion limits, the workspace box, the
hand's wiring, the controller's rate; and the safety wrapper every motion goes through."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from cell.errors import shown
from cell.settings import Invalid, Kind, Number, Numbers, setting
from robots.guarded import GuardedArm, WorkspaceBox
from skills.limits import MotionLimits

_FAST = MotionLimits.fast()


@dataclass(frozen=True)
class LimitsSettings:
    """Production limits (``MotionLimits.fast()``) lowered for a cautious first run."""

    velocity_scale: float | None = setting(Number(1e-3, 1.0), "fraction of the arm's joint speed limits",
                                           default_doc="1")
    joint_acceleration: float | None = setting(Number(1e-3, _FAST.joint_acceleration, " rad/s²"),
                                               "joint acceleration limit", default_doc=f"{_FAST.joint_acceleration:g}")
    cartesian_speed: float | None = setting(Number(1e-3, _FAST.cartesian_speed, " m/s"), "tool speed limit on "
                                            "straight lines", default_doc=f"{_FAST.cartesian_speed:g}")
    cartesian_acceleration: float | None = setting(Number(1e-3, _FAST.cartesian_acceleration, " m/s²"),
                                                   "tool acceleration limit on straight lines",
                                                   default_doc=f"{_FAST.cartesian_acceleration:g}")

    def motion_limits(self) -> MotionLimits:
        """The production limits with the given fields lowered."""
        return replace(_FAST, **{f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name)})


@dataclass(frozen=True)
class BoxSettings:
    """An axis-aligned box the tool flange must stay in, world frame."""

    min: tuple[float, float, float] = setting(Numbers((3,)), "its low corner (x, y, z)", None, default_doc="required")
    max: tuple[float, float, float] = setting(Numbers((3,)), "its high corner (x, y, z)", None, default_doc="required")

    def validate(self, node: Any) -> None:
        for corner in ("min", "max"):
            if not node.has(corner):
                node.problem(corner, "missing (required)")
        if self.min is not None and self.max is not None and np.any(np.asarray(self.min) >= np.asarray(self.max)):
            node.problem(None, f"min {list(self.min)} is not below max {list(self.max)}")

    def box(self) -> WorkspaceBox:
        return WorkspaceBox(np.asarray(self.min, float), np.asarray(self.max, float))


@dataclass(frozen=True)
class IOMapKind(Kind):
    """The hand's wiring: ``{signal: bit}`` or ``{signal: {bit: n, active_high: bool}}`` (robots.ur.io_map)."""

    def read(self, value: Any, context: Mapping[str, Any]) -> Any:
        from robots.ur.io_map import DigitalSignal, IOMap

        if not isinstance(value, dict):
            raise Invalid(f"expected a mapping of signal names, got {shown(value)}")
        names = [f.name for f in fields(IOMap)]
        signals = {}
        for name, entry in value.items():
            if name not in names:
                raise Invalid(f"unknown signal {shown(name)} (known: {', '.join(names)})")
            bit, high = (entry.get("bit"), entry.get("active_high", True)) if isinstance(entry, dict) else (entry, True)
            if isinstance(bit, bool) or not isinstance(bit, int) or not isinstance(high, bool):
                raise Invalid(f"{name}: {shown(entry)} is not a bit number or {{bit: n, active_high: true|false}}")
            try:
                signals[name] = DigitalSignal(bit, high)
            except ValueError as exc:
                raise Invalid(f"{name}: {exc}") from None
        try:
            return IOMap(**signals)
        except ValueError as exc:
            raise Invalid(str(exc)) from None

    def allowed(self) -> str:
        return "`{signal: bit}` or `{signal: {bit: n, active_high: true\\|false}}`"


def frequency_setting() -> Any:
    """The RTDE rate, Hz (CB3: 125, e-Series: 500)."""
    return setting(Number(10.0, 1000.0, " Hz"), "the controller's RTDE rate (CB3 125, e-Series 500)", 125.0)


def io_map_setting() -> Any:
    """The hand's wiring (default: robots/ur/io_map.py's)."""
    return setting(IOMapKind(), "the hand's wiring to the controller's digital I/O (bits 0-7 standard, 8-15 "
                   "configurable, 16-17 tool)", default_doc="the default wiring (robots/ur/io_map.py)")


def guard(robot: Any, box: WorkspaceBox | None, limits: MotionLimits) -> None:
    """Put the robot's arm behind a :class:`~robots.guarded.GuardedArm` at ``limits``' joint speeds."""
    from skills.kinematics import Kinematics

    robot.arm = GuardedArm(robot.arm, Kinematics().fk, box, limits.joint_velocity, robot.world_T_base)
