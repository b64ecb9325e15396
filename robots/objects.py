"""Objects of a cell: boxes, cylinders and triangular prisms whose colour is their sort class.

Plain descriptions (no simulator): the simulated backend spawns them (``robots.pybullet.objects``),
scenario files describe them, evaluation code compares them with where they ended.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Sort classes and the colour each stands for (RGBA in [0, 1]).
CLASS_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.15, 0.12, 1.0),
    "green": (0.15, 0.65, 0.20, 1.0),
    "blue": (0.12, 0.30, 0.85, 1.0),
    "yellow": (0.92, 0.80, 0.10, 1.0),
}
SHAPES = ("box", "cylinder", "prism")
MIN_SIZE, MAX_SIZE = 0.025, 0.10  # object dimensions, m


@dataclass(frozen=True)
class ObjectSpec:
    """One object to place in the cell.

    Attributes:
        name: unique name in the scene.
        shape: "box", "cylinder" (size = (diameter, diameter, height)) or "prism" (a triangular
            prism lying on a rectangular face: size = (base width, length, apex height)).
        size: (x, y, z) extents, metres, each in [0.025, 0.10].
        cls: the sort class, one of CLASS_COLOURS.
        position: (x, y, z) of the centre in the world, metres; z None = resting on the table.
        rpy: roll, pitch, yaw in radians.
        mass: kilograms.
        friction: lateral friction coefficient.
    """

    name: str
    shape: str
    size: tuple[float, float, float]
    cls: str
    position: tuple[float, float, float | None]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mass: float = 0.15
    friction: float = 0.6

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"object {self.name!r}: shape {self.shape!r} is not one of {SHAPES}")
        if self.cls not in CLASS_COLOURS:
            raise ValueError(f"object {self.name!r}: class {self.cls!r} is not one of {tuple(CLASS_COLOURS)}")
        if len(self.size) != 3 or not all(MIN_SIZE - 1e-9 <= s <= MAX_SIZE + 1e-9 for s in self.size):
            raise ValueError(f"object {self.name!r}: size {self.size} must be 3 values in [0.025, 0.10] m")
        if self.mass <= 0:
            raise ValueError(f"object {self.name!r}: mass must be positive (got {self.mass})")

    @property
    def rest_height(self) -> float:
        """Height of the centre above the table when lying flat, m."""
        return self.size[2] / 2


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
