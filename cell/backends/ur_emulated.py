"""The ``ur-emulated`` backend: the real ``ur-rtde`` client against a loopback UR controller emulator.

The emulator runs in its own process and its world is the same PyBullet cell
(``robots.ur.emulator.sim_world``), driven through the real client exactly as a real arm is; the
simulated camera renders here from a replica of the emulator's scene (poses over the emulator
process's pipe), and the emulator's oracle answers over it.  It binds 127.0.0.x only.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Any

from cell.backends import Backend, BackendParts, BuildRequest
from cell.backends.ur_settings import BoxSettings, LimitsSettings, frequency_setting, guard, io_map_setting
from cell.errors import UserError, shown
from cell.judge import SimJudge
from cell.settings import Invalid, Kind, Number, section, setting
from robots.ur.emulator.world import DEFAULT_FORCE_LIMIT


@dataclass(frozen=True)
class LoopbackHost(Kind):
    """An IPv4 address in 127.0.0.0/24."""

    def read(self, value: Any, context: Any) -> str:
        from robots.ur.emulator.emulator import check_loopback_host

        if not isinstance(value, str):
            raise Invalid(f"expected an address 127.0.0.x, got {shown(value)}")
        try:
            return check_loopback_host(value)
        except ValueError as exc:
            raise Invalid(str(exc)) from None

    def allowed(self) -> str:
        return "127.0.0.x"


@dataclass(frozen=True)
class EmulatedSettings:
    """The emulated UR cell: where the emulator listens, and the controller's behaviour."""

    host: str | None = setting(LoopbackHost(), "the emulator's address", default_doc="a free 127.0.0.x")
    frequency: float = frequency_setting()
    force_limit: float = setting(Number(1.0, 10000.0, " N"), "contact force above which the emulated "
                                 "controller raises a protective stop", DEFAULT_FORCE_LIMIT)
    protective_stop_holdoff: float = setting(Number(0.0, 60.0, " s"), "how long a protective stop holds before "
                                             "it may be unlocked", 5.0)
    limits: LimitsSettings = section(LimitsSettings, "motion limits lowered below the production ones")
    workspace_box: BoxSettings | None = section(BoxSettings, "the box the tool flange must stay in (world frame)",
                                                optional=True, default_doc="none")
    io_map: Any = io_map_setting()


def _build(request: BuildRequest) -> BackendParts:
    from robots.description import COMPOSITE_HAND
    from robots.ur.emulator import ControllerConfig
    from robots.ur.emulator.remote import free_loopback_host, start_emulated_cell
    from robots.ur.io_map import IOMap
    from robots.ur.robot import URConfig, connect_ur_robot

    scenario, settings = request.scenario, request.settings
    io_map = settings.io_map or IOMap()
    config = ControllerConfig(frequency=settings.frequency, protective_stop_holdoff=settings.protective_stop_holdoff)
    started = time.perf_counter()
    try:
        host = settings.host or free_loopback_host()
        _say(f"starting the emulated UR controller on {host} (its own process, simulating the scenario's cell) ...")
        emulated = start_emulated_cell(scenario.layout(), scenario.object_specs(request.seed), request.seed, host,
                                       io_map, settings.force_limit, config)
    except (OSError, RuntimeError, TimeoutError, ValueError) as exc:
        raise UserError(f"{scenario.source}: cannot start the emulated UR controller: {exc}") from None
    _say(f"emulated controller up after {time.perf_counter() - started:.1f} s; connecting the ur-rtde client to "
         f"{emulated.host} (RTDE control and receive, I/O, dashboard) ...")
    started = time.perf_counter()
    try:
        robot = connect_ur_robot(URConfig(emulated.host, frequency=settings.frequency, io_map=io_map,
                                          geometry=COMPOSITE_HAND), emulated.camera)
    except BaseException:
        emulated.close()
        raise
    _say(f"ur-rtde client connected after {time.perf_counter() - started:.1f} s")
    robot.name = f"ur-emulated@{emulated.host}"
    health = robot.arm.health
    limits = settings.limits.motion_limits()
    box = settings.workspace_box.box() if settings.workspace_box is not None else None
    guard(robot, box, limits)

    def close() -> None:
        try:
            robot.close()
        finally:
            emulated.close()

    return BackendParts(robot, SimJudge(emulated.oracle, "the emulator's oracle (absent on a real cell)"), close,
                        limits, health=health, emulator=emulated.emulator)


def _say(message: str) -> None:
    """One line of what the backend is doing while it starts (stderr: the start takes seconds)."""
    print(f"ur-emulated: {message}", file=sys.stderr, flush=True)


def _show_board(parts: BackendParts, layout: Any, image: Any, size: tuple[float, float], tool_T_board: Any) -> Any:
    """The board drawn in the emulated camera's replica of the scene; the camera's pose is the layout's."""
    parts.robot.camera.attach_board(image, size, tool_T_board)
    return layout.camera.world_T_camera()


UR_EMULATED = Backend("ur-emulated", "the real ur-rtde client against a loopback UR controller emulator backed by "
                      "the simulator", EmulatedSettings, _build, judged=True, realtime=True, show_board=_show_board)
