"""Scenario files with models: each new key read, each bad input named in one line."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from cell.scenario import ScenarioError, load_scenario
from robots.objects import MODEL
from robots.objects.library import split_members
from robots.objects.models import model_geometry

BASE = {
    "name": "models",
    "tree": "active_pick_and_sort",
    "objects": [
        {"name": "duck", "shape": "model", "model": "duck_vhacd.urdf", "class": "yellow", "position": [0.42, -0.1]},
        {"name": "mug", "shape": "model", "model": "everyday:mugs:3", "class": "red", "position": [0.58, 0.08],
         "yaw_deg": 90},
    ],
    "sort": {"default": "left"},
}
CUBE = "".join(f"v {x} {y} {z}\n" for x in (0, 0.04) for y in (0, 0.04) for z in (0, 0.04)) + "".join(
    f"f {a} {b} {c}\n" for a, b, c in [(1, 2, 4), (1, 4, 3), (5, 7, 8), (5, 8, 6), (1, 5, 6), (1, 6, 2), (3, 4, 8),
                                       (3, 8, 7), (1, 3, 7), (1, 7, 5), (2, 6, 8), (2, 8, 4)])


def write(tmp_path: Path, change=None, name: str = "models.yaml") -> Path:
    data = copy.deepcopy(BASE)
    if change:
        change(data)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_models_are_read_with_their_mass_size_and_rest(tmp_path):
    scenario = load_scenario(write(tmp_path))
    duck, mug = scenario.objects
    assert duck.shape == MODEL and duck.model == "pybullet_data:duck_vhacd.urdf" and duck.scale == 1.0
    assert duck.mass == pytest.approx(model_geometry(duck.model).mass) and duck.position == (0.42, -0.1, None)
    assert mug.model == "everyday:mugs:3" and mug.size == pytest.approx(tuple(model_geometry(mug.model).extents))


def test_scale_mass_friction_and_a_drop_height(tmp_path):
    def change(s):
        s["objects"][0].update(scale=1.5, mass=0.2, friction=0.9)
        s["objects"][1].update(position=[0.58, 0.08, 0.05], rpy_deg=[90, 0, 0])
        del s["objects"][1]["yaw_deg"]

    duck, mug = load_scenario(write(tmp_path, change)).objects
    assert duck.scale == 1.5 and duck.mass == 0.2 and duck.friction == 0.9
    assert duck.size == pytest.approx(tuple(1.5 * model_geometry(duck.model).extents))
    assert mug.position[2] == pytest.approx(0.05 + mug.rest_height)  # its lowest point at z = 0.05
    assert mug.rpy[0] == pytest.approx(1.5707963)


def test_a_model_file_relative_to_the_scenario(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "cube.obj").write_text(CUBE)
    scenario = load_scenario(write(tmp_path, lambda s: s["objects"][0].update(model="meshes/cube.obj")))
    cube = scenario.objects[0]
    assert cube.model == str((tmp_path / "meshes" / "cube.obj").resolve()) and cube.size == pytest.approx((0.04,) * 3)
    assert cube.mass == pytest.approx(0.04**3 * 400.0)


def test_random_objects_draw_models_from_a_split_or_a_list(tmp_path):
    def split(s):
        s["random_objects"] = {"count": 5, "models": "everyday:test", "drop_height": [0.01, 0.02]}

    scenario = load_scenario(write(tmp_path, split))
    assert scenario.random_drop.models == split_members("everyday:test")
    dropped = scenario.object_specs()[2:]
    assert len(dropped) == 5 and all(o.shape == MODEL and o.model in scenario.random_drop.models for o in dropped)
    assert dropped == scenario.object_specs()[2:] and dropped != scenario.object_specs(seed=1)[2:]

    def listed(s):
        s["random_objects"] = {"count": 3, "models": ["random_urdfs:validation", "everyday:bottles:5",
                                                      "jenga/jenga.urdf"]}

    models = load_scenario(write(tmp_path, listed)).random_drop.models
    assert models[:150] == split_members("random_urdfs:validation")
    assert models[150:] == ("everyday:bottles:5", "pybullet_data:jenga/jenga.urdf")


BAD = [
    ("a model without a model", lambda s: s["objects"][0].pop("model"), "objects['duck'].model",
     "missing (required for shape: model)"),
    ("a model with a size", lambda s: s["objects"][0].update(size=[0.05, 0.05, 0.05]), "objects['duck'].size",
     "a model's size comes from its mesh"),
    ("a box with a model", lambda s: s["objects"][0].update(shape="box", size=[0.05] * 3), "objects['duck'].model",
     "only a model has a model"),
    ("a box without a size", lambda s: (s["objects"][0].update(shape="box"), s["objects"][0].pop("model")),
     "objects['duck'].size",
     "missing (required)"),
    ("a scale of zero", lambda s: s["objects"][0].update(scale=0), "objects['duck'].scale",
     "expected a number in (0, 100]"),
    ("an unknown identity", lambda s: s["objects"][1].update(model="everyday:mugs:200"), "objects['mug'].model",
     "everyday:mugs has identities 0 to 199, not 200"),
    ("an unknown family", lambda s: s["objects"][1].update(model="everyday:mug:3"), "objects['mug'].model",
     "no model family 'everyday:mug'"),
    ("a missing file", lambda s: s["objects"][0].update(model="nowhere.urdf"), "objects['duck'].model",
     "no file 'nowhere.urdf'"),
    ("a model too large", lambda s: s["objects"][0].update(model="bunny.obj"), "objects['duck'].model",
     "larger than the workspace (0.450 x 0.450 m); give a smaller scale"),
    ("models inside each other", lambda s: s["objects"][1].update(position=[0.43, -0.09]), "objects['mug']",
     "starts inside object 'duck'"),
    ("a model outside the workspace", lambda s: s["objects"][1].update(position=[0.70, 0.0]),
     "objects['mug'].position", "reaches outside the workspace"),
    ("an unknown split", lambda s: s.update(random_objects={"count": 2, "models": "everyday:tests"}),
     "random_objects.models", "unknown split 'everyday:tests' (did you mean 'everyday:test'?)"),
    ("a missing file in a list", lambda s: s.update(random_objects={"count": 2, "models": ["everyday:test", "x.stl"]}),
     "random_objects.models", "[1] no file 'x.stl'"),
    ("models and shapes", lambda s: s.update(random_objects={"count": 2, "models": "everyday:test", "shapes": ["box"]}),
     "random_objects.shapes", "give models or shapes, not both"),
]


@pytest.mark.parametrize(("change", "key", "reason"), [case[1:] for case in BAD], ids=[case[0] for case in BAD])
def test_each_bad_model_input_names_the_key_and_the_reason(tmp_path, change, key, reason):
    path = write(tmp_path, change)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    assert len(caught.value.problems) == 1, caught.value.problems
    message = str(caught.value)
    assert message.startswith(f"{path}: {key}: "), message
    assert reason in message and "\n" not in message, message


@pytest.mark.parametrize(("name", "content", "reason"), [
    ("bad.obj", b"\x89PNG\r\n\x1a\n\0\0\0", "bad.obj: not a mesh (a binary file"),
    ("bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n", "bad.obj: a degenerate mesh"),
    ("bad.urdf", b"<robot><link name='a'/></robot>", "bad.urdf: not a URDF of an object"),
    ("bad.urdf", b"<robot><link name='a'><visual><geometry><mesh filename='gone.obj'/></geometry></visual></link>"
                 b"</robot>", "bad.urdf: mesh 'gone.obj': no such file beside the URDF"),
], ids=["binary", "flat", "no geometry", "missing mesh"])
def test_a_file_that_is_no_solid_is_named_with_the_reason(tmp_path, name, content, reason):
    (tmp_path / name).write_bytes(content)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(write(tmp_path, lambda s: s["objects"][0].update(model=name)))
    assert len(caught.value.problems) == 1 and caught.value.problems[0].startswith(
        f"objects['duck'].model: {reason}"), caught.value.problems
