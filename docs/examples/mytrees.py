"""A tree of your own: sort only the blue objects and leave the others on the table.

Name it in a scenario file as ``tree: mytrees:sort_only_blue`` (this file beside the scenario) and
run with ``--allow-import``; see docs/writing-trees.md.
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


def sort_only_blue(goal_objects: int | None = None) -> Behaviour:
    """The active pipeline on blue objects only; done when no blue object is left in the workspace."""
    return operation_tree("sort blue only", lift_or_push(), goal_objects,
                          judgement=judge(KeepOnlyClass("blue")), goal=Goal(classes=("blue",)))
