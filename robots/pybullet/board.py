"""A flat textured calibration board carried rigidly by a link of the arm (``tool0``), for simulated
camera-to-robot calibration.

The board is a visual-only body (no collision shape, no mass: it never touches anything) whose pose
is set to ``link pose x link_T_board`` after every physics step, so it is exactly rigid on the
flange whatever the arm does.  Its shape is a rectangle of ``size`` metres made of two triangles
with explicit texture coordinates (a PyBullet box maps a texture onto its faces in pieces, so a
box is not used); the tiny renderer draws the texture on it.

Board frame (as OpenCV's calibration targets): origin at the top-left corner of the image, x along
the image's columns, y along its rows, the printed face looking along -z.  Image pixel (row r,
col c) of an image of h x w pixels is the board point (c / w * size[0], r / h * size[1], 0).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import cv2
import numpy as np

from robots.pybullet.bullet import pb
from robots.pybullet.suction import _quaternion  # the one rotation -> quaternion conversion of the package
from robots.pybullet.world import SimWorld, pose_matrix

__all__ = ["TexturedBoard", "attach_board"]


class TexturedBoard:
    """The board's body in the simulation; :meth:`pose` is its ground truth (tests only)."""

    def __init__(self, world: SimWorld, body: int, robot_body: int, link: int, link_T_board: np.ndarray) -> None:
        self.world = world
        self.body = body
        self._robot_body = robot_body
        self._link = link
        self.link_T_board = np.asarray(link_T_board, float).copy()
        world.on_post_step(self.follow)
        self.follow()

    def link_pose(self) -> np.ndarray:
        """World pose (4x4) of the carrying link's URDF frame."""
        state = pb.getLinkState(self._robot_body, self._link, computeForwardKinematics=True,
                                physicsClientId=self.world.client)
        return pose_matrix(state[4], state[5])

    def pose(self) -> np.ndarray:
        """World pose (4x4) of the board frame."""
        return self.link_pose() @ self.link_T_board

    def follow(self) -> None:
        """Put the board where the link carries it (runs after every physics step)."""
        t = self.pose()
        quaternion = _quaternion(t[:3, :3])
        pb.resetBasePositionAndOrientation(self.body, t[:3, 3].tolist(), quaternion,
                                           physicsClientId=self.world.client)


def attach_board(world: SimWorld, robot_body: int, link: int, image: np.ndarray, size: tuple[float, float],
                 link_T_board: np.ndarray) -> TexturedBoard:
    """Make a board printed with ``image`` (uint8 HxW grey or HxWx3 RGB) of ``size`` (width along x,
    height along y, metres) and fix it to ``link`` of ``robot_body`` at ``link_T_board`` (4x4).

    The image and the mesh are written to a temporary folder, loaded, and deleted again.
    """
    image = np.asarray(image, np.uint8)
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    w, h = float(size[0]), float(size[1])
    client = world.client
    with tempfile.TemporaryDirectory(prefix="pickcell-board-") as folder:
        texture_file = Path(folder) / "board.png"
        cv2.imwrite(str(texture_file), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
        mesh_file = Path(folder) / "board.obj"
        # texture v runs up the image (row 0 is v = 1); both windings, so either side is drawn
        mesh_file.write_text(
            f"v 0 0 0\nv {w} 0 0\nv {w} {h} 0\nv 0 {h} 0\n"
            "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\n"
            "vn 0 0 -1\nvn 0 0 1\n"
            "f 1/1/1 3/3/1 2/2/1\nf 1/1/1 4/4/1 3/3/1\n"
            "f 1/1/2 2/2/2 3/3/2\nf 1/1/2 3/3/2 4/4/2\n"
        )
        visual = pb.createVisualShape(pb.GEOM_MESH, fileName=str(mesh_file), rgbaColor=[1, 1, 1, 1],
                                      physicsClientId=client)
        body = pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=visual,
                                  physicsClientId=client)
        texture = pb.loadTexture(str(texture_file), physicsClientId=client)
    pb.changeVisualShape(body, -1, textureUniqueId=texture, physicsClientId=client)
    return TexturedBoard(world, body, robot_body, link, link_T_board)

