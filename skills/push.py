"""The push primitive: closed fingers swept over the table in one of 8 directions.

Directions follow :mod:`skills.policy.actions`: direction i moves along the world angle i·45°
measured from +x toward +y in the table plane.  The fingers descend just behind the start point,
sweep ``distance`` metres at ``push height`` above the table, and rise.  Start and end are clipped
to the workspace; a push that would leave it or pass near a bin is refused with a reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.description import FINGER_TIP_FRAME
from robots.interface import MotionStatus, RGBDFrame, Robot
from robots.layout import CellLayout
from skills.motion import ArmMotions, pose, yaw_down
from skills.steps import HandMotionStep, Step

#: Height of the finger tips above the table while pushing, m.
PUSH_HEIGHT = 0.012
#: Height of the finger tips above the table when moving to and from a push, m.
TRAVEL_HEIGHT = 0.14
#: The fingers land this far behind the start point (half a closed finger pair plus margin), m.
LANDING_OFFSET = 0.02
#: What stands within this distance of the landing point lifts the sweep over it, m.
LANDING_RADIUS = 0.02
#: Clearance of the sweep over the tallest thing under the landing point, m.
LANDING_CLEARANCE = 0.005
#: Highest sweep (landing on a tall object), m.
MAX_SWEEP_HEIGHT = 0.10
#: Margin kept from the workspace edge for the fingers' centre at the start of a push, m.
EDGE_MARGIN = 0.015
#: Margin kept at the end of a push, m: room for the object pushed ahead of the fingers (up to
#: about 6 cm deep), so that pushes rearrange the clutter without shoving objects out of the workspace.
END_MARGIN = 0.07
#: Shortest push worth making after clipping, m.
MIN_PUSH = 0.01
#: Clearance kept between the push segment and any bin wall, m.
BIN_CLEARANCE = 0.04
#: Speeds at the push's via points, as fractions of the Cartesian speed limit: the finger tips pass
#: the point above the landing straight down into the descent, and the top of the rise straight up
#: into whatever motion comes next (the observation pose), without stopping at either.
DESCENT_ENTRY_SPEED = 0.5
RISE_EXIT_SPEED = 0.5


class PushRefused(ValueError):
    """The push cannot be made (it would leave the workspace or pass near a bin)."""


@dataclass(frozen=True)
class PushPlan:
    """A push ready to execute.

    Attributes:
        start, end: (x, y) of the finger tips' path on the table, m.
        angle: push direction in the table plane, rad from +x toward +y.
        height: finger-tip height above the table during the sweep, m.
        clipped: True when the requested start or end was moved into the workspace.
    """

    start: np.ndarray
    end: np.ndarray
    angle: float
    height: float
    clipped: bool

    @property
    def distance(self) -> float:
        return float(np.linalg.norm(self.end - self.start))


def plan_push(layout: CellLayout, start_xy: np.ndarray, angle: float, distance: float,
              height: float = PUSH_HEIGHT) -> PushPlan:
    """Clip a push to the workspace and check it against the bins.

    Args:
        layout: the cell (workspace bounds, bins).
        start_xy: requested start (x, y), m.
        angle: direction, rad from +x toward +y.
        distance: requested sweep length, m.
        height: finger-tip height above the table, m.

    Raises:
        PushRefused: nothing of the push is left inside the workspace, or it passes near a bin.
    """
    direction = np.array([np.cos(angle), np.sin(angle)])
    lo, hi = layout.workspace_bounds(EDGE_MARGIN)
    end_lo, end_hi = layout.workspace_bounds(END_MARGIN)
    start = np.asarray(start_xy, float)[:2]
    end = start + distance * direction
    start_c = np.clip(start, lo, hi)
    end_c = np.clip(start_c + distance * direction, end_lo, end_hi)
    clipped = bool(np.any(start_c != start) or np.any(end_c != end))
    # keep the push direction: the clipped end is the farthest point along it inside the end margin
    length = float((end_c - start_c) @ direction)
    if length < MIN_PUSH:
        raise PushRefused(
            f"push from ({start[0]:.3f}, {start[1]:.3f}) m toward {np.degrees(angle):.0f} deg would leave the workspace"
        )
    end_c = start_c + length * direction
    for b in layout.bins:
        if _segment_near_box(start_c, end_c, np.asarray(b.center), np.asarray(b.size) / 2 + BIN_CLEARANCE):
            raise PushRefused(f"push toward {np.degrees(angle):.0f} deg would pass within "
                              f"{BIN_CLEARANCE * 100:.0f} cm of bin {b.name!r}")
    return PushPlan(start_c, end_c, float(angle), float(height), clipped)


def landing_point(plan: PushPlan) -> np.ndarray:
    """(x, y) where the fingers touch down: LANDING_OFFSET behind the start, m."""
    return plan.start - LANDING_OFFSET * np.array([np.cos(plan.angle), np.sin(plan.angle)])


def push_height_over(frame: RGBDFrame, xy: np.ndarray, radius: float = LANDING_RADIUS) -> float:
    """Sweep height (m) that clears whatever stands where the fingers land: normally PUSH_HEIGHT.

    If an object stands under the landing point (tallest point within ``radius`` m), the fingers
    land on top of it plus LANDING_CLEARANCE instead of crashing into it (:func:`sweep_height`).
    """
    points = frame.point_cloud()
    centre = np.asarray(xy, float)[:2]
    # the square around the circle first (a margin of 1e-9 so that rounding never leaves out a point
    # the circle holds), then the circle on those few points: the same points as the circle on all
    reach = radius * (1 + 1e-9)
    with np.errstate(invalid="ignore"):
        square = (np.abs(points[..., 0] - centre[0]) < reach) & (np.abs(points[..., 1] - centre[1]) < reach)
    candidates = points[square]
    near = np.linalg.norm(candidates[:, :2] - centre, axis=-1) < radius
    heights = candidates[near, 2]
    heights = heights[np.isfinite(heights)]
    return float(sweep_height(heights.max() if heights.size else 0.0))


def sweep_height(tallest_at_landing: float | np.ndarray) -> float | np.ndarray:
    """Height of the sweep (m) when the tallest thing within LANDING_RADIUS of the landing point
    stands ``tallest_at_landing`` m above the table: that height plus LANDING_CLEARANCE, within
    PUSH_HEIGHT .. MAX_SWEEP_HEIGHT.  A push that lands on a packed mass sweeps over it."""
    return np.clip(np.asarray(tallest_at_landing) + LANDING_CLEARANCE, PUSH_HEIGHT, MAX_SWEEP_HEIGHT)


def _segment_near_box(a: np.ndarray, b: np.ndarray, centre: np.ndarray, half: np.ndarray) -> bool:
    """True if the segment a-b (2D) passes through the axis-aligned box centre ± half."""
    for s in np.linspace(0.0, 1.0, 21):
        p = a + s * (b - a)
        if np.all(np.abs(p - centre) <= half):
            return True
    return False


class PushSkill:
    """Builds the steps of one push."""

    def __init__(self, robot: Robot, motions: ArmMotions) -> None:
        self.robot = robot
        self.motions = motions

    def steps(self, plan: PushPlan) -> list[Step]:
        """Close the fingers, go above the landing point, descend, sweep, rise.

        The arm stops only where the push needs it: at push height before the sweep (the sweep
        starts from rest, so the fingers land where planned) and at the end of the sweep.  It passes
        the point above the landing going straight down at DESCENT_ENTRY_SPEED into the descent
        (should the descent not take over, it stops no lower than push height), and leaves the top
        of the rise going straight up at RISE_EXIT_SPEED into the next arm motion (should none take
        over, it stops a little higher, away from the table)."""
        hand = self.robot.hand
        landing = landing_point(plan)
        rotation = yaw_down(_wrapped_yaw(plan.angle))
        speed = self.motions.limits.cartesian_speed

        def close_and_retract():
            hand.move_rod(0.0)
            return hand.move_fingers(0.0)

        above = pose(np.array([*landing, TRAVEL_HEIGHT]), rotation)
        down = pose(np.array([*landing, plan.height]), rotation)
        sweep_end = pose(np.array([*plan.end, plan.height]), rotation)
        return [
            HandMotionStep("close the fingers to push", close_and_retract, {MotionStatus.SUCCEEDED},
                           "the fingers could not close (something between them)"),
            self.motions.to_pose("move above the push", above, FINGER_TIP_FRAME,
                                 through_velocity=np.array([0.0, 0.0, -DESCENT_ENTRY_SPEED * speed]),
                                 stop_within=TRAVEL_HEIGHT - plan.height),
            self.motions.line_to("descend to push height", down, FINGER_TIP_FRAME),
            self.motions.line_to("push", sweep_end, FINGER_TIP_FRAME),
            self.motions.line_by("rise after the push", np.array([0.0, 0.0, TRAVEL_HEIGHT - plan.height]),
                                 FINGER_TIP_FRAME, end_speed=RISE_EXIT_SPEED * speed),
        ]


def _wrapped_yaw(angle: float) -> float:
    """Hand yaw for a push along ``angle``: the closed fingers are symmetric, so any of the two
    opposite yaws works; take the one in [-pi/2, pi/2] (less wrist travel from the pick pose)."""
    return float((angle + np.pi / 2) % np.pi - np.pi / 2)
