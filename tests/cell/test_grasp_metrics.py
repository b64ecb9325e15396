"""Lifts per grasp mode in the run record, and the push-grasp benchmark metrics of the summary."""

from __future__ import annotations

from behaviours.services import RunRecord
from cell.evaluation import format_table, grasp_metrics, summarise


def test_lifts_are_counted_per_mode_from_the_events():
    record = RunRecord()
    for event in [{"event": "lift_attempt", "mode": "suction"}, {"event": "lift_failed", "mode": "suction"},
                  {"event": "push"}, {"event": "lift_attempt", "mode": "fingers"},
                  {"event": "lift_succeeded", "mode": "fingers"}, {"event": "lift_attempt", "mode": "suction"},
                  {"event": "lift_succeeded", "mode": "suction"}]:
        record.observe(event)
    assert record.lift_attempts_by_mode == {"suction": 2, "fingers": 1}
    assert record.lifts_succeeded_by_mode == {"suction": 1, "fingers": 1}
    assert (record.lift_attempts, record.lifts_succeeded, record.operations) == (3, 2, 4)


def row(picked, total, operations, attempts, succeeded, success=False):
    return {"policy": "dqn", "success": success, "operations": operations, "phi_increments": [], "pushes": 0,
            "lift_attempts": sum(attempts.values()), "lifts_succeeded": sum(succeeded.values()),
            "lift_attempts_by_mode": attempts, "lifts_succeeded_by_mode": succeeded, "objects_total": total,
            "objects_picked": picked, "objects_removed": 0, "wall_seconds": 1.0, "stop_reason": "" if success else
            f"{operations} pushes in a row and no lift point", "objects_lost": 0, "lost": []}


ROWS = [row(3, 3, 6, {"suction": 2, "fingers": 2}, {"suction": 1, "fingers": 2}, success=True),
        row(1, 4, 10, {"suction": 4, "fingers": 0}, {"suction": 1, "fingers": 0})]


def test_completion_grasp_success_per_mode_and_action_efficiency():
    metrics = grasp_metrics(ROWS)
    assert metrics["completion_rate"] == 0.5, "one test of two put every object in a bin"
    assert metrics["grasp_success_rate"] == 0.5, "4 of 8 lifts, both modes"
    assert metrics["grasp_success_rate_by_mode"] == {"suction": round(2 / 6, 4), "fingers": 1.0}
    assert metrics["suction_success_rate"] == round(2 / 6, 4), "the suction mode alone"
    assert metrics["action_efficiency"] == round(4 / 16, 4), "objects picked / operations, pooled"


def test_a_mode_never_tried_has_no_rate():
    only_suction = [{**ROWS[1], "lift_attempts_by_mode": {"suction": 4}, "lifts_succeeded_by_mode": {"suction": 1}}]
    metrics = grasp_metrics(only_suction)
    assert metrics["grasp_success_rate_by_mode"] == {"suction": 0.25, "fingers": None}
    assert metrics["grasp_success_rate"] == 0.25


def test_the_summary_and_the_table_show_the_new_metrics():
    summary = summarise(ROWS)
    for key in ("completion_rate", "grasp_success_rate", "grasp_success_rate_by_mode", "action_efficiency",
                "suction_success_rate"):
        assert key in summary
    table = format_table("paper-real", [summary])
    header, _, line = table.splitlines()[1:4]
    assert "Completion" in header and "Grasp success (suction / fingers)" in header and "Objects / operation" in header
    assert "50.0%" in line and "50.0% (33% / 100%)" in line and "0.25" in line


def test_the_summary_says_what_lost_each_object_and_how_the_tests_ended():
    pushed = {"object": "a", "verdict": "out of the workspace", "moved_out_by": {"event": "push"}}
    knocked = {"object": "b", "verdict": "out of the workspace",
               "moved_out_by": {"event": "lift_attempt", "mode": "suction"}}
    fell = {"object": "c", "verdict": "dropped", "moved_out_by": None}
    rows = [{**ROWS[0], "objects_lost": 2, "lost": [pushed, knocked]},
            {**ROWS[1], "objects_lost": 1, "lost": [fell]},
            {**ROWS[1], "operations": 12, "stop_reason": "12 pushes in a row and no lift point"},
            {**ROWS[1], "objects_lost": "unknown", "lost": "unknown"}]
    summary = summarise(rows)
    assert summary["objects_lost_per_test"] == 1.0, "3 lost over the 3 tests whose backend can tell"
    assert summary["objects_lost_by"] == {"push": 1, "suction lift": 1, "dropped": 1}
    assert summary["endings"] == {"N pushes in a row and no lift point": 3, "success": 1}
    assert summarise([ROWS[1] | {"objects_lost": "unknown", "lost": "unknown"}])["objects_lost_per_test"] is None
