"""The composite grasp as behaviours, one skill step each, plus the lift bookkeeping."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from behaviours.base import LIFT_POINT, OBJECT_CLASS, CellBehaviour, StepBehaviour
from skills.grasp import bin_slots
from skills.steps import SequenceStep, Step


class MoveToObservePose(StepBehaviour):
    """Take the arm to its observation pose, out of the camera's view."""

    def make_step(self) -> Step:
        services = self.services
        return services.motions.to_joints("move to the observation pose", np.asarray(services.layout.home_joints))


class BeginLift(CellBehaviour):
    """Count one lift operation and log where it goes."""

    reads = (LIFT_POINT, OBJECT_CLASS)

    def update(self) -> Status:
        services = self.services
        record = services.record
        record.operations += 1
        record.lift_attempts += 1
        record.pushes_since_lift = 0
        lift = self.read(LIFT_POINT)
        services.emit("lift_attempt", position=lift.position.round(4).tolist(), pixel=list(lift.pixel),
                      object_class=self.read(OBJECT_CLASS))
        return Status.SUCCESS


class OpenFingers(StepBehaviour):
    def make_step(self) -> Step:
        return self.services.grasp.prepare()


class MoveToLiftPoint(StepBehaviour):
    """Go above the lift point (rod retracted) and descend along the approach axis."""

    reads = (LIFT_POINT,)

    def make_step(self) -> Step:
        grasp, lift = self.services.grasp, self.read(LIFT_POINT)
        return SequenceStep("move to the lift point", [grasp.move_above(lift), grasp.descend(lift)])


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


class RetractRod(StepBehaviour):
    """Pull the sealed object up between the fingers."""

    def make_step(self) -> Step:
        return self.services.grasp.retract_rod()


class CloseFingers(StepBehaviour):
    def make_step(self) -> Step:
        return self.services.grasp.close_fingers()


class Lift(StepBehaviour):
    """Raise the held object clear of the clutter and check it is still held."""

    def make_step(self) -> Step:
        grasp = self.services.grasp
        return SequenceStep("lift", [grasp.lift(), grasp.check_held()])


class LiftSucceeded(CellBehaviour):
    """Count a successful lift (the object is held after lifting)."""

    reads = (OBJECT_CLASS,)

    def update(self) -> Status:
        services = self.services
        record = services.record
        record.lifts_succeeded += 1
        record.consecutive_failed_lifts = 0
        record.last_failed_lift = None
        services.emit("lift_succeeded", object_class=self.read(OBJECT_CLASS))
        return Status.SUCCESS


class MoveToBin(StepBehaviour):
    """Carry the held object to the least filled place of the bin its class sorts to and lower it
    onto what is there.

    The cell keeps the height stacked at each place of each bin (``RunRecord.bin_stacks``): the
    object's height is the lift point's height above the table (an upper bound), and a place is
    taken when the carry starts (a failed carry leaves it a little higher than it is).
    """

    reads = (OBJECT_CLASS, LIFT_POINT)

    def make_step(self) -> Step:
        services = self.services
        target = services.layout.bin(services.bin_for(self.read(OBJECT_CLASS)))
        places = bin_slots(target)
        stacks = services.record.bin_stacks.setdefault(target.name, [0.0] * len(places))
        slot = int(np.argmin(stacks))
        held_height = max(0.0, float(self.read(LIFT_POINT).position[2]))  # world z = 0 is the table top
        carry = services.grasp.move_to_bin(target, places[slot], held_height, stacks[slot])
        stacks[slot] += held_height
        return SequenceStep(f"carry to {target.name}", [carry, services.grasp.check_held()])


class Release(StepBehaviour):
    """Open the fingers and vent the cup over the bin; log what was placed where."""

    reads = (OBJECT_CLASS,)

    def make_step(self) -> Step:
        return self.services.grasp.release()

    def update(self) -> Status:
        status = super().update()
        if status is Status.SUCCESS:
            services = self.services
            cls = self.read(OBJECT_CLASS)
            target = services.bin_for(cls)
            services.record.placed.setdefault(target, []).append(cls)
            services.emit("placed", bin=target, object_class=cls)
        return status


class AbortLift(StepBehaviour):
    """After a failed lift: vent, retract and open; count the failure toward the same-object rule."""

    reads = (LIFT_POINT,)

    def make_step(self) -> Step:
        services = self.services
        record = services.record
        lift = self.read(LIFT_POINT)
        previous = record.last_failed_lift
        same = previous is not None and np.linalg.norm(previous - lift.position) < services.same_object_radius
        record.consecutive_failed_lifts = record.consecutive_failed_lifts + 1 if same else 1
        record.last_failed_lift = lift.position.copy()
        reason = next((e["reason"] for e in reversed(record.events) if e["event"] == "step_failed"), "")
        services.emit("lift_failed", reason=reason, consecutive=record.consecutive_failed_lifts)
        return SequenceStep("abort the lift", services.grasp.abort_steps())


class RemoveAtLiftPoint(CellBehaviour):
    """The paper's simulation protocol: the object at p_M is removed once Φ passes the threshold."""

    reads = (LIFT_POINT,)

    def update(self) -> Status:
        services = self.services
        if services.remove_object_at is None:
            self.feedback_message = "this backend cannot remove objects (simulation protocol only)"
            return Status.FAILURE
        lift = self.read(LIFT_POINT)
        services.record.operations += 1
        name = services.remove_object_at(lift.position)
        services.emit("removed", object=name, position=lift.position.round(4).tolist())
        if name is None:
            self.feedback_message = "no object at the lift point"
            return Status.FAILURE
        services.record.lifts_succeeded += 1
        return Status.SUCCESS
