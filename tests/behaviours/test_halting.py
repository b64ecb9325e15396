"""Interrupting the pick-and-place at every tick leaves the arm still and the hand in its
documented state (``behaviours/lifting.py``): vacuum kept while an object is held, vented
otherwise; fingers and rod holding where they stopped.

One cell runs the operation; at every tick where a step behaviour is running, the process forks and
the child interrupts the tree (py_trees' ``stop(INVALID)`` as a pre-empting parent does, or
``Cell.stop``, on alternate ticks), runs the clock on and reports what it found, while the parent
goes on to the next tick.  ``VacuumOn`` ends in the tick that starts it (it is never running between ticks), so it
is the one grasp behaviour not interrupted here; the vacuum it switches on is checked at
``CheckSeal``.
"""

from __future__ import annotations

import functools
import os
import select
import signal

import numpy as np
import pytest
from py_trees.common import Status

from behaviours.base import StepBehaviour
from cell.cell import Cell
from cell.scenario import Scenario, parse_scenario

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="the interrupt sweep forks the process")

BOX = {"name": "box", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, 0.0]}
# two touching boxes: the static tree lifts at the junction, the seal fails, the lift is aborted
PAIR = [{"name": "a", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, -0.025]},
        {"name": "b", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, 0.025]}]
#: Seconds the clock runs after the interrupt before the arm must be still (a stop takes ~0.2 s).
SETTLE = 0.6
STILL = 0.02  # rad/s
CHILD_TIMEOUT = 30.0  # s of wall time for one check
#: How far the rod may move after the interrupt while the fingers grip the object sealed to it, m.
ROD_SETTLE_GRIPPED = 0.002


def sweep_scenario(objects) -> Scenario:
    data = {"name": "interrupt sweep", "tree": "static_pick_and_sort", "policy": "none",
            "sort": {"red": "left", "default": "right"}, "objects": objects}
    return parse_scenario(data, "<interrupt sweep>")


def interrupt_and_check(cell: Cell, by_cell_stop: bool = False) -> str:
    """Interrupt the tree now (py_trees' stop, or ``Cell.stop``) and let the clock run; "" when the
    arm and hand end as documented."""
    hand, arm, clock = cell.robot.hand, cell.robot.arm, cell.robot.clock
    gripping = hand.holding()  # fingers closed on an object keep their grip force: the width may settle
    held = hand.vacuum_sealed() or gripping
    vacuum = hand.vacuum_on()
    problems = []
    if by_cell_stop:
        cell.stop("interrupt sweep")
        if not (cell.done and cell.report()["stop_reason"] == "interrupt sweep"):
            problems.append("Cell.stop did not end the run with its reason")
    else:
        cell.root.stop(Status.INVALID)
    if any(b.status is not Status.INVALID for b in cell.root.iterate()):
        problems.append("a behaviour is not INVALID after the interrupt")
    if hand.vacuum_on() != (vacuum and held):
        problems.append(f"vacuum {'on' if hand.vacuum_on() else 'off'} (was {vacuum}, held {held})")
    steps = round(SETTLE / cell.robot.control_period)
    for _ in range(steps):
        clock.advance(cell.robot.control_period)
    rod, width = hand.rod_extension(), hand.finger_width()
    for _ in range(5):
        clock.advance(cell.robot.control_period)
    speed = float(np.abs(arm.joint_velocities()).max())
    if speed > STILL:
        problems.append(f"arm at {speed:.3f} rad/s {SETTLE} s after the interrupt")
    # fingers gripping an object position it (and the cup sealed to it) as their force settles: the
    # rod may then follow it by up to ROD_SETTLE_GRIPPED, as the finger width may settle
    rod_allowed = ROD_SETTLE_GRIPPED if gripping else 1e-3
    if abs(hand.rod_extension() - rod) > rod_allowed or (not gripping and abs(hand.finger_width() - width) > 1e-3):
        problems.append(f"rod {rod:.4f} -> {hand.rod_extension():.4f} m or fingers {width:.4f} -> "
                        f"{hand.finger_width():.4f} m: still moving")
    if (vacuum or gripping) and held and not (hand.vacuum_sealed() or hand.holding()):
        problems.append("the held object was dropped")
    return "; ".join(problems)


def in_child(check, cell: Cell) -> str:
    """Run ``check(cell)`` in a forked copy of this process; its result (or error) as text."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: check, report, leave without running the parent's clean-up
        os.close(read)
        try:
            message = check(cell)
        except BaseException as exc:  # noqa: BLE001 - every failure is reported to the parent
            message = f"error: {exc!r}"
        os.write(write, (message or "ok").encode())
        os._exit(0)
    os.close(write)
    with os.fdopen(read, "rb") as pipe:
        ready, _, _ = select.select([pipe], [], [], CHILD_TIMEOUT)
        message = pipe.read().decode() if ready else f"the check took more than {CHILD_TIMEOUT} s"
    if not ready:
        os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    return "" if message == "ok" else message or "the child died"


def sweep(new_cell, objects) -> tuple[dict[str, int], list[str]]:
    """Interrupt the first operation of a cell at every tick; (interrupts per behaviour, problems)."""
    cell = new_cell(sweep_scenario(objects))
    interrupted: dict[str, int] = {}
    problems = []
    try:
        for _ in range(2000):
            cell.tick()
            if cell.root.status is not Status.RUNNING:
                break
            running = [b for b in cell.root.iterate() if isinstance(b, StepBehaviour) and b.status is Status.RUNNING]
            if not running:
                continue
            name = running[0].name
            interrupted[name] = interrupted.get(name, 0) + 1
            by_cell_stop = sum(interrupted.values()) % 2 == 0  # every other tick through Cell.stop
            problem = in_child(functools.partial(interrupt_and_check, by_cell_stop=by_cell_stop), cell)
            if problem:
                problems.append(f"t {cell.robot.clock.now():.2f} s in {name}: {problem}")
    finally:
        cell.close()
    return interrupted, problems


def test_interrupting_a_pick_and_place_at_every_tick(new_cell):
    interrupted, problems = sweep(new_cell, [BOX])
    assert not problems, "\n".join(problems)
    for name in ("MoveToObservePose", "MoveToLiftPoint", "ExtendSuction", "Lift", "MoveToBin", "Release"):
        assert interrupted.get(name, 0) >= 1, f"{name} was never interrupted: {interrupted}"
    assert sum(interrupted.values()) > 100


def test_interrupting_a_failed_lift_at_every_tick(new_cell):
    interrupted, problems = sweep(new_cell, PAIR)
    assert not problems, "\n".join(problems)
    assert interrupted.get("CheckSeal", 0) >= 5, f"the seal check was not interrupted while waiting: {interrupted}"
    assert interrupted.get("AbortSuctionLift", 0) >= 1, interrupted
