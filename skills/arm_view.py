"""Whether the arm, where it stands, hides the workspace from the camera over the table.

The tree looks at the workspace (captures a frame) from wherever the arm is when the arm hides no
part of it, and moves the arm to its observation pose first only when it does
(:class:`behaviours.perception.MoveToObservePose`).  After a place in a bin beside the workspace the
arm is out of the way there: the frame is taken at the bin and the arm goes straight on to the next
lift point instead of passing the observation pose (about 0.7 s of a 3.3 s pick on the toy-block line).

The model is conservative and needs only the joint positions and the camera's pose, so that it holds
for every backend.  The arm and the hand are chains of spheres (:data:`ARM_RADIUS`,
:data:`HAND_RADIUS`) every :data:`SAMPLE_STEP` along the segments between the joints' origins and the
hand's frames (:meth:`skills.kinematics.Kinematics.chain_points`); what the camera must see is the box
over the workspace grown by :data:`VIEW_MARGIN`, from the table up to a height (what the last frame
showed there, at least :data:`MIN_SEEN_HEIGHT`, plus :data:`HEIGHT_MARGIN`).  In the camera's image
plane, a sphere hides part of the box when its disc comes within its radius of the box's outline
(the convex hull of the box's eight corners, each edge's outward distance a lower bound of the true
one) and the sphere is nearer the camera than the box's farthest corner.  World frame: the arm's base
where ``world_T_base`` puts it, the table's top at z = 0, metres.
"""

from __future__ import annotations

import cv2
import numpy as np

from skills.kinematics import Kinematics
from skills.perception.reach import PALM_LENGTH, PALM_WIDTH

#: Radius of the spheres round the arm's links, m (the UR5's forearm and wrists: tubes of about 3.5 cm radius,
#: joint housings of 4.5 cm; the shoulder's 7.5 cm stays far from the view).
ARM_RADIUS = 0.06
#: Radius of the spheres round the hand, m: half the palm's diagonal (the open fingers lie within it)
#: and 1 cm more.
HAND_RADIUS = float(np.hypot(PALM_LENGTH, PALM_WIDTH) / 2 + 0.01)
#: Distance between two spheres along a segment, m.
SAMPLE_STEP = 0.02
#: How far past the workspace's edges the camera must see, m: the camera's pose is known to a few
#: millimetres after calibration, and a push patch reaches a little beyond an object at the edge.
VIEW_MARGIN = 0.03
#: Height above the table up to which the camera must see over the workspace, at least, m: the toy
#: blocks and low products; taller things the last frame showed raise it (:func:`seen_height`).
MIN_SEEN_HEIGHT = 0.10
#: Added to the tallest height the last frame showed, m (a tote tipped in since then piles up a little).
HEIGHT_MARGIN = 0.05
#: How many of :meth:`Kinematics.chain_points` belong to the hand (tool0, fingers' middle, tips); the
#: segment from the last joint to the first of them is the wrist.
HAND_POINTS = 3


def seen_height(tallest: float | None) -> float:
    """How high over the workspace the camera must see, m, where the last frame's tallest thing there
    was ``tallest`` m above the table (None: no frame yet)."""
    return max(MIN_SEEN_HEIGHT, tallest or 0.0) + HEIGHT_MARGIN


def arm_spheres(kinematics: Kinematics, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centres N x 3, radii N) of the spheres that enclose the arm and the hand at joints ``q`` (rad), m."""
    chain = kinematics.chain_points(q)
    centres, radii = [], []
    for i in range(len(chain) - 1):
        a, b = chain[i], chain[i + 1]
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / SAMPLE_STEP)))
        t = np.linspace(0.0, 1.0, count + 1)[:, None]
        centres.append(a + t * (b - a))
        hand = i >= len(chain) - HAND_POINTS  # the segments from tool0 on
        radii.append(np.full(count + 1, HAND_RADIUS if hand else ARM_RADIUS))
    return np.vstack(centres), np.concatenate(radii)


def arm_hides_workspace(kinematics: Kinematics, q: np.ndarray, world_T_base: np.ndarray, world_T_camera: np.ndarray,
                        workspace_bounds: tuple[np.ndarray, np.ndarray], height: float) -> bool:
    """True when the arm at joints ``q`` (rad), its base at ``world_T_base`` (4 x 4), may hide part of
    the workspace from the camera at ``world_T_camera`` (4 x 4, optical frame: z along the axis);
    ``workspace_bounds``: ((x_min, y_min), (x_max, y_max)) of the workspace on the table, m
    (``CellLayout.workspace_bounds``); ``height``: how high over it the camera must see, m
    (:func:`seen_height`)."""
    centres, radii = arm_spheres(kinematics, q)
    world_T_base = np.asarray(world_T_base, float)
    centres = centres @ world_T_base[:3, :3].T + world_T_base[:3, 3]
    camera_T_world = np.linalg.inv(np.asarray(world_T_camera, float))
    (x0, y0), (x1, y1) = (np.asarray(b, float) for b in workspace_bounds)
    m = VIEW_MARGIN
    corners = np.array([[x, y, z] for x in (x0 - m, x1 + m) for y in (y0 - m, y1 + m) for z in (0.0, height)])
    box = corners @ camera_T_world[:3, :3].T + camera_T_world[:3, 3]
    spheres = centres @ camera_T_world[:3, :3].T + camera_T_world[:3, 3]
    if np.any(box[:, 2] <= 0.0):
        return True  # part of the workspace behind the camera's image plane: nothing to say
    hull = cv2.convexHull((box[:, :2] / box[:, 2:]).astype(np.float32)).reshape(-1, 2).astype(float)
    # each edge's outward normal (the hull runs one way round: its centroid is inside every edge)
    edges = np.roll(hull, -1, axis=0) - hull
    normals = np.c_[edges[:, 1], -edges[:, 0]] / np.linalg.norm(edges, axis=1, keepdims=True)
    normals *= np.sign(((hull.mean(axis=0) - hull) * normals).sum(axis=1, keepdims=True)) * -1.0
    depth = spheres[:, 2]
    near = depth - radii
    # a sphere reaching to the image plane's side of the camera hides everything, conservatively
    disc = np.where(near > 0.0, radii / np.maximum(near, 1e-9), np.inf)
    image = spheres[:, :2] / np.where(depth > 0.0, depth, 1.0)[:, None]
    outward = ((image[:, None, :] - hull[None, :, :]) * normals[None, :, :]).sum(axis=2).max(axis=1)
    return bool(np.any((outward <= disc) & (near < box[:, 2].max())))
