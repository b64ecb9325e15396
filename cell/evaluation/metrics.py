"""The numbers of an evaluation: the paper's metrics and the push-grasp benchmarks', pooled over
the episode rows of a policy."""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Sequence

import numpy as np

from cell.judge import UNKNOWN
from skills.grasp_modes import grasp_mode_names


def _rate(succeeded: int, attempts: int) -> float | None:
    return round(succeeded / attempts, 4) if attempts else None


def grasp_metrics(rows: Sequence[dict]) -> dict:
    """The push-grasp benchmark metrics of a policy's episode rows, pooled over the tests:
    ``completion_rate``, ``grasp_success_rate`` (and ``..._by_mode``), ``action_efficiency``,
    and the suction mode's ``suction_success_rate``."""
    attempts = dict.fromkeys(grasp_mode_names(), 0)
    succeeded = dict(attempts)
    for row in rows:
        for mode, n in row["lift_attempts_by_mode"].items():
            attempts[mode] = attempts.get(mode, 0) + n
        for mode, n in row["lifts_succeeded_by_mode"].items():
            succeeded[mode] = succeeded.get(mode, 0) + n
    picked = [row["objects_picked"] + row["objects_removed"] for row in rows]
    operations = sum(row["operations"] for row in rows)
    completed = [row["objects_total"] > 0 and p >= row["objects_total"] for row, p in zip(rows, picked, strict=True)
                 if "objects_total" in row]
    return {
        "completion_rate": _mean(completed) if completed else None,
        "grasp_success_rate": _rate(sum(succeeded.values()), sum(attempts.values())),
        "grasp_success_rate_by_mode": {mode: _rate(succeeded.get(mode, 0), n) for mode, n in attempts.items()},
        "suction_success_rate": _rate(succeeded.get("suction", 0), attempts.get("suction", 0)),
        "action_efficiency": round(sum(picked) / operations, 4) if operations else None,
        "lift_attempts_by_mode": attempts,
        "lifts_succeeded_by_mode": succeeded,
    }


def losses(rows: Sequence[dict]) -> dict:
    """The objects lost over a policy's tests: ``objects_lost_per_test`` (None where the backend has
    no ground truth to tell) and ``objects_lost_by``: how many what moved out -- ``push``,
    ``<mode> lift`` (a lift attempt: the lifted object or a neighbour it knocked), or the verdict where
    no operation did (e.g. ``dropped``)."""
    known = [row for row in rows if row["objects_lost"] != UNKNOWN]
    by: Counter[str] = Counter()
    for row in known:
        for lost in row["lost"]:
            moved = lost.get("moved_out_by") or {}
            event = moved.get("event")
            by[f"{moved.get('mode')} lift" if event == "lift_attempt" else event or lost["verdict"]] += 1
    return {"objects_lost_per_test": _mean(row["objects_lost"] for row in known) if known else None,
            "objects_lost_by": dict(by.most_common())}


def endings(rows: Sequence[dict]) -> dict[str, int]:
    """How a policy's tests ended: ``success``, or the stop reason with its numbers written N (so that
    "3 consecutive failed lifts" and "4 consecutive failed lifts" count as one), most frequent first."""
    counts = Counter("success" if row["success"] else re.sub(r"\d+(\.\d+)?", "N", row["stop_reason"] or "not reached")
                     for row in rows)
    return dict(counts.most_common())


def summarise(rows: Sequence[dict]) -> dict:
    """One policy's metrics over its episode rows (a row of ``summary.json``, plus a few counts)."""
    increments = [d for row in rows for d in row["phi_increments"]]
    grasps = grasp_metrics(rows)
    return {
        "policy": rows[0]["policy"],
        "episodes": len(rows),
        "success_rate": _mean(row["success"] for row in rows),
        "operations_per_test": _mean(row["operations"] for row in rows),
        "phi_increment_per_push": _mean(increments) if increments else None,
        "objects_per_test": _mean(row["objects_picked"] + row["objects_removed"] for row in rows),
        "suction_success_rate": grasps.pop("suction_success_rate"),
        **grasps,
        "pushes_per_test": _mean(row["pushes"] for row in rows),
        "lift_attempts_per_test": _mean(row["lift_attempts"] for row in rows),
        **losses(rows),
        "endings": endings(rows),
        "wall_seconds": round(sum(row["wall_seconds"] for row in rows), 1),
    }


def _mean(values: Iterable[float]) -> float:
    return round(float(np.mean([float(v) for v in values])), 4)


def mean_phi_by_operation(rows: Sequence[dict]) -> list[float]:
    """Mean Φ of the i-th evaluated map over the episodes that got that far, for each i."""
    longest = max(len(row["phi_history"]) for row in rows)
    return [float(np.mean([row["phi_history"][i] for row in rows if len(row["phi_history"]) > i]))
            for i in range(longest)]
