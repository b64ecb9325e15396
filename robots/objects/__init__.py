"""Objects of a cell: what they are (primitives and models), the object library, where they start.

- :mod:`robots.objects.spec`: :class:`ObjectSpec`, the sort classes and their colours, random drops;
- :mod:`robots.objects.placement`: outlines on the table and the start checks (nothing inside another);
- :mod:`robots.objects.models`: model references and their geometry and mass;
- :mod:`robots.objects.library`: the identities of the object library and their train / validation /
  test split; :mod:`robots.objects.everyday`: its procedural products;
- :mod:`robots.objects.meshes`: reading mesh files, mass properties; :mod:`robots.objects.cache`: the
  on-disk cache of what is computed once.

Plain descriptions (no simulator): the simulated backend spawns them (``robots.pybullet.objects``),
scenario files describe them, evaluation code compares them with where they ended.
"""

from robots.objects.placement import (
    footprint,
    overlap_depth,
    raise_clear,
    rectangles_overlap,
    resting_flat,
    starts_inside,
)
from robots.objects.spec import (
    CLASS_COLOURS,
    MAX_SIZE,
    MIN_SIZE,
    MODEL,
    MODEL_MAX_SIDE,
    MODEL_MIN_SIDE,
    OVERLAP_TOLERANCE,
    SHAPES,
    SPAWN_GAP,
    ObjectSpec,
    model_object,
    random_models,
    random_objects,
)

__all__ = [
    "CLASS_COLOURS", "MAX_SIZE", "MIN_SIZE", "MODEL", "MODEL_MAX_SIDE", "MODEL_MIN_SIDE", "OVERLAP_TOLERANCE",
    "SHAPES", "SPAWN_GAP", "ObjectSpec", "footprint", "model_object", "overlap_depth", "raise_clear",
    "random_models", "random_objects", "rectangles_overlap", "resting_flat", "starts_inside",
]
