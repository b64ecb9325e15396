"""Model objects: what a scenario's ``model:`` names, and the geometry and mass every layer reads.

A model reference (what :class:`~robots.objects.ObjectSpec` holds in ``model``) is one of

- an identity of the object library, ``everyday:bottles:42`` or ``random_urdfs:123``
  (:mod:`robots.objects.library`); a path to a random_urdfs file names its identity;
- ``pybullet_data:<path>``: a file of the installed ``pybullet_data`` (``pybullet_data:duck_vhacd.urdf``);
- an absolute path to a URDF, OBJ or STL file (OBJ and STL lengths are metres).

:func:`resolve_model` turns what a scenario file says into a reference; :func:`model_geometry`
reads it once per process into a :class:`ModelGeometry`: its meshes in the *body frame* (the file's
axes, the origin moved to the centre of mass), the convex hull, volume, mass and inertia.  The
spawned body's pose is this frame's.

Mass: the file's own where it states a plausible one (a URDF whose inertia a body of its mass and
size could have), else the volume times a density: the library family's, or :data:`DEFAULT_DENSITY`
for other files.  PyBullet's example files state placeholders (0.1 kg with a unit inertia tensor,
1 kg m^2 for a 9 cm blob), which are not used.  The inertia always comes from the mesh, uniform
density, about the centre of mass along the file's axes (its products of inertia are dropped:
Bullet takes a diagonal tensor in the body frame).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robots.objects import library
from robots.objects.meshes import (
    MODEL_SUFFIXES,
    MeshError,
    Triangles,
    convex_hull,
    read_model_file,
    rotation_matrix,
    solid_of,
)

#: kg/m^3 of a model file outside the library that states no plausible mass (a packaged product).
DEFAULT_DENSITY = 400.0
#: The prefix of a reference to a file of the installed pybullet_data.
PYBULLET_DATA = "pybullet_data:"
#: Smallest volume of a usable model, m^3 (1 mm^3), at its own scale.
MIN_VOLUME = 1e-9


@dataclass(frozen=True, eq=False)
class ModelGeometry:
    """One model at its own scale (multiply lengths by a spec's ``scale``), in its body frame (compared
    and hashed by identity: one per model file as read).

    Attributes:
        ref: the model reference.
        source: the file read.
        visual, collision: meshes, m; the collision one is what the convex decomposition splits.
        hull: (k, 3) vertices of the convex hull of the collision mesh, m.
        volume: of the solid the collision mesh bounds, m^3.
        mass: kg (see the module's docstring); ``mass_from`` says where it came from.
        inertia_per_kg: the diagonal of the inertia tensor about the centre of mass, along the body axes,
            per kg of mass, m^2.
        origin_in_file: where the body frame's origin (the centre of mass) is in the file's frame, m.
    """

    ref: str
    source: Path
    visual: Triangles
    collision: Triangles
    hull: np.ndarray
    volume: float
    mass: float
    mass_from: str
    inertia_per_kg: np.ndarray
    origin_in_file: np.ndarray

    @property
    def extents(self) -> np.ndarray:
        """(x, y, z) sides of the box around the model in its file's orientation, m."""
        return self.hull.max(axis=0) - self.hull.min(axis=0)

    def turned(self, rpy: tuple[float, float, float]) -> np.ndarray:
        """The hull's vertices (k, 3) turned by roll, pitch, yaw (rad) about the centre of mass, m."""
        return self.hull @ rotation_matrix(*rpy).T

    def spans(self, rpy: tuple[float, float, float]) -> tuple[float, float]:
        """(below, above): how far the model's lowest and highest points are from its centre of mass,
        turned by ``rpy``, m (both positive)."""
        z = self.turned(rpy)[:, 2]
        return float(-z.min()), float(z.max())

    def outline(self, rpy: tuple[float, float, float]) -> np.ndarray:
        """Corners (k, 2), counter-clockwise, of the model's outline on the table turned by ``rpy``,
        about its centre of mass, m (the convex hull of its shadow)."""
        return convex_outline(self.turned(rpy)[:, :2])


def convex_outline(points: np.ndarray) -> np.ndarray:
    """The convex hull (k, 2), counter-clockwise, of points (n, 2) (Andrew's monotone chain)."""
    unique = np.unique(np.round(points, 12), axis=0)
    if len(unique) < 3:
        return unique

    def turns_left(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]) > 0

    def half(sequence: np.ndarray) -> list[np.ndarray]:
        chain: list[np.ndarray] = []
        for p in sequence:
            while len(chain) >= 2 and not turns_left(chain[-2], chain[-1], p):
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(unique), half(unique[::-1])
    return np.array(lower[:-1] + upper[:-1])


def resolve_model(text: str, folder: Path | str = ".") -> str:
    """The model reference of what a scenario's ``model:`` says: an identity name, or a path relative
    to ``folder`` (the scenario's) or to the installed pybullet_data; ValueError saying why not."""
    text = text.strip()
    if library.is_identity_name(text):
        library.parse_identity(text)  # ValueError for an unknown family or index
        return text
    if text.startswith(PYBULLET_DATA):
        candidates = [library.pybullet_data_path() / text[len(PYBULLET_DATA):]]
    else:
        path = Path(text).expanduser()
        candidates = [path] if path.is_absolute() else [Path(folder) / path, library.pybullet_data_path() / path]
    found = next((c for c in candidates if c.exists()), None)
    if found is None:
        raise ValueError(f"no file {text!r} (looked in {' and '.join(str(c.parent) for c in candidates)})")
    if found.is_dir():
        raise ValueError(f"{text!r} is a folder, not a model file")
    if found.suffix.lower() not in MODEL_SUFFIXES:
        raise ValueError(f"{text!r} is not a model file (expected {', '.join(MODEL_SUFFIXES)})")
    return _reference_of(found.resolve())


def _reference_of(path: Path) -> str:
    data = library.pybullet_data_path().resolve()
    if not path.is_relative_to(data):
        return str(path)
    relative = path.relative_to(data)
    parts = relative.parts
    if len(parts) == 3 and parts[0] == "random_urdfs" and parts[1].isdigit() and parts[2] == f"{parts[1]}.urdf":
        return library.FAMILIES["random_urdfs"].name(int(parts[1]))
    return PYBULLET_DATA + relative.as_posix()


def model_file(ref: str) -> Path:
    """The file a model reference reads."""
    if ref.startswith(PYBULLET_DATA):
        return library.pybullet_data_path() / ref[len(PYBULLET_DATA):]
    if library.is_identity_name(ref):
        return library.identity_file(ref)
    return Path(ref)


def model_geometry(ref: str) -> ModelGeometry:
    """The geometry and mass of a model reference (read once per process, and again when its file
    changes); :class:`MeshError` naming the file and the reason if it is not a usable solid."""
    source = model_file(ref)
    try:
        stat = source.stat()
        stamp = (stat.st_mtime_ns, stat.st_size)
    except OSError:
        stamp = (0, 0)  # read_model_file says what is wrong
    return _model_geometry(ref, source, stamp)


@functools.lru_cache(maxsize=512)
def _model_geometry(ref: str, source: Path, stamp: tuple[int, int]) -> ModelGeometry:
    """:func:`model_geometry` of ``ref`` read from ``source`` as it was at ``stamp`` (mtime, size)."""
    held = read_model_file(source)
    solid = solid_of(held.collision)
    volume, centre, inertia = solid.mass_properties() if len(solid.faces) else (0.0, np.zeros(3), np.zeros((3, 3)))
    if volume < MIN_VOLUME:
        raise MeshError(f"{source.name}: a degenerate mesh (it bounds {max(volume, 0.0) * 1e9:.3g} mm^3: "
                        "flat, empty or inside out)")
    shift = np.eye(4)
    shift[:3, 3] = -centre
    collision = held.collision.transformed(shift)
    extents = collision.extents()
    if library.is_identity_name(ref):
        family = library.parse_identity(ref)[0]
        mass, mass_from = volume * family.density, f"volume x {family.density:g} kg/m^3 ({family.prefix})"
    elif held.mass is not None and held.mass > 0 and _plausible(held.inertia, held.mass, extents):
        mass, mass_from = held.mass, "the file"
    else:
        mass, mass_from = volume * DEFAULT_DENSITY, f"volume x {DEFAULT_DENSITY:g} kg/m^3"
    return ModelGeometry(
        ref=ref, source=source, visual=held.visual.transformed(shift), collision=collision,
        hull=convex_hull(collision.vertices).vertices, volume=volume, mass=float(mass), mass_from=mass_from,
        inertia_per_kg=np.diag(inertia) / volume, origin_in_file=centre,
    )


def _plausible(inertia: np.ndarray | None, mass: float, extents: np.ndarray) -> bool:
    """True if a body of ``mass`` within a box of ``extents`` could have ``inertia`` (no file
    inertia: the mass alone is taken)."""
    if inertia is None:
        return True
    moments = np.linalg.eigvalsh(inertia)
    return bool(np.all(moments > 0) and moments.max() <= mass * float(extents @ extents))
