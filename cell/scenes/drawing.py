"""Drawing procedural scenes: groups scattered over the workspace, draws retried until one is valid.

A generator builds its groups of objects around the origin (:mod:`cell.scenes.placing`), lets
:func:`scatter` place them, and :func:`procedural_scenario` turns the objects into a paper-sim
scene validated as a scenario file would be; :func:`draws` retries a draw that did not fit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from cell.scenario import Scenario, ScenarioError, parse_scenario
from cell.scenes.placing import POSITION_DECIMALS, entry, place
from robots.objects import ObjectSpec

#: The paper's simulation test: 5 removals within this many operations.
PAPER_SIM_OPERATIONS = 30
#: The sort rule of every procedural scene: four classes, two bins.
SORT = {"red": "left", "yellow": "left", "blue": "right", "green": "right"}


def procedural_scenario(name: str, description: str, objects: Sequence[ObjectSpec]) -> Scenario:
    """A paper-sim scene of ``objects``, validated as a scenario file would be (workspace, overlaps)."""
    data = {"name": name, "description": description, "tree": "active_pick_and_sort",
            "objects": [entry(obj, POSITION_DECIMALS) for obj in objects], "sort": dict(SORT),
            "protocol": "paper-sim", "limits": {"max_operations": PAPER_SIM_OPERATIONS}}
    return parse_scenario(data, f"procedural {name}")


def scatter(rng: np.random.Generator, groups: Sequence[Sequence[ObjectSpec]], area_m: float,
            gap_m: tuple[float, float]) -> list[ObjectSpec] | None:
    """The ``groups`` (each built around the origin) at random centres in the square of side
    ``area_m``, m, around the workspace centre, each turned by a random yaw, their circumscribed
    circles ``gap_m`` (least, most), m, apart; None when one did not fit in 50 draws."""
    placed: list[tuple[np.ndarray, float]] = []  # group centre, radius
    objects: list[ObjectSpec] = []
    for group in groups:
        radius = max(math.hypot(abs(o.position[0]) + o.size[0] / 2, abs(o.position[1]) + o.size[1] / 2) for o in group)
        for _ in range(50):
            centre = np.array([0.5, 0.0]) + rng.uniform(-area_m / 2, area_m / 2, size=2)
            gap = rng.uniform(*gap_m)
            if all(np.linalg.norm(centre - c) >= radius + r + gap for c, r in placed):
                break
        else:
            return None
        placed.append((centre, radius))
        objects += place(group, centre, float(rng.uniform(-math.pi, math.pi)))
    return objects


def draws(what: str, draw: Callable[[], Scenario | None]) -> Scenario:
    """The first of 100 ``draw()`` calls that gives a valid scene."""
    for _ in range(100):
        try:
            scenario = draw()
        except ScenarioError:
            continue
        if scenario is not None:
            return scenario
    raise RuntimeError(f"could not place a procedural {what} in 100 draws; widen its area")
