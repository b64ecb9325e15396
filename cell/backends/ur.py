"""The ``ur`` backend: a real UR arm over ``ur-rtde``, the composite hand on its I/O, a RealSense camera.

There is no judge: the report says what the cell observed and "unknown" where only an oracle could
know.  Every motion is checked before it starts (:class:`robots.guarded.GuardedArm`): a trajectory
whose tool flange leaves the workspace box, or whose joint speeds exceed the limits, is refused with
a FAILED motion naming the sample and the bound.  See the documentation's "Real cells".
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cell.backends import Backend, BackendParts, BuildRequest
from cell.backends.ur_settings import BoxSettings, LimitsSettings, frequency_setting, guard, io_map_setting
from cell.errors import UserError
from cell.settings import REQUIRED, FilePath, Number, Text, section, setting


@dataclass(frozen=True)
class URSettings:
    """A real UR cell: where the controller is, how to drive it, where the camera is."""

    host: str = setting(Text(), "the controller's address (e.g. 192.168.1.10)", REQUIRED)
    frequency: float = frequency_setting()
    limits: LimitsSettings = section(LimitsSettings, "motion limits lowered below the production ones")
    workspace_box: BoxSettings = section(BoxSettings, "the box the tool flange must stay in (world frame)",
                                         required=True)
    io_map: Any = io_map_setting()
    camera_serial: str = setting(Text(), "the RealSense camera's serial number", REQUIRED)
    calibration: Path | None = setting(FilePath(), "the camera-to-robot calibration (`pickcell calibrate` writes it: "
                                       "`world_T_camera`, optionally `world_T_base`, 4x4)",
                                       default_doc="required, except for `pickcell calibrate`")
    lookahead_time: float = setting(Number(0.03, 0.2, " s"), "servoJ lookahead time", 0.1)
    gain: float = setting(Number(100.0, 2000.0), "servoJ gain", 300.0)
    seal_timeout: float = setting(Number(0.01, 10.0, " s"), "longest wait for the vacuum switch", 0.5)


def _where(scenario: Any, key: str) -> str:
    return f"{scenario.source}: backend.settings.{key}"


def _calibration(scenario: Any, path: Path | None) -> tuple[np.ndarray | None, np.ndarray]:
    """(world_T_camera or None, world_T_base) from the calibration file."""
    if path is None:
        return None, np.eye(4)
    from skills.calibration import CalibrationError, read_calibration

    try:  # the file `pickcell calibrate` writes (YAML; JSON is YAML too)
        world_T_camera = read_calibration(path)
        data = yaml.safe_load(path.read_text())
    except CalibrationError as exc:
        raise UserError(f"{_where(scenario, 'calibration')}: {exc}") from None
    value = data.get("world_T_base") if isinstance(data, dict) else None
    world_T_base = np.eye(4) if value is None else np.asarray(value, float)
    if world_T_base.shape != (4, 4):
        raise UserError(f"{_where(scenario, 'calibration')}: {path} needs world_T_base as a 4x4 matrix")
    return world_T_camera, world_T_base


def _realsense(scenario: Any, serial: str, world_T_camera: np.ndarray) -> Any:
    """The RealSense camera ``serial`` posed at ``world_T_camera`` (driver: ``robots.realsense``)."""
    try:
        from robots.realsense import RealSenseCamera  # type: ignore[import-not-found]
    except ImportError as exc:
        raise UserError(f"{_where(scenario, 'camera_serial')}: the RealSense camera driver (robots.realsense, "
                        f"pyrealsense2) is not available: {exc}") from None
    try:
        return RealSenseCamera.from_serial(serial, world_T_camera)
    except (RuntimeError, ValueError) as exc:
        raise UserError(f"{_where(scenario, 'camera_serial')}: camera {serial}: {exc}") from None


def _build(request: BuildRequest) -> BackendParts:
    from robots.ur.io_map import IOMap
    from robots.ur.robot import URConfig, connect_ur_robot

    scenario, settings = request.scenario, request.settings
    world_T_camera, world_T_base = _calibration(scenario, settings.calibration)
    if world_T_camera is None and request.calibrating:  # the rough guess a calibration starts from
        world_T_camera = scenario.layout().camera.world_T_camera()
    if world_T_camera is None:
        raise UserError(f"{_where(scenario, 'calibration')}: required, the camera-to-robot calibration file")
    camera = _realsense(scenario, settings.camera_serial, world_T_camera)
    config = URConfig(settings.host, frequency=settings.frequency, io_map=settings.io_map or IOMap(),
                      lookahead_time=settings.lookahead_time, gain=settings.gain, seal_timeout=settings.seal_timeout,
                      world_T_base=world_T_base)
    try:
        robot = connect_ur_robot(config, camera)
    except RuntimeError as exc:
        raise UserError(f"{_where(scenario, 'host')}: cannot connect to the UR controller {settings.host}: {exc}"
                        ) from None
    limits = settings.limits.motion_limits()
    health = robot.arm.health
    guard(robot, settings.workspace_box.box(), limits)
    return BackendParts(robot, None, robot.close, limits, health=health)


UR = Backend("ur", "a real UR arm (ur-rtde), the hand on its I/O, a RealSense camera", URSettings, _build,
             judged=False, realtime=True)
