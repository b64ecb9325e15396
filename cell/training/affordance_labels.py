"""Labelling the Affordance ConvNet's scenes with the suction seal model itself.

The paper labels its scene images by hand; here the simulator labels them.  Pixels of a scene's
camera frame (mostly on objects, biased toward edges and toward where the analytic map is high,
which is where junctions fool it) are deprojected to lift points with
:func:`skills.grasp.lift_point_from_pixel`, exactly as the cell does before a lift, and the seal
model judges the cup pose there (:meth:`SimCell.suction_label`): 1 if a seal would hold, else 0 (a
pixel without depth is 0).  :class:`LabelSet` holds the network inputs and these sparse labels,
cached in ``.npz`` files.
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import cv2
import numpy as np
import torch
from tqdm import tqdm

from cell.errors import UserError
from cell.scenario import Scenario
from cell.training.affordance_scenes import HELDOUT_SCENES, SEEDS_PER_RUN, build_scene
from robots.description import COMPOSITE_HAND
from robots.interface import RGBDFrame, SuctionOutcome
from robots.pybullet.cell import SimCell
from skills.lift_point import GraspError, lift_point_from_pixel
from skills.perception.analytic import analytic_affordance
from skills.perception.convnet import ConvNetConfig, preprocess
from skills.weights import atomic_write
from skills.workspace import OBJECT_MIN_HEIGHT

#: Outcome codes stored with the labels (index into this tuple); NO_DEPTH = the pixel has no depth.
NO_DEPTH = "no_depth"
OUTCOMES = (*(o.value for o in SuctionOutcome), NO_DEPTH)



@dataclass(frozen=True)
class DataSettings:
    """What the generated label sets hold.

    Attributes:
        scenes: training scenes.
        heldout_scenes: held-out scenes (the first of :func:`heldout_seeds`): labelled for the
            validation loss and accuracy, and the top-1 success of the trained network.
        pixels_per_scene: labelled pixels per scene (distinct cells of the network's grid).
        table_fraction: share of those pixels drawn on the table (no object), the rest on objects.
        seed: the run's seed; training scene i has seed ``seed * SEEDS_PER_RUN + i``.
        scenarios: scenario files whose scenes replace the procedural ones (empty: procedural).
    """

    scenes: int = 400
    heldout_scenes: int = HELDOUT_SCENES
    pixels_per_scene: int = 400
    table_fraction: float = 0.1
    seed: int = 0
    scenarios: tuple[str, ...] = ()

    def training_seeds(self) -> range:
        return range(self.seed * SEEDS_PER_RUN, self.seed * SEEDS_PER_RUN + self.scenes)


def seal_outcome(sim: SimCell, frame: RGBDFrame, pixel: tuple[int, int]) -> str:
    """The seal model's verdict (a :data:`OUTCOMES` value) for a lift at ``pixel`` (row, col) of
    ``frame``, with the lift point and cup pose the cell itself would use."""
    try:
        lift = lift_point_from_pixel(frame, pixel, COMPOSITE_HAND.cup_radius, COMPOSITE_HAND.max_seal_angle)
    except GraspError:
        return NO_DEPTH
    return sim.suction_label(lift.cup_pose(0.0))[0].value


def frame_pixel(cell: tuple[int, int], frame_shape: tuple[int, int], config: ConvNetConfig) -> tuple[int, int]:
    """The camera pixel (row, col) at the centre of network-grid cell ``cell`` (row, col)."""
    return (int((cell[0] + 0.5) * frame_shape[0] / config.input_rows),
            int((cell[1] + 0.5) * frame_shape[1] / config.input_cols))


def label_cells(inputs: torch.Tensor, frame: RGBDFrame, count: int, table_fraction: float,
                rng: np.random.Generator, config: ConvNetConfig) -> np.ndarray:
    """Distinct grid cells (k, 2) (row, col) to label: ``table_fraction`` of ``count`` uniformly on the
    table, the rest on objects, weighted 1 + 2 near a height step (within a cup radius) + 4 where the
    analytic map exceeds 0.2."""
    height = inputs[0, 3].numpy() * config.height_scale
    on_object = height > OBJECT_MIN_HEIGHT
    kernel = np.ones((3, 3), np.uint8)
    steps = (cv2.dilate(height, kernel) - cv2.erode(height, kernel)) > 0.005
    cells_per_metre = frame.intrinsics.fx / float(frame.world_T_camera[2, 3]) * config.input_rows / frame.shape[0]
    cup_cells = 2 * round(COMPOSITE_HAND.cup_radius * cells_per_metre) + 1
    near_step = cv2.dilate(steps.astype(np.uint8), np.ones((cup_cells, cup_cells), np.uint8)) > 0
    analytic = cv2.resize(analytic_affordance(frame), (config.input_cols, config.input_rows),
                          interpolation=cv2.INTER_AREA) > 0.2
    object_weight = on_object * (1.0 + 2.0 * near_step + 4.0 * analytic)
    n_table = round(count * table_fraction)
    chosen = np.concatenate([_draw(object_weight.ravel(), count - n_table, rng),
                             _draw((~on_object).ravel().astype(float), n_table, rng)])
    return np.stack(np.unravel_index(chosen, on_object.shape), axis=1)


def _draw(weights: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """Up to ``count`` distinct indices drawn with probability proportional to ``weights``."""
    count = min(count, int(np.count_nonzero(weights)))
    if count == 0:
        return np.zeros(0, int)
    return rng.choice(weights.size, size=count, replace=False, p=weights / weights.sum())


@dataclass(frozen=True)
class LabelSet:
    """Network inputs of several scenes and their sparse seal labels.

    Attributes:
        inputs: float16 (scenes, 4, rows, cols), :func:`preprocess` of each frame.
        scene, row, col: int32 (k,): the scene and grid cell of each label.
        outcome: int8 (k,): index into :data:`OUTCOMES` (label 1 iff SEALED).
        meta: what was generated (the :class:`DataSettings` part it depends on, the seeds).
    """

    inputs: np.ndarray
    scene: np.ndarray
    row: np.ndarray
    col: np.ndarray
    outcome: np.ndarray
    meta: dict

    @cached_property
    def label(self) -> np.ndarray:
        """float32 (k,): 1 where the seal model sealed."""
        return (self.outcome == OUTCOMES.index(SuctionOutcome.SEALED.value)).astype(np.float32)

    def counts(self) -> dict[str, int]:
        """How many scenes, labels, positive labels and labels of each outcome."""
        counts = Counter(OUTCOMES[i] for i in self.outcome.tolist())
        return {"scenes": len(self.inputs), "labels": len(self.outcome), "positive": int(self.label.sum()),
                "outcomes": dict(sorted(counts.items()))}

    def save(self, path: Path) -> None:
        """Write to ``path`` (.npz) atomically (:func:`skills.weights.atomic_write`: fsync, rename)."""
        atomic_write(path, lambda f: np.savez_compressed(f, inputs=self.inputs, scene=self.scene, row=self.row,
                                                          col=self.col, outcome=self.outcome,
                                                          meta=json.dumps(self.meta)))

    @staticmethod
    def load(path: Path) -> LabelSet:
        """Read a file written by :meth:`save`; raises UserError naming it if it is unreadable."""
        try:
            with np.load(path) as data:
                fields_ = {k: data[k] for k in ("inputs", "scene", "row", "col", "outcome")}
                meta = json.loads(str(data["meta"]))
        except (OSError, ValueError, KeyError) as exc:
            raise UserError(f"{path}: not a readable label file ({exc}); delete it to generate the labels again") \
                from None
        return LabelSet(**fields_, meta=meta)


def label_scene(seed: int, scenarios: Sequence[Scenario], pixels: int, table_fraction: float,
                config: ConvNetConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simulate scene ``seed`` and label it: (float16 (4, rows, cols) input, int (k, 2) grid cells,
    int8 (k,) outcome indices)."""
    sim = build_scene(seed, scenarios)
    try:
        frame = sim.robot.camera.capture()
        inputs = preprocess(frame, config)
        cells = label_cells(inputs, frame, pixels, table_fraction, np.random.default_rng(seed), config)
        outcomes = [OUTCOMES.index(seal_outcome(sim, frame, frame_pixel(c, frame.shape, config))) for c in cells]
    finally:
        sim.close()
    return inputs[0].numpy().astype(np.float16), cells, np.asarray(outcomes, np.int8)


def generate_labels(seeds: Sequence[int], scenarios: Sequence[Scenario], settings: DataSettings,
                    config: ConvNetConfig, what: str) -> LabelSet:
    """Label the scenes ``seeds`` (a progress bar named ``what``)."""
    inputs, scene, cells, outcome = [], [], [], []
    for i, seed in enumerate(tqdm(seeds, desc=what, unit="scene", file=sys.stderr)):
        x, c, o = label_scene(seed, scenarios, settings.pixels_per_scene, settings.table_fraction, config)
        inputs.append(x)
        cells.append(c)
        outcome.append(o)
        scene.append(np.full(len(o), i, np.int32))
    cells_all = np.concatenate(cells).astype(np.int32)
    return LabelSet(np.stack(inputs), np.concatenate(scene), cells_all[:, 0], cells_all[:, 1],
                    np.concatenate(outcome), _label_meta(seeds, scenarios, settings))


def _label_meta(seeds: Sequence[int], scenarios: Sequence[Scenario], settings: DataSettings) -> dict:
    """What a label set depends on (a cached one is reused only if this matches)."""
    return {"seeds": [int(seeds[0]), int(seeds[-1]) + 1] if len(seeds) else [], "outcomes": list(OUTCOMES),
            "pixels_per_scene": settings.pixels_per_scene, "table_fraction": settings.table_fraction,
            "scenarios": [scenario.source for scenario in scenarios]}


def cached_labels(path: Path, seeds: Sequence[int], scenarios: Sequence[Scenario], settings: DataSettings,
                  config: ConvNetConfig, what: str) -> LabelSet:
    """The label set at ``path`` if it was generated with these seeds and settings, else a new one
    (written there)."""
    if path.is_file():
        labels = LabelSet.load(path)
        if labels.meta == _label_meta(seeds, scenarios, settings):
            print(f"{what}: {len(labels.inputs)} scenes from {path}", file=sys.stderr)
            return labels
        print(f"{what}: {path} was generated with other settings: generating again", file=sys.stderr)
    labels = generate_labels(seeds, scenarios, settings, config, what)
    labels.save(path)
    return labels
