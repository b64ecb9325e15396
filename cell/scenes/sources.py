"""Scenes of the paper's simulation experiment (11 blocks, 5 removals within 30 operations).

Paper, "Experiment of DQN Performance in Simulation Environment": hand-designed challenging scenes.
All sources are :class:`SceneSource` (``sample(rng) -> Scenario``, every scene under the paper-sim
protocol and its 30-operation budget).

Procedural sources (the push DQN trains on these only; they never read a file):

- :class:`ProceduralClutter` (``clutter``): 11 boxes 4-6 cm across in the situations the
  affordance map fails on: touching pairs and rows of equal height (gathering), 2 x 2 blocks,
  bridges and half-covered blocks (covering);
- :class:`PackedMasses` (``packed``): one or two masses of equal-height blocks touching on every
  side, like ``scenarios/challenging``;
- :class:`TightMixed` (``tight``): two tight arrangements of mixed toy blocks (cubes, bricks,
  posts, prisms, cans, discs, thin boxes: packed, touching, leaning, stacked);
- ``procedural``: each draw from one of the three, chosen uniformly (:data:`TRAINING_SCENES`);
- :class:`~cell.scenes.products.ProductClutter` (``products``): 6-9 everyday products of the
  object library's ``everyday:train`` identities, touching, stacked and leaning;
- ``world``: half ``procedural``, half ``products`` (:data:`WORLD_SCENES`, what the committed
  weights are trained on).

The validation scenes of a training run are its draws from the seeds :func:`validation_seeds` (a
seed range no training run starts from) with ``validation=True``: product scenes then hold
``everyday:validation`` identities, never a training one.

Shipped sources (for evaluation and the environment, never for training):
:class:`ShippedScenes` (``shipped``: the files of ``scenarios/challenging/`` and
``scenarios/situations/``, or any files given), each draw moved by a small seeded rigid
:class:`SceneJitter` (the whole scene shifted and turned, so every contact stays); ``mixed`` =
half procedural, half shipped.  The generators themselves live in :mod:`cell.scenes`.

:func:`make_scene_source` builds one from the names the training and evaluation commands take.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol

import numpy as np

from cell.errors import UserError
from cell.scenario import Scenario, load_scenario
from cell.scenes.drawing import PAPER_SIM_OPERATIONS, draws, procedural_scenario, scatter
from cell.scenes.failure_cases import bridge, covered, square, touching_row
from cell.scenes.packed import packed_mass
from cell.scenes.products import ProductClutter
from cell.scenes.toy_blocks import tight_arrangement
from robots.objects import ObjectSpec

#: Where the shipped challenging scenes (the experiment's) and the failure situations are.
SHIPPED_DIR = Path(__file__).resolve().parents[2] / "scenarios"
CHALLENGING_DIR = SHIPPED_DIR / "challenging"
SITUATIONS_DIR = SHIPPED_DIR / "situations"
#: Names of the procedural sources (the only ones training takes).
PROCEDURAL_SOURCES = ("procedural", "clutter", "packed", "tight", "products", "world")
#: Names :func:`make_scene_source` knows besides file and folder paths.
SCENE_SOURCES = (*PROCEDURAL_SOURCES, "shipped", "mixed")
#: First seed of the validation scenes: training runs take seeds below it.
VALIDATION_SEED0 = 2**31


class SceneSource(Protocol):
    """Draws one paper-sim scene from ``rng``; ``validation``: a scene of the source's validation set
    (a training source of library products draws its validation identities; the others' validation
    scenes differ from their training ones by seed, :func:`validation_seeds`)."""

    def sample(self, rng: np.random.Generator, validation: bool = False) -> Scenario: ...


def paper_sim(scenario: Scenario) -> Scenario:
    """``scenario`` under the paper-sim protocol with its 30-operation budget."""
    return replace(scenario, protocol="paper-sim",
                   limits=replace(scenario.limits, max_operations=PAPER_SIM_OPERATIONS))


# -- shipped scenes with jitter ------------------------------------------------------------------------
@dataclass(frozen=True)
class SceneJitter:
    """A rigid move of a whole scene: a turn about the workspace centre, then a shift.

    Attributes:
        shift_m: largest shift along x and y, metres (smaller where the scene would leave the workspace).
        turn_deg: largest turn about the vertical axis, degrees.
    """

    shift_m: float = 0.01
    turn_deg: float = 10.0

    def apply(self, scenario: Scenario, rng: np.random.Generator) -> Scenario:
        """``scenario`` moved by a draw from ``rng`` (explicit objects only; a random drop follows its seed)."""
        if not scenario.objects:
            return scenario
        turn = math.radians(self.turn_deg) * rng.uniform(-1.0, 1.0)
        layout = scenario.layout()
        centre = np.asarray(layout.workspace_center)
        c, s = math.cos(turn), math.sin(turn)
        rotation = np.array([[c, -s], [s, c]])
        turned = [centre + rotation @ (np.asarray(obj.position[:2]) - centre) for obj in scenario.objects]
        reach = np.array([math.hypot(obj.size[0], obj.size[1]) / 2 for obj in scenario.objects])[:, None]
        low, high = layout.workspace_bounds()
        room_low = low - (np.min(np.asarray(turned) - reach, axis=0))  # shifts that keep every object inside
        room_high = high - (np.max(np.asarray(turned) + reach, axis=0))
        lo, hi = np.maximum(-self.shift_m, room_low), np.minimum(self.shift_m, room_high)
        if np.any(lo > hi):  # the turn alone pushes the scene out: keep it where it is
            return scenario
        shift = rng.uniform(lo, hi)
        objects = tuple(
            replace(obj, position=(*(xy + shift).round(5).tolist(), obj.position[2]),
                    rpy=(obj.rpy[0], obj.rpy[1], obj.rpy[2] + turn))
            for obj, xy in zip(scenario.objects, turned, strict=True))
        return replace(scenario, objects=objects)


#: The jitter of shipped scenes unless told otherwise: ±1 cm, ±10°.
DEFAULT_JITTER = SceneJitter()


@dataclass(frozen=True)
class ShippedScenes:
    """Scenario files drawn uniformly, each draw jittered.

    Attributes:
        scenarios: the loaded scenes (paper-sim protocol, 30 operations).
        jitter: the move of each draw, or None for the scenes exactly as written.
    """

    scenarios: tuple[Scenario, ...]
    jitter: SceneJitter | None = DEFAULT_JITTER

    @classmethod
    def from_paths(cls, paths: Sequence[str | Path], jitter: SceneJitter | None = DEFAULT_JITTER) -> ShippedScenes:
        """Load the files ``paths`` (folders stand for their ``*.yaml``, sorted)."""
        files = scenario_files(paths)
        return cls(tuple(paper_sim(load_scenario(path)) for path in files), jitter)

    def sample(self, rng: np.random.Generator, validation: bool = False) -> Scenario:
        scenario = self.scenarios[int(rng.integers(len(self.scenarios)))]
        return scenario if self.jitter is None else self.jitter.apply(scenario, rng)


def refuse_shipped(paths: Sequence[str | Path], command: str) -> None:
    """Raise UserError naming the first of the scenario files ``paths`` (folders: their ``*.yaml``)
    that is a shipped test scene (under ``scenarios/``): ``command`` trains, and never on those."""
    for path in scenario_files(paths):
        if path.resolve().is_relative_to(SHIPPED_DIR):
            raise UserError(f"{path}: a shipped test scene (under scenarios/); {command} trains on its procedural "
                            "scenes (no scenario arguments) or on your own scenario files, never on these")


def scenario_files(paths: Sequence[str | Path]) -> list[Path]:
    """The scenario files of ``paths``: files as given, folders as their ``*.yaml`` (sorted)."""
    files: list[Path] = []
    for path in map(Path, paths):
        found = sorted(path.glob("*.yaml")) if path.is_dir() else [path]
        if not found:
            raise UserError(f"{path}: no *.yaml scenario files in this folder")
        files.extend(found)
    return files


# -- procedural scenes ---------------------------------------------------------------------------------------
#: Cluster kinds of :class:`ProceduralClutter` and how many blocks each has ("single" only completes a scene).
_CLUSTERS = {"pair": 2, "row": 3, "square": 4, "bridge": 3, "covered": 2, "single": 1}


def _cluster(kind: str, rng: np.random.Generator, tag: str) -> list[ObjectSpec]:
    if kind in ("single", "pair", "row"):
        return touching_row(rng, _CLUSTERS[kind], tag)
    return {"square": square, "bridge": bridge, "covered": covered}[kind](rng, tag)


@dataclass(frozen=True)
class ProceduralClutter:
    """11 boxes in tight clusters, drawn from the generator (the paper's challenging clutter):
    touching pairs and rows, 2 x 2 blocks, bridges and half-covered blocks
    (:mod:`cell.scenes.failure_cases`).

    Attributes:
        blocks: boxes per scene (the paper's 11).
        area_m: side of the square, centred on the workspace, the cluster centres fall in, metres.
        gap_m: (least, most) clearance between neighbouring clusters, metres; 0 lets clusters touch.
    """

    blocks: int = 11
    area_m: float = 0.28
    gap_m: tuple[float, float] = (0.0, 0.03)

    def sample(self, rng: np.random.Generator, validation: bool = False) -> Scenario:
        return draws("clutter", lambda: self._draw(rng))

    def _draw(self, rng: np.random.Generator) -> Scenario | None:
        kinds, left = [], self.blocks
        while left > 0:
            fitting = [k for k, n in _CLUSTERS.items() if 1 < n <= left] or ["single"]
            kinds.append(fitting[int(rng.integers(len(fitting)))])
            left -= _CLUSTERS[kinds[-1]]
        groups = [_cluster(kind, rng, f"{kind}{k}_") for k, kind in enumerate(kinds)]
        objects = scatter(rng, groups, self.area_m, self.gap_m)
        return None if objects is None else procedural_scenario(
            "procedural_clutter", f"{self.blocks} boxes in tight clusters", objects)


@dataclass(frozen=True)
class PackedMasses:
    """One mass of ``blocks`` equal-height blocks touching on every side, or two smaller ones side by
    side (:func:`cell.scenes.packed.packed_mass`), like the shipped challenging scenes.

    Attributes:
        blocks: blocks per scene.
        two_masses: probability of two masses (split 6 + 5 for 11 blocks) instead of one.
        area_m: side of the square the masses' centres fall in, m.
    """

    blocks: int = 11
    two_masses: float = 0.35
    area_m: float = 0.12

    def sample(self, rng: np.random.Generator, validation: bool = False) -> Scenario:
        return draws("packed mass", lambda: self._draw(rng))

    def _draw(self, rng: np.random.Generator) -> Scenario | None:
        if rng.random() < self.two_masses:
            first = (self.blocks + 1) // 2
            groups = [packed_mass(rng, first, (0.0, 0.0), 0.0, "a"),
                      packed_mass(rng, self.blocks - first, (0.0, 0.0), 0.0, "b")]
            objects = scatter(rng, groups, self.area_m + 0.08, (0.0, 0.01))
        else:
            objects = scatter(rng, [packed_mass(rng, self.blocks, (0.0, 0.0), 0.0)], self.area_m, (0.0, 0.0))
        return None if objects is None else procedural_scenario(
            "procedural_packed", f"{self.blocks} equal-height blocks packed touching", objects)


@dataclass(frozen=True)
class TightMixed:
    """Two tight arrangements of 3-6 mixed toy blocks each (:func:`cell.scenes.toy_blocks.tight_arrangement`:
    cubes, bricks, posts, prisms, cans, discs, thin boxes; packed, touching, leaning, stacked).

    Attributes:
        per_arrangement: (least, most) objects of each arrangement.
        arrangements: arrangements per scene.
        area_m: side of the square their centres fall in, m.
        gap_m: (least, most) clearance between the arrangements' circumscribed circles, m.
    """

    per_arrangement: tuple[int, int] = (3, 6)
    arrangements: int = 2
    area_m: float = 0.20
    gap_m: tuple[float, float] = (0.0, 0.02)

    def sample(self, rng: np.random.Generator, validation: bool = False) -> Scenario:
        return draws("tight arrangement", lambda: self._draw(rng))

    def _draw(self, rng: np.random.Generator) -> Scenario | None:
        groups = [list(tight_arrangement(rng, int(rng.integers(self.per_arrangement[0], self.per_arrangement[1] + 1)),
                                         (0.0, 0.0), 0.0, prefix=f"g{k}_").objects)
                  for k in range(self.arrangements)]
        objects = scatter(rng, groups, self.area_m, self.gap_m)
        return None if objects is None else procedural_scenario(
            "procedural_tight", "tight arrangements of mixed toy blocks", objects)


@dataclass(frozen=True)
class MixedScenes:
    """Each draw from one of ``sources``, chosen uniformly."""

    sources: tuple[SceneSource, ...]

    def sample(self, rng: np.random.Generator, validation: bool = False) -> Scenario:
        return self.sources[int(rng.integers(len(self.sources)))].sample(rng, validation)


#: Toy-block scenes: clutters, packed masses and tight mixed arrangements, in equal parts.
TRAINING_SCENES = MixedScenes((ProceduralClutter(), PackedMasses(), TightMixed()))
#: What the push DQN and its committed weights train on: toy-block scenes and clutters of everyday
#: products (``everyday:train``; validation: ``everyday:validation``), in equal parts.
WORLD_SCENES = MixedScenes((TRAINING_SCENES, ProductClutter()))


def validation_seeds(count: int) -> range:
    """Seeds of ``count`` validation scenes: scene i is the first draw of a generator seeded
    ``VALIDATION_SEED0 + i`` (``PushToPickEnv.reset(seed=...)``); training seeds stay below."""
    return range(VALIDATION_SEED0, VALIDATION_SEED0 + count)


def procedural_source(name: str) -> SceneSource:
    """The procedural source ``name`` (one of :data:`PROCEDURAL_SOURCES`)."""
    sources = {"procedural": TRAINING_SCENES, "clutter": ProceduralClutter(), "packed": PackedMasses(),
               "tight": TightMixed(), "products": ProductClutter(), "world": WORLD_SCENES}
    return sources[name]


def make_scene_source(spec: str | Sequence[str | Path] = "mixed", jitter: SceneJitter | None = DEFAULT_JITTER
                      ) -> SceneSource:
    """The scenes named by ``spec``.

    Args:
        spec: a procedural source ("procedural", "clutter", "packed", "tight", "products", "world"), "shipped"
            (``scenarios/challenging/`` and ``scenarios/situations/``), "mixed" (half procedural,
            half shipped), or scenario files and folders (a list of one name is the name).
        jitter: the move of each draw of a shipped scene (None: exactly as written).
    """
    if not isinstance(spec, (str, Path)) and len(spec) == 1 and spec[0] in SCENE_SOURCES:
        spec = spec[0]
    if isinstance(spec, str) and spec in SCENE_SOURCES:
        if spec in PROCEDURAL_SOURCES:
            return procedural_source(spec)
        shipped = ShippedScenes.from_paths([CHALLENGING_DIR, SITUATIONS_DIR], jitter)
        return shipped if spec == "shipped" else MixedScenes((TRAINING_SCENES, shipped))
    return ShippedScenes.from_paths([spec] if isinstance(spec, (str, Path)) else list(spec), jitter)
