"""The simulated cell works in the simulator: hand, camera, suction seal, objects, seeding."""

from __future__ import annotations

import numpy as np
import pytest

from robots.description import COMPOSITE_HAND
from robots.interface import MotionStatus, SuctionOutcome
from robots.pybullet import ObjectSpec
from robots.pybullet.bullet import pb
from robots.pybullet.objects import random_objects
from skills.kinematics import Kinematics
from skills.limits import MotionLimits
from skills.trajectory import plan_joint_move

DOWN = np.diag([1.0, -1.0, -1.0])  # tool z pointing at the table
UR5_PARTS = ("base", "shoulder", "upperarm", "forearm", "wrist1", "wrist2", "wrist3")


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics()


def run_until_done(cell, motion, timeout: float = 5.0):
    t_end = cell.world.now() + timeout
    while not motion.done() and cell.world.now() < t_end:
        cell.world.advance(cell.robot.control_period)
    return motion


def move_cup_over(cell, kin, xy, z) -> None:
    """Put the retracted cup face at (x, y, z), pointing down."""
    target = np.eye(4)
    target[:3, :3] = DOWN
    target[:3, 3] = [xy[0], xy[1], z]
    q0 = cell.arm.joint_positions()
    result = kin.ik(target, q0, frame="cup_tip")
    assert result.success, result.message
    trajectory = plan_joint_move(q0, result.q, MotionLimits(), cell.robot.control_period)
    trajectory = getattr(trajectory, "trajectory", trajectory)
    motion = run_until_done(cell, cell.arm.follow(trajectory))
    assert motion.status is MotionStatus.SUCCEEDED, motion.message


def suction_attempt(cell, kin, xy, surface_z):
    """Hover over ``xy``, extend the rod onto the surface, switch the vacuum on."""
    hand = cell.hand
    move_cup_over(cell, kin, xy, surface_z + 0.06)
    rod = run_until_done(cell, hand.move_rod(COMPOSITE_HAND.rod_travel))
    assert rod.status is MotionStatus.BLOCKED, "the rod should stop on the surface"
    hand.set_vacuum(True)
    cell.world.advance(0.1)
    return hand.last_suction()


def lift(cell, kin, xy, z) -> None:
    run_until_done(cell, cell.hand.move_rod(0.0))
    move_cup_over(cell, kin, xy, z)


def test_backend_implements_the_interface(make_cell):
    """Each member of the robot interface answers as ``robots.interface`` says (not merely exists)."""
    cell = make_cell()
    robot = cell.robot
    arm, hand, camera, clock = robot.arm, robot.hand, robot.camera, robot.clock
    assert len(arm.joint_names) == 6
    assert arm.joint_positions().shape == (6,) and np.isfinite(arm.joint_positions()).all()
    assert np.abs(arm.joint_velocities()).max() < 1e-2  # at rest after the scene settled
    t0 = clock.now()
    for _ in range(50):
        clock.advance(robot.control_period)  # whole physics steps, the remainder carried on
    assert clock.now() == pytest.approx(t0 + 50 * robot.control_period, abs=0.5 / 240)
    frame = camera.capture()
    k = camera.intrinsics
    assert frame.rgb.shape == (k.height, k.width, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (k.height, k.width) and np.isfinite(frame.depth).any()
    assert 0.0 <= hand.finger_width() <= hand.geometry.finger_max_width + 1.5e-3
    assert not hand.vacuum_on() and not hand.vacuum_sealed() and not hand.holding()
    hand.set_vacuum(True)
    assert hand.vacuum_on() and not hand.vacuum_sealed()  # nothing under the cup
    hand.set_vacuum(False)
    assert not hand.vacuum_on()


def test_hand_joints_move_within_limits(make_cell):
    cell = make_cell()
    hand = cell.hand
    geometry = hand.geometry
    assert run_until_done(cell, hand.move_fingers(0.0)).status is MotionStatus.SUCCEEDED
    assert hand.finger_width() == pytest.approx(0.0, abs=1.5e-3)
    # commands beyond the limits are clamped, never exceeded
    assert run_until_done(cell, hand.move_fingers(0.5)).status is MotionStatus.SUCCEEDED
    assert hand.finger_width() == pytest.approx(geometry.finger_max_width, abs=1.5e-3)
    assert run_until_done(cell, hand.move_rod(1.0)).status is MotionStatus.SUCCEEDED
    assert hand.rod_extension() == pytest.approx(geometry.rod_travel, abs=1.5e-3)
    assert run_until_done(cell, hand.move_rod(-1.0)).status is MotionStatus.SUCCEEDED
    assert hand.rod_extension() == pytest.approx(0.0, abs=1.5e-3)
    # the two fingers stay symmetric (parallel, coupled)
    left, right = (pb.getJointState(cell.robot_body, cell.links[n], physicsClientId=cell.world.client)[0]
                   for n in ("finger_left", "finger_right"))
    assert left == pytest.approx(right, abs=1e-3)


def test_the_arm_is_sent_the_trajectory_sample_of_each_physics_step_and_a_hold_once(make_cell, kin, monkeypatch):
    cell = make_cell()
    q0 = cell.arm.joint_positions()
    trajectory = plan_joint_move(q0, q0 + np.array([0.3, -0.2, 0.25, 0.1, -0.3, 0.4]), MotionLimits(),
                                 cell.robot.control_period)
    sent = []
    command = pb.setJointMotorControlArray

    def recording(body, joints, mode, **kwargs):
        sent.append((cell.world.now(), np.asarray(kwargs["targetPositions"], float).copy(),
                     np.asarray(kwargs["targetVelocities"], float).copy()))
        return command(body, joints, mode, **kwargs)

    monkeypatch.setattr(pb, "setJointMotorControlArray", recording)
    t0 = cell.world.now()
    motion = run_until_done(cell, cell.arm.follow(trajectory))
    assert motion.status is MotionStatus.SUCCEEDED, motion.message
    following = [s for s in sent if s[0] - t0 <= trajectory.duration]
    assert len(following) >= int(trajectory.duration * 240)  # every physics step of the trajectory
    for now, q, v in following:
        q_ref, v_ref = trajectory.sample(now - t0)
        assert np.array_equal(q, q_ref) and np.array_equal(v, v_ref), f"at {now - t0:.4f} s"
    arrived = sent[-1][0]
    cell.world.advance(0.5)  # arrived: the motors hold the goal they were last sent, nothing more is sent
    assert sent[-1][0] == arrived
    assert np.array_equal(sent[-1][1], trajectory.positions[-1]) and not sent[-1][2].any()
    np.testing.assert_allclose(cell.arm.joint_positions(), trajectory.positions[-1], atol=2e-3)


def test_depth_deprojects_to_the_table_height(make_cell):
    cell = make_cell()
    frame = cell.robot.camera.capture()
    assert frame.rgb.shape == (480, 640, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.dtype == np.float32
    points = frame.point_cloud()
    lo, hi = cell.world.layout.workspace_bounds()
    rows, cols = np.mgrid[40:440:40, 40:600:40]
    table = []
    for r, c in zip(rows.ravel(), cols.ravel(), strict=True):
        p = points[r, c]
        if lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1]:
            table.append(p[2])
    assert len(table) > 50
    assert np.max(np.abs(table)) < 0.002


def test_camera_sees_an_object_where_it_is(make_cell):
    box = ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.55, -0.08, None))
    cell = make_cell(objects=[box])
    frame = cell.robot.camera.capture()
    row, col = frame.project(np.array([0.55, -0.08, 0.05]))
    top = frame.deproject(row, col)
    assert top == pytest.approx([0.55, -0.08, 0.05], abs=0.003)
    assert frame.rgb[int(row), int(col), 0] > 150  # red


def test_the_arm_out_of_view_is_left_out_of_the_render_and_the_frame_stays_the_same(make_cell, kin):
    from robots.pybullet.camera import SimCamera

    box = ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.55, -0.08, None))
    cell = make_cell(objects=[box])
    culled = cell.robot.camera
    plain = SimCamera(cell.world, cell.world.layout.camera, static_bodies=())  # every link, one render
    with culled._culling.culled() as hidden:
        pass
    assert len(hidden) >= 6  # at the observation pose the arm is out of view
    ours, theirs = culled.capture(), plain.capture()
    assert np.array_equal(ours.rgb, theirs.rgb) and np.array_equal(ours.depth, theirs.depth)
    move_cup_over(cell, kin, (0.45, 0.10), 0.15)  # the hand over the workspace, in view
    with culled._culling.culled() as hidden_over_table:
        pass
    assert len(hidden_over_table) < len(hidden)
    over_table = culled.capture()
    assert np.array_equal(over_table.depth, plain.capture().depth)
    row, col = over_table.project(np.array([0.45, 0.10, 0.15]))
    assert over_table.depth[int(row), int(col)] < 0.6  # the hand itself, 0.55 m below a 0.70 m camera


def test_the_table_and_bins_rendered_once_give_the_same_frames_as_one_render_of_everything(make_cell, kin):
    from robots.pybullet.camera import SimCamera

    objects = [ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.55, -0.08, None)),
               ObjectSpec("flat", "box", (0.08, 0.06, 0.025), "blue", (0.45, 0.05, None)),
               ObjectSpec("can", "cylinder", (0.03, 0.03, 0.08), "green", (0.50, 0.12, None))]
    cell = make_cell(objects=objects)
    ours = cell.robot.camera
    plain = SimCamera(cell.world, cell.world.layout.camera, static_bodies=())

    def same() -> bool:
        a, b = ours.capture(), plain.capture()
        return np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth, b.depth)

    assert same()
    assert ours._background._rgba is not None  # the table and bins were drawn once, alone
    can = cell.bodies["can"]
    pb.resetBasePositionAndOrientation(can, (0.52, 0.0, 0.004), pb.getQuaternionFromEuler((1.5708, 0, 0.4)),
                                       physicsClientId=cell.world.client)  # lying down, its side just below the top
    assert same()
    move_cup_over(cell, kin, (0.45, 0.10), 0.15)  # the arm in view too
    assert same()


def test_a_cell_without_the_arm_meshes_sees_the_same_and_refuses_to_show_the_arm(make_cell, kin):
    box = ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.55, -0.08, None))
    full, bare = make_cell(objects=[box]), make_cell(objects=[box], arm_visuals=False)
    def meshes(cell) -> list[str]:
        shapes = pb.getVisualShapeData(cell.robot_body, physicsClientId=cell.world.client)
        return [shape[4].decode().rsplit("/meshes/", 1)[-1] for shape in shapes if shape[4]]

    assert meshes(full) == [f"ur5/visual/{part}.dae" for part in UR5_PARTS]
    assert meshes(bare) == [f"ur5/collision/{part}.stl" for part in UR5_PARTS]  # PyBullet draws the collision mesh
    ours, theirs = bare.robot.camera.capture(), full.robot.camera.capture()
    assert np.array_equal(ours.rgb, theirs.rgb) and np.array_equal(ours.depth, theirs.depth)
    move_cup_over(bare, kin, (0.45, 0.10), 0.15)  # the hand over the workspace: the wrist comes into view
    with pytest.raises(RuntimeError, match="built without their visual meshes"):
        bare.robot.camera.capture()
    with pytest.raises(RuntimeError, match="without the arm's visual meshes"):
        bare.render_overview()


def test_lower_resolution_and_depth_imperfections(make_cell):
    from robots.layout import CameraMount, CellLayout

    layout = CellLayout(camera=CameraMount(width=320, height_px=240, depth_noise=0.002, missing_depth=0.05))
    frame = make_cell(layout=layout).robot.camera.capture()
    assert frame.depth.shape == (240, 320)
    missing = float(np.mean(frame.depth == 0))
    assert 0.03 < missing < 0.07


def test_flat_box_top_seals_and_lifts(make_cell, kin):
    box = ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.5, 0.0, None))
    cell = make_cell(objects=[box])
    attempt = suction_attempt(cell, kin, (0.5, 0.0), 0.05)
    assert attempt.outcome is SuctionOutcome.SEALED, attempt.detail
    assert cell.hand.vacuum_sealed()
    lift(cell, kin, (0.5, 0.0), 0.25)
    z = cell.world.body_pose(cell.bodies["box"])[2, 3]
    assert z > 0.15, "the sealed box rises with the cup"
    assert cell.hand.vacuum_sealed()
    cell.hand.set_vacuum(False)
    cell.world.advance(1.0)
    assert cell.hand.last_suction().outcome is SuctionOutcome.RELEASED
    assert cell.world.body_pose(cell.bodies["box"])[2, 3] < 0.05, "released, it falls"


def test_cup_over_two_touching_boxes_does_not_seal(make_cell, kin):
    boxes = [
        ObjectSpec("a", "box", (0.05, 0.05, 0.05), "red", (0.5, -0.025, None)),
        ObjectSpec("b", "box", (0.05, 0.05, 0.05), "blue", (0.5, 0.025, None)),
    ]
    cell = make_cell(objects=boxes)
    attempt = suction_attempt(cell, kin, (0.5, 0.0), 0.05)
    assert attempt.outcome is SuctionOutcome.TWO_OBJECTS
    assert "2 bodies" in attempt.detail
    assert not cell.hand.vacuum_sealed()


def test_tilted_box_beyond_the_angle_limit_does_not_seal(make_cell, kin):
    # a box leaning 40 deg on a wedge (the limit is 30 deg)
    angle = np.radians(40.0)
    wedge = ObjectSpec("wedge", "prism", (0.10, 0.10, 0.05 * np.tan(angle)), "yellow", (0.5, 0.0, None),
                       mass=2.0, friction=1.0)
    slope_mid = np.array([0.5 - 0.025, 0.0, 0.05 * np.tan(angle) / 2])
    normal = np.array([-np.sin(angle), 0.0, np.cos(angle)])
    centre = slope_mid + normal * 0.015
    box = ObjectSpec("box", "box", (0.05, 0.05, 0.03), "green", tuple(centre), rpy=(0.0, -angle, 0.0),
                     friction=1.0)
    cell = make_cell(objects=[wedge, box])
    top_centre = cell.world.body_pose(cell.bodies["box"]) @ np.array([0, 0, 0.015, 1.0])
    hand = cell.hand
    move_cup_over(cell, kin, top_centre[:2], top_centre[2] + 0.06)
    run_until_done(cell, hand.move_rod(COMPOSITE_HAND.rod_travel))
    hand.set_vacuum(True)
    cell.world.advance(0.1)
    attempt = hand.last_suction()
    assert attempt.outcome is SuctionOutcome.TILTED, attempt.detail
    assert not hand.vacuum_sealed()


def test_over_heavy_object_drops(make_cell, kin):
    heavy = ObjectSpec("heavy", "box", (0.05, 0.05, 0.05), "blue", (0.5, 0.0, None), mass=8.0)
    cell = make_cell(objects=[heavy])
    assert suction_attempt(cell, kin, (0.5, 0.0), 0.05).outcome is SuctionOutcome.SEALED
    lift(cell, kin, (0.5, 0.0), 0.25)
    attempt = cell.hand.last_suction()
    assert attempt.outcome is SuctionOutcome.TOO_HEAVY, attempt.detail
    assert not cell.hand.vacuum_sealed()
    assert cell.world.body_pose(cell.bodies["heavy"])[2, 3] < 0.05


def test_same_seed_gives_the_same_scene(make_cell):
    def scene(seed):
        specs = random_objects(np.random.default_rng(seed), 8, (0.5, 0.0), (0.3, 0.3))
        cell = make_cell(objects=specs, settle=1.5)
        return np.array([s.pose[:3, 3] for s in cell.ground_truth()])

    a, b, c = scene(3), scene(3), scene(4)
    np.testing.assert_allclose(a, b, atol=1e-9)
    assert np.abs(a - c).max() > 0.01


def test_removed_object_is_accounted_for(make_cell):
    cell = make_cell(objects=[ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.5, 0.0, None))])
    cell.remove_object("box")
    (state,) = cell.ground_truth()
    assert state.location == "removed"


def test_object_spec_validation():
    with pytest.raises(ValueError, match="shape 'sphere'"):
        ObjectSpec("x", "sphere", (0.05, 0.05, 0.05), "red", (0.5, 0, None))
    with pytest.raises(ValueError, match="size"):
        ObjectSpec("x", "box", (0.5, 0.05, 0.05), "red", (0.5, 0, None))
    with pytest.raises(ValueError, match="class 'purple'"):
        ObjectSpec("x", "box", (0.05, 0.05, 0.05), "purple", (0.5, 0, None))


def test_a_replica_given_the_pose_state_renders_the_same_frame(make_cell):
    """What the ur-emulated camera does: a cell built the same way, unsettled, takes the poses of
    the emulator's cell (arm moved, objects settled, one removed) and renders the same image."""
    specs = random_objects(np.random.default_rng(5), 5, (0.5, 0.0), (0.25, 0.25))
    source = make_cell(objects=specs, settle=1.0, seed=2)
    replica = make_cell(objects=specs, settle=0.0, seed=2)
    source.arm.servo(source.arm.joint_positions() + 0.15, np.zeros(6))
    source.world.advance(0.5)
    source.remove_object(specs[0].name)
    before = replica.robot.camera.capture()
    replica.apply_pose_state(source.pose_state())
    assert replica.pose_state()["objects"].keys() == source.pose_state()["objects"].keys()
    np.testing.assert_allclose(replica.pose_state()["robot"], source.pose_state()["robot"], atol=1e-9)
    a, b = source.robot.camera.capture(), replica.robot.camera.capture()
    np.testing.assert_array_equal(a.depth, b.depth)
    np.testing.assert_array_equal(a.rgb, b.rgb)
    assert np.abs(before.depth - b.depth).max() > 0.01  # the poses made the difference
