"""The finger grasp on the simulated cell: contact and friction alone hold the object."""

from __future__ import annotations

import numpy as np
import pytest

from robots.pybullet import ObjectSpec
from skills.grasp import GraspSkill
from skills.grasp_modes.fingers import FingerMode
from skills.kinematics import Kinematics
from skills.limits import MotionLimits
from skills.motion import ArmMotions
from skills.perception.finger_map import FingerGrasp, finger_grasp_map
from skills.steps import run_steps


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics()


def skill_for(cell, kin) -> FingerMode:
    return FingerMode(GraspSkill(cell.robot, ArmMotions(cell.robot, kin, MotionLimits.fast())))


def test_a_thin_box_is_pinched_and_carried_into_its_bin(make_cell, kin):
    thin = ObjectSpec("thin", "box", (0.025, 0.10, 0.05), "red", (0.5, 0.02, None), rpy=(0.0, 0.0, np.radians(25)))
    cell = make_cell(objects=[thin])
    skill = skill_for(cell, kin)
    frame = cell.robot.camera.capture()
    target = finger_grasp_map(frame, cell.world.layout.workspace_bounds(), cell.hand.geometry).best
    assert target is not None and target.score > 0.7
    report = run_steps(cell.robot, skill.pick_steps(target))
    assert report.success, report.message
    assert cell.hand.holding() and not cell.hand.vacuum_on() and cell.hand.last_suction() is None
    assert cell.hand.finger_width() == pytest.approx(0.025, abs=0.004), "stopped on the box's faces"
    assert cell.ground_truth()[0].pose[2, 3] > 0.025 + 0.08, "lifted by the fingers alone"
    bin_ = cell.world.layout.bin("right")
    report = run_steps(cell.robot, skill.place_steps(skill.placement(target, bin_)))
    assert report.success, report.message
    cell.world.advance(1.0)
    assert cell.ground_truth()[0].location == "bin:right"


def test_a_finger_grasp_on_nothing_fails_cleanly(make_cell, kin):
    cell = make_cell(objects=[])
    skill = skill_for(cell, kin)
    nothing = FingerGrasp((240, 320), np.array([0.5, 0.0, 0.05]), 0.0, 0.03, 0.06, 0.018, 1.0)
    report = run_steps(cell.robot, skill.pick_steps(nothing))
    assert not report.success
    assert report.message == "close the fingers: the fingers closed on nothing"
    assert run_steps(cell.robot, skill.abort_steps()).success
    assert cell.hand.finger_width() == pytest.approx(cell.hand.geometry.finger_max_width, abs=0.002)
