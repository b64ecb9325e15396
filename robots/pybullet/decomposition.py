"""Convex decompositions of model collision meshes, computed once and cached on disk.

Bullet collides convex shapes; a model's collision mesh becomes a compound of convex pieces:

- a mesh that already is a set of closed convex parts (PyBullet's random_urdfs blobs, the
  ``*_vhacd`` files, a box) is its own decomposition: each part's convex hull, exact, in milliseconds;
- any other mesh goes through V-HACD as PyBullet ships it (``pybullet.vhacd``), with the parameters
  of :data:`VHACD_PARAMETERS`: 0.2 s (a bottle) to 5 s (a tray of 20 pieces) a model on one core.

Why V-HACD rather than CoACD: it is in PyBullet already (no new dependency), deterministic (the
same mesh and parameters give the same hulls, byte for byte), and its pieces keep the cavities of
the library's mugs and trays open (the suction seal model's rays must find the bottom of an open
mug, not a lid over it).  CoACD 1.0.14 (threshold 0.05) also keeps them open but took 21 s for a
mug (23 pieces) and 38 s for a tray (25 pieces) where V-HACD took 1 - 2.5 s (10 - 20 pieces).

The result is stored in the cache folder (:mod:`robots.objects.cache`) as an OBJ of one object per
convex piece (which PyBullet loads as a compound of hulls), named by the SHA-256 of the mesh's
vertices and faces, the parameters and :data:`DECOMPOSITION_VERSION`: a changed file gets a new
entry, and no run recomputes what another run cached.  Decomposition happens when a scene is
built (``spawn``), never while a run ticks; ``python -m robots.pybullet.decomposition SPLIT...``
fills the cache beforehand (e.g. ``everyday:test random_urdfs:test`` before an evaluation).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robots.objects.cache import cache_path, content_hash, write_atomically
from robots.objects.meshes import Triangles, convex_hull, obj_text, read_mesh
from robots.objects.models import model_geometry
from robots.pybullet.bullet import pb, silenced

#: Raise when the decomposition's method changes: entries of the old one are not read again.
DECOMPOSITION_VERSION = 1
#: pybullet.vhacd's parameters: its defaults, written out because they are part of the cache key.
VHACD_PARAMETERS = {
    "resolution": 100_000, "depth": 20, "concavity": 0.0025, "planeDownsampling": 4, "convexhullDownsampling": 4,
    "alpha": 0.05, "beta": 0.05, "gamma": 0.00125, "pca": 0, "mode": 0, "maxNumVerticesPerCH": 64,
    "minVolumePerCH": 0.0001, "convexhullApproximation": 1,
}
#: A part is convex if its volume is at least this fraction of its convex hull's.
CONVEX_FRACTION = 0.99


@dataclass(frozen=True)
class Decomposition:
    """Convex pieces of a collision mesh.

    Attributes:
        path: the cached OBJ (one object per piece; the mesh's frame and units).
        pieces: how many convex pieces.
        method: "convex parts" (the mesh's own) or "v-hacd".
        seconds: how long computing it took (when it was first computed), s.
        cached: True if it was read from the cache rather than computed now.
    """

    path: Path
    pieces: int
    method: str
    seconds: float
    cached: bool


def decomposition_key(mesh: Triangles) -> str:
    """The cache key of ``mesh``'s decomposition: its content, the parameters, the version."""
    settings = json.dumps({"version": DECOMPOSITION_VERSION, "vhacd": VHACD_PARAMETERS,
                           "convex_fraction": CONVEX_FRACTION}, sort_keys=True)
    return content_hash(settings.encode(), np.ascontiguousarray(mesh.vertices, "<f8").tobytes(),
                        np.ascontiguousarray(mesh.faces, "<i8").tobytes())


def decompose(mesh: Triangles) -> Decomposition:
    """The convex decomposition of ``mesh``, from the cache or computed (and cached) now."""
    key = decomposition_key(mesh)
    path = cache_path("decompositions", f"{key[:40]}.obj")
    about = path.with_suffix(".json")
    if path.is_file() and about.is_file():
        notes = json.loads(about.read_text())
        return Decomposition(path, notes["pieces"], notes["method"], notes["seconds"], cached=True)
    start = time.perf_counter()
    pieces = _convex_parts(mesh)
    method = "convex parts"
    if pieces is None:
        pieces, method = _vhacd(mesh), "v-hacd"
    seconds = time.perf_counter() - start
    write_atomically(path, obj_text(pieces, f"convex decomposition ({method}) {key}").encode())
    notes = {"pieces": len(pieces), "method": method, "seconds": round(seconds, 4)}
    write_atomically(about, json.dumps(notes).encode())
    return Decomposition(path, len(pieces), method, seconds, cached=False)


def model_decomposition(ref: str) -> Decomposition:
    """The decomposition of a model's collision mesh (its body frame, its own scale)."""
    return decompose(model_geometry(ref).collision)


def _convex_parts(mesh: Triangles) -> list[Triangles] | None:
    """The hulls of ``mesh``'s parts (as its vertex indices join faces) if every part is a closed
    convex solid, else None."""
    hulls = []
    for part in mesh.parts():
        part = part.welded()
        if not part.is_closed():
            return None
        hull = convex_hull(part.vertices)
        volume = part.mass_properties()[0]
        if not len(hull.faces) or volume < CONVEX_FRACTION * hull.mass_properties()[0]:
            return None
        hulls.append(hull)
    return hulls or None


def _vhacd(mesh: Triangles) -> list[Triangles]:
    """V-HACD's hulls of ``mesh`` (written as a plain OBJ first: pybullet.vhacd crashes on some files'
    ``o`` and ``mtllib`` lines)."""
    with tempfile.TemporaryDirectory(prefix="pickcell-vhacd-") as folder:
        source, result, log = (str(Path(folder) / name) for name in ("in.obj", "out.obj", "log.txt"))
        Path(source).write_text(obj_text(mesh))
        with silenced():  # V-HACD prints its progress
            pb.vhacd(source, result, log, **VHACD_PARAMETERS)
        if not Path(result).is_file():
            raise RuntimeError(f"pybullet.vhacd wrote no result for a mesh of {len(mesh.faces)} faces")
        hulls = [convex_hull(part.vertices) for part in read_mesh(Path(result)).parts()]  # one per object
    hulls = [hull for hull in hulls if len(hull.faces)]
    if not hulls:
        raise RuntimeError(f"pybullet.vhacd found no convex piece in a mesh of {len(mesh.faces)} faces")
    return hulls


def prebuild(names: Sequence[str]) -> list[tuple[str, Decomposition]]:
    """Decompose (into the cache) every model of the split names, identity names or model files in
    ``names``; returns (reference, decomposition) in order."""
    from robots.objects.library import split_members
    from robots.objects.models import resolve_model

    refs: list[str] = []
    for name in names:
        try:
            refs.extend(split_members(name))
        except ValueError:
            refs.append(resolve_model(name))
    return [(ref, model_decomposition(ref)) for ref in refs]


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m robots.pybullet.decomposition SPLIT_OR_MODEL...``: fill the cache, one line a model."""
    parser = argparse.ArgumentParser(prog="python -m robots.pybullet.decomposition", description=(
        "Compute and cache the convex decompositions of models: split names (everyday:test, random_urdfs:train, "
        "everyday:mugs:validation), identities (everyday:bottles:3) or model files."))
    parser.add_argument("names", nargs="+")
    args = parser.parse_args(argv)
    try:
        results = prebuild(args.names)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    computed = [d for _, d in results if not d.cached]
    for ref, d in results:
        print(f"{ref:32s} {d.pieces:4d} pieces  {d.method:12s} {'cached' if d.cached else f'{d.seconds:.2f} s'}")
    print(f"{len(results)} models, {len(computed)} decomposed now in {sum(d.seconds for d in computed):.1f} s; "
          f"cache: {cache_path('decompositions', 'x').parent}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
