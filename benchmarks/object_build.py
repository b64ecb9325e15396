"""Build time of a scene of models against a scene of blocks (the target: at most 2x).

Run from the repository root: ``python benchmarks/object_build.py [--repeats 5] [--seed 0]``.  Ten
everyday products drawn from ``everyday:test`` and ten boxes are dropped over the same area, and
each scene is built (``build_sim_cell``: the world, the UR5 and hand, the objects, the 1 s settle)
``--repeats`` times, the two alternating, with the models' convex decompositions already in the
cache.  Before that, the models are decomposed once into an empty cache folder (a machine's first
build).  The last line is one JSON object:

- ``model_build_s`` / ``block_build_s``: median build time of each scene, s; ``ratio``: their ratio
  (target <= 2);
- ``model_spawn_ms`` / ``block_spawn_ms``: median time to create the ten bodies (no settle), ms;
- ``model_settle_s`` / ``block_settle_s``: median time of the 1 s settle, s;
- ``decomposition_s``: per model, the time its first decomposition took, s (``decomposition_s_mean``,
  ``decomposition_s_max``); ``first_build_s``: a build with an empty cache (decompositions included).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time

import numpy as np

from robots.layout import CellLayout
from robots.objects import random_models, random_objects
from robots.objects.cache import CACHE_VARIABLE
from robots.objects.library import split_members
from robots.pybullet import build_sim_cell
from robots.pybullet.decomposition import model_decomposition

COUNT = 10
AREA = ((0.5, 0.0), (0.30, 0.30))


def scenes(seed: int) -> tuple[list, list]:
    """(ten everyday:test models, ten boxes), dropped over the same area from ``seed``."""
    models = random_models(np.random.default_rng(seed), COUNT, *AREA, split_members("everyday:test"),
                           drop_height=(0.005, 0.02))
    blocks = random_objects(np.random.default_rng(seed), COUNT, *AREA, shapes=("box",), size_range=(0.04, 0.08),
                            drop_height=(0.005, 0.02))
    return models, blocks


def timed_build(objects: list, layout: CellLayout) -> tuple[float, float, float]:
    """(whole build, spawning, settling) of one scene, s."""
    start = time.perf_counter()
    cell = build_sim_cell(layout, (), settle=0.0)
    try:
        spawn_start = time.perf_counter()
        cell.add_objects(objects, settle=0.0)
        settle_start = time.perf_counter()
        cell.world.advance(1.0)
        end = time.perf_counter()
    finally:
        cell.close()
    return end - start, settle_start - spawn_start, end - settle_start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    layout = CellLayout()
    models, blocks = scenes(args.seed)

    saved = os.environ.get(CACHE_VARIABLE)
    with tempfile.TemporaryDirectory(prefix="pickcell-cache-") as empty:
        os.environ[CACHE_VARIABLE] = empty
        first_build = timed_build(models, layout)[0]
        decompositions = {spec.model: model_decomposition(spec.model) for spec in models}
    if saved is None:
        os.environ.pop(CACHE_VARIABLE)
    else:
        os.environ[CACHE_VARIABLE] = saved
    for spec in models:  # the usual cache filled (and the models read) before anything is timed
        model_decomposition(spec.model)
    timed_build(models, layout)

    runs: dict[str, list[tuple[float, float, float]]] = {"model": [], "block": []}
    for _ in range(args.repeats):
        runs["model"].append(timed_build(models, layout))
        runs["block"].append(timed_build(blocks, layout))
    median = {kind: [statistics.median(r[k] for r in rows) for k in range(3)] for kind, rows in runs.items()}
    seconds = {ref: round(d.seconds, 3) for ref, d in decompositions.items()}
    result = {
        "models": [spec.model for spec in models],
        "model_build_s": round(median["model"][0], 3), "block_build_s": round(median["block"][0], 3),
        "ratio": round(median["model"][0] / median["block"][0], 3), "target_ratio": 2.0,
        "model_spawn_ms": round(1e3 * median["model"][1], 1), "block_spawn_ms": round(1e3 * median["block"][1], 1),
        "model_settle_s": round(median["model"][2], 3), "block_settle_s": round(median["block"][2], 3),
        "decomposition_s": seconds, "decomposition_s_mean": round(statistics.mean(seconds.values()), 3),
        "decomposition_s_max": round(max(seconds.values()), 3), "first_build_s": round(first_build, 3),
        "repeats": args.repeats,
    }
    print(f"models {result['model_build_s']:.2f} s, blocks {result['block_build_s']:.2f} s: ratio "
          f"{result['ratio']:.2f} (target <= 2); spawn {result['model_spawn_ms']:.0f} / {result['block_spawn_ms']:.0f} "
          f"ms, settle {result['model_settle_s']:.2f} / {result['block_settle_s']:.2f} s; first build (empty cache) "
          f"{first_build:.1f} s, decomposition {result['decomposition_s_mean']:.2f} s a model on average")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
