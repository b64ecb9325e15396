"""A module of trees beside the scenario that names them: ``tree: mytrees:sort_only_blue``
(docs/examples/blue_only.yaml), run with ``--allow-import``; see docs/writing-trees.md."""

from __future__ import annotations

from py_trees.behaviour import Behaviour

from behaviours.goal import Goal
from cell.examples.one_class import KeepOnlyClass
from cell.trees import judge, lift_or_push, operation_tree


def sort_only_blue(goal_objects: int | None = None) -> Behaviour:
    """The active pipeline on blue objects only; done when no blue object is left in the workspace."""
    return operation_tree("sort blue only", lift_or_push(), goal_objects,
                          judgement=judge(KeepOnlyClass("blue")), goal=Goal(classes=("blue",)))
