"""The suction seal model: rim rays decide whether a cup seals, a force-limited constraint holds.

When the vacuum is on, rays are cast from points on the cup's rim ring along the cup axis.  The
seal forms only if every rim point finds a surface within ``contact_gap`` of the cup face, all on
the same movable body, within ``plane_tolerance`` of a plane fitted through them, with that plane's
normal within the cup's angle limit of the cup axis.  A seal becomes a fixed constraint between the
cup and the body whose maximum force is the vacuum force (pressure difference x cup area); a load
that pulls the body away from the cup face, or a motion that breaks the seal, drops it.  Every
outcome is recorded with its reason, which makes the paper's failure cases (gathered, covering,
tilted objects) observable in simulation.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robots.interface import HandGeometry, SuctionAttempt, SuctionOutcome
from robots.pybullet.bullet import pb
from robots.pybullet.world import SimWorld, pose_matrix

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
        plane_tolerance: largest distance of a rim hit from the fitted plane, m.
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
        pull_off: float = 0.004,
    ) -> None:
        self._world = world
        self._robot = robot
        self._cup_link = cup_link
        self._geometry = geometry
        self._body_mass = body_mass
        self._gap = contact_gap
        self._plane_tol = plane_tolerance
        self._pull_off = pull_off
        angles = np.linspace(0.0, 2 * np.pi, rim_points, endpoint=False)
        r = 0.95 * geometry.cup_radius
        self._rim = np.stack([r * np.cos(angles), r * np.sin(angles), np.zeros_like(angles)], axis=1)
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
        refused as tilted) rather than mistaken for a gap.
        """
        cup = self.cup_pose() if cup is None else cup
        axis = cup[:3, 2]
        rim = self._rim @ cup[:3, :3].T + cup[:3, 3]
        reach = self._gap + self._geometry.cup_radius * np.tan(np.radians(60.0))
        starts = rim - 0.005 * axis
        hits = pb.rayTestBatch(starts.tolist(), (rim + reach * axis).tolist(), collisionFilterMask=_RAY_MASK,
                               physicsClientId=self._world.client)
        bodies = np.array([h[0] for h in hits])
        points = np.array([h[3] for h in hits])
        n = len(hits)
        hit = bodies >= 0
        if not hit.any():
            return SuctionOutcome.NO_CONTACT, "no surface under the cup", None, points
        distinct = sorted(set(bodies[hit].tolist()))
        if len(distinct) > 1:
            return SuctionOutcome.TWO_OBJECTS, f"rim over {len(distinct)} bodies {distinct}", None, points
        if not hit.all():
            return SuctionOutcome.LEAK, f"{n - int(hit.sum())} of {n} rim points over a gap or an edge", None, points
        body = distinct[0]
        if body in self._world.static_bodies():
            return SuctionOutcome.NO_CONTACT, "rim rests on the table or a bin: nothing to lift", None, points
        centroid = points.mean(axis=0)
        _, _, vt = np.linalg.svd(points - centroid)
        normal = vt[2] if vt[2] @ axis < 0 else -vt[2]  # the surface normal, facing the cup
        residual = float(np.max(np.abs((points - centroid) @ normal)))
        if residual > self._plane_tol:
            return (SuctionOutcome.LEAK,
                    f"rim {residual * 1e3:.1f} mm off a plane (curved or stepped surface)", None, points)
        tilt = float(np.degrees(np.arccos(np.clip(-normal @ axis, -1.0, 1.0))))
        limit = float(np.degrees(self._geometry.max_seal_angle))
        if tilt > limit:
            return SuctionOutcome.TILTED, f"surface {tilt:.0f} deg off the cup axis (limit {limit:.0f})", None, points
        nearest = float(np.min((points - cup[:3, 3]) @ axis))
        if nearest > self._gap:
            return SuctionOutcome.NO_CONTACT, f"surface {nearest * 1e3:.0f} mm from the cup face", None, points
        return SuctionOutcome.SEALED, f"sealed, surface {tilt:.0f} deg off the cup axis", body, points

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
