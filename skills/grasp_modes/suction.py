"""The suction mode: the paper's composite grasp (the cup seals, the rod pulls the object in between
the fingers, the fingers close, the hand carries it).

The grasp is chosen at Φ's p_M, the affordance map's best pixel (``skills.perception.phi``): the lift
point and surface normal under it (:func:`skills.lift_point.lift_point_from_pixel`), with the
fingers turned to a yaw at which the hand clears what stands round it
(:func:`skills.perception.reach.reach_map`), and the class of the colour there
(:func:`skills.classify.classify_colour`).  Which classes are wanted is the map's
business: a tree that sorts only some classes masks the map before Φ (``cell/examples/one_class.py``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from skills.classify import classify_colour
from skills.grasp import hand_clearance, lift_distance
from skills.grasp_modes import GraspChoice, GraspMode, GraspView, Stage
from skills.lift_point import GraspError, LiftPoint, lift_point_from_pixel
from skills.perception.reach import reach_map
from skills.steps import SequenceStep
from skills.workspace import tallest_in


class SuctionMode(GraspMode):
    """Lift by suction at the affordance map's best point, retract between the fingers, close, carry."""

    name = "suction"
    title = "Suction"
    target_key = "lift_point"
    remembers_failed_spots = True

    def choose(self, view: GraspView) -> GraspChoice | str:
        p_max = None if view.phi is None else view.phi.p_max
        if p_max is None:
            return "the affordance map is zero everywhere: no lift point"
        g = self.geometry
        reach = reach_map(view.frame, view.bounds, g, hand_clearance(g))
        try:
            lift = lift_point_from_pixel(view.frame, p_max, g.cup_radius, g.max_seal_angle, reach=reach,
                                         opening=g.finger_max_width)
        except GraspError as exc:
            return str(exc)
        lift = replace(lift, clear_height=tallest_in(view.frame, view.bounds))
        return GraspChoice(lift, classify_colour(view.frame.rgb, lift.pixel).cls)

    @classmethod
    def pick_stages(cls) -> tuple[Stage[LiftPoint], ...]:
        """Open the fingers, go above the lift point and descend to it without stopping
        (:meth:`~skills.grasp.GraspSkill.approach`); extend the rod until the cup touches; vacuum
        on; wait for the seal (fails with the seal model's reason); lift with the rod retracting
        and the fingers starting to close, until the object clears the tallest thing in the
        workspace, and check the object is held."""
        return (
            Stage("MoveToLiftPoint", lambda mode, lift: mode.grasp.approach(lift)),
            Stage("ExtendSuction", lambda mode, lift: mode.grasp.extend_rod()),
            Stage("VacuumOn", lambda mode, lift: mode.grasp.vacuum_on()),
            Stage("CheckSeal", lambda mode, lift: mode.grasp.check_seal()),
            Stage("Lift", lambda mode, lift: SequenceStep("lift", [
                mode.grasp.lift_and_grip(lift_distance(lift.clear_height)), mode.grasp.check_held()])),
        )

    def hangs(self, target: LiftPoint) -> float:
        """The lift point's height above the table (world z = 0 is the table top): the object's height."""
        return max(0.0, float(target.position[2]))

    def stack_added(self, target: LiftPoint) -> float:
        return self.hangs(target)

    def size(self, target: LiftPoint) -> tuple[float, float] | None:
        """The face under the cup's width along the closing axis and its longest extent
        (``LiftPoint.face_width``, ``face_length``)."""
        return None if target.face_length is None else (target.face_width, target.face_length)

    def position(self, target: LiftPoint) -> np.ndarray:
        return target.position

    def attempt_fields(self, target: LiftPoint) -> dict:
        """Where the cup lifts, and the face's width (and the fingers' yaw where they turn to the face
        or to clear the lift point's surroundings)."""
        fields = {"position": target.position.round(4).tolist(), "pixel": list(target.pixel)}
        if target.face_width is not None:
            fields["face_width"] = round(target.face_width, 4)
        if target.needs_yaw(self.geometry.finger_max_width):  # the fingers turn to the face
            fields["closing_yaw_deg"] = round(float(np.degrees(target.closing_yaw)), 1)
        return fields
