"""The simulated RGB-D camera: a pinhole renderer, then the mount's sensor model (noise, holes, pose error)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager

import numpy as np
import pybullet as pb

from robots.interface import CameraIntrinsics, RGBDFrame
from robots.layout import CameraMount
from robots.pybullet.world import SimWorld
from robots.sensor_model import pose_error_transform

NEAR, FAR = 0.1, 3.0  # clipping planes, m
#: A link counts as in view when its bounding box reaches within this many pixels of the image.
CULL_MARGIN_PX = 8


class OutOfViewCulling:
    """Leaves the links of some bodies out of a render while their bounding boxes lie wholly outside
    the camera's view (the arm at its observation pose: its meshes are most of a render's cost).

    The renderer casts no shadows, so a link outside the view changes no pixel: a frame is the same
    with or without culling.  A link is hidden by making its visual shapes transparent for the
    render and given its colours back after.

    Args:
        client: the PyBullet client.
        bodies: the bodies whose links may be left out.
        world_T_camera: the true camera pose (4 x 4; x right, y down, z along the optical axis).
        intrinsics: the pinhole model the image is rendered with.
        unseen: (body, link) pairs loaded without their own visual meshes (a cell that never shows
            the arm); a render while one of them is in view raises RuntimeError instead of a frame
            that would differ.
    """

    def __init__(self, client: int, bodies: Iterable[int], world_T_camera: np.ndarray,
                 intrinsics: CameraIntrinsics, unseen: Iterable[tuple[int, int]] = ()) -> None:
        self._client = client
        self._unseen = tuple(unseen)
        self._shapes: list[tuple[int, int, int, list[float]]] = []  # body, link, shape index, RGBA
        for body in bodies:
            index: dict[int, int] = {}
            for shape in pb.getVisualShapeData(body, physicsClientId=client):
                link = shape[1]
                index[link] = index.get(link, -1) + 1
                self._shapes.append((body, link, index[link], list(shape[7])))
        m, fx, fy, cx, cy = CULL_MARGIN_PX, intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy
        w, h = intrinsics.width, intrinsics.height
        # the view as half-spaces n . p + d >= 0 in the camera frame: the image's four sides, near and far
        camera_planes = np.array([[fx, 0, cx + m, 0], [-fx, 0, w + m - cx, 0], [0, fy, cy + m, 0],
                                  [0, -fy, h + m - cy, 0], [0, 0, 1, -NEAR], [0, 0, -1, FAR]], float)
        rotation, origin = world_T_camera[:3, :3], world_T_camera[:3, 3]
        normals = camera_planes[:, :3] @ rotation.T  # the same planes in the world frame
        self._planes = np.c_[normals, camera_planes[:, 3] - normals @ origin]

    def _outside(self, body: int, link: int) -> bool:
        low, high = pb.getAABB(body, link, physicsClientId=self._client)
        corners = np.array([[x, y, z, 1.0] for x in (low[0], high[0]) for y in (low[1], high[1])
                            for z in (low[2], high[2])])
        return bool(np.any(np.all(corners @ self._planes.T < 0.0, axis=0)))

    @contextmanager
    def culled(self) -> Iterator[set[tuple[int, int]]]:
        """Within the block the links outside the view are transparent (it yields their (body, link)
        pairs); after it, as they were."""
        links = {(body, link) for body, link, _, _ in self._shapes} | set(self._unseen)
        outside = {pair: self._outside(*pair) for pair in links}  # each link's box tested once
        in_view = [pair for pair in self._unseen if not outside[pair]]
        if in_view:
            raise RuntimeError(f"links {sorted(link for _, link in in_view)} are in the camera's view, but this "
                               "simulated cell was built without their visual meshes (arm_visuals=False)")
        hidden = []
        for body, link, index, rgba in self._shapes:
            if outside[body, link]:
                pb.changeVisualShape(body, link, shapeIndex=index, rgbaColor=[*rgba[:3], 0.0],
                                     physicsClientId=self._client)
                hidden.append((body, link, index, rgba))
        try:
            yield {(body, link) for body, link, _, _ in hidden}
        finally:
            for body, link, index, rgba in hidden:
                pb.changeVisualShape(body, link, shapeIndex=index, rgbaColor=rgba, physicsClientId=self._client)


class SimCamera:
    """Renders RGB and metric depth with PyBullet's CPU renderer (works headless).

    Args:
        world: the simulation.
        mount: pose, resolution, field of view and the sensor model (:meth:`CameraMount.sensor_model`).
        seed: seeds the sensor model's draws, and (separately, so it does not depend on how many
            frames were taken) the direction of the reported pose's error.
        culled_bodies: bodies whose links are left out of a render while outside the view
            (:class:`OutOfViewCulling`; the same frame, rendered faster), e.g. the arm.
        unseen_links: (body, link) pairs built without visual shapes; a capture while one is in view
            raises RuntimeError (:class:`OutOfViewCulling`).
    """

    def __init__(self, world: SimWorld, mount: CameraMount, seed: int = 0, culled_bodies: Iterable[int] = (),
                 unseen_links: Iterable[tuple[int, int]] = ()) -> None:
        self._world = world
        self._mount = mount
        self._rng = np.random.default_rng(seed)
        self._sensor = mount.sensor_model()
        self._intrinsics = CameraIntrinsics(mount.intrinsics_matrix(), mount.width, mount.height_px)
        self._world_T_camera = mount.world_T_camera()
        error = pose_error_transform(mount.pose_error_mm, mount.pose_error_deg, np.random.default_rng([seed, 15]))
        #: the pose the frames report: the true one unless the mount has a calibration error
        self._reported_T = self._world_T_camera @ error
        eye = self._world_T_camera[:3, 3]
        forward = self._world_T_camera[:3, 2]
        up = -self._world_T_camera[:3, 1]  # image up
        self._view = pb.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist())
        aspect = mount.width / mount.height_px
        self._projection = pb.computeProjectionMatrixFOV(mount.fov_y, aspect, NEAR, FAR)
        self._culling = OutOfViewCulling(world.client, culled_bodies, self._world_T_camera, self._intrinsics,
                                         unseen_links)

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def capture(self) -> RGBDFrame:
        m = self._mount
        with self._culling.culled():
            _, _, rgba, zbuffer, _ = pb.getCameraImage(
                m.width, m.height_px, self._view, self._projection,
                renderer=pb.ER_TINY_RENDERER, flags=pb.ER_NO_SEGMENTATION_MASK,
                physicsClientId=self._world.client,
            )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(m.height_px, m.width, 4)[:, :, :3].copy()
        zbuffer = np.asarray(zbuffer, dtype=np.float32).reshape(m.height_px, m.width)
        depth = (FAR * NEAR / (FAR - (FAR - NEAR) * zbuffer)).astype(np.float32)
        depth[zbuffer >= 1.0] = 0.0
        if not self._sensor.is_ideal:
            depth, rgb = self._sensor.apply(depth, rgb, self._intrinsics.fx, self._rng)
        return RGBDFrame(rgb, depth, self._intrinsics, self._reported_T.copy(), t=self._world.now(),
                         meta={"sensor": self._sensor.name})
