"""What "done" means for a run: a :class:`Goal` (how many objects, of which classes).

A run is finished when its tree says the goal is reached: the building block
``cell.trees.finished`` succeeds and the ``goal_reached`` event is sent (by
:class:`behaviours.guards.GoalReached` once the arm is parked, after
:class:`behaviours.guards.ObjectsPlaced` when the count is reached, or after the tree's own "done"
behaviour, by default :class:`behaviours.perception.WorkspaceEmpty`: none of the goal's classes left
in the workspace; :class:`behaviours.guards.EnoughObjects` is the count and the event at once, for
trees of one's own).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class Goal:
    """What a run has to achieve.

    Attributes:
        objects: how many objects of ``classes`` must be placed in a bin (removed, under the
            paper-sim protocol); None: all of them, i.e. the run is done when none is left in the
            workspace.
        classes: the object classes that count (None: every class).
    """

    objects: int | None = None
    classes: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.objects is not None and (isinstance(self.objects, bool) or not isinstance(self.objects, int)
                                         or self.objects < 1):
            raise ValueError(f"goal objects must be a positive whole number, not {self.objects!r}")
        if self.classes is not None:
            classes = (self.classes,) if isinstance(self.classes, str) else tuple(self.classes)
            if not classes or not all(isinstance(c, str) and c for c in classes):
                raise ValueError(f"goal classes must be a non-empty list of class names, not {self.classes!r}")
            object.__setattr__(self, "classes", classes)

    @classmethod
    def from_value(cls, value: Goal | Mapping | object | None) -> Goal | None:
        """A Goal from a Goal, a mapping with ``objects`` and/or ``classes`` (a scenario's
        ``goal:``), any object with those two attributes, or None (no goal given)."""
        if value is None or isinstance(value, Goal):
            return value
        if isinstance(value, Mapping):
            unknown = set(value) - {"objects", "classes"}
            if unknown:
                raise ValueError(f"goal: unknown key(s) {sorted(unknown)} (objects, classes)")
            return cls(objects=value.get("objects"), classes=value.get("classes"))
        if hasattr(value, "objects") and hasattr(value, "classes"):
            return cls(objects=value.objects, classes=value.classes)
        raise ValueError(f"goal must be a mapping with objects and/or classes, not {type(value).__name__}")

    def counts(self, cls: str | None) -> bool:
        """Whether an object of class ``cls`` counts toward the goal (unknown classes count only
        when the goal names no class)."""
        return self.classes is None or cls in self.classes

    def describe(self) -> str:
        """The goal in words, e.g. "every object", "3 blue/green objects"."""
        what = "/".join(self.classes) + " " if self.classes else ""
        if self.objects is None:
            return f"every {what}object"
        return f"{self.objects} {what}object" + ("s" if self.objects != 1 else "")
