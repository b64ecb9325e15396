"""Clutters of everyday products, as a tote emptied onto the table leaves them.

:class:`ProductClutter` draws 6 to 9 products (identities of one split of the object library,
:mod:`robots.objects.library`: mixed families, each with a random sort class and yaw) and arranges
them as a cell meets them: most in groups of two to four standing or lying side by side with their
outlines touching (a lying bottle against a carton, two cans rim to rim), the groups scattered over
the middle of the workspace with little or no room between them, and a share of the products
dropped from a few millimetres onto another, where they come to rest stacked on it or leaning
against it.  The cell's simulator settles a scene when it builds it.

The split decides what the scene may hold: ``everyday:train`` for the push DQN's and the
affordance ConvNet's training scenes, ``everyday:validation`` for the scenes that choose their best
weights (``sample(rng, validation=True)`` of a training source), ``everyday:test`` for the shipped
test set ``scenarios/everyday/`` (:mod:`cell.scenes.everyday`) alone.  Lengths in metres.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from cell.scenario import Scenario
from cell.scenes.drawing import draws, procedural_scenario
from cell.scenes.placing import place
from robots.objects import CLASS_COLOURS, ObjectSpec, footprint, model_object, overlap_depth, raise_clear
from robots.objects.library import split_members

#: Where the clutter gathers: the default workspace's centre, m.
WORKSPACE_CENTRE = (0.5, 0.0)
#: Only a product at most this tall for its narrower side is dropped onto another (a carton, tray or
#: pouch lying flat; a standing can topples off, a lying bottle or tube rolls off).
FLAT_RATIO = 0.6
#: Products dropped onto others land on one whose centre is this near the workspace centre, m.
BASE_REACH_M = 0.12
#: Gap left between the outlines of two products of a group, m (they touch once settled).
TOUCH_GAP_M = 0.001


@functools.cache
def _members(split: str) -> tuple[str, ...]:
    return split_members(split)


def validation_split(split: str) -> str:
    """The validation split beside the training split ``split`` (``everyday:train`` ->
    ``everyday:validation``); ValueError for a split that is not a training one."""
    prefix, _, name = split.rpartition(":")
    if name != "train":
        raise ValueError(f"{split!r} is not a training split (<library>:train); its validation scenes are undefined")
    return f"{prefix}:validation"


def outline_area(outline: np.ndarray) -> float:
    """The area of a polygon (k, 2) on the table, m^2 (shoelace)."""
    x, y = outline[:, 0], outline[:, 1]
    return 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))


def touching_group(products: Sequence[ObjectSpec], rng: np.random.Generator) -> list[ObjectSpec]:
    """``products`` (each at the origin, resting, turned as given) in a row along x, each one's outline
    :data:`TOUCH_GAP_M` from the row so far, shifted sideways by up to a quarter of its width; the row
    centred on the origin."""
    placed: list[ObjectSpec] = []
    for product in products:
        if placed:
            side = float(rng.uniform(-0.25, 0.25)) * min(product.size[:2])
            start = max(float(p.position[0]) for p in placed)
            product = replace(product, position=(_clear_along_x([footprint(p) for p in placed], product, start, side),
                                                 side, None))
        placed.append(product)
    shift = np.mean([p.position[:2] for p in placed], axis=0)
    return [replace(p, position=(p.position[0] - shift[0], p.position[1] - shift[1], None)) for p in placed]


def _first_clear(overlaps, low: float, high: float, steps: int = 12) -> float:
    """The least t in [low, high] at which ``overlaps(t)`` turns False (it is True at ``low``, False at
    ``high``), by bisection."""
    for _ in range(steps):
        middle = (low + high) / 2
        low, high = (middle, high) if overlaps(middle) else (low, middle)
    return high


def _apart(outlines: Sequence[np.ndarray], others: Sequence[np.ndarray], gap: float) -> bool:
    """True if every outline of ``outlines`` is ``gap`` (m) clear of every one of ``others`` (the exact
    test only where their bounding boxes come within ``gap``)."""
    for a in outlines:
        low, high = a.min(axis=0) - gap, a.max(axis=0) + gap
        for b in others:
            if np.all(b.max(axis=0) > low) and np.all(b.min(axis=0) < high) and overlap_depth(a, b) > -gap:
                return False
    return True


def _clear_along_x(outlines: Sequence[np.ndarray], product: ObjectSpec, start: float, side: float) -> float:
    """The least x beyond ``start`` (m) where ``product``, at (x, ``side``), is :data:`TOUCH_GAP_M` clear of
    every outline (to 0.1 mm over 30 cm)."""
    def overlaps(x: float) -> bool:
        return not _apart([footprint(replace(product, position=(x, side, None)))], outlines, TOUCH_GAP_M)

    return _first_clear(overlaps, start, start + 0.3)


def _slide(group: Sequence[ObjectSpec], yaw: float, start: np.ndarray, target: np.ndarray,
           outlines: Sequence[np.ndarray], gap: float) -> list[ObjectSpec]:
    """``group`` turned by ``yaw`` and moved from ``start`` (free) toward ``target`` as far as its outlines
    stay ``gap`` (m) clear of ``outlines``."""
    def at(t: float) -> list[ObjectSpec]:
        return place(group, start + t * (target - start), yaw)

    def overlaps(t: float) -> bool:
        return not _apart([footprint(o) for o in at(t)], outlines, gap)

    return at(1.0 if not overlaps(1.0) else 1.0 - _first_clear(lambda u: overlaps(1.0 - u), 0.0, 1.0))


def gather(groups: Sequence[Sequence[ObjectSpec]], rng: np.random.Generator, centre: Sequence[float],
           spread_m: float, gap_m: tuple[float, float], headings: int = 8) -> list[ObjectSpec]:
    """The ``groups`` (each built around the origin) gathered into one compact clutter around
    ``centre`` (x, y), m.  Each group, turned by a random yaw, heads for a point within ``spread_m`` / 2
    (m) of ``centre`` from 0.8 m away (clear of any clutter that fits a workspace) along ``headings``
    directions (a random one and those evenly around it), stops on each where its outlines come
    within a gap drawn from ``gap_m`` (m) of the groups before it, and stays where its outline reaches
    least far from ``centre`` (the first reaches its point)."""
    placed: list[ObjectSpec] = []
    outlines: list[np.ndarray] = []
    for group in groups:
        yaw = float(rng.uniform(-math.pi, math.pi))
        gap = float(rng.uniform(*gap_m))
        target = np.asarray(centre, float) + rng.uniform(-spread_m / 2, spread_m / 2, size=2)
        first = float(rng.uniform(-math.pi, math.pi))
        best: tuple[float, list[ObjectSpec], list[np.ndarray]] | None = None
        for k in range(headings):
            heading = first + 2 * math.pi * k / headings
            start = target + 0.8 * np.array([math.cos(heading), math.sin(heading)])
            moved = _slide(group, yaw, start, target, outlines, gap)
            moved_outlines = [footprint(o) for o in moved]
            reach = max(float(np.max(np.linalg.norm(o - np.asarray(centre), axis=1))) for o in moved_outlines)
            if best is None or reach < best[0]:
                best = (reach, moved, moved_outlines)
        placed += best[1]
        outlines += best[2]
    return placed


@dataclass(frozen=True)
class ProductClutter:
    """Cluttered scenes of everyday products of one split (see the module's docstring).

    Attributes:
        split: the identities drawn from, a split name (``everyday:train``, ``random_urdfs:validation``).
        count: (least, most) products per scene.
        group_size: (least, most) products per touching group.
        stacked: the share of the products dropped onto another product (stacked or leaning).
        spread_m: side of the square, centred on the workspace, where each group heads for, m
            (:func:`gather`).
        gap_m: (least, most) clearance between a group and those it comes up against, m.
        classes: the sort classes drawn from.
    """

    split: str = "everyday:train"
    count: tuple[int, int] = (6, 9)
    group_size: tuple[int, int] = (2, 4)
    stacked: float = 0.25
    spread_m: float = 0.10
    gap_m: tuple[float, float] = (0.0, 0.005)
    classes: tuple[str, ...] = tuple(CLASS_COLOURS)

    def sample(self, rng: np.random.Generator, validation: bool = False) -> Scenario:
        """A scene of this source's split, or (``validation``) of the validation split beside it."""
        split = validation_split(self.split) if validation else self.split
        return draws("product clutter", lambda: self.scenario(self.objects(rng, split), split))

    def objects(self, rng: np.random.Generator, split: str | None = None) -> list[ObjectSpec]:
        """The products of one scene drawn from ``rng`` (``split``: this source's), placed (a drop that
        finds no base clear of the earlier drops in 10 draws is left out)."""
        members = _members(split or self.split)
        count = int(rng.integers(self.count[0], self.count[1] + 1))
        chosen = rng.choice(len(members), size=count, replace=False)
        products = [model_object(f"p{k}", members[int(i)], str(rng.choice(self.classes)), (0.0, 0.0, None),
                                 rpy=(0.0, 0.0, float(rng.uniform(-math.pi, math.pi))))
                    for k, i in enumerate(chosen)]
        flat = [p for p in products if p.size[2] <= FLAT_RATIO * min(p.size[:2])]  # what stays on top of another
        stacked = min(int(rng.binomial(count, self.stacked)), count // 3, len(flat))
        dropped = flat[len(flat) - stacked:]
        resting = [p for p in products if p not in dropped]
        groups, left = [], list(resting)
        while left:
            size = min(len(left), int(rng.integers(self.group_size[0], self.group_size[1] + 1)))
            groups.append(touching_group(left[:size], rng))
            left = left[size:]
        placed = gather(groups, rng, WORKSPACE_CENTRE, self.spread_m, self.gap_m)
        drops: list[ObjectSpec] = []
        for product in dropped:  # each onto a product of its own, clear of the drops before it (no towers)
            for _ in range(10):
                drop = self._onto(product, placed, rng)
                if _apart([footprint(drop)], [footprint(d) for d in drops], 0.0):
                    drops.append(drop)
                    break
        return raise_clear(placed, drops)

    @staticmethod
    def _onto(product: ObjectSpec, placed: Sequence[ObjectSpec], rng: np.random.Generator) -> ObjectSpec:
        """``product`` over one of ``placed`` within :data:`BASE_REACH_M` of the workspace centre (what
        slides off it stays in the workspace), drawn in proportion to the area of its outline (a wide
        carton or tray holds what lands on it), off its centre by up to 0.35 of its sides (on it, or
        leaning against it once it falls), its lowest point 5 mm above the table (raised clear)."""
        near = [p for p in placed if math.dist(p.position[:2], WORKSPACE_CENTRE) <= BASE_REACH_M] or list(placed)
        areas = np.array([outline_area(footprint(p)) for p in near])
        base = near[int(rng.choice(len(near), p=areas / areas.sum()))]
        offset = rng.uniform(-0.35, 0.35, size=2) * np.asarray(base.size[:2])
        x, y = (np.asarray(base.position[:2]) + offset).tolist()
        return replace(product, position=(x, y, product.rest_height + 0.005))

    def scenario(self, objects: list[ObjectSpec] | None, split: str) -> Scenario | None:
        """The paper-sim scene of ``objects`` (None: None), validated as a scenario file would be."""
        if objects is None:
            return None
        return procedural_scenario("product_clutter", f"{len(objects)} everyday products of {split} in a "
                                   "clutter", objects)
