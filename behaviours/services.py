"""What the behaviours of a cell share: the devices, the skills, the models and the run's record.

A :class:`CellServices` is put on the blackboard under :data:`SERVICES_KEY` by whoever builds the
cell (``cell.Cell``) before the tree's ``setup()``; behaviours read it there, never import it from a
global.  :class:`RunRecord` holds the counters and the event log the report is made from.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robots.interface import RGBDFrame, Robot
from robots.layout import CellLayout
from skills.grasp import GraspSkill
from skills.motion import ArmMotions
from skills.perception.phi import PhiConfig
from skills.policy.policies import PushPolicy
from skills.push import PushSkill

#: Blackboard key of the :class:`CellServices`.
SERVICES_KEY = "/cell/services"

AffordanceModel = Callable[[RGBDFrame], np.ndarray]
EventHook = Callable[[dict], None]


@dataclass
class RunRecord:
    """Counters and events of one run (what ``report.json`` is made from).

    Attributes:
        operations: pushes + lift attempts (+ removals in the paper-sim protocol).
        pushes, lift_attempts, lifts_succeeded: counts.
        placed: object classes placed, per bin name (the hand's view: what it released where).
        pushes_since_lift: pushes made since the last lift attempt.
        bin_stacks: per bin, the height (m) stacked so far at each of its places
            (:func:`skills.grasp.bin_slots`).
        consecutive_failed_lifts: failed lifts in a row at the same place.
        last_failed_lift: world point (3,) of the last failed lift, or None.
        phi_history: Φ of every evaluated map, in order.
        events: dicts with at least ``t`` (clock seconds) and ``event``.
        finished: True once the workspace is empty (or the protocol's goal is reached).
        stop_reason: why the run stopped early ("" while running or when finished).
    """

    operations: int = 0
    pushes: int = 0
    lift_attempts: int = 0
    lifts_succeeded: int = 0
    placed: dict[str, list[str]] = field(default_factory=dict)
    pushes_since_lift: int = 0
    bin_stacks: dict[str, list[float]] = field(default_factory=dict)
    consecutive_failed_lifts: int = 0
    last_failed_lift: np.ndarray | None = None
    phi_history: list[float] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    finished: bool = False
    stop_reason: str = ""
    hooks: list[EventHook] = field(default_factory=list, repr=False)

    def emit(self, t: float, event: str, **data: Any) -> None:
        """Record an event and pass it to the host's hooks."""
        entry = {"t": round(float(t), 4), "event": event, **data}
        self.events.append(entry)
        for hook in self.hooks:
            hook(entry)


@dataclass
class CellServices:
    """Devices, skills, models and settings used by the behaviours of one cell.

    Attributes:
        robot: the devices.
        layout: table, workspace and bins.
        motions, grasp, push: the skills.
        affordance: maps an RGB-D frame to a [0, 1] suction affordance map (H x W).
        affordance_name: its name for reports ("analytic", "convnet").
        phi: the Φ metric's weights and threshold.
        policy: the push policy, or None for static affordance (never push).
        sort_rule: object class -> bin name; the "default" key catches the other classes.
        max_operations: the operations budget of the run.
        max_failed_lifts: consecutive failed lifts at the same object that end the run.
        max_pushes_before_lift: after this many pushes in a row the cell lifts whatever Φ says
            (exploration that does not raise Φ is given up); None: push until Φ passes.
        same_object_radius: lifts within this distance (m) count as "at the same object".
        rng: the run's random generator (policies).
        remove_object_at: the paper-sim protocol's oracle removing the object at a world point
            (evaluation only; None on hardware).
        record: the run's counters and events.
    """

    robot: Robot
    layout: CellLayout
    motions: ArmMotions
    grasp: GraspSkill
    push: PushSkill
    affordance: AffordanceModel
    affordance_name: str
    phi: PhiConfig
    policy: PushPolicy | None
    sort_rule: dict[str, str]
    max_operations: int = 60
    max_failed_lifts: int = 3
    max_pushes_before_lift: int | None = None
    same_object_radius: float = 0.03
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    remove_object_at: Callable[[np.ndarray], str | None] | None = None
    record: RunRecord = field(default_factory=RunRecord)

    def bin_for(self, cls: str | None) -> str:
        """The bin an object of class ``cls`` goes to (the rule's "default" for unknown classes)."""
        if cls is not None and cls in self.sort_rule:
            return self.sort_rule[cls]
        return self.sort_rule.get("default", self.layout.bins[0].name)

    def emit(self, event: str, **data: Any) -> None:
        self.record.emit(self.robot.clock.now(), event, **data)
