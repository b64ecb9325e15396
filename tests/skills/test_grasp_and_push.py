"""The grasp and push skills on the simulated cell."""

from __future__ import annotations

import numpy as np
import pytest

from robots.description import CUP_TIP_FRAME
from robots.layout import Bin, CellLayout
from robots.pybullet import ObjectSpec
from skills.bins import bin_slots, choose_place, inside_walls, release_yaw
from skills.grasp import RELEASE_CLEARANCE, GraspSkill
from skills.grasp_modes.suction import SuctionMode
from skills.kinematics import Kinematics
from skills.lift_point import GraspError, lift_point_from_pixel
from skills.limits import MotionLimits
from skills.motion import ArmMotions, pose
from skills.push import (
    LANDING_CLEARANCE,
    LANDING_RADIUS,
    PUSH_HEIGHT,
    PushRefused,
    PushSkill,
    plan_push,
    push_height_over,
    sweep_height,
)
from skills.steps import StepStatus, run_steps

BOX = ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.5, 0.0, None))


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics()


def lift_point_at(cell, point):
    frame = cell.robot.camera.capture()
    row, col = frame.project(np.asarray(point))
    g = cell.hand.geometry
    return lift_point_from_pixel(frame, (int(round(row)), int(round(col))), g.cup_radius, g.max_seal_angle)


def test_grasp_skill_picks_an_isolated_box_into_the_bin(make_cell, kin):
    cell = make_cell(objects=[BOX])
    suction = SuctionMode(GraspSkill(cell.robot, ArmMotions(cell.robot, kin, MotionLimits.fast())))
    lift = lift_point_at(cell, [0.5, 0.0, 0.05])
    assert lift.position == pytest.approx([0.5, 0.0, 0.05], abs=0.004)
    assert lift.normal[2] > 0.99
    target = cell.world.layout.bin("right")
    report = run_steps(cell.robot, suction.pick_steps(lift) + suction.place_steps(suction.placement(lift, target)))
    assert report.success, report.message
    cell.world.advance(1.0)
    (state,) = cell.ground_truth()
    assert state.location == "bin:right"


@pytest.mark.parametrize("yaw_deg", [0.0, 30.0, -55.0])
def test_the_fingers_close_across_the_narrow_side_of_the_face_under_the_cup(make_cell, kin, yaw_deg):
    """A 10 x 5 cm brick turned anyhow: the closing axis is across its 5 cm side, so that it comes
    up between the open fingers (lengthwise it jams on the finger tips of an 85 mm opening)."""
    yaw = np.radians(yaw_deg)
    brick = ObjectSpec("brick", "box", (0.10, 0.05, 0.05), "red", (0.5, 0.0, None), rpy=(0.0, 0.0, yaw))
    cell = make_cell(objects=[brick])
    lift = lift_point_at(cell, [0.5, 0.0, 0.05])
    short_axis = yaw + np.pi / 2
    turn = (lift.closing_yaw - short_axis + np.pi / 2) % np.pi - np.pi / 2  # the axis has no sign
    assert abs(np.degrees(turn)) <= 5.0
    assert lift.face_width == pytest.approx(0.05, abs=0.006)
    assert -np.pi / 2 <= lift.closing_yaw < np.pi / 2
    assert lift.needs_yaw(cell.hand.geometry.finger_max_width) and lift.needs_yaw(0.085)
    closing_axis = lift.cup_pose(0.1)[:3, 0]
    assert abs(closing_axis @ [np.cos(short_axis), np.sin(short_axis), 0.0]) > 0.99
    grasp = GraspSkill(cell.robot, ArmMotions(cell.robot, kin, MotionLimits.fast()))
    report = run_steps(cell.robot, SuctionMode(grasp).pick_steps(lift))
    assert report.success, report.message


def test_a_cube_leaves_the_yaw_to_the_arm(make_cell):
    cell = make_cell(objects=[BOX])
    lift = lift_point_at(cell, [0.5, 0.0, 0.05])
    assert lift.face_length == pytest.approx(0.05 * np.sqrt(2), abs=0.008)
    assert not lift.needs_yaw(cell.hand.geometry.finger_max_width)


def test_objects_are_let_go_with_their_length_where_the_bin_has_room():
    target = Bin("b", (0.25, 0.43), (0.26, 0.26))
    half = 0.13 - 0.0433  # a 3 x 3 grid's outer places are 4.3 cm from the walls
    assert release_yaw(target, np.array(target.center)) is None, "the centre has room along every line"
    for corner in ([-half, -half], [half, half]):  # long axis along the diagonal through the centre
        yaw = release_yaw(target, np.array(target.center) + corner)
        assert abs(abs(np.degrees(yaw)) - 45.0) <= 1.0
    by_the_x_wall = release_yaw(target, np.array(target.center) + [half, 0.0])
    long_axis = by_the_x_wall + np.pi / 2
    assert abs(np.cos(long_axis)) < np.sin(np.radians(20.0)), "long axis along the wall, not toward it"


def test_bin_places_are_a_grid_inside_the_bin():
    small, large = Bin("s", (0.25, 0.42), (0.18, 0.18)), Bin("l", (0.25, 0.42), (0.25, 0.17))
    assert len(bin_slots(small)) == 4 and len(bin_slots(large)) == 6
    for target in (small, large):
        places = bin_slots(target)
        assert len({tuple(p.round(4)) for p in places}) == len(places)
        assert np.mean(places, axis=0) == pytest.approx(target.center)
        assert all(target.contains(np.array([*p, 0.0])) for p in places)


def test_the_object_is_lowered_into_its_place_before_release(make_cell, kin):
    cell = make_cell(objects=[BOX])
    grasp = GraspSkill(cell.robot, ArmMotions(cell.robot, kin, MotionLimits.fast()))
    target = cell.world.layout.bin("left")
    pick = SuctionMode(grasp).pick_steps(lift_point_at(cell, [0.5, 0.0, 0.05]))
    place = bin_slots(target)[2]
    assert run_steps(cell.robot, pick + [grasp.move_to_bin(target, place, held_height=0.05)]).success
    state = cell.ground_truth()[0]
    bottom = state.pose[2, 3] - 0.025
    assert bottom == pytest.approx(target.wall_height + RELEASE_CLEARANCE, abs=0.01), "lowered, not dropped"
    assert state.pose[:2, 3] == pytest.approx(place, abs=0.01)
    assert run_steps(cell.robot, [grasp.release()]).success
    cell.world.advance(1.0)
    assert cell.ground_truth()[0].location == "bin:left"


def test_where_only_the_closed_fingers_fit_inside_a_deep_bin_the_palm_stays_above_its_walls(make_cell, kin):
    """A tote's corner place (24 cm inside, 10 cm walls): the block and the closed fingers fit inside
    the walls there but the 14 cm palm does not; it came down onto the wall's top and the arm stuck."""
    tote = Bin("A", (0.42, 0.41), (0.24, 0.24), wall_height=0.1)
    cell = make_cell(objects=[BOX], layout=CellLayout(bins=(tote,)))
    grasp = GraspSkill(cell.robot, ArmMotions(cell.robot, kin, MotionLimits.fast()))
    place = bin_slots(tote)[0]
    assert inside_walls(tote, place, 0.0, (0.025 + 0.012, 0.025)) and not inside_walls(tote, place, None, (0.07, 0.025))
    pick = SuctionMode(grasp).pick_steps(lift_point_at(cell, [0.5, 0.0, 0.05]))
    assert run_steps(cell.robot, pick + [grasp.move_to_bin(tote, place, held_height=0.05, held_size=(0.05, 0.05))]
                     ).success, "lowered without meeting the wall"
    assert run_steps(cell.robot, [grasp.release()]).success
    cell.world.advance(1.0)
    assert cell.ground_truth()[0].location == "bin:A"


def test_the_release_rises_until_the_open_finger_tips_clear_the_walls_and_the_highest_stack(make_cell, kin):
    tote = Bin("A", (0.42, 0.41), (0.24, 0.24), wall_height=0.1)
    cell = make_cell(objects=[BOX], layout=CellLayout(bins=(tote,)))
    grasp = GraspSkill(cell.robot, ArmMotions(cell.robot, kin, MotionLimits.fast()))
    place = np.array(tote.center)  # the middle: the palm fits inside the walls there
    pick = SuctionMode(grasp).pick_steps(lift_point_at(cell, [0.5, 0.0, 0.05]))
    assert run_steps(cell.robot, pick + [grasp.move_to_bin(tote, place, held_height=0.05, held_size=(0.05, 0.05))]
                     ).success
    reach = grasp.geometry.finger_tip_z - grasp.geometry.cup_tip_z_retracted  # the tips below the cup face, m

    def tips() -> float:
        return float(kin.fk(cell.robot.arm.joint_positions(), CUP_TIP_FRAME)[2, 3]) - reach

    assert tips() < tote.wall_height, "let go inside the tote"
    assert run_steps(cell.robot, [grasp.release(tote, stacked=0.16)]).success
    assert tips() == pytest.approx(0.16 + RELEASE_CLEARANCE, abs=2e-3), "over a 16 cm stack, not just the walls"
    assert run_steps(cell.robot, [grasp.release(tote)]).success
    assert tips() == pytest.approx(0.16 + RELEASE_CLEARANCE, abs=2e-3), "high enough already: no motion"
    cell.world.advance(1.0)
    assert cell.ground_truth()[0].location == "bin:A"


def test_grasp_reports_the_failed_step_and_why(make_cell, kin):
    pair = [ObjectSpec("a", "box", (0.05, 0.05, 0.05), "red", (0.5, -0.025, None)),
            ObjectSpec("b", "box", (0.05, 0.05, 0.05), "red", (0.5, 0.025, None))]
    cell = make_cell(objects=pair)
    grasp = GraspSkill(cell.robot, ArmMotions(cell.robot, kin))
    report = run_steps(cell.robot, SuctionMode(grasp).pick_steps(lift_point_at(cell, [0.5, 0.0, 0.05])))
    assert not report.success
    assert report.message.startswith("check the seal")
    assert "rim over two objects" in report.message


def test_lift_point_without_depth_is_refused(make_cell):
    cell = make_cell()
    frame = cell.robot.camera.capture()
    frame.depth[200:260, 300:340] = 0.0
    with pytest.raises(GraspError, match="no depth"):
        lift_point_from_pixel(frame, (230, 320), 0.016, np.radians(30))


def test_a_cancelled_move_stops_smoothly(make_cell, kin):
    cell = make_cell()
    robot = cell.robot
    motions = ArmMotions(robot, kin)
    step = motions.to_pose("far", pose(np.array([0.5, 0.2, 0.2])), "cup_tip")
    step.start()
    cell.world.advance(0.3)
    moving = np.abs(robot.arm.joint_velocities()).max()
    assert moving > 0.2
    step.cancel()
    velocities = []
    for _ in range(60):
        cell.world.advance(robot.control_period)
        velocities.append(robot.arm.joint_velocities())
    velocities = np.array(velocities)
    assert np.abs(velocities[-1]).max() < 0.02, "the arm came to rest"
    steps = np.abs(np.diff(velocities, axis=0)).max() / robot.control_period
    assert steps < 2 * motions.limits.joint_acceleration, "braking stays near the acceleration limit"


@pytest.mark.parametrize("direction", [0, 2, 5])
def test_push_moves_a_box_along_the_commanded_direction(make_cell, kin, direction):
    cell = make_cell(objects=[BOX])
    angle = direction * np.pi / 4
    u = np.array([np.cos(angle), np.sin(angle)])
    plan = plan_push(cell.world.layout, np.array([0.5, 0.0]) - 0.03 * u, angle, 0.08)
    report = run_steps(cell.robot, PushSkill(cell.robot, ArmMotions(cell.robot, kin)).steps(plan))
    assert report.success, report.message
    moved = cell.ground_truth()[0].pose[:2, 3] - np.array([0.5, 0.0])
    along = float(moved @ u)
    across = abs(float(moved @ np.array([-u[1], u[0]])))
    assert 0.05 < along < 0.12
    assert across < 0.02


def test_the_sweep_clears_the_tallest_point_within_the_landing_radius(make_cell):
    """push_height_over: the tallest point of the frame within LANDING_RADIUS of the landing point
    (the whole point cloud searched), plus the clearance, within the sweep's bounds."""
    cell = make_cell(objects=[BOX])
    frame = cell.robot.camera.capture()
    points = frame.point_cloud()
    for xy in ([0.5, 0.0], [0.5 + 0.025 + LANDING_RADIUS * 0.99, 0.0], [0.5 + 0.025 + LANDING_RADIUS * 1.01, 0.0],
               [0.3, 0.2], [0.5, 0.045]):
        near = np.linalg.norm(points[..., :2] - np.array(xy), axis=-1) < LANDING_RADIUS
        heights = points[..., 2][near & np.isfinite(points[..., 2])]
        expected = float(sweep_height(heights.max() if heights.size else 0.0))
        assert push_height_over(frame, np.array(xy)) == expected, xy
    assert push_height_over(frame, np.array([0.5, 0.0])) == pytest.approx(0.05 + LANDING_CLEARANCE, abs=1e-3)
    assert push_height_over(frame, np.array([0.3, 0.2])) == PUSH_HEIGHT  # bare table


def test_push_is_clipped_to_the_workspace_or_refused(make_cell):
    layout = make_cell().world.layout
    lo, hi = layout.workspace_bounds()
    clipped = plan_push(layout, np.array([hi[0] - 0.15, 0.0]), 0.0, 0.1)
    assert clipped.clipped and clipped.end[0] <= hi[0] - 0.06, "room is left for the pushed object"
    with pytest.raises(PushRefused, match="leave the workspace"):
        plan_push(layout, np.array([hi[0] - 0.001, 0.0]), 0.0, 0.1)


def test_step_failure_status_is_reported(make_cell, kin):
    cell = make_cell()
    step = ArmMotions(cell.robot, kin).to_pose("unreachable", pose(np.array([2.0, 0.0, 0.2])), "cup_tip")
    step.start()
    result = step.poll()
    assert result.status is StepStatus.FAILURE
    assert "unreachable" in result.message


def test_a_tall_object_goes_where_it_cannot_topple_over_a_wall_and_a_low_one_to_the_least_filled_place():
    target = Bin("b", (0.25, 0.42), (0.26, 0.26))
    places = bin_slots(target)
    centre = int(np.argmin([np.linalg.norm(p - target.center) for p in places]))
    stacks = [0.0] * len(places)
    stacks[centre] = 0.01
    assert choose_place(target, places, stacks, 0.05, (0.05, 0.10)) == 0, "a lying brick: the least filled"
    assert choose_place(target, places, stacks, 0.10, (0.05, 0.05)) == centre, "a standing post: the middle"
    stacks[centre] = 0.08  # piled high there already: the least filled after all
    assert choose_place(target, places, stacks, 0.10, (0.05, 0.05)) == 0
    assert inside_walls(target, places[centre], None, (0.04, 0.05))
    assert not inside_walls(target, places[0], 0.0, (0.05, 0.02)), "a corner place, 4.3 cm from the walls"
