"""The tree a line runs: the active pipeline, masked to what the order still needs, that never ends.

A line's cell works through one order after another (:mod:`cell.line.line`), so its tree differs
from a scenario's in three ways, each a behaviour here or a stock building block:

- the suction map is masked to the classes of the cell's goal (:class:`KeepOnlyGoalClasses`): the
  Line sets the goal to the classes the current order still needs and can place (their bins not
  full), so "the tree picks what the order needs and leaves the rest" (a finger grasp is chosen
  only on an object of a goal class too: ``GraspView.wanted``);
- when none of those classes is left in the workspace the pass ends after
  :class:`~behaviours.perception.WorkspaceEmpty` (its ``workspace_empty`` event tells the Line the
  cell is starved), instead of the run ending with ``goal_reached``;
- the same-object rule hands the object to an operator (:class:`HandOffAfterFailedLifts`, the
  ``handoff`` event) instead of ending the run, and there is no operations budget: a shift has none.

Everything else is the scenario trees' own: :func:`cell.trees.lift_or_push` lifts by the grasp modes
(``skills.grasp_modes``, run stage by stage by ``behaviours.lifting``: the fingers pinch where the
cup cannot, the cup lifts where Φ passes) or pushes.
"""

from __future__ import annotations

import numpy as np
from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.composites import Selector, Sequence

from behaviours.base import AFFORDANCE, FAILED_LIFTS, FRAME, LAST_FAILED_LIFT, OBJECT_CLASS, CellBehaviour
from behaviours.perception import WorkspaceEmpty, class_pixels
from cell.trees import judge, lift_or_push, observe, park


class KeepOnlyGoalClasses(CellBehaviour):
    """Zero the affordance map outside the pixels of the goal's classes (``services.goal.classes``,
    read each pass, so a new goal takes effect at the next pass); no change when the goal names none."""

    reads = (FRAME, AFFORDANCE)
    writes = (AFFORDANCE,)

    def update(self) -> Status:
        classes = self.services.goal.classes
        if not classes:
            self.feedback_message = "every class"
            return Status.SUCCESS
        keep = class_pixels(self.read(FRAME), self.services.layout, classes)
        self.write(AFFORDANCE, self.read(AFFORDANCE) * keep)
        self.feedback_message = f"{int(keep.sum())} {'/'.join(classes)} pixels"
        return Status.SUCCESS


class HandOffAfterFailedLifts(CellBehaviour):
    """After ``max_failed_lifts`` failed lifts in a row at one object, hand it to an operator: send
    ``handoff`` (``position``: where the last lift failed, world m; ``object_class``: the class the
    image gave it; ``reason``), forget the failures and succeed, so the run goes on (the Line holds
    the cell until the operator has taken the object).  Checked before each operation."""

    reads = (FAILED_LIFTS, LAST_FAILED_LIFT, OBJECT_CLASS)
    writes = (FAILED_LIFTS, LAST_FAILED_LIFT)

    def update(self) -> Status:
        services = self.services
        failed = self.read(FAILED_LIFTS)
        self.feedback_message = f"{failed} failed lifts in a row"
        if failed >= services.max_failed_lifts:
            where = self.read(LAST_FAILED_LIFT)
            services.emit("handoff", reason=f"{failed} consecutive failed lifts at the same object",
                          position=None if where is None else np.round(where, 4).tolist(),
                          object_class=self.read(OBJECT_CLASS) if self.bb.exists(OBJECT_CLASS) else None)
            self.write(FAILED_LIFTS, 0)
            self.write(LAST_FAILED_LIFT, None)
        return Status.SUCCESS


def line_tree() -> Behaviour:
    """One pass of a line's cell: the hand-off rule, observe, then "nothing the order needs is left"
    (the pass ends: starved) or judge (masked to the goal's classes) and lift or push."""
    work = Sequence("judge and operate", memory=True, children=[judge(KeepOnlyGoalClasses()), lift_or_push()])
    return Sequence("pick for the order", memory=True, children=[
        Sequence("guards", memory=False, children=[HandOffAfterFailedLifts()]),
        observe(),
        Selector("starved, or operate", memory=True, children=[
            Sequence("starved", memory=True, children=[WorkspaceEmpty(), park()]), work]),
    ])
