"""The fingers mode: the composite hand's second grasp mode, for what the suction cup cannot seal on.

Thin objects, edges, slopes and curved sides leave no flat face for the cup, but two opposite
faces for the parallel fingers (``skills.perception.finger_map`` finds them).  The pick goes
with the rod retracted and the vacuum off: open the fingers to the object's width plus a margin,
come down over it turned to the grasp's yaw, descend until the finger tips are at the grasp
height, close with the force limit the composite grasp uses, lift and check the fingers stopped
on something.  Carrying to the bin and releasing are the composite grasp's own steps
(:class:`skills.grasp.GraspSkill`, :meth:`skills.grasp_modes.GraspMode.place_stages`), called, not
copied.  What holds the object is the fingers' contact and friction alone.

The grasp is chosen on the finger grasp map of the frame (:mod:`skills.perception.finger_map`): the
best-scoring grasp inside the workspace on an object of a wanted class.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from robots.description import FINGER_TIP_FRAME
from robots.interface import MotionStatus
from skills.classify import classify_colour
from skills.grasp import APPROACH_CLEARANCE, lift_distance
from skills.grasp_modes import GraspChoice, GraspMode, GraspView, Stage
from skills.motion import pose, yaw_down
from skills.perception.finger_map import FingerGrasp, finger_grasp_map
from skills.steps import HandMotionStep, SequenceStep, Step
from skills.workspace import tallest_in

#: How many of the best-scoring finger grasps the choice looks through for one on a wanted object
#: (those where a finger lift failed since the last push not counted).
FINGER_TRIES = 32


class FingerMode(GraspMode):
    """Pinch with the fingers alone (rod in, vacuum off), lift, carry, release; built on the cell's
    composite grasp (:class:`~skills.grasp.GraspSkill`), whose finger closure, lift, hold check,
    carry and release it uses."""

    name = "fingers"
    title = "Finger"
    target_key = "finger_grasp"
    carry_stage_name = "CarryPinchedToBin"

    def choose(self, view: GraspView) -> GraspChoice | str:
        """The best finger grasp of the frame inside the workspace on an object that counts toward
        the goal (its class, from the colour at the grasp, is wanted) and where no finger lift failed
        since the last push (``view.failed``: the next object instead of the same one again)."""
        classes: dict[tuple[int, int], str | None] = {}
        avoided = [0]

        def wanted(grasp: FingerGrasp) -> bool:
            if view.failed_near(grasp.position):
                avoided[0] += 1
                return False
            classes[grasp.pixel] = classify_colour(view.frame.rgb, grasp.pixel).cls
            return view.wanted(classes[grasp.pixel])

        grasps = finger_grasp_map(view.frame, view.bounds, self.geometry)
        near_failed = sum(view.failed_near(xy) for xy in grasps.xy) if view.failed else 0
        best = grasps.best_where(wanted, tries=FINGER_TRIES + near_failed)  # those skipped do not count
        if best is None:
            return "no finger grasp" + (" away from where finger lifts failed since the last push"
                                        if avoided[0] else "")
        best = replace(best, clear_height=tallest_in(view.frame, view.bounds))
        event = ("finger_grasp", {"score": round(best.score, 4), "position": best.position.round(4).tolist(),
                                  "yaw_deg": round(float(np.degrees(best.yaw)), 1), "width": round(best.width, 4)})
        return GraspChoice(best, classes[best.pixel], event)

    @classmethod
    def pick_stages(cls) -> tuple[Stage[FingerGrasp], ...]:
        """One stage: fingers opened to the object, down over it, closed, lifted, held checked."""
        return (Stage("ExecuteFingerGrasp", lambda mode, target: SequenceStep("finger grasp",
                                                                             mode.pinch_steps(target))),)

    def stack_added(self, target: FingerGrasp) -> float:
        return max(0.0, target.top_height)

    def size(self, target: FingerGrasp) -> tuple[float, float] | None:
        """The grasped part's width and its extent along the pads (``FingerGrasp.length``)."""
        return None if target.length is None else (target.width, target.length)

    def position(self, target: FingerGrasp) -> np.ndarray:
        return target.position

    def attempt_fields(self, target: FingerGrasp) -> dict:
        """Where the fingers close, their yaw and the object's width there."""
        return {"position": target.position.round(4).tolist(), "pixel": list(target.pixel),
                "yaw_deg": round(float(np.degrees(target.yaw)), 1), "width": round(target.width, 4)}

    def prepare(self, target: FingerGrasp) -> Step:
        """Vacuum off, rod in, fingers opened to the grasp's opening (ends BLOCKED if something is
        between them)."""
        hand = self.robot.hand

        def vent_retract_open():
            hand.set_vacuum(False)
            hand.move_rod(0.0)
            return hand.move_fingers(target.open_width)

        return HandMotionStep("open the fingers to the object's width", vent_retract_open, {MotionStatus.SUCCEEDED},
                              "the fingers could not open (something between them)")

    def move_above(self, target: FingerGrasp) -> Step:
        """Finger tips APPROACH_CLEARANCE above the object's top, the closing axis at the grasp's yaw."""
        x, y = target.position[:2]
        above = pose(np.array([x, y, target.top_height + APPROACH_CLEARANCE]), yaw_down(target.yaw))
        return self.motions.to_pose("move above the finger grasp", above, FINGER_TIP_FRAME)

    def descend(self, target: FingerGrasp) -> Step:
        """Straight down until the finger tips are at the grasp height."""
        x, y = target.position[:2]
        down = pose(np.array([x, y, target.tip_height]), yaw_down(target.yaw))
        return self.motions.line_to("descend to the finger grasp", down, FINGER_TIP_FRAME)

    def hangs(self, target: FingerGrasp) -> float:
        """How far below the (retracted) cup face the held object's bottom hangs, m: the object
        stood on the table with the finger tips ``tip_height`` above it."""
        g = self.geometry
        return target.tip_height + (g.finger_tip_z - g.cup_tip_z_retracted)

    def pinch_steps(self, target: FingerGrasp) -> list[Step]:
        """From the observation pose to the object pinched and lifted until it clears the tallest
        thing in the workspace (fails "closed on nothing" when the fingers meet no object, "slipped
        out" when it is not held after the lift)."""
        grasp = self.grasp
        return [self.prepare(target), self.move_above(target), self.descend(target), grasp.close_fingers(),
                grasp.lift(distance=lift_distance(target.clear_height)), grasp.check_held()]
