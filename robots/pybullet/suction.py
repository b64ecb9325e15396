"""The suction seal model: rim rays decide whether a cup seals, a force-limited constraint holds.

When the vacuum is on, rays are cast along the cup axis from the cup's centre and from points on its
rim ring.  The seal forms only if

- the centre finds a movable body (not the table or a bin: "nothing to lift");
- every rim point finds that same body (another movable body: "rim over two objects"), within
  ``step_band`` of the surface under the cup's middle (the plane through the centre's hit and those
  of a small inner ring, 5 mm out) along the axis: rim points off it on one side mean the rim hangs
  over the surface's edge ("rim over an edge"), on two sides or more that the face is narrower than
  the cup ("surface too small");
- the rim hits lie on one surface the cup's lip follows: within ``plane_tolerance`` of a plane
  fitted through them, or, on a smoothly curved surface (a cylinder, a dome: the hits lie within
  ``smooth_tolerance`` of a quadric), within ``bellows`` of it, the bellows' give ("curvature beyond
  the bellows" beyond it); hits that are neither (a step or a ridge under the rim) are an edge;
- the surface's normal is within the cup's angle limit of the cup axis ("tilted");
- the surface is within ``contact_gap`` of the cup face.

A seal becomes a fixed constraint between the cup and the body whose maximum force is the vacuum
force (pressure difference x cup area); a load that pulls the body away from the cup face, or a
motion that breaks the seal, drops it.  Every outcome is recorded with its reason, which makes the
paper's failure cases (gathered, covering, tilted objects) and those of everyday products (a mug's
rim, a bottle's cap narrower than the cup, a tube thinner than it) observable in simulation.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robots.interface import HandGeometry, SuctionAttempt, SuctionOutcome
from robots.pybullet.bullet import pb
from robots.pybullet.world import SimWorld, pose_matrix

#: Rays of the inner ring that, with the centre's, find the surface under the cup's middle; its radius, m.
_INNER_POINTS, _INNER_RADIUS = 4, 0.005
#: Collision group of the robot's own links; rim rays ignore it.
ROBOT_COLLISION_GROUP = 4
_RAY_MASK = 0x3  # Bullet's default dynamic (1) and static (2) groups


class SuctionCup:
    """The seal state machine of one suction cup.

    Args:
        world: the simulation.
        robot: body id of the arm + hand.
        cup_link: link index of the cup face frame (z along the cup axis, outward).
        geometry: the hand's dimensions and vacuum force.
        rim_points: number of rays on the rim ring.
        contact_gap: farthest a rim point may be from a surface and still seal, m.
        plane_tolerance: largest distance of a rim hit from the fitted plane the lip seals over, m.
        bellows: on a smoothly curved surface, the largest distance of a rim hit from that plane the
            bellows follow, m (3.5 mm: a cylinder of 21 mm radius under the 32 mm cup).
        smooth_tolerance: largest distance of a rim hit from a quadric through them all for the
            surface to count as smoothly curved (a 40-segment cylinder of 21 mm radius: 0.2 mm; a
            5 mm step: 1.8 mm), m.
        step_band: rim hits farther than this from the centre's along the cup axis are off the
            surface under the cup (over its edge, on a lower part of the object), m.
        pull_off: separation between cup face and the held surface that breaks the seal, m.
        body_mass: returns a body's mass in kg (to explain a drop as "too heavy").
    """

    def __init__(
        self,
        world: SimWorld,
        robot: int,
        cup_link: int,
        geometry: HandGeometry,
        body_mass: Callable[[int], float],
        rim_points: int = 12,
        contact_gap: float = 0.004,
        plane_tolerance: float = 0.002,
        bellows: float = 0.0035,
        smooth_tolerance: float = 0.0006,
        step_band: float = 0.008,
        pull_off: float = 0.004,
    ) -> None:
        self._world = world
        self._robot = robot
        self._cup_link = cup_link
        self._geometry = geometry
        self._body_mass = body_mass
        self._gap = contact_gap
        self._plane_tol = plane_tolerance
        self._bellows = bellows
        self._smooth_tol = smooth_tolerance
        self._step_band = step_band
        self._pull_off = pull_off
        angles = np.linspace(0.0, 2 * np.pi, rim_points, endpoint=False)
        r = 0.95 * geometry.cup_radius
        self._rim = np.stack([r * np.cos(angles), r * np.sin(angles), np.zeros_like(angles)], axis=1)
        inner = np.linspace(0.0, 2 * np.pi, _INNER_POINTS, endpoint=False) + np.pi / _INNER_POINTS
        self._middle = np.concatenate([np.zeros((1, 3)), np.stack(
            [_INNER_RADIUS * np.cos(inner), _INNER_RADIUS * np.sin(inner), np.zeros(_INNER_POINTS)], axis=1)])
        self._vacuum = False
        self._constraint: int | None = None
        self._held_body: int | None = None
        self._anchor_in_body: np.ndarray | None = None
        self._anchor_in_cup: np.ndarray | None = None
        self._last: SuctionAttempt | None = None
        self.attempts: list[SuctionAttempt] = []
        world.on_post_step(self._monitor)

    # -- the Hand interface's suction part --------------------------------------------------------
    def set_vacuum(self, on: bool) -> None:
        if on and not self._vacuum:
            self._vacuum = True
            self._try_seal(record_failure=True)
        elif not on and self._vacuum:
            self._vacuum = False
            if self._constraint is not None:
                self._drop(SuctionOutcome.RELEASED, "vacuum off")

    def vacuum_on(self) -> bool:
        return self._vacuum

    def sealed(self) -> bool:
        return self._constraint is not None

    def held_body(self) -> int | None:
        """The body held by the seal (evaluation and tests only)."""
        return self._held_body

    def last(self) -> SuctionAttempt | None:
        return self._last

    def release_body(self, body: int) -> None:
        """Forget a seal on ``body`` because the body is being removed from the world."""
        if self._held_body == body:
            self._drop(SuctionOutcome.RELEASED, "object removed")

    # -- the model --------------------------------------------------------------------------------
    def cup_pose(self) -> np.ndarray:
        """4x4 world pose of the cup face (z along the cup axis, away from the wrist)."""
        state = pb.getLinkState(self._robot, self._cup_link, computeForwardKinematics=True,
                                physicsClientId=self._world.client)
        return pose_matrix(state[4], state[5])

    def probe(self, cup: np.ndarray | None = None) -> tuple[SuctionOutcome, str, int | None, np.ndarray]:
        """Judge the surface under the cup: (outcome, reason, body, rim hit points (n, 3)).

        ``cup`` is a 4x4 world pose of the cup face to judge instead of the real cup's (labelling:
        "would a seal hold with the cup pressed here?"); nothing moves.  Rays reach
        ``cup_radius * tan(60 deg)`` beyond the contact gap so that a tilted surface is seen (and
        refused as tilted) rather than mistaken for a gap.  The checks, in order, are the module
        docstring's.
        """
        cup = self.cup_pose() if cup is None else cup
        axis = cup[:3, 2]
        middle = len(self._middle)
        ring = np.concatenate([self._middle, self._rim]) @ cup[:3, :3].T + cup[:3, 3]  # centre, inner ring, rim
        reach = self._gap + self._geometry.cup_radius * np.tan(np.radians(60.0))
        hits = pb.rayTestBatch((ring - 0.005 * axis).tolist(), (ring + reach * axis).tolist(),
                               collisionFilterMask=_RAY_MASK, physicsClientId=self._world.client)
        all_bodies = np.array([h[0] for h in hits])
        all_points = np.array([h[3] for h in hits])
        centre_body, bodies, points = int(all_bodies[0]), all_bodies[middle:], all_points[middle:]
        n = len(bodies)
        static = self._world.static_bodies()
        movable = [int(b) for b in all_bodies if b >= 0 and b not in static]
        if not movable:
            if (all_bodies < 0).all():
                return SuctionOutcome.NO_CONTACT, "no surface under the cup", None, points
            return SuctionOutcome.NO_CONTACT, "rim rests on the table or a bin: nothing to lift", None, points
        body = centre_body if centre_body in movable else max(set(movable), key=movable.count)
        others = sorted(set(movable) - {body})
        if others:
            return (SuctionOutcome.TWO_OBJECTS, f"rim over {1 + len(others)} bodies {sorted([body, *others])}",
                    None, points)
        if centre_body != body:
            under = "the table" if centre_body in static else "a gap"
            on_body = int((bodies == body).sum())
            return (SuctionOutcome.EDGE, f"the cup's middle is over {under}, {on_body} of {n} rim points on the "
                    "object", None, points)
        on = (bodies == body) & (np.abs(_off_plane(all_points[:middle][all_bodies[:middle] == body], axis, points))
                                 <= self._step_band)
        if not on.all():
            off = ~on
            sides = int(np.count_nonzero(off & ~np.roll(off, 1))) or 1  # runs of rim points off the surface
            if sides == 1 and on.any():
                return (SuctionOutcome.EDGE, f"{n - int(on.sum())} of {n} rim points over the edge of the surface",
                        None, points)
            return (SuctionOutcome.TOO_SMALL, f"the surface under the cup is narrower than it: {n - int(on.sum())} "
                    f"of {n} rim points off it, on {sides} side{'s' if sides > 1 else ''}", None, points)
        centroid = points.mean(axis=0)
        _, _, vt = np.linalg.svd(points - centroid)
        normal = vt[2] if vt[2] @ axis < 0 else -vt[2]  # the surface normal, facing the cup
        residual = float(np.max(np.abs((points - centroid) @ normal)))
        if residual > self._plane_tol:
            curved = _quadric_residual(points - centroid, vt) <= self._smooth_tol
            if not curved:
                return (SuctionOutcome.EDGE, f"rim over a step or a ridge: {residual * 1e3:.1f} mm off a plane, not "
                        "a smooth curve", None, points)
            if residual > self._bellows:
                return (SuctionOutcome.CURVED, f"rim {residual * 1e3:.1f} mm off a plane on a curved surface (the "
                        f"bellows follow {self._bellows * 1e3:.1f} mm)", None, points)
        tilt = float(np.degrees(np.arccos(np.clip(-normal @ axis, -1.0, 1.0))))
        limit = float(np.degrees(self._geometry.max_seal_angle))
        if tilt > limit:
            return SuctionOutcome.TILTED, f"surface {tilt:.0f} deg off the cup axis (limit {limit:.0f})", None, points
        nearest = float(np.min((points - cup[:3, 3]) @ axis))
        if nearest > self._gap:
            return SuctionOutcome.NO_CONTACT, f"surface {nearest * 1e3:.0f} mm from the cup face", None, points
        bent = f", the bellows following {residual * 1e3:.1f} mm of curvature" if residual > self._plane_tol else ""
        return SuctionOutcome.SEALED, f"sealed, surface {tilt:.0f} deg off the cup axis{bent}", body, points

    def _record(self, outcome: SuctionOutcome, detail: str, body: int | None) -> None:
        self._last = SuctionAttempt(self._world.now(), outcome, detail, body)
        self.attempts.append(self._last)

    def _try_seal(self, record_failure: bool) -> None:
        """Seal if the surface allows; a refusal is recorded only when the vacuum was just switched on."""
        outcome, detail, body, points = self.probe()
        if outcome is not SuctionOutcome.SEALED:
            if record_failure:
                self._record(outcome, detail, None)
            return
        pb.changeDynamics(body, -1, activationState=pb.ACTIVATION_STATE_WAKE_UP,
                          physicsClientId=self._world.client)
        cup = self.cup_pose()
        body_T = self._world.body_pose(body)
        # hold the body where it is now relative to the cup face
        cup_T_body = np.linalg.inv(cup) @ body_T
        quat = _quaternion(cup_T_body[:3, :3])
        self._constraint = pb.createConstraint(
            self._robot, self._cup_link, body, -1, pb.JOINT_FIXED, [0, 0, 0],
            parentFramePosition=cup_T_body[:3, 3].tolist(), childFramePosition=[0, 0, 0],
            parentFrameOrientation=quat, physicsClientId=self._world.client,
        )
        pb.changeConstraint(self._constraint, maxForce=self._geometry.vacuum_force,
                            physicsClientId=self._world.client)
        self._held_body = body
        anchor_world = points.mean(axis=0)
        self._anchor_in_body = (np.linalg.inv(body_T) @ np.append(anchor_world, 1.0))[:3]
        self._anchor_in_cup = (np.linalg.inv(cup) @ np.append(anchor_world, 1.0))[:3]
        self._record(SuctionOutcome.SEALED, detail, body)

    def _drop(self, outcome: SuctionOutcome, detail: str) -> None:
        if self._constraint is not None:
            pb.removeConstraint(self._constraint, physicsClientId=self._world.client)
        body = self._held_body
        self._constraint = None
        self._held_body = None
        self._record(outcome, detail, body)

    def _monitor(self) -> None:
        """After each physics step: seal when touching with vacuum on; break on pull-off."""
        if not self._vacuum:
            return
        if self._constraint is None:
            self._try_seal(record_failure=False)
            return
        body_T = self._world.body_pose(self._held_body)
        anchor = (body_T @ np.append(self._anchor_in_body, 1.0))[:3]
        expected = (self.cup_pose() @ np.append(self._anchor_in_cup, 1.0))[:3]
        separation = float(np.linalg.norm(anchor - expected))
        if separation > self._pull_off:
            weight = 9.81 * self._body_mass(self._held_body)
            force = self._geometry.vacuum_force
            if weight > force:
                self._drop(SuctionOutcome.TOO_HEAVY, f"weight {weight:.0f} N over the {force:.0f} N vacuum force")
            else:
                self._drop(SuctionOutcome.LEAK, f"seal pulled off by a load over {force:.0f} N")


def _off_plane(middle: np.ndarray, axis: np.ndarray, points: np.ndarray) -> np.ndarray:
    """How far, m, each of ``points`` (n, 3) lies from the plane of the surface under the cup's middle
    (through ``middle``, the hits of the centre and the inner ring, (k, 3); across the cup ``axis``
    where fewer than three), measured along the axis (+: beyond it)."""
    centroid = middle.mean(axis=0)
    normal = axis
    if len(middle) >= 3:
        normal = np.linalg.svd(middle - centroid)[2][2]
    along = float(normal @ axis)
    if abs(along) < 0.2:  # the middle's hits (nearly) in a line along the axis: no plane to trust
        normal, along = axis, 1.0
    return ((points - centroid) @ normal) / along


def _quadric_residual(points: np.ndarray, axes: np.ndarray) -> float:
    """Largest distance, m, of ``points`` (n, 3, centred) from the least-squares quadric w = q(u, v)
    in the frame of ``axes`` (3 x 3, rows: two in-plane directions, then the normal)."""
    u, v, w = (points @ axes.T).T
    design = np.stack([np.ones_like(u), u, v, u * u, u * v, v * v], axis=1)
    coefficients = np.linalg.lstsq(design, w, rcond=None)[0]
    return float(np.max(np.abs(design @ coefficients - w)))


def _quaternion(rotation: np.ndarray) -> list[float]:
    """xyzw quaternion of a 3x3 rotation matrix."""
    m = rotation
    w = np.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    x = np.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2
    y = np.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2
    z = np.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2
    x = np.copysign(x, m[2, 1] - m[1, 2])
    y = np.copysign(y, m[0, 2] - m[2, 0])
    z = np.copysign(z, m[1, 0] - m[0, 1])
    return [float(x), float(y), float(z), float(w)]
