"""What the cell sees of everyday products: their class, where the cup may go, where the fingers may close.

One simulated scene of library products (a tall standing bottle, a mug, a tray, a can) apart on the
table: the classifier reads each one's class from its colour; the suction map the cell uses (the
analytic map where the hand can come down) is zero in the mug, whose walls the palm would meet;
the fingers take the bottle by its neck and the tray across its walls; the scene rests as built.
"""

from __future__ import annotations

import numpy as np
import pytest

from cell.scenes.settle import settle_check
from robots.description import COMPOSITE_HAND
from robots.layout import CellLayout
from robots.objects import model_object
from robots.objects.models import model_geometry
from robots.pybullet import build_sim_cell
from skills.classify import classify_colour
from skills.grasp import hand_clearance
from skills.perception.analytic import analytic_affordance
from skills.perception.depth_filter import prepared
from skills.perception.finger_map import finger_grasp_map
from skills.perception.reach import reach_map

pytestmark = pytest.mark.slow

PRODUCTS = {  # name: (identity, class, where)
    "bottle": ("everyday:bottles:185", "green", (0.38, -0.13)),  # standing, 14.8 cm tall
    "mug": ("everyday:mugs:171", "red", (0.40, 0.12)),
    "tray": ("everyday:trays:173", "blue", (0.62, -0.10)),  # 3.3 cm deep, 8.3 cm across
    "can": ("everyday:cans:170", "yellow", (0.62, 0.12)),
}
SPECS = [model_object(name, identity, cls, (*xy, None)) for name, (identity, cls, xy) in PRODUCTS.items()]


@pytest.fixture(scope="module")
def seen():
    sim = build_sim_cell(objects=SPECS)
    frame = sim.robot.camera.capture()
    centres = {name: sim.world.body_pose(sim.bodies[name])[:3, 3] for name in PRODUCTS}
    sim.close()
    return frame, centres


def pixel_of(frame, point) -> tuple[int, int]:
    row, col = frame.project(np.asarray(point, float))
    return int(round(row)), int(round(col))


def test_the_classifier_reads_each_products_class(seen):
    frame, centres = seen
    for name, (_, cls, _) in PRODUCTS.items():
        top = centres[name].copy()
        top[2] = model_geometry(PRODUCTS[name][0]).extents[2]
        assert classify_colour(frame.rgb, pixel_of(frame, top)).cls == cls, name


def test_the_suction_map_is_zero_where_the_palm_would_meet_a_mugs_walls(seen):
    frame, centres = seen
    affordance = analytic_affordance(frame)
    reach = reach_map(frame, CellLayout().workspace_bounds(), COMPOSITE_HAND, hand_clearance(COMPOSITE_HAND))
    reachable = reach.reachable(prepared(frame).point_cloud())
    row, col = pixel_of(frame, centres["mug"] * [1, 1, 0] + [0, 0, 0.01])  # its inside bottom
    inside = np.s_[row - 3:row + 4, col - 3:col + 4]
    assert affordance[inside].max() > 0.5, "the inside bottom looks like a flat face"
    assert not reachable[inside].any()
    row, col = pixel_of(frame, centres["can"] * [1, 1, 0] + [0, 0, model_geometry(PRODUCTS["can"][0]).extents[2]])
    assert (affordance * reachable)[row - 3:row + 4, col - 3:col + 4].max() > 0.5, "the can's lid stays"


def test_the_fingers_take_a_tall_bottle_by_its_neck_and_a_tray_across_its_walls(seen):
    frame, centres = seen
    grasps = finger_grasp_map(frame, CellLayout().workspace_bounds(), COMPOSITE_HAND)

    def best_near(name):
        near = np.linalg.norm(grasps.xy - centres[name][:2], axis=1) < 0.02
        assert near.any(), name
        return grasps.grasp(int(np.flatnonzero(near)[np.argmax(grasps.score[near])]))

    bottle = best_near("bottle")
    height = model_geometry(PRODUCTS["bottle"][0]).extents[2]
    assert bottle.score >= 0.7 and height - bottle.tip_height <= 0.045, "the top stays clear of the retracted cup"
    tray = best_near("tray")
    across = min(model_geometry(PRODUCTS["tray"][0]).extents[:2])
    assert tray.score > 0.3 and tray.width >= across - 0.005, "the pads close on the walls, the hollow between them"


def test_the_products_rest_as_built():
    assert not settle_check(SPECS).problems(shift_m=0.005)
