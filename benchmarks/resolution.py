"""Does the cell decide the same at a lower camera resolution?  640 x 480 against 320 x 240.

Run from the repository root: ``python benchmarks/resolution.py [--maps N] [--seed S] [--low WxH]
[--peak-tie T]`` (``--low``: the resolution compared with 640 x 480, default 320x240; ``--peak-tie``:
``perception.phi.peak_tie`` of every scene, default the scenes' own, 0: the argmax).  Each of N
scenes is drawn from the procedural generators (``cell.scenes.sources``, source ``procedural``,
seeded; never the shipped scenario files) and built twice, once per resolution
(``cell.camera.width/height``; same scene, same seed, same camera pose).  The first capture of each
goes through the decision of the paper's tree (the skills its behaviours call:
``ScoreAffordance`` -> ``EvaluatePhi`` -> ``ChooseLiftPoint`` / ``ChoosePush``): the analytic
affordance map inside the workspace, Φ and p_M, then the lift point (where Φ passes at 640 x 480)
and the push of the committed DQN (where it does not).  Everything runs on one core
(``torch.set_num_threads(1)``).

The last line is one JSON object:

- ``lift_point_agreement``: the fraction of maps whose lift points at both resolutions lie on the
  same object (the simulator's ground truth, :func:`bodies_under`: the objects short rays along the
  lift point's normal hit, through it and ``SEAM_RADIUS_M`` around it -- a point on the seam of two
  touching objects lies on both) and within ``LIFT_TOLERANCE_M`` of each other; every map counts (a
  lift point is computed at p_M whatever Φ says), a map without one at either resolution counts as
  a disagreement;
- ``lift_same_object``: the fraction on the same object alone; ``lift_same_body_strict``: the same
  object by the one ray through the point; ``lift_distance_mm_median``;
- ``push_agreement``: among the maps where Φ is below the threshold at 640 x 480, the fraction
  whose DQN push has the same direction at 320 x 240; ``push_start_agreement``: same direction and
  start points within ``PUSH_TOLERANCE_M`` on the table; ``push_agreement_where_lift_agrees``: the
  direction agreement where both patches are centred on the same lift point (the patch and the
  network alone, without the map's choice of p_M); ``n_push_maps``;
- ``phi_agreement``: the fraction of maps where both resolutions make the same lift-or-push call;
- ``decision_ms_by_resolution``: the decision without the capture (map, Φ, lift point, patch,
  Q-network), ms, median over the maps; ``capture_ms_by_resolution``: the capture, ms (median);
- ``n_maps``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import time

import numpy as np
import torch

from cell.cell import Cell
from cell.scenario import Scenario, parse_resolution
from cell.scenes.sources import procedural_source
from robots.pybullet.bullet import pb
from skills.lift_point import GraspError, lift_point_from_pixel
from skills.perception.phi import evaluate_phi
from skills.workspace import table_point, workspace_mask

#: The cell's resolution and the decision resolution compared with it, (width, height) px.
RESOLUTIONS = ((640, 480), (320, 240))
#: Lift points closer than this (and on the same object) agree, m.
LIFT_TOLERANCE_M = 0.01
#: A lift point lies on every object within this distance of it on the surface (seams of touching objects), m.
SEAM_RADIUS_M = 0.002
#: Push start points closer than this on the table (and of the same direction) agree, m.
PUSH_TOLERANCE_M = 0.02


def bodies_under(cell: Cell, position: np.ndarray, normal: np.ndarray, radius: float = SEAM_RADIUS_M) -> set[str]:
    """Names of the objects whose surface holds ``position`` (world, m), the simulator's ground truth:
    the bodies hit by 2 cm rays along ``-normal`` through it and through 8 points ``radius`` around
    it (a point on the seam of two touching objects lies on both); the table and bins are left out."""
    normal = np.asarray(normal, float)
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    offsets = [np.zeros(3)] + [radius * (np.cos(a) * u + np.sin(a) * v) for a in np.linspace(0, 2 * np.pi, 8, False)]
    starts = [(position + o + 0.01 * normal).tolist() for o in offsets]
    ends = [(position + o - 0.01 * normal).tolist() for o in offsets]
    hits = pb.rayTestBatch(starts, ends, physicsClientId=cell.sim.world.client)
    return {name for name in (cell.sim.object_at(h[0]) for h in hits if h[0] >= 0) if name is not None}


def body_under(cell: Cell, position: np.ndarray, normal: np.ndarray) -> str | None:
    """The one object a 2 cm ray along ``-normal`` through ``position`` hits (None: table, bin, nothing)."""
    hit = pb.rayTest((position + 0.01 * normal).tolist(), (position - 0.01 * normal).tolist(),
                     physicsClientId=cell.sim.world.client)[0]
    return cell.sim.object_at(hit[0]) if hit[0] >= 0 else None


def decide(cell: Cell, frame, rng: np.random.Generator) -> dict:
    """The tree's decision on ``frame``: map, Φ, lift point at p_M and, where Φ does not pass, the push."""
    services, geometry = cell.services, cell.robot.hand.geometry
    affordance = services.affordance(frame) * workspace_mask(frame, services.layout)  # ScoreAffordance
    phi = evaluate_phi(affordance, services.phi, frame)  # EvaluatePhi
    lift = None
    if phi.p_max is not None:  # ChooseLiftPoint
        try:
            lift = lift_point_from_pixel(frame, phi.p_max, geometry.cup_radius, geometry.max_seal_angle)
        except GraspError:
            lift = None
    push = None
    if not phi.above_threshold and phi.p_max is not None:  # ChoosePush
        push = services.policy.choose(frame, affordance, phi.p_max, rng)
    return {"phi": phi, "lift": lift, "push": push}


def compare_map(scenario: Scenario, seed: int, resolutions=RESOLUTIONS) -> dict:
    """Both ``resolutions``' decisions on the first capture of ``scenario``, and their timings (ms)."""
    decisions, decision_ms, capture_ms = [], [], []
    for width, height in resolutions:
        with Cell.from_scenario(scenario, seed=seed, policy="dqn", protocol="paper-sim",
                                resolution=(width, height)) as cell:
            start = time.perf_counter()
            frame = cell.robot.camera.capture()
            capture_ms.append((time.perf_counter() - start) * 1e3)
            if frame.shape != (height, width):
                raise RuntimeError(f"the camera rendered {frame.shape}, not {(height, width)}")
            start = time.perf_counter()
            decision = decide(cell, frame, np.random.default_rng(seed))
            decision_ms.append((time.perf_counter() - start) * 1e3)
            lift = decision["lift"]
            decision["object"] = body_under(cell, lift.position, lift.normal) if lift is not None else None
            decision["objects"] = bodies_under(cell, lift.position, lift.normal) if lift is not None else set()
            push = decision["push"]
            decision["push_start"] = table_point(frame, push.image_rc)[:2] if push is not None else None
            decisions.append(decision)
    full, low = decisions
    result = {"decision_ms": decision_ms, "capture_ms": capture_ms, "lift_agrees": False, "same_object": False,
              "same_body_strict": False, "lift_distance_m": None, "push": None,
              "same_call": full["phi"].above_threshold == low["phi"].above_threshold}
    if full["lift"] is not None and low["lift"] is not None:
        distance = float(np.linalg.norm(full["lift"].position - low["lift"].position))
        same = bool(full["objects"] & low["objects"])
        result.update(lift_distance_m=distance, same_object=same, lift_agrees=same and distance <= LIFT_TOLERANCE_M,
                      same_body_strict=full["object"] is not None and full["object"] == low["object"])
    if full["push"] is not None:
        same_direction = low["push"] is not None and low["push"].direction == full["push"].direction
        start_m = float(np.linalg.norm(full["push_start"] - low["push_start"])) if low["push"] is not None else None
        result["push"] = {"same_direction": same_direction,
                          "same_start": same_direction and start_m is not None and start_m <= PUSH_TOLERANCE_M}
    return result


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=int, default=40, help="scenes compared (default 40)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first scene (default 0)")
    parser.add_argument("--low", default="x".join(map(str, RESOLUTIONS[1])),
                        help="the resolution compared with 640x480, WIDTHxHEIGHT (default 320x240)")
    parser.add_argument("--peak-tie", type=float, default=None,
                        help="perception.phi.peak_tie of every scene (default: the scenes' own)")
    args = parser.parse_args(argv)
    try:
        resolutions = (RESOLUTIONS[0], parse_resolution(args.low))
    except ValueError as exc:
        parser.error(f"--low: {exc}")
    torch.set_num_threads(1)
    source = procedural_source("procedural")
    results = []
    for k in range(args.maps):
        seed = args.seed + k
        scenario = source.sample(np.random.default_rng(seed))
        if args.peak_tie is not None:
            phi = dataclasses.replace(scenario.perception.phi, peak_tie=args.peak_tie)
            scenario = dataclasses.replace(scenario, perception=dataclasses.replace(scenario.perception, phi=phi))
        result = compare_map(scenario, seed, resolutions)
        results.append(result)
        push = result["push"]
        print(f"map {k:3d} {scenario.name:24s} lift {'same' if result['lift_agrees'] else 'DIFF'} "
              f"({result['lift_distance_m'] * 1e3 if result['lift_distance_m'] is not None else float('nan'):5.1f} mm)"
              f"  push {'-' if push is None else ('same' if push['same_direction'] else 'DIFF')}", flush=True)
    n = len(results)
    pushes = [r["push"] for r in results if r["push"] is not None]
    same = [r["push"]["same_direction"] for r in results if r["push"] is not None and r["lift_agrees"]]
    distances = [r["lift_distance_m"] for r in results if r["lift_distance_m"] is not None]
    out = {
        "lift_point_agreement": round(sum(r["lift_agrees"] for r in results) / n, 3),
        "lift_same_object": round(sum(r["same_object"] for r in results) / n, 3),
        "lift_same_body_strict": round(sum(r["same_body_strict"] for r in results) / n, 3),
        "lift_distance_mm_median": round(statistics.median(distances) * 1e3, 2) if distances else None,
        "push_agreement": round(sum(p["same_direction"] for p in pushes) / len(pushes), 3) if pushes else None,
        "push_start_agreement": round(sum(p["same_start"] for p in pushes) / len(pushes), 3) if pushes else None,
        "push_agreement_where_lift_agrees": round(statistics.mean(same), 3) if same else None,
        "n_push_maps": len(pushes),
        "phi_agreement": round(sum(r["same_call"] for r in results) / n, 3),
        "decision_ms_by_resolution": {f"{w}x{h}": round(statistics.median(r["decision_ms"][i] for r in results), 1)
                                      for i, (w, h) in enumerate(resolutions)},
        "capture_ms_by_resolution": {f"{w}x{h}": round(statistics.median(r["capture_ms"][i] for r in results), 1)
                                     for i, (w, h) in enumerate(resolutions)},
        "n_maps": n,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
