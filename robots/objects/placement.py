"""Where objects start: their outlines on the table and the checks that no two start inside each other.

An object's outline on the table (:func:`footprint`), how deep two outlines interpenetrate
(:func:`overlap_depth`), and raising random drops clear of the objects below them
(:func:`raise_clear`), so that no two bodies spawn inside each other.  A primitive's outline is its
upright one; a model's is the shadow of its convex hull turned by its ``rpy`` (exact for convex
models, a little generous for concave ones such as a mug's handle).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from robots.objects.spec import MODEL, OVERLAP_TOLERANCE, SPAWN_GAP, ObjectSpec

if TYPE_CHECKING:
    from robots.objects.models import ModelGeometry


def rectangles_overlap(center_a: Sequence[float], size_a: Sequence[float], center_b: Sequence[float],
                       size_b: Sequence[float]) -> bool:
    """True if two axis-aligned rectangles (centre, sides; m) share an area (touching edges do not count)."""
    return all(abs(center_a[k] - center_b[k]) < (size_a[k] + size_b[k]) / 2 for k in (0, 1))


def resting_flat(obj: ObjectSpec) -> bool:
    """True if the object rests on the table where it is placed: no z given, and (a primitive) no roll
    or pitch; a model rests on its lowest point however it is turned."""
    if obj.shape == MODEL:
        return obj.position[2] is None
    return obj.position[2] is None and obj.rpy[0] == 0.0 and obj.rpy[1] == 0.0


def footprint(obj: ObjectSpec) -> np.ndarray:
    """Corners (k, 2) of the object's outline on the table, m: a primitive's when upright (a cylinder
    as a 16-gon), a model's turned by its ``rpy``."""
    if obj.shape == MODEL:
        from robots.objects.models import model_geometry

        return _model_outline(model_geometry(obj.model), obj.scale, obj.rpy) + np.asarray(obj.position[:2])
    if obj.shape == "cylinder":
        angles = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
        local = obj.size[0] / 2 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    else:
        half_x, half_y = obj.size[0] / 2, obj.size[1] / 2
        local = np.array([[-half_x, -half_y], [half_x, -half_y], [half_x, half_y], [-half_x, half_y]])
    c, s = math.cos(obj.rpy[2]), math.sin(obj.rpy[2])
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(obj.position[:2])


def overlap_depth(a: np.ndarray, b: np.ndarray) -> float:
    """How deep two convex polygons (k, 2) interpenetrate (separating-axis test; <= 0 when apart), m."""
    depth = math.inf
    for polygon in (a, b):
        edges = np.roll(polygon, -1, axis=0) - polygon
        normals = np.stack([-edges[:, 1], edges[:, 0]], axis=1) / np.linalg.norm(edges, axis=1, keepdims=True)
        pa, pb = a @ normals.T, b @ normals.T
        depth = min(depth, float(np.min(np.minimum(pa.max(0), pb.max(0)) - np.maximum(pa.min(0), pb.min(0)))))
    return depth


def starts_inside(a: ObjectSpec, b: ObjectSpec, tolerance: float = OVERLAP_TOLERANCE) -> bool:
    """True if two objects resting flat on the table interpenetrate by more than ``tolerance`` (m);
    objects given a z or a tilt are not judged (they may rest on others)."""
    return resting_flat(a) and resting_flat(b) and overlap_depth(footprint(a), footprint(b)) > tolerance


def raise_clear(placed: list[ObjectSpec], dropped: list[ObjectSpec], gap: float = SPAWN_GAP) -> list[ObjectSpec]:
    """``placed`` + ``dropped``, each dropped object raised (in turn) ``gap`` (m) above every earlier one
    it would start inside, so that no two bodies spawn interpenetrating."""
    out = list(placed)
    for spec in dropped:
        x, y, z = spec.position
        outline, _, below, above = _extent(spec)
        under = [(other_z, other_below, other_above) for other_outline, other_z, other_below, other_above
                 in map(_extent, out) if overlap_depth(outline, other_outline) > 0.0]
        moved = True
        while moved:
            moved = False
            for other_z, other_below, other_above in under:
                if z - other_z < below + other_above and other_z - z < other_below + above:
                    z = other_z + other_above + below + gap
                    moved = True
        out.append(replace(spec, position=(x, y, z)))
    return out


def _extent(obj: ObjectSpec) -> tuple[np.ndarray, float, float, float]:
    """(outline (k, 2) on the table, centre height, reach below and above the centre) of what holds
    the object, m: a primitive's box (tilted: a cube around its bounding sphere), a model's hull."""
    below, above = obj.spans()
    z = obj.position[2] if obj.position[2] is not None else below
    if obj.shape == MODEL or (obj.rpy[0] == 0.0 and obj.rpy[1] == 0.0):
        return footprint(obj), z, below, above
    half = float(np.linalg.norm(obj.size)) / 2
    square = np.array([[-half, -half], [half, -half], [half, half], [-half, half]]) + np.asarray(obj.position[:2])
    return square, z, half, half


@functools.lru_cache(maxsize=4096)
def _model_outline(geometry: ModelGeometry, scale: float, rpy: tuple[float, float, float]) -> np.ndarray:
    outline = geometry.outline(rpy) * scale
    outline.flags.writeable = False
    return outline
