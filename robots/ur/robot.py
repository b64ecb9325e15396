"""Assemble a :class:`robots.interface.Robot` from a UR controller, its I/O and a camera.

``connect_ur_robot(URConfig(host=...), camera)`` opens the ``ur-rtde`` interfaces, activates the
gripper, and returns a Robot whose ``clock`` is a :class:`~robots.ur.clock.WallClock` at the
controller's RTDE period and whose ``close()`` stops the arm, closes the valves and releases every
connection (see ``robots.ur.connection`` for why a dropped link is released differently).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from robots.description import COMPOSITE_HAND
from robots.interface import Camera, HandGeometry, Robot
from robots.ur.arm import URArm
from robots.ur.clock import WallClock
from robots.ur.connection import open_io, release
from robots.ur.gripper import FingerDriver, RobotiqSocketGripper
from robots.ur.hand import URHand
from robots.ur.io_map import IOMap

__all__ = ["UR_HAND", "URConfig", "connect_ur_robot"]

#: The composite hand with Robotiq 2F-85 fingers (85 mm stroke).
UR_HAND: HandGeometry = dataclasses.replace(COMPOSITE_HAND, finger_max_width=0.085)


@dataclass(frozen=True)
class URConfig:
    """How to reach and drive one UR cell.

    Attributes:
        host: controller address.
        frequency: RTDE rate, Hz; the control period is its inverse (CB3: 125, e-Series: 500).
        io_map: the hand's wiring.
        geometry: the hand's dimensions (``finger_max_width`` must be the gripper's stroke).
        gripper_port: the Robotiq URCap socket.
        lookahead_time, gain: servoJ parameters.
        seal_timeout: longest wait for the vacuum switch, s.
        world_T_base: 4x4 pose of the arm's base in the world.
    """

    host: str
    frequency: float = 125.0
    io_map: IOMap = field(default_factory=IOMap)
    geometry: HandGeometry = UR_HAND
    gripper_port: int = 63352
    lookahead_time: float = 0.1
    gain: float = 300.0
    seal_timeout: float = 0.5
    world_T_base: np.ndarray = field(default_factory=lambda: np.eye(4))


def connect_ur_robot(config: URConfig, camera: Camera, fingers: FingerDriver | None = None) -> Robot:
    """Connect to the controller at ``config.host`` and return the cell as a Robot.

    Args:
        config: where and how.
        camera: the cell's RGB-D camera.
        fingers: a finger driver (default: the Robotiq socket gripper on ``config.gripper_port``).
    """
    clock = WallClock(1.0 / config.frequency)
    arm = URArm(config.host, clock, config.lookahead_time, config.gain, frequency=config.frequency)
    io = hand = None
    try:
        io = open_io(config.host)
        fingers = fingers or RobotiqSocketGripper(config.host, config.gripper_port, config.geometry.finger_max_width)
        hand = URHand(clock, arm.receive, io, fingers, config.geometry, config.io_map, config.seal_timeout,
                      link_health=arm.health)
    except BaseException:
        if fingers is not None:
            fingers.close()
        release(io, True, f"{config.host} io")
        arm.close()
        clock.close()
        raise

    def close() -> None:
        problem = arm.health()
        link_ok = not ("stalled" in problem or problem.startswith("connection"))
        if link_ok:
            hand.close()
        else:
            hand.fingers.close()
        release(io, link_ok, f"{config.host} io")
        arm.close()
        clock.close()

    return Robot(arm=arm, hand=hand, camera=camera, clock=clock, control_period=clock.period,
                 world_T_base=np.asarray(config.world_T_base, float), name=f"ur@{config.host}", closer=close)
