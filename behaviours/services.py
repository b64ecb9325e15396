"""What the behaviours of a cell share: the devices, the skills, the models, the goal, the events.

A :class:`CellServices` is handed to every behaviour by the tree's ``setup(services=...)``
(``cell.Cell`` does it); behaviours keep it, never read it from a global.  Its ``namespace`` is the
blackboard namespace of the cell's data (``/cell_N``), one per cell, so several cells can live in
one process.

Behaviours report what happened as *events* (``services.emit("push", ...)``); they never write the
run's counters.  The :class:`RunRecord` is the first subscriber of the :class:`EventBus` and counts
the events into what ``report.json`` is made from; a host's hooks (``Cell.on_event``) come after
it, so a hook sees the record already updated.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from behaviours.goal import Goal
from robots.interface import RGBDFrame, Robot
from robots.layout import CellLayout
from skills.executor import Executor, InlineExecutor
from skills.grasp import GraspSkill
from skills.grasp_modes import GraspMode
from skills.motion import ArmMotions
from skills.perception.phi import PhiConfig
from skills.policy.policies import PushPolicy
from skills.push import PushSkill

AffordanceModel = Callable[[RGBDFrame], np.ndarray]
#: The mode a lift event is counted under when it names none (the cell's own behaviours always do).
UNSPECIFIED_MODE = "unspecified"
EventHook = Callable[[dict], None]


class EventBus:
    """Sends each event (a dict with ``t`` in clock seconds, ``event`` and its data) to every
    subscriber, in the order they subscribed."""

    def __init__(self) -> None:
        self.subscribers: list[EventHook] = []

    def subscribe(self, hook: EventHook) -> None:
        self.subscribers.append(hook)

    def emit(self, t: float, event: str, **data: Any) -> dict:
        entry = {"t": round(float(t), 4), "event": event, **data}
        for hook in self.subscribers:
            hook(entry)
        return entry


@dataclass
class RunRecord:
    """Counters and events of one run, counted from the events (what ``report.json`` is made from).

    Events counted (:meth:`observe`): ``push`` and ``lift_attempt`` (an operation each),
    ``removed`` (an operation; a lift when it names an object), ``lift_succeeded``, ``placed``
    (``bin``, ``object_class``), ``phi`` (``phi``), ``goal_reached`` (the run is finished),
    ``stopped`` (``reason``: the run ended early).  Lift events carry their grasp ``mode``
    (``skills.grasp_modes``); the counts per mode are kept too.

    Attributes:
        operations: pushes + lift attempts (+ removals in the paper-sim protocol).
        pushes, lift_attempts, lifts_succeeded: counts.
        lift_attempts_by_mode, lifts_succeeded_by_mode: the same, per grasp mode (only the modes
            that made an attempt).
        placed: object classes placed, per bin name (the hand's view: what it released where).
        removed: names of the objects removed (paper-sim protocol).
        phi_history: Φ of every evaluated map, in order.
        events: every event, in order (dicts with at least ``t`` and ``event``).
        finished: True once the tree reached its goal (``goal_reached`` was sent).
        reached: the ``goal_reached`` event (None before).
        stop_reason: why the run stopped early ("" while running or when finished).
    """

    operations: int = 0
    pushes: int = 0
    lift_attempts: int = 0
    lifts_succeeded: int = 0
    lift_attempts_by_mode: dict[str, int] = field(default_factory=dict)
    lifts_succeeded_by_mode: dict[str, int] = field(default_factory=dict)
    placed: dict[str, list[str]] = field(default_factory=dict)
    removed: list[str] = field(default_factory=list)
    phi_history: list[float] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    finished: bool = False
    reached: dict | None = None
    stop_reason: str = ""

    def observe(self, entry: dict) -> None:
        """Count one event (the record's subscription to the cell's :class:`EventBus`)."""
        self.events.append(entry)
        kind = entry["event"]
        if kind == "push":
            self.operations += 1
            self.pushes += 1
        elif kind == "lift_attempt":
            self.operations += 1
            self.lift_attempts += 1
            _count(self.lift_attempts_by_mode, entry.get("mode", UNSPECIFIED_MODE))
        elif kind == "lift_succeeded":
            self.lifts_succeeded += 1
            _count(self.lifts_succeeded_by_mode, entry.get("mode", UNSPECIFIED_MODE))
        elif kind == "removed":
            self.operations += 1
            if entry.get("object") is not None:
                self.lifts_succeeded += 1
                self.removed.append(entry["object"])
        elif kind == "placed":
            self.placed.setdefault(entry["bin"], []).append(entry["object_class"])
        elif kind == "phi":
            self.phi_history.append(entry["phi"])
        elif kind == "goal_reached":
            self.finished = True
            self.reached = entry
        elif kind == "stopped":
            self.stop_reason = self.stop_reason or entry.get("reason") or "stopped"

    def achieved(self, goal: Goal) -> int:
        """Objects counting toward ``goal`` placed in a bin or removed so far."""
        placed = sum(goal.counts(cls) for classes in self.placed.values() for cls in classes)
        return placed + (len(self.removed) if goal.classes is None else 0)


def _count(counts: dict[str, int], key: str) -> None:
    counts[key] = counts.get(key, 0) + 1


@dataclass
class CellServices:
    """Devices, skills, models and settings used by the behaviours of one cell.

    Attributes:
        robot: the devices.
        layout: table, workspace and bins.
        motions, grasp, push: the skills.
        grasp_modes: the cell's instance of every registered grasp mode, by name (``skills.grasp_modes``).
        affordance: maps an RGB-D frame to a [0, 1] suction affordance map (H x W).
        affordance_name: its name for reports ("analytic", "convnet").
        phi: the Φ metric's weights and threshold.
        policy: the push policy, or None for static affordance (never push).
        sort_rule: object class -> bin name; the "default" key catches the other classes.
        namespace: the blackboard namespace of this cell's keys (``behaviours.base``), e.g. "/cell_1".
        goal: what done means (:class:`behaviours.goal.Goal`).
        max_operations: the operations budget of the run.
        max_failed_lifts: consecutive failed lifts at the same object that end the run.
        max_pushes_before_lift: after this many pushes in a row the cell lifts whatever Φ says
            (exploration that does not raise Φ is given up); None: push until Φ passes.
        same_object_radius: lifts within this distance (m) count as "at the same object".
        rng: the run's random generator (policies).
        remove_object_at: the paper-sim protocol's oracle removing the object at a world point
            (evaluation only; None on hardware).
        record: the run's counters and events (subscribed to ``events``).
        events: where behaviours send their events (:meth:`emit`).
        executor: where the behaviours' heavy work runs (``skills.executor``): inline in
            simulation (the default), on worker threads on hardware so the tick never blocks.
    """

    robot: Robot
    layout: CellLayout
    motions: ArmMotions
    grasp: GraspSkill
    push: PushSkill
    grasp_modes: Mapping[str, GraspMode]
    affordance: AffordanceModel
    affordance_name: str
    phi: PhiConfig
    policy: PushPolicy | None
    sort_rule: dict[str, str]
    namespace: str = "/cell"
    goal: Goal = field(default_factory=Goal)
    max_operations: int = 60
    max_failed_lifts: int = 3
    max_pushes_before_lift: int | None = None
    same_object_radius: float = 0.03
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    remove_object_at: Callable[[np.ndarray], str | None] | None = None
    record: RunRecord = field(default_factory=RunRecord)
    events: EventBus = field(default_factory=EventBus)
    executor: Executor = field(default_factory=InlineExecutor)

    def __post_init__(self) -> None:
        self.events.subscribe(self.record.observe)

    def bin_for(self, cls: str | None) -> str:
        """The bin an object of class ``cls`` goes to (the rule's "default" for unknown classes)."""
        if cls is not None and cls in self.sort_rule:
            return self.sort_rule[cls]
        return self.sort_rule.get("default", self.layout.bins[0].name)

    def emit(self, event: str, **data: Any) -> dict:
        """Send an event stamped with the clock's time (s) to the record and the host's hooks."""
        return self.events.emit(self.robot.clock.now(), event, **data)
