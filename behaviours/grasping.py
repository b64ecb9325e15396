"""The composite grasp as behaviours, one skill step each, plus the lift bookkeeping.

**The hand and the arm after an interrupt.**  When a behaviour of the grasp is interrupted (its
``terminate(INVALID)`` while its step runs: a pre-empting parent, ``Cell.stop``, the simulated-time
watchdog), its step is cancelled and the hand is left in this state
(:func:`behaviours.base.leave_hand_safe`):

- the arm brakes along the quickest jerk-limited stop from its measured state
  (:func:`skills.steps.brake`, about 0.2 s from full speed) and holds where it comes to rest;
- the vacuum stays on while the cup holds a seal or the fingers hold an object (vacuum sensor, or
  fingers stopped on something), so nothing held is dropped from the air; it is vented otherwise
  (e.g. interrupted while waiting for the seal);
- the fingers and the push rod stop where they are and hold that opening / extension: an
  interrupt starts no new hand motion (an object between half-closed fingers stays there); fingers
  already closed on an object keep their grip force.

Nothing is released by an interrupt: putting a held object down is the host's decision.  Pausing
(``Cell.pause``) brakes and holds the same way but keeps the vacuum as it is.

Behaviours never write the run's counters: they send events (``lift_attempt``, ``lift_succeeded``,
``lift_failed``, ``placed``, ``removed``) that the run record counts.  The decision state (pushes
since the last lift, failed lifts in a row and where the last one was, the bins' stacks) lives on
the cell's blackboard (``behaviours.base``).
"""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from behaviours.base import (
    BIN_STACKS,
    FAILED_LIFTS,
    FAILED_SUCTION_SPOTS,
    FINGER_GRASP,
    LAST_FAILED_LIFT,
    LIFT_POINT,
    OBJECT_CLASS,
    PUSHES_SINCE_LIFT,
    CellBehaviour,
    StepBehaviour,
)
from skills.grasp import bin_slots
from skills.steps import ParallelStep, SequenceStep, Step


class MoveToObservePose(StepBehaviour):
    """Take the arm to its observation pose, out of the camera's view."""

    def make_step(self) -> Step:
        services = self.services
        return services.motions.to_joints("move to the observation pose", np.asarray(services.layout.home_joints))


class BeginLift(CellBehaviour):
    """Start a lift operation: reset the pushes since the last lift, send ``lift_attempt``."""

    reads = (LIFT_POINT, OBJECT_CLASS)
    writes = (PUSHES_SINCE_LIFT,)

    def update(self) -> Status:
        services = self.services
        self.write(PUSHES_SINCE_LIFT, 0)
        lift = self.read(LIFT_POINT)
        closing = {} if lift.face_width is None else {"face_width": round(lift.face_width, 4)}
        if lift.needs_yaw(services.robot.hand.geometry.finger_max_width):  # the fingers turn to the face
            closing["closing_yaw_deg"] = round(float(np.degrees(lift.closing_yaw)), 1)
        services.emit("lift_attempt", position=lift.position.round(4).tolist(), pixel=list(lift.pixel),
                      object_class=self.read(OBJECT_CLASS), **closing)
        return Status.SUCCESS


class MoveToLiftPoint(StepBehaviour):
    """Open the fingers, go above the lift point and descend along the approach axis without
    stopping in between, the rod retracted (:meth:`skills.grasp.GraspSkill.approach`)."""

    reads = (LIFT_POINT,)

    def make_step(self) -> Step:
        return self.services.grasp.approach(self.read(LIFT_POINT))


class ExtendSuction(StepBehaviour):
    """Extend the push rod until the cup touches the surface."""

    def make_step(self) -> Step:
        return self.services.grasp.extend_rod()


class VacuumOn(StepBehaviour):
    def make_step(self) -> Step:
        return self.services.grasp.vacuum_on()


class CheckSeal(StepBehaviour):
    """Wait for the vacuum sensor; fails with the seal model's reason (two objects, tilted, ...)."""

    def make_step(self) -> Step:
        return self.services.grasp.check_seal()


class Lift(StepBehaviour):
    """Pull the sealed object up between the fingers while lifting it clear of the clutter, start
    closing the fingers once it is between them, and check it is still held
    (:meth:`skills.grasp.GraspSkill.lift_and_grip`); the arm passes the top of the lift at speed
    into the carry (:class:`MoveToBin`), which waits for the fingers' grip."""

    def make_step(self) -> Step:
        grasp = self.services.grasp
        return SequenceStep("lift", [grasp.lift_and_grip(), grasp.check_held()])


class LiftSucceeded(CellBehaviour):
    """A successful lift (the object is held after lifting): clear the failed lifts, send
    ``lift_succeeded`` (with ``mode`` when the lift was not by suction, e.g. ``"fingers"``)."""

    reads = (OBJECT_CLASS, LIFT_POINT, FINGER_GRASP, FAILED_SUCTION_SPOTS)
    writes = (FAILED_LIFTS, LAST_FAILED_LIFT, FAILED_SUCTION_SPOTS)
    #: A failed suction spot this close (m, table plane) to a lift that succeeded is forgotten: what
    #: stood there may have been the neighbour that made the seal fail.
    CHANGED_RADIUS = 0.08

    def __init__(self, mode: str | None = None, name: str | None = None) -> None:
        super().__init__(name)
        self.mode = mode

    def update(self) -> Status:
        services = self.services
        self.write(FAILED_LIFTS, 0)
        self.write(LAST_FAILED_LIFT, None)
        taken = self.read(FINGER_GRASP) if self.mode is not None else self.read(LIFT_POINT)
        if taken is not None:
            self.write(FAILED_SUCTION_SPOTS, tuple(
                spot for spot in self.read(FAILED_SUCTION_SPOTS)
                if np.linalg.norm((spot - taken.position)[:2]) >= self.CHANGED_RADIUS))
        services.emit("lift_succeeded", object_class=self.read(OBJECT_CLASS), **_mode(self.mode))
        return Status.SUCCESS


def _mode(mode: str | None) -> dict:
    """The ``mode`` field of a lift event: absent for suction lifts (the paper's only mode)."""
    return {} if mode is None else {"mode": mode}


class MoveToBin(StepBehaviour):
    """Carry the held object to the least filled place of the bin its class sorts to and lower it
    onto what is there, the fingers closing on it meanwhile (:meth:`skills.grasp.GraspSkill.grip`).

    The cell keeps the height stacked at each place of each bin (blackboard ``bin_stacks``): the
    object's height is the lift point's height above the table (an upper bound), and a place is
    taken when the carry starts (a failed carry leaves it a little higher than it is).
    """

    reads = (OBJECT_CLASS, LIFT_POINT, BIN_STACKS)
    writes = (BIN_STACKS,)

    def heights(self) -> tuple[float, float]:
        """(how far the held object hangs below the cup face, how much it adds to the stack), m."""
        height = max(0.0, float(self.read(LIFT_POINT).position[2]))  # world z = 0 is the table top
        return height, height

    def make_step(self) -> Step:
        services = self.services
        target = services.layout.bin(services.bin_for(self.read(OBJECT_CLASS)))
        places = bin_slots(target)
        stacks = dict(self.read(BIN_STACKS))
        heights = list(stacks.get(target.name, [0.0] * len(places)))
        slot = int(np.argmin(heights))
        hangs, adds = self.heights()
        carry = services.grasp.move_to_bin(target, places[slot], hangs, heights[slot])
        heights[slot] += adds
        stacks[target.name] = heights
        self.write(BIN_STACKS, stacks)
        carry_and_grip = ParallelStep("carry, gripping", [carry, services.grasp.grip()])
        return SequenceStep(f"carry to {target.name}", [carry_and_grip, services.grasp.check_held()])


class Release(StepBehaviour):
    """Open the fingers and vent the cup over the bin; send ``placed`` (what was placed where)."""

    reads = (OBJECT_CLASS,)

    def make_step(self) -> Step:
        return self.services.grasp.release()

    def update(self) -> Status:
        status = super().update()
        if status is Status.SUCCESS:
            services = self.services
            cls = self.read(OBJECT_CLASS)
            services.emit("placed", bin=services.bin_for(cls), object_class=cls)
        return status


class AbortLift(StepBehaviour):
    """After a failed lift: vent, retract and open; count the failure toward the same-object rule."""

    reads = (LIFT_POINT, FAILED_LIFTS, LAST_FAILED_LIFT, FAILED_SUCTION_SPOTS)
    writes = (FAILED_LIFTS, LAST_FAILED_LIFT, FAILED_SUCTION_SPOTS)
    #: The lift mode the ``lift_failed`` event names (None: suction).
    mode: str | None = None

    def target_position(self) -> np.ndarray:
        """Where the failed lift was (world, m)."""
        return self.read(LIFT_POINT).position

    def abort_steps(self) -> list[Step]:
        return self.services.grasp.abort_steps()

    def make_step(self) -> Step:
        services = self.services
        position = self.target_position()
        previous = self.read(LAST_FAILED_LIFT)
        same = previous is not None and np.linalg.norm(previous - position) < services.same_object_radius
        failed = self.read(FAILED_LIFTS) + 1 if same else 1
        self.write(FAILED_LIFTS, failed)
        self.write(LAST_FAILED_LIFT, position.copy())
        if self.mode is None:  # the cup's map misled there: not again until a push (behaviours.perception)
            self.write(FAILED_SUCTION_SPOTS, (*self.read(FAILED_SUCTION_SPOTS), position.copy()))
        reason = next((e["reason"] for e in reversed(services.record.events) if e["event"] == "step_failed"), "")
        services.emit("lift_failed", reason=reason, consecutive=failed, **_mode(self.mode))
        return SequenceStep("abort the lift", self.abort_steps())


class RemoveAtLiftPoint(CellBehaviour):
    """The paper's simulation protocol: the object at p_M is removed once Φ passes the threshold."""

    reads = (LIFT_POINT,)

    def update(self) -> Status:
        services = self.services
        if services.remove_object_at is None:
            self.feedback_message = "this backend cannot remove objects (simulation protocol only)"
            return Status.FAILURE
        lift = self.read(LIFT_POINT)
        name = services.remove_object_at(lift.position)
        services.emit("removed", object=name, position=lift.position.round(4).tolist())  # an operation either way
        if name is None:
            self.feedback_message = "no object at the lift point"
            return Status.FAILURE
        return Status.SUCCESS
