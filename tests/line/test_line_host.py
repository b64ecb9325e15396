"""The Line over a simulated cell, through the Python host API (the same methods the OPC UA adapter calls)."""

from __future__ import annotations

import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from behaviours.base import FAILED_LIFTS, LAST_FAILED_LIFT, PUSHES_SINCE_LIFT
from behaviours.lifting import ChooseGrasp
from cell.line.line import Line
from cell.line.orders import LineError, OrderState
from cell.line.states import TRANSITIONS, Command, State, UnitMode
from cell.scenario import load_scenario

pytestmark = pytest.mark.slow

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "line" / "toy_blocks.yaml"


@pytest.fixture
def line():
    made = Line(SCENARIO)
    yield made
    made.close()


def idle(line: Line) -> Line:
    line.reset()
    assert line.run_until(lambda x: x.state is State.IDLE, 10)
    return line


def where(line: Line) -> dict[str, tuple[str, str]]:
    """name -> (class, location) from the simulator's ground truth."""
    return {s.name: (s.cls, s.location) for s in line.cell.sim.ground_truth()}


def events(line: Line, kind: str) -> list[dict]:
    return [e for e in line.cell.record.events if e["event"] == kind]


def test_every_command_in_every_state_follows_the_table(line):
    """Each command is taken (to the table's state) or refused with BadInvalidState, changing nothing."""
    for state, command in itertools.product([s for s in State if s is not State.UNDEFINED], Command):
        line.state = state
        if (state, command) in TRANSITIONS:
            assert line.command(command) is TRANSITIONS[(state, command)], (state, command)
        else:
            with pytest.raises(LineError) as refused:
                line.command(command)
            assert refused.value.status == "BadInvalidState" and line.state is state, (state, command)
    line.state = State.IDLE
    with pytest.raises(LineError, match="unknown command"):
        line.command("Jump")
    line.set_unit_mode(UnitMode.MAINTENANCE)
    with pytest.raises(LineError, match="Produce mode only"):
        line.start()
    line.state = State.EXECUTE
    with pytest.raises(LineError) as refused:
        line.set_unit_mode(UnitMode.PRODUCE)
    assert refused.value.status == "BadInvalidState" and line.unit_mode is UnitMode.MAINTENANCE


def test_bad_orders_are_refused_and_change_nothing(line):
    line.store("o1", [("red", 1, "A")])
    for order_id, lines, match in (("o2", [("purple", 1, "A")], "unknown class"), ("o2", [("red", 0, "A")], "count"),
                                   ("o2", [("red", 1, "C")], "no bin 'C'"), ("o1", [("red", 1, "A")], "exists already"),
                                   ("", [("red", 1, "A")], "non-empty"), ("o2", [], "no lines")):
        with pytest.raises(LineError, match=match) as refused:
            line.store(order_id, lines)
        assert refused.value.status == "BadInvalidArgument"
    with pytest.raises(LineError) as refused:
        line.store_and_start("o3", [("red", 1, "A")])  # Stopped: no start from here
    assert refused.value.status == "BadInvalidState"
    with pytest.raises(LineError) as missing:
        line.cancel("nope")
    assert missing.value.status == "BadNotFound"
    with pytest.raises(LineError, match="no bin"):
        line.empty_bin("C")
    with pytest.raises(LineError) as none:
        line.confirm_handoff()
    assert none.value.status == "BadNotFound"
    assert [o["id"] for o in line.status().orders] == ["o1"]


def test_an_order_runs_from_start_to_complete_picking_only_what_it_needs(line):
    before = where(line)
    assert sorted(c for c, _ in before.values()).count("red") == 2
    idle(line)
    line.store("o1", [("blue", 1, "B"), ("red", 2, "A")])
    line.store("o2", [("green", 1, "A")])
    line.cancel("o2")  # stored, not run: Cancelled
    line.start()
    assert line.run_until(lambda x: x.state is State.COMPLETE, 120)
    order = line.order("o1").as_dict()
    assert order["state"] == "Completed" and [r["picked"] for r in order["lines"]] == [1, 2]
    assert line.order("o2").state is OrderState.CANCELLED
    status = line.status()
    counts = {c.name: c.count for c in status.processed}
    assert counts == {"red": 2, "green": 0, "blue": 1, "yellow": 0} and status.picks == 3
    after = where(line)
    assert sorted((c, loc) for c, loc in after.values() if loc.startswith("bin:")) == [
        ("blue", "bin:B"), ("red", "bin:A"), ("red", "bin:A")]
    left = sorted(c for c, loc in after.values() if loc == "workspace")
    assert left == ["blue", "green", "green", "yellow", "yellow"]  # the rest stays on the table
    assert {b.name: b.count for b in status.bins} == {"A": 2, "B": 1}
    modes = {b.mode_name for b in line.cell.root.iterate() if isinstance(b, ChooseGrasp)}
    assert modes == {"suction", "fingers"}  # the line's lifts are the grasp modes' (behaviours.lifting)
    assert {e["mode"] for e in events(line, "lift_succeeded")} <= modes


def test_hold_during_a_carry_drops_nothing_and_unhold_finishes_it(line):
    idle(line)
    line.store_and_start("o1", [("red", 1, "A")])
    assert line.run_until(lambda x: bool(events(x, "lift_succeeded")), 60)
    line.hold()
    assert line.run_until(lambda x: x.state is State.HELD, 2)
    held = [n for n, (_, loc) in where(line).items() if loc == "held"]
    assert len(held) == 1
    clock = line.cell.robot.clock.now()
    line.run_until(lambda x: False, 1.0)  # a second held: still in the hand, the arm still
    assert where(line)[held[0]][1] == "held"
    assert np.abs(line.cell.robot.arm.joint_velocities()).max() < 0.01
    assert line.cell.robot.clock.now() > clock + 0.9
    line.unhold()
    assert line.run_until(lambda x: x.state is State.COMPLETE, 30)
    assert where(line)[held[0]][1] == "bin:A" and not events(line, "lift_failed")


def test_stop_lets_the_carry_end_and_fails_the_order_and_abort_clear_reset_home_the_arm(line):
    idle(line)
    line.store_and_start("o1", [("red", 2, "A")])
    assert line.run_until(lambda x: bool(events(x, "lift_succeeded")), 60)
    line.stop()
    assert line.run_until(lambda x: x.state is State.STOPPED, 20)
    assert len(events(line, "placed")) == 1  # the object in the air reached its bin
    order = line.order("o1")
    assert order.state is OrderState.FAILED and order.reason == "stopped" and order.results[0].short == 1
    idle(line)
    line.store_and_start("o2", [("blue", 1, "B")])
    assert line.run_until(lambda x: bool(events(x, "lift_attempt")) and x.cell.pass_running
                          and np.abs(x.cell.robot.arm.joint_velocities()).max() > 0.3, 60)
    line.abort()
    assert line.run_until(lambda x: x.state is State.ABORTED, 3)
    assert np.abs(line.cell.robot.arm.joint_velocities()).max() <= 0.01
    assert line.order("o2").reason == "aborted"
    with pytest.raises(LineError):
        line.reset()
    line.clear()
    assert line.run_until(lambda x: x.state is State.STOPPED, 2)
    idle(line)
    home = np.asarray(load_scenario(SCENARIO).layout().home_joints)
    assert np.abs(line.cell.robot.arm.joint_positions() - home).max() < 0.01


def test_starved_suspends_and_a_tote_brings_it_back():
    scenario = load_scenario(SCENARIO)
    supply = replace(scenario.supply, when="starved", draw="random", max_on_table=8)
    line = Line(replace(scenario, supply=supply))  # a tote only when starved; the old one leaves first
    idle(line)
    line.store_and_start("o1", [("red", 3, "A")])  # two red on the table
    assert line.run_until(lambda x: x.state is State.SUSPENDED, 120)
    status = line.status()
    assert status.starved and status.stop_reason[1].startswith("starved") and status.picks == 2
    assert line.run_until(lambda x: x.state is State.COMPLETE, 240)
    kinds = [e["event"] for e in line.events()]
    assert "tote" in kinds and kinds.index("tote") < len(kinds) - 1 - kinds[::-1].index("state")
    states = [e["state"] for e in line.events() if e["event"] == "state"]
    assert states[-6:] == ["Suspending", "Suspended", "Unsuspending", "Execute", "Completing", "Complete"]
    assert list(line.supply.fates.values()).count("returned with tote 0") == 6
    line.close()


def test_a_full_bin_blocks_until_it_is_emptied():
    line = Line(SCENARIO, bin_capacity=1)
    try:
        idle(line)
        line.store_and_start("o1", [("red", 2, "A")])
        assert line.run_until(lambda x: x.state is State.SUSPENDED, 60)
        assert line.status().blocked and line.status().stop_reason[1].startswith("blocked")
        line.empty_bin("A")
        assert line.run_until(lambda x: x.state is State.COMPLETE, 60)
        assert list(line.supply.fates.values()).count("shipped in bin A") == 1
    finally:
        line.close()


def test_three_failed_lifts_hand_the_object_off_and_hold_until_the_operator_confirms(line):
    idle(line)
    red = next(s for s in line.cell.sim.ground_truth() if s.cls == "red")
    line.cell.blackboard.set(FAILED_LIFTS, 3)  # as if the cup had failed three times on it
    line.cell.blackboard.set(LAST_FAILED_LIFT, red.pose[:3, 3].copy())
    line.store_and_start("o1", [("red", 1, "A")])
    assert line.run_until(lambda x: x.state is State.HELD, 5)
    (handoff,) = line.status().handoffs
    assert handoff.reason == "3 consecutive failed lifts at the same object"
    with pytest.raises(LineError, match="confirm it first"):
        line.unhold()
    line.confirm_handoff(handoff.id)
    line.step()
    assert red.name not in [n for n, (_, loc) in where(line).items() if loc == "workspace"]
    assert line.supply.fates[red.name] == "handed off"
    line.unhold()
    assert line.run_until(lambda x: x.state is State.COMPLETE, 60)
    assert line.order("o1").results[0].picked == 1


def test_machspeed_spaces_the_operations(line):
    idle(line)
    line.set_speed(6.0)  # one operation every 10 s at most
    line.store_and_start("o1", [("red", 2, "A")])
    assert line.run_until(lambda x: x.state is State.COMPLETE, 60)
    starts = [e["t"] for e in events(line, "lift_attempt")]
    assert len(starts) == 2 and starts[1] - starts[0] >= 9.5
    with pytest.raises(LineError):
        line.set_speed(-1)


def test_a_run_the_tree_ends_is_handed_off_even_right_after_an_unhold(line):
    """A guard that stops the run (as the pushes-without-a-lift-point rule does) holds the line with a
    hand-off; the same stop in the first tick after Unhold holds it again instead of leaving the line
    in Execute over a cell that no longer runs."""
    from py_trees.common import Status

    from cell.line.tree import HandOffAfterFailedLifts

    guard = next(b for b in line.cell.root.iterate() if isinstance(b, HandOffAfterFailedLifts))
    stops = [2]

    def stopping_update():
        if stops[0] == 0:
            return Status.SUCCESS
        stops[0] -= 1
        guard.services.emit("stopped", reason="nothing the cup can seal on")
        return Status.FAILURE

    guard.update = stopping_update
    idle(line)
    line.cell.blackboard.set(PUSHES_SINCE_LIFT, 7)
    line.store_and_start("o1", [("red", 1, "A")])
    for _ in range(2):
        assert line.run_until(lambda x: x.state is State.HELD, 5)
        assert line.status().handoffs[0].reason == "the cell gave up: nothing the cup can seal on"
        line.confirm_handoff()
        line.unhold()
        line.step()
        assert line.cell.blackboard.get(PUSHES_SINCE_LIFT) == 0  # the operator changed the scene: a fresh look
    assert line.run_until(lambda x: x.state is State.COMPLETE, 30)


def test_the_line_runs_on_the_emulated_ur_through_the_real_client():
    """Any registered backend serves: on ``ur-emulated`` (the real ur-rtde client, the cell's clock the
    wall's) an order completes; the supply is the floor's (no simulated world to tip totes into) and
    no compute is charged (the clock is not simulated)."""
    pytest.importorskip("rtde_control")
    line = Line(SCENARIO, backend="ur-emulated", count_compute=True)
    try:
        assert line.cell.backend == "ur-emulated" and line.supply is None and line.executor is None
        idle(line)
        line.store_and_start("o1", [("red", 1, "A")])
        assert line.run_until(lambda x: x.state is State.COMPLETE, 90)
        assert line.order("o1").results[0].picked == 1 and line.status().bins[0].count == 1
    finally:
        assert line.close() < 0.01  # the arm is still
