"""The shipped scenes hold still, and every object of the experiments' scenes can be lifted alone.

Every shipped scene, built in the simulator (its 1 s settle), keeps all objects in the workspace
and still: none moves more than 3 mm in 2 s more (a scene that is still settling or collapsing
when the camera looks would make every run differ); the hand-placed tight arrangements of
``scenarios/mixed_tight`` also end within 5 mm of where their files put them
(:func:`cell.scenes.settle.settle_check`).

The experiments count removals (paper-sim) and lifts (paper-real); an object the hand could never
lift, even alone on the table, would make a scene fail whatever the push policy does.  So each
distinct object of the scenes, alone on the table as it would lie flat, must give an analytic map
whose Φ passes the threshold (``scenarios/challenging`` and ``situations``: paper-sim removes an
object only then), or whose best point the cup seals on (``scenarios/clutter10`` and
``mixed_tight``: paper-real lifts for real, and pushes at most 5 times before it lifts anyway; a
long face such as an 8 x 4 cm kerb looks like two touching cubes to Φ); and the random drops of the
robot scenes must draw liftable boxes.

Finger-only objects: in ``mixed_tight`` an object alone without a flat top of at least 4 x 4 cm
facing up (thin boxes, prisms, lying cans, discs on edge: :func:`cell.scenes.toy_blocks.finger_only`,
marked ``# finger-only`` in the files) has no face the cup seals on; only the fingers can take it,
so alone it is only checked to rest still in the workspace.  Alone, an object keeps its roll (a
lying can stays lying) but not its pitch (a leaning board lies flat on its face).

``scenarios/everyday`` holds the object library's test identities only, at the poses the simulator
settled them into (they end within 5 mm of them); what each product's lift gives alone is
``benchmarks/objects.py``'s to measure.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from cell.scenario import load_scenario
from cell.scenes.mixed_tight import MAX_SHIFT_M
from cell.scenes.toy_blocks import finger_only
from robots.description import COMPOSITE_HAND
from robots.interface import SuctionOutcome
from robots.objects.everyday import PRODUCTS
from robots.objects.library import split_of
from skills.lift_point import lift_point_from_pixel
from skills.perception.analytic import analytic_affordance
from skills.perception.phi import PhiConfig, evaluate_phi

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
FILES = [path for folder in ("challenging", "situations", "clutter10", "mixed_tight")
         for path in sorted((SCENARIOS / folder).glob("*.yaml"))]
#: Folders whose objects are judged by a real lift (the seal model) rather than Φ.
LIFTED_FOLDERS = ("clutter10", "mixed_tight")
#: Smallest side of a box footprint the cup seals on reliably (4 mm of rim margin at 40 mm).
MIN_LIFTABLE_SIDE_M = 0.04


ALL_FILES = sorted(SCENARIOS.rglob("*.yaml"))


def test_the_tight_test_set_has_twelve_scenes_of_3_to_8_objects_with_finger_only_ones():
    files = sorted((SCENARIOS / "mixed_tight").glob("*.yaml"))
    assert len(files) >= 12
    for path in files:
        scenario = load_scenario(path)
        marked = {line.split("name: ")[1].split(",")[0] for line in path.read_text().splitlines()
                  if line.rstrip().endswith("# finger-only")}
        assert 3 <= len(scenario.objects) <= 8 and scenario.random_drop is None, path.name
        assert scenario.protocol == "paper-real", path.name
        assert marked == {o.name for o in scenario.objects if finger_only(o)} and marked, path.name
    shapes = [o for path in files for o in load_scenario(path).objects]
    assert sum(o.shape == "prism" for o in shapes) >= 6 and sum(min(o.size) <= 0.025 for o in shapes) >= 12


def test_the_everyday_test_set_has_twenty_clutters_of_ten_test_products():
    files = sorted((SCENARIOS / "everyday").glob("*.yaml"))
    assert len(files) == 20
    families = set()
    for path in files:
        scenario = load_scenario(path)
        assert scenario.protocol == "paper-real" and len(scenario.objects) == 10, path.name
        assert {split_of(o.model) for o in scenario.objects} == {"test"}, path.name
        assert sum(o.position[2] is not None for o in scenario.objects) >= 1, path.name  # stacked or leaning
        families |= {o.model.split(":")[1] for o in scenario.objects}
    assert families == set(PRODUCTS)


@pytest.mark.parametrize("path", ALL_FILES, ids=lambda p: str(p.relative_to(SCENARIOS)))
def test_each_shipped_scene_settles_in_the_workspace(settle, path):
    scenario = load_scenario(path)
    check = settle(scenario.object_specs(), scenario.layout(), seed=scenario.seed)
    shift = MAX_SHIFT_M if path.parent.name in ("mixed_tight", "everyday") else None
    assert not check.problems(shift_m=shift), f"{path.name}: {check.problems(shift_m=shift)}"


def _alone(spec):
    """``spec`` alone at the workspace centre: its roll kept (on its side stays on its side), no pitch."""
    z = spec.position[2] if spec.rpy[0] != 0.0 else None
    return replace(spec, position=(0.5, 0.0, z), rpy=(spec.rpy[0], 0.0, spec.rpy[2]))


def _distinct_objects():
    """(folder/file, spec alone) of each distinct (folder, shape, size, roll) among the explicit objects of FILES."""
    seen = {}
    for path in FILES:
        for spec in load_scenario(path).objects:
            alone = _alone(spec)
            key = (path.parent.name, spec.shape, spec.size, round(alone.rpy[0], 3))
            seen.setdefault(key, (f"{path.parent.name}/{path.name}", alone))
    return list(seen.values())


@pytest.mark.parametrize(("source", "spec"), _distinct_objects(), ids=lambda v: getattr(v, "name", v))
def test_each_shipped_object_alone_is_liftable(settle, make_cell, source, spec):
    what = f"{source}: {spec.name} {spec.shape} {spec.size} alone"
    if source.startswith("mixed_tight/") and finger_only(spec):  # only fingers take it: it must rest still
        problems = settle([spec]).problems()
        assert not problems, f"{what}: {problems}"
        return
    sim = make_cell(objects=[spec])
    frame = sim.robot.camera.capture()
    result = evaluate_phi(analytic_affordance(frame))
    if not source.startswith(LIFTED_FOLDERS):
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
    assert drop.size[0] >= MIN_LIFTABLE_SIDE_M, f"{path.name}: sides from {drop.size[0]} m"
