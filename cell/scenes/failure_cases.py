"""The affordance map's failure cases (paper: gathering, covering, tilting) as groups of boxes.

Every generator takes a numpy Generator and returns :class:`~robots.objects.ObjectSpec` objects;
sizes and positions are in metres, angles in radians (``ObjectSpec.rpy``).  A position whose z is
None rests on the table; a given z is the centre's height (an object on another, or tilted).

Three families, one per user:

- :func:`gathering`, :func:`covering`, :func:`tilting`: one case each, placed at a given centre,
  for the Affordance ConvNet's labelled training scenes (``cell.training.affordance_scenes``);
- :func:`touching_row`, :func:`square`, :func:`bridge`, :func:`covered`: clusters of equal boxes
  4-6 cm across around the origin, for the push DQN's procedural clutter (``cell.scenes.sources``);
- :func:`isolated_boxes`, :func:`gathered_pair`, :func:`tilted_box`, :func:`covering_pair`: good and
  bad scenes of boxes 5.5-9 cm across for ray-cast frames (``benchmarks/perception.py``; the
  tilted box stands on one edge, which only a renderer without physics keeps).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cell.scenes.placing import rotated
from robots.objects import CLASS_COLOURS, ObjectSpec
from skills.perception.synthetic import box_on_table

CLASSES = tuple(CLASS_COLOURS)
#: Gap under an object resting on others at spawn, m (it settles onto them).
LIFT_M = 0.001


def colour(rng: np.random.Generator) -> str:
    """A sort class drawn uniformly."""
    return str(rng.choice(CLASSES))


def _box(rng: np.random.Generator, name: str, size: Sequence[float], position: Sequence[float],
         cls: str | None = None, yaw: float = 0.0, rpy: Sequence[float] | None = None,
         friction: float = ObjectSpec.friction, mass: float = ObjectSpec.mass) -> ObjectSpec:
    """One box: ``position`` (x, y) rests it on the table, (x, y, z) puts its centre at z, m."""
    xyz = (float(position[0]), float(position[1]), float(position[2]) if len(position) > 2 else None)
    return ObjectSpec(name, "box", tuple(float(s) for s in size), cls or colour(rng), xyz,
                      tuple(float(a) for a in rpy) if rpy is not None else (0.0, 0.0, float(yaw)),
                      mass=mass, friction=friction)


# -- the ConvNet's training cases (each at ``centre``, world frame) ---------------------------------------------------
def gathering(rng: np.random.Generator, centre: np.ndarray, tag: str) -> list[ObjectSpec]:
    """Two boxes of equal height and yaw touching face to face, usually of one colour (failure case 1):
    footprints 3.5-6 cm, height 3-6 cm."""
    yaw = rng.uniform(-np.pi, np.pi)
    first = rng.uniform(0.035, 0.06, 2)
    second = (rng.uniform(0.035, 0.06), rng.uniform(0.035, 0.06))
    height = rng.uniform(0.03, 0.06)
    cls = colour(rng)
    other_cls = cls if rng.random() < 0.7 else None
    offset = (first[0] + second[0]) / 4
    return [_box(rng, f"{tag}a", (*first, height), rotated(centre, yaw, (-offset, 0.0)), cls, yaw=yaw),
            _box(rng, f"{tag}b", (*second, height), rotated(centre, yaw, (offset, 0.0)), other_cls, yaw=yaw)]


def covering(rng: np.random.Generator, centre: np.ndarray, tag: str) -> list[ObjectSpec]:
    """A box dropped partly onto another (2 mm above its top): it rests overhanging, or tips over and
    leans (failure case 2)."""
    lower = (*rng.uniform(0.045, 0.07, 2), rng.uniform(0.025, 0.05))
    upper = (*rng.uniform(0.035, 0.06, 2), rng.uniform(0.025, 0.035))
    direction = rng.uniform(-np.pi, np.pi)
    reach = rng.uniform(0.3, 1.2) * min(lower[:2]) / 2
    top = [*rotated(centre, direction, (reach, 0.0)), lower[2] + upper[2] / 2 + 0.002]
    return [_box(rng, f"{tag}base", lower, centre, yaw=np.radians(rng.uniform(-180, 180))),
            _box(rng, f"{tag}cover", upper, top, yaw=np.radians(rng.uniform(-180, 180)))]


def tilting(rng: np.random.Generator, centre: np.ndarray, tag: str) -> list[ObjectSpec]:
    """A box lying on the slope of a wedge, its lower edge on the table (failure case 3).

    The wedge's base ``width`` and slope angle set its apex height width/2 tan(angle); the box's
    bottom face lies on the slope, so its centre is half its length up the slope from the foot and
    half its thickness out along the slope's normal (+1 mm).  Friction 1.2 on both keeps it there.
    """
    width, length = rng.uniform(0.07, 0.10), rng.uniform(0.05, 0.09)
    angle = rng.uniform(np.arctan(0.026 / (width / 2)), np.radians(45.0))
    yaw = rng.uniform(-np.pi, np.pi)
    slope = width / 2 / np.cos(angle)
    box = (np.clip(slope * rng.uniform(0.6, 0.95), 0.025, 0.10), rng.uniform(0.03, length), rng.uniform(0.025, 0.035))
    along = -width / 2 + box[0] / 2 * np.cos(angle) - box[2] / 2 * np.sin(angle)
    up = box[0] / 2 * np.sin(angle) + box[2] / 2 * np.cos(angle) + 0.001
    wedge = ObjectSpec(f"{tag}wedge", "prism", (float(width), float(length), float(width / 2 * np.tan(angle))),
                       colour(rng), (float(centre[0]), float(centre[1]), None), (0.0, 0.0, float(yaw)),
                       mass=1.0, friction=1.2)
    tilted = _box(rng, f"{tag}tilted", box, [*rotated(centre, yaw, (along, 0.0)), up],
                  rpy=(0.0, -angle, yaw), friction=1.2)
    return [wedge, tilted]


FAILURE_CASES = (gathering, covering, tilting)


# -- the DQN's clusters of equal boxes (around the origin, yaw 0) -----------------------------------------------------
#: Box footprint sides (a face of 4 cm or more is liftable alone: Φ > 0.85) and heights of the clusters, m.
CLUSTER_SIDE, CLUSTER_HEIGHT = (0.04, 0.06), (0.03, 0.06)


def touching_row(rng: np.random.Generator, count: int, tag: str = "row") -> list[ObjectSpec]:
    """``count`` equal boxes side by side along x, touching (the map sees one long object)."""
    sx, sy, sz = rng.uniform(*CLUSTER_SIDE), rng.uniform(*CLUSTER_SIDE), rng.uniform(*CLUSTER_HEIGHT)
    offsets = (np.arange(count) - (count - 1) / 2) * sx
    return [_box(rng, f"{tag}{i}", (sx, sy, sz), (float(x), 0.0)) for i, x in enumerate(offsets)]


def square(rng: np.random.Generator, tag: str = "square") -> list[ObjectSpec]:
    """A 2 x 2 block of touching equal boxes."""
    side, sz = rng.uniform(*CLUSTER_SIDE), rng.uniform(*CLUSTER_HEIGHT)
    h = side / 2
    return [_box(rng, f"{tag}{i}", (side, side, sz), xy)
            for i, xy in enumerate((x, y) for x in (-h, h) for y in (-h, h))]


def bridge(rng: np.random.Generator, tag: str = "bridge") -> list[ObjectSpec]:
    """Two legs 1-1.5 cm apart and a flat block across them (from above, one object)."""
    leg, leg_h, gap = rng.uniform(0.04, 0.045), rng.uniform(0.03, 0.045), rng.uniform(0.01, 0.015)
    span = (gap + leg + rng.uniform(0.01, 0.02), rng.uniform(0.04, 0.045), 0.03)
    x = (gap + leg) / 2
    return [_box(rng, f"{tag}0", (leg, leg, leg_h), (-x, 0.0)), _box(rng, f"{tag}1", (leg, leg, leg_h), (x, 0.0)),
            _box(rng, f"{tag}2", span, (0.0, 0.0, leg_h + span[2] / 2 + LIFT_M))]


def covered(rng: np.random.Generator, tag: str = "covered") -> list[ObjectSpec]:
    """A flat block with a smaller one lying on it, up to 1 cm over its edge (covering)."""
    base = (rng.uniform(0.05, CLUSTER_SIDE[1]), rng.uniform(0.05, CLUSTER_SIDE[1]), rng.uniform(0.03, 0.04))
    cover = (rng.uniform(0.04, 0.05), rng.uniform(0.04, 0.05), 0.03)
    dx, dy = rng.uniform(0.0, base[0] / 2 - cover[0] / 2 + 0.01), rng.uniform(-0.01, 0.01)
    return [_box(rng, f"{tag}0", base, (0.0, 0.0)),
            _box(rng, f"{tag}1", cover, (dx, dy, base[2] + cover[2] / 2 + LIFT_M))]


# -- ray-cast scenes (world frame, around the camera's view centre (0.5, 0)) ------------------------------------------
def _random_box(rng: np.random.Generator, name: str, x: float, y: float, yaw: float | None = None,
                tilt: float = 0.0) -> ObjectSpec:
    """A box of random size (sides 55-90 mm, height 30-80 mm) and class, of random yaw unless given,
    tipped by ``tilt`` rad about its own x axis onto its lowest edge."""
    size = (rng.uniform(0.055, 0.09), rng.uniform(0.055, 0.09), rng.uniform(0.03, 0.08))
    cls = colour(rng)
    yaw = rng.uniform(0, np.pi) if yaw is None else yaw
    return _box(rng, name, size, (x, y, _resting_height(size, tilt)), cls, rpy=(tilt, 0.0, yaw))


def _resting_height(size: Sequence[float], tilt: float) -> float:
    """Height of a box's centre, m, when tipped by ``tilt`` rad about its own x axis onto its lowest edge."""
    return float(box_on_table(0.0, 0.0, tuple(size), tilt=tilt).center[2])


def isolated_boxes(rng: np.random.Generator) -> list[ObjectSpec]:
    """One to three upright boxes at least 3 cm apart (their circumscribed circles)."""
    boxes: list[ObjectSpec] = []
    while len(boxes) < rng.integers(1, 4):
        box = _random_box(rng, f"lone{len(boxes)}", rng.uniform(0.38, 0.62), rng.uniform(-0.15, 0.15))
        if all(_gap(box, other) > 0.03 for other in boxes):
            boxes.append(box)
    return boxes


def _gap(a: ObjectSpec, b: ObjectSpec) -> float:
    """Distance between the footprints' circumscribed circles, m (a lower bound on the gap)."""
    between = np.hypot(a.position[0] - b.position[0], a.position[1] - b.position[1])
    return float(between - np.hypot(*a.size[:2]) / 2 - np.hypot(*b.size[:2]) / 2)


def gathered_pair(rng: np.random.Generator) -> list[ObjectSpec]:
    """Two boxes of equal height and yaw touching face to face (one flat surface to the camera)."""
    first = _random_box(rng, "first", rng.uniform(0.42, 0.58), rng.uniform(-0.1, 0.1))
    second_size = (rng.uniform(0.055, 0.09), rng.uniform(0.055, 0.09), first.size[2])
    yaw = first.rpy[2]
    axis = np.array([np.cos(yaw), np.sin(yaw)])
    x, y = np.asarray(first.position[:2]) + axis * (first.size[0] + second_size[0]) / 2
    other = "blue" if first.cls != "blue" else "green"
    return [first, _box(rng, "second", second_size, (x, y, second_size[2] / 2), other, yaw=yaw)]


def tilted_box(rng: np.random.Generator) -> list[ObjectSpec]:
    """One box tipped 15-30° onto an edge (the hand seals up to 30°)."""
    return [_random_box(rng, "tilted", rng.uniform(0.42, 0.58), rng.uniform(-0.1, 0.1),
                        tilt=np.radians(rng.uniform(15, 30)))]


def covering_pair(rng: np.random.Generator) -> list[ObjectSpec]:
    """A box leaning on another: its far edge rests on the lower box's top, its near edge on the table."""
    lower = _random_box(rng, "lower", rng.uniform(0.42, 0.58), rng.uniform(-0.1, 0.1), yaw=0.0)
    size = (rng.uniform(0.06, 0.09), rng.uniform(0.08, 0.10), rng.uniform(0.025, 0.04))
    tilt = float(np.arcsin(min(0.9, lower.size[2] / size[1])))
    y = lower.position[1] + lower.size[1] / 2
    upper = _box(rng, "upper", size, (lower.position[0], y, _resting_height(size, tilt)), "yellow",
                 rpy=(tilt, 0.0, 0.0))
    return [lower, upper]
