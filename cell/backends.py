"""Where a cell runs: the one place that builds a backend's Robot (and its judge, where one exists).

``make_backend(scenario, kind, seed, gui)`` returns :class:`BackendParts`: the
:class:`robots.interface.Robot` the tree drives, the :class:`~cell.judge.SimJudge` (None on a real
cell) and the closer.  Kinds (a scenario's ``backend.kind``, or ``pickcell run|eval --backend``):

- ``sim``: the PyBullet cell in this process; judged by the simulator's ground truth.
- ``ur-emulated``: a loopback UR controller emulator in its own process whose world is the same
  PyBullet cell (``robots.ur.emulator.sim_world``), driven through the real ``ur-rtde`` client
  exactly as a real arm is; the simulated camera renders here from a replica of the emulator's
  scene (poses over the emulator process's pipe), and the emulator's oracle answers over it.
  Settings: ``host`` (a 127.0.0.x; default a free one),
  ``frequency`` (Hz, default 125), ``force_limit`` (N, default 250), ``protective_stop_holdoff``
  (s, default 5), and the ``ur`` settings ``limits``, ``workspace_box``, ``io_map``.
- ``ur``: a real UR arm (see the README, "Running on a real cell").  Settings: ``host``
  (required), ``frequency`` (Hz, 125 on a CB3, 500 on an e-Series), ``limits`` (``velocity_scale``
  in (0, 1], ``joint_acceleration`` rad/s^2, ``cartesian_speed`` m/s, ``cartesian_acceleration``
  m/s^2), ``workspace_box`` (required: ``{min: [x, y, z], max: [x, y, z]}``, metres, world frame),
  ``io_map`` (``{signal: bit}`` or ``{signal: {bit, active_high}}``), ``camera_serial``,
  ``calibration`` (the file ``pickcell calibrate`` writes: ``world_T_camera`` and optionally ``world_T_base``, 4x4,
  written by calibration; relative to the scenario's folder), ``lookahead_time`` and ``gain``
  (servoJ), ``seal_timeout`` (s).

Every motion on a ``ur`` kind is checked before it starts (:class:`GuardedArm`): a trajectory whose
tool flange leaves the workspace box, or whose joint speeds exceed the limits, is refused with a
FAILED motion naming the sample and the bound.  Bad settings are a :class:`~cell.errors.UserError`
naming the key, found before anything connects.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cell.errors import UserError, shown
from cell.judge import SimJudge
from robots.interface import JointTrajectory, MotionHandle, MotionStatus, Robot
from skills.kinematics import Kinematics
from skills.trajectory import MotionLimits

__all__ = ["BackendParts", "GuardedArm", "WorkspaceBox", "make_backend", "parse_io_map", "parse_limits"]

KINDS = ("sim", "ur", "ur-emulated")
#: Tolerance on the joint speed check: a planner's limit, not a cap on its rounding, rad/s.
SPEED_SLACK = 1e-3


@dataclass
class BackendParts:
    """What :func:`make_backend` built.

    Attributes:
        robot: the devices the tree drives.
        judge: the oracle's verdicts, or None on a real cell.
        closer: releases everything (robot, emulator process); idempotent.
        limits: the motion limits the skills plan with.
        health: why the robot cannot move now ("" when it can), or None where a backend cannot fail
            so (the simulator); the cell stops the run with it.
        emulator: the emulator process of ``ur-emulated`` (fault injection in tests), else None.
        kind: the backend's kind.
        sim: the simulated cell of ``sim`` (its films and ground truth), else None.
    """

    robot: Robot
    judge: SimJudge | None
    closer: Callable[[], None]
    limits: MotionLimits
    health: Callable[[], str] | None = None
    emulator: Any = None
    kind: str = "sim"
    sim: Any = None  # the SimCell of the sim backend (recording, tests), else None

    def __iter__(self):
        """``robot, judge, closer = make_backend(...)``."""
        return iter((self.robot, self.judge, self.closer))


@dataclass(frozen=True)
class WorkspaceBox:
    """An axis-aligned box the tool flange must stay in, metres in the world frame."""

    low: np.ndarray
    high: np.ndarray

    def outside(self, point: np.ndarray) -> bool:
        return bool(np.any(point < self.low) or np.any(point > self.high))


class _Refused:
    """A motion refused before it started (FAILED with the reason)."""

    def __init__(self, message: str) -> None:
        self._message = message

    @property
    def status(self) -> MotionStatus:
        return MotionStatus.FAILED

    @property
    def message(self) -> str:
        return self._message

    def done(self) -> bool:
        return True

    def cancel(self) -> None:
        pass


class GuardedArm:
    """An arm whose every trajectory is checked before it is sent: joint speeds within
    ``max_speed`` (rad/s, per joint) and the tool flange (``tool0``, by forward kinematics of every
    sample) inside ``box``.  A refused trajectory returns a FAILED motion at once and the arm
    holds.  Everything else is the wrapped arm's."""

    def __init__(self, arm: Any, kinematics: Kinematics, box: WorkspaceBox | None, max_speed: np.ndarray,
                 world_T_base: np.ndarray | None = None) -> None:
        self._arm, self._kinematics, self.box, self.max_speed = arm, kinematics, box, np.asarray(max_speed, float)
        self._world_T_base = np.eye(4) if world_T_base is None else np.asarray(world_T_base, float)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._arm, name)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._arm.joint_names

    def joint_positions(self) -> np.ndarray:
        return self._arm.joint_positions()

    def joint_velocities(self) -> np.ndarray:
        return self._arm.joint_velocities()

    def stop(self) -> None:
        self._arm.stop()

    def check(self, trajectory: JointTrajectory) -> str:
        """Why ``trajectory`` is refused ("" when it is not)."""
        over = np.abs(trajectory.velocities) - self.max_speed
        if np.any(over > SPEED_SLACK):
            i, j = np.unravel_index(int(np.argmax(over)), over.shape)
            speed = abs(trajectory.velocities[i, j])
            return (f"refused: joint {j} at {speed:.3f} rad/s at t={trajectory.times[i]:.3f} s "
                    f"exceeds the speed limit of {self.max_speed[j]:.3f} rad/s")
        if self.box is not None:
            for t, q in zip(trajectory.times, trajectory.positions, strict=True):
                p = (self._world_T_base @ self._kinematics.fk(q))[:3, 3]
                if self.box.outside(p):
                    return (f"refused: the tool flange would reach {np.round(p, 3).tolist()} m at t={t:.3f} s, outside "
                            f"the workspace box {self.box.low.tolist()}..{self.box.high.tolist()} m")
        return ""

    def follow(self, trajectory: JointTrajectory) -> MotionHandle:
        problem = self.check(trajectory)
        if problem:
            self._arm.stop()
            return _Refused(problem)
        return self._arm.follow(trajectory)


# ---------------------------------------------------------------------------------------------- settings

def _where(scenario: Any, key: str) -> str:
    return f"{scenario.source}: backend.settings.{key}"


def _number(scenario: Any, settings: Mapping, key: str, default: float | None, low: float, high: float,
            prefix: str = "") -> float | None:
    value = settings.get(key, default)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not low <= float(value) <= high:
        raise UserError(f"{_where(scenario, prefix + key)}: {value!r} is not a number in [{low:g}, {high:g}]")
    return float(value)


def _vector(scenario: Any, value: Any, key: str, n: int) -> np.ndarray:
    if (not isinstance(value, list | tuple) or len(value) != n
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)):
        raise UserError(f"{_where(scenario, key)}: {value!r} is not a list of {n} numbers")
    return np.asarray(value, float)


def parse_limits(scenario: Any, settings: Mapping) -> MotionLimits:
    """``limits``: the production limits (:meth:`MotionLimits.fast`) with the given fields lowered."""
    given = settings.get("limits") or {}
    if not isinstance(given, Mapping):
        raise UserError(f"{_where(scenario, 'limits')}: expected a mapping, got {given!r}")
    fast = MotionLimits.fast()
    bounds = {"velocity_scale": 1.0, "joint_acceleration": fast.joint_acceleration,
              "cartesian_speed": fast.cartesian_speed, "cartesian_acceleration": fast.cartesian_acceleration}
    changes = {}
    for key in given:
        if key not in bounds:
            raise UserError(f"{_where(scenario, 'limits')}: unknown limit {key!r} (known: {', '.join(bounds)})")
        changes[key] = _number(scenario, given, key, None, 1e-3, bounds[key], "limits.")
        if changes[key] is None:
            del changes[key]
    try:
        return replace(fast, **changes)
    except ValueError as exc:
        raise UserError(f"{_where(scenario, 'limits')}: {exc}") from None


def parse_box(scenario: Any, settings: Mapping, required: bool) -> WorkspaceBox | None:
    value = settings.get("workspace_box")
    if value is None:
        if required:
            raise UserError(f"{_where(scenario, 'workspace_box')}: required for a real arm "
                            "({min: [x, y, z], max: [x, y, z]} in metres, world frame)")
        return None
    if not isinstance(value, Mapping) or set(value) != {"min", "max"}:
        raise UserError(f"{_where(scenario, 'workspace_box')}: expected {{min: [x, y, z], max: [x, y, z]}}, "
                        f"got {value!r}")
    low = _vector(scenario, value["min"], "workspace_box.min", 3)
    high = _vector(scenario, value["max"], "workspace_box.max", 3)
    if np.any(low >= high):
        raise UserError(f"{_where(scenario, 'workspace_box')}: min {low.tolist()} is not below max {high.tolist()}")
    return WorkspaceBox(low, high)


def parse_io_map(scenario: Any, settings: Mapping) -> Any:
    """``io_map``: ``{signal: bit}`` or ``{signal: {bit: n, active_high: bool}}`` (see robots.ur.io_map)."""
    from robots.ur.io_map import DigitalSignal, IOMap

    given = settings.get("io_map") or {}
    if not isinstance(given, Mapping):
        raise UserError(f"{_where(scenario, 'io_map')}: expected a mapping of signal names, got {given!r}")
    names = [f for f in IOMap.__dataclass_fields__]
    signals = {}
    for name, value in given.items():
        if name not in names:
            raise UserError(f"{_where(scenario, 'io_map')}: unknown signal {name!r} (known: {', '.join(names)})")
        if isinstance(value, Mapping):
            bit, high = value.get("bit"), value.get("active_high", True)
        else:
            bit, high = value, True
        if isinstance(bit, bool) or not isinstance(bit, int) or not isinstance(high, bool):
            raise UserError(f"{_where(scenario, f'io_map.{name}')}: {value!r} is not a bit number "
                            "or {bit: n, active_high: true|false}")
        try:
            signals[name] = DigitalSignal(bit, high)
        except ValueError as exc:
            raise UserError(f"{_where(scenario, f'io_map.{name}')}: {exc}") from None
    try:
        return IOMap(**signals)
    except ValueError as exc:
        raise UserError(f"{_where(scenario, 'io_map')}: {exc}") from None


def _calibration(scenario: Any, settings: Mapping) -> tuple[np.ndarray | None, np.ndarray]:
    """(world_T_camera or None, world_T_base) from the ``calibration`` file."""
    name = settings.get("calibration")
    if name is None:
        return None, np.eye(4)
    path = Path(name)
    if not path.is_absolute():
        path = Path(scenario.folder) / path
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


def _check_keys(scenario: Any, settings: Mapping, known: tuple[str, ...]) -> None:
    for key in settings:
        if key not in known:
            raise UserError(f"{_where(scenario, key)}: unknown setting (known: {', '.join(known)})")


UR_KEYS = ("host", "frequency", "limits", "workspace_box", "io_map", "camera_serial", "calibration", "lookahead_time",
           "gain", "seal_timeout")
EMULATED_KEYS = ("host", "frequency", "limits", "workspace_box", "io_map", "force_limit", "protective_stop_holdoff")


# ---------------------------------------------------------------------------------------------- building

def make_backend(scenario: Any, kind: str | None = None, seed: int = 0, gui: bool = False,
                 settings: Mapping | None = None, calibrating: bool = False) -> BackendParts:
    """Build the backend ``kind`` (default the scenario's ``backend.kind``) for ``scenario``.

    ``settings`` override the scenario's ``backend.settings`` key by key (tests: a host of their own).
    ``calibrating``: for ``pickcell calibrate`` -- a ``ur`` cell without a calibration file yet poses
    its camera at the layout's nominal mount (the rough guess the calibration starts from).
    """
    kind = kind or scenario.backend.kind
    if kind not in KINDS:
        raise UserError(f"unknown backend {kind!r} (known: {', '.join(KINDS)})")
    merged = {**dict(scenario.backend.settings or {}), **dict(settings or {})}
    if gui and kind != "sim":
        raise UserError(f"--gui shows the simulator's window; the {kind} backend has none")
    if kind == "sim":
        return _sim(scenario, seed, gui, merged)
    if kind == "ur-emulated":
        return _ur_emulated(scenario, seed, merged)
    return _ur(scenario, merged, calibrating)


def _sim(scenario: Any, seed: int, gui: bool, settings: Mapping) -> BackendParts:
    from robots.pybullet import build_sim_cell

    # the one sim setting (others, a real cell's, are left for that backend): ``arm_visuals: false``
    # builds the arm without its visual meshes (``build_sim_cell``), for headless runs that film nothing
    arm_visuals = settings.get("arm_visuals", True)
    if not isinstance(arm_visuals, bool):
        raise UserError(f"{_where(scenario, 'arm_visuals')}: give true or false, got {shown(arm_visuals)}")
    if gui and not arm_visuals:
        raise UserError(f"{_where(scenario, 'arm_visuals')}: --gui shows the arm; leave arm_visuals out")
    sim = build_sim_cell(scenario.layout(), scenario.object_specs(seed), seed=seed, gui=gui, arm_visuals=arm_visuals)
    return BackendParts(sim.robot, SimJudge(sim), sim.robot.close, MotionLimits.fast(), kind="sim", sim=sim)


def _guard(robot: Robot, box: WorkspaceBox | None, limits: MotionLimits) -> None:
    robot.arm = GuardedArm(robot.arm, Kinematics(), box, limits.joint_velocity, robot.world_T_base)


def _ur_emulated(scenario: Any, seed: int, settings: Mapping) -> BackendParts:
    from robots.description import COMPOSITE_HAND
    from robots.ur.emulator import ControllerConfig
    from robots.ur.emulator.emulator import check_loopback_host
    from robots.ur.emulator.remote import free_loopback_host, start_emulated_cell
    from robots.ur.emulator.sim_world import DEFAULT_FORCE_LIMIT
    from robots.ur.robot import URConfig, connect_ur_robot

    _check_keys(scenario, settings, EMULATED_KEYS)
    host = settings.get("host")
    if host is not None:
        try:
            check_loopback_host(str(host))
        except ValueError as exc:
            raise UserError(f"{_where(scenario, 'host')}: {exc}") from None
    frequency = _number(scenario, settings, "frequency", 125.0, 10.0, 1000.0)
    force_limit = _number(scenario, settings, "force_limit", DEFAULT_FORCE_LIMIT, 1.0, 10000.0)
    holdoff = _number(scenario, settings, "protective_stop_holdoff", 5.0, 0.0, 60.0)
    limits = parse_limits(scenario, settings)
    box = parse_box(scenario, settings, required=False)
    io_map = parse_io_map(scenario, settings)
    config = ControllerConfig(frequency=frequency, protective_stop_holdoff=holdoff)
    started = time.perf_counter()
    try:
        host = host or free_loopback_host()
        _say(f"starting the emulated UR controller on {host} (its own process, simulating the scenario's cell) ...")
        emulated = start_emulated_cell(scenario.layout(), scenario.object_specs(seed), seed, host, io_map, force_limit,
                                       config)
    except (OSError, RuntimeError, TimeoutError, ValueError) as exc:
        raise UserError(f"{scenario.source}: cannot start the emulated UR controller: {exc}") from None
    _say(f"emulated controller up after {time.perf_counter() - started:.1f} s; connecting the ur-rtde client to "
         f"{emulated.host} (RTDE control and receive, I/O, dashboard) ...")
    started = time.perf_counter()
    try:
        robot = connect_ur_robot(URConfig(emulated.host, frequency=frequency, io_map=io_map, geometry=COMPOSITE_HAND),
                                 emulated.camera)
    except BaseException:
        emulated.close()
        raise
    _say(f"ur-rtde client connected after {time.perf_counter() - started:.1f} s")
    robot.name = f"ur-emulated@{emulated.host}"
    ur_arm = robot.arm
    _guard(robot, box, limits)

    def close() -> None:
        try:
            robot.close()
        finally:
            emulated.close()

    return BackendParts(robot, SimJudge(emulated.oracle, "the emulator's oracle (absent on a real cell)"), close,
                        limits, health=ur_arm.health, emulator=emulated.emulator, kind="ur-emulated")


def _say(message: str) -> None:
    """One line of what the ur-emulated backend is doing while it starts (stderr: the start takes seconds)."""
    print(f"ur-emulated: {message}", file=sys.stderr, flush=True)


def _ur(scenario: Any, settings: Mapping, calibrating: bool = False) -> BackendParts:
    _check_keys(scenario, settings, UR_KEYS)
    host = settings.get("host")
    if not isinstance(host, str) or not host:
        raise UserError(f"{_where(scenario, 'host')}: required, the controller's address (e.g. 192.168.1.10)")
    frequency = _number(scenario, settings, "frequency", 125.0, 10.0, 1000.0)
    lookahead = _number(scenario, settings, "lookahead_time", 0.1, 0.03, 0.2)
    gain = _number(scenario, settings, "gain", 300.0, 100.0, 2000.0)
    seal_timeout = _number(scenario, settings, "seal_timeout", 0.5, 0.01, 10.0)
    limits = parse_limits(scenario, settings)
    box = parse_box(scenario, settings, required=True)
    io_map = parse_io_map(scenario, settings)
    serial = settings.get("camera_serial")
    if not isinstance(serial, str) or not serial:
        raise UserError(f"{_where(scenario, 'camera_serial')}: required, the RealSense camera's serial number")
    world_T_camera, world_T_base = _calibration(scenario, settings)
    if world_T_camera is None and calibrating:
        world_T_camera = scenario.layout().camera.world_T_camera()
    if world_T_camera is None:
        raise UserError(f"{_where(scenario, 'calibration')}: required, the camera-to-robot calibration file")
    camera = _realsense(scenario, serial, world_T_camera)
    from robots.ur.robot import URConfig, connect_ur_robot

    config = URConfig(host, frequency=frequency, io_map=io_map, lookahead_time=lookahead, gain=gain,
                      seal_timeout=seal_timeout, world_T_base=world_T_base)
    try:
        robot = connect_ur_robot(config, camera)
    except RuntimeError as exc:
        raise UserError(f"{_where(scenario, 'host')}: cannot connect to the UR controller {host}: {exc}") from None
    ur_arm = robot.arm
    _guard(robot, box, limits)
    return BackendParts(robot, None, robot.close, limits, health=ur_arm.health, kind="ur")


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


def emulate_command(args: Any, stop: Any = None) -> int:
    """``pickcell emulate-ur [--scenario FILE [--gui]]``: the loopback controller in the foreground,
    driving the scenario's PyBullet cell when one is given (its ``backend.settings`` ``io_map`` and
    ``force_limit`` apply) -- a client of your own (``ur-rtde``, a UR backend in another process)
    then moves the simulated arm and hand exactly as it would a real one."""
    from robots.ur.emulator.command import emulate_command as run_emulator

    world = None
    if getattr(args, "scenario", None):
        from cell.scenario import load_scenario
        from robots.ur.emulator.sim_world import DEFAULT_FORCE_LIMIT, PyBulletWorld

        scenario = load_scenario(args.scenario)
        settings = dict(scenario.backend.settings or {})
        force_limit = _number(scenario, settings, "force_limit", DEFAULT_FORCE_LIMIT, 1.0, 10000.0)
        io_map = parse_io_map(scenario, settings)
        if args.gui and not os.environ.get("DISPLAY"):
            raise UserError("--gui needs a display (DISPLAY is not set); run without --gui for a headless emulator")
        world = PyBulletWorld(scenario.layout(), list(scenario.object_specs(scenario.seed)), scenario.seed, io_map,
                              force_limit, 1.0 / (args.frequency or 125.0), gui=bool(args.gui))
        print(f"world: the simulated cell of {scenario.source} ({len(world.sim.specs)} objects, protective stop "
              f"above {force_limit:g} N of contact force)", flush=True)
    elif getattr(args, "gui", False):
        raise UserError("pickcell emulate-ur: --gui shows a scenario's simulated cell; give --scenario too")
    try:
        return run_emulator(args, stop, world)
    finally:
        if world is not None:
            world.sim.close()
