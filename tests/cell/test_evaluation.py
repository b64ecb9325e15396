"""``pickcell eval``: the paper's metrics, the summary files, and results independent of the workers."""

from __future__ import annotations

import json
from pathlib import Path

from cell.evaluation import evaluate, phi_increments, plan_episodes, summarise

SUMMARY_KEYS = {"policy", "episodes", "success_rate", "operations_per_test", "phi_increment_per_push",
                "objects_per_test", "suction_success_rate", "objects_lost_per_test", "objects_lost_by", "endings"}


def test_phi_increment_pairs_each_push_with_the_next_map():
    events = [{"event": "phi", "phi": 0.5}, {"event": "push"}, {"event": "phi", "phi": 0.6},
              {"event": "removed"}, {"event": "phi", "phi": 0.9}, {"event": "push"}]  # the last push: no map after
    assert phi_increments(events) == [0.1]


def test_summary_pools_lifts_and_pushes_over_the_tests():
    rows = [{"policy": "dqn", "success": True, "operations": 10, "phi_increments": [0.1, -0.02], "lift_attempts": 4,
             "lifts_succeeded": 3, "lift_attempts_by_mode": {"suction": 4}, "lifts_succeeded_by_mode": {"suction": 3},
             "objects_picked": 3, "objects_removed": 0, "pushes": 6, "wall_seconds": 1.0, "stop_reason": "",
             "objects_lost": 0, "lost": []},
            {"policy": "dqn", "success": False, "operations": 20, "phi_increments": [0.04], "lift_attempts": 6,
             "lifts_succeeded": 6, "lift_attempts_by_mode": {"suction": 6}, "lifts_succeeded_by_mode": {"suction": 6},
             "objects_picked": 5, "objects_removed": 0, "pushes": 14, "wall_seconds": 1.0,
             "stop_reason": "operations budget of 20 spent", "objects_lost": 0, "lost": []}]
    row = summarise(rows)
    assert SUMMARY_KEYS <= set(row)
    assert row["success_rate"] == 0.5 and row["operations_per_test"] == 15.0
    assert row["objects_per_test"] == 4.0, "distinct objects carried away, not lifts (one was lifted twice)"
    assert row["phi_increment_per_push"] == 0.04 and row["suction_success_rate"] == 0.9


def test_eval_writes_the_summary_and_does_not_depend_on_the_workers(run_command, tmp_path: Path, two_boxes: Path,
                                                                    capsys):
    assert run_command("eval", two_boxes, "--policy", "random", "--policy", "static", "--episodes", 2,
                       "--protocol", "paper-sim", "--seed", 5, "--out", tmp_path / "out", "--workers", 2) == 0
    table = capsys.readouterr().out
    assert "Random operation (2)" in table and "Static affordance (2)" in table and "Test success rate" in table
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["protocol"] == "paper-sim" and [r["policy"] for r in summary["rows"]] == ["random", "static"]
    for row in summary["rows"]:
        assert SUMMARY_KEYS <= set(row) and row["episodes"] == 2
    assert summary["rows"][0]["success_rate"] == 1.0 and summary["rows"][0]["objects_per_test"] == 2.0
    assert (tmp_path / "out" / "phi.png").stat().st_size > 0

    episodes = json.loads((tmp_path / "out" / "episodes.json").read_text())
    in_process = evaluate(plan_episodes([two_boxes], ["random", "none"], 2, 5, "paper-sim", False), workers=1,
                          show_progress=False)
    assert [(r["policy"], r["seed"]) for r in episodes] == [("random", 5), ("random", 6), ("static", 5), ("static", 6)]
    assert [_without_wall(r) for r in episodes] == [_without_wall(r) for r in in_process]


def _without_wall(row: dict) -> dict:
    return {key: value for key, value in row.items() if key != "wall_seconds"}


def test_eval_decides_at_the_resolution_asked_and_refuses_one_the_files_cannot_take(run_command, tmp_path: Path,
                                                                                   two_boxes: Path, capsys):
    def evaluate_at(resolution: str) -> int:
        return run_command("eval", two_boxes, "--policy", "static", "--episodes", 1, "--protocol", "paper-sim",
                           "--out", tmp_path / "out", "--resolution", resolution)

    assert evaluate_at("160x120") == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["resolution"] == [160, 120] and summary["rows"][0]["success_rate"] == 1.0
    capsys.readouterr()
    assert evaluate_at("320x200") == 2
    assert "two_boxes.yaml: decision resolution 320x200 has another aspect ratio" in capsys.readouterr().err
