"""Holding and ending a run: stop from a hook and from another thread, pause and resume, the time
limit, the failed-pass limit, guards that wait for the operation, goals, two cells in one process."""

from __future__ import annotations

import threading

import numpy as np
import py_trees
import pytest
from py_trees.common import Status

from behaviours.goal import Goal
from cell.cell import MAX_FAILED_PASSES, Cell
from cell.commands.run import summary
from cell.errors import UserError
from cell.scenario import load_scenario, parse_scenario

STILL = 0.02  # rad/s


def scene(objects=None, **extra):
    data = {"name": "two objects", "tree": "static_pick_and_sort", "seed": 3, "policy": "none",
            "sort": {"red": "left", "blue": "right"},
            "objects": objects or [
                {"name": "r", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.45, 0.05]},
                {"name": "b", "shape": "cylinder", "class": "blue", "size": [0.05, 0.05, 0.05],
                 "position": [0.56, -0.07]}], **extra}
    return parse_scenario(data, "<two objects>")


def drive(cell: Cell, max_ticks: int = 5000) -> int:
    ticks = 0
    while not cell.done and ticks < max_ticks:
        cell.tick()
        ticks += 1
    return ticks


def assert_safe(cell: Cell) -> None:
    """Arm still; vacuum on only while something is held (the documented state after an interrupt)."""
    hand = cell.robot.hand
    assert np.abs(cell.robot.arm.joint_velocities()).max() < STILL
    if hand.vacuum_on():
        assert hand.vacuum_sealed() or hand.holding(), "vacuum left on with nothing held"
    assert all(b.status is Status.INVALID for b in cell.root.iterate()), "the tree was not halted"


def test_stop_from_an_event_hook_holds_the_lifted_object_and_ends_the_run(new_cell):
    with new_cell(scene()) as cell:
        seen = []
        cell.on_event(seen.append)
        cell.on_event(lambda e: cell.stop("operator in the cell") if e["event"] == "lift_succeeded" else None)
        drive(cell)
        assert cell.done and not cell.record.finished
        report = cell.report()
        assert not report["success"] and report["stop_reason"] == "operator in the cell"
        kinds = [e["event"] for e in seen]
        assert kinds[-2:] == ["lift_succeeded", "stopped"], kinds[-4:]
        assert_safe(cell)
        hand = cell.robot.hand
        assert hand.vacuum_on() and hand.vacuum_sealed(), "the object in the air is kept"
        assert cell.object_accounting()["r"]["location"] == "held"
        events, passes, now = len(cell.record.events), cell.passes, cell.robot.clock.now()
        for _ in range(20):  # ticks after the end: time runs, the tree does not
            cell.tick()
        assert len(cell.record.events) == events and cell.passes == passes
        assert cell.robot.clock.now() == pytest.approx(now + 20 * cell.robot.control_period)
        cell.stop("again")  # a run already over keeps its reason
        assert cell.report()["stop_reason"] == "operator in the cell"


def test_stop_from_another_thread(new_cell):
    with new_cell(scene()) as cell:
        started = threading.Event()
        cell.on_event(lambda e: started.set() if e["event"] == "lift_attempt" else None)
        stopper = threading.Thread(target=lambda: started.wait(30) and cell.stop("host shutdown"))
        stopper.start()
        drive(cell)
        stopper.join()
        report = cell.report()
        assert cell.done and report["stop_reason"] == "host shutdown" and not report["success"]
        assert [e["event"] for e in report["events"]].count("stopped") == 1
        assert report["objects_picked"] < 2
        assert_safe(cell)


def test_a_hook_hears_stopped_only_once_the_arm_is_still(new_cell):
    """Stopped from another thread 0.2 s into a carry (the arm near full speed): the clock runs until
    the arm is still, then ``stopped`` is sent; the hook reads the arm's speed when it hears it."""
    with new_cell(scene()) as cell:
        def speed() -> float:
            return float(np.abs(cell.robot.arm.joint_velocities()).max())

        heard: list[float] = []
        cell.on_event(lambda e: heard.append(speed()) if e["event"] == "stopped" else None)
        while not any(e["event"] == "lift_succeeded" for e in cell.record.events):
            cell.tick()
        for _ in range(10):  # 0.2 s into the carry
            cell.tick()
        moving = speed()
        stopper = threading.Thread(target=cell.stop, args=("operator",))
        stopper.start()
        stopper.join()
        drive(cell)  # the stop is served at the next tick
        assert moving > 0.5, f"the arm was not carrying fast when stopped ({moving:.2f} rad/s)"
        assert len(heard) == 1 and heard[0] <= 0.01, f"stopped heard with the arm at {heard} rad/s"
        assert cell.report()["stop_reason"] == "operator"
        assert_safe(cell)


def test_stop_between_ticks_acts_at_once(new_cell):
    with new_cell(scene()) as cell:
        for _ in range(400):
            cell.tick()
            if np.abs(cell.robot.arm.joint_velocities()).max() > 0.3:
                break
        assert np.abs(cell.robot.arm.joint_velocities()).max() > 0.3
        cell.stop()
        assert cell.done and cell.record.stop_reason == "stopped by the host"
        assert_safe(cell)


def test_pause_holds_the_arm_and_resume_finishes_the_run(new_cell):
    with new_cell(scene()) as cell:
        carrying = None
        for _ in range(2000):
            cell.tick()
            carrying = next((b for b in cell.root.iterate() if b.name == "MoveToBin" and b.status is Status.RUNNING),
                            None)
            if carrying is not None and np.abs(cell.robot.arm.joint_velocities()).max() > 0.3:
                break
        assert carrying is not None
        cell.pause()
        assert cell.paused and cell.record.events[-1]["event"] == "paused"
        t0, events = cell.robot.clock.now(), len(cell.record.events)
        for _ in range(50):
            cell.tick()
        assert cell.robot.clock.now() == pytest.approx(t0 + 50 * cell.robot.control_period), "the clock runs on"
        assert np.abs(cell.robot.arm.joint_velocities()).max() < STILL, "the arm is braked and held"
        assert carrying.status is Status.RUNNING and len(cell.record.events) == events and not cell.done
        assert cell.robot.hand.vacuum_sealed(), "the held object stays held"
        held_at = cell.robot.arm.joint_positions()
        for _ in range(10):
            cell.tick()
        assert np.abs(cell.robot.arm.joint_positions() - held_at).max() < 1e-3
        cell.resume()
        report = cell.run()
    kinds = [e["event"] for e in report["events"]]
    assert kinds.count("paused") == kinds.count("resumed") == 1
    assert report["success"], report["stop_reason"]
    assert report["objects_sorted_correctly"] == 2


def test_the_time_limit_halts_the_operation_under_way(new_cell):
    with new_cell(scene(limits={"max_sim_seconds": 3.0})) as cell:
        report = cell.run()
        assert not report["success"] and "simulated time limit of 3 s" in report["stop_reason"]
        assert report["sim_seconds"] < 3.0 + 1.0, "halted at the limit (plus the brake)"
        assert_safe(cell)


def test_failing_passes_end_the_run_after_the_limit(new_cell):
    with new_cell(scene()) as cell:
        cell.root = py_trees.behaviours.Failure(name="always fails")
        cell.tree = py_trees.trees.BehaviourTree(cell.root)
        for _ in range(MAX_FAILED_PASSES - 1):
            cell.tick()
        assert not cell.done
        cell.tick()
        assert cell.done
        reason = cell.report()["stop_reason"]
        assert f"failed {MAX_FAILED_PASSES} passes in a row" in reason and "always fails" in reason
        assert [e["event"] for e in cell.record.events].count("pass_failed") == MAX_FAILED_PASSES


def test_the_budget_is_checked_before_each_operation_not_during_one(new_cell):
    with new_cell(scene(limits={"max_operations": 1})) as cell:
        report = cell.run()
    kinds = [e["event"] for e in report["events"]]
    assert kinds.count("lift_attempt") == 1 and "budget of 1" in report["stop_reason"]
    assert kinds.index("placed") < kinds.index("stopped"), "the lift that spent the budget was finished"
    assert report["objects_picked"] == 1


def test_a_goal_ends_the_run_with_success(new_cell):
    with new_cell.from_scenario(scene(), goal=Goal(objects=1, classes=("blue",))) as cell:
        report = cell.run()
    assert report["success"] and report["stop_reason"] == ""
    assert report["goal"] == "1 blue object" and report["goal_reached"]
    reached = [e for e in report["events"] if e["event"] == "goal_reached"]
    assert len(reached) == 1 and reached[0]["achieved"] == 1
    assert report["objects"]["b"]["verdict"] == "in its bin"
    line = summary(report).splitlines()[0]
    assert "success: goal reached, 1 blue object" in line


def test_an_unfinished_report_says_why(new_cell):
    with new_cell(scene()) as cell:
        for _ in range(10):
            cell.tick()
        report = cell.report()
    assert not report["success"] and report["stop_reason"]


def test_two_cells_in_one_process_ticked_in_turn(new_cell):
    one = new_cell(scene())
    two = new_cell(scene(objects=[{"name": "x", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05],
                               "position": [0.5, 0.0]}], seed=7))
    try:
        assert one.namespace != two.namespace
        while not (one.done and two.done):
            for cell in (one, two):
                if not cell.done:
                    cell.tick()
        first, second = one.report(), two.report()
        assert first["success"] and second["success"]
        assert (first["objects_sorted_correctly"], second["objects_sorted_correctly"]) == (2, 1)
        assert [e["event"] for e in first["events"]].count("placed") == 2
        assert [e["event"] for e in second["events"]].count("placed") == 1
    finally:
        one.close()
        two.close()
    prefixes = (one.namespace + "/", two.namespace + "/")
    left = [k for k in py_trees.blackboard.Blackboard.storage if k.startswith(prefixes)]
    assert not left, f"closed cells left keys on the blackboard: {left}"


def test_a_cell_built_and_ticked_in_another_thread(new_cell):
    result = {}

    def host():
        with new_cell(scene()) as cell:
            result["report"] = cell.run()

    thread = threading.Thread(target=host)
    thread.start()
    thread.join(120)
    assert result["report"]["success"]


def test_sort_only_red_on_the_demo_reports_success(new_cell):
    scenario = load_scenario("scenarios/demo.yaml")
    scenario = type(scenario)(**{**scenario.__dict__, "tree": "sort_only_red"})
    with new_cell(scenario) as cell:
        report = cell.run()
    reds = [o for o in report["objects"].values() if o["class"] == "red"]
    assert report["success"], report["stop_reason"]
    assert report["goal"] == "every red object" and reds and all(o["verdict"] == "in its bin" for o in reds)
    others = [o for o in report["objects"].values() if o["class"] != "red"]
    assert others and all(o["location"] == "workspace" for o in others), "only the red objects are sorted"
    assert "success: goal reached, every red object" in summary(report)


def test_goals_from_values_and_their_errors():
    assert Goal.from_value(None) is None
    assert Goal.from_value({"objects": 3, "classes": ["blue", "green"]}) == Goal(3, ("blue", "green"))
    assert Goal.from_value({"classes": "red"}).describe() == "every red object"
    assert Goal(objects=1).describe() == "1 object" and Goal().describe() == "every object"
    for bad in ({"objects": 0}, {"objects": 2.5}, {"classes": []}, {"object": 3}, "three"):
        with pytest.raises(ValueError):
            Goal.from_value(bad)


def test_a_bad_goal_is_a_user_error_naming_the_scenario():
    with pytest.raises(UserError, match=r"<two objects>: goal.objects: expected a whole number in \[1, 1000\], got 0"):
        Cell.from_scenario(scene(), goal={"objects": 0})


def test_visitors_and_tick_handlers_added_to_the_tree_see_every_tick(new_cell):
    with new_cell(scene()) as cell:
        snapshot = py_trees.visitors.SnapshotVisitor()
        handled = []
        cell.tick()  # no visitors yet: ticked without py_trees' walk over the nodes
        cell.tree.visitors.append(snapshot)
        cell.tree.add_post_tick_handler(lambda tree: handled.append(tree.count))
        for _ in range(3):
            cell.tick()
        assert cell.tree.count == 4 and handled == [1, 2, 3]  # handlers run before the count goes up
        assert cell.root.id in snapshot.visited, "the visitor saw this tick's nodes"
        assert len(snapshot.visited) > 3
