"""The seal model on everyday products: a reason for every surface the cup cannot seal on.

The cup is pressed (``SimCell.suction_label``: the seal model's verdict, nothing moves) on curved,
narrow, hollow and edged surfaces of library products: a lying bottle's side (the bellows follow
its curve), a tube thinner than the cup, a mug's rim, a flat envelope's edge.
"""

from __future__ import annotations

import numpy as np
import pytest

from robots.interface import SuctionOutcome
from robots.objects import model_object
from robots.pybullet import build_sim_cell
from robots.pybullet.bullet import pb

pytestmark = pytest.mark.slow

PRODUCTS = {  # name: (identity, where)
    "bottle": ("everyday:bottles:173", (0.40, -0.12)),  # lying, 42 mm across
    "tube": ("everyday:tubes:188", (0.40, 0.12)),  # lying, 25 mm thick: thinner than the 32 mm cup
    "mug": ("everyday:mugs:171", (0.60, -0.10)),
    "envelope": ("everyday:boxes:176", (0.60, 0.12)),  # 52 x 44 x 10 mm
}


@pytest.fixture(scope="module")
def products():
    specs = [model_object(name, identity, "red", (*xy, None)) for name, (identity, xy) in PRODUCTS.items()]
    sim = build_sim_cell(objects=specs)
    yield sim
    sim.close()


def cup_down_at(sim, xy: tuple[float, float], height: float | None = None) -> np.ndarray:
    """The cup face looking straight down at ``xy`` (m), ``height`` m above the table (default: 1 mm
    above the highest surface there)."""
    if height is None:
        height = pb.rayTest([xy[0], xy[1], 0.5], [xy[0], xy[1], -0.1], physicsClientId=sim.world.client)[0][3][2]
        height += 0.001
    cup = np.eye(4)
    cup[:3, :3] = np.diag([1.0, -1.0, -1.0])
    cup[:3, 3] = [xy[0], xy[1], height]
    return cup


def centre(sim, name: str) -> np.ndarray:
    return sim.world.body_pose(sim.bodies[name])[:2, 3]


def test_the_bellows_follow_a_bottles_curve(products):
    outcome, reason, body = products.suction_label(cup_down_at(products, centre(products, "bottle")))
    assert outcome is SuctionOutcome.SEALED and body == "bottle", reason
    assert "bellows" in reason


def test_a_tube_thinner_than_the_cup_is_curved_beyond_the_bellows_or_too_small(products):
    outcome, reason, _ = products.suction_label(cup_down_at(products, centre(products, "tube")))
    assert outcome in (SuctionOutcome.CURVED, SuctionOutcome.TOO_SMALL), reason


def test_a_mugs_rim_is_too_small_and_its_inside_bottom_seals(products):
    middle = centre(products, "mug")
    wall = [p for p in np.linspace(0.025, 0.045, 41)
            if products.suction_label(cup_down_at(products, middle + [p, 0.0]))[0] is not SuctionOutcome.SEALED]
    outcome, reason, _ = products.suction_label(cup_down_at(products, middle + [wall[len(wall) // 2], 0.0]))
    assert outcome is SuctionOutcome.TOO_SMALL, reason
    assert "narrower than it" in reason


def test_the_cup_over_an_envelopes_edge_is_over_an_edge_not_over_two_objects(products):
    middle = centre(products, "envelope")
    assert products.suction_label(cup_down_at(products, middle))[0] is SuctionOutcome.SEALED
    outcome, reason, _ = products.suction_label(cup_down_at(products, middle + [0.022, 0.0]))
    assert outcome is SuctionOutcome.EDGE, reason
    assert "over the edge" in reason
    outcome, reason, _ = products.suction_label(cup_down_at(products, middle + [0.034, 0.0], height=0.011))
    assert outcome is SuctionOutcome.EDGE and "middle is over the table" in reason, reason


def test_the_object_under_a_point_is_the_one_whose_surface_is_there(products):
    end = centre(products, "bottle") + [0.06, 0.0]  # near the end of the 14 cm lying bottle, 6 cm from its centre
    top = cup_down_at(products, end)[:3, 3]
    assert products.object_under(top) == "bottle"
    assert products.object_under(np.array([0.5, 0.0, 0.0])) is None, "the table is no object"
