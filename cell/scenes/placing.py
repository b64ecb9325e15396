"""Moving a group of objects as one, and writing objects as scenario-file entries.

Generators build a group in its own frame (origin at the group's centre, yaw 0) and then place it:
:func:`place` turns the whole group about the vertical axis and shifts it, so every contact inside
the group stays as built.  :func:`entry` is the inverse of the scenario reader for one object: the
``objects[i]`` mapping (metres, degrees) that ``cell.scenario.parse_scenario`` reads back into the
same :class:`~robots.objects.ObjectSpec`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from robots.objects import MODEL, ObjectSpec, model_object

#: Decimals kept when a spec is written as a scenario entry: 0.01 mm and 0.001 degree.
POSITION_DECIMALS, ANGLE_DECIMALS = 5, 3


def rotated(centre: Sequence[float], yaw: float, local: Sequence[float]) -> list[float]:
    """World (x, y), m, of the point ``local`` (x, y), m, of a frame at ``centre`` turned by ``yaw`` rad."""
    c, s = math.cos(yaw), math.sin(yaw)
    return [float(centre[0] + c * local[0] - s * local[1]), float(centre[1] + s * local[0] + c * local[1])]


def place(specs: Sequence[ObjectSpec], centre: Sequence[float], yaw: float) -> list[ObjectSpec]:
    """``specs`` (built around the origin) turned by ``yaw`` rad about the vertical axis, then moved to
    ``centre`` (x, y), m.  Heights and tilts stay: rpy = (roll, pitch, yaw) turns about the fixed world
    axes x, then y, then z, so adding ``yaw`` to each object's yaw turns it with the group."""
    return [replace(spec, position=(*rotated(centre, yaw, spec.position[:2]), spec.position[2]),
                    rpy=(spec.rpy[0], spec.rpy[1], spec.rpy[2] + yaw))
            for spec in specs]


def renamed(specs: Sequence[ObjectSpec], prefix: str) -> list[ObjectSpec]:
    """``specs`` with ``prefix`` put before each name (names stay unique when groups are combined)."""
    return [replace(spec, name=f"{prefix}{spec.name}") for spec in specs]


def entry(spec: ObjectSpec, decimals: int | None = None) -> dict:
    """The scenario-file entry of ``spec``: metres and degrees, ``yaw_deg`` when it only turns about z,
    else ``rpy_deg``; mass and friction only where they differ from the defaults.  ``decimals`` rounds
    positions to that many decimals (and angles to :data:`ANGLE_DECIMALS`); None keeps every digit.
    A model is written by its ``model`` (and ``scale``), no ``size``; a given z is its lowest point's,
    as the file has it, and its mass is written only where it differs from its model's."""
    def length(value: float) -> float:
        return float(value) if decimals is None else round(float(value), decimals)

    def angle(value: float) -> float:
        degrees = math.degrees(value)
        return degrees if decimals is None else round(degrees, ANGLE_DECIMALS)

    out: dict = {"name": spec.name, "shape": spec.shape, "class": spec.cls}
    position = list(spec.position)
    default_mass = ObjectSpec.mass
    if spec.shape == MODEL:
        out["model"] = spec.model
        if spec.scale != 1.0:
            out["scale"] = spec.scale
        if position[2] is not None:
            position[2] -= spec.rest_height
        default_mass = model_object(spec.name, spec.model, spec.cls, (0.0, 0.0, None), scale=spec.scale).mass
    else:
        out["size"] = [length(s) for s in spec.size]
    out["position"] = [length(v) for v in position if v is not None]
    if spec.rpy[0] == 0.0 and spec.rpy[1] == 0.0:
        out["yaw_deg"] = angle(_wrap(spec.rpy[2]))
    else:
        out["rpy_deg"] = [angle(spec.rpy[0]), angle(spec.rpy[1]), angle(_wrap(spec.rpy[2]))]
    if not math.isclose(spec.mass, default_mass, rel_tol=1e-9):
        out["mass"] = spec.mass
    if spec.friction != ObjectSpec.friction:
        out["friction"] = spec.friction
    return out


def _wrap(angle: float) -> float:
    """``angle`` (rad) brought into [-pi, pi] when outside it (a scenario file takes -360 ... 360 degrees)."""
    return float(angle) if -np.pi <= angle <= np.pi else float((angle + np.pi) % (2 * np.pi) - np.pi)
