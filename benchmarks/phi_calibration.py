"""Which reading of the paper's σ (and which Gaussian) lets Φ tell good scenes from bad ones?

Run from the repository root: ``python benchmarks/phi_calibration.py [--scenes N] [--affordance
analytic|convnet]``.  Builds labelled
simulated scenes — good: one isolated box or cylinder; bad: a gathered pair or row of equal-height
boxes, a box covering another, a box tilted on a wedge (the paper's failure cases) — takes the
affordance map of each (default: the analytic one; zero outside the workspace, as the cell does), and reports for
each Φ variant the separation (the probability that a good scene scores above a bad one, ROC AUC)
and how often each kind of scene would be lifted at the 0.85 threshold.  The last line is one JSON
object keyed by variant.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cell.models import AFFORDANCE_MODELS, make_affordance  # noqa: E402
from robots.pybullet import ObjectSpec, build_sim_cell  # noqa: E402
from skills.perception.phi import PhiConfig, evaluate_phi  # noqa: E402
from skills.workspace import workspace_mask  # noqa: E402

VARIANTS = {
    "paper/full": PhiConfig(sigma_mode="paper", gaussian="full", region_level=0.5),
    "rms/full": PhiConfig(sigma_mode="rms", gaussian="full", region_level=0.5),
    "rms/isotropic@0.5": PhiConfig(sigma_mode="rms", gaussian="isotropic", region_level=0.5),
    "rms/isotropic@0.35 (default)": PhiConfig(),
    "rms/isotropic@0.25": PhiConfig(region_level=0.25),
    "rms/isotropic@0.2": PhiConfig(region_level=0.2),
}


def _box(name, size, xy, yaw=0.0, z=None, rpy=None, **kw) -> ObjectSpec:
    return ObjectSpec(name, "box", size, "red", (xy[0], xy[1], z), rpy or (0.0, 0.0, yaw), **kw)


def scene(kind: str, rng: np.random.Generator) -> list[ObjectSpec]:
    """Objects of one labelled scene near the workspace centre."""
    c = np.array([0.5, 0.0]) + rng.uniform(-0.08, 0.08, 2)
    s = float(rng.uniform(0.04, 0.06))
    h = float(rng.uniform(0.03, 0.06))
    yaw = float(rng.uniform(-0.4, 0.4))
    along = np.array([-np.sin(yaw), np.cos(yaw)])
    if kind == "isolated":
        if rng.random() < 0.5:
            return [_box("a", (s, s, h), c, yaw)]
        return [ObjectSpec("a", "cylinder", (s, s, h), "red", (c[0], c[1], None))]
    if kind == "oblong":
        return [_box("a", (s, 1.5 * s, h), c, yaw)]
    if kind == "gathered":
        return [_box("a", (s, s, h), c - along * s / 2, yaw), _box("b", (s, s, h), c + along * s / 2, yaw)]
    if kind == "row":
        return [_box(n, (s, s, h), c + along * s * k, yaw) for n, k in (("a", -1), ("b", 0), ("c", 1))]
    if kind == "covering":
        low = _box("a", (s + 0.01, s + 0.01, 0.03), c, yaw)
        top = _box("b", (s, s, 0.03), c + along * s * 0.5, yaw, z=0.045)
        return [low, top]
    if kind == "tilted":
        angle = np.radians(rng.uniform(32, 40))
        wedge_h = 0.05 * np.tan(angle)
        wedge = ObjectSpec("w", "prism", (0.10, 0.10, wedge_h), "yellow", (c[0], c[1], None), mass=2.0, friction=1.0)
        mid = np.array([c[0] - 0.025, c[1], wedge_h / 2]) + np.array([-np.sin(angle), 0, np.cos(angle)]) * 0.015
        return [wedge, _box("t", (0.05, 0.05, 0.03), mid[:2], z=float(mid[2]), rpy=(0.0, -angle, 0.0), friction=1.0)]
    raise ValueError(kind)


def maps(kind: str, count: int, seed: int, affordance) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        cell = build_sim_cell(objects=scene(kind, rng))
        try:
            frame = cell.robot.camera.capture()
            out.append(affordance(frame) * workspace_mask(frame, cell.world.layout))
        finally:
            cell.close()
    return out


def auc(good: np.ndarray, bad: np.ndarray) -> float:
    return float(np.mean((good[:, None] > bad[None, :]) + 0.5 * (good[:, None] == bad[None, :])))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=12, help="scenes per kind")
    parser.add_argument("--affordance", choices=AFFORDANCE_MODELS, default="analytic")
    args = parser.parse_args()
    affordance = make_affordance(args.affordance)
    kinds = ("isolated", "gathered", "row", "covering", "tilted", "oblong")
    good_kinds, bad_kinds = ("isolated", "oblong"), ("gathered", "row", "covering", "tilted")
    scene_maps = {kind: maps(kind, args.scenes, seed, affordance) for seed, kind in enumerate(kinds)}
    result = {}
    for name, config in VARIANTS.items():
        phi = {kind: np.array([evaluate_phi(m, config).phi for m in ms]) for kind, ms in scene_maps.items()}
        good = np.concatenate([phi[k] for k in good_kinds])
        bad = np.concatenate([phi[k] for k in bad_kinds])
        result[name] = {
            "auc_good_vs_bad": round(auc(good, bad), 3),
            "lifted_at_threshold": {k: round(float(np.mean(v > config.threshold)), 2) for k, v in phi.items()},
            "mean_phi": {k: round(float(v.mean()), 3) for k, v in phi.items()},
        }
        print(f"{name:30s} AUC {result[name]['auc_good_vs_bad']:.3f}  lifted: {result[name]['lifted_at_threshold']}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
