"""Whether the arm hides the workspace from the camera (skills.arm_view): the model's answers where
the answer is plain, and, on the simulated camera, a frame taken where it says "hides nothing" shows
the workspace as a frame from the observation pose does."""

from __future__ import annotations

import numpy as np
import pytest

from robots.description import CUP_TIP_FRAME
from robots.layout import CellLayout
from robots.objects import ObjectSpec
from skills.arm_view import MIN_SEEN_HEIGHT, arm_hides_workspace, arm_spheres, seen_height
from skills.kinematics import Kinematics
from skills.motion import pose, yaw_down
from skills.workspace import workspace_mask

LAYOUT = CellLayout()
HOME = np.asarray(LAYOUT.home_joints)


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics()


def joints_at(kin: Kinematics, xyz) -> np.ndarray:
    """The arm's joints with the cup face at ``xyz`` (m), pointing down, from the observation pose."""
    solved = kin.ik(pose(np.asarray(xyz, float), yaw_down(0.0)), HOME, frame=CUP_TIP_FRAME)
    assert solved.success, solved.message
    return solved.q


def hides(kin: Kinematics, q: np.ndarray, height: float = seen_height(None), layout: CellLayout = LAYOUT) -> bool:
    return arm_hides_workspace(kin, q, np.eye(4), layout.camera.world_T_camera(), layout.workspace_bounds(), height)


def test_the_observation_pose_hides_nothing_and_a_hand_over_the_workspace_hides_it(kin):
    assert not hides(kin, HOME)
    for xyz in ((0.5, 0.0, 0.25), (0.3, 0.2, 0.3), (0.7, -0.2, 0.1), (0.5, 0.0, 0.6)):
        assert hides(kin, joints_at(kin, xyz)), xyz


def test_a_hand_low_beside_the_workspace_hides_nothing_but_a_tall_view_or_a_bigger_workspace_it_does(kin):
    at_bin = joints_at(kin, (0.25, -0.42, 0.15))  # over the default layout's right bin
    assert not hides(kin, at_bin)
    assert hides(kin, at_bin, height=0.6), "seen up to 60 cm, the view's outline reaches the hand"
    wide = CellLayout(workspace_size=(0.45, 0.75))
    assert hides(kin, at_bin, layout=wide), "a workspace reaching to the bin"
    assert seen_height(None) == seen_height(0.02) == pytest.approx(MIN_SEEN_HEIGHT + 0.05)
    assert seen_height(0.2) == pytest.approx(0.25)


def test_the_spheres_cover_the_chain_and_the_base_pose_moves_them(kin):
    centres, radii = arm_spheres(kin, HOME)
    chain = kin.chain_points(HOME)
    for point in chain:
        assert np.min(np.linalg.norm(centres - point, axis=1)) < 1e-9, "every joint and hand frame is a centre"
    assert np.all(np.linalg.norm(np.diff(centres, axis=0), axis=1) <= 0.02 + 1e-9)
    assert radii.max() > radii.min(), "the hand's spheres are the larger"
    at_bin = joints_at(kin, (0.25, -0.42, 0.15))
    moved = np.eye(4)
    moved[:3, 3] = [0.25, 0.42, 0.0]  # the same arm on a base 25 cm further out, 42 cm to the left
    assert arm_hides_workspace(kin, at_bin, moved, LAYOUT.camera.world_T_camera(), LAYOUT.workspace_bounds(),
                               seen_height(None)), "the hand is then over the workspace"


def test_a_frame_taken_where_the_arm_hides_nothing_shows_the_workspace_as_from_the_observation_pose(kin, make_cell):
    objects = [ObjectSpec("edge", "box", (0.05, 0.05, 0.05), "red", (0.3, -0.2, None)),
               ObjectSpec("middle", "box", (0.05, 0.05, 0.08), "blue", (0.5, 0.0, None))]
    cell = make_cell(objects=objects, layout=LAYOUT)
    camera, arm = cell.robot.camera, cell.arm
    home = camera.capture()
    mask = workspace_mask(home, LAYOUT)
    for xyz in ((0.25, -0.42, 0.15), (0.5, -0.4, 0.1)):  # over the right bin; low beside the workspace
        beside = joints_at(kin, xyz)
        assert not hides(kin, beside), xyz
        arm.reset(beside)
        frame = camera.capture()
        assert np.array_equal(frame.depth[mask], home.depth[mask]) and np.array_equal(frame.rgb[mask], home.rgb[mask])
    assert not np.array_equal(frame.depth, home.depth), "the hand is in the frame there, outside the workspace"
    over = joints_at(kin, (0.32, -0.18, 0.2))
    assert hides(kin, over)
    arm.reset(over)
    assert not np.array_equal(camera.capture().depth[mask], home.depth[mask]), "there the hand is in the way"
