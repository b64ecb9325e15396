"""The UR backend through the real ``ur-rtde`` client against the emulated controller (loopback only)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from robots.description import ARM_JOINTS
from robots.interface import JointTrajectory, MotionStatus, SuctionOutcome
from robots.ur.arm import URArm
from robots.ur.clock import WallClock
from robots.ur.connection import open_io, open_receive, release
from robots.ur.gripper import FingerState, RobotiqSocketGripper
from robots.ur.hand import URHand
from robots.ur.robot import UR_HAND

rtde_control = pytest.importorskip("rtde_control")

PERIOD = 1 / 125
GOAL = np.array([0.4, -0.3, 0.2, -0.1, 0.3, 0.1])


def smooth(q0, q1, duration=0.8, dt=0.02) -> JointTrajectory:
    t = np.arange(0.0, duration + dt / 2, dt)
    s = (1 - np.cos(np.pi * t / duration)) / 2
    sd = np.pi / (2 * duration) * np.sin(np.pi * t / duration)
    return JointTrajectory(t, q0 + s[:, None] * (q1 - q0), sd[:, None] * (q1 - q0))


def run(clock, handle, limit=3.0):
    """Advance the clock until ``handle`` ends; seconds it took."""
    t0 = time.monotonic()
    while not handle.done():
        assert time.monotonic() - t0 < limit, f"motion still {handle.status} after {limit} s"
        clock.advance(0.02)
    return time.monotonic() - t0


@pytest.fixture
def arm_on(emulator):
    arms = []

    def start(**kwargs):
        emu = emulator(**kwargs)
        clock = WallClock(PERIOD)
        arm = URArm(emu.host, clock)
        arms.append(arm)
        return emu, clock, arm

    yield start
    for arm in arms:
        arm.close()
        arm.clock.close()


def test_real_interfaces_connect_and_movej_reaches_the_target(emulator):
    emu = emulator()
    receive = open_receive(emu.host)
    control = rtde_control.RTDEControlInterface(emu.host)
    try:
        assert control.isProgramRunning()
        assert emu.state()["program"] == "rtde_control"
        assert control.moveJ(GOAL.tolist(), 1.5, 4.0)
        assert np.allclose(receive.getActualQ(), GOAL, atol=1e-6)
        assert np.allclose(emu.state()["q"], GOAL, atol=1e-6)
        assert emu.state()["commands_seen"].get("1") == 1
    finally:
        control.stopScript()
        release(control, True, "control")
        release(receive, True, "receive")


def test_streamed_servoj_trajectory_reaches_the_target(arm_on):
    emu, clock, arm = arm_on()
    assert arm.joint_names == ARM_JOINTS and arm.joint_positions().shape == (6,)
    handle = arm.follow(smooth(arm.joint_positions(), GOAL))
    run(clock, handle)
    assert handle.status is MotionStatus.SUCCEEDED, handle.message
    state = emu.state()
    assert np.allclose(state["q"], GOAL, atol=2e-3)
    assert state["commands_seen"].get("11", 0) >= 0.8 / PERIOD  # one servoJ per control period
    assert state["servo_gap_max"] < 0.1


def test_protective_stop_mid_motion_fails_the_handle_and_recovery_is_explicit(arm_on):
    emu, clock, arm = arm_on(holdoff=0.2)
    handle = arm.follow(smooth(arm.joint_positions(), GOAL))
    for _ in range(15):
        clock.advance(0.02)
    assert handle.status is MotionStatus.RUNNING
    emu.protective_stop("test: collision")
    run(clock, handle, limit=1.0)
    assert handle.status is MotionStatus.FAILED and "protective stop" in handle.message
    stopped_at = np.array(emu.state()["q"])
    assert not np.allclose(stopped_at, GOAL, atol=1e-2)
    again = arm.follow(smooth(arm.joint_positions(), GOAL))  # nothing recovers by itself
    assert again.status is MotionStatus.FAILED
    time.sleep(0.25)
    arm.recover_protective_stop()
    handle = arm.follow(smooth(arm.joint_positions(), GOAL))
    run(clock, handle)
    assert handle.status is MotionStatus.SUCCEEDED, handle.message


def test_emergency_stop_fails_the_handle(arm_on):
    emu, clock, arm = arm_on()
    handle = arm.follow(smooth(arm.joint_positions(), GOAL))
    clock.advance(0.1)
    emu.emergency_stop("test: e-stop pressed")
    run(clock, handle, limit=1.0)
    assert handle.status is MotionStatus.FAILED and "emergency stop" in handle.message


def test_dropped_connection_fails_the_handle_within_a_second(arm_on):
    emu, clock, arm = arm_on()
    handle = arm.follow(smooth(arm.joint_positions(), GOAL, duration=2.0))
    clock.advance(0.1)
    emu.drop_connections()
    took = run(clock, handle, limit=1.0)
    assert handle.status is MotionStatus.FAILED and "dropped" in handle.message, emu.state()["events"][-8:]
    assert took < 1.0


def test_stalled_controller_fails_the_handle(arm_on):
    emu, clock, arm = arm_on()
    handle = arm.follow(smooth(arm.joint_positions(), GOAL, duration=2.0))
    clock.advance(0.1)
    emu.stall(True)
    run(clock, handle, limit=1.0)
    assert handle.status is MotionStatus.FAILED and "stalled" in handle.message
    emu.stall(False)  # a stalled link cannot be disconnected; resume it so close() can
    time.sleep(0.05)
    arm.health()


def test_script_stopped_by_the_controller_fails_the_handle_and_unknown_commands_are_loud(arm_on):
    emu, clock, arm = arm_on()
    handle = arm.follow(smooth(arm.joint_positions(), GOAL, duration=2.0))
    clock.advance(0.1)
    # moveL (code 3) is not emulated: the emulator logs it as an error and stops the program
    assert arm.command("moveL", [0.3, 0.1, 0.4, 0.0, 3.14, 0.0], 0.25, 1.2) is False
    run(clock, handle, limit=1.0)
    assert handle.status is MotionStatus.FAILED and "not running" in handle.message
    assert any("unknown command code 3" in e for e in emu.state()["errors"])


def test_gripper_driver_activates_moves_and_reads_position(emulator):
    emu = emulator()
    g = RobotiqSocketGripper(emu.host, max_width=0.085)
    try:
        g.activate(timeout=2.0)
        assert g.get("STA") == 3
        g.move(0.040)
        deadline = time.monotonic() + 2.0
        while g.state() == FingerState.MOVING and time.monotonic() < deadline:
            time.sleep(0.02)
        assert g.state() == FingerState.ARRIVED and g.width() == pytest.approx(0.040, abs=0.001)
        emu.set_gripper_object(0.060)
        g.move(0.0)
        g.move(0.085)  # open past the object: nothing in the way
        time.sleep(0.5)
        g.move(0.0)
        deadline = time.monotonic() + 2.0
        while g.state() == FingerState.MOVING and time.monotonic() < deadline:
            time.sleep(0.02)
        assert g.state() == FingerState.BLOCKED and g.width() == pytest.approx(0.060, abs=0.001)
    finally:
        g.close()


def hand_on(emu):
    """A URHand on ``emu``'s I/O and gripper socket: (clock, receive, io, hand)."""
    clock = WallClock(PERIOD)
    receive, io = open_receive(emu.host), open_io(emu.host)
    fingers = RobotiqSocketGripper(emu.host, max_width=UR_HAND.finger_max_width)
    return clock, receive, io, URHand(clock, receive, io, fingers, UR_HAND, seal_timeout=0.3)


def test_hand_on_io_seals_only_over_an_object_and_drives_the_rod(emulator):
    emu = emulator()
    clock, receive, io, hand = hand_on(emu)
    try:
        hand.set_vacuum(True)
        for _ in range(10):
            clock.advance(0.02)
        assert emu.state()["digital_outputs"] & 1  # the client's output reached the controller
        assert not hand.vacuum_sealed()
        for _ in range(15):
            clock.advance(0.02)
        assert hand.last_suction().outcome is SuctionOutcome.LEAK
        hand.set_vacuum(False)
        emu.set_object_under_cup(True)
        hand.set_vacuum(True)
        for _ in range(10):
            clock.advance(0.02)
        assert hand.vacuum_sealed() and hand.last_suction().outcome is SuctionOutcome.SEALED
        hand.set_vacuum(False)
        assert hand.last_suction().outcome is SuctionOutcome.RELEASED

        rod = hand.move_rod(UR_HAND.rod_travel)
        run(clock, rod, limit=1.5)
        assert rod.status is MotionStatus.SUCCEEDED and hand.rod_extension() == UR_HAND.rod_travel
        run(clock, hand.move_rod(0.0), limit=1.5)
        emu.set_rod_obstacle(0.03)
        rod = hand.move_rod(UR_HAND.rod_travel)
        run(clock, rod, limit=2.0)
        assert rod.status is MotionStatus.BLOCKED

        emu.set_gripper_object(0.050)
        grasp = hand.move_fingers(0.0, max_force=40.0)
        run(clock, grasp, limit=2.0)
        assert grasp.status is MotionStatus.BLOCKED and hand.holding()
        assert hand.finger_width() == pytest.approx(0.050, abs=0.001)
        hand.set_vacuum(True)  # close() must vent it
        for _ in range(5):
            clock.advance(0.02)
        assert emu.state()["digital_outputs"] & 1
    finally:
        hand.close()
        clock.close()
        deadline = time.monotonic() + 1.0  # the valve outputs reach the controller with its next package
        while emu.state()["digital_outputs"] & 0b11 and time.monotonic() < deadline:
            time.sleep(0.02)
        outputs = emu.state()["digital_outputs"]
        release(io, True, "io")
        release(receive, True, "receive")
    assert outputs & 0b11 == 0, f"closing the hand left the valves on (outputs {outputs:#b})"


class _NoCamera:
    """The camera is not under test here (robots/ur has no camera driver yet); capture is refused."""

    intrinsics = None

    def capture(self):
        raise RuntimeError("no camera in this test")


def test_robot_from_the_factory_runs_and_closes_cleanly_even_after_a_drop(emulator):
    from robots.ur.robot import URConfig, connect_ur_robot

    emu = emulator()
    robot = connect_ur_robot(URConfig(emu.host), _NoCamera())
    try:
        assert robot.control_period == pytest.approx(PERIOD)
        handle = robot.arm.follow(smooth(robot.arm.joint_positions(), GOAL, duration=0.4))
        rod = robot.hand.move_rod(UR_HAND.rod_travel)
        run(robot.clock, handle)
        run(robot.clock, rod)
        assert handle.status is MotionStatus.SUCCEEDED and rod.status is MotionStatus.SUCCEEDED
        handle = robot.arm.follow(smooth(robot.arm.joint_positions(), np.zeros(6)))
        rod = robot.hand.move_rod(0.0)
        robot.clock.advance(0.1)
        emu.drop_connections()
        assert run(robot.clock, handle, limit=1.0) < 1.0
        assert handle.status is MotionStatus.FAILED and "dropped" in handle.message
        assert rod.status is MotionStatus.FAILED and "dropped" in rod.message
    finally:
        robot.close()  # must neither hang nor abort the process (ur-rtde's destructors on a dead link)
        robot.close()


def test_eseries_controller_without_remote_control_is_refused(emulator):
    from robots.ur.connection import URConnectionError, open_control

    emu = emulator(version=(5, 11, 1, 108318), remote_control=False)
    with pytest.raises(URConnectionError, match="remote control"):
        open_control(emu.host)
    asked = [e for e in emu.state()["events"] if "dashboard:" in e]
    assert any("is in remote control" in e for e in asked)


def test_rtde_watchdog_stops_the_script_when_the_client_goes_quiet(emulator):
    emu = emulator()
    control = rtde_control.RTDEControlInterface(emu.host)
    try:
        assert control.setWatchdog(20.0)
        for _ in range(5):
            control.kickWatchdog()
            time.sleep(0.02)
        assert control.isProgramRunning()
        time.sleep(0.3)
        assert not control.isProgramRunning()
        assert any("watchdog" in e for e in emu.state()["errors"])
    finally:
        release(control, True, "control")


def test_servo_stream_keeps_its_period_while_the_cell_process_is_busy(arm_on):
    """The stream runs in its own process: a tick that holds this interpreter for 0.6 s (no
    advance, no GIL release) leaves no gap in it -- in the cell's process it would be a 0.6 s gap."""
    emu, clock, arm = arm_on()
    handle = arm.follow(smooth(arm.joint_positions(), GOAL, duration=1.5))
    clock.advance(0.1)
    emu.reset_servo_stats()
    busy_until = time.perf_counter() + 0.6
    x = 0
    while time.perf_counter() < busy_until:
        x += 1
    run(clock, handle)
    assert handle.status is MotionStatus.SUCCEEDED, handle.message
    state = emu.state()
    assert state["servo_count"] >= 0.6 / PERIOD
    assert state["servo_gap_max"] < 6 * PERIOD  # loose: a shared CI machine; the point is no 0.6 s hole


def test_a_dead_servo_process_fails_the_motion_and_health_names_it(arm_on):
    emu, clock, arm = arm_on()
    handle = arm.follow(smooth(arm.joint_positions(), GOAL, duration=2.0))
    clock.advance(0.1)
    arm.streamer._process.kill()
    took = run(clock, handle, limit=1.0)
    assert handle.status is MotionStatus.FAILED and "servo process" in handle.message
    assert took < 1.0
    assert "servo process" in arm.health()
    assert arm.follow(smooth(arm.joint_positions(), GOAL)).status is MotionStatus.FAILED


def test_hand_commands_after_a_dropped_link_do_not_raise_and_the_rod_fails(emulator):
    emu = emulator()
    clock, receive, io, hand = hand_on(emu)
    try:
        clock.advance(0.05)
        emu.drop_connections()
        time.sleep(0.1)
        hand.set_vacuum(True)  # logged, not raised: the behaviour calling it must not crash the tree
        rod = hand.move_rod(UR_HAND.rod_travel)
        run(clock, rod, limit=2.5)
        assert rod.status is MotionStatus.FAILED, rod.message
    finally:
        clock.close()
        hand.fingers.close()
        release(io, False, "io")
        release(receive, False, "receive")


def test_a_trajectory_may_start_as_far_from_the_measured_joints_as_servoj_lags_behind_a_moving_arm():
    """A blended handoff starts where the trajectory before was commanded, a trajectory after a stop
    where the arm is still closing in on; servoJ tracks about its lookahead behind a moving command,
    so the measured joints are that far back without a jump."""
    from robots.ur.arm import START_TOLERANCE, start_tolerance

    q0 = np.zeros(6)
    at_rest = JointTrajectory(np.array([0.0, 0.1]), np.stack([q0, q0]), np.zeros((2, 6)))
    moving = JointTrajectory(np.array([0.0, 0.1]), np.stack([q0, q0 + 0.03]), np.full((2, 6), 0.3))
    fast = JointTrajectory(np.array([0.0, 0.1]), np.stack([q0, q0 + 0.3]), np.full((2, 6), 3.0))
    assert start_tolerance(at_rest, 0.1) == START_TOLERANCE
    assert start_tolerance(moving, 0.1) == pytest.approx(START_TOLERANCE + 0.03)
    assert start_tolerance(fast, 0.1) == pytest.approx(2 * START_TOLERANCE), "never more than twice"
    closing_in = np.r_[0.2, np.zeros(5)]  # the arm still moving toward where the last trajectory stopped
    assert start_tolerance(at_rest, 0.1, closing_in) == pytest.approx(START_TOLERANCE + 0.02)
    assert start_tolerance(at_rest, 0.1, np.zeros(6)) == START_TOLERANCE
