"""Assembly of the simulated cell and its ground truth (for evaluation code only).

``build_sim_cell(layout, objects)`` returns a :class:`SimCell` whose ``robot`` is the
:class:`robots.interface.Robot` the layers above use; ``ground_truth()`` and ``remove_object()``
are for evaluation protocols and tests, never for behaviours.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from robots.description import (
    ARM_JOINTS,
    COMPOSITE_HAND,
    CUP_TIP_FRAME,
    FINGER_JOINTS,
    ROD_JOINT,
    arm_with_hand_urdf,
    links_with_mesh_visuals,
)
from robots.interface import Robot, SuctionOutcome
from robots.layout import CellLayout
from robots.pybullet.arm import SimArm
from robots.pybullet.bullet import pb
from robots.pybullet.camera import SimCamera
from robots.pybullet.hand import SimHand
from robots.pybullet.objects import ObjectSpec, spawn
from robots.pybullet.suction import ROBOT_COLLISION_GROUP, SuctionCup
from robots.pybullet.world import SimWorld

#: A body below this height (m) has fallen off the table.
FALLEN_Z = -0.05
#: Settling after a spawn: on in steps of SETTLE_STEP_S, s, while an object moves faster than
#: STILL_SPEED, m/s (0.25 mm in a step), up to SETTLE_MAX_S, s, of simulated time in all.
SETTLE_STEP_S, STILL_SPEED, SETTLE_MAX_S = 0.25, 0.001, 4.0


@dataclass(frozen=True)
class ObjectState:
    """Where one object is (ground truth).

    Attributes:
        name, cls: the object's name and sort class.
        pose: 4x4 world pose.
        location: "workspace", "bin:<name>", "table" (on the table outside the workspace),
            "fallen", "held" (by the suction cup) or "removed".
    """

    name: str
    cls: str
    pose: np.ndarray
    location: str


class SimCell:
    """The simulated cell: the robot interface plus the simulator's privileged view."""

    def __init__(self, world: SimWorld, robot: Robot, robot_body: int, links: dict[str, int],
                 arm_visuals: bool = True) -> None:
        self.world = world
        self.robot = robot
        self.robot_body = robot_body
        self.links = links
        self.arm_visuals = arm_visuals  # False: built without the arm's visual meshes (no overview, no film)
        self.specs: dict[str, ObjectSpec] = {}
        self.bodies: dict[str, int] = {}
        self.removed: set[str] = set()
        self._overview: tuple | None = None  # (size, view, projection) of render_overview

    @property
    def arm(self) -> SimArm:
        return self.robot.arm  # type: ignore[return-value]

    @property
    def hand(self) -> SimHand:
        return self.robot.hand  # type: ignore[return-value]

    def add_objects(self, specs: Sequence[ObjectSpec], settle: float = 1.0) -> None:
        """Spawn objects and let them come to rest: ``settle`` seconds of simulated time, then on in
        steps of :data:`SETTLE_STEP_S` while any of them still moves faster than :data:`STILL_SPEED`
        (a product dropped onto another slides or tips for a while), at most :data:`SETTLE_MAX_S` in all."""
        for spec in specs:
            if spec.name in self.specs:
                raise ValueError(f"two objects are named {spec.name!r}")
            self.specs[spec.name] = spec
            self.bodies[spec.name] = spawn(spec, self.world.client)
        if settle > 0:
            self.world.advance(settle)
            spent = settle
            while spent < SETTLE_MAX_S and self.fastest_speed() > STILL_SPEED:
                self.world.advance(SETTLE_STEP_S)
                spent += SETTLE_STEP_S

    def fastest_speed(self, names: Iterable[str] | None = None) -> float:
        """The largest speed of an object's centre, m/s, among ``names`` (default: every object still
        in the world; 0 without any)."""
        wanted = None if names is None else set(names)
        speeds = [np.linalg.norm(pb.getBaseVelocity(body, physicsClientId=self.world.client)[0])
                  for name, body in self.bodies.items()
                  if name not in self.removed and (wanted is None or name in wanted)]
        return float(max(speeds, default=0.0))

    def remove_object(self, name: str) -> None:
        """Take an object out of the world (the paper's simulation protocol removes it at Φ ≥ 0.85)."""
        body = self.bodies[name]
        self.hand.suction.release_body(body)
        pb.removeBody(body, physicsClientId=self.world.client)
        self.removed.add(name)

    def pose_state(self) -> dict:
        """Where everything is now: ``{"robot": [every joint's position], "objects": {name: [x, y, z,
        qx, qy, qz, qw]}}`` (m, unit quaternion; removed objects are absent).  JSON-able."""
        client = self.world.client
        joints = [pb.getJointState(self.robot_body, j, physicsClientId=client)[0]
                  for j in range(pb.getNumJoints(self.robot_body, physicsClientId=client))]
        objects = {}
        for name, body in self.bodies.items():
            if name not in self.removed:
                pos, quat = pb.getBasePositionAndOrientation(body, physicsClientId=client)
                objects[name] = [*pos, *quat]
        return {"robot": joints, "objects": objects}

    def apply_pose_state(self, state: dict) -> None:
        """Put everything where :meth:`pose_state` of a cell built the same way found it (a replica
        that only renders: nothing is stepped; objects absent from ``state`` are removed)."""
        client = self.world.client
        for j, q in enumerate(state["robot"]):
            pb.resetJointState(self.robot_body, j, q, physicsClientId=client)
        for name, body in self.bodies.items():
            if name in self.removed:
                continue
            pose = state["objects"].get(name)
            if pose is None:
                self.remove_object(name)
            else:
                pb.resetBasePositionAndOrientation(body, pose[:3], pose[3:], physicsClientId=client)

    def object_at(self, body: int) -> str | None:
        """Name of the object with PyBullet id ``body`` (evaluation only)."""
        for name, b in self.bodies.items():
            if b == body and name not in self.removed:
                return name
        return None

    def object_under(self, point: np.ndarray, reach: float = 0.02) -> str | None:
        """Name of the object whose surface a vertical ray finds at world ``point`` (x, y, z), within
        ``reach`` m of its z, or None (evaluation only: the paper-sim protocol's removal)."""
        x, y, z = (float(v) for v in point[:3])
        hit = pb.rayTest([x, y, z + reach], [x, y, z - reach], physicsClientId=self.world.client)[0]
        return self.object_at(hit[0]) if hit[0] >= 0 else None

    def suction_label(self, cup_T: np.ndarray) -> tuple[SuctionOutcome, str, str | None]:
        """Would a seal hold with the cup face at ``cup_T`` (4x4, z into the surface)?  The seal
        model's verdict without moving anything: (outcome, reason, object name or None).
        Evaluation and training labels only."""
        outcome, detail, body, _ = self.hand.suction.probe(cup_T)
        return outcome, detail, (self.object_at(body) if body is not None else None)

    def ground_truth(self) -> list[ObjectState]:
        """Pose and location class of every object, removed ones included."""
        states = []
        held = self.hand.suction.held_body()
        layout = self.world.layout
        for name, spec in self.specs.items():
            if name in self.removed:
                states.append(ObjectState(name, spec.cls, np.eye(4), "removed"))
                continue
            pose = self.world.body_pose(self.bodies[name])
            p = pose[:3, 3]
            if self.bodies[name] == held:
                location = "held"
            elif p[2] < FALLEN_Z:
                location = "fallen"
            elif (inside := next((b.name for b in layout.bins if b.contains(p)), None)) is not None:
                location = f"bin:{inside}"
            elif layout.in_workspace(p):
                location = "workspace"
            else:
                location = "table"
            states.append(ObjectState(name, spec.cls, pose, location))
        return states

    def render_overview(self, width: int = 320, height: int = 240) -> np.ndarray:
        """RGB image (``height`` x ``width`` x 3 uint8) of the whole cell -- arm, table, workspace
        and bins -- from a perspective viewpoint in front of the table, for films of a run.

        Not a sensor of the cell (nothing the tree sees).  The viewpoint stands behind the arm's
        base (-x) and looks over it at the workspace from about 70 degrees above the table, as an
        operator behind the robot would; its field of view spans the workspace and the bins, the
        arm in the foreground.  The world's +y is on the image's left and +x up, as in the cell's
        camera view (the bin on the arm's left appears on the left in both).  PyBullet's CPU
        renderer, about 30 ms at 320 x 240.  RuntimeError for a cell built without the arm's
        visual meshes.
        """
        if not self.arm_visuals:
            raise RuntimeError("this simulated cell was built without the arm's visual meshes (arm_visuals=False): "
                               "it has no overview")
        view, projection = self._overview_matrices(width, height)
        _, _, rgba, _, _ = pb.getCameraImage(
            width, height, view, projection, renderer=pb.ER_TINY_RENDERER,
            flags=pb.ER_NO_SEGMENTATION_MASK, physicsClientId=self.world.client,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

    def overview_pixels(self, points: np.ndarray, width: int = 320, height: int = 240) -> np.ndarray:
        """(N, 2) float (row, col) pixels of world points ``points`` (N, 3) metres in the image of
        :meth:`render_overview` of that size (to label what it shows)."""
        view, projection = self._overview_matrices(width, height)
        clip_T_world = np.asarray(projection).reshape(4, 4).T @ np.asarray(view).reshape(4, 4).T  # column-major
        points = np.atleast_2d(np.asarray(points, float))
        clip = np.c_[points, np.ones(len(points))] @ clip_T_world.T
        ndc = clip[:, :2] / clip[:, 3:4]
        return np.c_[(1.0 - ndc[:, 1]) / 2 * height, (ndc[:, 0] + 1.0) / 2 * width]

    def _overview_matrices(self, width: int, height: int) -> tuple[list[float], list[float]]:
        """PyBullet's view and projection matrices of :meth:`render_overview`, computed once a size."""
        if self._overview is None or self._overview[0] != (width, height):
            layout = self.world.layout
            lo, hi = layout.workspace_bounds()
            corners = [lo, hi, np.zeros(2)]  # the workspace and the arm's base at the origin
            for b in layout.bins:
                half = np.asarray(b.size, float) / 2
                corners += [np.asarray(b.center, float) - half, np.asarray(b.center, float) + half]
            low, high = np.min(corners, axis=0), np.max(corners, axis=0)
            centre = np.mean(layout.workspace_bounds(), axis=0)  # the workspace's centre, (x, y) m
            target = np.array([centre[0] - 0.03, (low[1] + high[1]) / 2, 0.05])
            eye = target + float(np.max(high - low)) * np.array([-0.55, 0.0, 1.45])  # behind the base, high above it
            view = pb.computeViewMatrix(eye.tolist(), target.tolist(), [0.0, 0.0, 1.0])
            projection = pb.computeProjectionMatrixFOV(44.0, width / height, 0.05, 5.0)
            self._overview = ((width, height), view, projection)
        return self._overview[1], self._overview[2]

    def close(self) -> None:
        self.world.close()


def build_sim_cell(
    layout: CellLayout | None = None,
    objects: Sequence[ObjectSpec] = (),
    seed: int = 0,
    gui: bool = False,
    control_period: float = 0.02,
    settle: float = 1.0,
    arm_visuals: bool = True,
) -> SimCell:
    """Make the world, load the UR5 + composite hand at its home pose, and add ``objects``.

    Args:
        layout: table, workspace, bins and camera (default :class:`CellLayout`).
        objects: what to place; settled for ``settle`` seconds.
        seed: seeds the camera noise (object placement is decided by the caller's specs).
        gui: open a PyBullet window (needs a display).
        control_period: the runner's tick, s (the Robot reports it; physics stays at 240 Hz).
        arm_visuals: load the UR5's visual meshes.  Without them (PyBullet draws the collision
            meshes instead; for a cell whose camera only ever sees the table with the arm at its
            observation pose, as the push environment's) the robot loads in ~10 ms instead of
            ~0.25 s and every frame is the same; a capture with an arm link in view raises
            RuntimeError, as do an overview and a window (refused here).
    """
    if gui and not arm_visuals:
        raise ValueError("a simulated cell with a window shows the arm: build it with arm_visuals=True")
    layout = layout or CellLayout()
    world = SimWorld(layout, gui=gui)
    client = world.client
    body = pb.loadURDF(str(arm_with_hand_urdf(arm_visuals)), basePosition=[0, 0, 0], useFixedBase=True,
                       flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    links: dict[str, int] = {}
    joints: dict[str, int] = {}
    for i in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, i, physicsClientId=client)
        joints[info[1].decode()] = i
        links[info[12].decode()] = i
        pb.setCollisionFilterGroupMask(body, i, ROBOT_COLLISION_GROUP, 0xFFFF, physicsClientId=client)
        pb.changeDynamics(body, i, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
    for name in ("finger_left", "finger_right"):
        pb.changeDynamics(body, links[name], lateralFriction=1.2, physicsClientId=client)
    arm_idx = [joints[n] for n in ARM_JOINTS]
    finger_idx = [joints[n] for n in FINGER_JOINTS]
    rod_idx = joints[ROD_JOINT]
    open_width = COMPOSITE_HAND.finger_max_width
    for j, q in zip(arm_idx, layout.home_joints, strict=True):
        pb.resetJointState(body, j, q, physicsClientId=client)
    for j in finger_idx:
        pb.resetJointState(body, j, open_width / 2, physicsClientId=client)

    arm = SimArm(world, body, arm_idx, ARM_JOINTS)

    def body_mass(b: int) -> float:
        return float(pb.getDynamicsInfo(b, -1, physicsClientId=client)[0])

    suction = SuctionCup(world, body, links[CUP_TIP_FRAME], COMPOSITE_HAND, body_mass)
    hand = SimHand(world, body, finger_idx, rod_idx, links[CUP_TIP_FRAME], COMPOSITE_HAND, suction)
    hand.hold_targets(open_width, 0.0)
    unseen = () if arm_visuals else [(body, links[name]) for name in links_with_mesh_visuals()]
    camera = SimCamera(world, layout.camera, seed=seed, culled_bodies=(body,), unseen_links=unseen)
    robot = Robot(arm=arm, hand=hand, camera=camera, clock=world, control_period=control_period,
                  name="pybullet", closer=world.close)
    cell = SimCell(world, robot, body, links, arm_visuals)
    cell.add_objects(objects, settle=settle)
    return cell
