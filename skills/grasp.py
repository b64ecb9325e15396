"""The composite grasp, in the paper's order: suction lift, retract between the fingers, close, carry.

``lift_point_from_pixel`` turns the affordance map's best pixel into a 3D lift point with a surface
normal estimated from the depth around it; ``GraspSkill`` builds the steps that pick the object
there and put it in a bin.  Each step reports success or the reason it failed.

**Cycle time.**  The arm does not stop between segments where nothing needs it still: it passes the
pre-grasp pose at speed into the descent, the top of the lift at speed into the carry, and the point
above the bin at speed into the lowering (via points, ``skills.trajectory``, *Blending*); it stops
where the task needs it still -- at the lift point for the rod's extension, the contact and the
seal, and in the bin for the release.  The hand moves during the arm's motions where that is safe
(see :meth:`GraspSkill.approach` and :meth:`GraspSkill.lift_and_grip`): the order of what touches
the object is the paper's, only the waiting between motions is gone.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from robots.camera_geometry import deproject_to_world
from robots.description import CUP_TIP_FRAME
from robots.interface import MotionHandle, MotionStatus, RGBDFrame, Robot
from robots.layout import Bin
from skills.motion import ArmMotions, pose, yaw_down
from skills.perception.depth_filter import DEFAULT_FILTER, DepthFilterConfig, prepared
from skills.perception.finger_map import colour_edges
from skills.steps import ConditionStep, HandMotionStep, ParallelStep, SequenceStep, Step

#: Clearance of the pre-grasp pose above the reach of the extended rod, m.
APPROACH_CLEARANCE = 0.05
#: How far the fully extended rod would go past the surface (guarantees contact), m.
OVERTRAVEL = 0.012
#: Height of the cup face above the table while carrying, m.
CARRY_HEIGHT = 0.25
#: Lift distance along the approach axis after the fingers close, m.
LIFT_DISTANCE = 0.12
#: Finger force when closing on the object, N.
GRIP_FORCE = 30.0
SEAL_TIMEOUT = 0.3  # s
#: Height of the held object's bottom above the bin's wall tops when it is let go, m.
RELEASE_CLEARANCE = 0.03
#: Spacing of the places in a bin, m (a bin of 18 cm has 2 x 2 places, one of 25 cm 3 x 3).
SLOT_PITCH = 0.08
#: Speeds at the via points, as fractions of the Cartesian speed limit: the cup passes the
#: pre-grasp pose along the approach axis, the top of the lift straight up, and the point above the
#: bin straight down at these (1 m/s under ``MotionLimits.fast()``).
DESCENT_ENTRY_SPEED = 0.5
LIFT_EXIT_SPEED = 0.5
LOWER_ENTRY_SPEED = 0.5
#: How far above the finger tips the object's top (the cup face) must have come when the rod stops
#: for the fingers to close on it, m; a rod stopped lower (an object wider than the opening, caught
#: on the finger tips) fails the lift before the arm carries the object anywhere.
GRIP_MIN_OVERLAP = 0.005


#: Yaws tried for the held object's long axis over a bin place (rad, half a turn).
RELEASE_YAWS = np.radians(np.arange(0.0, 180.0, 15.0))
#: Room to the walls on both sides of a place along every line through it (m) beyond which any yaw
#: will do there: half the longest object side (10 cm) plus 1 cm.
RELEASE_ROOM = 0.06


def release_yaw(target: Bin, place_xy: np.ndarray) -> float | None:
    """World yaw (rad, in [-pi/2, pi/2)) of the hand's closing axis over ``place_xy`` in ``target``:
    the held object's long axis -- across the closing axis, since the fingers close on its narrow
    side -- along the line through the place with the most room to the walls on both sides.  At
    a corner place that is the diagonal, at a place by one wall the line along it: a 10 cm object
    let go 4 cm from a wall with its length toward it lands on the wall's top and can tip out.
    None (any yaw) where every line has RELEASE_ROOM."""
    offset = np.asarray(place_xy, float)[:2] - np.asarray(target.center, float)
    half = np.asarray(target.size, float) / 2
    axes = np.stack([np.cos(RELEASE_YAWS), np.sin(RELEASE_YAWS)], axis=1)  # (K, 2)

    def to_the_walls(start: np.ndarray) -> np.ndarray:
        """Distance (m) from ``start`` (bin frame) to the walls along each of ``axes``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(np.abs(axes) > 1e-9, (half - np.sign(axes) * start) / np.abs(axes), np.inf).min(axis=1)

    room = np.minimum(to_the_walls(offset), to_the_walls(-offset))  # the line's two sides
    if room.min() >= RELEASE_ROOM:
        return None
    return float(RELEASE_YAWS[int(np.argmax(room))] - np.pi / 2)  # long axis in [0, pi): closing axis


def bin_slots(target: Bin) -> list[np.ndarray]:
    """(x, y), m, of the places in ``target``: the centres of a grid of cells about SLOT_PITCH
    wide, so objects land side by side rather than on a pile they could bounce off and over a wall."""
    counts = [max(1, int(side // SLOT_PITCH)) for side in target.size]
    axes = [c + side * ((np.arange(n) + 0.5) / n - 0.5)
            for c, side, n in zip(target.center, target.size, counts, strict=True)]
    return [np.array([x, y]) for x in axes[0] for y in axes[1]]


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
            axis: across the narrowest extent of the face under the cup (:func:`face_closing_yaw`),
            so that the lifted object comes up between the open fingers; None: any yaw will do.
        face_width: the face's extent along that axis, m (None with ``closing_yaw``).
        face_length: its largest extent along any horizontal axis, m (None with ``closing_yaw``).
    """

    pixel: tuple[int, int]
    position: np.ndarray
    normal: np.ndarray
    approach: np.ndarray
    closing_yaw: float | None = None
    face_width: float | None = None
    face_length: float | None = None

    def needs_yaw(self, opening: float) -> bool:
        """Whether the fingers must close at ``closing_yaw``: the face would not come up between
        fingers ``opening`` m apart (less FACE_FIT_MARGIN) at any yaw.  Where it would, the yaw is
        left to the arm (no wrist turn: the pick is quicker)."""
        return self.closing_yaw is not None and self.face_length > opening - FACE_FIT_MARGIN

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
                          depth_filter: DepthFilterConfig = DEFAULT_FILTER) -> LiftPoint:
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

    Raises:
        GraspError: no depth at or around the pixel, or the rim would not rest on one surface.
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
        closing = face_closing_yaw(frame, (row, col), normal, centroid, FACE_BAND + 3 * noise)
        if closing is not None:
            return LiftPoint((row, col), position, normal, _limited_approach(normal, max_tilt), *closing)
    return LiftPoint((row, col), position, normal, _limited_approach(normal, max_tilt))


#: How far around the lift point the face under the cup is looked at to choose the fingers' yaw, m
#: (an object wider than this is wider than the fingers' opening anyway).
FACE_WINDOW = 0.08
#: Distance from the cup's plane within which a reading belongs to the face, m (plus 3 noise sigmas).
FACE_BAND = 0.004
#: Yaws tried for the closing axis, over half a turn.
CLOSING_YAWS = np.radians(np.arange(-90.0, 90.0, 5.0))
#: Room the face needs inside the fingers' opening to come up between them at any yaw, m.
FACE_FIT_MARGIN = 0.02


def face_closing_yaw(frame: RGBDFrame, pixel: tuple[int, int], normal: np.ndarray, centroid: np.ndarray,
                     band: float) -> tuple[float, float, float] | None:
    """(yaw, width, length): the world yaw (rad, in [-pi/2, pi/2)) along which the face under the
    cup is narrowest, that width and its largest extent (m) -- where the fingers should close so
    that the object the cup pulls in comes up between them (a 10 x 5 cm brick lengthwise across
    an 11 cm opening jams on the finger tips).  The face: the readings within ``band`` m of the
    cup's plane (``normal`` through ``centroid``, world) connected to ``pixel`` in the image without
    crossing a colour edge (:func:`~skills.perception.finger_map.colour_edges`), within FACE_WINDOW
    of it.  None when the face has too few readings to say.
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
    widths = spans.max(axis=0) - spans.min(axis=0)
    best = int(np.argmin(widths))
    return float(CLOSING_YAWS[best]), float(widths[best]), float(widths.max())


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


class GraspSkill:
    """The steps of one composite pick: lift by suction, retract, close the fingers, carry, release.

    Args:
        robot: the cell's devices.
        motions: builds the arm motions.
    """

    def __init__(self, robot: Robot, motions: ArmMotions) -> None:
        self.robot = robot
        self.motions = motions
        self.geometry = robot.hand.geometry
        #: The finger closure :meth:`lift_and_grip` started and :meth:`grip` waits for (None: none).
        self._closing: MotionHandle | None = None

    def _move_fingers(self, width: float, force: float = 40.0) -> MotionHandle:
        """Command the fingers (m, N); any command but the lift's closure drops a closure pending."""
        self._closing = None
        return self.robot.hand.move_fingers(width, force)

    # -- the paper's grasp sequence ----------------------------------------------------------------
    def prepare(self) -> Step:
        """Fingers open (the rod is retracted by the steps before a pick)."""
        return HandMotionStep("open fingers", lambda: self._move_fingers(self.geometry.finger_max_width),
                              {MotionStatus.SUCCEEDED}, "the fingers did not open fully")

    def move_above(self, lift: LiftPoint, speed: float = 0.0) -> Step:
        """To the pre-grasp pose, APPROACH_CLEARANCE above the extended rod's reach: at rest there, or
        passing it at ``speed`` m/s along the approach axis into :meth:`descend` (should the descent
        not take over, the arm stops no farther along the approach axis than the descent would take
        it, the rod still retracted)."""
        g = self.geometry
        target = lift.cup_pose(g.rod_travel - OVERTRAVEL + APPROACH_CLEARANCE)
        free_yaw = not lift.needs_yaw(g.finger_max_width)
        if speed <= 0.0:
            return self.motions.to_pose("move above the lift point", target, CUP_TIP_FRAME, free_yaw=free_yaw)
        return self.motions.to_pose("move above the lift point", target, CUP_TIP_FRAME, free_yaw=free_yaw,
                                    through_velocity=speed * lift.approach, stop_within=APPROACH_CLEARANCE)

    def descend(self, lift: LiftPoint) -> Step:
        """Straight along the approach axis to the lift point (the cup face, retracted, at the
        extended rod's reach minus OVERTRAVEL from the surface), from wherever the arm is along it:
        at rest above, or moving down it from :meth:`move_above`."""
        end = lift.position - (self.geometry.rod_travel - OVERTRAVEL) * lift.approach
        return self.motions.line_to_position("descend to the lift point", end, CUP_TIP_FRAME)

    def approach(self, lift: LiftPoint) -> Step:
        """Open the fingers, go above the lift point and descend to it without stopping in between.

        - The arm passes the pre-grasp pose (:meth:`move_above`'s) at DESCENT_ENTRY_SPEED along the
          approach axis and goes on down the line of :meth:`descend`; it stops at the end of the
          descent, still for the rod's extension, the contact and the seal check (:meth:`extend_rod`,
          :meth:`check_seal`, unchanged).
        - The fingers open during the move (they were opened by the last release; opening them on
          the way is never wider than the old order, which opened them before the move).
        - The rod stays in during the descent.  Extending it on the way (to 15 mm short of the
          estimated surface) saved 0.1 s a pick but knocked more neighbours off the table in
          clutter10 (4 objects lost in 24 tests against 2): a cup that meets the surface while the
          arm still moves pushes the object.
        """
        move_above = self.move_above(lift, DESCENT_ENTRY_SPEED * self.motions.limits.cartesian_speed)
        return ParallelStep("move to the lift point", [
            self.prepare(), SequenceStep("move above and descend", [move_above, self.descend(lift)])])

    def extend_rod(self) -> Step:
        hand = self.robot.hand
        return HandMotionStep("extend the suction cup", lambda: hand.move_rod(self.geometry.rod_travel),
                              {MotionStatus.BLOCKED}, "the cup reached full travel without touching a surface")

    def _no_seal_reason(self) -> str:
        attempt = self.robot.hand.last_suction()
        return f"no seal ({attempt.outcome.value}: {attempt.detail})" if attempt else "no seal"

    def vacuum_on(self) -> Step:
        """Switch the vacuum on (done at once; :meth:`check_seal` waits for the seal)."""
        hand = self.robot.hand
        return ConditionStep("vacuum on", self.robot, lambda: True, 0.0, self._no_seal_reason,
                             on_start=lambda: hand.set_vacuum(True))

    def check_seal(self) -> Step:
        """Wait up to SEAL_TIMEOUT for the vacuum sensor; fails with the seal model's reason."""
        return ConditionStep("check the seal", self.robot, self.robot.hand.vacuum_sealed, SEAL_TIMEOUT,
                             self._no_seal_reason)

    def retract_rod(self) -> Step:
        """Pull the rod in; when something stops it short (the object against the palm, or, during
        :meth:`lift_and_grip`, the lift's load on the last millimetres), it then holds where it
        stopped instead of creeping on, as a cancelled motion would."""
        hand = self.robot.hand
        retract = HandMotionStep("retract the rod", lambda: hand.move_rod(0.0),
                                 {MotionStatus.SUCCEEDED, MotionStatus.BLOCKED})
        hold = HandMotionStep("hold the rod where it stopped", lambda: hand.move_rod(hand.rod_extension()),
                              {MotionStatus.SUCCEEDED, MotionStatus.BLOCKED})
        return SequenceStep("retract the rod", [retract, hold])

    def close_fingers(self) -> Step:
        return HandMotionStep("close the fingers", lambda: self._move_fingers(0.0, GRIP_FORCE),
                              {MotionStatus.BLOCKED}, "the fingers closed on nothing")

    def lift(self, end_speed: float = 0.0) -> Step:
        """Straight up by LIFT_DISTANCE, to rest or passing the top at ``end_speed`` m/s into the carry."""
        return self.motions.line_by("lift", np.array([0.0, 0.0, LIFT_DISTANCE]), CUP_TIP_FRAME, end_speed=end_speed)

    def lift_and_grip(self) -> Step:
        """Retract the rod and lift at once; start closing the fingers once the rod is in.

        - Lifting while the rod retracts: both raise the sealed object, which the seal alone holds
          during the retraction in the paper's order too; the arm moves straight up, away from the
          clutter, and the seal sees only the lift's vertical acceleration (a few newtons on a held
          object under the 48 N seal, ``MotionLimits``).
        - The fingers start closing only once the rod has stopped (in, or held where it was blocked)
          with the object between them, as in the paper.  The step does not wait for them: they
          close on the object while the arm goes on up and into the carry, and :meth:`grip`, run
          alongside the carry, fails it if they close on nothing.  The object is between the
          fingers and held by the seal all that time, as it is during the retraction.
        - The arm passes the top of the lift at LIFT_EXIT_SPEED straight up (the object is clear of
          its neighbours there) and the carry (:meth:`move_to_bin`) takes over from that motion.
        - A failure stops everything (the arm brakes, the rod holds): the lift, the retraction, or the
          rod stopped before the object's top came GRIP_MIN_OVERLAP above the finger tips (an object
          wider than the opening caught on them: the fingers would close on nothing), which fails
          here, while the arm is still low over the lift point, not during the carry.
        """
        exit_speed = LIFT_EXIT_SPEED * self.motions.limits.cartesian_speed
        hand, g = self.robot.hand, self.geometry
        reach = g.finger_tip_z - g.cup_tip_z_retracted - GRIP_MIN_OVERLAP  # rod extension, m

        def start_closing() -> None:
            self._closing = hand.move_fingers(0.0, GRIP_FORCE)

        def not_between() -> str:
            stopped = hand.rod_extension() * 1e3
            return f"the object did not come between the fingers (the rod stopped at {stopped:.0f} mm)"

        between = ConditionStep("check the object is between the fingers", self.robot,
                                lambda: hand.rod_extension() <= reach, 0.0, not_between)
        close = ConditionStep("start closing the fingers", self.robot, lambda: True, 0.0, lambda: "",
                              on_start=start_closing)
        return ParallelStep("lift and grip", [
            self.lift(exit_speed), SequenceStep("pull in, start closing", [self.retract_rod(), between, close])])

    def grip(self) -> Step:
        """Wait until the fingers have closed on the object: the closure :meth:`lift_and_grip`
        started, or, when none is pending (a finger pick, a resume after a pause), a new closure
        with the grip force, which ends at once on an object already gripped.  Fails "the fingers
        closed on nothing" when they close fully.  Run it alongside the carry."""
        def closing() -> MotionHandle:
            pending, self._closing = self._closing, None
            if pending is not None and pending.status is not MotionStatus.CANCELLED:
                return pending
            return self._move_fingers(0.0, GRIP_FORCE)

        return HandMotionStep("close the fingers", closing, {MotionStatus.BLOCKED}, "the fingers closed on nothing")

    def check_held(self) -> Step:
        hand = self.robot.hand
        return ConditionStep("check the object is held", self.robot, lambda: hand.holding() or hand.vacuum_sealed(),
                             0.0, lambda: "the object slipped out of the hand")

    def move_to_bin(self, target: Bin, place_xy: np.ndarray | None = None, held_height: float = 0.0,
                    stack_height: float = 0.0) -> Step:
        """Carry at CARRY_HEIGHT over ``place_xy`` (m, default the bin's centre), then lower the
        object until its bottom, or the finger tips where they reach lower, is RELEASE_CLEARANCE
        above the walls or above what is already stacked there (``stack_height``, m above the
        table).  ``held_height``: how far the object hangs below the cup, m (its height).  The
        hand arrives turned to :func:`release_yaw` for the place (any yaw where that is None)."""
        x, y = target.center if place_xy is None else place_xy
        turn = release_yaw(target, np.array([x, y]))
        free_yaw = turn is None
        above = pose(np.array([x, y, CARRY_HEIGHT]), yaw_down(0.0 if free_yaw else turn))
        finger_reach = self.geometry.finger_tip_z - self.geometry.cup_tip_z_retracted
        floor = max(target.wall_height, stack_height)
        lower_by = CARRY_HEIGHT - (floor + max(held_height, finger_reach) + RELEASE_CLEARANCE)
        if lower_by <= 0.0:
            return self.motions.to_pose(f"carry to bin {target.name}", above, CUP_TIP_FRAME, free_yaw=free_yaw)
        # passing the point above the bin straight down into the lowering: the object is above the
        # walls there and goes on down the same vertical line it would from rest
        # (should the lowering not take over, the arm stops no lower than the lowering would take it)
        down = np.array([0.0, 0.0, -LOWER_ENTRY_SPEED * self.motions.limits.cartesian_speed])
        carry = self.motions.to_pose(f"carry to bin {target.name}", above, CUP_TIP_FRAME, free_yaw=free_yaw,
                                     through_velocity=down, stop_within=lower_by)
        lower = self.motions.line_to_position("lower into the bin", np.array([x, y, CARRY_HEIGHT - lower_by]),
                                              CUP_TIP_FRAME)
        return SequenceStep(f"place in bin {target.name}", [carry, lower])

    def release(self) -> Step:
        hand = self.robot.hand

        def open_and_vent():
            hand.set_vacuum(False)
            return self._move_fingers(self.geometry.finger_max_width)

        return HandMotionStep("release", open_and_vent, {MotionStatus.SUCCEEDED, MotionStatus.BLOCKED})

    def pick_steps(self, lift: LiftPoint) -> list[Step]:
        """From the observation pose to the object held and lifted: approach (the fingers opening on
        the way), the rod's extension to contact, vacuum, seal check, lift with the rod retracting
        and then the fingers starting to close (:meth:`grip` waits for them), hold check."""
        return [self.approach(lift), self.extend_rod(), self.vacuum_on(), self.check_seal(), self.lift_and_grip(),
                self.check_held()]

    def place_steps(self, target: Bin, place_xy: np.ndarray | None = None, held_height: float = 0.0,
                    stack_height: float = 0.0) -> list[Step]:
        """Carry the held object to ``target``, the fingers closing on it meanwhile (:meth:`grip`), and
        let it go (arguments as :meth:`move_to_bin`)."""
        carry = ParallelStep("carry, gripping", [self.move_to_bin(target, place_xy, held_height, stack_height),
                                                 self.grip()])
        return [carry, self.check_held(), self.release()]

    def abort_steps(self) -> list[Step]:
        """After a failed lift: vacuum off, rod in, fingers open."""
        hand = self.robot.hand

        def vent_and_retract():
            hand.set_vacuum(False)
            return hand.move_rod(0.0)

        return [HandMotionStep("vent and retract", vent_and_retract, {MotionStatus.SUCCEEDED, MotionStatus.BLOCKED}),
                self.prepare()]
