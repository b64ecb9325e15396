"""Models in the simulator: convex decompositions computed once and cached, and the bodies spawned from them."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from robots.objects import CLASS_COLOURS, model_object
from robots.objects.meshes import Triangles, obj_text
from robots.objects.models import model_geometry
from robots.pybullet import decomposition
from robots.pybullet.decomposition import decompose, decomposition_key


def _box(low, high) -> Triangles:
    import manifold3d

    mesh = manifold3d.Manifold.cube(tuple(np.subtract(high, low))).translate(tuple(low)).to_mesh64()
    return Triangles(np.asarray(mesh.vert_properties, float)[:, :3], np.asarray(mesh.tri_verts, np.int64))


def _ell() -> Triangles:
    """An L-shaped closed solid (one surface, not convex), 6 x 4 x 2 cm."""
    import manifold3d

    solid = manifold3d.Manifold.cube((0.06, 0.02, 0.02)) + manifold3d.Manifold.cube((0.02, 0.04, 0.02))
    mesh = solid.to_mesh64()
    return Triangles(np.asarray(mesh.vert_properties, float)[:, :3], np.asarray(mesh.tri_verts, np.int64))


@pytest.fixture
def counted_vhacd(tmp_path, monkeypatch):
    """A fresh cache, and a list that gets one entry per V-HACD run."""
    monkeypatch.setenv("PICKCELL_CACHE", str(tmp_path))
    runs = []
    real = decomposition._vhacd

    def counting(mesh):
        runs.append(len(mesh.faces))
        return real(mesh)

    monkeypatch.setattr(decomposition, "_vhacd", counting)
    return runs


def test_a_decomposition_is_computed_once_and_then_read_from_the_cache(counted_vhacd, tmp_path):
    ell = _ell()
    first = decompose(ell)
    assert first.method == "v-hacd" and not first.cached and counted_vhacd == [len(ell.faces)]
    assert first.path.is_relative_to(tmp_path) and first.pieces >= 2
    again = decompose(ell)
    assert again.cached and again.path == first.path and counted_vhacd == [len(ell.faces)]
    moved = Triangles(ell.vertices * 1.01, ell.faces)  # a changed file: another key, computed anew
    assert decomposition_key(moved) != decomposition_key(ell)
    assert not decompose(moved).cached and len(counted_vhacd) == 2


def test_v_hacd_gives_the_same_pieces_every_time(tmp_path, monkeypatch):
    texts = []
    for run in ("a", "b"):
        monkeypatch.setenv("PICKCELL_CACHE", str(tmp_path / run))
        texts.append(decompose(_ell()).path.read_bytes())
    assert texts[0] == texts[1]


def test_a_mesh_of_closed_convex_parts_is_its_own_decomposition(counted_vhacd):
    parts = Triangles.join([_box((0, 0, 0), (0.02, 0.02, 0.02)), _box((0.05, 0, 0), (0.07, 0.03, 0.01))])
    result = decompose(parts)
    assert result.method == "convex parts" and result.pieces == 2 and counted_vhacd == []
    blob = decompose(model_geometry("random_urdfs:900").collision)  # PyBullet's blobs are sets of convex pieces
    assert blob.method == "convex parts" and counted_vhacd == []


@pytest.fixture
def world():
    client = pb.connect(pb.DIRECT)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    yield client
    pb.disconnect(client)


def test_the_decomposition_of_a_mug_keeps_its_cavity_open(counted_vhacd, world):
    geometry = model_geometry("everyday:mugs:171")
    shape = pb.createCollisionShape(pb.GEOM_MESH, fileName=str(decompose(geometry.collision).path),
                                    physicsClientId=world)
    pb.createMultiBody(0, shape, physicsClientId=world)
    bottom, top = geometry.hull[:, 2].min(), geometry.hull[:, 2].max()
    hit = pb.rayTest([0, 0, 1], [0, 0, -1], physicsClientId=world)[0]
    hit_z = 1 - 2 * hit[2]
    assert counted_vhacd, "decomposed here, from a fresh cache"
    assert hit[0] >= 0 and hit_z < bottom + 0.3 * (top - bottom)  # the ray down the axis reaches the inside bottom


def test_models_rest_on_the_table_with_their_mass_inertia_and_class_colour(make_cell):
    specs = [model_object("can", "everyday:cans:3", "blue", (0.45, -0.08, None)),
             model_object("mug", "everyday:mugs:3", "red", (0.55, 0.08, None), rpy=(0.0, 0.0, 0.7)),
             model_object("duck", "pybullet_data:duck_vhacd.urdf", "yellow", (0.45, 0.1, None), scale=1.5)]
    cell = make_cell(None, specs)
    client = cell.world.client
    for spec in specs:
        body = cell.bodies[spec.name]
        info = pb.getDynamicsInfo(body, -1, physicsClientId=client)
        geometry = model_geometry(spec.model)
        assert info[0] == pytest.approx(spec.mass)
        assert info[2] == pytest.approx(tuple(geometry.inertia_per_kg * spec.scale**2 * spec.mass), rel=1e-5)
        assert pb.getVisualShapeData(body, physicsClientId=client)[0][7] == pytest.approx(CLASS_COLOURS[spec.cls])
    states = {s.name: s for s in cell.ground_truth()}
    for name in ("can", "mug"):  # upright products: still upright, their lowest point on the table
        spec, pose = cell.specs[name], states[name].pose
        assert states[name].location == "workspace"
        assert pose[2, 3] - spec.rest_height == pytest.approx(0.0, abs=0.003)
        assert pose[:2, 3] == pytest.approx(spec.position[:2], abs=0.003)
        low = (model_geometry(spec.model).hull @ pose[:3, :3].T)[:, 2].min() + pose[2, 3]
        assert low == pytest.approx(0.0, abs=0.003)
    assert cell.specs["duck"].mass == pytest.approx(1.5**3 * model_geometry("pybullet_data:duck_vhacd.urdf").mass)


def test_a_model_dropped_from_a_height_falls_and_rests(make_cell):
    spec = model_object("bottle", "everyday:boxes:10", "green", (0.5, 0.0, 0.0))
    high = model_object("bottle", "everyday:boxes:10", "green", (0.5, 0.0, spec.rest_height + 0.08))
    cell = make_cell(None, [high])
    pose = cell.ground_truth()[0].pose
    assert cell.ground_truth()[0].location == "workspace" and pose[2, 3] < high.position[2] - 0.07


def test_the_cache_is_filled_beforehand_from_split_and_identity_names(counted_vhacd, capsys):
    assert decomposition.main(["everyday:boxes:3", "random_urdfs:900", "duck_vhacd.urdf"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("everyday:boxes:3") and "convex parts" in out[0] and counted_vhacd == []
    assert out[-1].startswith("3 models, 3 decomposed now")
    assert decomposition.main(["everyday:boxes:3"]) == 0 and "cached" in capsys.readouterr().out
    assert decomposition.main(["everyday:boxes:test:x"]) == 2
    assert "error:" in capsys.readouterr().err


def test_a_changed_model_file_is_read_and_decomposed_anew(counted_vhacd, tmp_path):
    from robots.objects.models import resolve_model
    from robots.pybullet.decomposition import model_decomposition

    path = tmp_path / "part.obj"
    ell = _ell()
    path.write_text(obj_text(ell))
    ref = resolve_model("part.obj", tmp_path)
    first = model_decomposition(ref)
    assert model_decomposition(ref).cached and len(counted_vhacd) == 1
    path.write_text(obj_text(Triangles(ell.vertices * 1.5, ell.faces)))
    changed = model_decomposition(ref)
    assert not changed.cached and changed.path != first.path and len(counted_vhacd) == 2
    assert model_geometry(ref).extents == pytest.approx(1.5 * np.asarray([0.06, 0.04, 0.02]))
