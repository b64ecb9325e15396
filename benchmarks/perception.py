"""Speed and quality of the perception skills: Φ, the analytic affordance and the Affordance ConvNet.

Run from the repository root: ``python benchmarks/perception.py [--scenes N] [--seed S]``.  The last
line printed is one JSON object:

* ``phi_ms``, ``analytic_ms``, ``convnet_ms``: median milliseconds per 640x480 frame (or map) on
  ray-cast synthetic scenes of boxes, every timing on one CPU thread (torch's and OpenCV's, so that
  the figures do not depend on the core count or on what else runs); the ConvNet (untrained
  weights: speed does not depend on them) pre-processing and upsampling included.  ``analytic_ms``
  includes the depth preprocessing (:mod:`skills.perception.depth_filter`, timed on a fresh frame
  each call, as in the cell); ``analytic_raw_ms`` is the map alone (``NO_FILTER``).  Target:
  ``analytic_ms`` <= 30 ms at 640x480: measured 15-17 ms on the 2-core development machine at a load
  average of ~1, 17-21 ms at ~3, 24-36 ms at 4-6 (``convnet_ms`` tells the load: ~20 ms quiet);
  before the map's cost was cut (the docstring of
  :func:`skills.perception.analytic.analytic_affordance` says how) it took 33 ms at a load of ~1
  and 34-69 ms at ~3.
* ``finger_map_ms``: median milliseconds of the finger grasp map (:mod:`skills.perception.finger_map`)
  of a frame, over the workspace: the tick loop runs it on the executor (tens of ms on one core).
* ``analytic_stage_ms``: median milliseconds of each stage of ``analytic_ms`` (``preprocess``,
  ``foreground``, ``smooth``, ``normals``, ``flatness`` (the window means and the noise floor),
  ``score``, ``shape``), from the ``stage_ms`` of :func:`analytic_affordance`.
* ``preprocess_ms`` and per step ``flying_ms``, ``fill_ms``, ``plane_ms`` (RANSAC fit and noise
  floor), ``smooth_ms``: what the preprocessing costs per 640x480 frame.
* ``sensor_steps``: what each step buys under ``--sensor`` (default d435), on ``--sensor-scenes``
  held-out simulated scenes (default 20) whose exact frames the sensor model degrades: for the whole
  pipeline (``all``), for none of it (``none``) and with each step left out (``no_flying``,
  ``no_fill``, ``no_table``, ``no_smooth``), the analytic map's top-1 suction success (the seal model
  at the lift point the cell would compute with the same preprocessing) and the lift point's median
  height error against the exact depth, mm.
* ``top1_analytic``, ``top1_convnet``: top-1 suction success (Zeng et al.'s top-1 precision) on
  ``--top1-scenes`` held-out simulated clutter scenes (default 30, seeds no training run uses): the
  fraction of scenes where the map's maximum over the workspace is a pixel at which the simulated
  cell's seal model would seal (:func:`cell.training.affordance_top1.top1_success`); the ConvNet is the
  committed one (``make_affordance("convnet")``).  :func:`top1_precision` does the same for any scene
  source that gives a per-pixel success mask.
* ``sigma_separation``: for each reading of σ ("paper", "rms") and each family of synthetic maps,
  the area under the ROC curve of Φ and of Φ_f for good vs bad maps, and the balanced accuracy of
  the decision Φ > threshold.  Families: ``analytic`` (analytic affordance of scenes with isolated
  boxes vs gathered, tilted and covering ones) and ``blobs`` (ConvNet-like heat maps: lone Gaussian
  humps vs merged double humps, skewed and ridge-shaped ones).  :func:`sigma_separation` takes any
  good and bad maps, e.g. the simulator's.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Literal

import cv2
import numpy as np
import torch

from cell.models import make_affordance
from cell.scenes.failure_cases import covering_pair, gathered_pair, isolated_boxes, tilted_box
from cell.training.affordance_scenes import heldout_seeds
from cell.training.affordance_top1 import top1_success
from robots.description import COMPOSITE_HAND
from robots.interface import RGBDFrame
from robots.layout import CameraMount, CellLayout
from robots.objects import CLASS_COLOURS, ObjectSpec
from robots.sensor_model import PRESETS
from skills.lift_point import GraspError, lift_point_from_pixel
from skills.perception import depth_filter
from skills.perception.analytic import AnalyticConfig, analytic_affordance
from skills.perception.convnet import AffordanceConvNet
from skills.perception.finger_map import finger_grasp_map
from skills.perception.phi import PhiConfig, evaluate_phi
from skills.perception.synthetic import Box, box_on_table, render_boxes

#: Scene i -> (frame, bool HxW mask of the pixels where suction lifts exactly one object).
SceneSource = Callable[[int], tuple[RGBDFrame, np.ndarray]]
AffordanceModel = Callable[[RGBDFrame], np.ndarray]

_MOUNT = CameraMount(depth_noise=0.001, missing_depth=0.005)
_ROWS, _COLS = _MOUNT.height_px, _MOUNT.width


def top1_precision(affordance: AffordanceModel, scenes: SceneSource, count: int) -> float:
    """Fraction of ``count`` scenes whose affordance maximum (argmax) lies in the scene's success mask."""
    if count < 1:
        raise ValueError(f"top1_precision needs at least one scene, got count={count}")
    hits = 0
    for i in range(count):
        frame, lifts_one = scenes(i)
        hits += bool(lifts_one.flat[int(np.argmax(affordance(frame)))])
    return hits / count


def roc_auc(good: np.ndarray, bad: np.ndarray) -> float:
    """The area under the ROC curve of scores ``good`` (1D) against ``bad`` (1D): the probability that
    a random good one scores higher than a random bad one, ties counting half.  1 separates
    perfectly, 0.5 is chance, 0 ranks every bad one above every good one."""
    good, bad = np.asarray(good).ravel(), np.asarray(bad).ravel()
    return float(np.mean((good[:, None] > bad[None, :]) + 0.5 * (good[:, None] == bad[None, :])))


def phi_separation(
    maps_good: list[np.ndarray],
    maps_bad: list[np.ndarray],
    config: PhiConfig | None = None,
    component: Literal["phi", "phi_f", "phi_d"] = "phi",
) -> float:
    """How well Φ (or one of its terms, ``component``) ranks good maps above bad ones: the
    :func:`roc_auc` of their scores (``config``: the default :class:`PhiConfig` when None)."""
    if not maps_good or not maps_bad:
        raise ValueError("phi_separation needs at least one good and one bad map")
    config = PhiConfig() if config is None else config
    good = np.array([getattr(evaluate_phi(m, config), component) for m in maps_good])
    bad = np.array([getattr(evaluate_phi(m, config), component) for m in maps_bad])
    return roc_auc(good, bad)


def sigma_separation(maps_good: list[np.ndarray], maps_bad: list[np.ndarray]) -> dict[str, dict[str, float]]:
    """Per σ reading: AUC of Φ and of Φ_f (good ranked above bad) and the balanced accuracy of the
    decision Φ > threshold."""
    out = {}
    for mode in ("paper", "rms"):
        config = PhiConfig(sigma_mode=mode)
        good = [evaluate_phi(m, config).above_threshold for m in maps_good]
        bad = [evaluate_phi(m, config).above_threshold for m in maps_bad]
        out[mode] = {
            "auc_phi": round(phi_separation(maps_good, maps_bad, config), 3),
            "auc_phi_f": round(phi_separation(maps_good, maps_bad, config, component="phi_f"), 3),
            "balanced_accuracy": round((np.mean(good) + 1 - np.mean(bad)) / 2, 3),
        }
    return out


# --- synthetic scenes of boxes (cell.scenes.failure_cases; the camera looks down at (0.5, 0)) ------------


def synthetic_boxes(specs: list[ObjectSpec]) -> list[Box]:
    """The ray-cast boxes of ``specs`` (boxes turned about z and tipped about their own x: roll and
    yaw, no pitch), each in its class colour, its lowest corner on the table."""
    return [box_on_table(spec.position[0], spec.position[1], spec.size, yaw=spec.rpy[2], tilt=spec.rpy[0],
                         color=tuple(int(255 * c) for c in CLASS_COLOURS[spec.cls][:3]))
            for spec in specs]


def analytic_maps(rng: np.random.Generator, count: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Analytic affordance maps of ``count`` isolated-box scenes and ``count`` bad ones (a third each
    gathered, tilted, covering)."""
    bad_scenes = (gathered_pair, tilted_box, covering_pair)
    good = [analytic_affordance(render_boxes(synthetic_boxes(isolated_boxes(rng)), _MOUNT, rng)) for _ in range(count)]
    bad = [analytic_affordance(render_boxes(synthetic_boxes(bad_scenes[i % 3](rng)), _MOUNT, rng))
           for i in range(count)]
    return good, bad


# --- ConvNet-like heat maps (pixels) --------------------------------------------------------------

_GRID_ROWS, _GRID_COLS = np.mgrid[0:_ROWS, 0:_COLS].astype(np.float32)


def _hump(center: tuple[float, float], spread: float, aspect: float = 1.0, angle: float = 0.0) -> np.ndarray:
    """A Gaussian hump of peak 1: ``spread`` px along its major axis (at ``angle`` rad from the
    columns), ``spread / aspect`` across."""
    du, dv = _GRID_COLS - center[1], _GRID_ROWS - center[0]
    along = du * np.cos(angle) + dv * np.sin(angle)
    across = -du * np.sin(angle) + dv * np.cos(angle)
    return np.exp(-0.5 * ((along / spread) ** 2 + (across * aspect / spread) ** 2))


def _merged_pair(rng: np.random.Generator, center: np.ndarray, spread: float) -> np.ndarray:
    """Two humps 1.2-2.2 spreads apart: one elongated hump, as two gathered objects look."""
    angle = rng.uniform(0, np.pi)
    offset = np.array([np.sin(angle), np.cos(angle)]) * rng.uniform(1.2, 2.2) * spread / 2
    return _hump(center + offset, spread, 1.2, angle) + rng.uniform(0.7, 1) * _hump(
        center - offset, spread, 1.2, angle
    )


def _skewed_hump(rng: np.random.Generator, center: np.ndarray, spread: float) -> np.ndarray:
    """A hump cut off on one side (a logistic ramp across it), as a tilted object looks."""
    angle = rng.uniform(0, np.pi)
    ramp = ((_GRID_COLS - center[1]) * np.cos(angle) + (_GRID_ROWS - center[0]) * np.sin(angle)) / spread
    return _hump(center, spread) / (1 + np.exp(-3 * ramp))


def _ridge(rng: np.random.Generator, center: np.ndarray, spread: float) -> np.ndarray:
    """A flat-topped ridge 4-8 spreads long, as the boundary of two overlapping objects looks."""
    along = np.maximum(0, np.abs(_GRID_COLS - center[1]) - rng.uniform(2, 4) * spread)
    return np.exp(-0.5 * (((_GRID_ROWS - center[0]) ** 2 + along**2) / (0.5 * spread) ** 2))


def blob_maps(rng: np.random.Generator, count: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """``count`` good ConvNet-like maps (a lone hump of spread 10-25 px, a lower one far away) and
    ``count`` bad ones (a third each merged pair, skewed hump, ridge), all with smooth noise."""

    def noise() -> np.ndarray:
        coarse = rng.normal(0, 0.02, (_ROWS // 8, _COLS // 8)).astype(np.float32)
        return np.kron(coarse, np.ones((8, 8), np.float32))

    def center() -> np.ndarray:
        return np.array([rng.uniform(120, _ROWS - 120), rng.uniform(160, _COLS - 160)])

    good, bad = [], []
    for i in range(count):
        spread = rng.uniform(10, 25)
        c = center()
        lone = _hump(c, spread, rng.uniform(1, 2), rng.uniform(0, np.pi))
        far = _hump((c[0], c[1] + (200 if c[1] < _COLS / 2 else -200)), 15)
        good.append(rng.uniform(0.85, 1.0) * np.maximum(lone, rng.uniform(0.4, 0.7) * far) + noise())
        shape = (_merged_pair, _skewed_hump, _ridge)[i % 3](rng, center(), spread)
        bad.append(rng.uniform(0.85, 1.0) * shape / shape.max() + noise())
    return good, bad


# --- timings ----------------------------------------------------------------------------------------


def _median_ms(function: Callable[[object], object], inputs: list, repeats: int) -> float:
    """Median milliseconds of ``function(x)`` over ``repeats`` calls on each of ``inputs`` (after one
    warm-up call)."""
    function(inputs[0])
    times = []
    for x in inputs:
        for _ in range(repeats):
            start = time.perf_counter()
            function(x)
            times.append(time.perf_counter() - start)
    return round(1e3 * statistics.median(times), 2)


def _fresh(frame: RGBDFrame) -> RGBDFrame:
    """The same images in a new frame (nothing cached: the preprocessing runs again)."""
    return RGBDFrame(frame.rgb, frame.depth, frame.intrinsics, frame.world_T_camera, frame.t)


def preprocessing_timings(frames: list[RGBDFrame], repeats: int = 5) -> dict[str, float]:
    """Median ms per frame of the whole depth preprocessing and of each of its steps."""
    f = depth_filter
    config = f.DEFAULT_FILTER
    depths = [np.where(fr.depth > 0, fr.depth, 0).astype(np.float32) for fr in frames]

    def plane(frame: RGBDFrame) -> None:
        fitted = f.fit_table_plane(frame, config)
        f.plane_noise(frame, fitted, config)

    return {
        "preprocess_ms": _median_ms(lambda fr: f.prepared(_fresh(fr)), frames, repeats),
        "flying_ms": _median_ms(lambda d: f.remove_flying_pixels(d, config.edge_jump_m, config.flying_tolerance_m),
                                depths, repeats),
        "fill_ms": _median_ms(lambda d: f.fill_holes(d, config.edge_jump_m, config.max_hole_px), depths, repeats),
        "plane_ms": _median_ms(plane, frames, repeats),
        "smooth_ms": _median_ms(lambda d: f.guided_smooth(d, config.smooth_radius_px, 0.003), depths, repeats),
    }


def analytic_stages(frames: list[RGBDFrame], repeats: int = 5) -> dict[str, float]:
    """Median ms per frame of each stage of the analytic map with the preprocessing, on fresh frames
    (the ``stage_ms`` of :func:`analytic_affordance`)."""
    analytic_affordance(_fresh(frames[0]))
    laps: dict[str, list[float]] = {}
    for frame in frames:
        for _ in range(repeats):
            stage_ms: dict[str, float] = {}
            analytic_affordance(_fresh(frame), stage_ms=stage_ms)
            for name, ms in stage_ms.items():
                laps.setdefault(name, []).append(ms)
    return {name: round(statistics.median(ms), 2) for name, ms in laps.items()}


#: The workspace the finger grasp map is timed over (the default layout's), m.
FINGER_BOUNDS = CellLayout().workspace_bounds()


def timings(frames: list[RGBDFrame], maps: list[np.ndarray], repeats: int = 5) -> dict[str, float]:
    """Median ms per frame of the analytic map (with and without the preprocessing, and per stage)
    and the ConvNet, per map of Φ, and of the preprocessing steps; all on one CPU thread (torch's
    and OpenCV's), so that the figures do not depend on the core count or on what else runs."""
    threads, cv_threads = torch.get_num_threads(), cv2.getNumThreads()
    torch.set_num_threads(1)
    cv2.setNumThreads(1)
    try:
        raw = AnalyticConfig(depth_filter=depth_filter.NO_FILTER)
        return {
            "phi_ms": _median_ms(evaluate_phi, maps, repeats),
            "analytic_ms": _median_ms(lambda fr: analytic_affordance(_fresh(fr)), frames, repeats),
            "analytic_raw_ms": _median_ms(lambda fr: analytic_affordance(fr, raw), frames, repeats),
            "convnet_ms": _median_ms(AffordanceConvNet().eval().predict, frames, repeats),
            "finger_map_ms": _median_ms(lambda fr: finger_grasp_map(fr, FINGER_BOUNDS, COMPOSITE_HAND), frames,
                                        repeats),
            "analytic_stage_ms": analytic_stages(frames, repeats),
        } | preprocessing_timings(frames, repeats)
    finally:
        torch.set_num_threads(threads)
        cv2.setNumThreads(cv_threads)


#: The preprocessing variants :func:`sensor_steps` compares.
FILTER_VARIANTS: dict[str, depth_filter.DepthFilterConfig] = {
    "all": depth_filter.DEFAULT_FILTER,
    "none": depth_filter.NO_FILTER,
    "no_flying": replace(depth_filter.DEFAULT_FILTER, remove_flying=False),
    "no_fill": replace(depth_filter.DEFAULT_FILTER, fill_holes=False),
    "no_table": replace(depth_filter.DEFAULT_FILTER, fit_table=False),
    "no_smooth": replace(depth_filter.DEFAULT_FILTER, smooth=False),
}


def sensor_steps(sensor: str, scenes: int, seed: int = 0) -> dict[str, dict[str, float]]:
    """Per preprocessing variant: top-1 suction success of the analytic map and the lift point's
    median height error (mm) on ``scenes`` held-out simulated scenes seen through ``sensor``."""
    from cell.training.affordance_scenes import build_scene
    from cell.training.affordance_top1 import top1_pixel
    from robots.description import COMPOSITE_HAND
    from robots.interface import SuctionOutcome
    from robots.layout import CellLayout

    model, layout = PRESETS[sensor], CellLayout()
    sealed = dict.fromkeys(FILTER_VARIANTS, 0)
    errors: dict[str, list[float]] = {name: [] for name in FILTER_VARIANTS}
    for i, scene in enumerate(heldout_seeds(scenes)):
        sim = build_scene(scene)
        try:
            exact = sim.robot.camera.capture()
            depth, rgb = model.apply(exact.depth, exact.rgb, exact.intrinsics.fx, np.random.default_rng([seed, i]))
            seen = RGBDFrame(rgb, depth, exact.intrinsics, exact.world_T_camera, exact.t)
            for name, config in FILTER_VARIANTS.items():
                pixel = top1_pixel(analytic_affordance(seen, AnalyticConfig(depth_filter=config)), seen, layout)
                try:
                    lift = lift_point_from_pixel(seen, pixel, COMPOSITE_HAND.cup_radius, COMPOSITE_HAND.max_seal_angle,
                                                 config)
                except GraspError:
                    continue
                sealed[name] += sim.suction_label(lift.cup_pose(0.0))[0].value == SuctionOutcome.SEALED.value
                errors[name].append(abs(lift.position[2] - exact.deproject(*pixel)[2]))
        finally:
            sim.close()
    return {name: {"top1": round(sealed[name] / scenes, 3),
                   "lift_height_error_mm": round(1e3 * float(np.median(errors[name])), 2) if errors[name] else None}
            for name in FILTER_VARIANTS}


def top1_in_simulation(scenes: int) -> dict[str, float]:
    """``top1_analytic`` and ``top1_convnet`` on ``scenes`` held-out simulated scenes (the ConvNet on
    one CPU thread)."""
    models = {"analytic": analytic_affordance, "convnet": make_affordance("convnet")}
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        scores = top1_success(models, heldout_seeds(scenes))
    finally:
        torch.set_num_threads(threads)
    return {f"top1_{name}": round(score, 3) for name, score in scores.items()}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=30, help="good and bad maps per family (default 30)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--top1-scenes", type=int, default=30, help="held-out simulated scenes of the top-1 "
                        "success (default 30)")
    parser.add_argument("--sensor", choices=tuple(PRESETS), default="d435",
                        help="sensor preset of the per-step comparison (default d435)")
    parser.add_argument("--sensor-scenes", type=int, default=20,
                        help="held-out simulated scenes of the per-step comparison (default 20; 0 skips it)")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)

    frames = [render_boxes(synthetic_boxes(isolated_boxes(rng) + gathered_pair(rng)), _MOUNT, rng) for _ in range(4)]
    analytic_good, analytic_bad = analytic_maps(rng, args.scenes)
    blobs_good, blobs_bad = blob_maps(rng, args.scenes)
    result = timings(frames, [analytic_affordance(f) for f in frames] + blobs_bad[:4])
    result |= top1_in_simulation(args.top1_scenes)
    if args.sensor_scenes > 0:
        result["sensor_steps"] = {args.sensor: sensor_steps(args.sensor, args.sensor_scenes, args.seed)}
    result["sigma_separation"] = {
        "analytic": sigma_separation(analytic_good, analytic_bad),
        "blobs": sigma_separation(blobs_good, blobs_bad),
    }
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
