"""The hardware-agnostic robot interface of a pick cell.

Everything above ``robots/`` (skills, behaviours, the cell) talks to the cell only through these
protocols, so the same code drives the PyBullet simulation and a real UR5.  A backend implements
:class:`Arm`, :class:`Hand`, :class:`Camera` and :class:`Clock` and bundles them in a
:class:`Robot`.

Conventions (docs/architecture.md, *Conventions*): SI units, poses as 4x4 homogeneous matrices named ``a_T_b`` (maps
b-coordinates into a), images as ``rgb`` uint8 HxWx3 and ``depth`` float32 HxW in metres with 0 or
NaN for "no reading", pixel coordinates as (row, col); the pinhole model itself is :mod:`robots.camera_geometry`.

Nothing here blocks: a motion command returns a :class:`MotionHandle` at once, and the motion
progresses as the owner of time calls :meth:`Clock.advance`.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from robots import camera_geometry

__all__ = [
    "Arm",
    "Camera",
    "CameraIntrinsics",
    "Clock",
    "Hand",
    "HandGeometry",
    "JointTrajectory",
    "MotionHandle",
    "MotionStatus",
    "RGBDFrame",
    "Robot",
    "SuctionAttempt",
    "SuctionOutcome",
]


class MotionStatus(enum.Enum):
    """Life cycle of a motion started through the interface."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    #: Stopped before its goal by an obstacle (a finger closing on an object, the rod touching a
    #: surface).  For force-limited hand motions this is the expected way to finish.
    BLOCKED = "blocked"
    CANCELLED = "cancelled"
    FAILED = "failed"


@runtime_checkable
class MotionHandle(Protocol):
    """A motion in progress: poll it each tick, cancel it to stop."""

    @property
    def status(self) -> MotionStatus: ...

    @property
    def message(self) -> str:
        """Why the motion is in its current status (empty while running normally)."""
        ...

    def done(self) -> bool:
        """True once the motion is no longer RUNNING."""
        ...

    def cancel(self) -> None:
        """Stop the motion where it is (the backend holds position)."""
        ...


@dataclass(frozen=True)
class JointTrajectory:
    """A time-parameterised joint trajectory sampled at a fixed rate.

    Attributes:
        times: (N,) seconds from the start, strictly increasing, ``times[0] == 0``.
        positions: (N, dof) joint positions, radians.
        velocities: (N, dof) joint velocities, rad/s.
        accelerations: (N, dof) joint accelerations, rad/s^2.  Planners that know them exactly
            (Ruckig) pass them; when omitted they are estimated from the velocities by finite
            differences (``numpy.gradient``; zero for a single sample).  A stop planned mid-motion
            starts from the acceleration sampled here, so it is continuous in acceleration.
    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.times)
        if n < 1:
            raise ValueError("a JointTrajectory needs at least one sample")
        if self.positions.shape[0] != n or self.velocities.shape != self.positions.shape:
            raise ValueError(
                f"JointTrajectory shapes disagree: times {self.times.shape}, positions "
                f"{self.positions.shape}, velocities {self.velocities.shape}"
            )
        if n > 1 and np.any(np.diff(self.times) <= 0):
            raise ValueError("JointTrajectory times must be strictly increasing")
        if self.accelerations is None:
            estimate = (np.gradient(self.velocities, self.times, axis=0) if n > 1
                        else np.zeros_like(self.velocities))
            object.__setattr__(self, "accelerations", estimate)
        elif self.accelerations.shape != self.positions.shape:
            raise ValueError(
                f"JointTrajectory shapes disagree: positions {self.positions.shape}, accelerations "
                f"{self.accelerations.shape}"
            )

    @property
    def duration(self) -> float:
        """Seconds from the first sample to the last."""
        return float(self.times[-1] - self.times[0])

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Linearly interpolated (positions, velocities) at ``t`` seconds, clamped to the ends."""
        q, v, _ = self.state(t)
        return q, v

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Linearly interpolated (positions rad, velocities rad/s, accelerations rad/s^2) at ``t``
        seconds; before the start the first sample, after the end the last position at rest."""
        q, v, acc = self.states(np.array([t], float))
        return q[0], v[0], acc[0]

    def states(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`state` at each of the K times ``t`` (s), on every row at once: (positions,
        velocities, accelerations), each (K, dof)."""
        t = np.asarray(t, float)
        q = np.empty((len(t), self.positions.shape[1]))
        v, acc = np.empty_like(q), np.empty_like(q)
        before, after = t <= self.times[0], t >= self.times[-1]
        q[after], v[after], acc[after] = self.positions[-1], 0.0, 0.0
        q[before], v[before], acc[before] = self.positions[0], self.velocities[0], self.accelerations[0]
        inside = ~(before | after)
        ti = t[inside]
        i = np.searchsorted(self.times, ti, side="right") - 1
        a = ((ti - self.times[i]) / (self.times[i + 1] - self.times[i]))[:, None]
        q[inside] = (1 - a) * self.positions[i] + a * self.positions[i + 1]
        v[inside] = (1 - a) * self.velocities[i] + a * self.velocities[i + 1]
        acc[inside] = (1 - a) * self.accelerations[i] + a * self.accelerations[i + 1]
        return q, v, acc


@runtime_checkable
class Arm(Protocol):
    """A position-controlled serial arm (the UR5)."""

    @property
    def joint_names(self) -> tuple[str, ...]: ...

    def joint_positions(self) -> np.ndarray:
        """Measured joint positions, radians, shape (dof,)."""
        ...

    def joint_velocities(self) -> np.ndarray:
        """Measured joint velocities, rad/s, shape (dof,)."""
        ...

    def follow(self, trajectory: JointTrajectory) -> MotionHandle:
        """Start following ``trajectory`` (replacing any active one) and return at once.

        The first sample should equal the current state; the backend does not re-time it.
        """
        ...

    def stop(self) -> None:
        """Hold the current position immediately (the protective stop).

        Smooth, jerk-limited stops are planned above this interface (skills) and sent with
        :meth:`follow`.
        """
        ...


class SuctionOutcome(enum.Enum):
    """Why a suction attempt held or not (the paper's failure cases made observable).

    ``EDGE``, ``CURVED`` and ``TOO_SMALL`` say why the rim found no seal on one surface: part of it
    hangs over the surface's edge (or over a step or ridge in it), the surface bends away under the
    rim more than the cup's bellows follow, or the face is narrower than the cup; ``LEAK`` is a seal
    that failed otherwise (a real cup's vacuum that does not build up, a pulled-off seal).
    """

    SEALED = "sealed"
    NO_CONTACT = "no contact"
    TWO_OBJECTS = "rim over two objects"
    TILTED = "tilted"
    LEAK = "leak"
    TOO_HEAVY = "too heavy"
    RELEASED = "released"
    EDGE = "rim over an edge"
    CURVED = "curvature beyond the bellows"
    TOO_SMALL = "surface too small"


@dataclass(frozen=True)
class SuctionAttempt:
    """The record of one vacuum-on attempt (or of how a held seal ended).

    Attributes:
        t: clock time of the outcome, seconds.
        outcome: what happened.
        detail: a human-readable explanation with the measured numbers.
        body: backend's id of the sealed body, or None (evaluation code only; behaviours must not
            use it to cheat).
    """

    t: float
    outcome: SuctionOutcome
    detail: str = ""
    body: int | None = None


@dataclass(frozen=True)
class HandGeometry:
    """Dimensions of the composite hand, metres, in the ``tool0`` frame (z along the hand axis).

    Attributes:
        finger_max_width: opening between the finger pads when fully open.
        finger_tip_z: distance from tool0 to the finger tips along z.
        rod_travel: push-rod stroke (the paper's 75 mm).
        cup_tip_z_retracted: distance from tool0 to the suction cup face, rod retracted.
        cup_radius: suction cup rim radius.
        max_seal_angle: largest angle between the cup axis and the surface normal that seals, rad.
        vacuum_force: holding force of a full seal, N (pressure difference x cup area).
    """

    finger_max_width: float
    finger_tip_z: float
    rod_travel: float
    cup_tip_z_retracted: float
    cup_radius: float
    max_seal_angle: float
    vacuum_force: float

    def cup_tip_z(self, extension: float) -> float:
        """Distance tool0 -> cup face at a rod ``extension`` (m)."""
        return self.cup_tip_z_retracted + extension


@runtime_checkable
class Hand(Protocol):
    """The composite hand: two parallel fingers, a push rod carrying a suction cup, a vacuum."""

    @property
    def geometry(self) -> HandGeometry: ...

    def finger_width(self) -> float:
        """Measured opening between the finger pads, metres."""
        ...

    def move_fingers(self, width: float, max_force: float = 40.0) -> MotionHandle:
        """Open or close the fingers to ``width`` metres with at most ``max_force`` N.

        Closing on an object ends BLOCKED, which is the normal outcome of a grasp.
        """
        ...

    def rod_extension(self) -> float:
        """Measured push-rod extension, metres in [0, geometry.rod_travel]."""
        ...

    def move_rod(self, extension: float) -> MotionHandle:
        """Extend or retract the rod; ends BLOCKED when the cup touches something first."""
        ...

    def set_vacuum(self, on: bool) -> None:
        """Switch the vacuum pump (on starts a suction attempt; off releases)."""
        ...

    def vacuum_on(self) -> bool: ...

    def vacuum_sealed(self) -> bool:
        """The vacuum sensor: True while the cup holds a seal."""
        ...

    def holding(self) -> bool:
        """True when the fingers are stopped on something (width above the closed width)."""
        ...

    def last_suction(self) -> SuctionAttempt | None:
        """The latest suction outcome (seal made, refused, or lost), or None before any."""
        ...


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics; ``K`` is 3x3 in pixels, image of ``height`` x ``width``."""

    K: np.ndarray
    width: int
    height: int

    @property
    def fx(self) -> float:
        return float(self.K[0, 0])

    @property
    def fy(self) -> float:
        return float(self.K[1, 1])

    @property
    def cx(self) -> float:
        return float(self.K[0, 2])

    @property
    def cy(self) -> float:
        return float(self.K[1, 2])


@dataclass(frozen=True)
class RGBDFrame:
    """One registered colour + depth capture.

    Attributes:
        rgb: uint8 HxWx3.
        depth: float32 HxW, metres along the optical axis; 0 or NaN where there is no reading.
        intrinsics: the pinhole model of both images.
        world_T_camera: 4x4 pose of the optical frame (x right, y down, z forward) in the world.
        t: clock time of the capture, seconds.
    """

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: CameraIntrinsics
    world_T_camera: np.ndarray
    t: float = 0.0
    meta: dict = field(default_factory=dict)
    _cloud: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        """(height, width) in pixels."""
        return self.depth.shape[0], self.depth.shape[1]

    def deproject(self, row: float, col: float, depth: float | None = None) -> np.ndarray:
        """World point (3,) of pixel (row, col) at ``depth`` metres (default: the measured one)."""
        z = float(self.depth[int(round(row)), int(round(col))]) if depth is None else float(depth)
        return camera_geometry.deproject_to_world(self.intrinsics, self.world_T_camera, row, col, z)

    def point_cloud(self) -> np.ndarray:
        """World points HxWx3 of every pixel (NaN where depth is missing), read-only.

        Computed once per frame: several consumers (workspace masks, push heights) share it.
        """
        if self._cloud is None:
            cloud = self._compute_point_cloud()
            cloud.flags.writeable = False
            object.__setattr__(self, "_cloud", cloud)
        return self._cloud

    def _compute_point_cloud(self) -> np.ndarray:
        return camera_geometry.world_points_of_depth(self.intrinsics, self.world_T_camera, self.depth)

    def project(self, point_world: np.ndarray) -> tuple[float, float]:
        """(row, col) of a world point (3,); inverse of :meth:`deproject`."""
        row, col = camera_geometry.project_to_pixels(self.intrinsics, self.world_T_camera, point_world)
        return float(row), float(col)


@runtime_checkable
class Camera(Protocol):
    """An RGB-D camera fixed over the workspace."""

    @property
    def intrinsics(self) -> CameraIntrinsics: ...

    def capture(self) -> RGBDFrame: ...


@runtime_checkable
class Clock(Protocol):
    """The cell's time.  The runner owns it: simulation steps physics, hardware waits.

    ``simulated`` says which time it is: True for a simulator's (it passes only when the runner
    advances it), False for wall time (hardware, or an emulator running in real time); the run
    report names the clock by it (``clock``, and ``sim_seconds`` only on simulated time).
    """

    simulated: bool

    def now(self) -> float:
        """Seconds since the cell started."""
        ...

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds of the world happen (all motions progress)."""
        ...


@dataclass
class Robot:
    """The parts of one cell, as the layers above see them.

    Attributes:
        arm, hand, camera, clock: the devices.
        control_period: seconds between two ticks of the runner (and of trajectory samples).
        world_T_base: 4x4 pose of the arm's base in the world.
        name: the backend's name, for reports.
        closer: releases the backend's resources (simulation client, connections), or None.
    """

    arm: Arm
    hand: Hand
    camera: Camera
    clock: Clock
    control_period: float = 0.02
    world_T_base: np.ndarray = field(default_factory=lambda: np.eye(4))
    name: str = "robot"
    closer: Callable[[], None] | None = None

    def close(self) -> None:
        """Release the backend's resources; safe to call twice."""
        if self.closer is not None:
            closer, self.closer = self.closer, None
            closer()
