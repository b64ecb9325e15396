"""Where the hand can come down: the palm over a hollow, a finger over a tall neighbour (ray-cast frames)."""

from __future__ import annotations

import numpy as np
import pytest

from robots.description import COMPOSITE_HAND
from robots.layout import CellLayout
from skills.grasp import hand_clearance
from skills.lift_point import GraspError, lift_point_from_pixel
from skills.perception.reach import YAWS, reach_map
from skills.perception.synthetic import box_on_table, render_boxes

BOUNDS = CellLayout().workspace_bounds()


def reach_of(boxes):
    frame = render_boxes(boxes)
    return frame, reach_map(frame, BOUNDS, COMPOSITE_HAND, hand_clearance(COMPOSITE_HAND))


def pixel_of(frame, point) -> tuple[int, int]:
    row, col = frame.project(np.asarray(point, float))
    return int(round(row)), int(round(col))


def test_a_lone_box_is_reached_at_every_yaw():
    _, reach = reach_of([box_on_table(0.5, 0.0, (0.06, 0.06, 0.04))])
    assert reach.clear_yaws(np.array([0.5, 0.0, 0.04])).all()


def test_the_palm_cannot_come_down_into_a_deep_hollow():
    # a 6 cm square floor 1 cm up, walled 9 cm high: a mug's inside
    walls = [box_on_table(0.5 + dx, dy, size) for dx, dy, size in (
        (-0.04, 0.0, (0.01, 0.09, 0.09)), (0.04, 0.0, (0.01, 0.09, 0.09)),
        (0.0, -0.04, (0.07, 0.01, 0.09)), (0.0, 0.04, (0.07, 0.01, 0.09)))]
    frame, reach = reach_of([box_on_table(0.5, 0.0, (0.07, 0.07, 0.01)), *walls])
    floor = np.array([0.5, 0.0, 0.01])
    assert not reach.clear_yaws(floor).any()
    assert not reach.reachable(floor[None])[0]
    with pytest.raises(GraspError, match="cannot come down"):
        lift_point_from_pixel(frame, pixel_of(frame, floor), COMPOSITE_HAND.cup_radius, COMPOSITE_HAND.max_seal_angle,
                              reach=reach, opening=COMPOSITE_HAND.finger_max_width)
    # a shallow one (walls 4 cm over the floor): the palm clears them
    low = [box_on_table(0.5 + dx, dy, size) for dx, dy, size in (
        (-0.04, 0.0, (0.01, 0.09, 0.05)), (0.04, 0.0, (0.01, 0.09, 0.05)))]
    _, shallow = reach_of([box_on_table(0.5, 0.0, (0.07, 0.07, 0.01)), *low])
    assert shallow.clear_yaws(floor).any()


def test_the_fingers_turn_away_from_a_tall_neighbour():
    # a 3 cm tall box, a 12 cm post 6 cm from it along +x: a finger over the post at closing axis along x
    frame, reach = reach_of([box_on_table(0.5, 0.0, (0.05, 0.05, 0.03)), box_on_table(0.56, 0.0, (0.03, 0.03, 0.12))])
    top = np.array([0.5, 0.0, 0.03])
    clear = reach.clear_yaws(top)
    assert not clear[0] and clear[list(np.degrees(YAWS)).index(90.0)]
    lift = lift_point_from_pixel(frame, pixel_of(frame, top), COMPOSITE_HAND.cup_radius, COMPOSITE_HAND.max_seal_angle,
                                 reach=reach, opening=COMPOSITE_HAND.finger_max_width)
    assert lift.turn_for_clearance and lift.needs_yaw(COMPOSITE_HAND.finger_max_width)
    assert abs(np.cos(lift.closing_yaw)) < np.cos(np.radians(30)), "the closing axis turns away from the post"
