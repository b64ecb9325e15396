"""The PyBullet world: client, fixed-step physics, the clock, and the static furniture.

Time advances only through :meth:`SimWorld.advance` (the :class:`robots.interface.Clock` of the
simulated cell).  Device controllers register a callback that runs before every physics step, so
trajectories and hand motions progress at the physics rate (240 Hz) whatever the control period.
"""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np

from robots.display import display_problem
from robots.layout import Bin, CellLayout
from robots.pybullet.bullet import pb

PHYSICS_HZ = 240.0
#: Colour of the table top (a light grey-beige work surface), RGBA in [0, 1].
TABLE_RGBA = (0.78, 0.76, 0.72, 1.0)
BIN_RGBA = (0.45, 0.47, 0.50, 1.0)


class SimWorld:
    """One PyBullet client with the table and bins of a :class:`CellLayout`.

    Args:
        layout: where the table's workspace, the bins and the camera are.
        gui: open a window (needs a display) instead of running headless.
        solver_iterations: constraint-solver iterations per step (accuracy vs speed).  At 20 the
            fingers' 30 N squeeze passed through a 24 g carton (the contacts of a body much lighter
            than the fingers did not converge) and squirted it out; at 50 they hold it, for about
            13 % more wall time a run.
    """

    def __init__(self, layout: CellLayout, gui: bool = False, solver_iterations: int = 50) -> None:
        if gui and (problem := display_problem(os.environ.get("DISPLAY"))) is not None:
            raise RuntimeError(f"--gui needs a display ({problem}); run headless instead")
        self.layout = layout
        self.client = pb.connect(pb.GUI if gui else pb.DIRECT)
        self.dt = 1.0 / PHYSICS_HZ
        pb.setGravity(0, 0, -9.81, physicsClientId=self.client)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.dt, numSolverIterations=solver_iterations, physicsClientId=self.client
        )
        if gui:
            pb.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0, physicsClientId=self.client)
        self._steps = 0
        self._target = 0.0  # the simulated time advance() has been asked to reach, s
        self._pre_step: list[Callable[[], None]] = []
        self._post_step: list[Callable[[], None]] = []
        self.table = self._make_table()
        self.bins = {b.name: self._make_bin(b) for b in layout.bins}

    # -- clock ------------------------------------------------------------------------------------
    #: Its time is simulated (:class:`robots.interface.Clock`): it passes only in :meth:`advance`.
    simulated = True

    def now(self) -> float:
        """Simulated seconds since the world was made."""
        return self._steps * self.dt

    @property
    def step_count(self) -> int:
        """Physics steps taken since the world was made (``now() == step_count * dt``)."""
        return self._steps

    def advance(self, dt: float) -> None:
        """Step physics for ``dt`` seconds: whole 1/240 s steps, carrying the remainder to the next
        call, so that 50 calls of 0.02 s are exactly 240 steps."""
        self._target += dt
        while self.now() + self.dt / 2 <= self._target:
            self.step()

    def step(self) -> None:
        """One physics step with every registered controller around it."""
        for callback in self._pre_step:
            callback()
        pb.stepSimulation(physicsClientId=self.client)
        self._steps += 1
        for callback in self._post_step:
            callback()

    def on_pre_step(self, callback: Callable[[], None]) -> None:
        self._pre_step.append(callback)

    def on_post_step(self, callback: Callable[[], None]) -> None:
        self._post_step.append(callback)

    def close(self) -> None:
        if pb.isConnected(self.client):
            pb.disconnect(self.client)

    # -- furniture --------------------------------------------------------------------------------
    def static_bodies(self) -> set[int]:
        """Bodies that never move: the table and the bins."""
        return {self.table, *self.bins.values()}

    def _make_table(self) -> int:
        """A 1.4 m x 1.6 m table whose top is the world's z = 0."""
        half = (0.70, 0.80, 0.05)
        centre = (0.35, 0.0, -half[2])
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=TABLE_RGBA,
                                   physicsClientId=self.client)
        body = pb.createMultiBody(0, col, vis, basePosition=centre, physicsClientId=self.client)
        pb.changeDynamics(body, -1, lateralFriction=0.5, physicsClientId=self.client)
        return body

    def _make_bin(self, spec: Bin) -> int:
        """An open box (floor + four walls) standing on the table."""
        t = 0.005  # wall thickness, m
        lx, ly = spec.size
        h = spec.wall_height
        parts = [
            ((lx / 2 + t, ly / 2 + t, t / 2), (0, 0, t / 2)),
            ((t / 2, ly / 2 + t, h / 2), (lx / 2 + t / 2, 0, h / 2)),
            ((t / 2, ly / 2 + t, h / 2), (-lx / 2 - t / 2, 0, h / 2)),
            ((lx / 2 + t, t / 2, h / 2), (0, ly / 2 + t / 2, h / 2)),
            ((lx / 2 + t, t / 2, h / 2), (0, -ly / 2 - t / 2, h / 2)),
        ]
        extents = [p[0] for p in parts]
        offsets = [p[1] for p in parts]
        kinds = [pb.GEOM_BOX] * len(parts)
        col = pb.createCollisionShapeArray(kinds, halfExtents=extents, collisionFramePositions=offsets,
                                           physicsClientId=self.client)
        vis = pb.createVisualShapeArray(kinds, halfExtents=extents, visualFramePositions=offsets,
                                        rgbaColors=[BIN_RGBA] * len(parts), physicsClientId=self.client)
        return pb.createMultiBody(0, col, vis, basePosition=(*spec.center, 0.0), physicsClientId=self.client)

    def body_pose(self, body: int) -> np.ndarray:
        """4x4 world pose of a body's base."""
        pos, quat = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return pose_matrix(pos, quat)


def pose_matrix(position, quaternion) -> np.ndarray:
    """4x4 homogeneous matrix from a position (3,) and an xyzw quaternion."""
    t = np.eye(4)
    t[:3, :3] = np.array(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
    t[:3, 3] = position
    return t
