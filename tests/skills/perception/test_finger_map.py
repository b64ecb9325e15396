"""The finger grasp map on ray-cast depth images of boxes (no simulator)."""

from __future__ import annotations

import numpy as np
import pytest

from robots.description import COMPOSITE_HAND
from robots.layout import CellLayout
from skills.perception.finger_map import GRIP_LEVELS, finger_grasp_map
from skills.perception.synthetic import box_on_table, render_boxes

BOUNDS = CellLayout().workspace_bounds()
THIN = (0.025, 0.10, 0.05)  # a 2.5 cm wide box, 10 cm long, 5 cm tall


def grasp_map(boxes):
    return finger_grasp_map(render_boxes(boxes), BOUNDS, COMPOSITE_HAND)


def yaw_error(a: float, b: float) -> float:
    """Angle between two closing axes (the fingers are symmetric: modulo 180°), rad."""
    d = (a - b) % np.pi
    return float(min(d, np.pi - d))


def score_near(grasps, xy, radius=0.02, yaw=None) -> float:
    """Best score of the candidates within ``radius`` m of ``xy`` (closing along ``yaw`` if given)."""
    near = np.linalg.norm(grasps.xy - np.asarray(xy), axis=1) < radius
    if yaw is not None:
        near &= np.array([yaw_error(y, yaw) < np.radians(6) for y in grasps.yaw], bool)
    return float(grasps.score[near].max()) if np.any(near) else 0.0


def test_a_thin_box_is_pinched_across_its_width():
    grasps = grasp_map([box_on_table(0.5, 0.0, THIN)])
    best = grasps.best
    assert best is not None and best.score > 0.9
    assert yaw_error(best.yaw, 0.0) < np.radians(6), "closing along the 2.5 cm side (world x)"
    assert best.width == pytest.approx(0.025, abs=0.004)
    assert best.position[:2] == pytest.approx([0.5, 0.0], abs=0.01)
    assert best.top_height == pytest.approx(0.05, abs=0.003)
    assert best.tip_height in GRIP_LEVELS and 0.012 <= best.top_height - best.tip_height <= 0.035
    assert best.width < best.open_width <= COMPOSITE_HAND.finger_max_width
    # its length (10 cm) plus the margins does not fit the 11 cm opening
    along = np.array([yaw_error(y, np.pi / 2) < np.radians(6) for y in grasps.yaw])
    assert not np.any(along & (grasps.score > 0))


@pytest.mark.parametrize("yaw_deg", [20.0, 45.0, -60.0])
def test_the_closing_axis_follows_the_object_yaw(yaw_deg):
    yaw = np.radians(yaw_deg)
    best = grasp_map([box_on_table(0.48, 0.03, THIN, yaw=yaw)]).best
    assert best is not None and best.score > 0.6
    assert yaw_error(best.yaw, yaw) <= np.radians(180 / 16 / 2 + 1), "the nearest of the 16 directions"
    assert best.position[:2] == pytest.approx([0.48, 0.03], abs=0.012)


def test_a_box_wider_than_the_opening_scores_zero():
    grasps = grasp_map([box_on_table(0.5, 0.0, (0.12, 0.12, 0.05))])
    assert grasps.best is None
    assert not np.any(grasps.score > 0)


def test_a_neighbour_touching_on_the_grasp_side_spoils_the_grasp():
    alone = grasp_map([box_on_table(0.5, 0.0, THIN)])
    # a 12 cm wide block (itself too wide to pinch) touching the thin box's long face: the
    # fingers cannot come down between them, and closing would take both
    wide = box_on_table(0.5 + 0.0125 + 0.06, 0.0, (0.12, 0.12, 0.07))
    touching = grasp_map([box_on_table(0.5, 0.0, THIN), wide])
    assert score_near(alone, [0.5, 0.0]) > 0.9
    assert score_near(touching, [0.5, 0.0]) < 0.2
    # the same block 4 cm away leaves room for a finger
    apart = grasp_map([box_on_table(0.5, 0.0, THIN), box_on_table(0.5 + 0.0125 + 0.04 + 0.06, 0.0, (0.12, 0.12, 0.07))])
    assert score_near(apart, [0.5, 0.0]) > 0.9


def test_a_neighbour_beside_the_finger_footprint_lowers_the_score():
    # a low wide slab 8 mm from the thin box face: the open pad (1.5 cm gap) would land on it
    slab = box_on_table(0.5 + 0.0125 + 0.008 + 0.05, 0.0, (0.10, 0.10, 0.03))
    grasps = grasp_map([box_on_table(0.5, 0.0, THIN), slab])
    assert score_near(grasps, [0.5, 0.0]) < 0.5


def test_an_empty_table_has_no_grasp():
    grasps = grasp_map([])
    assert grasps.best is None and grasps.score.size == 0


def test_a_colour_edge_tells_two_touching_objects_of_the_same_height_apart():
    # a thin box with a 5 cm cube of the same height against its long face: one 7.5 cm wide block
    # to the depth image, two objects where their colours differ
    thin = box_on_table(0.5, 0.0, THIN, color=(200, 40, 30))
    cube_at = (0.5 + 0.0125 + 0.025, 0.0)
    same = grasp_map([thin, box_on_table(*cube_at, (0.05, 0.05, 0.05), color=(200, 40, 30))])
    other = grasp_map([thin, box_on_table(*cube_at, (0.05, 0.05, 0.05), color=(40, 160, 50))])
    across_both = [0.5 + 0.025, 0.0]
    assert score_near(same, across_both, radius=0.01, yaw=0.0) > 0.7, "one colour: the pair looks like one block"
    assert score_near(other, across_both, radius=0.01, yaw=0.0) == 0.0
    assert other.best is not None and yaw_error(other.best.yaw, np.pi / 2) < np.radians(6), "the cube alone"


def walls_round(x: float, y: float, outer: float, height: float, floor: float = 0.004, wall: float = 0.006):
    """A square box open at the top (a tray's or a mug's shape): four walls ``outer`` m across on a floor."""
    inner = outer - 2 * wall
    return [box_on_table(x, y, (outer, outer, floor)),
            *(box_on_table(x + dx, y + dy, size) for dx, dy, size in (
                (-(outer - wall) / 2, 0.0, (wall, outer, height)), ((outer - wall) / 2, 0.0, (wall, outer, height)),
                (0.0, -(outer - wall) / 2, (inner, wall, height)), (0.0, (outer - wall) / 2, (inner, wall, height))))]


def test_the_fingers_close_on_the_walls_round_a_hollow():
    grasps = grasp_map(walls_round(0.5, 0.0, 0.08, 0.03))
    middle = np.linalg.norm(grasps.xy - [0.5, 0.0], axis=1) < 0.01  # across the middle, the hollow between the pads
    assert middle.any() and grasps.score[middle].max() > 0.5
    across = grasps.grasp(int(np.flatnonzero(middle)[np.argmax(grasps.score[middle])]))
    assert across.width == pytest.approx(0.08, abs=0.008)


def test_a_raised_middle_is_one_object_a_single_step_two():
    # a standing bottle's shape: a 6 cm body 7 cm tall, a 2.4 cm neck and cap to 10 cm
    bottle = [box_on_table(0.5, 0.0, (0.06, 0.06, 0.07)), box_on_table(0.5, 0.0, (0.024, 0.024, 0.10))]
    assert score_near(grasp_map(bottle), [0.5, 0.0], radius=0.01) > 0.7
    # two touching boxes of different heights, one colour: a single step inside what the pads would hold
    pair = [box_on_table(0.5 - 0.02, 0.0, (0.04, 0.05, 0.05)), box_on_table(0.5 + 0.02, 0.0, (0.04, 0.05, 0.035))]
    assert score_near(grasp_map(pair), [0.5, 0.0], radius=0.01, yaw=0.0) == 0.0
