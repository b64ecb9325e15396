"""Challenging clutters for the paper's simulation experiment, drawn from a seeded generator.

Paper, "Experiment of DQN Performance in Simulation Environment": 11 blocks in hand-designed
challenging scenes.  Two sources, both of :class:`SceneSource` (``sample(rng) -> Scenario``):

- :class:`ProceduralClutter`: 11 boxes 4-6 cm across and 3-6 cm high grouped into the situations the
  affordance map fails on: touching pairs and rows of equal height (gathering), 2 x 2 blocks,
  bridges (a flat block across two legs) and half-covered blocks (covering);
- :class:`ShippedScenes`: the files of ``scenarios/challenging/`` (packed masses) and
  ``scenarios/situations/`` (one failure situation each), each draw moved by a small
  seeded rigid :class:`SceneJitter` (the whole scene shifted and turned, so every contact stays).

:func:`make_scene_source` builds one from the names the training and evaluation commands take.
Every scene comes with the paper-sim protocol and its 30-operation budget.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol

import numpy as np

from cell.errors import UserError
from cell.scenario import Scenario, ScenarioError, load_scenario, parse_scenario

#: The paper's simulation test: 5 removals within this many operations.
PAPER_SIM_OPERATIONS = 30
#: Where the shipped challenging scenes (the experiment's) and the failure situations are.
CHALLENGING_DIR = Path(__file__).resolve().parents[2] / "scenarios" / "challenging"
SITUATIONS_DIR = CHALLENGING_DIR.parent / "situations"
#: Names :func:`make_scene_source` knows besides file and folder paths.
SCENE_SOURCES = ("procedural", "shipped", "mixed")

_CLASSES = ("red", "green", "blue", "yellow")
_SORT = {"red": "left", "yellow": "left", "blue": "right", "green": "right"}
_SIDE = (0.04, 0.06)  # m, box footprint sides: a face of 4 cm or more is liftable alone (Φ > 0.85)
_HEIGHT = (0.03, 0.06)  # m, box heights
_LIFT = 0.001  # m, gap under an object resting on others (it settles onto them)


class SceneSource(Protocol):
    """Draws one paper-sim scene from ``rng``."""

    def sample(self, rng: np.random.Generator) -> Scenario: ...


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

    def sample(self, rng: np.random.Generator) -> Scenario:
        scenario = self.scenarios[int(rng.integers(len(self.scenarios)))]
        return scenario if self.jitter is None else self.jitter.apply(scenario, rng)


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
Block = tuple[float, float, float | None, tuple[float, float, float]]  # local x, y, z (None: on the table), size


def _touching_row(rng: np.random.Generator, count: int) -> list[Block]:
    """``count`` equal boxes side by side, touching (the map sees one long object)."""
    sx, sy, sz = rng.uniform(*_SIDE), rng.uniform(*_SIDE), rng.uniform(*_HEIGHT)
    offsets = (np.arange(count) - (count - 1) / 2) * sx
    return [(float(x), 0.0, None, (sx, sy, sz)) for x in offsets]


def _square(rng: np.random.Generator) -> list[Block]:
    """A 2 x 2 block of touching equal boxes."""
    side, sz = rng.uniform(*_SIDE), rng.uniform(*_HEIGHT)
    h = side / 2
    return [(x, y, None, (side, side, sz)) for x in (-h, h) for y in (-h, h)]


def _bridge(rng: np.random.Generator) -> list[Block]:
    """Two legs 1-1.5 cm apart and a flat block across them (from above, one object)."""
    leg, leg_h, gap = rng.uniform(0.04, 0.045), rng.uniform(0.03, 0.045), rng.uniform(0.01, 0.015)
    span = (gap + leg + rng.uniform(0.01, 0.02), rng.uniform(0.04, 0.045), 0.03)
    x = (gap + leg) / 2
    return [(-x, 0.0, None, (leg, leg, leg_h)), (x, 0.0, None, (leg, leg, leg_h)),
            (0.0, 0.0, leg_h + span[2] / 2 + _LIFT, span)]


def _covered(rng: np.random.Generator) -> list[Block]:
    """A flat block with a smaller one lying on it, up to 1 cm over its edge (covering)."""
    base = (rng.uniform(0.05, _SIDE[1]), rng.uniform(0.05, _SIDE[1]), rng.uniform(0.03, 0.04))
    cover = (rng.uniform(0.04, 0.05), rng.uniform(0.04, 0.05), 0.03)
    dx, dy = rng.uniform(0.0, base[0] / 2 - cover[0] / 2 + 0.01), rng.uniform(-0.01, 0.01)
    return [(0.0, 0.0, None, base), (dx, dy, base[2] + cover[2] / 2 + _LIFT, cover)]


#: Cluster kinds and how many blocks each has ("single" only completes a scene).
_CLUSTERS = {"pair": 2, "row": 3, "square": 4, "bridge": 3, "covered": 2, "single": 1}


def _cluster(kind: str, rng: np.random.Generator) -> list[Block]:
    if kind in ("single", "pair", "row"):
        return _touching_row(rng, _CLUSTERS[kind])
    return {"square": _square, "bridge": _bridge, "covered": _covered}[kind](rng)


@dataclass(frozen=True)
class ProceduralClutter:
    """11 boxes in tight clusters, drawn from the generator (the paper's challenging clutter).

    Attributes:
        blocks: boxes per scene (the paper's 11).
        area_m: side of the square, centred on the workspace, the cluster centres fall in, metres.
        gap_m: (least, most) clearance between neighbouring clusters, metres; 0 lets clusters touch.
    """

    blocks: int = 11
    area_m: float = 0.28
    gap_m: tuple[float, float] = (0.0, 0.03)

    def sample(self, rng: np.random.Generator) -> Scenario:
        for _ in range(100):
            objects = self._draw(rng)
            if objects is None:
                continue
            data = {"name": "procedural_clutter", "description": f"{self.blocks} boxes in tight clusters",
                    "tree": "active_pick_and_sort", "objects": objects, "sort": dict(_SORT),
                    "protocol": "paper-sim", "limits": {"max_operations": PAPER_SIM_OPERATIONS}}
            try:
                return parse_scenario(data, "procedural challenging clutter")
            except ScenarioError:
                continue
        raise RuntimeError("could not place a procedural clutter in 100 draws; widen area_m")

    def _draw(self, rng: np.random.Generator) -> list[dict] | None:
        """The objects of one scene as scenario entries, or None when the clusters did not fit."""
        kinds, left = [], self.blocks
        while left > 0:
            fitting = [k for k, n in _CLUSTERS.items() if 1 < n <= left] or ["single"]
            kinds.append(fitting[int(rng.integers(len(fitting)))])
            left -= _CLUSTERS[kinds[-1]]
        placed: list[tuple[np.ndarray, float]] = []  # cluster centre, radius
        objects: list[dict] = []
        for kind in kinds:
            blocks = _cluster(kind, rng)
            radius = max(math.hypot(abs(x) + s[0] / 2, abs(y) + s[1] / 2) for x, y, _, s in blocks)
            for _ in range(50):
                centre = np.array([0.5, 0.0]) + rng.uniform(-self.area_m / 2, self.area_m / 2, size=2)
                gap = rng.uniform(*self.gap_m)
                if all(np.linalg.norm(centre - c) >= radius + r + gap for c, r in placed):
                    break
            else:
                return None
            placed.append((centre, radius))
            yaw = rng.uniform(-math.pi, math.pi)
            c, s = math.cos(yaw), math.sin(yaw)
            for x, y, z, size in blocks:
                xy = centre + np.array([c * x - s * y, s * x + c * y])
                position = [round(float(v), 5) for v in xy] + ([] if z is None else [round(z, 5)])
                objects.append({"name": f"{kind}{len(objects)}", "shape": "box",
                                "class": _CLASSES[int(rng.integers(len(_CLASSES)))],
                                "size": [round(float(v), 4) for v in size], "position": position,
                                "yaw_deg": round(math.degrees(yaw), 3)})
        return objects


@dataclass(frozen=True)
class MixedScenes:
    """Each draw from one of ``sources``, chosen uniformly."""

    sources: tuple[SceneSource, ...]

    def sample(self, rng: np.random.Generator) -> Scenario:
        return self.sources[int(rng.integers(len(self.sources)))].sample(rng)


def make_scene_source(spec: str | Sequence[str | Path] = "mixed", jitter: SceneJitter | None = DEFAULT_JITTER
                      ) -> SceneSource:
    """The scenes named by ``spec``.

    Args:
        spec: "procedural" (:class:`ProceduralClutter`), "shipped" (``scenarios/challenging/`` and
            ``scenarios/situations/``),
            "mixed" (half of each), or scenario files and folders (a list of one name is the name).
        jitter: the move of each draw of a shipped scene (None: exactly as written).
    """
    if not isinstance(spec, (str, Path)) and len(spec) == 1 and spec[0] in SCENE_SOURCES:
        spec = spec[0]
    if isinstance(spec, str) and spec in SCENE_SOURCES:
        if spec == "procedural":
            return ProceduralClutter()
        shipped = ShippedScenes.from_paths([CHALLENGING_DIR, SITUATIONS_DIR], jitter)
        return shipped if spec == "shipped" else MixedScenes((ProceduralClutter(), shipped))
    return ShippedScenes.from_paths([spec] if isinstance(spec, (str, Path)) else list(spec), jitter)
