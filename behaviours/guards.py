"""Guards re-checked every tick: they end the run when a rule says so."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import CellBehaviour


class OperationsBudget(CellBehaviour):
    """FAILURE (and the run stops) once the operations budget is spent."""

    def update(self) -> Status:
        services = self.services
        record = services.record
        self.feedback_message = f"{record.operations}/{services.max_operations} operations"
        if record.operations >= services.max_operations:
            record.stop_reason = record.stop_reason or f"operations budget of {services.max_operations} spent"
            return Status.FAILURE
        return Status.SUCCESS


class LiftFailureGuard(CellBehaviour):
    """The paper's rule: FAILURE (the test ends) after 3 consecutive failed lifts at the same object."""

    def update(self) -> Status:
        services = self.services
        record = services.record
        self.feedback_message = f"{record.consecutive_failed_lifts} failed lifts in a row"
        if record.consecutive_failed_lifts >= services.max_failed_lifts:
            record.stop_reason = record.stop_reason or (
                f"{record.consecutive_failed_lifts} consecutive failed lifts at the same object")
            return Status.FAILURE
        return Status.SUCCESS


class EnoughObjects(CellBehaviour):
    """SUCCESS (and the run finished) once ``count`` objects were lifted (or removed)."""

    def __init__(self, count: int, name: str | None = None) -> None:
        super().__init__(name or f"EnoughObjects({count})")
        self.count = count

    def update(self) -> Status:
        record = self.services.record
        self.feedback_message = f"{record.lifts_succeeded}/{self.count} objects"
        if record.lifts_succeeded >= self.count:
            record.finished = True
            return Status.SUCCESS
        return Status.FAILURE
