"""Model files and references: OBJ / STL / URDF reading, mass properties, model geometry, outlines."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from robots.objects import ObjectSpec, footprint, model_object, overlap_depth, raise_clear, random_models, starts_inside
from robots.objects.meshes import MeshError, Triangles, read_mesh, read_model_file, solid_of
from robots.objects.models import model_geometry, resolve_model

CUBE_VERTICES = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
#: The 12 outward triangles of the unit cube of CUBE_VERTICES (1-based, as OBJ writes them).
CUBE_FACES = [(1, 2, 4), (1, 4, 3), (5, 7, 8), (5, 8, 6), (1, 5, 6), (1, 6, 2), (3, 4, 8), (3, 8, 7), (1, 3, 7),
              (1, 7, 5), (2, 6, 8), (2, 8, 4)]


def cube_obj(size: float = 1.0, offset=(0.0, 0.0, 0.0), first: int = 1) -> str:
    lines = [f"v {x * size + offset[0]} {y * size + offset[1]} {z * size + offset[2]}" for x, y, z in CUBE_VERTICES]
    return "\n".join(lines + [f"f {a + first - 1} {b + first - 1} {c + first - 1}" for a, b, c in CUBE_FACES]) + "\n"


def test_an_obj_cube_has_the_volume_centre_and_inertia_of_a_cube(tmp_path):
    (tmp_path / "cube.obj").write_text("# a cube\nmtllib none.mtl\no cube\n" + cube_obj(0.1))
    mesh = read_mesh(tmp_path / "cube.obj")
    volume, centre, inertia = mesh.welded().mass_properties()
    assert volume == pytest.approx(1e-3) and centre == pytest.approx([0.05] * 3)
    assert np.diag(inertia) == pytest.approx([1e-3 * (0.01 + 0.01) / 12] * 3)  # m (a^2 + b^2) / 12, density 1
    assert mesh.welded().is_closed() and len(mesh.welded().parts()) == 1


def test_polygon_faces_negative_indices_and_texture_indices_are_read(tmp_path):
    (tmp_path / "quad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf -4/1 -3/1 -2/1 -1/1\n")
    assert read_mesh(tmp_path / "quad.obj").faces.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_binary_and_ascii_stl_give_the_same_solid(tmp_path):
    triangles = [[CUBE_VERTICES[i - 1] for i in face] for face in CUBE_FACES]
    binary = b"\0" * 80 + struct.pack("<I", len(triangles)) + b"".join(
        struct.pack("<12fH", 0, 0, 0, *[c * 0.05 for corner in t for c in corner], 0) for t in triangles)
    (tmp_path / "cube_b.stl").write_bytes(binary)
    ascii_text = "solid cube\n" + "".join(
        "facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {x * 0.05} {y * 0.05} {z * 0.05}\n" for x, y, z in t)
        + "endloop\nendfacet\n" for t in triangles) + "endsolid cube\n"
    (tmp_path / "cube_a.stl").write_text(ascii_text)
    for name in ("cube_b.stl", "cube_a.stl"):
        solid = solid_of(read_mesh(tmp_path / name))
        assert solid.mass_properties()[0] == pytest.approx(0.05**3, rel=1e-5)


def test_a_urdf_link_of_meshes_and_primitives_at_their_origins(tmp_path):
    (tmp_path / "part.obj").write_text(cube_obj())
    (tmp_path / "thing.urdf").write_text("""<robot name="thing"><link name="base">
      <inertial><mass value="0.3"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
      <visual><origin xyz="0 0 0.01"/><geometry><mesh filename="part.obj" scale="0.02 0.02 0.02"/></geometry></visual>
      <collision><origin xyz="0 0 0.01"/><geometry><mesh filename="part.obj" scale="0.02 0.02 0.02"/></geometry>
      </collision>
      <collision><origin xyz="0.05 0 0" rpy="0 0 0.5"/><geometry><box size="0.04 0.02 0.02"/></geometry></collision>
    </link></robot>""")
    held = read_model_file(tmp_path / "thing.urdf")
    assert held.mass == 0.3 and held.inertia[0, 0] == 1e-4
    assert held.visual.vertices[:, 2].min() == pytest.approx(0.01)
    assert solid_of(held.collision).mass_properties()[0] == pytest.approx(0.02**3 + 0.04 * 0.02 * 0.02)
    geometry = model_geometry(resolve_model("thing.urdf", tmp_path))
    assert geometry.mass == 0.3 and geometry.mass_from == "the file"  # a plausible inertia: the file's mass


def test_a_placeholder_inertia_gives_the_mass_of_the_volume():
    geometry = model_geometry(resolve_model("duck_vhacd.urdf"))  # the file: 0.1 kg, unit inertia
    assert geometry.mass == pytest.approx(geometry.volume * 400.0) and geometry.mass_from.startswith("volume")
    assert 0.02 < geometry.mass < 0.2


@pytest.mark.parametrize(("text", "reason"), [
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles"),
    ("v 0 0 0\nf 1 2 3\n", "a face names a vertex that is not defined"),
    ("v zero 0 0\n", "not a vertex"),
])
def test_a_file_that_is_not_a_mesh_is_refused(tmp_path, text, reason):
    (tmp_path / "bad.obj").write_text(text)
    with pytest.raises(MeshError, match=reason):
        read_mesh(tmp_path / "bad.obj")


def test_a_flat_mesh_is_degenerate(tmp_path):
    (tmp_path / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    with pytest.raises(MeshError, match="degenerate"):
        model_geometry(resolve_model("flat.obj", tmp_path))


def test_overlapping_parts_count_once_and_open_parts_by_their_hull(tmp_path):
    two = Triangles.join([read_cube(tmp_path, 0.1), read_cube(tmp_path, 0.1, (0.05, 0.0, 0.0))])
    assert solid_of(two).mass_properties()[0] == pytest.approx(0.15 * 0.1 * 0.1)
    open_box = Triangles(two.vertices[:8], two.faces[:10])  # a cube missing its last two triangles
    assert solid_of(open_box).mass_properties()[0] == pytest.approx(1e-3)


def read_cube(tmp_path, size, offset=(0.0, 0.0, 0.0)) -> Triangles:
    path = tmp_path / f"cube_{size}_{offset[0]}.obj"
    path.write_text(cube_obj(size, offset))
    return read_mesh(path)


def test_references_name_identities_pybullet_data_and_files(tmp_path):
    assert resolve_model("random_urdfs/123/123.urdf") == "random_urdfs:123"
    assert resolve_model("everyday:mugs:3") == "everyday:mugs:3"
    assert resolve_model("objects/mug.urdf") == "pybullet_data:objects/mug.urdf"
    (tmp_path / "mine.obj").write_text(cube_obj(0.05))
    assert resolve_model("mine.obj", tmp_path) == str((tmp_path / "mine.obj").resolve())
    for text, reason in [("nothing.obj", "no file"), ("everyday:mugs:999", "0 to 199"), (".", "folder")]:
        with pytest.raises(ValueError, match=reason):
            resolve_model(text, tmp_path)
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(ValueError, match="not a model file"):
        resolve_model("notes.txt", tmp_path)


def test_a_model_rests_on_its_lowest_point_and_its_outline_turns_with_it():
    mug = model_object("mug", "everyday:mugs:3", "red", (0.5, 0.0, None))
    geometry = model_geometry("everyday:mugs:3")
    assert mug.size == pytest.approx(tuple(geometry.extents)) and mug.mass == pytest.approx(geometry.mass)
    assert mug.rest_height == pytest.approx(-geometry.hull[:, 2].min())
    lying = model_object("mug", "everyday:mugs:3", "red", (0.5, 0.0, None), rpy=(math.pi / 2, 0.0, 0.0))
    assert lying.rest_height == pytest.approx(-geometry.hull[:, 1].min())  # turned about x: the file's y is up
    half = model_object("mug", "everyday:mugs:3", "red", (0.5, 0.0, None), scale=0.5)
    assert half.rest_height == pytest.approx(mug.rest_height / 2) and half.mass == pytest.approx(mug.mass / 8)
    outline = footprint(mug) - (0.5, 0.0)
    assert outline.max(axis=0) - outline.min(axis=0) == pytest.approx(geometry.extents[:2])
    turned = footprint(model_object("mug", "everyday:mugs:3", "red", (0.5, 0.0, None), rpy=(0, 0, math.pi / 2)))
    assert turned.max(axis=0) - turned.min(axis=0) == pytest.approx(geometry.extents[1::-1])


def test_models_start_inside_each_other_by_their_outlines_and_drops_are_raised_clear():
    a = model_object("a", "everyday:cans:3", "red", (0.5, 0.0, None))
    width = a.size[0]
    near = model_object("b", "everyday:cans:3", "red", (0.5 + 0.9 * width, 0.0, None))
    apart = model_object("b", "everyday:cans:3", "red", (0.5 + 1.1 * width, 0.0, None))
    assert starts_inside(a, near) and not starts_inside(a, apart)
    assert overlap_depth(footprint(a), footprint(apart)) < 0
    box = ObjectSpec("box", "box", (0.1, 0.1, 0.05), "blue", (0.5, 0.0, None))
    dropped = model_object("c", "everyday:cans:3", "red", (0.5, 0.0, 0.01))
    placed = raise_clear([box], [dropped])[-1]
    assert placed.position[2] - placed.rest_height == pytest.approx(0.05 + 0.005)  # its bottom 5 mm over the box


def test_random_models_are_drawn_from_the_seed():
    models = ("everyday:bottles:170", "everyday:boxes:170", "random_urdfs:900")
    first = random_models(np.random.default_rng(3), 6, (0.5, 0.0), (0.3, 0.3), models, drop_height=(0.01, 0.02))
    assert first == random_models(np.random.default_rng(3), 6, (0.5, 0.0), (0.3, 0.3), models,
                                  drop_height=(0.01, 0.02))
    assert {o.model for o in first} <= set(models) and len({o.model for o in first}) > 1
    for spec in first:
        assert 0.01 <= spec.position[2] - spec.rest_height <= 0.02 and spec.rpy[:2] == (0.0, 0.0)
