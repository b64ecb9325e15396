"""Example of a custom tree: sort only the objects of one class and leave the others on the table.

Use it from a scenario file with::

    tree: sort_only_red

(pickcell's ``pyproject.toml`` installs it as an entry point of group ``pickcell.trees``), or, as
any module's factory, ``tree: cell.examples.one_class:sort_only_red`` with ``--allow-import``.

How it is made: one small behaviour written here, a goal, and the building blocks of :mod:`cell.trees`.

- :class:`KeepOnlyClass` runs after the affordance map is computed and zeroes it wherever the
  image does not show the wanted colour, so Φ, the lift point and the pushes all concern that class.
- ``goal=Goal(classes=(cls,))`` says what done means: every object of that class in a bin.  The
  stock end of a pass (:func:`cell.trees.finished`) then checks that no object of the class is left
  in the workspace (instead of "the workspace is empty"), sends ``goal_reached``, and the report's
  ``success`` is judged on those objects only.  A scenario's ``goal:`` (or
  ``Cell.from_scenario(..., goal=...)``) overrides it, e.g. ``goal: {objects: 2, classes: [red]}``.

Everything else — guards, observation, Φ, pushes, the composite grasp, sorting into the bin of the
scenario's sort rule — is the stock active pipeline.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.common import Status

from behaviours.base import AFFORDANCE, FRAME, CellBehaviour
from behaviours.goal import Goal
from behaviours.perception import class_pixels
from cell.trees import judge, lift_or_push, operation_tree


class KeepOnlyClass(CellBehaviour):
    """Zero the affordance map outside the pixels of class ``cls``."""

    reads = (FRAME, AFFORDANCE)
    writes = (AFFORDANCE,)

    def __init__(self, cls: str) -> None:
        super().__init__(f"KeepOnly({cls})")
        self.cls = cls

    def update(self) -> Status:
        keep = class_pixels(self.read(FRAME), self.services.layout, (self.cls,))
        self.write(AFFORDANCE, self.read(AFFORDANCE) * keep)
        self.feedback_message = f"{int(keep.sum())} {self.cls} pixels"
        return Status.SUCCESS


def sort_only(cls: str, goal_objects: int | None = None) -> Behaviour:
    """The active pipeline restricted to objects of class ``cls``; done when none is left."""
    return operation_tree(f"sort {cls} only", lift_or_push(), goal_objects, judgement=judge(KeepOnlyClass(cls)),
                          goal=Goal(classes=(cls,)))


def sort_only_red(goal_objects: int | None = None) -> Behaviour:
    """``tree: sort_only_red`` (or ``cell.examples.one_class:sort_only_red`` with ``--allow-import``)."""
    return sort_only("red", goal_objects)
