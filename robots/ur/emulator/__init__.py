"""A loopback UR controller emulator for the real ``ur-rtde`` client (``pickcell emulate-ur``)."""

from robots.ur.emulator.controller import Controller, ControllerConfig
from robots.ur.emulator.emulator import EmulatorPorts, URControllerEmulator, check_loopback_host
from robots.ur.emulator.process import EmulatorProcess
from robots.ur.emulator.world import GripperModel, HandModel, JointSpaceWorld, World

__all__ = [
    "Controller",
    "ControllerConfig",
    "EmulatorPorts",
    "EmulatorProcess",
    "GripperModel",
    "HandModel",
    "JointSpaceWorld",
    "URControllerEmulator",
    "World",
    "check_loopback_host",
]
