"""Ray-cast RGB-D frames of boxes on the table, for tests and benchmarks that run without the simulator.

The camera is a :class:`CameraMount` (pinhole, looking down); the table top is the plane z = 0 and
extends forever; boxes are oriented cuboids.  Depth is exact (plus the mount's noise and holes).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.interface import CameraIntrinsics, RGBDFrame
from robots.layout import CameraMount

TABLE_COLOR = (120, 120, 115)


@dataclass(frozen=True)
class Box:
    """An oriented cuboid in the world.

    Attributes:
        center: (x, y, z) of the box's centre, metres.
        size: full extents along the box's own x, y, z axes, metres.
        rotation: 3x3 ``world_R_box``.
        color: RGB uint8 of every face.
    """

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    color: tuple[int, int, int] = (200, 120, 60)


def box_on_table(
    x: float,
    y: float,
    size: tuple[float, float, float],
    yaw: float = 0.0,
    tilt: float = 0.0,
    color: tuple[int, int, int] = (200, 120, 60),
) -> Box:
    """A box turned by ``yaw`` (rad, about world z) and tipped by ``tilt`` (rad, about its own x axis)
    whose lowest corner touches the table at z = 0, its centre above (``x``, ``y``) metres."""
    cz, sz = np.cos(yaw), np.sin(yaw)
    ct, st = np.cos(tilt), np.sin(tilt)
    r = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]]) @ np.array(
        [[1.0, 0.0, 0.0], [0.0, ct, -st], [0.0, st, ct]]
    )
    half = np.asarray(size, float) / 2
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * half
    z = -float(np.min((corners @ r.T)[:, 2]))
    return Box((x, y, z), tuple(size), r, color)


def render_boxes(
    boxes: list[Box], mount: CameraMount | None = None, seed: int | np.random.Generator | None = None
) -> RGBDFrame:
    """The frame ``mount``'s camera (default: the standard :class:`CameraMount`) sees of ``boxes``.

    Depth is metres along the optical axis, with the mount's ``depth_noise`` (Gaussian, metres) and
    ``missing_depth`` (fraction of pixels set to 0) drawn from ``seed``.
    """
    mount = CameraMount() if mount is None else mount
    k = mount.intrinsics_matrix()
    world_T_camera = mount.world_T_camera()
    h, w = mount.height_px, mount.width
    cols, rows = np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float))
    # Ray direction per pixel with unit optical-axis component, so the ray parameter is the depth.
    rays_cam = np.stack([(cols - k[0, 2]) / k[0, 0], (rows - k[1, 2]) / k[1, 1], np.ones_like(cols)], -1)
    rays = rays_cam @ world_T_camera[:3, :3].T
    origin = world_T_camera[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = np.where(rays[..., 2] < 0, -origin[2] / rays[..., 2], np.inf)
    rgb = np.empty((h, w, 3), np.uint8)
    rgb[:] = TABLE_COLOR
    for box in boxes:
        t = _ray_box_depth(origin, rays, box)
        nearer = t < depth
        depth[nearer] = t[nearer]
        rgb[nearer] = box.color
    depth = np.where(np.isfinite(depth), depth, 0.0).astype(np.float32)
    rng = np.random.default_rng(seed)
    if mount.depth_noise > 0:
        depth += rng.normal(0.0, mount.depth_noise, depth.shape).astype(np.float32)
    if mount.missing_depth > 0:
        depth[rng.random(depth.shape) < mount.missing_depth] = 0.0
    return RGBDFrame(rgb, depth, CameraIntrinsics(k, w, h), world_T_camera)


def _ray_box_depth(origin: np.ndarray, rays: np.ndarray, box: Box) -> np.ndarray:
    """Ray parameter (= depth) of the first hit of every ray on ``box``, inf where it misses (slab test)."""
    r = np.asarray(box.rotation, float)
    o = r.T @ (origin - np.asarray(box.center, float))
    d = rays @ r
    half = np.asarray(box.size, float) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - o) / d
        t2 = (half - o) / d
    t_near = np.nanmax(np.minimum(t1, t2), axis=-1)
    t_far = np.nanmin(np.maximum(t1, t2), axis=-1)
    hit = (t_near <= t_far) & (t_near > 0)
    return np.where(hit, t_near, np.inf)
