"""The emulated controller's world backed by the PyBullet cell (the ``ur-emulated`` backend).

:class:`PyBulletWorld` implements :class:`robots.ur.emulator.world.World` on a
:func:`robots.pybullet.build_sim_cell` cell: the controller's joint set-point (its servoJ lookahead
filter's output) drives the simulated UR5's position servos every control period, physics steps
with the controller's loop (240 Hz inside, the remainder carried between periods), the digital
outputs open and close the simulated hand's vacuum and rod valves, the simulated vacuum seal and
rod position close the input switches (wired as an :class:`~robots.ur.io_map.IOMap` says), and the
URCap gripper socket drives the simulated fingers (:class:`SimFingerGripper`).  A contact force on
the arm or hand above ``force_limit`` newtons raises a protective stop, as a real controller's
force limit does.

The emulator process owns the simulation, so the cell process reaches the world only through
:meth:`PyBulletWorld.rpc` -- the emulator's ``world_call`` (see ``robots.ur.emulator.remote``): the
poses of the robot's joints and the objects (the cell process renders its camera images from a
replica of the scene, because rendering here would stall the emulated controller's loop for tens
of milliseconds) and the simulator's oracle (ground truth, object removal).  The oracle is the
emulator's: a real cell has none.

Build it in the emulator's child process with
``EmulatorProcess(host, world="robots.ur.emulator.sim_world:pybullet_world", world_args={...})``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from robots.interface import MotionStatus
from robots.layout import Bin, CameraMount, CellLayout
from robots.objects import ObjectSpec
from robots.pybullet import build_sim_cell
from robots.pybullet.bullet import pb
from robots.ur.emulator.world import DEFAULT_FORCE_LIMIT, GripperModel
from robots.ur.io_map import DigitalSignal, IOMap

__all__ = ["DEFAULT_FORCE_LIMIT", "PyBulletWorld", "SimFingerGripper", "layout_from_dict", "layout_to_dict",
           "pybullet_world"]

#: Consecutive physics steps above the limit before the stop (one-step impact spikes are not forces).
FORCE_STEPS = 3
#: Grip force at ``FOR`` 255, N (a Robotiq 2F-85's 235 N; the client uses the same scale).
MAX_GRIP_FORCE = 235.0
#: An end switch closes within this distance of its end of the stroke, m.
SWITCH_TOLERANCE = 2e-3


class SimFingerGripper(GripperModel):
    """The URCap registers of :class:`GripperModel` driving the simulated fingers.

    ``SET POS`` / ``GTO`` requests are applied in the control thread (:meth:`step`): the simulated
    hand moves its fingers to the width of ``POS`` (0 open = ``max_width``, 255 closed) with the
    force of ``FOR`` (255 = :data:`MAX_GRIP_FORCE`); ``POS`` reads the simulated width back and ``OBJ``
    is 2 (or 1 opening) when the simulated fingers stopped on an object, 3 at the goal.  ``SPE`` is
    accepted and ignored (the simulated fingers move at their one speed).
    """

    def __init__(self, hand: Any, max_width: float) -> None:
        super().__init__(max_width=max_width)
        self._hand = hand
        self._pending = False
        self._motion = None
        self._closing = False
        self.position = self._measured()

    def _measured(self) -> float:
        return float(np.clip(255.0 * (1.0 - self._hand.finger_width() / self.max_width), 0.0, 255.0))

    def set(self, name: str, value: int) -> None:
        super().set(name, value)
        if self.sta == 3 and self.gto and name in ("GTO", "POS"):
            self._pending = True

    def step(self, dt: float) -> None:
        if self.sta == 1:
            super().step(dt)  # activation
            return
        self.position = self._measured()
        if self.sta != 3:
            return
        if self._pending and self.gto:
            self._pending = False
            width = self.max_width * (1.0 - self.pre / 255.0)
            self._closing = width < self._hand.finger_width()
            self._motion = self._hand.move_fingers(width, max(self.force, 1) / 255.0 * MAX_GRIP_FORCE)
            self.obj = 0
        if self._motion is not None and self._motion.done():
            blocked = self._motion.status is MotionStatus.BLOCKED
            self.obj = (2 if self._closing else 1) if blocked else 3
            self._motion = None


class PyBulletWorld:
    """The simulated cell as the emulated controller's world.

    Args:
        layout: the cell's table, workspace, bins and camera.
        objects: what lies on the table.
        seed: the camera noise seed.
        io: the hand's wiring (must match the client's I/O map).
        force_limit: contact force that raises a protective stop, N.
        control_period: the controller's period, s.
        gui: show the simulated cell in a PyBullet window (needs a display).
    """

    #: What :meth:`rpc` answers (the cell process's camera and the emulator's oracle).
    RPC = frozenset({"pose_state", "ground_truth", "remove_object", "max_contact_force"})

    def __init__(self, layout: CellLayout, objects: list[ObjectSpec], seed: int = 0, io: IOMap | None = None,
                 force_limit: float = DEFAULT_FORCE_LIMIT, control_period: float = 0.008, gui: bool = False) -> None:
        self.sim = build_sim_cell(layout, objects, seed=seed, control_period=control_period, gui=gui)
        self.io = io or IOMap()
        self.force_limit = float(force_limit)
        self._hand = self.sim.hand
        self._gripper = SimFingerGripper(self._hand, self._hand.geometry.finger_max_width)
        self._outputs = 0
        self._vacuum = False
        self._rod_out = False
        self._over = 0
        self._fault: str | None = None
        self.fault: str | None = None  # injected by tests, like JointSpaceWorld's
        self.max_force = 0.0
        self.sim.world.on_post_step(self._check_contacts)

    # -- World protocol ---------------------------------------------------------------------------
    def step(self, dt: float) -> None:
        vacuum = self.io.vacuum_valve.logical(self._outputs)
        if vacuum != self._vacuum:
            self._vacuum = vacuum
            self._hand.set_vacuum(vacuum)
        rod_out = self.io.rod_valve.logical(self._outputs)
        if rod_out != self._rod_out:
            self._rod_out = rod_out
            self._hand.move_rod(self._hand.geometry.rod_travel if rod_out else 0.0)
        self._gripper.step(dt)
        self.sim.world.advance(dt)

    def set_joint_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        self.sim.arm.servo(q, qd)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.sim.arm.joint_positions(), self.sim.arm.joint_velocities()

    def digital_out(self, bits: int) -> None:
        self._outputs = int(bits)

    def digital_in(self) -> int:
        hand, travel = self._hand, self._hand.geometry.rod_travel
        rod = hand.rod_extension()
        bits = 0
        for signal, on in ((self.io.vacuum_switch, hand.vacuum_sealed()),
                           (self.io.rod_extended_switch, rod >= travel - SWITCH_TOLERANCE),
                           (self.io.rod_retracted_switch, rod <= SWITCH_TOLERANCE)):
            if signal.level(on):
                bits |= 1 << signal.bit
        return bits

    @property
    def gripper(self) -> GripperModel:
        return self._gripper

    def safety_fault(self) -> str | None:
        fault, self._fault = self._fault or self.fault, None
        self.fault = None
        return fault

    def _check_contacts(self) -> None:
        """After every physics step: the largest normal force between a robot link and another body."""
        robot, client = self.sim.robot_body, self.sim.world.client
        forces: dict[tuple[int, int], float] = {}
        for c in pb.getContactPoints(bodyA=robot, physicsClientId=client):
            if c[2] == robot:
                continue
            key = (c[3], c[2])
            forces[key] = forces.get(key, 0.0) + c[9]
        worst, where = max(((f, k) for k, f in forces.items()), default=(0.0, None))
        self.max_force = max(self.max_force, worst)
        self._over = self._over + 1 if worst > self.force_limit else 0
        if self._over >= FORCE_STEPS and self._fault is None and where is not None:
            link = pb.getJointInfo(robot, where[0], physicsClientId=client)[12].decode() if where[0] >= 0 else "base"
            self._fault = (f"contact force {worst:.0f} N on {link} above the limit of {self.force_limit:g} N "
                           f"(body {self.sim.object_at(where[1]) or where[1]})")

    # -- the cell process's camera and the emulator's oracle ----------------------------------------
    def rpc(self, method: str, *args: Any) -> Any:
        """Answer one of :data:`RPC` (JSON-able results; called under the controller's lock)."""
        if method not in self.RPC:
            raise ValueError(f"unknown world call {method!r} (known: {', '.join(sorted(self.RPC))})")
        return getattr(self, method)(*args)

    def pose_state(self) -> dict:
        """The joints' and objects' poses (:meth:`robots.pybullet.cell.SimCell.pose_state`) and the
        simulated time ``t``, s."""
        return {**self.sim.pose_state(), "t": self.sim.world.now()}

    def ground_truth(self) -> list[dict]:
        return [{"name": s.name, "cls": s.cls, "pose": s.pose.tolist(), "location": s.location}
                for s in self.sim.ground_truth()]

    def remove_object(self, name: str) -> None:
        self.sim.remove_object(name)

    def max_contact_force(self) -> float:
        return self.max_force


def layout_to_dict(layout: CellLayout) -> dict:
    """A JSON-able copy of ``layout`` (for the emulator's child process)."""
    return dataclasses.asdict(layout)


def layout_from_dict(data: dict) -> CellLayout:
    """The inverse of :func:`layout_to_dict`."""
    return CellLayout(workspace_center=tuple(data["workspace_center"]), workspace_size=tuple(data["workspace_size"]),
                      bins=tuple(Bin(b["name"], tuple(b["center"]), tuple(b["size"]), b["wall_height"])
                                 for b in data["bins"]),
                      camera=CameraMount(**{k: tuple(v) if isinstance(v, list) else v
                                            for k, v in data["camera"].items()}),
                      home_joints=tuple(data["home_joints"]))


def io_map_from_dict(data: dict | None) -> IOMap:
    """An :class:`IOMap` from ``{signal: {bit, active_high}}`` (missing signals keep their defaults)."""
    return IOMap(**{name: DigitalSignal(**value) for name, value in (data or {}).items()})


def pybullet_world(layout: dict, objects: list[dict], seed: int = 0, io_map: dict | None = None,
                   force_limit: float = DEFAULT_FORCE_LIMIT, control_period: float = 0.008) -> PyBulletWorld:
    """The emulator child's world factory: JSON-able arguments (``dataclasses.asdict`` of the layout,
    of each :class:`ObjectSpec` and of the :class:`IOMap`'s signals)."""
    specs = [ObjectSpec(**{k: tuple(v) if isinstance(v, list) else v for k, v in o.items()}) for o in objects]
    return PyBulletWorld(layout_from_dict(layout), specs, seed, io_map_from_dict(io_map), force_limit, control_period)
