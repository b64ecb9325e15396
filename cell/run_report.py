"""A run's report (``report.json``): what the run record counted, where every object ended, and
whether the run succeeded.

The run record (:class:`behaviours.services.RunRecord`) counts the run's events as they come
(operations, pushes, lifts, Φ, what was placed); this module assembles the report from it and
from what the cell is (its scenario, tree, policy, backend, clock).  Where the backend has a
judge (an oracle: the simulator, the emulator), the judge says where every object ended and
whether the goal the tree reported reached holds; elsewhere (a real cell) those counts are
"unknown" and success is the tree's word.  ``docs/getting-started.md`` lists the report's keys.

:meth:`cell.cell.Cell.report` (and ``Cell.object_accounting``, ``Cell.judge_goal``) is the way in;
the rules of what counts as picked, lost, sorted and successful live here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from behaviours.goal import Goal
from behaviours.services import RunRecord
from cell.judge import IN_A_BIN, IN_ITS_BIN, LOST_VERDICTS, UNKNOWN, SimJudge, check_goal
from cell.report import tree_pushes

__all__ = ["ReportedRun", "judge_goal", "object_accounting", "run_report"]

class ReportedRun(Protocol):
    """What a report is made from (a :class:`cell.cell.Cell` is one): the scenario and seed run,
    the protocol, the tree's root, the names of the policy, the affordance model and the backend,
    the judge (None without an oracle), the goal, the run record, the services (the sort rule's
    ``bin_for``, the grasp modes), the robot (its clock) and the wall time spent ticking (s)."""

    scenario: Any
    seed: int
    protocol: str
    root: Any
    policy_name: str
    affordance_name: str
    backend: str
    judge: SimJudge | None
    goal: Goal
    record: RunRecord
    services: Any
    robot: Any
    wall_seconds: float


def object_accounting(judge: SimJudge | None, bin_for: Callable[[str], str | None], scenario: Any,
                      seed: int) -> dict[str, dict]:
    """Where every object ended and whether it is where the sort rule (``bin_for(class)``) wants it:
    the judge's verdicts; without a judge (a real cell) every object of ``scenario`` (drawn from
    ``seed``) with location and verdict "unknown"."""
    if judge is not None:
        return judge.object_accounting(bin_for)
    return {spec.name: {"class": spec.cls, "location": UNKNOWN, "wanted_bin": bin_for(spec.cls),
                        "verdict": UNKNOWN, "position": None} for spec in scenario.object_specs(seed)}


def judge_goal(judge: SimJudge | None, record: RunRecord, objects: dict[str, dict]) -> tuple[bool, str]:
    """Whether the goal the tree reported reached (``record.reached``) holds in the judge's verdicts
    ``objects`` (:func:`cell.judge.check_goal`), and why not; without a judge the tree's word is all
    there is."""
    if judge is None:
        return record.reached is not None, ""
    return check_goal(record.reached, objects)


def run_report(run: ReportedRun) -> dict:
    """The report of ``run`` (see :meth:`cell.cell.Cell.report` for what its keys mean)."""
    record = run.record
    objects = object_accounting(run.judge, run.services.bin_for, run.scenario, run.seed)
    verdicts = [o["verdict"] for o in objects.values()]
    known = run.judge is not None
    success, judged = judge_goal(run.judge, record, objects)
    success = success and record.finished
    stop_reason = "" if success else (record.stop_reason or judged or "not finished (the run is still going)")
    clock_seconds = round(run.robot.clock.now(), 3)
    simulated = bool(getattr(run.robot.clock, "simulated", False))  # a host's clock without it: wall time
    modes = list(run.services.grasp_modes)
    return {
        "scenario": run.scenario.source,
        "scenario_name": run.scenario.name,
        "seed": run.seed,
        "protocol": run.protocol,
        "tree": run.scenario.tree if run.protocol != "paper-sim" else "paper_sim",
        "tree_pushes": tree_pushes(run.root),
        "policy": run.policy_name,
        "affordance": run.affordance_name,
        "backend": run.backend,
        "judged_by": run.judge.source if known else "the tree (a real cell has no oracle)",
        "goal": run.goal.describe(),
        "goal_reached": record.reached is not None,
        "sensor": run.scenario.cell.camera.sensor,
        "success": bool(success),
        "stop_reason": stop_reason,
        "operations": record.operations,
        "pushes": record.pushes,
        "lift_attempts": record.lift_attempts,
        "lifts_succeeded": record.lifts_succeeded,
        "lift_attempts_by_mode": {**dict.fromkeys(modes, 0), **record.lift_attempts_by_mode},
        "lifts_succeeded_by_mode": {**dict.fromkeys(modes, 0), **record.lifts_succeeded_by_mode},
        "objects_total": len(objects),
        "objects_picked": sum(v in IN_A_BIN for v in verdicts) if known else UNKNOWN,
        "objects_removed": verdicts.count("removed") if known else UNKNOWN,
        "objects_sorted_correctly": verdicts.count(IN_ITS_BIN) if known else UNKNOWN,
        "objects_lost": sum(v in LOST_VERDICTS for v in verdicts) if known else UNKNOWN,
        "objects": objects,
        "phi_history": list(record.phi_history),
        "clock": "simulated" if simulated else "robot (wall time)",
        "clock_seconds": clock_seconds,
        "sim_seconds": clock_seconds if simulated else None,
        "wall_seconds": round(run.wall_seconds, 3),
        "events": list(record.events),
    }
