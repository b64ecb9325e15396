"""The shipped scenes hold still, and every object of the experiments' scenes can be lifted alone.

Every shipped scene, built in the simulator (its 1 s settle), keeps all objects in the workspace
and still: none moves more than 3 mm in 2 s more (a scene that is still settling or collapsing
when the camera looks would make every run differ).

The experiments count removals (paper-sim) and lifts (paper-real); an object the hand could never
lift, even alone on the table, would make a scene fail whatever the push policy does.  So each
distinct object of the scenes, alone on the table as it would lie flat, must give an analytic map
whose Φ passes the threshold (``scenarios/challenging`` and ``situations``: paper-sim removes an
object only then), or whose best point the cup seals on (``scenarios/clutter10``: paper-real lifts for real, and pushes
at most 5 times before it lifts anyway; a long face such as an 8 x 4 cm kerb looks like two
touching cubes to Φ); and the random drops of the robot scenes must draw liftable boxes.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cell.scenario import load_scenario
from robots.description import COMPOSITE_HAND
from robots.interface import SuctionOutcome
from skills.grasp import lift_point_from_pixel
from skills.perception.analytic import analytic_affordance
from skills.perception.phi import PhiConfig, evaluate_phi

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
FILES = [path for folder in ("challenging", "situations", "clutter10")
         for path in sorted((SCENARIOS / folder).glob("*.yaml"))]
#: Smallest side of a box footprint the cup seals on reliably (4 mm of rim margin at 40 mm).
MIN_LIFTABLE_SIDE_M = 0.04


ALL_FILES = sorted(SCENARIOS.rglob("*.yaml"))


@pytest.mark.parametrize("path", ALL_FILES, ids=lambda p: str(p.relative_to(SCENARIOS)))
def test_each_shipped_scene_settles_in_the_workspace(make_cell, path):
    scenario = load_scenario(path)
    sim = make_cell(scenario.layout(), scenario.object_specs(), seed=scenario.seed)
    before = {state.name: state.pose[:3, 3].copy() for state in sim.ground_truth()}
    sim.world.advance(2.0)
    after = sim.ground_truth()
    assert {state.location for state in after} == {"workspace"}, [(s.name, s.location) for s in after]
    moved = {s.name: round(float(np.linalg.norm(s.pose[:3, 3] - before[s.name])), 4) for s in after}
    assert max(moved.values()) < 0.003, f"{path.name}: still moving after the settle: {moved}"


def _distinct_objects():
    """(folder/file, spec) of each distinct (folder, shape, size) among the explicit objects of FILES."""
    seen = {}
    for path in FILES:
        for spec in load_scenario(path).objects:
            seen.setdefault((path.parent.name, spec.shape, spec.size), (f"{path.parent.name}/{path.name}", spec))
    return list(seen.values())


@pytest.mark.parametrize(("source", "spec"), _distinct_objects(), ids=lambda v: getattr(v, "name", v))
def test_each_shipped_object_alone_is_liftable(make_cell, source, spec):
    flat = replace(spec, position=(0.5, 0.0, None), rpy=(0.0, 0.0, spec.rpy[2]))
    sim = make_cell(objects=[flat])
    frame = sim.robot.camera.capture()
    result = evaluate_phi(analytic_affordance(frame))
    what = f"{source}: {spec.name} {spec.shape} {spec.size} alone"
    if not source.startswith("clutter10/"):
        assert result.phi > PhiConfig().threshold, f"{what}: Φ {result.phi:.3f}"
    else:
        assert result.v_max > 0.5, f"{what}: v_M {result.v_max:.2f}"
        lift = lift_point_from_pixel(frame, result.p_max, COMPOSITE_HAND.cup_radius, COMPOSITE_HAND.max_seal_angle)
        outcome, reason, body = sim.suction_label(lift.cup_pose(0.0))
        assert outcome is SuctionOutcome.SEALED and body == spec.name, f"{what}: {reason}"


@pytest.mark.parametrize("path", [p for p in FILES if load_scenario(p).random_drop], ids=lambda p: p.stem)
def test_random_drops_draw_liftable_boxes(path):
    drop = load_scenario(path).random_drop
    assert set(drop.shapes) == {"box"}, f"{path.name}: prisms have no face the cup seals on, and cylinders roll"
    assert drop.size_range[0] >= MIN_LIFTABLE_SIDE_M, f"{path.name}: sides from {drop.size_range[0]} m"
