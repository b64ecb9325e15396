"""The judge of a run: where the objects really ended, from an oracle a real cell does not have.

A :class:`~cell.cell.Cell` runs a tree on any backend's :class:`robots.interface.Robot`; what the
tree believes (the run record: lifts, placements, the goal it reports reached) is all a real cell
knows.  A simulated backend also has ground truth, and :class:`SimJudge` turns it into the report's
object verdicts, checks the tree's claim of success against it, and removes objects for the
paper's simulation protocol (the split of Ravens' Task and Environment: the judge scores, the
robot acts).  The judge is attached only where an oracle exists:

- ``sim``: the PyBullet cell's own ground truth (:class:`robots.pybullet.cell.SimCell`);
- ``ur-emulated``: the *emulator's* oracle, queried over the emulator process's pipe
  (:class:`robots.ur.emulator.remote.EmulatorOracle`);
- ``ur``: none -- the report says "unknown" where only an oracle could know.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from typing import Protocol

import numpy as np

from behaviours.goal import Goal

__all__ = ["DONE_VERDICTS", "IN_ANOTHER_BIN", "IN_A_BIN", "IN_ITS_BIN", "LOST_VERDICTS", "UNKNOWN",
           "VERDICT_OF_LOCATION", "Oracle", "SimJudge", "check_goal", "lost_objects"]

#: Where an object ended, as ``report.json``'s ``verdict`` says it: phrases that cannot be read as
#: a bin's name (bins are called "left", "right", ... in scenarios).
IN_ITS_BIN, IN_ANOTHER_BIN = "in its bin", "in another bin"
IN_A_BIN = (IN_ITS_BIN, IN_ANOTHER_BIN)
VERDICT_OF_LOCATION = {"workspace": "on the table", "table": "out of the workspace", "fallen": "dropped",
                       "held": "in the hand", "removed": "removed"}
#: Verdicts of an object lost from the workspace (``report.json``'s ``objects_lost`` counts them).
LOST_VERDICTS = ("dropped", "out of the workspace")
#: Verdicts of an object that counts as done.
DONE_VERDICTS = (*IN_A_BIN, "removed")
#: What a report says where only an oracle could know (a real cell).
UNKNOWN = "unknown"
#: Largest distance from a judged point to the object the paper-sim protocol removes, m.
REMOVE_RADIUS = 0.04
#: Events that begin an operation (``behaviours.services.RunRecord`` counts them): the judge looks
#: where the objects are at each, to name the operation that moved one out of the workspace.
OPERATION_EVENTS = ("push", "lift_attempt", "removed")
#: Events that end a run: the judge's last look before the report.
END_EVENTS = ("goal_reached", "stopped")
#: Locations of an object lost from the workspace (on the table beyond it, or off the table).
LOST_LOCATIONS = ("table", "fallen")
#: Fields of an operation's event copied to the verdict of an object it moved out (where it was).
OPERATION_FIELDS = ("mode", "direction", "start", "distance", "position", "object_class")


class Oracle(Protocol):
    """Ground truth of a simulated world: ``ground_truth()`` lists states with ``name``, ``cls``,
    ``pose`` (4x4) and ``location`` (see :class:`robots.pybullet.cell.ObjectState`).  An oracle
    may also say which object's surface is at a point (``object_under(point) -> name | None``,
    :meth:`robots.pybullet.cell.SimCell.object_under`), which the paper-sim removal prefers."""

    def ground_truth(self) -> list: ...

    def remove_object(self, name: str) -> None: ...


class SimJudge:
    """Verdicts from an oracle's ground truth.

    Args:
        oracle: the simulator's (or the emulator's) ground truth.
        source: what the oracle is, for the report's ``judged_by``.
    """

    def __init__(self, oracle: Oracle, source: str = "the simulator's ground truth") -> None:
        self.oracle = oracle
        self.source = source
        self._operations = 0
        self._operation: dict | None = None  # the operation under way: what an object lost now is blamed on
        self._lost_by: dict[str, dict] = {}  # object name -> the operation during which it left the workspace
        self._lost_now: set[str] = set()  # the objects out of the workspace at the last look
        self._seen_at: dict[str, list[float]] = {}  # object name -> (x, y) at the last look, m

    def observe(self, event: dict) -> None:
        """Follow the run (a subscriber of the cell's event bus): at the start of every operation and
        at the run's end, see which objects left the workspace since the last look, and blame the
        operation in between -- the push that shoved one out, the lift that dropped or knocked one
        off (:meth:`object_accounting` names it in the verdict)."""
        kind = event["event"]
        if kind in OPERATION_EVENTS or kind in END_EVENTS:
            self._look()
        if kind in OPERATION_EVENTS:
            self._operations += 1
            self._operation = {"operation": self._operations, "event": kind, "t": event["t"],
                               **{k: event[k] for k in OPERATION_FIELDS if k in event}}

    def _look(self) -> None:
        states = self.oracle.ground_truth()
        lost = {s.name for s in states if s.location in LOST_LOCATIONS}
        for name in sorted(lost - self._lost_now):
            blamed = self._operation or {"operation": 0, "event": "settle"}
            self._lost_by[name] = {**blamed, "from": self._seen_at[name]} if name in self._seen_at else blamed
        self._lost_now = lost
        self._seen_at = {s.name: s.pose[:2, 3].round(4).tolist() for s in states if s.location != "removed"}

    def remove_object_at(self, point: np.ndarray) -> str | None:
        """Remove the object at ``point``; the paper-sim protocol's oracle.  The object whose surface
        is there where the oracle can say (a 15 cm carton lifted near its end has its centre far
        from the lift point), else the one whose centre is nearest, within REMOVE_RADIUS."""
        under = getattr(self.oracle, "object_under", None)
        name = under(np.asarray(point, float)) if under is not None else None
        if name is not None:
            self.oracle.remove_object(name)
            return name
        best, best_d = None, REMOVE_RADIUS
        for state in self.oracle.ground_truth():
            if state.location in ("removed", "fallen"):
                continue
            d = float(np.linalg.norm(state.pose[:3, 3] - point))
            if d < best_d:
                best, best_d = state.name, d
        if best is not None:
            self.oracle.remove_object(best)
        return best

    def object_accounting(self, bin_for: Callable[[str], str | None]) -> dict[str, dict]:
        """Where every object ended and whether it is where the sort rule (``bin_for(class)``) wants it.

        An object out of the workspace or dropped also says which operation moved it out
        (``moved_out_by``: its number in the run, its event -- ``push``, ``lift_attempt`` or
        ``removed`` -- and that event's ``t`` and where it acted, and ``from``: where the object was,
        (x, y) m, when that operation began, so that one still sliding off a pile when the run began
        and leaving the workspace far from the operation under way shows as such;
        ``{"operation": 0, "event": "settle"}`` for one that left before the first operation), as far
        as :meth:`observe` followed the run.
        """
        self._look()
        rows = {}
        for state in self.oracle.ground_truth():
            wanted = bin_for(state.cls)
            if state.location.startswith("bin:"):
                verdict = IN_ITS_BIN if state.location == f"bin:{wanted}" else IN_ANOTHER_BIN
            else:
                verdict = VERDICT_OF_LOCATION[state.location]
            rows[state.name] = {"class": state.cls, "location": state.location, "wanted_bin": wanted,
                                "verdict": verdict, "position": state.pose[:3, 3].round(4).tolist()}
            if state.location in LOST_LOCATIONS and state.name in self._lost_by:
                rows[state.name]["moved_out_by"] = self._lost_by[state.name]
        return rows


def check_goal(reached: dict | None, objects: dict[str, dict]) -> tuple[bool, str]:
    """Whether the goal the tree reported reached (``reached``, the run record's) holds in the
    judged ``objects``, and if not why: of the objects counting toward it (its classes), its count
    (all of them, at most as many as there are) must be in a bin, or removed (paper-sim).  An
    object dropped back on the table and lifted again counts once."""
    if reached is None:
        return False, ""
    goal = Goal(objects=reached.get("objects"), classes=reached.get("classes") or None)
    counted = [o for o in objects.values() if goal.counts(o["class"])]
    wanted = len(counted) if goal.objects is None else min(goal.objects, len(counted))
    missing = Counter(o["verdict"] for o in counted if o["verdict"] not in DONE_VERDICTS)
    if len(counted) - sum(missing.values()) >= wanted:
        return True, ""
    where = ", ".join(f"{n} {verdict}" for verdict, n in sorted(missing.items()))
    return False, f"the tree reported its goal ({reached['goal']}) reached, but of those objects {where}"


def lost_objects(objects: dict[str, dict]) -> list[dict]:
    """The judged ``objects`` lost from the workspace (:data:`LOST_VERDICTS`), each as ``{"object",
    "verdict", "moved_out_by"}`` (the operation that moved it out, None where the judge did not
    follow the run): what an evaluation's per-episode rows list."""
    return [{"object": name, "verdict": row["verdict"], "moved_out_by": row.get("moved_out_by")}
            for name, row in objects.items() if row["verdict"] in LOST_VERDICTS]
