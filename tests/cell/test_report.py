"""The run in words and marks: the tree and its policy, the clock, what followed each map, the Φ
plot's marks and ticks, why a lift came below the threshold."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pytest

from cell.recording import lift_below_threshold_reason
from cell.report import OUTCOME_MARKS, map_outcomes, phi_figure, run_times, tree_and_policy, tree_pushes
from cell.trees import build_tree


@pytest.mark.parametrize(("tree", "pushes"), [("static_pick_and_sort", False), ("active_pick_and_sort", True),
                                              ("sort_only_red", True)])
def test_a_tree_pushes_when_it_holds_a_push_behaviour(tree, pushes):
    assert tree_pushes(build_tree(tree)) is pushes
    assert tree_pushes(build_tree(tree, "paper-sim")), "the paper's protocol pushes whatever the tree named"


@pytest.mark.parametrize(("tree_pushes_", "policy", "words"), [
    (True, "dqn", "tree t, policy dqn"),
    (False, "dqn", "tree t, no pushes (policy dqn unused)"),
    (False, "none", "tree t, no pushes"),
    (True, "none", "tree t, no push policy"),
])
def test_the_summary_names_the_tree_and_whether_its_policy_is_used(tree_pushes_, policy, words):
    assert tree_and_policy({"tree": "t", "tree_pushes": tree_pushes_, "policy": policy}) == words


def test_the_times_name_the_clock():
    assert run_times({"clock": "simulated", "clock_seconds": 26.84, "sim_seconds": 26.84, "wall_seconds": 13.6}) == \
        "simulated 26.8 s, wall 13.6 s"
    assert run_times({"clock": "robot (wall time)", "clock_seconds": 7.4, "sim_seconds": None,
                      "wall_seconds": 6.3}) == "robot clock (wall time) 7.4 s, 6.3 s of it in the tree's ticks"


def e(name, **data):
    return {"t": 0.0, "event": name, **data}


EVENTS = [e("phi", phi=0.95), e("lift_attempt"), e("lift_succeeded"), e("lift_failed", reason="carry"),
          e("phi", phi=0.6), e("push"),
          e("phi", phi=0.9), e("lift_attempt"), e("lift_succeeded"), e("placed"),
          e("phi", phi=0.4), e("finger_grasp", score=0.8), e("lift_attempt", mode="fingers"),
          e("lift_succeeded", mode="fingers"), e("phi", phi=0.5), e("lift_attempt", mode="fingers"),
          e("lift_failed", mode="fingers"), e("phi", phi=0.97), e("removed"), e("phi", phi=0.2), e("pass_failed"),
          e("phi", phi=0.99), e("lift_attempt"), e("stopped")]
OUTCOMES = ["lift failed", "push", "lift succeeded", "finger lift succeeded", "finger lift failed", "removed",
            "no operation", "lift interrupted"]


def test_every_map_is_followed_by_what_the_tree_did():
    assert map_outcomes(EVENTS) == OUTCOMES


def test_the_phi_plot_marks_each_point_by_what_followed_on_whole_operation_ticks():
    phi = [ev["phi"] for ev in EVENTS if ev["event"] == "phi"]
    fig = phi_figure({"Φ": phi}, 0.85, "title", outcomes=map_outcomes(EVENTS))
    try:
        ax = fig.axes[0]
        marked = {c.get_gid(): c.get_offsets().data.tolist() for c in ax.collections}
        assert set(marked) == set(OUTCOMES) and set(marked) <= set(OUTCOME_MARKS)
        for outcome, points in marked.items():
            assert points == [[i + 1, phi[i]] for i, o in enumerate(OUTCOMES) if o == outcome], outcome
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert {f"then {o}" for o in OUTCOMES} <= set(legend)
        ticks = [t for t in ax.get_xticks() if 1 <= t <= len(phi)]
        assert ticks and all(float(t).is_integer() for t in ticks), ticks
    finally:
        plt.close(fig)


def test_outcomes_must_match_the_one_series():
    with pytest.raises(ValueError, match="one outcome per point"):
        phi_figure({"Φ": [0.5, 0.6]}, 0.85, outcomes=["push"])


@pytest.mark.parametrize(("args", "reason"), [
    (("fingers", True, True, 3, 0, 0.81), "the fingers instead of the cup (grasp score 0.81)"),
    ((None, False, True, 3, 0), "this tree never pushes"),
    ((None, True, False, 3, 0), "no push policy"),
    ((None, True, True, 3, 3), "3 pushes since the last lift (the cap)"),
    ((None, True, True, None, 7), "the tree lifts anyway (its own rule)"),
])
def test_a_lift_below_the_threshold_says_why(args, reason):
    assert lift_below_threshold_reason(*args) == f"Phi below the threshold: {reason}"
