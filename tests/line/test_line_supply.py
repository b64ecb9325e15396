"""The simulated supply: totes staged at a placement, drawn from what the orders need, swapped when full."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from cell import registry
from cell.line.supply import FALL_S, OBJECT_SETS, SETTLE_S, SETTLED_SPEED, SimSupply
from cell.scenario.sections import SupplySection
from robots.layout import CellLayout
from robots.objects import ObjectSpec

pytestmark = pytest.mark.slow


def test_the_object_sets_are_the_ones_a_scenario_may_name():
    assert tuple(OBJECT_SETS) == registry.SUPPLY_SETS


def in_workspace(sim) -> Counter:
    return Counter(s.cls for s in sim.ground_truth() if s.location == "workspace")


def test_a_low_table_gets_a_tote_of_what_the_orders_need_and_a_full_one_is_swapped(make_cell):
    layout = CellLayout()
    sim = make_cell(layout, [ObjectSpec("g0", "box", (0.05, 0.05, 0.05), "green", (0.5, 0.0, None)),
                             ObjectSpec("g1", "box", (0.05, 0.05, 0.05), "green", (0.5, 0.1, None))])
    settings = SupplySection(tote=6, when="low", low=4, draw="orders", max_on_table=10)
    supply = SimSupply(settings, sim, layout, np.random.default_rng(0))
    assert supply.after_placement(0.0, {"red": 3})  # two objects left, below low: a tote of red
    assert in_workspace(sim) == {"green": 2, "red": 6}
    assert not supply.after_placement(0.0, {"red": 2})  # enough there, and red is there
    assert supply.after_placement(0.0, {"blue": 1})  # blue is not there and 8 + 6 > 10: the old tote leaves first
    assert in_workspace(sim) == {"blue": 6}
    assert list(supply.fates.values()) == ["returned with tote 1"] * 8 and supply.totes == 2
    assert supply.take_handoff([0.5, 0.0, 0.0], "purple") is not None  # nothing of that class near: the nearest
    assert in_workspace(sim) == {"blue": 5}


def test_a_starved_cell_waits_the_delay_and_the_settling(make_cell):
    layout = CellLayout()
    sim = make_cell(layout, [])
    supply = SimSupply(SupplySection(tote=3, delay=2.0), sim, layout, np.random.default_rng(1))
    assert supply.request(10.0, {}) and not supply.request(10.5, {})  # one tote at a time
    assert not supply.poll(11.9) and not in_workspace(sim)
    assert not supply.poll(12.0) and sum(in_workspace(sim).values()) == 3  # dropped, settling
    assert supply.poll(13.0) and not supply.on_its_way


def test_a_tote_tipped_in_at_a_placement_holds_the_next_operation_until_its_objects_are_at_rest(make_cell):
    layout = CellLayout()
    sim = make_cell(layout, [])
    supply = SimSupply(SupplySection(tote=4, when="low", low=2), sim, layout, np.random.default_rng(2))
    now = sim.robot.clock.now()
    assert not supply.settling(now), "nothing tipped in yet"
    assert supply.after_placement(now, {})
    assert supply.settling(now), "just dropped: its objects start at rest in the air"
    falling = False
    while supply.settling(sim.robot.clock.now()):
        falling |= sim.fastest_speed() > SETTLED_SPEED
        sim.robot.clock.advance(0.02)
    waited = sim.robot.clock.now() - now
    assert falling and FALL_S <= waited <= SETTLE_S + 0.02
    assert sim.fastest_speed() <= SETTLED_SPEED or waited >= SETTLE_S
