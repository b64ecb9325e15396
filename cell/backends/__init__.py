"""Where a cell runs: backends as plug-ins, each one registration of one :class:`Backend`.

A backend declares everything the rest of the cell needs to know about it:

- its settings: a declared section (``cell.settings``) read from the scenario's ``backend.settings``
  when ``backend.kind`` names it, so a bad setting is a scenario problem naming its key, found before
  anything connects, and the key table lists every backend's settings;
- whether it has a ground-truth judge (an oracle: the simulator, the emulator) -- without one the
  report says "unknown" where only an oracle knows, and the protocols that need one are refused;
- whether its clock is the wall's (a real-time controller): the behaviours' heavy work then runs on
  a worker thread so the tick keeps its period; a simulated clock runs it inline (deterministic runs);
- whether it can show a window (``--gui``);
- how a calibration board is shown to its camera (``pickcell calibrate``): drawn in a simulated
  camera's view, or mounted by hand on a real cell, and whether the camera's true pose is known;
- how to build its parts (:class:`BackendParts`: the :class:`robots.interface.Robot` the tree
  drives, the judge, the closer, the motion limits, a health check).

Built-ins (:data:`BUILTIN`): ``sim`` (:mod:`cell.backends.sim`), ``ur-emulated``
(:mod:`cell.backends.ur_emulated`) and ``ur`` (:mod:`cell.backends.ur`).  A package adds one with an
entry point of group ``pickcell.backends`` naming its :class:`Backend` object; adding a backend is its
folder under ``robots/`` (the devices) and that one registration.  Nothing outside ``robots/`` and
these registrations compares backend names: code asks the registration (:func:`backend`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from importlib import metadata
from typing import TYPE_CHECKING, Any

from cell.errors import UserError

if TYPE_CHECKING:  # the registry is read when a scenario file is: it loads no devices, no planners
    from cell.judge import SimJudge
    from robots.interface import Robot
    from skills.executor import Executor
    from skills.limits import MotionLimits

__all__ = ["BUILTIN", "ENTRY_POINT_GROUP", "Backend", "BackendParts", "BuildRequest", "backend", "backend_names",
           "build_backend", "settings_classes"]

#: Entry-point group of the backends installed packages add.
ENTRY_POINT_GROUP = "pickcell.backends"
#: The built-in backends: name -> "module:attribute" of the registration.
BUILTIN: dict[str, str] = {
    "sim": "cell.backends.sim:SIM",
    "ur-emulated": "cell.backends.ur_emulated:UR_EMULATED",
    "ur": "cell.backends.ur:UR",
}


@dataclass
class BackendParts:
    """What a backend built.

    Attributes:
        robot: the devices the tree drives.
        judge: the oracle's verdicts, or None where the backend has none.
        closer: releases everything (robot, emulator process); idempotent.
        limits: the motion limits the skills plan with.
        health: why the robot cannot move now ("" when it can), or None where a backend cannot fail
            so (the simulator); the cell stops the run with it.
        backend: the registration that built it.
        emulator: the emulator process (fault injection in tests), else None.
        sim: the simulated cell (its films and ground truth), else None.
    """

    robot: Robot
    judge: SimJudge | None
    closer: Callable[[], None]
    limits: MotionLimits
    health: Callable[[], str] | None = None
    backend: Backend | None = None
    emulator: Any = None
    sim: Any = None

    @property
    def kind(self) -> str:
        """The backend's name ("host" for parts a host built without a registration)."""
        return self.backend.name if self.backend is not None else "host"


@dataclass(frozen=True)
class BuildRequest:
    """What a backend builds from: the ``scenario`` (its layout, objects, file and folder), its own
    declared ``settings``, the run's ``seed``, whether to show a window (``gui``) and whether the
    cell is being calibrated (``pickcell calibrate``: no calibration file needed yet)."""

    scenario: Any
    settings: Any
    seed: int = 0
    gui: bool = False
    calibrating: bool = False


@dataclass(frozen=True)
class Backend:
    """One backend's registration (see the module docstring).

    Attributes:
        name: its ``backend.kind`` / ``--backend`` name.
        summary: one line for people (the command line's help, the key table).
        settings: the declared section of its ``backend.settings``.
        build: makes its parts from a :class:`BuildRequest`; raises :class:`~cell.errors.UserError`
            naming the setting when it cannot.
        judged: it has a ground-truth judge (an oracle).
        realtime: its clock is the wall's (heavy work runs off the tick).
        gui: it can show a window.
        show_board: ``show_board(parts, layout, image, size, tool_T_board)`` fixes a calibration
            board (a uint8 image, ``size`` m, at ``tool_T_board`` on the flange) where the camera
            sees it and returns the camera's true pose (4x4, world) where the backend knows it;
            None: the board is mounted by hand (a real cell) and the truth is unknown.
    """

    name: str
    summary: str
    settings: type
    build: Callable[[BuildRequest], BackendParts]
    judged: bool
    realtime: bool
    gui: bool = False
    show_board: Callable[..., Any] | None = None

    def make_executor(self) -> Executor:
        """Where the behaviours' heavy work runs on this backend (``skills.executor``)."""
        from skills.executor import InlineExecutor, ThreadExecutor

        return ThreadExecutor() if self.realtime else InlineExecutor()


def _load(value: str) -> Any:
    module, _, attribute = value.partition(":")
    return getattr(importlib.import_module(module), attribute)


@cache
def registered() -> Mapping[str, Backend]:
    """Every backend by name: the built-ins, then the installed packages' (a built-in's name wins)."""
    found = {name: _load(path) for name, path in BUILTIN.items()}
    for entry in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if entry.name in found:
            continue
        plugin = entry.load()
        if not isinstance(plugin, Backend) or plugin.name != entry.name:
            raise TypeError(f"backend entry point {entry.name!r} ({entry.value}) is not a Backend named {entry.name!r}")
        found[entry.name] = plugin
    return found


def backend_names() -> tuple[str, ...]:
    """The registered backends' names, built-ins first."""
    return tuple(registered())


def backend(name: str) -> Backend:
    """The registration of backend ``name``; UserError naming the known ones."""
    plugins = registered()
    if name not in plugins:
        raise UserError(f"unknown backend {name!r} (known: {', '.join(plugins)})")
    return plugins[name]


def settings_classes() -> dict[str, type]:
    """Each backend's declared settings section, by name (the key table, the scenario reader)."""
    return {name: plugin.settings for name, plugin in registered().items()}


def settings_class(name: Any) -> type | None:
    """The declared settings of backend ``name``, None for a name no backend has."""
    plugin = registered().get(name) if isinstance(name, str) else None
    return plugin.settings if plugin is not None else None


def build_backend(scenario: Any, seed: int = 0, gui: bool = False, calibrating: bool = False) -> BackendParts:
    """Build the scenario's backend (``scenario.backend``: its kind and its read settings)."""
    plugin = backend(scenario.backend.kind)
    if gui and not plugin.gui:
        raise UserError(f"--gui shows the simulator's window; the {plugin.name} backend has none")
    parts = plugin.build(BuildRequest(scenario, scenario.backend.settings, seed, gui, calibrating))
    parts.backend = plugin
    return parts
