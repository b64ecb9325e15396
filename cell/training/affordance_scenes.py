"""The Affordance ConvNet's scenes: seeded procedural clutters of toy blocks and of everyday products.

Half the training and held-out scenes are toy-block clutters of 4-11 objects: random drops over the
area around the workspace centre plus the paper's three failure cases built on purpose
(:mod:`cell.scenes.failure_cases`: two touching boxes of equal height, "gathering"; a box resting
partly on another, "covering"; a box lying on a wedge, "tilting").  The other half are clutters of
4-9 everyday products (:mod:`cell.scenes.products`): ``everyday:train`` identities in training
scenes, ``everyday:validation`` ones in held-out scenes, never a test identity.  Every scene is
settled when it is built.  Scene seeds
of training run ``seed`` are ``seed * SEEDS_PER_RUN + i``; held-out scenes (validation and the
top-1 metric) start at :data:`HELDOUT_SEED0`, which no training run reaches.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from cell.scenario import Scenario, parse_scenario
from cell.scenes.failure_cases import FAILURE_CASES
from cell.scenes.placing import entry
from cell.scenes.products import ProductClutter
from robots.layout import CellLayout
from robots.pybullet.cell import SimCell, build_sim_cell

SETTLE_SECONDS = 1.0  # simulated time the objects get to come to rest, s
#: Scene seeds of training run ``seed``: seed * SEEDS_PER_RUN + i; held-out scenes start at HELDOUT_SEED0.
SEEDS_PER_RUN = 100_000
HELDOUT_SEED0 = 2**31
HELDOUT_SCENES = 30  # scenes of the top-1 evaluation
#: The share of the scenes that are clutters of everyday products.
PRODUCT_SHARE = 0.5


def procedural_scenario(seed: int) -> Scenario:
    """A training or held-out scene: a clutter of everyday products (:data:`PRODUCT_SHARE` of the
    seeds, chosen by a generator of their own), else a toy-block scene."""
    if np.random.default_rng((seed, 1)).random() < PRODUCT_SHARE:
        return product_scenario(seed)
    return block_scenario(seed)


def product_scenario(seed: int) -> Scenario:
    """A clutter of 4-9 everyday products (:class:`~cell.scenes.products.ProductClutter`): identities of
    ``everyday:train`` for a training seed, of ``everyday:validation`` for a held-out one."""
    split = "everyday:validation" if seed >= HELDOUT_SEED0 else "everyday:train"
    rng = np.random.default_rng((seed, 2))
    scenario = ProductClutter(count=(4, 9)).sample(rng, validation=split.endswith("validation"))
    return replace(scenario, name=f"products-{seed}", tree="static_pick_and_sort")


def block_scenario(seed: int) -> Scenario:
    """A toy-block scene: 4-11 objects, of which 0-3 failure-case pairs (each in its own quarter of
    the 0.32 x 0.32 m area around the workspace centre), the rest random drops."""
    rng = np.random.default_rng(seed)
    total = int(rng.integers(4, 12))
    pairs = int(rng.choice(4, p=[0.2, 0.4, 0.3, 0.1]))
    centre = np.asarray(CellLayout().workspace_center)
    quarters = rng.permutation([(-1, -1), (-1, 1), (1, -1), (1, 1)])[:pairs]
    objects: list[dict] = []
    for k, quarter in enumerate(quarters):
        build = FAILURE_CASES[int(rng.integers(len(FAILURE_CASES)))]
        objects += [entry(spec) for spec in build(rng, centre + 0.08 * quarter + rng.uniform(-0.01, 0.01, 2), f"p{k}")]
    data = {"name": f"procedural-{seed}", "tree": "static_pick_and_sort", "seed": int(rng.integers(2**32)),
            "objects": objects, "sort": {"default": "left"}}
    if total > len(objects):
        data["random_objects"] = {"count": total - len(objects)}
    return parse_scenario(data, source=f"procedural scene {seed}")


def build_scene(seed: int, scenarios: Sequence[Scenario] = ()) -> SimCell:
    """The settled simulated cell of scene ``seed``: procedural, or ``scenarios[seed % len]`` with its
    random drop drawn from ``seed``."""
    if scenarios:
        scenario = scenarios[seed % len(scenarios)]
        specs = scenario.object_specs(seed)
    else:
        scenario = procedural_scenario(seed)
        specs = scenario.object_specs()
    return build_sim_cell(scenario.layout(), specs, seed=seed, settle=SETTLE_SECONDS)


def heldout_seeds(count: int = HELDOUT_SCENES) -> range:
    """Seeds of held-out procedural scenes (no training run uses them)."""
    return range(HELDOUT_SEED0, HELDOUT_SEED0 + count)
