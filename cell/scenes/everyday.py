"""Write the shipped test set ``scenarios/everyday/``: clutters of ten everyday products never trained on.

``python -m cell.scenes.everyday [--out scenarios/everyday] [--seed 0]`` writes 20 scenario files
of 10 products each, the paper's robot test on a warehouse's goods: identities of the object
library's ``everyday:test`` split (:mod:`robots.objects.library`; no training or validation run
draws one), mixed families, gathered into a clutter by :class:`cell.scenes.products.ProductClutter`
(groups touching side by side, some products dropped onto others, stacked or leaning), each with
a random one of the four sort classes.  The file holds every product's pose *after* the
simulator settled the drop, so a scene rests as written.  A scene is kept only when

- it is a valid scenario (every product inside the workspace, none inside another);
- settled, it holds products touching (outlines within 3 mm, at least :data:`MIN_TOUCHING` pairs) and
  at least one resting on another (its lowest point 5 mm or more above the table);
- built again from the file it rests as written (:func:`cell.scenes.settle.settle_check`: in the
  workspace, still within 3 mm over 2 s, no product more than 5 mm from its pose).

Protocol paper-real (a test fails after 3 failed lifts in a row at one object and succeeds when all
ten are in their bins), a 0.5 m square workspace (ten products of 3-15 cm need more table than ten
blocks), 80 operations.  Same seed, same files.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from cell.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from cell.scenes.drawing import SORT
from cell.scenes.placing import POSITION_DECIMALS, entry
from cell.scenes.products import ProductClutter
from cell.scenes.settle import settle_check
from robots.objects import ObjectSpec, footprint, overlap_depth
from robots.objects.meshes import rpy_of
from robots.pybullet.cell import build_sim_cell

DEFAULT_OUT = Path(__file__).resolve().parents[2] / "scenarios" / "everyday"
SCENES, PRODUCTS = 20, 10
SPLIT = "everyday:test"
#: The clutter of a test scene: ten products, a share of them dropped onto others.
CLUTTER = ProductClutter(split=SPLIT, count=(PRODUCTS, PRODUCTS), group_size=(1, 3), stacked=0.2, spread_m=0.08,
                         gap_m=(0.0, 0.015))
#: Least pairs of touching products a scene keeps; two outlines closer than TOUCHING_M, m, touch.
MIN_TOUCHING, TOUCHING_M = 2, 0.003
#: A settled product tilted less than FLAT_DEG, degrees, with its lowest point within ON_TABLE_M, m, of
#: the table rests on it.
FLAT_DEG, ON_TABLE_M = 1.0, 0.003
#: Largest distance, m, a product may end from its pose in the file.
MAX_SHIFT_M = 0.005
CELL = {"workspace": {"center": [0.5, 0.0], "size": [0.5, 0.5]},
        "bins": [{"name": "left", "center": [0.25, 0.45], "size": [0.26, 0.26]},
                 {"name": "right", "center": [0.25, -0.45], "size": [0.26, 0.26]}]}
LIMITS = {"max_operations": 80, "max_failed_lifts_same_object": 3, "max_sim_seconds": 1500}
HEADER = """\
# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.
"""


#: What one product of each family is called (names in the files, descriptions).
SINGULAR = {"bottles": "bottle", "boxes": "box", "tubes": "tube", "cans": "can", "mugs": "mug", "trays": "tray",
            "pouches": "pouch"}


def family(spec: ObjectSpec) -> str:
    """The product family of a library product (``everyday:mugs:171`` -> ``mugs``)."""
    return spec.model.split(":")[1]


def named(objects: list[ObjectSpec]) -> list[ObjectSpec]:
    """``objects`` renamed after their family and place in the scene (``mug3``)."""
    return [replace(o, name=f"{SINGULAR[family(o)]}{k}") for k, o in enumerate(objects)]


def describe(objects: list[ObjectSpec], on_others: int, touching: int) -> str:
    """One line naming what the scene holds, e.g. "10 everyday products (3 bottles, 2 boxes, a mug, ...),
    4 touching pairs, 2 on others"."""
    families = Counter(family(o) for o in objects)
    parts = [f"{n} {name}" if n > 1 else f"a {SINGULAR[name]}" for name, n in sorted(families.items())]
    return f"{len(objects)} everyday products ({', '.join(parts)}), {touching} touching pairs, {on_others} on others"


def settled(objects: list[ObjectSpec], scenario: Scenario) -> list[ObjectSpec]:
    """``objects`` at the poses the simulator settles them into (centre of mass and rpy); one that
    ends upright on the table (tilted less than :data:`FLAT_DEG`, its lowest point within
    :data:`ON_TABLE_M` of it) is written as resting there, turned by its yaw."""
    sim = build_sim_cell(scenario.layout(), objects, seed=scenario.seed)
    try:
        poses = {state.name: state.pose for state in sim.ground_truth()}
    finally:
        sim.close()
    out = []
    for spec in objects:
        pose = poses[spec.name]
        roll, pitch, yaw = rpy_of(pose[:3, :3])
        moved = replace(spec, position=tuple(float(v) for v in pose[:3, 3]), rpy=(roll, pitch, yaw))
        if max(abs(roll), abs(pitch)) < np.radians(FLAT_DEG) and moved.position[2] - moved.rest_height < ON_TABLE_M:
            moved = replace(spec, position=(*moved.position[:2], None), rpy=(0.0, 0.0, yaw))
        out.append(moved)
    return out


def contacts(objects: list[ObjectSpec]) -> tuple[int, int]:
    """(products resting on another: lowest point 5 mm or more above the table, touching pairs:
    outlines within :data:`TOUCHING_M`, both on the table)."""
    on_others = [o for o in objects if o.position[2] is not None and o.position[2] - o.rest_height >= 0.005]
    resting = [o for o in objects if o not in on_others]
    outlines = [footprint(o) for o in resting]
    touching = sum(overlap_depth(a, b) > -TOUCHING_M for i, a in enumerate(outlines) for b in outlines[i + 1:])
    return len(on_others), touching


def scenario_data(index: int, objects: list[ObjectSpec], description: str) -> dict:
    """The scenario mapping of file ``index``."""
    return {"name": f"everyday_{index:02d}", "description": description, "seed": index,
            "tree": "active_pick_and_sort", "cell": CELL,
            "objects": [entry(o, POSITION_DECIMALS) for o in objects],
            "sort": dict(SORT), "policy": "dqn", "protocol": "paper-real", "limits": dict(LIMITS)}


def draw(index: int, seed: int) -> tuple[dict, int]:
    """The first scene from the seeds (seed, index, attempt) that passes every check: its mapping and
    the attempt."""
    for attempt in range(100):
        rng = np.random.default_rng((seed, index, attempt))
        try:
            placed = named(CLUTTER.objects(rng))
            if len(placed) != PRODUCTS:  # a drop found no base of its own
                continue
            scenario = parse_scenario(scenario_data(index, placed, ""), f"everyday_{index:02d}")
        except ScenarioError:
            continue
        objects = settled(list(scenario.objects), scenario)
        on_others, touching = contacts(objects)
        if on_others < 1 or touching < MIN_TOUCHING:
            continue
        data = scenario_data(index, objects, describe(objects, on_others, touching))
        try:
            written = parse_scenario(data, data["name"])
        except ScenarioError:
            continue
        if not settle_check(written.object_specs(), written.layout(), seed=written.seed).problems(shift_m=MAX_SHIFT_M):
            return data, attempt
    raise RuntimeError(f"no clutter of {PRODUCTS} products passed the checks in 100 draws")


def _flow(value: object) -> str:
    return yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=10_000).strip()


def to_yaml(data: dict) -> str:
    """The file's text: one product per line."""
    lines = [HEADER, f"name: {data['name']}", f"description: {data['description']}", f"seed: {data['seed']}",
             f"tree: {data['tree']}", "cell:", f"  workspace: {_flow(data['cell']['workspace'])}", "  bins:"]
    lines += [f"    - {_flow(b)}" for b in data["cell"]["bins"]]
    lines.append("objects:")
    lines += [f"  - {_flow(obj)}" for obj in data["objects"]]
    lines += [f"sort: {_flow(data['sort'])}", f"policy: {data['policy']}", f"protocol: {data['protocol']}",
              f"limits: {_flow(data['limits'])}", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="folder of the files (default %(default)s)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenes", type=int, default=SCENES, help="how many files (default %(default)s)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for index in range(1, args.scenes + 1):
        data, attempt = draw(index, args.seed)
        path = args.out / f"{data['name']}.yaml"
        path.write_text(to_yaml(data), encoding="utf-8")
        if [o.name for o in load_scenario(path).objects] != [o["name"] for o in data["objects"]]:
            raise RuntimeError(f"{path}: the file does not read back as written")
        print(f"{path}: {data['description']} (draw {attempt})", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
