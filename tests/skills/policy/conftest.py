"""Fixtures of the push-policy tests: synthetic frames of the cell's camera."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from robots.interface import CameraIntrinsics, RGBDFrame
from robots.layout import CameraMount

#: A box on the table: image centre (row, col), half side px, height above the table m.
Box = tuple[int, int, int, float]


@pytest.fixture
def make_frame() -> Callable[..., RGBDFrame]:
    """Factory of frames of the cell's camera over an empty grey table with red boxes on it."""

    def make(boxes: tuple[Box, ...] = ((240, 320, 20, 0.05),), mount: CameraMount | None = None) -> RGBDFrame:
        mount = mount or CameraMount()
        h, w = mount.height_px, mount.width
        rgb = np.full((h, w, 3), 128, np.uint8)
        depth = np.full((h, w), mount.height, np.float32)  # the optical axis is normal to the table
        for row, col, half, height in boxes:
            region = np.s_[row - half : row + half, col - half : col + half]
            rgb[region] = (200, 30, 30)
            depth[region] = mount.height - height
        intrinsics = CameraIntrinsics(K=mount.intrinsics_matrix(), width=w, height=h)
        return RGBDFrame(rgb=rgb, depth=depth, intrinsics=intrinsics, world_T_camera=mount.world_T_camera())

    return make


@pytest.fixture
def affordance_at() -> Callable[[tuple[int, int]], np.ndarray]:
    """Factory of 480 x 640 affordance maps: a Gaussian bump (sigma 10 px) at (row, col), peak 1."""

    def make(center_rc: tuple[int, int]) -> np.ndarray:
        rows, cols = np.mgrid[0:480, 0:640]
        d2 = (rows - center_rc[0]) ** 2 + (cols - center_rc[1]) ** 2
        return np.exp(-d2 / (2 * 10.0**2)).astype(np.float32)

    return make
