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


def goal_count(services, count: int | None) -> int | None:
    """``count``, or the cell's goal's ``objects`` where it is None (None when that counts none too)."""
    return count if count is not None else services.goal.objects


class ObjectsPlaced(CellBehaviour):
    """SUCCESS once ``count`` objects of the goal's classes were placed in a bin (or removed);
    ``count`` None: the cell's goal's ``objects`` (FAILURE when it has none).  Sends nothing:
    :class:`EnoughObjects` is this and the ``goal_reached`` event at once."""

    def __init__(self, count: int | None = None, name: str | None = None) -> None:
        super().__init__(name or (f"{type(self).__name__}({count})" if count is not None else None))
        self.count = count

    def update(self) -> Status:
        services = self.services
        count = goal_count(services, self.count)
        if count is None:
            self.feedback_message = "the goal counts no objects"
            return Status.FAILURE
        achieved = services.record.achieved(services.goal)
        self.feedback_message = f"{achieved}/{count} objects"
        return Status.SUCCESS if achieved >= count else Status.FAILURE


class EnoughObjects(ObjectsPlaced):
    """SUCCESS (and ``goal_reached``) once ``count`` objects of the goal's classes were placed in a
    bin (or removed); ``count`` None: the cell's goal's ``objects`` (FAILURE when it has none)."""

    def update(self) -> Status:
        status = super().update()
        if status is Status.SUCCESS:
            announce_goal(self, goal_count(self.services, self.count))
        return status


class GoalReached(CellBehaviour):
    """Send ``goal_reached`` for the condition before it and succeed: what makes a run finished.
    ``counted``: that condition was :class:`ObjectsPlaced` with ``count`` (the event then names the
    count); otherwise it was a "done" behaviour (the workspace is empty, or a tree's own end condition)."""

    def __init__(self, counted: bool = False, count: int | None = None, name: str | None = None) -> None:
        super().__init__(name)
        self.counted, self.count = counted, count

    def update(self) -> Status:
        announce_goal(self, goal_count(self.services, self.count) if self.counted else None)
        return Status.SUCCESS
