"""The cell process's side of an emulator backed by the PyBullet cell (the ``ur-emulated`` backend).

:func:`start_emulated_cell` starts an :class:`~robots.ur.emulator.process.EmulatorProcess` whose
world is :class:`~robots.ur.emulator.sim_world.PyBulletWorld` and returns what the cell process
needs besides the ``ur-rtde`` connections: :class:`EmulatorCamera`, a
:class:`robots.interface.Camera` that renders the emulator's scene from a replica in this process,
and :class:`EmulatorOracle`, the *emulator's*
ground truth (object poses and locations, object removal) for judging a run.  A real cell has
neither an oracle nor this camera; its camera is a device of its own.
"""

from __future__ import annotations

import dataclasses
import itertools
import os
import socket
from dataclasses import dataclass
from typing import Any

import numpy as np

from robots.interface import CameraIntrinsics, RGBDFrame
from robots.layout import CellLayout
from robots.objects import ObjectSpec
from robots.pybullet.cell import ObjectState
from robots.ur.emulator.controller import ControllerConfig
from robots.ur.emulator.emulator import EmulatorPorts
from robots.ur.emulator.process import EmulatorProcess
from robots.ur.emulator.sim_world import layout_to_dict
from robots.ur.emulator.world import DEFAULT_FORCE_LIMIT
from robots.ur.io_map import IOMap

__all__ = ["EmulatedCell", "EmulatorCamera", "EmulatorOracle", "free_loopback_host", "start_emulated_cell"]

_PORTS = (30004, 29999, 30003, 30002, 63352)
_addresses = itertools.count((os.getpid() * 7) % 240)


def _free(host: str) -> bool:
    socks = []
    try:
        for port in _PORTS:
            s = socket.socket()
            socks.append(s)
            s.bind((host, port))
        return True
    except OSError:
        return False
    finally:
        for s in socks:
            s.close()


def free_loopback_host() -> str:
    """A 127.0.0.x (x in 2..250) whose controller ports are all free now (``ur-rtde``'s ports are fixed,
    so emulators side by side differ by address)."""
    for _ in range(249):
        host = f"127.0.0.{2 + next(_addresses) % 249}"
        if _free(host):
            return host
    raise RuntimeError("no free 127.0.0.x address for an emulated UR controller")


class EmulatorCamera:
    """The simulated camera of the emulator's world, as a :class:`robots.interface.Camera`.

    The frame is rendered here, in the cell's process, from a replica of the emulator's scene (the
    same layout, objects and camera seed, built without settling): each :meth:`capture` asks the
    emulator for the poses of the robot's joints and of the objects, puts the replica's bodies
    there and renders.  Rendering in the emulator would hold its interpreter -- and so its control
    loop -- for tens of milliseconds at 640 x 480, which no real controller does while the camera
    takes a picture.
    """

    def __init__(self, emulator: EmulatorProcess, layout: CellLayout, objects: list[ObjectSpec], seed: int) -> None:
        from robots.pybullet import build_sim_cell

        self._emulator = emulator
        self._replica = build_sim_cell(layout, objects, seed=seed, settle=0.0)
        self._followers: list[Any] = []  # bodies carried by the arm in the replica only (a board)

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._replica.robot.camera.intrinsics

    def capture(self) -> RGBDFrame:
        state = self._emulator.world_call("pose_state", [])
        self._replica.apply_pose_state(state)
        for follow in self._followers:
            follow()
        return dataclasses.replace(self._replica.robot.camera.capture(), t=float(state["t"]))

    def attach_board(self, image: np.ndarray, size: tuple[float, float], tool_T_board: np.ndarray) -> None:
        """Show a calibration board fixed to ``tool0`` in the camera's images (``pickcell calibrate
        --backend ur-emulated``; see :func:`robots.pybullet.board.attach_board`).  It exists in the
        replica only: visual, massless, it would touch nothing in the emulator's world either."""
        from robots.description import TOOL_FRAME
        from robots.pybullet.board import attach_board

        board = attach_board(self._replica.world, self._replica.robot_body, self._replica.links[TOOL_FRAME], image,
                             size, tool_T_board)
        self._followers.append(board.follow)

    def close(self) -> None:
        self._replica.robot.close()


class EmulatorOracle:
    """The emulator's ground truth (evaluation only; absent on a real cell)."""

    def __init__(self, emulator: EmulatorProcess) -> None:
        self._emulator = emulator

    def ground_truth(self) -> list[ObjectState]:
        return [ObjectState(s["name"], s["cls"], np.asarray(s["pose"], float), s["location"])
                for s in self._emulator.world_call("ground_truth", [])]

    def remove_object(self, name: str) -> None:
        self._emulator.world_call("remove_object", [name])

    def max_contact_force(self) -> float:
        """The largest contact force on the arm and hand so far, N."""
        return float(self._emulator.world_call("max_contact_force", []))


@dataclass
class EmulatedCell:
    """A running emulator with its PyBullet world: the process, the camera, the oracle."""

    emulator: EmulatorProcess
    camera: EmulatorCamera
    oracle: EmulatorOracle
    host: str

    def close(self) -> None:
        self.camera.close()
        self.emulator.close()


def start_emulated_cell(layout: CellLayout, objects: list[ObjectSpec], seed: int = 0, host: str | None = None,
                        io_map: IOMap | None = None, force_limit: float = DEFAULT_FORCE_LIMIT,
                        config: ControllerConfig | None = None, timeout: float = 30.0) -> EmulatedCell:
    """Start the emulator process on ``host`` (default: a free 127.0.0.x) with the PyBullet cell of
    ``layout`` and ``objects`` as its world.

    Args:
        force_limit: contact force that raises a protective stop, N.
        config: the controller's parameters (rate, protective-stop hold-off...).
        timeout: seconds to wait for the start (building and settling the scene) and for each call.
    """
    config = config or ControllerConfig()
    io = io_map or IOMap()
    world_args: dict[str, Any] = {
        "layout": layout_to_dict(layout), "objects": [dataclasses.asdict(o) for o in objects], "seed": int(seed),
        "io_map": {f.name: dataclasses.asdict(getattr(io, f.name)) for f in dataclasses.fields(io)},
        "force_limit": float(force_limit), "control_period": 1.0 / config.rate,
    }
    host = host or free_loopback_host()
    emulator = EmulatorProcess(host, EmulatorPorts(), config, world="robots.ur.emulator.sim_world:pybullet_world",
                               world_args=world_args, timeout=timeout)
    try:
        return EmulatedCell(emulator, EmulatorCamera(emulator, layout, list(objects), seed), EmulatorOracle(emulator),
                            host)
    except BaseException:
        emulator.close()
        raise
