"""The object library: model identities, their families, and the train / validation / test split.

An identity is a family and an index, named ``<family>:<index>``: ``random_urdfs:123`` (PyBullet's
1 000 random blobs, ``pybullet_data/random_urdfs/123/123.urdf``) or ``everyday:bottles:42`` (a
procedural product of :mod:`robots.objects.everyday`, generated from a seed derived from the family
and the index, and written to the cache as OBJ when first needed).  Every identity belongs to one
split, by its index:

==================  ==========  ===========  ===========  ============
family              identities  train        validation   test
==================  ==========  ===========  ===========  ============
``random_urdfs``    1 000       0 - 699      700 - 849    850 - 999
``everyday:<f>``    200 each    0 - 139      140 - 169    170 - 199
==================  ==========  ===========  ===========  ============

Split names say which identities a scene or a training job draws from: ``random_urdfs:test``,
``everyday:train`` (every everyday family), ``everyday:bottles:validation`` (one family).  Nothing
that learns may draw from a ``test`` split.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robots.objects.cache import cache_path, write_atomically
from robots.objects.everyday import GENERATOR_VERSION, PRODUCTS, make_product
from robots.objects.meshes import Triangles, obj_text, read_mesh

SPLITS = ("train", "validation", "test")
#: Density of the random_urdfs blobs, kg/m^3 (toy-like hollow plastic); the files' 0.1 kg is a placeholder.
BLOB_DENSITY = 500.0


@dataclass(frozen=True)
class Family:
    """A family of identities ``<prefix>:<index>``, index in [0, count).

    Attributes:
        prefix: ``random_urdfs`` or ``everyday:<product family>``.
        count: how many identities it has.
        validation_start, test_start: the first index of the validation and of the test split.
        density: kg/m^3, the mass of an identity over its volume.
        what: one line for people.
    """

    prefix: str
    count: int
    validation_start: int
    test_start: int
    density: float
    what: str

    @property
    def product(self) -> str | None:
        """The product family of :mod:`robots.objects.everyday`, or None (random_urdfs)."""
        return self.prefix.split(":", 1)[1] if self.prefix.startswith("everyday:") else None

    def split_of(self, index: int) -> str:
        """The split of identity ``index``."""
        if not 0 <= index < self.count:
            raise ValueError(f"{self.prefix} has identities 0 to {self.count - 1}, not {index}")
        return "train" if index < self.validation_start else "validation" if index < self.test_start else "test"

    def indices(self, split: str) -> range:
        """The indices of ``split``."""
        bounds = {"train": (0, self.validation_start), "validation": (self.validation_start, self.test_start),
                  "test": (self.test_start, self.count)}
        return range(*bounds[split])

    def name(self, index: int) -> str:
        """The identity's name, ``<prefix>:<index>``."""
        return f"{self.prefix}:{index}"


def _everyday_families() -> list[Family]:
    return [Family(f"everyday:{p.name}", 200, 140, 170, p.density, p.what) for p in PRODUCTS.values()]


FAMILIES: dict[str, Family] = {f.prefix: f for f in (
    Family("random_urdfs", 1000, 700, 850, BLOB_DENSITY, "PyBullet's random blobs (pybullet_data/random_urdfs)"),
    *_everyday_families(),
)}
#: Libraries of several families: a split name ``<library>:<split>`` draws from all of them.
LIBRARIES = {"everyday": tuple(f for f in FAMILIES.values() if f.prefix.startswith("everyday:"))}

_IDENTITY = re.compile(r"^(?P<prefix>[a-z_]+(?::[a-z_]+)?):(?P<index>\d{1,6})$")


def split_names() -> list[str]:
    """Every split name: ``<library>:<split>`` and ``<family>:<split>``."""
    prefixes = [*LIBRARIES, *FAMILIES]
    return [f"{prefix}:{split}" for prefix in prefixes for split in SPLITS]


def is_identity_name(text: str) -> bool:
    """True if ``text`` has the form of an identity name (``<family>:<index>``), known or not."""
    return bool(_IDENTITY.match(text))


def parse_identity(text: str) -> tuple[Family, int]:
    """(family, index) of an identity name; ValueError saying what is wrong."""
    match = _IDENTITY.match(text)
    if match is None:
        raise ValueError(f"{text!r} is not an identity name (<family>:<index>, e.g. everyday:bottles:42)")
    family = FAMILIES.get(match["prefix"])
    if family is None:
        raise ValueError(f"no model family {match['prefix']!r} (families: {', '.join(FAMILIES)})")
    index = int(match["index"])
    if index >= family.count:
        raise ValueError(f"{family.prefix} has identities 0 to {family.count - 1}, not {index}")
    return family, index


def split_members(name: str) -> tuple[str, ...]:
    """The identity names of a split name (``everyday:test``, ``everyday:mugs:train``,
    ``random_urdfs:validation``); ValueError for a name that is not one."""
    prefix, _, split = name.rpartition(":")
    families = LIBRARIES.get(prefix) or ((FAMILIES[prefix],) if prefix in FAMILIES else None)
    if families is None or split not in SPLITS:
        raise ValueError(f"{name!r} is not a split name")
    return tuple(f.name(i) for f in families for i in f.indices(split))


def split_of(identity: str) -> str:
    """The split of an identity name."""
    family, index = parse_identity(identity)
    return family.split_of(index)


def identity_seed(family: Family, index: int) -> int:
    """The seed an everyday identity is generated from: derived from its family and index only."""
    digest = hashlib.sha256(f"pickcell/{family.prefix}/{index}".encode()).digest()
    return int.from_bytes(digest[:8], "little")


def generate(family: Family, index: int) -> Triangles:
    """The mesh of an everyday identity (computed, not read from the cache), metres."""
    if family.product is None:
        raise ValueError(f"{family.prefix} identities are files, not generated")
    family.split_of(index)  # in range
    return make_product(family.product, np.random.default_rng(identity_seed(family, index)))


def identity_file(identity: str) -> Path:
    """The file of an identity: the random_urdfs URDF, or the everyday product's OBJ in the cache
    (generated and written there the first time)."""
    family, index = parse_identity(identity)
    if family.product is None:
        return pybullet_data_path() / "random_urdfs" / f"{index:03d}" / f"{index:03d}.urdf"
    path = cache_path("models", "everyday", family.product, f"{index:03d}.v{GENERATOR_VERSION}.obj")
    if not path.is_file():
        write_atomically(path, obj_text(generate(family, index), f"{identity}").encode())
    return path


def read_identity(identity: str) -> Triangles:
    """The mesh of an everyday identity as its cached file holds it."""
    return read_mesh(identity_file(identity))


def pybullet_data_path() -> Path:
    """The installed ``pybullet_data`` folder (PyBullet's example models)."""
    import pybullet_data

    return Path(pybullet_data.getDataPath())
