"""Material for continuous work: the totes that refill the workspace, the bins that fill up, and the
simulated world's side of it (the conveyor, the operator).

A scenario's ``supply:`` section (:class:`cell.scenario.sections.SupplySection`; its keys are in
the key table of ``docs/scenarios.md``) says where new objects come from and how much a bin
holds.  On a real cell the totes come on a conveyor and an operator empties the bins and takes the
items the cell gave up on; the Line only hears of it (``Line.material_arrived``,
``Line.empty_bin``, ``Line.confirm_handoff``).  In simulation :class:`SimSupply` plays the
conveyor and the operator in the simulated world:

- a tote of ``tote`` objects drawn from a named set (:data:`OBJECT_SETS`; each object's class at
  random, or in proportion to what the stored orders still need: ``draw: orders``) arrives
  ``delay`` s after the cell asked for one because it is starved; if the workspace has no room for
  it (``max_on_table``), what is left there leaves with the old tote first.  With ``when: low`` a
  tote is also tipped in at once whenever fewer than ``low`` objects (or, with ``draw: orders``,
  none of a class the orders need) are left in the workspace after a placement, while the arm is
  over a bin (a station that stages the next source tote meanwhile): if there is no room for it,
  and the orders need what is not there, the old tote leaves with what is left first; the next
  operation waits until its objects have come to rest (at most ``SETTLE_S``), so that its frame shows
  them where they stay;
  with ``when: period``, every ``period`` s.  Objects are dropped over the workspace less 7.5 cm a
  side, and a tote the cell waits for counts as arrived once it had a second to settle;
- the operator takes a handed-off object out of the world (the one of its class nearest to where
  the cell gave up, within :data:`HANDOFF_RADIUS`), or an object left in the hand after an Abort.

Every object that leaves the world gets a *fate* (``shipped in bin A``, ``handed off``, ``returned
with tote 3``), so that a shift can account for every object it ever had.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cell.scenario.sections import SupplySection
from robots.objects import raise_clear, random_objects

#: Largest distance (m, table plane) from where the cell gave up to the object the operator takes.
HANDOFF_RADIUS = 0.10
#: Simulated seconds a dropped tote settles before the cell is told it arrived; also the longest a
#: tote tipped in at a placement holds the next operation (:meth:`SimSupply.settling`).
SETTLE_S = 1.0
#: A tote tipped in at a placement has settled once none of its objects moves faster than this, m/s,
#: FALL_S s after it was (its objects start at rest in the air; from the highest drop, 8 cm, they land
#: in 0.13 s).
SETTLED_SPEED, FALL_S = 0.05, 0.2
#: Margin (m) between the drop area and the workspace's edges.
DROP_MARGIN = 0.075


@dataclass(frozen=True)
class ObjectSet:
    """What a tote can hold: shapes, sides (m) and classes."""

    shapes: tuple[str, ...]
    size: tuple[float, float]
    classes: tuple[str, ...] = ("red", "green", "blue", "yellow")
    drop_height: tuple[float, float] = (0.02, 0.08)


#: The named sets (``supply.set``; :data:`cell.registry.SUPPLY_SETS` lists their names, a test keeps them equal).
OBJECT_SETS: dict[str, ObjectSet] = {
    "toy_blocks": ObjectSet(shapes=("box",), size=(0.04, 0.055)),
    "mixed": ObjectSet(shapes=("box", "cylinder", "prism"), size=(0.03, 0.07)),
}


@dataclass
class SimSupply:
    """The conveyor and the operator of a simulated cell (the simulator's ground truth acts for them).

    Args:
        settings: the scenario's supply section.
        sim: the simulated cell (:class:`robots.pybullet.cell.SimCell`): ``add_objects``,
            ``remove_object``, ``ground_truth``.
        layout: the cell layout (the drop area).
        rng: draws the totes.

    Attributes:
        fates: name -> where an object that left the world went.
        totes: totes delivered (the scene's own objects are tote 0).
        returned: objects that left with their tote.
    """

    settings: SupplySection
    sim: Any
    layout: Any
    rng: np.random.Generator
    fates: dict[str, str] = field(default_factory=dict)
    totes: int = 0
    _due: float | None = None  # clock s the next tote is dropped
    _settled_at: float | None = None  # clock s the dropped tote counts as arrived
    _last_period: float | None = None
    _needs: dict = field(default_factory=dict)
    _tipped: tuple[str, ...] = ()  # the objects of the tote tipped in at the last placement, still settling
    _tipped_at: float = 0.0  # clock s it was

    # -- the conveyor -------------------------------------------------------------------------------
    def request(self, now: float, needs: Mapping[str, int]) -> bool:
        """The cell is starved: the next tote comes after ``delay`` (``needs``: class -> objects the
        stored orders still need, for ``draw: orders``); if the workspace has no room for it, what is
        left there leaves with the old tote now.  False when a tote is on its way already or totes
        come on a period only."""
        if self.settings.when == "period" or self.on_its_way:
            return False
        left = [s for s in self.sim.ground_truth() if s.location == "workspace"]
        if len(left) + self.settings.tote > self.settings.max_on_table:
            self._return(left)
        self._due, self._needs = now + self.settings.delay, dict(needs)
        return True

    def after_placement(self, now: float, needs: Mapping[str, int]) -> bool:
        """The arm has just placed an object (it is over a bin): with ``when: low``, tip a tote in at
        once (clock ``now``, s) if fewer than ``low`` objects are left in the workspace, or (``draw:
        orders``) none of a class the stored orders need, as long as there is room for it.  True if
        one was; the cell then waits for it to settle (:meth:`settling`)."""
        if self.settings.when != "low" or self.on_its_way:
            return False
        left = [s for s in self.sim.ground_truth() if s.location == "workspace"]
        missing = self.settings.draw == "orders" and any(n > 0 and c not in {s.cls for s in left}
                                                          for c, n in needs.items())
        if len(left) >= self.settings.low and not missing:
            return False
        if len(left) + self.settings.tote > self.settings.max_on_table:
            if not missing:
                return False
            self._return(left)  # the orders need what is not there: the station swaps the source tote
        self._tipped, self._tipped_at = self._drop(needs), now
        return True

    def settling(self, now: float) -> bool:
        """Whether the tote tipped in at the last placement is still settling at clock ``now`` (s):
        within :data:`FALL_S` of the drop, or one of its objects moves faster than :data:`SETTLED_SPEED`;
        for at most :data:`SETTLE_S`.  A
        frame then would show them where they do not stay (the cup then reaches for a face that has
        moved on); on a real cell the conveyor's "material arrived" says the same."""
        since = now - self._tipped_at
        if self._tipped and (since >= SETTLE_S or (since >= FALL_S and self.sim.fastest_speed(self._tipped)
                                                   <= SETTLED_SPEED)):
            self._tipped = ()
        return bool(self._tipped)

    def _return(self, left: list) -> None:
        for state in left:
            self.sim.remove_object(state.name)
            self.fates[state.name] = f"returned with tote {self.totes}"

    def poll(self, now: float) -> bool:
        """Drop the tote that is due, and say whether a tote the cell waits for arrived (settled) now."""
        if self.settings.when == "period" and not self.on_its_way:
            if self._last_period is None:
                self._last_period = now
            if now - self._last_period >= self.settings.period:
                self._last_period = now
                if self.on_table() + self.settings.tote <= self.settings.max_on_table:
                    self._due = now
        if self._due is not None and now >= self._due:
            self._drop(self._needs)
            self._due, self._settled_at = None, now + SETTLE_S
        if self._settled_at is not None and now >= self._settled_at:
            self._settled_at = None
            return True
        return False

    @property
    def on_its_way(self) -> bool:
        return self._due is not None or self._settled_at is not None

    def on_table(self) -> int:
        return sum(state.location == "workspace" for state in self.sim.ground_truth())

    def _drop(self, needs: Mapping[str, int]) -> tuple[str, ...]:
        """Tip the next tote in (its classes drawn as ``needs`` says); the names of its objects."""
        self.totes += 1
        kind = OBJECT_SETS[self.settings.object_set]
        classes = tuple(c for c in kind.classes if c in self.settings.classes) or kind.classes
        wanted = [c for c, n in needs.items() if c in classes for _ in range(max(0, int(n)))]
        if self.settings.draw == "orders" and wanted:
            classes = tuple(wanted)  # drawn in proportion to what the orders still need
        lo, hi = self.layout.workspace_bounds(DROP_MARGIN)
        specs = random_objects(self.rng, self.settings.tote, tuple((lo + hi) / 2), tuple(hi - lo), kind.shapes,
                               classes, kind.size, kind.drop_height, prefix=f"tote{self.totes}_")
        self.sim.add_objects(raise_clear([], specs), settle=0.0)
        return tuple(spec.name for spec in specs)

    # -- the operator -------------------------------------------------------------------------------
    def take_handoff(self, position: list[float] | None, cls: str | None) -> str | None:
        """Take the handed-off object out of the world: the object of class ``cls`` (any, if None) in
        the workspace nearest ``position`` within :data:`HANDOFF_RADIUS`, else the workspace's object
        nearest it (where the cell gave up is where the trouble is).  Its name, or None when the
        workspace is empty."""
        candidates = [s for s in self.sim.ground_truth() if s.location in ("workspace", "table")]
        if position is None or not candidates:
            near = [s for s in candidates if s.location == "workspace" and (cls is None or s.cls == cls)]
        else:
            def distance(state) -> float:
                return float(np.linalg.norm(state.pose[:2, 3] - np.asarray(position, float)[:2]))
            near = sorted((s for s in candidates if distance(s) <= HANDOFF_RADIUS and (cls is None or s.cls == cls)),
                          key=distance) or sorted((s for s in candidates if s.location == "workspace"), key=distance)
        if not near:
            return None
        self.sim.remove_object(near[0].name)
        self.fates[near[0].name] = "handed off"
        return near[0].name

    def take_from_hand(self) -> str | None:
        """Take the object the suction cup holds (after an Abort) out of the world; its name or None."""
        held = next((s.name for s in self.sim.ground_truth() if s.location == "held"), None)
        if held is not None:
            self.sim.remove_object(held)
            self.fates[held] = "handed off (taken from the hand)"
        return held

