"""Where the suction cup lifts: the lift point and surface normal under a pixel, from the depth image.

``lift_point_from_pixel`` turns the affordance map's best pixel into a 3D lift point with a surface
normal estimated robustly from the depth around it, checks that the cup's rim would rest on one
surface, and finds the narrowest extent of the face under the cup (:func:`face_extent`), where
the fingers should close so that the lifted object comes up between them.  Given where the hand can
come down (:class:`~skills.perception.reach.ReachMap`), it also checks that the open fingers and
the palm clear what stands round the lift point at some yaw, and turns the fingers to one that does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from robots.camera_geometry import deproject_to_world
from robots.interface import RGBDFrame
from skills.motion import pose
from skills.perception.depth_filter import DEFAULT_FILTER, DepthFilterConfig, prepared
from skills.perception.finger_map import colour_edges
from skills.perception.reach import YAWS as REACH_YAWS
from skills.perception.reach import ReachMap


class GraspError(ValueError):
    """The lift point cannot be used (no depth there, surface too steep, ...)."""


@dataclass(frozen=True)
class LiftPoint:
    """Where and how the cup approaches.

    Attributes:
        pixel: (row, col) in the frame.
        position: world point on the surface, m.
        normal: unit surface normal (world, pointing away from the surface).
        approach: unit approach axis of the cup (world, pointing into the surface): minus the
            normal, tilted toward vertical to stay within the cup's angle limit.
        closing_yaw: world yaw (rad from +x toward +y, in [-pi/2, pi/2)) of the fingers' closing
            axis: across the narrowest extent of the face under the cup (:func:`face_extent`),
            so that the lifted object comes up between the open fingers; None: any yaw will do.
        face_width: the face's extent along that axis, m (None with ``closing_yaw``).
        face_length: its largest extent along any horizontal axis, m (None with ``closing_yaw``).
        turn_for_clearance: the hand clears what stands round the lift point only at some yaws, so
            the fingers must close at ``closing_yaw`` (one of them) whatever the face needs.
        clear_height: the tallest thing the camera saw in the workspace, m above the table: the
            lift raises the object above it before the carry (:func:`skills.grasp.lift_distance`).
    """

    pixel: tuple[int, int]
    position: np.ndarray
    normal: np.ndarray
    approach: np.ndarray
    closing_yaw: float | None = None
    face_width: float | None = None
    face_length: float | None = None
    turn_for_clearance: bool = False
    clear_height: float = 0.0

    def needs_yaw(self, opening: float) -> bool:
        """Whether the fingers must close at ``closing_yaw``: the hand clears its surroundings only
        at some yaws, or the face would not come up between fingers ``opening`` m apart (less
        FACE_FIT_MARGIN) at any yaw.  Otherwise the yaw is left to the arm (no wrist turn: the pick
        is quicker)."""
        if self.turn_for_clearance:
            return True
        return self.closing_yaw is not None and self.face_length is not None and \
            self.face_length > opening - FACE_FIT_MARGIN

    def cup_pose(self, standoff: float) -> np.ndarray:
        """4x4 pose of the cup face ``standoff`` m back from the point along the approach axis; its
        x axis (the fingers' closing axis) at ``closing_yaw`` where there is one."""
        z = self.approach
        if self.closing_yaw is None:
            x = np.cross([0.0, 1.0, 0.0], z)
        else:
            x = np.array([np.cos(self.closing_yaw), np.sin(self.closing_yaw), 0.0])
            x -= (x @ z) * z
        if np.linalg.norm(x) < 1e-6:
            x = np.array([1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        return pose(self.position - standoff * z, np.stack([x, y, z], axis=1))


#: The cup's disk must lie at least this much on one plane (inliers within the noise band) to seal.
SEAL_MIN_SUPPORT = 0.7
#: Flatness a surface under the cup may have beyond the depth noise and still seal (lip compliance), m.
SEAL_FLATNESS = 0.002


def lift_point_from_pixel(frame: RGBDFrame, pixel: tuple[int, int], window_m: float, max_tilt: float,
                          depth_filter: DepthFilterConfig = DEFAULT_FILTER, reach: ReachMap | None = None,
                          opening: float | None = None) -> LiftPoint:
    """The lift point at ``pixel`` (row, col): the surface under a cup of radius ``window_m`` metres,
    estimated robustly from the prepared frame (:func:`skills.perception.depth_filter.prepared`).

    A plane is fitted to the deprojected points of the cup's disk that lie within 2 cm of the pixel's
    depth, by iteratively reweighted least squares (points farther than 2.5 robust sigmas -- at
    least ``SEAL_FLATNESS`` plus 3 noise sigmas -- from the plane are dropped and it is refitted):
    its normal is the surface normal, and the point is where the pixel's ray meets it, so that one
    noisy reading neither tips the cup nor sets its depth.  The approach axis follows the normal but
    is limited to ``max_tilt`` rad from vertical.

    The seal-margin check: fewer than ``SEAL_MIN_SUPPORT`` of the disk's readings on that plane (the
    noise band widened by the frame's measured noise floor) means the rim would hang over an edge.

    With ``reach`` (and the fingers' ``opening``, m) the hand must clear the lift point's
    surroundings at some yaw (:meth:`~skills.perception.reach.ReachMap.clear_yaws`); where it clears
    them only at some, the fingers close at the clear yaw across which the face is narrowest
    (``turn_for_clearance``).

    Raises:
        GraspError: no depth at or around the pixel, the rim would not rest on one surface, or the
            hand cannot come down to the lift point at any yaw.
    """
    frame = prepared(frame, depth_filter)
    row, col = int(pixel[0]), int(pixel[1])
    h, w = frame.shape
    if not (0 <= row < h and 0 <= col < w):
        raise GraspError(f"lift pixel {pixel} is outside the {h}x{w} image")
    # the depth at the pixel, or the median of a 7x7 neighbourhood where it is missing
    near = frame.depth[max(0, row - 3):row + 4, max(0, col - 3):col + 4]
    near = near[np.isfinite(near) & (near > 0)]
    if near.size == 0:
        raise GraspError(f"no depth reading at lift pixel {pixel}")
    z = float(frame.depth[row, col])
    if not (np.isfinite(z) and z > 0):
        z = float(np.median(near))
    radius = max(2, int(round(window_m * frame.intrinsics.fx / z)))
    r0, r1 = max(0, row - radius), min(h, row + radius + 1)
    c0, c1 = max(0, col - radius), min(w, col + radius + 1)
    sub = frame.depth[r0:r1, c0:c1]
    grid_r, grid_c = np.mgrid[r0:r1, c0:c1]
    in_disk = (grid_r - row) ** 2 + (grid_c - col) ** 2 <= radius**2
    readings = in_disk & np.isfinite(sub) & (sub > 0)
    rows, cols = np.nonzero(readings & (np.abs(sub - z) < 0.02))
    pts = deproject_to_world(frame.intrinsics, frame.world_T_camera, rows + r0, cols + c0, sub[rows, cols])
    position = frame.deproject(row, col, z)
    normal = np.array([0.0, 0.0, 1.0])
    face = None
    if len(pts) >= 6:
        noise = float(frame.meta.get("filtered_noise_m", 0.0))
        normal, centroid, inliers = _robust_plane(pts, SEAL_FLATNESS / 2 + 3 * noise)
        support = inliers.sum() / max(1, int(readings.sum()))
        if support < SEAL_MIN_SUPPORT:
            raise GraspError(f"the cup at lift pixel {pixel} would not rest on one surface: {support:.0%} of "
                             f"its disk lies on the plane under it (< {SEAL_MIN_SUPPORT:.0%}, "
                             f"noise {noise * 1e3:.1f} mm)")
        eye = frame.world_T_camera[:3, 3]
        ray = position - eye
        along = float(ray @ normal)
        if abs(along) > 1e-9:  # the ray through the pixel meets the fitted plane
            position = eye + ray * float((centroid - eye) @ normal) / along
        face = face_extent(frame, (row, col), normal, centroid, FACE_BAND + 3 * noise)
    lift = LiftPoint((row, col), position, normal, _limited_approach(normal, max_tilt))
    if face is not None:
        best = int(np.argmin(face))
        lift = replace(lift, closing_yaw=float(CLOSING_YAWS[best]), face_width=float(face[best]),
                       face_length=float(face.max()))
    return lift if reach is None else _clear_of_surroundings(lift, reach, face, opening)


def _clear_of_surroundings(lift: LiftPoint, reach: ReachMap, face: np.ndarray | None,
                           opening: float | None) -> LiftPoint:
    """``lift`` with the fingers turned to a yaw at which the hand clears what stands round it
    (see :func:`lift_point_from_pixel`); GraspError where there is none."""
    clear = reach.clear_yaws(lift.position)
    if clear.all():
        return lift
    if not clear.any():
        raise GraspError(f"the hand cannot come down to the lift point {lift.position.round(3).tolist()} m at any "
                         "yaw: the open fingers or the palm would meet what stands round it")
    # the closing yaws (CLOSING_YAWS, 5 deg apart) whose nearest yaw of the reach map is clear
    step = np.pi / len(REACH_YAWS)
    nearest = np.round((CLOSING_YAWS % np.pi) / step).astype(int) % len(REACH_YAWS)
    allowed = clear[nearest]
    if face is not None:
        best = int(np.argmin(np.where(allowed, face, np.inf)))
        if opening is not None and face[best] > opening - FACE_FIT_MARGIN:
            raise GraspError(f"the face under the cup is {face[best] * 1e3:.0f} mm across at every yaw the hand "
                             "clears its surroundings at: wider than the fingers' opening")
        return replace(lift, closing_yaw=float(CLOSING_YAWS[best]), face_width=float(face[best]),
                       turn_for_clearance=True)
    # no face measured: the clear yaw farthest from a blocked one
    blocked = np.flatnonzero(~clear)
    gap = np.array([np.min(np.abs((k - blocked + len(clear) / 2) % len(clear) - len(clear) / 2)) for k in
                    range(len(clear))])
    k = int(np.argmax(np.where(clear, gap, -1)))
    return replace(lift, closing_yaw=float((REACH_YAWS[k] + np.pi / 2) % np.pi - np.pi / 2), turn_for_clearance=True)


#: How far around the lift point the face under the cup is looked at to choose the fingers' yaw, m
#: (an object wider than this is wider than the fingers' opening anyway).
FACE_WINDOW = 0.08
#: Distance from the cup's plane within which a reading belongs to the face, m (plus 3 noise sigmas).
FACE_BAND = 0.004
#: Yaws tried for the closing axis, over half a turn.
CLOSING_YAWS = np.radians(np.arange(-90.0, 90.0, 5.0))
#: Room the face needs inside the fingers' opening to come up between them at any yaw, m.
FACE_FIT_MARGIN = 0.02


def face_extent(frame: RGBDFrame, pixel: tuple[int, int], normal: np.ndarray, centroid: np.ndarray,
                band: float) -> np.ndarray | None:
    """The face under the cup's extent (m) along each of CLOSING_YAWS: the fingers should close across
    its narrowest so that the object the cup pulls in comes up between them (a 10 x 5 cm brick
    lengthwise across an 11 cm opening jams on the finger tips).  The face: the readings
    within ``band`` m of the cup's plane (``normal`` through ``centroid``, world) connected to
    ``pixel`` in the image without crossing a colour edge
    (:func:`~skills.perception.finger_map.colour_edges`), within FACE_WINDOW of it.  None when the
    face has too few readings to say.
    """
    row, col = pixel
    h, w = frame.shape
    z = float(frame.depth[row, col]) if np.isfinite(frame.depth[row, col]) else float(
        (np.linalg.inv(frame.world_T_camera) @ np.append(centroid, 1.0))[2])
    radius = max(3, int(round(FACE_WINDOW * frame.intrinsics.fx / max(z, 1e-3))))
    r0, r1, c0, c1 = max(0, row - radius), min(h, row + radius + 1), max(0, col - radius), min(w, col + radius + 1)
    sub = frame.depth[r0:r1, c0:c1]
    grid_r, grid_c = np.mgrid[r0:r1, c0:c1]
    points = deproject_to_world(frame.intrinsics, frame.world_T_camera, grid_r, grid_c,
                                np.where(np.isfinite(sub) & (sub > 0), sub, np.nan))
    on_face = np.abs((points - centroid) @ normal) < band  # NaN compares False
    on_face &= ~colour_edges(frame.rgb[r0:r1, c0:c1])  # a touching neighbour of one height, another colour
    _, labels = cv2.connectedComponents(on_face.astype(np.uint8), connectivity=4)
    label = labels[row - r0, col - c0]
    if label == 0:
        return None
    face = points[labels == label][:, :2]
    if len(face) < 10:
        return None
    hull = cv2.convexHull(face.astype(np.float32)).reshape(-1, 2).astype(np.float64)
    axes = np.stack([np.cos(CLOSING_YAWS), np.sin(CLOSING_YAWS)], axis=1)  # (K, 2)
    spans = hull @ axes.T  # (points, K)
    return spans.max(axis=0) - spans.min(axis=0)


def _robust_plane(points: np.ndarray, min_band: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(unit normal with z >= 0, centroid, bool inlier mask) of the plane through ``points`` (N, 3):
    least squares, then three refits on the points within max(2.5 robust sigmas, ``min_band``) m."""
    inliers = np.ones(len(points), bool)
    normal, centroid = np.array([0.0, 0.0, 1.0]), points.mean(axis=0)
    for _ in range(4):
        centroid = points[inliers].mean(axis=0)
        normal = np.linalg.svd(points[inliers] - centroid, full_matrices=False)[2][2]
        normal = normal if normal[2] >= 0 else -normal
        residual = (points - centroid) @ normal
        sigma = 1.4826 * float(np.median(np.abs(residual[inliers])))
        updated = np.abs(residual) <= max(2.5 * sigma, min_band)
        if updated.sum() < 3 or np.array_equal(updated, inliers):
            break
        inliers = updated
    return normal, centroid, inliers


def _limited_approach(normal: np.ndarray, max_tilt: float) -> np.ndarray:
    """Minus ``normal``, rotated toward straight down until it is within ``max_tilt`` rad of it."""
    down = np.array([0.0, 0.0, -1.0])
    approach = -normal / np.linalg.norm(normal)
    tilt = float(np.arccos(np.clip(approach @ down, -1.0, 1.0)))
    if tilt <= max_tilt:
        return approach
    horizontal = approach - (approach @ down) * down
    horizontal /= np.linalg.norm(horizontal)
    return np.cos(max_tilt) * down + np.sin(max_tilt) * horizontal

