"""The simulated composite hand: coupled parallel fingers, the push rod and the suction cup."""

from __future__ import annotations

import collections

import numpy as np

from robots.interface import HandGeometry, MotionStatus, SuctionAttempt
from robots.motion import DeviceMotion
from robots.pybullet.bullet import pb
from robots.pybullet.suction import SuctionCup
from robots.pybullet.world import SimWorld

#: A motion is over when its joint is this close to the target, m.
POSITION_TOLERANCE = 1e-3
#: A motion that advanced less than STALL_PROGRESS (m) over the last STALL_STEPS physics steps is blocked.
STALL_PROGRESS = 5e-4
STALL_STEPS = 12
#: Push-rod force of the pneumatic cylinder, N.
ROD_FORCE = 25.0
#: Speeds of the pneumatic rod and of the finger opening (both fingers together), m/s.
ROD_SPEED = 0.5
FINGER_SPEED = 0.4
#: Fingers read as holding something when stopped at least this far from closed, m.
HOLDING_MIN_WIDTH = 0.004


class _PrismaticServo:
    """Force-limited position control of one or more prismatic joints sharing one target."""

    def __init__(self, world: SimWorld, body: int, joints: list[int], scale: float, max_speed: float) -> None:
        self._world = world
        self._body = body
        self._joints = joints
        self._scale = scale  # joint value = scale * commanded value
        self._max_speed = max_speed
        self.target = self.position()
        self.force = 20.0
        self.motion: DeviceMotion | None = None
        self._recent: collections.deque[float] = collections.deque(maxlen=STALL_STEPS)
        self._sent: tuple[float, float] | None = None  # the (target, force) the joints' motors hold

    def position(self) -> float:
        states = pb.getJointStates(self._body, self._joints, physicsClientId=self._world.client)
        return float(np.mean([s[0] for s in states])) / self._scale

    def start(self, target: float, force: float) -> DeviceMotion:
        if self.motion is not None:
            self.motion.finish(MotionStatus.CANCELLED, "replaced by a new command")
        self.target = target
        self.force = force
        self._recent.clear()
        self.motion = DeviceMotion(on_cancel=self._hold_here)
        return self.motion

    def _hold_here(self) -> None:
        self.target = self.position()
        self.motion = None

    def step(self) -> None:
        if self._sent != (self.target, self.force):  # a motor keeps its command: send only a new one
            for j in self._joints:
                pb.setJointMotorControl2(self._body, j, pb.POSITION_CONTROL, targetPosition=self.target * self._scale,
                                         force=self.force, maxVelocity=self._max_speed * self._scale,
                                         physicsClientId=self._world.client)
            self._sent = (self.target, self.force)
        if self.motion is None:
            return
        position = self.position()
        if abs(position - self.target) <= POSITION_TOLERANCE:
            self.motion.finish(MotionStatus.SUCCEEDED)
            self.motion = None
            return
        full = len(self._recent) == STALL_STEPS
        progress = abs(self._recent[0] - self.target) - abs(position - self.target) if full else np.inf
        self._recent.append(position)
        if progress < STALL_PROGRESS:
            self.motion.finish(MotionStatus.BLOCKED, f"stopped at {position * 1e3:.1f} mm")
            self.motion = None


class SimHand:
    """The :class:`robots.interface.Hand` of the simulated cell."""

    def __init__(
        self,
        world: SimWorld,
        body: int,
        finger_joints: list[int],
        rod_joint: int,
        cup_link: int,
        geometry: HandGeometry,
        suction: SuctionCup,
    ) -> None:
        self._geometry = geometry
        # finger joints are half the opening each
        self._fingers = _PrismaticServo(world, body, finger_joints, scale=0.5, max_speed=FINGER_SPEED)
        self._rod = _PrismaticServo(world, body, [rod_joint], scale=1.0, max_speed=ROD_SPEED)
        self._rod.force = ROD_FORCE
        self._suction = suction
        world.on_pre_step(self._fingers.step)
        world.on_pre_step(self._rod.step)

    @property
    def geometry(self) -> HandGeometry:
        return self._geometry

    @property
    def suction(self) -> SuctionCup:
        return self._suction

    def finger_width(self) -> float:
        return self._fingers.position()

    def move_fingers(self, width: float, max_force: float = 40.0) -> DeviceMotion:
        width = float(np.clip(width, 0.0, self._geometry.finger_max_width))
        return self._fingers.start(width, max_force)

    def rod_extension(self) -> float:
        return self._rod.position()

    def move_rod(self, extension: float) -> DeviceMotion:
        extension = float(np.clip(extension, 0.0, self._geometry.rod_travel))
        return self._rod.start(extension, ROD_FORCE)

    def set_vacuum(self, on: bool) -> None:
        self._suction.set_vacuum(on)

    def vacuum_on(self) -> bool:
        return self._suction.vacuum_on()

    def vacuum_sealed(self) -> bool:
        return self._suction.sealed()

    def holding(self) -> bool:
        width = self.finger_width()
        closing_on_something = self._fingers.target < width - POSITION_TOLERANCE
        return closing_on_something and width >= HOLDING_MIN_WIDTH

    def last_suction(self) -> SuctionAttempt | None:
        return self._suction.last()

    def hold_targets(self, finger_width: float, rod_extension: float) -> None:
        """Make the servos hold these values (after the joints were reset at scene set-up)."""
        self._fingers.target = finger_width
        self._rod.target = rod_extension
