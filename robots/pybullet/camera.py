"""The simulated Kinect-v2-like RGB-D camera: a pinhole renderer with optional depth noise."""

from __future__ import annotations

import numpy as np
import pybullet as pb

from robots.interface import CameraIntrinsics, RGBDFrame
from robots.layout import CameraMount
from robots.pybullet.world import SimWorld

NEAR, FAR = 0.1, 3.0  # clipping planes, m


class SimCamera:
    """Renders RGB and metric depth with PyBullet's CPU renderer (works headless).

    Args:
        world: the simulation.
        mount: pose, resolution, field of view and depth imperfections.
        seed: seeds the depth noise and missing-pixel draws.
    """

    def __init__(self, world: SimWorld, mount: CameraMount, seed: int = 0) -> None:
        self._world = world
        self._mount = mount
        self._rng = np.random.default_rng(seed)
        self._intrinsics = CameraIntrinsics(mount.intrinsics_matrix(), mount.width, mount.height_px)
        self._world_T_camera = mount.world_T_camera()
        eye = self._world_T_camera[:3, 3]
        forward = self._world_T_camera[:3, 2]
        up = -self._world_T_camera[:3, 1]  # image up
        self._view = pb.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist())
        aspect = mount.width / mount.height_px
        self._projection = pb.computeProjectionMatrixFOV(mount.fov_y, aspect, NEAR, FAR)

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def capture(self) -> RGBDFrame:
        m = self._mount
        _, _, rgba, zbuffer, _ = pb.getCameraImage(
            m.width, m.height_px, self._view, self._projection,
            renderer=pb.ER_TINY_RENDERER, flags=pb.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self._world.client,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(m.height_px, m.width, 4)[:, :, :3].copy()
        zbuffer = np.asarray(zbuffer, dtype=np.float32).reshape(m.height_px, m.width)
        depth = (FAR * NEAR / (FAR - (FAR - NEAR) * zbuffer)).astype(np.float32)
        depth[zbuffer >= 1.0] = 0.0
        if m.depth_noise > 0:
            depth += self._rng.normal(0.0, m.depth_noise, depth.shape).astype(np.float32)
        if m.missing_depth > 0:
            depth[self._rng.random(depth.shape) < m.missing_depth] = 0.0
        return RGBDFrame(rgb, depth, self._intrinsics, self._world_T_camera.copy(), t=self._world.now())
