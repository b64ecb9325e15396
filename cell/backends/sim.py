"""The ``sim`` backend: the PyBullet cell in this process, judged by the simulator's ground truth."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cell.backends import Backend, BackendParts, BuildRequest, settings_classes
from cell.errors import UserError
from cell.judge import SimJudge
from cell.settings import Flag, declared, setting


@dataclass(frozen=True)
class SimSettings:
    """The simulated cell's settings.  The settings of the other backends are accepted and left
    alone, so that a real cell's file runs in simulation with ``--backend sim``."""

    arm_visuals: bool = setting(Flag(), "build the arm with its visual meshes (false: its collision meshes are drawn; "
                                "for headless runs that film nothing, ~0.25 s less per scene)", True)

    @staticmethod
    def also_accepts() -> set[str]:
        """The keys of every other backend's settings (ignored here)."""
        return {key for name, cls in settings_classes().items() if cls is not SimSettings for key in declared(cls)}


def _build(request: BuildRequest) -> BackendParts:
    from robots.pybullet import build_sim_cell
    from skills.limits import MotionLimits

    scenario, settings = request.scenario, request.settings
    if request.gui and not settings.arm_visuals:
        raise UserError(f"{scenario.source}: backend.settings.arm_visuals: --gui shows the arm; leave arm_visuals out")
    if request.calibrating:  # an empty table: the board is all the camera needs to see
        sim = build_sim_cell(scenario.layout(), (), seed=request.seed, settle=0.0)
    else:
        sim = build_sim_cell(scenario.layout(), scenario.object_specs(request.seed), seed=request.seed,
                             gui=request.gui, arm_visuals=settings.arm_visuals)
    return BackendParts(sim.robot, SimJudge(sim), sim.robot.close, MotionLimits.fast(), sim=sim)


def _show_board(parts: BackendParts, layout: Any, image: Any, size: tuple[float, float], tool_T_board: Any) -> Any:
    """The board as a textured rectangle on the flange, in the simulation; the camera's pose is the layout's."""
    from robots.description import TOOL_FRAME
    from robots.pybullet.board import attach_board

    sim = parts.sim
    attach_board(sim.world, sim.robot_body, sim.links[TOOL_FRAME], image, size, tool_T_board)
    return layout.camera.world_T_camera()


SIM = Backend("sim", "the PyBullet simulation (the default, no hardware)", SimSettings, _build, judged=True,
              realtime=False, gui=True, show_board=_show_board)
