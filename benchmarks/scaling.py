"""Cost as the work grows: one operation and peak memory against the objects on the table, and the
evaluation's throughput against its worker processes.

Run from the repository root: ``python benchmarks/scaling.py`` (about 5 minutes on two idle cores).
Torch runs on one thread.  The last line is one JSON object:

- ``op_ms_by_objects``: objects -> one operation from capture to action, ms (median of ``REPEATS``):
  the RGB-D capture, the affordance map with the workspace mask, Φ and p_M, the patch, the push
  Q-network and the choice of the push (``dqn`` policy), on a random drop of 5, 10, 20 or 40 objects
  (3-5 cm boxes and cylinders over the workspace, seed 0, settled);
- ``peak_rss_mb_by_objects``: objects -> peak resident memory of a fresh process that built that
  cell and ran the operations, MB;
- ``op_ratio_40_vs_5``: op_ms at 40 objects over op_ms at 5 (the goal: at most 1.5);
- ``op_stage_ms_by_objects``: objects -> the operation's ms per stage (:mod:`cell.profiling`);
- ``in_workspace_by_objects``: objects -> how many of them lie in the workspace after settling;
- ``eval_tests_per_s_by_workers``: workers -> tests per second of ``pickcell eval`` (static policy,
  paper-sim, a scene of two boxes, ``EVAL_EPISODES`` tests, process start-up included).

Each object count runs in its own spawned process so the peak memory is that count's alone.
"""

from __future__ import annotations

import json
import multiprocessing
import resource
import statistics
import tempfile
import time
from pathlib import Path

OBJECT_COUNTS = (5, 10, 20, 40)
REPEATS = 7
EVAL_EPISODES = 12
TWO_BOXES = """
name: two_boxes
tree: active_pick_and_sort
objects:
  - {name: a, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.42, -0.08]}
  - {name: b, shape: box, class: blue, size: [0.05, 0.05, 0.04], position: [0.58, 0.08], yaw_deg: 20}
sort: {red: left, blue: right}
"""


def scene(objects: int):
    """A paper-sim scene of ``objects`` random 3-5 cm boxes and cylinders dropped over the workspace."""
    from cell.scenario import parse_scenario

    return parse_scenario({
        "name": f"drop{objects}", "seed": 0, "tree": "paper_sim", "protocol": "paper-sim", "policy": "dqn",
        "random_objects": {"count": objects, "shapes": ["box", "cylinder"], "size": [0.03, 0.05]},
        "sort": {"red": "left", "yellow": "left", "blue": "right", "green": "right"},
    }, source=f"<drop of {objects}>")


def operation_cost(objects: int) -> dict:
    """In this process: the median operation (ms), its stages (ms) and the peak RSS (MB) for ``objects``."""
    import numpy as np
    import torch

    from cell.cell import Cell
    from cell.profiling import StepProfiler
    from skills.perception.phi import evaluate_phi
    from skills.workspace import workspace_mask

    torch.set_num_threads(1)
    with Cell.from_scenario(scene(objects), policy="dqn", protocol="paper-sim") as cell:
        services, rng = cell.services, np.random.default_rng(0)

        def operation() -> None:
            frame = cell.robot.camera.capture()
            affordance = services.affordance(frame) * workspace_mask(frame, services.layout)
            phi = evaluate_phi(affordance, services.phi)
            services.policy.choose(frame, affordance, phi.p_max, rng)

        on_table = sum(state.location == "workspace" for state in cell.sim.ground_truth())
        operation()  # warm-up
        times = []
        for _ in range(REPEATS):
            start = time.perf_counter()
            operation()
            times.append(time.perf_counter() - start)
        profiler = StepProfiler()
        for _ in range(3):
            profiler.run(operation)
        stages = {k: round(v / 3 * 1e3, 1) for k, v in profiler.seconds().items() if v > 0}
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: kB
    return {"op_ms": statistics.median(times) * 1e3, "stages_ms": stages, "peak_rss_mb": peak_mb,
            "in_workspace": on_table}


def eval_tests_per_s(workers: int) -> float:
    from cell.evaluation import evaluate, plan_episodes

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "two_boxes.yaml"
        path.write_text(TWO_BOXES)
        episodes = plan_episodes([path], ["none"], EVAL_EPISODES, 0, "paper-sim", False)
        start = time.perf_counter()
        evaluate(episodes, workers, show_progress=False)
        return EVAL_EPISODES / (time.perf_counter() - start)


def main() -> None:
    context = multiprocessing.get_context("spawn")
    costs = {}
    for objects in OBJECT_COUNTS:
        with context.Pool(1) as pool:
            costs[objects] = pool.apply(operation_cost, (objects,))
        print(f"{objects:3d} objects ({costs[objects]['in_workspace']} in the workspace after settling): "
              f"{costs[objects]['op_ms']:7.1f} ms per operation, "
              f"peak {costs[objects]['peak_rss_mb']:.0f} MB; {costs[objects]['stages_ms']}", flush=True)
    throughput = {}
    for workers in (1, 2):
        throughput[workers] = eval_tests_per_s(workers)
        print(f"eval with {workers} worker(s): {throughput[workers]:.3f} tests/s", flush=True)
    result = {
        "op_ms_by_objects": {str(n): round(c["op_ms"], 1) for n, c in costs.items()},
        "peak_rss_mb_by_objects": {str(n): round(c["peak_rss_mb"], 1) for n, c in costs.items()},
        "op_ratio_40_vs_5": round(costs[40]["op_ms"] / costs[5]["op_ms"], 3),
        "op_stage_ms_by_objects": {str(n): c["stages_ms"] for n, c in costs.items()},
        "in_workspace_by_objects": {str(n): c["in_workspace"] for n, c in costs.items()},
        "eval_tests_per_s_by_workers": {str(w): round(t, 3) for w, t in throughput.items()},
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
