"""``pickcell emulate-ur``: the loopback UR controller emulator in the foreground."""

from __future__ import annotations

import argparse
import os
from typing import Any

from cell.backends.ur_emulated import EmulatedSettings
from cell.errors import ScenarioError, UserError
from cell.scenario import load_scenario
from cell.settings import Node


def emulate_command(args: argparse.Namespace, stop: Any = None) -> int:
    """``pickcell emulate-ur [--scenario FILE [--gui]]``: the loopback controller in the foreground,
    driving the scenario's PyBullet cell when one is given (its ``backend.settings`` ``io_map`` and
    ``force_limit`` apply, read as the ``ur-emulated`` backend reads them) -- a client of your own
    (``ur-rtde``, a UR backend in another process) then moves the simulated arm and hand exactly as
    it would a real one."""
    from robots.ur.emulator.command import emulate_command as run_emulator

    world = None
    if getattr(args, "scenario", None):
        from robots.ur.emulator.sim_world import PyBulletWorld
        from robots.ur.io_map import IOMap

        scenario = load_scenario(args.scenario)
        given = {key: value for key, value in scenario.backend.given.items() if key in ("io_map", "force_limit")}
        problems: list[str] = []
        settings = Node(problems, given, EmulatedSettings, "backend.settings").read()
        if problems:
            raise ScenarioError(scenario.source, problems)
        if args.gui and not os.environ.get("DISPLAY"):
            raise UserError("--gui needs a display (DISPLAY is not set); run without --gui for a headless emulator")
        world = PyBulletWorld(scenario.layout(), list(scenario.object_specs(scenario.seed)), scenario.seed,
                              settings.io_map or IOMap(), settings.force_limit, 1.0 / (args.frequency or 125.0),
                              gui=bool(args.gui))
        print(f"world: the simulated cell of {scenario.source} ({len(world.sim.specs)} objects, protective stop "
              f"above {settings.force_limit:g} N of contact force)", flush=True)
    elif getattr(args, "gui", False):
        raise UserError("pickcell emulate-ur: --gui shows a scenario's simulated cell; give --scenario too")
    try:
        return run_emulator(args, stop, world)
    finally:
        if world is not None:
            world.sim.close()
