"""Which Φ variant (and which reading of the paper's σ and Gaussian) tells good scenes from bad ones?

Run from the repository root: ``python benchmarks/phi_calibration.py [--scenes N] [--affordance
analytic|convnet] [--depth-noise M] [--kinds K ...]``.  Builds labelled simulated scenes (kinds):

* good: ``isolated`` (one box or cylinder), ``oblong`` (one 1.5:1 box), ``lone_brick`` (one 10x5x5 cm
  brick at any yaw);
* bad, the paper's failure cases: ``gathered`` (a touching pair of equal boxes, one colour), ``row``
  (three), ``covering`` (a box on another), ``tilted`` (a box tilted on a wedge);
* bad, turned: ``pair_10deg``/``pair_30deg``/``pair_45deg`` (two touching 5 cm cubes of two colours
  turned so far), ``row_turned`` (three, turned 10-80°), ``pair_one_colour`` (two of one colour, any
  yaw: pixel for pixel a brick's frame);
* unlabelled: ``pair_step`` (a one-colour pair 3 mm apart in height; the analytic map peaks on the
  higher cube and the seal holds there).

For each it takes the affordance map (default: the analytic one; zero outside the workspace, as the
cell does) and asks the seal model whether a lift at p_M would seal.  For each Φ variant it reports
the separation (the probability that a good scene scores above a bad one, ROC AUC) over all bad
kinds, over the bad kinds whose fault is visible inside the region ("with evidence"), and against
the seal model's verdict over every scene ("vs seal"), how often each kind is lifted at the 0.85
threshold, and the median milliseconds per evaluation.  The last line is one JSON object keyed by
variant.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import NamedTuple

import numpy as np

from benchmarks.perception import roc_auc
from cell.models import AFFORDANCE_MODELS, make_affordance
from cell.scenes.phi_kinds import BAD, BAD_WITH_EVIDENCE, GOOD, KINDS, scene
from cell.training.affordance_labels import seal_outcome
from robots.interface import RGBDFrame, SuctionOutcome
from robots.layout import CameraMount, CellLayout
from robots.pybullet import build_sim_cell
from skills.perception.phi import PhiConfig, evaluate_phi
from skills.workspace import workspace_mask

#: name -> (config, whether Φ is given the frame).
VARIANTS = {
    "paper/full": (PhiConfig(variant="paper", sigma_mode="paper", gaussian="full", region_level=0.5), False),
    "rms/full": (PhiConfig(variant="paper", sigma_mode="rms", gaussian="full", region_level=0.5), False),
    "rms/isotropic@0.5": (PhiConfig(variant="paper", region_level=0.5), False),
    "rms/isotropic@0.35 (paper)": (PhiConfig(variant="paper"), False),
    "rms/isotropic@0.25": (PhiConfig(variant="paper", region_level=0.25), False),
    "boundary, map only": (PhiConfig(variant="boundary"), False),
    "boundary": (PhiConfig(variant="boundary"), True),
}


class Scene(NamedTuple):
    affordance: np.ndarray
    frame: RGBDFrame
    sealed: bool


def maps(kind: str, count: int, seed: int, affordance, layout: CellLayout | None = None) -> list[Scene]:
    """``count`` scenes of ``kind``: the affordance map, the frame, and whether the seal model would
    seal with the cup at the map's p_M (as the cell lifts: :func:`skills.perception.phi.evaluate_phi`
    with the default settings; :func:`cell.training.affordance_labels.seal_outcome`)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        cell = build_sim_cell(layout=layout, objects=scene(kind, rng))
        try:
            frame = cell.robot.camera.capture()
            affordance_map = affordance(frame) * workspace_mask(frame, cell.world.layout)
            p_max = evaluate_phi(affordance_map, PhiConfig(), frame).p_max or (0, 0)  # the cell's p_M
            sealed = seal_outcome(cell, frame, p_max) == SuctionOutcome.SEALED.value
            out.append(Scene(affordance_map, frame, sealed))
        finally:
            cell.close()
    return out


def _median_ms(config: PhiConfig, scenes: list[Scene], with_frame: bool) -> float:
    """Median milliseconds of one Φ evaluation over ``scenes``."""
    times = []
    for item in scenes:
        start = time.perf_counter()
        evaluate_phi(item.affordance, config, item.frame if with_frame else None)
        times.append(time.perf_counter() - start)
    return round(1e3 * float(np.median(times)), 2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=12, help="scenes per kind")
    parser.add_argument("--affordance", choices=AFFORDANCE_MODELS, default="analytic")
    parser.add_argument("--depth-noise", type=float, default=0.0, help="camera depth noise, m (std. dev.)")
    parser.add_argument("--kinds", nargs="+", choices=KINDS, default=KINDS, help="only these kinds")
    args = parser.parse_args()
    affordance = make_affordance(args.affordance)
    layout = CellLayout(camera=CameraMount(depth_noise=args.depth_noise)) if args.depth_noise else None
    # Each kind keeps its seed (its place in KINDS) whichever kinds are asked for.
    scenes = {kind: maps(kind, args.scenes, KINDS.index(kind), affordance, layout) for kind in args.kinds}
    sealed = np.concatenate([[item.sealed for item in items] for items in scenes.values()])
    print("sealed at p_M: " + ", ".join(f"{k} {np.mean([i.sealed for i in v]):.0%}" for k, v in scenes.items()))
    result = {}
    for name, (config, with_frame) in VARIANTS.items():
        phi = {kind: np.array([evaluate_phi(i.affordance, config, i.frame if with_frame else None).phi for i in items])
               for kind, items in scenes.items()}
        every = np.concatenate(list(phi.values()))
        aucs = {}
        for label, bad_kinds in (("auc_good_vs_bad", BAD), ("auc_with_evidence", BAD_WITH_EVIDENCE)):
            good = [phi[k] for k in GOOD if k in phi]
            bad = [phi[k] for k in bad_kinds if k in phi]
            aucs[label] = round(roc_auc(np.concatenate(good), np.concatenate(bad)), 3) if good and bad else None
        aucs["auc_vs_seal"] = (round(roc_auc(every[sealed], every[~sealed]), 3)
                               if sealed.any() and not sealed.all() else None)
        result[name] = {
            **aucs,
            "lifted_at_threshold": {k: round(float(np.mean(v > config.threshold)), 2) for k, v in phi.items()},
            "mean_phi": {k: round(float(v.mean()), 3) for k, v in phi.items()},
            "phi_ms": _median_ms(config, [i for items in scenes.values() for i in items], with_frame),
        }
        r = result[name]
        print(f"{name:32s} AUC good/bad {r['auc_good_vs_bad']}  with evidence {r['auc_with_evidence']}  "
              f"vs seal {r['auc_vs_seal']}  {r['phi_ms']} ms\n    lifted: "
              + ", ".join(f"{k} {v:.0%}" for k, v in r["lifted_at_threshold"].items()))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
