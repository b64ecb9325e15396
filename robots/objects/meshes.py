"""Triangle meshes: reading model files, and what a solid of triangles weighs.

Read here (numpy and the standard library only, so that ``pickcell check`` of a scenario naming a
model stays fast): Wavefront OBJ (``v`` and ``f`` lines; polygons are fanned into triangles, texture
and normal indices ignored), STL (binary or ASCII) and URDF of one link whose geometry is meshes
(OBJ or STL, with their ``scale``) or ``box`` / ``cylinder`` / ``sphere`` primitives, each at its
``origin``.  Lengths are in the file's units times its scale (URDF: metres).

:meth:`Triangles.mass_properties` integrates a closed, outward-facing surface (the divergence
theorem over signed tetrahedra): volume (m^3), centre of mass and the inertia tensor per unit
density.  :func:`solid_of` turns what a file holds into such a surface: the union of its connected
parts, a part that is not closed replaced by its convex hull (the file does not say what is inside
an open surface).  The hulls and unions are computed with manifold3d.
"""

from __future__ import annotations

import math
import struct
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: File types a model may be, by suffix (lower case).
MESH_SUFFIXES = (".obj", ".stl")
MODEL_SUFFIXES = (".urdf", *MESH_SUFFIXES)
#: Largest model file read, bytes (a scenario names it; a bigger file is refused, not parsed).
MAX_FILE_BYTES = 200 * 2**20
#: Segments of the circles of URDF cylinders and spheres.
PRIMITIVE_SEGMENTS = 32


class MeshError(ValueError):
    """A model file that cannot be used: the message names the file and the reason."""


@dataclass(frozen=True)
class Triangles:
    """A triangle mesh: ``vertices`` (n, 3) float64 and ``faces`` (k, 3) int64 vertex indices,
    counter-clockwise seen from outside where the mesh is a closed surface."""

    vertices: np.ndarray
    faces: np.ndarray

    @staticmethod
    def join(meshes: list[Triangles]) -> Triangles:
        """All of ``meshes`` as one mesh (their vertices kept apart)."""
        if not meshes:
            return Triangles(np.zeros((0, 3)), np.zeros((0, 3), np.int64))
        offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
        return Triangles(np.concatenate([m.vertices for m in meshes]),
                         np.concatenate([m.faces + o for m, o in zip(meshes, offsets, strict=True)]))

    def transformed(self, transform: np.ndarray) -> Triangles:
        """The mesh moved by a 4x4 transform (its faces flipped if the transform mirrors)."""
        vertices = self.vertices @ transform[:3, :3].T + transform[:3, 3]
        faces = self.faces[:, ::-1] if np.linalg.det(transform[:3, :3]) < 0 else self.faces
        return Triangles(vertices, faces)

    def scaled(self, scale: np.ndarray | float) -> Triangles:
        """The mesh scaled about the origin (per axis, or by one factor)."""
        transform = np.eye(4)
        transform[:3, :3] = np.diag(np.broadcast_to(np.asarray(scale, float), (3,)))
        return self.transformed(transform)

    def extents(self) -> np.ndarray:
        """(x, y, z) sides of the axis-aligned box around the vertices the faces use."""
        used = self.vertices[np.unique(self.faces)] if len(self.faces) else self.vertices[:0]
        return used.max(axis=0) - used.min(axis=0) if len(used) else np.zeros(3)

    def welded(self) -> Triangles:
        """The same surface with coincident vertices merged (within 1e-9 of the mesh's size) and
        faces that lost a corner dropped: what connectivity and closedness are judged on."""
        size = float(np.max(np.abs(self.vertices))) if len(self.vertices) else 1.0
        keys = np.round(self.vertices / (max(size, 1e-12) * 1e-9)).astype(np.int64)
        _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        faces = inverse.reshape(-1)[self.faces]
        keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 2] != faces[:, 0])
        return Triangles(self.vertices[first], faces[keep])

    def parts(self) -> list[Triangles]:
        """The connected parts of the mesh, faces joined by the vertex indices they share (weld first
        to join faces by coincident vertices), each part with its own vertices."""
        if not len(self.faces):
            return []
        labels = np.arange(len(self.vertices))
        while True:  # label propagation with pointer jumping: every vertex ends at its part's smallest index
            lowest = labels[self.faces].min(axis=1)
            merged = labels.copy()
            np.minimum.at(merged, self.faces.reshape(-1), np.repeat(lowest, 3))
            merged = merged[merged]
            if np.array_equal(merged, labels):
                break
            labels = merged
        face_label = labels[self.faces[:, 0]]
        out = []
        for label in np.unique(face_label):
            faces = self.faces[face_label == label]
            used, local = np.unique(faces, return_inverse=True)
            out.append(Triangles(self.vertices[used], local.reshape(-1, 3)))
        return out

    def is_closed(self) -> bool:
        """True if every edge of the (welded) mesh is used once in each direction: a closed surface,
        consistently oriented."""
        if len(self.faces) < 4:
            return False
        n = np.int64(len(self.vertices))
        edges = self.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2).astype(np.int64)
        codes = edges[:, 0] * n + edges[:, 1]
        unique, counts = np.unique(codes, return_counts=True)
        if np.any(counts != 1):
            return False
        return bool(np.all(np.isin(edges[:, 1] * n + edges[:, 0], unique)))

    def mass_properties(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(volume, centre of mass (3,), inertia tensor (3, 3) about it per unit density) of the solid
        this closed surface bounds; a surface facing inward gives a negative volume."""
        a, b, c = (self.vertices[self.faces[:, k]] for k in range(3))
        det = np.einsum("ij,ij->i", a, np.cross(b, c))  # 6 x the signed volume of (origin, a, b, c)
        volume = float(det.sum() / 6.0)
        if abs(volume) < 1e-30:
            return volume, np.zeros(3), np.zeros((3, 3))
        centre = (det[:, None] * (a + b + c)).sum(axis=0) / (24.0 * volume)
        s = a + b + c
        second = (np.einsum("t,ti,tj->ij", det, a, a) + np.einsum("t,ti,tj->ij", det, b, b)
                  + np.einsum("t,ti,tj->ij", det, c, c) + np.einsum("t,ti,tj->ij", det, s, s)) / 120.0
        second -= volume * np.outer(centre, centre)  # the second moment about the centre
        inertia = np.trace(second) * np.eye(3) - second
        return volume, centre, inertia


def obj_text(parts: Triangles | list[Triangles], comment: str = "") -> str:
    """Wavefront OBJ text of a mesh, or of a list of meshes as one ``o`` object each (how a convex
    decomposition is stored: PyBullet makes a convex hull of each object); 9 significant digits."""
    lines = [f"# {comment}"] if comment else []
    offset = 1
    for number, part in enumerate(parts if isinstance(parts, list) else [parts]):
        if isinstance(parts, list):
            lines.append(f"o part_{number}")
        lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in part.vertices]
        lines += [f"f {a + offset} {b + offset} {c + offset}" for a, b, c in part.faces]
        offset += len(part.vertices)
    return "\n".join(lines) + "\n"


# -- the solid a mesh bounds ---------------------------------------------------------------------------------------


def convex_hull(points: np.ndarray) -> Triangles:
    """The convex hull of ``points`` (n, 3); empty when they are fewer than 4 or all in one plane."""
    import manifold3d

    return _triangles(manifold3d.Manifold.hull_points(np.ascontiguousarray(points, np.float64)))


def solid_of(mesh: Triangles) -> Triangles:
    """The closed surface of the solid ``mesh`` describes: the union of its parts (those its vertex
    indices join, e.g. the objects of an OBJ file; the rest joined by coincident vertices, e.g. an
    STL's triangles), a part that is not a closed surface (or that manifold3d cannot read as one)
    replaced by its convex hull."""
    import manifold3d

    solids, loose = [], []
    for part in mesh.parts():
        solid = _closed_solid(part.welded())
        if solid is not None:
            solids.append(solid)
        else:
            loose.append(part)
    for part in Triangles.join(loose).welded().parts():
        solid = _closed_solid(part)
        if solid is None:
            solid = manifold3d.Manifold.hull_points(np.ascontiguousarray(part.vertices, np.float64))
        if not solid.is_empty():
            solids.append(solid)
    if not solids:
        return Triangles(np.zeros((0, 3)), np.zeros((0, 3), np.int64))
    union = solids[0] if len(solids) == 1 else manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add)
    return _triangles(union)


def _closed_solid(part: Triangles):
    """``part`` as a manifold3d solid if it is a closed surface bounding a positive volume, else None."""
    import manifold3d

    if not part.is_closed():
        return None
    solid = manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.ascontiguousarray(part.vertices, np.float32),
                                                tri_verts=np.ascontiguousarray(part.faces, np.uint32)))
    return solid if solid.status() == manifold3d.Error.NoError and solid.volume() > 0 else None


def _triangles(manifold) -> Triangles:
    mesh = manifold.to_mesh64()
    return Triangles(np.asarray(mesh.vert_properties, np.float64)[:, :3].copy(),
                     np.asarray(mesh.tri_verts, np.int64).copy())


# -- files ---------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ModelFile:
    """What a model file holds, in its link frame (URDF: metres; OBJ, STL: the file's units).

    Attributes:
        visual: what is drawn.
        collision: what collides (the visual mesh where the file gives no collision geometry).
        mass: the mass the file states (URDF ``inertial``), kg, or None.
        inertia: the inertia tensor (3, 3) the file states about its ``inertial`` origin, kg m^2, or None.
    """

    visual: Triangles
    collision: Triangles
    mass: float | None = None
    inertia: np.ndarray | None = None


def read_model_file(path: Path) -> ModelFile:
    """Read a URDF, OBJ or STL file; :class:`MeshError` naming the file and the reason if it is not
    one, has no triangles, or is too large to read."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MODEL_SUFFIXES:
        raise MeshError(f"{path.name}: not a model file (expected {', '.join(MODEL_SUFFIXES)})")
    if not path.is_file():
        raise MeshError(f"{path}: no such file")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise MeshError(f"{path.name}: {path.stat().st_size / 2**20:.0f} MiB, larger than the "
                        f"{MAX_FILE_BYTES // 2**20} MiB a model file may be")
    if suffix == ".urdf":
        return _read_urdf(path)
    mesh = read_mesh(path)
    return ModelFile(visual=mesh, collision=mesh)


def read_mesh(path: Path) -> Triangles:
    """The triangles of an OBJ or STL file; :class:`MeshError` if it holds none."""
    data = Path(path).read_bytes()
    mesh = _read_stl(path, data) if Path(path).suffix.lower() == ".stl" else _read_obj(path, data)
    if not len(mesh.faces):
        raise MeshError(f"{Path(path).name}: not a mesh (no triangles in it)")
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshError(f"{Path(path).name}: not a mesh (a vertex is not a finite number)")
    return mesh


def _read_obj(path: Path, data: bytes) -> Triangles:
    if b"\0" in data[:4096]:
        raise MeshError(f"{path.name}: not a mesh (a binary file, not Wavefront OBJ text)")
    vertices: list[list[float]] = []
    faces: list[tuple[int, int, int]] = []
    for number, line in enumerate(data.decode("utf-8", errors="replace").splitlines(), start=1):
        if line.startswith("v "):
            try:
                vertices.append([float(v) for v in line.split()[1:4]])
            except ValueError:
                raise MeshError(f"{path.name}: line {number}: not a vertex ({line[:40]!r})") from None
            if len(vertices[-1]) != 3:
                raise MeshError(f"{path.name}: line {number}: a vertex needs 3 coordinates")
        elif line.startswith("f "):
            try:
                corners = [int(token.split("/")[0]) for token in line.split()[1:]]
            except ValueError:
                raise MeshError(f"{path.name}: line {number}: not a face ({line[:40]!r})") from None
            count = len(vertices)
            corners = [c - 1 if c > 0 else count + c for c in corners]
            if len(corners) < 3 or not all(0 <= c < count for c in corners):
                raise MeshError(f"{path.name}: line {number}: a face names a vertex that is not defined before it")
            faces.extend((corners[0], corners[k], corners[k + 1]) for k in range(1, len(corners) - 1))
    return Triangles(np.asarray(vertices, float).reshape(-1, 3), np.asarray(faces, np.int64).reshape(-1, 3))


def _read_stl(path: Path, data: bytes) -> Triangles:
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if len(data) == 84 + 50 * count:
            records = np.frombuffer(data, dtype=np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)),
                                                          ("attribute", "<u2")]), count=count, offset=84)
            vertices = records["corners"].reshape(-1, 3).astype(float)
            return Triangles(vertices, np.arange(len(vertices), dtype=np.int64).reshape(-1, 3))
    text = data.decode("ascii", errors="replace")
    if not text.lstrip().startswith("solid"):
        raise MeshError(f"{path.name}: not a mesh (neither binary nor ASCII STL)")
    try:
        vertices = [[float(v) for v in line.split()[1:4]] for line in text.splitlines()
                    if line.strip().startswith("vertex")]
    except ValueError:
        raise MeshError(f"{path.name}: not a mesh (a vertex line that is not 3 numbers)") from None
    if len(vertices) % 3 or any(len(v) != 3 for v in vertices):
        raise MeshError(f"{path.name}: not a mesh (its facets do not have 3 vertices each)")
    return Triangles(np.asarray(vertices, float).reshape(-1, 3),
                     np.arange(len(vertices), dtype=np.int64).reshape(-1, 3))


def _read_urdf(path: Path) -> ModelFile:
    try:
        robot = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as error:
        raise MeshError(f"{path.name}: not a URDF ({error})") from None
    links = [link for link in robot.iter("link") if link.find("visual") is not None or
             link.find("collision") is not None]
    if robot.tag != "robot" or not links:
        raise MeshError(f"{path.name}: not a URDF of an object (no link with a visual or collision geometry)")
    if len(links) > 1 or robot.find("joint") is not None:
        raise MeshError(f"{path.name}: {len(links)} links with geometry; a model is one rigid link "
                        "(articulated models are not supported)")
    link = links[0]
    visual = Triangles.join([_urdf_geometry(path, element) for element in link.findall("visual")])
    collision = Triangles.join([_urdf_geometry(path, element) for element in link.findall("collision")])
    mass = inertia = None
    inertial = link.find("inertial")
    if inertial is not None:
        if (mass_element := inertial.find("mass")) is not None:
            mass = _number(path, mass_element, "value")
        if (inertia_element := inertial.find("inertia")) is not None:
            i = {k: _number(path, inertia_element, k, 0.0) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            inertia = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]],
                                [i["ixz"], i["iyz"], i["izz"]]])
    return ModelFile(visual=visual if len(visual.faces) else collision,
                     collision=collision if len(collision.faces) else visual, mass=mass, inertia=inertia)


def _number(path: Path, element: ElementTree.Element, attribute: str, default: float | None = None) -> float:
    text = element.get(attribute)
    if text is None and default is not None:
        return default
    try:
        return float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise MeshError(f"{path.name}: <{element.tag} {attribute}={text!r}> is not a number") from None


def _numbers(path: Path, element: ElementTree.Element | None, attribute: str, default: str) -> np.ndarray:
    text = default if element is None else element.get(attribute, default)
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError:
        values = np.zeros(0)
    if len(values) == 1 and attribute == "scale":
        values = np.repeat(values, 3)
    if len(values) != 3 or not np.all(np.isfinite(values)):
        raise MeshError(f"{path.name}: {attribute}={text!r} is not 3 numbers")
    return values


def _urdf_geometry(path: Path, element: ElementTree.Element) -> Triangles:
    """The geometry of one ``visual`` or ``collision`` element, at its ``origin``, in the link frame."""
    import manifold3d

    geometry = element.find("geometry")
    shape = None if geometry is None else next(iter(geometry), None)
    if shape is None:
        raise MeshError(f"{path.name}: a <{element.tag}> without a geometry")
    if shape.tag == "mesh":
        filename = shape.get("filename", "")
        if "://" in filename:
            raise MeshError(f"{path.name}: mesh {filename!r}: only paths relative to the URDF are supported")
        mesh_path = path.parent / filename
        if mesh_path.suffix.lower() not in MESH_SUFFIXES:
            raise MeshError(f"{path.name}: mesh {filename!r}: not an OBJ or STL file")
        if not mesh_path.is_file():
            raise MeshError(f"{path.name}: mesh {filename!r}: no such file beside the URDF")
        mesh = read_mesh(mesh_path).scaled(_numbers(path, shape, "scale", "1 1 1"))
    elif shape.tag == "box":
        mesh = _triangles(manifold3d.Manifold.cube(tuple(_numbers(path, shape, "size", "")), center=True))
    elif shape.tag == "cylinder":
        radius, length = _number(path, shape, "radius"), _number(path, shape, "length")
        mesh = _triangles(manifold3d.Manifold.cylinder(length, radius, radius, PRIMITIVE_SEGMENTS, center=True))
    elif shape.tag == "sphere":
        mesh = _triangles(manifold3d.Manifold.sphere(_number(path, shape, "radius"), PRIMITIVE_SEGMENTS))
    else:
        raise MeshError(f"{path.name}: geometry <{shape.tag}> is not supported (mesh, box, cylinder, sphere)")
    origin = element.find("origin")
    transform = np.eye(4)
    transform[:3, :3] = _rotation(_numbers(path, origin, "rpy", "0 0 0"))
    transform[:3, 3] = _numbers(path, origin, "xyz", "0 0 0")
    return mesh.transformed(transform)


def _rotation(rpy: np.ndarray) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw (rad) as a rotation matrix: Rz(yaw) Ry(pitch) Rx(roll)."""
    return rotation_matrix(*rpy)


def rotation_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) @ Ry(pitch) @ Rx(roll) (rad): URDF's and PyBullet's ``getQuaternionFromEuler`` order."""
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rpy_of(rotation: np.ndarray) -> tuple[float, float, float]:
    """The roll, pitch, yaw (rad) of a rotation matrix, the inverse of :func:`rotation_matrix`
    (pitch in [-pi/2, pi/2]; at gimbal lock the roll is 0)."""
    r = np.asarray(rotation, float)
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    if abs(r[2, 0]) < 1.0 - 1e-9:
        return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])
    return 0.0, pitch, math.atan2(-r[0, 1], r[1, 1])
