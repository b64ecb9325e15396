"""The run's rules: budgets that end it early, and the goal that finishes it.

**When they are checked: before each operation, never during one.**  The guards sit at the start of
every pass of the tree (``cell.trees.operation_tree``: one pass is one operation, a push or a lift),
so a pass that has started runs to its end: a budget spent by the lift under way ends the run after
the object is in its bin (or the lift is aborted), not with the object in the air.  A rule that
pre-empted running work (an eternal guard at the root) would have to stop the arm mid-carry with an
object held, which is what a budget must not do; the budgets here count operations, so nothing is
lost by waiting for the operation to end.  What must cut in at once is not a budget but a stop:
``Cell.stop`` (the host, an operator) and the simulated-time limit (the watchdog against a pass
that never ends) halt the tree where it is, leaving the hand as ``behaviours/lifting.py`` says.

A guard that ends the run sends the ``stopped`` event with its reason (the run record keeps it as
``stop_reason``) and fails, which ends the pass.
"""

from __future__ import annotations

from dataclasses import replace

from py_trees.common import Status

from behaviours.base import FAILED_LIFTS, CellBehaviour


class OperationsBudget(CellBehaviour):
    """FAILURE (and the run stops) once the operations budget is spent; checked before each operation."""

    def update(self) -> Status:
        services = self.services
        record = services.record
        self.feedback_message = f"{record.operations}/{services.max_operations} operations"
        if record.operations >= services.max_operations:
            services.emit("stopped", reason=f"operations budget of {services.max_operations} spent")
            return Status.FAILURE
        return Status.SUCCESS


class LiftFailureGuard(CellBehaviour):
    """The paper's rule: FAILURE (the test ends) after 3 consecutive failed lifts at the same object;
    checked before each operation."""

    reads = (FAILED_LIFTS,)

    def update(self) -> Status:
        services = self.services
        failed = self.read(FAILED_LIFTS)
        self.feedback_message = f"{failed} failed lifts in a row"
        if failed >= services.max_failed_lifts:
            services.emit("stopped", reason=f"{failed} consecutive failed lifts at the same object")
            return Status.FAILURE
        return Status.SUCCESS


def announce_goal(behaviour: CellBehaviour, objects: int | None) -> None:
    """Send ``goal_reached``: the goal in words, ``objects`` (the count reached, None when nothing
    of the goal's classes is left), ``classes`` and ``achieved`` (objects placed or removed)."""
    services = behaviour.services
    goal = services.goal if objects is None else replace(services.goal, objects=objects)
    services.emit("goal_reached", goal=goal.describe(), objects=objects,
                  classes=list(goal.classes) if goal.classes else None, achieved=services.record.achieved(goal))


class EnoughObjects(CellBehaviour):
    """SUCCESS (and ``goal_reached``) once ``count`` objects of the goal's classes were placed in a
    bin (or removed); ``count`` None: the cell's goal's ``objects`` (FAILURE when it has none)."""

    def __init__(self, count: int | None = None, name: str | None = None) -> None:
        super().__init__(name or (f"EnoughObjects({count})" if count is not None else "EnoughObjects"))
        self.count = count

    def update(self) -> Status:
        services = self.services
        count = self.count if self.count is not None else services.goal.objects
        if count is None:
            self.feedback_message = "the goal counts no objects"
            return Status.FAILURE
        achieved = services.record.achieved(services.goal)
        self.feedback_message = f"{achieved}/{count} objects"
        if achieved >= count:
            announce_goal(self, count)
            return Status.SUCCESS
        return Status.FAILURE


class GoalReached(CellBehaviour):
    """Send ``goal_reached`` for the "done" behaviour before it (the workspace is empty, or a
    tree's own end condition) and succeed: what makes a run finished."""

    def update(self) -> Status:
        announce_goal(self, None)
        return Status.SUCCESS
