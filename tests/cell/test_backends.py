"""The cell on its backends: sim and ur-emulated (the real ur-rtde client against the PyBullet-backed
loopback emulator, each on its own 127.0.0.x), faults on the emulated arm, and the ur backend's
settings (which fail before anything connects)."""

from __future__ import annotations

import faulthandler
import json
import sys
import time

import numpy as np
import py_trees
import pytest

from cell.backends import build_backend
from cell.cell import Cell
from cell.commands.run import summary
from cell.errors import ScenarioError, UserError
from cell.scenario import parse_scenario
from robots.guarded import GuardedArm, WorkspaceBox
from robots.interface import JointTrajectory, MotionStatus
from skills.kinematics import Kinematics

pytest.importorskip("rtde_control")

#: Seconds after which a hanging test kills the test process (ur-rtde holds the GIL while it waits,
#: so only a C-level watchdog can end a hang).
HANG_LIMIT = 120.0
RED = {"name": "r", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.04], "position": [0.46, 0.05]}
BLUE = {"name": "b", "shape": "cylinder", "class": "blue", "size": [0.05, 0.05, 0.05], "position": [0.57, -0.08]}


@pytest.fixture(autouse=True)
def hang_guard():
    faulthandler.dump_traceback_later(HANG_LIMIT, exit=True, file=sys.stderr)
    yield
    faulthandler.cancel_dump_traceback_later()


def scene(objects=(RED, BLUE), backend=None, **extra):
    data = {"name": "backend scene", "tree": "static_pick_and_sort", "seed": 3, "policy": "none",
            "sort": {"red": "left", "blue": "right"}, "objects": list(objects),
            "limits": {"max_sim_seconds": 60}, **extra}
    if backend is not None:
        data["backend"] = backend
    return parse_scenario(data, "<backend scene>")


def run_until(cell: Cell, condition, limit: float) -> None:
    """Tick until ``condition(cell)`` or the run ends; fails after ``limit`` wall seconds."""
    start = time.monotonic()
    while not cell.done and not condition(cell):
        assert time.monotonic() - start < limit, f"still running after {limit} s"
        cell.tick()


def vacuum_output_on(cell: Cell) -> bool:
    bits = cell.parts.emulator.state()["digital_outputs"]
    return cell.robot.hand.io_map.vacuum_valve.logical(bits)


def test_the_same_tree_object_sorts_on_sim_and_on_the_emulated_ur_through_the_real_client(new_cell):
    scenario = scene()
    tree = None
    reports = {}
    for kind in ("sim", "ur-emulated"):
        with new_cell.from_scenario(scenario, backend=kind, tree=tree) as cell:
            if tree is None:
                tree = cell.root
            assert cell.root is tree
            reports[kind] = cell.run()
            if kind == "ur-emulated":
                assert cell.robot.name.startswith("ur-emulated@127.0.0.")
                state = cell.parts.emulator.state()
    assert state["commands_seen"].get("11", 0) > 100, state["commands_seen"]  # servoJ through ur-rtde's script
    assert not state["errors"], state["errors"]
    for kind, report in reports.items():
        assert report["backend"] == kind
        assert report["success"], (kind, report["stop_reason"])
        assert report["objects_sorted_correctly"] == 2, (kind, report["objects"])
    assert reports["ur-emulated"]["judged_by"].startswith("the emulator's oracle")
    assert reports["sim"]["judged_by"] == "the simulator's ground truth"


def test_a_protective_stop_mid_lift_aborts_the_lift_with_the_vacuum_off_and_stops_the_run(new_cell):
    with new_cell.from_scenario(scene(objects=(RED,)), backend="ur-emulated") as cell:
        hand = cell.robot.hand
        run_until(cell, lambda c: hand.vacuum_sealed(), 30.0)  # sealed on the object
        run_until(cell, lambda c: np.abs(c.robot.arm.joint_velocities()).max() > 0.05, 10.0)  # lifting
        assert not cell.done
        cell.parts.emulator.protective_stop("injected by the test")
        injected = time.monotonic()
        run_until(cell, lambda c: False, 5.0)
        elapsed = time.monotonic() - injected
        report = cell.report()
        vacuum = vacuum_output_on(cell)
        state = cell.parts.emulator.state()
    assert "protective stop" in report["stop_reason"], report["stop_reason"]
    assert elapsed < 2.0
    assert not vacuum, "the vacuum valve is still open after the aborted lift"
    assert state["safety_mode"] == 3  # PROTECTIVE_STOP, not unlocked by anyone
    names = [e["event"] for e in report["events"]]
    assert "lift_failed" in names or "step_failed" in names, names
    assert not report["success"]


def test_a_dropped_connection_stops_the_run_cleanly_within_a_second(new_cell):
    cell = new_cell.from_scenario(scene(objects=(RED,)), backend="ur-emulated")
    try:
        run_until(cell, lambda c: np.abs(c.robot.arm.joint_velocities()).max() > 0.05, 30.0)  # first motion
        cell.parts.emulator.drop_connections()
        dropped = time.monotonic()
        run_until(cell, lambda c: False, 5.0)
        stopped = time.monotonic() - dropped
        reason = cell.report()["stop_reason"]
    finally:
        t = time.monotonic()
        cell.close()
        closed = time.monotonic() - t
    assert stopped < 1.0, f"the run stopped {stopped:.2f} s after the drop"
    assert "dropped" in reason, reason
    assert closed < 5.0


def test_guarded_arm_refuses_a_trajectory_leaving_the_workspace_box_or_too_fast(simulation):
    parts = build_backend(scene(objects=(RED,)))
    try:
        arm = parts.robot.arm
        q0 = arm.joint_positions()
        kin = Kinematics()
        p0 = kin.fk(q0)[:3, 3]
        box = WorkspaceBox(p0 - 0.05, p0 + 0.05)
        guarded = GuardedArm(arm, kin.fk, box, np.full(6, 1.0))
        t = np.linspace(0.0, 1.0, 11)
        far = q0 + np.array([0.6, 0, 0, 0, 0, 0])
        out = JointTrajectory(t, q0 + np.outer(t, far - q0), np.tile((far - q0), (11, 1)) * 0.6)
        handle = guarded.follow(out)
        assert handle.status is MotionStatus.FAILED and "workspace box" in handle.message, handle.message
        fast = JointTrajectory(t, q0 + np.outer(t, far - q0) * 0.01, np.tile([2.0, 0, 0, 0, 0, 0], (11, 1)))
        handle = guarded.follow(fast)
        assert handle.status is MotionStatus.FAILED and "speed limit" in handle.message, handle.message
        still = JointTrajectory(t, np.tile(q0, (11, 1)), np.zeros((11, 6)))
        assert guarded.follow(still).status is MotionStatus.RUNNING  # inside: the wrapped arm's motion
    finally:
        parts.closer()


GOOD = {"host": "192.0.2.10", "workspace_box": {"min": [0.1, -0.6, 0.0], "max": [0.8, 0.6, 0.7]},
        "camera_serial": "123456789", "calibration": "calibration.json"}


@pytest.mark.parametrize(("change", "message"), [
    ({"host": None}, "backend.settings.host: missing (required)"),
    ({"workspace_box": None}, "backend.settings.workspace_box: missing (required)"),
    ({"workspace_box": {"min": [0, 0, 0], "max": [0, 1, 1]}}, "is not below max"),
    ({"workspace_box": {"min": [0, 0, 0]}}, "backend.settings.workspace_box.max: missing (required)"),
    ({"io_map": {"vacuum_valve": 1, "rod_valve": 1}}, "share output bit 1"),
    ({"io_map": {"pump": 3}}, "unknown signal 'pump'"),
    ({"frequency": 5000}, "backend.settings.frequency: expected a number in [10, 1000] Hz, got 5000"),
    ({"limits": {"velocity_scale": 2}}, "backend.settings.limits.velocity_scale: expected a number in [0.001, 1]"),
    ({"speed": 1}, "backend.settings.speed: unknown key"),
    ({"calibration": "missing.json"}, "backend.settings.calibration: no file 'missing.json'"),
    ({"camera_serial": None}, "backend.settings.camera_serial: missing (required)"),
])
def test_ur_settings_fail_with_the_key_when_the_file_is_read(tmp_path, change, message):
    (tmp_path / "calibration.json").write_text(json.dumps({"world_T_camera": np.eye(4).tolist()}))
    settings = {k: v for k, v in {**GOOD, **change}.items() if v is not None}
    with pytest.raises(ScenarioError) as caught:
        parse_scenario({"name": "real", "tree": "static_pick_and_sort", "objects": [RED], "sort": {"red": "left"},
                        "backend": {"kind": "ur", "settings": settings}}, "<real>", folder=tmp_path)
    assert any(message in problem for problem in caught.value.problems), caught.value.problems


def test_a_calibration_file_that_cannot_be_read_fails_the_build_with_the_key(tmp_path):
    (tmp_path / "calibration.json").write_text("not: [a matrix")
    scenario = parse_scenario({"name": "real", "tree": "static_pick_and_sort", "objects": [RED],
                               "sort": {"red": "left"}, "backend": {"kind": "ur", "settings": GOOD}},
                              "<real>", folder=tmp_path)
    with pytest.raises(UserError, match=r"<real>: backend\.settings\.calibration: .*cannot read"):
        build_backend(scenario)


def test_a_real_cell_report_says_unknown_where_only_an_oracle_knows(new_cell):
    parts = build_backend(scene(objects=(RED,)))
    parts.judge = None  # the same robot, judged as a real cell is: by nobody
    with new_cell(scene(objects=(RED,)), parts=parts) as cell:
        report = cell.report()
    assert report["objects_sorted_correctly"] == report["objects_lost"] == report["objects_picked"] == "unknown"
    assert report["objects"]["r"]["verdict"] == "unknown"
    assert report["judged_by"].startswith("the tree")
    assert set(report) >= {"objects_total", "objects_removed", "success", "stop_reason", "sim_seconds"}


def test_the_emulated_ur_says_what_it_starts_and_its_report_names_the_wall_clock(new_cell, capsys):
    with new_cell.from_scenario(scene(objects=(RED,)), backend="ur-emulated") as cell:
        err = capsys.readouterr().err
        for _ in range(5):
            cell.tick()
        report = cell.report()
    lines = err.splitlines()
    assert lines[0].startswith("ur-emulated: starting the emulated UR controller on 127.0.0."), err
    assert "connecting the ur-rtde client to 127.0.0." in lines[1] and "ur-rtde client connected" in lines[2], err
    assert report["clock"] == "robot (wall time)" and report["sim_seconds"] is None
    assert report["clock_seconds"] >= 5 * 0.008, "five control periods at least"
    assert "robot clock (wall time)" in summary(report) and "simulated" not in summary(report)


def test_gui_on_the_emulated_ur_is_refused_before_starting_anything():
    with pytest.raises(UserError, match="ur-emulated backend has none"):
        build_backend(scene().with_overrides(backend="ur-emulated"), gui=True)


def test_a_contact_force_above_the_limit_raises_a_protective_stop_that_ends_the_run(new_cell):
    # 5 N: the cup pressing on the object is already too much
    with new_cell.from_scenario(scene(objects=(RED,)), backend="ur-emulated",
                                backend_settings={"force_limit": 5.0}) as cell:
        report = cell.run()
        events = cell.parts.emulator.state()["events"]
    assert "protective stop" in report["stop_reason"], report["stop_reason"]
    assert any("PROTECTIVE STOP: contact force" in e and "above the limit of 5 N" in e for e in events), events
    assert not report["success"]


class BrokenSetup(py_trees.behaviour.Behaviour):
    def setup(self, **kwargs):
        raise RuntimeError("broken setup")

    def update(self):
        return py_trees.common.Status.SUCCESS


def test_a_failed_cell_build_closes_the_emulator_it_started(new_cell):
    from robots.ur.emulator.remote import free_loopback_host

    host = free_loopback_host()
    with pytest.raises(RuntimeError, match="broken setup"):  # fails after the backend is built
        new_cell.from_scenario(scene(objects=(RED,)), backend="ur-emulated", backend_settings={"host": host},
                               tree=BrokenSetup("x"))
    probe = build_backend(scene(objects=(RED,)).with_overrides(backend="ur-emulated", backend_settings={"host": host}))
    # the address is free again
    probe.closer()


def test_emulate_ur_with_a_scenario_serves_the_dashboard_over_its_simulated_cell(emulate_ur_until_asked):
    out = emulate_ur_until_asked(["--scenario", "scenarios/demo.yaml", "--host", "127.0.0.1", "--rtde-port", "0",
                                  "--dashboard-port", "0", "--script-port", "0", "--secondary-port", "0",
                                  "--gripper-port", "0"], start_limit=20.0)
    assert "world: the simulated cell of scenarios/demo.yaml (6 objects" in out, out
