"""The kinematic limits arm motions are planned within (``skills.trajectory``), SI units.

A module of its own, without the planners: the backends' settings declare lowered limits from it
when a scenario file is read, and reading a file must not load the kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.description import ur5_velocity_limits


@dataclass(frozen=True)
class MotionLimits:
    """Kinematic limits of arm motions, SI units.

    The defaults are brisk but well inside the UR5's capability, for a cell whose hand carries
    objects held by a suction seal:

    - joint velocity: ``velocity_scale`` (0.5) times the URDF limits (3.15 rad/s for the base,
      shoulder and elbow, 3.2 rad/s for the wrists, the datasheet's 180 deg/s), about 1.6 rad/s;
    - joint acceleration 8 rad/s^2: half speed in 0.2 s, as quick as UR's own fast moves, and
      moderate enough to keep the inertial load on a held object below its seal force;
    - joint jerk 60 rad/s^3: the acceleration ramps in 8/60 = 0.13 s, which does not excite the
      arm's structural modes or swing a held object;
    - Cartesian speed 0.5 m/s (half the UR5's 1 m/s tool speed), acceleration 3 m/s^2 and jerk
      40 m/s^3 (ramp 75 ms): the lines are approach, lift and push segments of a few centimetres
      where most of the time is spent accelerating;
    - angular speed 1.5 rad/s, acceleration 8 rad/s^2, jerk 60 rad/s^3 for the rotation part of a
      line (the wrist joints' own scale).

    Attributes:
        velocity_scale: fraction of the URDF joint velocity limits used, in (0, 1].
        joint_acceleration: rad/s^2, every joint.
        joint_jerk: rad/s^3, every joint.
        cartesian_speed: m/s of the hand frame's origin along a line.
        cartesian_acceleration: m/s^2.
        cartesian_jerk: m/s^3.
        angular_speed: rad/s of the hand frame's rotation along a line.
        angular_acceleration: rad/s^2.
        angular_jerk: rad/s^3.
    """

    velocity_scale: float = 0.5
    joint_acceleration: float = 8.0
    joint_jerk: float = 60.0
    cartesian_speed: float = 0.5
    cartesian_acceleration: float = 3.0
    cartesian_jerk: float = 40.0
    angular_speed: float = 1.5
    angular_acceleration: float = 8.0
    angular_jerk: float = 60.0

    def __post_init__(self) -> None:
        if not 0.0 < self.velocity_scale <= 1.0:
            raise ValueError(f"MotionLimits.velocity_scale must be in (0, 1], got {self.velocity_scale}")
        for name, value in vars(self).items():
            if not value > 0.0:
                raise ValueError(f"MotionLimits.{name} must be positive, got {value}")

    @classmethod
    def fast(cls) -> MotionLimits:
        """Production speed for a fenced cell: the UR5's full joint speed, 15 rad/s^2 and 150 rad/s^3
        (ramps of 0.1 s), and 1 m/s, 8 m/s^2, 150 m/s^3 along lines.  The inertial load on a
        held 0.3 kg object stays near 3 N, well under the 48 N seal."""
        return cls(velocity_scale=1.0, joint_acceleration=15.0, joint_jerk=150.0, cartesian_speed=1.0,
                   cartesian_acceleration=8.0, cartesian_jerk=150.0, angular_speed=3.0,
                   angular_acceleration=15.0, angular_jerk=150.0)

    @property
    def joint_velocity(self) -> np.ndarray:
        """(6,) joint velocity limits, rad/s: the URDF's scaled by ``velocity_scale``."""
        return self.velocity_scale * ur5_velocity_limits()
