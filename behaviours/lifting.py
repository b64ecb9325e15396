"""A lift by any grasp mode (``skills.grasp_modes``) as behaviours: choose, begin, the pick's stages,
the carry, the release, and the bookkeeping of success and failure.

Each behaviour is made for one mode by name (``ChooseGrasp("suction")``) and asks that mode of the
cell's services (``services.grasp_modes``) what to do; nothing here knows what a mode is.  The
pick's stages are the mode's (:meth:`skills.grasp_modes.GraspMode.pick_stages`): one
:class:`PickStage` behaviour each, named after the stage, so a tree shows every stage and a
``step_failed`` event names the one that failed.  Every lift event carries the mode's name as
``mode``: ``lift_attempt``, ``lift_succeeded``, ``lift_failed``.

**The hand and the arm after an interrupt.**  When a behaviour of a lift is interrupted (its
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

Behaviours never write the run's counters: they send events that the run record counts.  The
decision state (pushes since the last lift, failed lifts in a row and where the last one was, the
bins' stacks) lives on the cell's blackboard (``behaviours.base``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
from py_trees.common import Status

from behaviours.base import (
    BIN_STACKS,
    FAILED_GRASP_SPOTS,
    FAILED_LIFTS,
    FAILED_SUCTION_SPOTS,
    FRAME,
    LAST_FAILED_LIFT,
    LIFT_POINT,
    OBJECT_CLASS,
    PHI,
    PLACEMENT,
    PUSHES_SINCE_LIFT,
    CellBehaviour,
    JobBehaviour,
    StepBehaviour,
)
from skills.bins import bin_slots, choose_place
from skills.grasp_modes import GraspChoice, GraspMode, GraspView, grasp_mode_class
from skills.steps import SequenceStep, Step


class _OfMode:
    """What the behaviours of one mode share: the mode's name, class and blackboard key (the
    target's, ``GraspMode.target_key``; each behaviour reads or writes it besides the keys it lists)."""

    def _bind(self, mode: str) -> None:
        self.mode_name = mode
        self.mode_class = grasp_mode_class(mode)
        self.target_key = self.mode_class.target_key

    @property
    def mode(self) -> GraspMode:
        """This cell's instance of the mode."""
        return self.services.grasp_modes[self.mode_name]

    def target(self) -> Any:
        return self.read(self.target_key)


class ChooseGrasp(_OfMode, JobBehaviour):
    """Choose the mode's grasp in the latest frame (on the cell's executor) and write it with the
    object's class; FAILURE, with the reason, when there is none (the target is then None).  A mode
    may send an event on choosing (the fingers' ``finger_grasp``)."""

    reads = (FRAME, PHI, FAILED_GRASP_SPOTS)
    writes = (OBJECT_CLASS,)

    def __init__(self, mode: str, name: str | None = None) -> None:
        self._bind(mode)
        super().__init__(name or f"Choose{self.mode_class.title}Grasp")
        self.writes = (self.target_key, *type(self).writes)

    def make_job(self) -> Callable[[], Any]:
        services = self.services
        phi = self.read(PHI) if self.bb.exists(PHI) else None
        view = GraspView(self.read(FRAME), phi, services.layout.workspace_bounds(), services.goal.counts,
                         self.read(FAILED_GRASP_SPOTS), services.same_object_radius)
        mode = self.mode
        return lambda: mode.choose(view)

    def on_result(self, choice: GraspChoice | str) -> Status:
        if isinstance(choice, str):  # why there is none
            self.write(self.target_key, None)
            self.feedback_message = choice
            return Status.FAILURE
        self.write(self.target_key, choice.target)
        self.write(OBJECT_CLASS, choice.object_class)
        if choice.event is not None:
            self.services.emit(choice.event[0], **choice.event[1])
        position = self.mode.position(choice.target)
        self.feedback_message = f"{self.mode_name} grasp at {position.round(3).tolist()} m, class {choice.object_class}"
        return Status.SUCCESS


class BeginLift(_OfMode, CellBehaviour):
    """Start a lift: reset the pushes since the last lift, send ``lift_attempt`` (``mode``, the
    mode's fields, ``object_class``)."""

    reads = (OBJECT_CLASS,)
    writes = (PUSHES_SINCE_LIFT,)

    def __init__(self, mode: str, name: str | None = None) -> None:
        self._bind(mode)
        super().__init__(name or f"Begin{self.mode_class.title}Lift")
        self.reads = (self.target_key, *type(self).reads)

    def update(self) -> Status:
        self.write(PUSHES_SINCE_LIFT, 0)
        self.services.emit("lift_attempt", mode=self.mode_name, **self.mode.attempt_fields(self.target()),
                           object_class=self.read(OBJECT_CLASS))
        return Status.SUCCESS


class PickStage(_OfMode, StepBehaviour):
    """Run stage ``index`` of the mode's pick on the chosen target (named after the stage)."""

    def __init__(self, mode: str, index: int, name: str | None = None) -> None:
        self._bind(mode)
        self.stage = self.mode_class.pick_stages()[index]
        super().__init__(name or self.stage.name)
        self.reads = (self.target_key, *type(self).reads)

    def make_step(self) -> Step:
        return self.stage.make(self.mode, self.target())


def pick_stages(mode: str) -> list[PickStage]:
    """One :class:`PickStage` per stage of the mode's pick, in order."""
    return [PickStage(mode, i) for i in range(len(grasp_mode_class(mode).pick_stages()))]


class LiftSucceeded(_OfMode, CellBehaviour):
    """A successful lift (the object is held after lifting): clear the failed lifts, send
    ``lift_succeeded``."""

    #: A failed suction (or other grasp) spot this close (m, table plane) to a lift that succeeded is
    #: forgotten: what stood there may have been the neighbour that made the seal fail.
    CHANGED_RADIUS = 0.08

    reads = (OBJECT_CLASS, FAILED_SUCTION_SPOTS, FAILED_GRASP_SPOTS)
    writes = (FAILED_LIFTS, LAST_FAILED_LIFT, FAILED_SUCTION_SPOTS, FAILED_GRASP_SPOTS)

    def __init__(self, mode: str, name: str | None = None) -> None:
        self._bind(mode)
        super().__init__(name or f"{self.mode_class.title}LiftSucceeded")
        self.reads = (self.target_key, *type(self).reads)

    def update(self) -> Status:
        self.write(FAILED_LIFTS, 0)
        self.write(LAST_FAILED_LIFT, None)
        taken = self.target()
        if taken is not None:
            where = self.mode.position(taken)
            for key in (FAILED_SUCTION_SPOTS, FAILED_GRASP_SPOTS):
                self.write(key, tuple(spot for spot in self.read(key)
                                      if np.linalg.norm((spot - where)[:2]) >= self.CHANGED_RADIUS))
        self.services.emit("lift_succeeded", object_class=self.read(OBJECT_CLASS), mode=self.mode_name)
        return Status.SUCCESS


class CarryToBin(_OfMode, StepBehaviour):
    """Carry the held object to the least filled place of the bin its class sorts to (one it cannot
    topple out from, for a tall object: :func:`skills.bins.choose_place`) and lower it onto what is
    there, the fingers closing on it meanwhile (the mode's carry stage).

    The cell keeps the height stacked at each place of each bin (blackboard ``bin_stacks``): the
    mode says how much the object adds (an upper bound), and a place is taken when the carry starts
    (a failed carry leaves it a little higher than it is).
    """

    reads = (OBJECT_CLASS, BIN_STACKS)
    writes = (BIN_STACKS, PLACEMENT)

    def __init__(self, mode: str, name: str | None = None) -> None:
        self._bind(mode)
        self.stage = self.mode_class.place_stages()[0]
        super().__init__(name or self.stage.name)
        self.reads = (self.target_key, *type(self).reads)

    def make_step(self) -> Step:
        services, mode, target = self.services, self.mode, self.target()
        bin_ = services.layout.bin(services.bin_for(self.read(OBJECT_CLASS)))
        places = bin_slots(bin_)
        stacks = dict(self.read(BIN_STACKS))
        heights = list(stacks.get(bin_.name, [0.0] * len(places)))
        slot = choose_place(bin_, places, heights, mode.stack_added(target), mode.size(target))
        placement = mode.placement(target, bin_, places[slot], heights[slot])
        heights[slot] += mode.stack_added(target)
        stacks[bin_.name] = heights
        self.write(BIN_STACKS, stacks)
        placement = replace(placement, bin_top=max(heights))
        self.write(PLACEMENT, placement)
        return self.stage.make(mode, placement)


class Release(_OfMode, StepBehaviour):
    """Let the object go over the bin and rise out of it (the mode's release stage, at the placement
    :class:`CarryToBin` chose); send ``placed`` (what was placed where)."""

    reads = (OBJECT_CLASS, PLACEMENT)

    def __init__(self, mode: str, name: str | None = None) -> None:
        self._bind(mode)
        self.stage = self.mode_class.place_stages()[1]
        super().__init__(name or self.stage.name)

    def make_step(self) -> Step:
        return self.stage.make(self.mode, self.read(PLACEMENT) if self.bb.exists(PLACEMENT) else None)

    def update(self) -> Status:
        status = super().update()
        if status is Status.SUCCESS:
            services = self.services
            cls = self.read(OBJECT_CLASS)
            services.emit("placed", bin=services.bin_for(cls), object_class=cls)
        return status


class AbortLift(_OfMode, StepBehaviour):
    """After a failed lift: the mode's abort (vent, retract, open); count the failure toward the
    same-object rule, and, for a mode whose failures mark the suction map, remember the place."""

    reads = (FAILED_LIFTS, LAST_FAILED_LIFT, FAILED_SUCTION_SPOTS, FAILED_GRASP_SPOTS)
    writes = (FAILED_LIFTS, LAST_FAILED_LIFT, FAILED_SUCTION_SPOTS, FAILED_GRASP_SPOTS)

    def __init__(self, mode: str, name: str | None = None) -> None:
        self._bind(mode)
        super().__init__(name or f"Abort{self.mode_class.title}Lift")
        self.reads = (self.target_key, *type(self).reads)

    def make_step(self) -> Step:
        services, mode = self.services, self.mode
        position = mode.position(self.target())
        previous = self.read(LAST_FAILED_LIFT)
        same = previous is not None and np.linalg.norm(previous - position) < services.same_object_radius
        failed = self.read(FAILED_LIFTS) + 1 if same else 1
        self.write(FAILED_LIFTS, failed)
        self.write(LAST_FAILED_LIFT, position.copy())
        # the map misled there: not again until a push (the cup's map: behaviours.perception; the
        # other modes' choice: GraspView.failed)
        key = FAILED_SUCTION_SPOTS if mode.remembers_failed_spots else FAILED_GRASP_SPOTS
        self.write(key, (*self.read(key), position.copy()))
        reason = next((e["reason"] for e in reversed(services.record.events) if e["event"] == "step_failed"), "")
        services.emit("lift_failed", reason=reason, consecutive=failed, mode=self.mode_name)
        return SequenceStep("abort the lift", mode.abort_steps())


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
