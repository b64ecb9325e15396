"""The emulated controller's parts on their own, in this process and without a socket: the safety
state, the control script's register protocol and watchdog, the joint motion, the child's wire format."""

from __future__ import annotations

import numpy as np
import pytest

from robots.ur.emulator import Controller, ControllerConfig, JointSpaceWorld
from robots.ur.emulator.motion import JointMotion
from robots.ur.emulator.program import read_control_script
from robots.ur.emulator.safety import RobotMode, Safety, SafetyMode
from robots.ur.emulator.wire import REMOTE_CALLS, answer_chunks, blobs_in, blobs_out

SCRIPT = "def rtde_control():\n  global reg_offset_int = 24\n  global reg_offset_float = 24\n  rtde_cmd()\nend\n"
PERIOD = 1.0 / 125


def test_a_protective_stop_unlocks_only_after_its_holdoff():
    safety = Safety(holdoff=0.2)
    assert safety.ready and safety.status_bits() == 1
    assert safety.protective_stop(1.0, "collision") and not safety.protective_stop(1.05, "again")
    assert (safety.mode, safety.reason, safety.popup_open) == (SafetyMode.PROTECTIVE_STOP, "collision", True)
    assert safety.status_bits() == 1 << 2 and not safety.ready
    unlocked, answer = safety.unlock_protective_stop(1.1)
    assert not unlocked and answer.startswith("Cannot unlock protective stop until 0.2s after occurrence")
    assert safety.unlock_protective_stop(1.25) == (True, "Protective stop releasing") and safety.ready


def test_an_emergency_stop_powers_off_until_released_powered_and_its_brakes_released():
    safety = Safety(holdoff=5.0)
    safety.emergency_stop("button")
    assert safety.robot_mode == RobotMode.POWER_OFF and safety.status_bits() == (1 << 6) | (1 << 7)
    assert not safety.power_on() and not safety.powered  # the button is still pressed
    assert safety.release_emergency_stop() and not safety.release_emergency_stop()
    assert safety.power_on() and safety.robot_mode == RobotMode.IDLE and not safety.ready
    safety.brake_release()
    assert safety.robot_mode == RobotMode.RUNNING and safety.ready


def test_only_the_ur_rtde_control_script_is_read_with_its_register_offsets():
    assert read_control_script(SCRIPT, "test") == ("rtde_control", 24, 24)
    with pytest.raises(ValueError, match="not a program"):
        read_control_script("movej([0, 0, 0, 0, 0, 0])", "test")
    with pytest.raises(ValueError, match="program 'wave' from test is not the ur-rtde control script"):
        read_control_script("def wave():\n  rtde_cmd()\nend\n", "test")


def test_the_register_protocol_runs_movej_to_done_and_an_unknown_code_stops_the_program():
    ctrl = Controller(JointSpaceWorld(), ControllerConfig(protective_stop_holdoff=0.1))
    ctrl.load_script(SCRIPT, "test")
    assert ctrl.program is not None and ctrl.output_int[24] == 1  # ready, at the script's offset 24
    goal = [0.2, -0.1, 0.05, 0.0, 0.1, 0.0]
    ctrl.apply_inputs(["input_int_register_24", *(f"input_double_register_{24 + i}" for i in range(8)),
                       "input_int_register_25"], [1, *goal, 2.0, 8.0, 0])
    for _ in range(200):
        ctrl.tick(PERIOD)
    assert np.allclose(ctrl.world.joint_state()[0], goal) and ctrl.output_int[24] == 2  # done
    ctrl.apply_inputs(["input_int_register_24"], [0])  # the client clears the register: ready again
    ctrl.tick(PERIOD)
    assert ctrl.output_int[24] == 1
    ctrl.apply_inputs(["input_int_register_24"], [77])
    ctrl.tick(PERIOD)
    assert ctrl.program is None and any("unknown command code 77" in e for e in ctrl.errors)


def test_the_watchdog_stops_the_program_when_the_command_register_goes_quiet():
    ctrl = Controller(JointSpaceWorld())
    ctrl.load_script(SCRIPT, "test")
    ctrl.apply_inputs(["input_int_register_24", "input_double_register_24"], [35, 10.0])  # watchdog at 10 Hz
    ctrl.tick(PERIOD)
    ctrl.apply_inputs(["input_int_register_24"], [0])
    for _ in range(12):  # 96 ms: within the 100 ms the watchdog allows
        ctrl.tick(PERIOD)
    assert ctrl.program is not None
    for _ in range(3):
        ctrl.tick(PERIOD)
    assert ctrl.program is None and any("RTDE watchdog: input_int_register_24 not updated" in e for e in ctrl.errors)


def test_a_protective_stop_halts_the_joints_at_once_and_ends_the_program():
    ctrl = Controller(JointSpaceWorld())
    ctrl.load_script(SCRIPT, "test")
    ctrl.apply_inputs(["input_int_register_24", *(f"input_double_register_{24 + i}" for i in range(6)),
                       "input_double_register_33"], [11, 1.0, 0, 0, 0, 0, 0, 0.1])  # servoJ toward 1 rad
    for _ in range(5):
        ctrl.tick(PERIOD)
    assert ctrl.motion.moving and np.abs(ctrl.motion.qd).max() > 0
    ctrl.protective_stop("test")
    assert not ctrl.motion.moving and not ctrl.motion.qd.any() and ctrl.program is None
    assert ctrl.unlock_protective_stop().startswith("Cannot unlock")


def test_a_trapezoidal_move_reaches_its_goal_at_its_peak_speed_and_a_stop_decelerates_to_rest():
    motion = JointMotion(np.zeros(6), max_speed=np.pi, max_acc=40.0)
    motion.move(np.array([1.0, 0.5, 0, 0, 0, 0]), speed=1.0, acc=4.0)  # 1 rad at 1 rad/s, 0.25 s ramps: 1.25 s
    speeds = []
    for _ in range(int(1.25 / PERIOD) + 1):
        q, qd = motion.step(PERIOD)
        speeds.append(qd[0])
    assert not motion.moving and np.allclose(q, [1.0, 0.5, 0, 0, 0, 0])
    assert max(speeds) == pytest.approx(1.0) and speeds[-1] == 0.0
    motion.speed(np.array([0.5, 0, 0, 0, 0, 0]), acc=10.0)
    for _ in range(20):
        motion.step(PERIOD)
    motion.stop(decel=5.0)  # from 0.5 rad/s: 0.1 s to rest
    for _ in range(int(0.1 / PERIOD) + 2):
        _, qd = motion.step(PERIOD)
    assert not motion.moving and not qd.any()


def test_bytes_travel_as_blobs_after_the_json_line():
    frame = bytes(range(256)) * 4
    value = {"rgb": frame, "meta": [1, "two", {"depth": b"\x00\x01"}]}
    blobs: list[bytes] = []
    assert blobs_in(blobs_out(value, blobs), blobs) == {"rgb": frame, "meta": [1, "two", {"depth": b"\x00\x01"}]}
    header, *chunks = answer_chunks("ok", value)
    assert header.endswith(b"\n") and header.count(b"\n") == 1 and chunks == [frame, b"\x00\x01"]
    assert b'"$blob": 0' in header and b"[1024, 2]" in header
    assert "state" in REMOTE_CALLS and "close" not in REMOTE_CALLS
