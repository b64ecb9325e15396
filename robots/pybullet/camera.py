"""The simulated RGB-D camera: a pinhole renderer, then the mount's sensor model (noise, holes, pose error)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager

import numpy as np

from robots.interface import CameraIntrinsics, RGBDFrame
from robots.layout import CameraMount
from robots.pybullet.bullet import pb
from robots.pybullet.world import SimWorld
from robots.sensor_model import pose_error_transform

NEAR, FAR = 0.1, 3.0  # clipping planes, m
#: A link counts as in view when its bounding box reaches within this many pixels of the image.
CULL_MARGIN_PX = 8

Shape = tuple[int, int, int, list[float]]  # body, link, shape index (within the link), RGBA


def visual_shapes(client: int, bodies: Iterable[int]) -> list[Shape]:
    """Every visual shape of ``bodies``, as (body, link, index within the link, RGBA)."""
    shapes: list[Shape] = []
    for body in bodies:
        index: dict[int, int] = {}
        for shape in pb.getVisualShapeData(body, physicsClientId=client):
            link = shape[1]
            index[link] = index.get(link, -1) + 1
            shapes.append((body, link, index[link], list(shape[7])))
    return shapes


@contextmanager
def transparent(client: int, shapes: Iterable[Shape]) -> Iterator[None]:
    """Within the block ``shapes`` are fully transparent, which the renderer skips; after it, as they were."""
    shapes = list(shapes)
    for body, link, index, rgba in shapes:
        pb.changeVisualShape(body, link, shapeIndex=index, rgbaColor=[*rgba[:3], 0.0], physicsClientId=client)
    try:
        yield
    finally:
        for body, link, index, rgba in shapes:
            pb.changeVisualShape(body, link, shapeIndex=index, rgbaColor=rgba, physicsClientId=client)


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
        self._shapes = visual_shapes(client, bodies)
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
        hidden = [shape for shape in self._shapes if outside[shape[0], shape[1]]]
        with transparent(self._client, hidden):
            yield {(body, link) for body, link, _, _ in hidden}


class StaticBackground:
    """The bodies that never move (the table, the bins), rendered once; every later frame renders only
    the rest and keeps, pixel by pixel, the nearer of the two.

    The renderer rasterises without anti-aliasing, shadows or blending, so each pixel holds the
    nearest fragment drawn at it; taking the nearer of two renders is its own depth test, and the
    frame is the same, bit for bit, as one render of everything (tested).  The table's top fills
    most of the image and was ~75 % of a 640 x 480 render: ~21 ms a frame instead of ~74 (benchmarks/sim.py).

    Args:
        client: the PyBullet client.
        bodies: the static bodies; they must not move or change colour while the camera lives.
    """

    def __init__(self, client: int, bodies: Iterable[int]) -> None:
        self._client = client
        self._bodies = frozenset(bodies)
        self._shapes = visual_shapes(client, sorted(self._bodies))
        self._rgba: np.ndarray | None = None  # the static bodies alone: H x W x 4 uint8, H x W depth buffer
        self._zbuffer: np.ndarray | None = None

    def render(self, draw: Callable[[], tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
        """The frame ``draw()`` (RGBA, depth buffer) would give with every body in view, made from a
        draw without the static bodies and the cached draw of them alone (made at the first call)."""
        if not self._shapes:
            return draw()
        if self._rgba is None:
            client = self._client
            count = pb.getNumBodies(physicsClientId=client)
            bodies = [pb.getBodyUniqueId(i, physicsClientId=client) for i in range(count)]
            with transparent(client, visual_shapes(client, [b for b in bodies if b not in self._bodies])):
                self._rgba, self._zbuffer = draw()
        with transparent(self._client, self._shapes):
            rgba, zbuffer = draw()
        nearer = zbuffer < self._zbuffer  # on a tie the static bodies keep it (built, and drawn, first)
        return np.where(nearer[..., None], rgba, self._rgba), np.where(nearer, zbuffer, self._zbuffer)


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
        static_bodies: bodies rendered once and kept (:class:`StaticBackground`; the same frame,
            rendered faster).  None: the world's table and bins (``SimWorld.static_bodies``).
    """

    def __init__(self, world: SimWorld, mount: CameraMount, seed: int = 0, culled_bodies: Iterable[int] = (),
                 unseen_links: Iterable[tuple[int, int]] = (), static_bodies: Iterable[int] | None = None) -> None:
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
        self._background = StaticBackground(world.client,
                                            world.static_bodies() if static_bodies is None else static_bodies)

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def capture(self) -> RGBDFrame:
        with self._culling.culled():
            rgba, zbuffer = self._background.render(self._draw)
        rgb = rgba[:, :, :3].copy()
        depth = (FAR * NEAR / (FAR - (FAR - NEAR) * zbuffer)).astype(np.float32)
        depth[zbuffer >= 1.0] = 0.0
        if not self._sensor.is_ideal:
            depth, rgb = self._sensor.apply(depth, rgb, self._intrinsics.fx, self._rng)
        return RGBDFrame(rgb, depth, self._intrinsics, self._reported_T.copy(), t=self._world.now(),
                         meta={"sensor": self._sensor.name})

    def _draw(self) -> tuple[np.ndarray, np.ndarray]:
        """One render of what is visible now: RGBA (H x W x 4 uint8) and the depth buffer (H x W float32)."""
        m = self._mount
        _, _, rgba, zbuffer, _ = pb.getCameraImage(
            m.width, m.height_px, self._view, self._projection,
            renderer=pb.ER_TINY_RENDERER, flags=pb.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self._world.client,
        )
        return (np.asarray(rgba, dtype=np.uint8).reshape(m.height_px, m.width, 4),
                np.asarray(zbuffer, dtype=np.float32).reshape(m.height_px, m.width))
