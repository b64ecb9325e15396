"""The tree authors' reference (``pickcell reference``) is generated from the code (tests/docs/test_pages.py checks
that docs/tree-reference.md shows it)."""

from __future__ import annotations

from cell.cli import main
from cell.reference import reference


def test_the_reference_lists_blocks_keys_behaviours_services_and_ends():
    from behaviours.base import DATA_KEYS, DECISION_STATE
    from behaviours.perception import ScoreAffordance

    text = reference()
    assert "- `operation_tree(name: str, operate: Behaviour, goal_objects: int | None = None" in text
    for key in (*DATA_KEYS, *DECISION_STATE):
        assert f"| `{key}` |" in text
    assert ("| `ScoreAffordance()` (behaviours.perception) | `frame`, `failed_suction_spots` "
            "| `affordance`, `failed_suction_spots` |") in text
    assert ScoreAffordance.reads == ("frame", "failed_suction_spots")
    for field in ("`robot`", "`emit", "`record`", "`goal`", "`executor`", "`finished`", "goal_reached", "cell.stop(",
                  "pickcell.trees", "--allow-import", "working directory"):
        assert field in text, field


def test_pickcell_reference_prints_it(capsys):
    assert main(["reference"]) == 0
    assert capsys.readouterr().out == reference()
