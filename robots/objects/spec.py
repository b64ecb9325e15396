"""What an object of a cell is: a primitive (box, cylinder, triangular prism) or a model, and a sort class.

Plain descriptions (no simulator): the simulated backend spawns them (``robots.pybullet.objects``),
scenario files describe them, evaluation code compares them with where they ended.  A model's
geometry and mass are read by :mod:`robots.objects.models`; :func:`model_object` makes the
description of one, :func:`random_models` draws them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

#: Sort classes and the colour each stands for (RGBA in [0, 1]).
CLASS_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.15, 0.12, 1.0),
    "green": (0.15, 0.65, 0.20, 1.0),
    "blue": (0.12, 0.30, 0.85, 1.0),
    "yellow": (0.92, 0.80, 0.10, 1.0),
}
SHAPES = ("box", "cylinder", "prism")
#: The shape of an object read from a model file or the object library (``ObjectSpec.model``).
MODEL = "model"
MIN_SIZE, MAX_SIZE = 0.025, 0.10  # object dimensions, m
#: Smallest and largest side of a model, m (the workspace bounds it further; see cell.scenario).
MODEL_MIN_SIDE, MODEL_MAX_SIDE = 0.001, 10.0
SPAWN_GAP = 0.005  # m left between a dropped object and what it is raised above
OVERLAP_TOLERANCE = 5e-4  # m two objects resting on the table may interpenetrate (touching pairs)


@dataclass(frozen=True)
class ObjectSpec:
    """One object to place in the cell.

    Attributes:
        name: unique name in the scene.
        shape: "box", "cylinder" (size = (diameter, diameter, height)), "prism" (a triangular
            prism lying on a rectangular face: size = (base width, length, apex height)) or "model".
        size: (x, y, z) extents, metres, each in [0.025, 0.10]; a model's: its extents in its file's
            orientation at ``scale`` (what :func:`model_object` fills in).
        cls: the sort class, one of CLASS_COLOURS.
        position: (x, y, z) of the centre (a model's: its centre of mass) in the world, metres;
            z None = resting on the table (a model: its lowest point on the table, turned by ``rpy``).
        rpy: roll, pitch, yaw in radians.
        mass: kilograms.
        friction: lateral friction coefficient.
        model: a model reference (:mod:`robots.objects.models`) for shape "model", else "".
        scale: a model's scale (multiplies its file's own).
    """

    name: str
    shape: str
    size: tuple[float, float, float]
    cls: str
    position: tuple[float, float, float | None]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mass: float = 0.15
    friction: float = 0.6
    model: str = ""
    scale: float = 1.0

    def __post_init__(self) -> None:
        if self.shape not in (*SHAPES, MODEL):
            raise ValueError(f"object {self.name!r}: shape {self.shape!r} is not one of {(*SHAPES, MODEL)}")
        if self.cls not in CLASS_COLOURS:
            raise ValueError(f"object {self.name!r}: class {self.cls!r} is not one of {tuple(CLASS_COLOURS)}")
        if self.shape == MODEL:
            if not self.model or not self.scale > 0:
                raise ValueError(f"object {self.name!r}: a model needs a model reference and a positive scale")
            if len(self.size) != 3 or not all(MODEL_MIN_SIDE <= s <= MODEL_MAX_SIDE for s in self.size):
                raise ValueError(f"object {self.name!r}: a model's sides {self.size} must be in "
                                 f"[{MODEL_MIN_SIDE}, {MODEL_MAX_SIDE}] m")
        elif self.model or self.scale != 1.0:
            raise ValueError(f"object {self.name!r}: a {self.shape} has no model or scale")
        elif len(self.size) != 3 or not all(MIN_SIZE - 1e-9 <= s <= MAX_SIZE + 1e-9 for s in self.size):
            raise ValueError(f"object {self.name!r}: size {self.size} must be 3 values in [0.025, 0.10] m")
        if self.mass <= 0:
            raise ValueError(f"object {self.name!r}: mass must be positive (got {self.mass})")

    @property
    def rest_height(self) -> float:
        """Height of the centre above the table when resting on it (a primitive lying flat; a model
        turned by ``rpy``), m."""
        if self.shape == MODEL:
            return self.spans()[0]
        return self.size[2] / 2

    def spans(self) -> tuple[float, float]:
        """(below, above): how far the object reaches below and above its centre, m.  A primitive
        as if upright (half its height each way); a model turned by ``rpy``, exactly."""
        if self.shape == MODEL:
            from robots.objects.models import model_geometry

            below, above = model_geometry(self.model).spans(self.rpy)
            return below * self.scale, above * self.scale
        return self.size[2] / 2, self.size[2] / 2


def model_object(name: str, model: str, cls: str, position: tuple[float, float, float | None],
                 rpy: tuple[float, float, float] = (0.0, 0.0, 0.0), scale: float = 1.0, mass: float | None = None,
                 friction: float = ObjectSpec.friction) -> ObjectSpec:
    """The description of a model object: its ``size`` from the model's extents at ``scale``, its
    ``mass`` (kg) the model's (scaled by ``scale`` cubed) unless given.  ``model`` is a model
    reference (:func:`robots.objects.models.resolve_model`); ``position`` as in :class:`ObjectSpec`
    (z: of the centre of mass).  Raises :class:`robots.objects.meshes.MeshError` for an unusable model."""
    from robots.objects.models import model_geometry

    geometry = model_geometry(model)
    size = tuple(float(s) * scale for s in geometry.extents)
    return ObjectSpec(name=name, shape=MODEL, size=size, cls=cls, position=position, rpy=rpy,  # type: ignore[arg-type]
                      mass=geometry.mass * scale**3 if mass is None else mass, friction=friction, model=model,
                      scale=scale)


def random_objects(
    rng: np.random.Generator,
    count: int,
    centre: tuple[float, float],
    spread: tuple[float, float],
    shapes: tuple[str, ...] = SHAPES,
    classes: tuple[str, ...] = tuple(CLASS_COLOURS),
    size_range: tuple[float, float] = (0.03, 0.07),
    drop_height: tuple[float, float] = (0.02, 0.12),
    prefix: str = "obj",
) -> list[ObjectSpec]:
    """``count`` objects dropped at random over a rectangle (``centre`` +- ``spread``/2, m).

    Each gets a random shape, class, size, yaw and drop height; the same generator state gives the
    same objects.  They are meant to be spawned and then settled by stepping physics.
    """
    specs = []
    for i in range(count):
        shape = str(rng.choice(shapes))
        a, b = (float(v) for v in rng.uniform(*size_range, size=2))
        h = float(rng.uniform(max(MIN_SIZE, size_range[0]), size_range[1]))
        size = (a, a, h) if shape == "cylinder" else (a, b, h)
        x = centre[0] + float(rng.uniform(-spread[0] / 2, spread[0] / 2))
        y = centre[1] + float(rng.uniform(-spread[1] / 2, spread[1] / 2))
        z = size[2] / 2 + float(rng.uniform(*drop_height))
        specs.append(ObjectSpec(
            name=f"{prefix}{i}", shape=shape, size=size, cls=str(rng.choice(classes)),
            position=(x, y, z), rpy=(0.0, 0.0, float(rng.uniform(-np.pi, np.pi))),
            mass=float(rng.uniform(0.05, 0.3)),
        ))
    return specs


def random_models(
    rng: np.random.Generator,
    count: int,
    centre: tuple[float, float],
    spread: tuple[float, float],
    models: Sequence[str],
    classes: tuple[str, ...] = tuple(CLASS_COLOURS),
    drop_height: tuple[float, float] = (0.02, 0.12),
    prefix: str = "obj",
) -> list[ObjectSpec]:
    """``count`` models drawn from ``models`` (references), dropped at random over a rectangle
    (``centre`` +- ``spread``/2, m), each with a random class and yaw, its lowest point
    ``drop_height`` (m) above the table; the same generator state gives the same objects."""
    specs = []
    for i in range(count):
        model = str(models[int(rng.integers(len(models)))])
        cls = str(rng.choice(classes))
        yaw = float(rng.uniform(-np.pi, np.pi))
        x = centre[0] + float(rng.uniform(-spread[0] / 2, spread[0] / 2))
        y = centre[1] + float(rng.uniform(-spread[1] / 2, spread[1] / 2))
        drop = float(rng.uniform(*drop_height))
        spec = model_object(f"{prefix}{i}", model, cls, (x, y, None), rpy=(0.0, 0.0, yaw))
        specs.append(replace(spec, position=(x, y, spec.rest_height + drop)))
    return specs
