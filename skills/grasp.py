"""The composite hand's steps, in the paper's order: suction lift, retract between the fingers, close, carry.

``GraspSkill`` builds the steps both grasp modes (``skills.grasp_modes``) are made of: the cup's
approach, the rod, the vacuum and the seal check, the lift with the rod retracting and the fingers
closing, the carry to a bin place, the release and the abort.  Each step reports success or the
reason it failed.  Where the cup lifts is ``skills.lift_point``; where in a bin the object goes is
``skills.bins``.

**Cycle time.**  The arm does not stop between segments where nothing needs it still: it passes the
pre-grasp pose at speed into the descent, the top of the lift at speed into the carry, and the point
above the bin at speed into the lowering (via points, ``skills.trajectory``, *Blending*); it stops
where the task needs it still -- at the lift point for the rod's extension, the contact and the
seal, and in the bin for the release.  The hand moves during the arm's motions where that is safe
(see :meth:`GraspSkill.approach` and :meth:`GraspSkill.lift_and_grip`): the order of what touches
the object is the paper's, only the waiting between motions is gone.
"""

from __future__ import annotations

import numpy as np

from robots.description import CUP_TIP_FRAME
from robots.interface import HandGeometry, MotionHandle, MotionStatus, Robot
from robots.layout import Bin
from skills.bins import inside_walls, release_yaw
from skills.lift_point import LiftPoint
from skills.motion import ArmMotions, pose, yaw_down
from skills.perception.finger_map import PAD_THICKNESS, PAD_WIDTH
from skills.perception.reach import PALM_LENGTH, PALM_WIDTH, HandClearance
from skills.steps import ConditionStep, HandMotionStep, ParallelStep, SequenceStep, Step

#: Clearance of the pre-grasp pose above the reach of the extended rod, m.
APPROACH_CLEARANCE = 0.05
#: How far the fully extended rod would go past the surface (guarantees contact), m.
OVERTRAVEL = 0.012
#: Height of the cup face above the table while carrying, m.
CARRY_HEIGHT = 0.25
#: Lift distance along the approach axis after the fingers close, m (at least).
LIFT_DISTANCE = 0.12
#: Height the held object's bottom rises above the tallest thing the camera saw in the workspace
#: before the carry, m: from a lift just 12 cm high the carry swept a box off the top of a 15 cm pile.
LIFT_CLEARANCE = 0.03


def lift_distance(clear_height: float) -> float:
    """How far to lift (m) an object resting on the table so that its bottom clears ``clear_height``
    (m above the table: the tallest thing in the workspace) by LIFT_CLEARANCE, at least LIFT_DISTANCE."""
    return max(LIFT_DISTANCE, clear_height + LIFT_CLEARANCE)
#: Finger force when closing on the object, N.
GRIP_FORCE = 30.0
SEAL_TIMEOUT = 0.3  # s
#: Height of the held object's bottom above the bin's wall tops when it is let go, m.
RELEASE_CLEARANCE = 0.03
#: How far the fingers have opened past the width they held the object at when the hand starts to
#: rise out of the bin, m (the pads are then off the object; the fingers go on opening).
RELEASE_OPENING = 0.01
#: Longest the fingers' opening may take before the release fails, s (they open fully in about 0.25 s).
RELEASE_TIMEOUT = 2.0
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
#: The palm box of ``robots/description/composite_hand.urdf`` ends this far from tool0 along the hand axis, m.
PALM_DEPTH = 0.030


def hand_clearance(geometry: HandGeometry) -> HandClearance:
    """How high above the lift point the open fingers' tips are when the cup touches it (the rod at
    its travel less OVERTRAVEL), and the palm's underside once the rod has pulled the sealed object
    in as far as the fingers need (:meth:`GraspSkill.lift_and_grip`'s check: its top GRIP_MIN_OVERLAP
    above the finger tips), m (:mod:`skills.perception.reach`)."""
    finger_reach = geometry.finger_tip_z - geometry.cup_tip_z_retracted
    return HandClearance(tip_rise=geometry.rod_travel - OVERTRAVEL - finger_reach,
                         palm_rise=finger_reach - GRIP_MIN_OVERLAP + geometry.cup_tip_z_retracted - PALM_DEPTH)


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

    def lift(self, end_speed: float = 0.0, distance: float = LIFT_DISTANCE) -> Step:
        """Straight up by ``distance`` (m, :func:`lift_distance`), to rest or passing the top at
        ``end_speed`` m/s into the carry."""
        return self.motions.line_by("lift", np.array([0.0, 0.0, distance]), CUP_TIP_FRAME, end_speed=end_speed)

    def lift_and_grip(self, distance: float = LIFT_DISTANCE) -> Step:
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
            self.lift(exit_speed, distance),
            SequenceStep("pull in, start closing", [self.retract_rod(), between, close])])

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
                    stack_height: float = 0.0, held_size: tuple[float, float] | None = None) -> Step:
        """Carry at CARRY_HEIGHT over ``place_xy`` (m, default the bin's centre), then lower the
        object until its bottom, or the finger tips where they reach lower, is RELEASE_CLEARANCE
        above the walls or above what is already stacked there (``stack_height``, m above the
        table).  ``held_height``: how far the object hangs below the cup, m (its height);
        ``held_size``: its (width along the closing axis, length across it) on the table as the
        camera saw it, m, or None.  The hand arrives turned to :func:`release_yaw` for the place and
        the object's length (any yaw where that is None).  Where the object and the closed fingers
        round it fit inside the walls there (:func:`~skills.bins.inside_walls`), they go down
        inside the bin, the object let go RELEASE_CLEARANCE above what is stacked there rather
        than above the walls' top; no lower than keeps the palm RELEASE_CLEARANCE above the walls
        where the palm does not fit inside them too."""
        x, y = target.center if place_xy is None else place_xy
        turn = release_yaw(target, np.array([x, y]), None if held_size is None else max(held_size))
        free_yaw = turn is None
        above = pose(np.array([x, y, CARRY_HEIGHT]), yaw_down(0.0 if free_yaw else turn))
        finger_reach = self.geometry.finger_tip_z - self.geometry.cup_tip_z_retracted
        inside = held_size is not None and inside_walls(
            target, np.array([x, y]), turn, (held_size[0] / 2 + PAD_THICKNESS, max(held_size[1], PAD_WIDTH) / 2))
        floor = stack_height if inside else max(target.wall_height, stack_height)
        lowest = floor + max(held_height, finger_reach) + RELEASE_CLEARANCE  # of the cup's face, m
        if inside and not inside_walls(target, np.array([x, y]), turn, (PALM_LENGTH / 2, PALM_WIDTH / 2)):
            # the palm is longer than the closed fingers: it stays RELEASE_CLEARANCE above the walls
            # (a 24 cm tote's corner place: the palm came down onto the wall's top)
            palm_above_cup = self.geometry.cup_tip_z_retracted - PALM_DEPTH
            lowest = max(lowest, target.wall_height + RELEASE_CLEARANCE - palm_above_cup)
        lower_by = CARRY_HEIGHT - lowest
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

    def release(self, target: Bin | None = None, stacked: float = 0.0) -> Step:
        """Let the object go (vent the cup, open the fingers); with the bin ``target`` it was lowered
        into, then rise straight up until the open fingers' tips are RELEASE_CLEARANCE above its walls
        and above ``stacked`` (m above the table: the highest stack in the bin; at once where they
        are), so that whatever comes next (a frame taken from there, the approach to the next lift
        point, its fingers opening) starts clear of the bin and of what is in it (from a rise only
        over the walls, the swing to the next lift point dragged a can stacked above them out)."""
        hand = self.robot.hand
        opening: list[MotionHandle] = []  # the fingers' opening, once started
        gripped_at = [0.0]  # the fingers' width when they start opening, m

        def open_and_vent():
            hand.set_vacuum(False)
            gripped_at[0] = hand.finger_width()
            opening[:] = [self._move_fingers(self.geometry.finger_max_width)]
            return opening[0]

        let_go = HandMotionStep("release", open_and_vent, {MotionStatus.SUCCEEDED, MotionStatus.BLOCKED})
        if target is None:
            return let_go
        finger_reach = self.geometry.finger_tip_z - self.geometry.cup_tip_z_retracted
        clear = max(target.wall_height, stacked) + finger_reach + RELEASE_CLEARANCE  # of the cup's face, m

        def pads_off() -> bool:
            """The pads have opened RELEASE_OPENING off the object, or the opening has ended."""
            return bool(opening) and (opening[0].done() or hand.finger_width() >= gripped_at[0] + RELEASE_OPENING)

        # the rise starts once the pads are off the object, while the fingers open on
        pads_clear = ConditionStep("wait for the pads to leave the object", self.robot, pads_off, RELEASE_TIMEOUT,
                                   lambda: "the fingers did not open")
        rise = self.motions.rise_to("rise out of the bin", clear, CUP_TIP_FRAME)
        return ParallelStep("release", [let_go, SequenceStep("rise once let go", [pads_clear, rise])])

    def abort_steps(self) -> list[Step]:
        """After a failed lift: vacuum off, rod in, fingers open."""
        hand = self.robot.hand

        def vent_and_retract():
            hand.set_vacuum(False)
            return hand.move_rod(0.0)

        return [HandMotionStep("vent and retract", vent_and_retract, {MotionStatus.SUCCEEDED, MotionStatus.BLOCKED}),
                self.prepare()]
