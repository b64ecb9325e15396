"""Scenario files: every malformed file gets a clear error naming the file and the key; shipped files load."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import get_args

import pytest
import yaml

from cell.errors import UserError, shown
from cell.registry import SIGMA_MODES, load_tree_factory
from cell.scenario import CLASSES, ScenarioError, load_scenario
from robots.objects import footprint, overlap_depth

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SHIPPED = sorted(SCENARIOS.rglob("*.yaml"))

BASE = {
    "name": "base",
    "tree": "active_pick_and_sort",
    "objects": [
        {"name": "a", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.45, 0.0]},
        {"name": "b", "shape": "cylinder", "class": "blue", "size": [0.04, 0.04, 0.06], "position": [0.55, 0.1]},
    ],
    "sort": {"red": "left", "blue": "right"},
}


def write(tmp_path: Path, data: object, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def variant(change) -> dict:
    data = copy.deepcopy(BASE)
    change(data)
    return data


def test_the_base_scenario_is_valid(tmp_path):
    scenario = load_scenario(write(tmp_path, BASE, "base.yaml"))
    assert scenario.object_count == 2
    assert scenario.objects[0].position == (0.45, 0.0, None)
    assert dict(scenario.sort) == {"red": "left", "blue": "right"}
    assert scenario.layout().bins[0].name == "left"


MALFORMED = [
    ("wrong type of seed", lambda s: s.update(seed="seven"), "seed",
     "expected a whole number in [0, 4294967295], got 'seven'"),
    ("unknown key", lambda s: s.update(objetcs=[]), "objetcs", "unknown key (did you mean 'objects'?)"),
    ("missing key", lambda s: s.pop("tree"), "tree", "missing (required)"),
    ("object size", lambda s: s["objects"][1].update(size=[0.5, 0.05]), "objects['b'].size",
     "expected 3 numbers in [0.025, 0.1] m, got [0.5, 0.05]"),
    ("unknown shape", lambda s: s["objects"][1].update(shape="cylindr"), "objects['b'].shape",
     "unknown shape 'cylindr' (did you mean 'cylinder'?)"),
    ("unknown class", lambda s: s["objects"][0].update({"class": "purple"}), "objects['a'].class",
     "unknown class 'purple'"),
    ("duplicate object", lambda s: s["objects"][1].update(name="a"), "objects[1].name", "'a' is also objects[0]"),
    ("outside the workspace", lambda s: s["objects"][0].update(position=[0.80, 0.0]), "objects['a'].position",
     "reaches outside the workspace"),
    ("out of reach", lambda s: s["objects"][0].update(position=[0.95, 0.0]), "objects['a'].position",
     "[0.95, 0] is 0.95 m from the robot base, out of the arm's reach (0.85 m from the base)"),
    ("below the table", lambda s: s["objects"][0].update(position=[0.45, 0.0, -0.01]), "objects['a'].position",
     "z -0.01 is below the table top"),
    ("objects inside each other", lambda s: s["objects"][1].update(position=[0.47, 0.01]), "objects['b']",
     "starts inside object 'a'"),
    ("sort to an unknown bin", lambda s: s["sort"].update(red="lft"), "sort.red",
     "unknown bin 'lft' (did you mean 'left'?)"),
    ("a class without a bin", lambda s: s["sort"].pop("blue"), "sort", "no bin for class 'blue' (used by 'b')"),
    ("bin on the workspace", lambda s: s.update(cell={"bins": [{"name": "left", "center": [0.5, 0.2]},
                                                               {"name": "right", "center": [0.25, -0.42]}]}),
     "cell.bins['left']", "overlaps the workspace"),
    ("unreachable workspace", lambda s: s.update(cell={"workspace": {"center": [0.62, 0.1]}}), "cell.workspace",
     "its far corner is 0.91 m from the robot base, out of the arm's reach (0.85 m from the base)"),
    ("bin out of reach", lambda s: s.update(cell={"bins": [{"name": "left", "center": [0.25, 0.9]},
                                                              {"name": "right", "center": [0.25, -0.42]}]}),
     "cell.bins['left'].center", "is 0.93 m from the robot base, out of the arm's reach"),
    ("camera resolution", lambda s: s.update(cell={"camera": {"width": 32}}), "cell.camera.width",
     "expected a whole number in [64, 1920], got 32"),
    ("camera misses the workspace", lambda s: s.update(cell={"camera": {"mount_height": 0.3}}), "cell.camera",
     "not the whole workspace"),
    ("weights", lambda s: s.update(perception={"phi": {"weights": [0.75, 0.15, 0.2]}}), "perception.phi.weights",
     "must sum to 1, got 0.75 + 0.15 + 0.2 = 1.1"),
    ("threshold", lambda s: s.update(perception={"phi": {"threshold": 0}}), "perception.phi.threshold",
     "expected a number in (0, 1], got 0"),
    ("peak tie", lambda s: s.update(perception={"phi": {"peak_tie": 1}}), "perception.phi.peak_tie",
     "expected a number in [0, 1), got 1"),
    ("unknown policy", lambda s: s.update(policy="dq"), "policy", "unknown policy 'dq' (did you mean 'dqn'?)"),
    ("unknown protocol", lambda s: s.update(protocol="paper"), "protocol", "unknown protocol 'paper'"),
    ("unknown affordance", lambda s: s.update(perception={"affordance": "magic"}), "perception.affordance",
     "unknown affordance model 'magic'"),
    ("unknown tree", lambda s: s.update(tree="active_pick_sort"), "tree", "did you mean 'active_pick_and_sort'?"),
    ("tree module without permission", lambda s: s.update(tree="no_such_module:make"), "tree",
     "'no_such_module:make' names a module to import, which runs its code; pass --allow-import"),
    ("both rotations", lambda s: s["objects"][0].update(yaw_deg=10, rpy_deg=[0, 0, 10]), "objects['a']",
     "give yaw_deg or rpy_deg, not both"),
    ("cylinder not round", lambda s: s["objects"][1].update(size=[0.04, 0.05, 0.06]), "objects['b'].size",
     "a cylinder's size is [diameter, diameter, height]"),
    ("random names clash", lambda s: s.update(random_objects={"count": 2, "prefix": "a", "classes": ["red"]}, objects=[
        {"name": "a1", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.45, 0.0]}]),
     "random_objects.prefix", "clash with objects named a1"),
    ("no objects", lambda s: s.update(objects=[]), "", "no objects"),
]


@pytest.mark.parametrize(("change", "key", "reason"), [case[1:] for case in MALFORMED],
                         ids=[case[0] for case in MALFORMED])
def test_each_problem_names_the_file_the_key_and_the_reason(tmp_path, change, key, reason):
    path = write(tmp_path, variant(change))
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    assert len(caught.value.problems) == 1, caught.value.problems
    message = str(caught.value)
    assert message.startswith(f"{path}: {key}: " if key else f"{path}: "), message
    assert reason in message, message
    assert "\n" not in message


@pytest.mark.parametrize(("text", "reason"), [
    ("name: x\ntree: [unclosed\nsort: {}\n", "line 3, column 5: invalid YAML"),
    ("name: x\nsort: {}\nname: y\n", "line 3, column 1: invalid YAML: key 'name' given twice (first on line 1)"),
    ("- name: x\n- tree: y\n", "the file must be a mapping (name: ..., tree: ...), got [{"),
    ("", "the file must be a mapping (name: ..., tree: ...), got nothing"),
], ids=["syntax", "duplicate key", "a list", "empty"])
def test_unreadable_yaml_says_where(tmp_path, text, reason):
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    assert str(caught.value).startswith(f"{path}: "), str(caught.value)
    assert reason in str(caught.value)


def test_a_missing_file_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match=r"nowhere\.yaml: cannot read the file \(No such file or directory\)"):
        load_scenario(tmp_path / "nowhere.yaml")


def test_every_problem_is_reported_not_only_the_first(tmp_path):
    data = variant(lambda s: (s.update(seed=-1, policy="dq"), s["objects"][0].update(shape="cube")))
    with pytest.raises(ScenarioError) as caught:
        load_scenario(write(tmp_path, data))
    assert [p.split(":")[0] for p in caught.value.problems] == ["seed", "objects['a'].shape", "policy"]


def test_yaml_1_2_exponents_are_numbers(tmp_path):
    text = yaml.safe_dump(BASE, sort_keys=False) + "cell: {camera: {depth_noise: 1e-3}}\n"
    assert load_scenario(write(tmp_path, text)).cell.camera.depth_noise == pytest.approx(0.001)


def test_a_tree_factory_is_checked_and_loaded_only_when_allowed(tmp_path):
    path = write(tmp_path, variant(lambda s: s.update(tree="cell.examples.one_class:sort_only_red")))
    with pytest.raises(ScenarioError, match="pass --allow-import"):
        load_scenario(path, allow_import=False)
    scenario = load_scenario(path, allow_import=True)
    from cell.examples.one_class import sort_only_red

    assert load_tree_factory(scenario.tree, allow_import=True) is sort_only_red
    with pytest.raises(UserError, match="pass --allow-import"):
        load_tree_factory(scenario.tree, allow_import=False)
    with pytest.raises(UserError, match="unknown tree 'cell.scenario'"):
        load_tree_factory("cell.scenario")
    with pytest.raises(UserError, match="is not callable"):
        load_tree_factory("cell.registry:BUILTIN_TREES", allow_import=True)
    with pytest.raises(UserError, match="no module 'no_such_module'.*put it beside the scenario file"):
        load_tree_factory("no_such_module:make", allow_import=True)


def test_defaults_and_conversions(tmp_path):
    data = variant(lambda s: s.update(perception={"phi": {"sigma": "paper", "peak_tie": 0.1}}, objects=[
        {**s["objects"][0], "rpy_deg": [0, -40, 90], "position": [0.45, 0.0, 0.03], "mass": 0.2}]))
    data["sort"] = {"default": "right"}
    scenario = load_scenario(write(tmp_path, data))
    assert scenario.policy == "dqn" and scenario.protocol == "pick-and-sort" and scenario.seed == 0
    assert dict(scenario.sort) == dict.fromkeys(CLASSES, "right")
    assert scenario.cell.camera.target == scenario.cell.workspace_center
    assert scenario.objects[0].rpy == pytest.approx((0.0, math.radians(-40), math.radians(90)))
    config = scenario.perception.phi.config()
    assert (config.lambda_f, config.lambda_d, config.lambda_v, config.threshold) == (0.75, 0.15, 0.10, 0.85)
    assert config.sigma_mode == "paper" and config.peak_tie == 0.1
    (spec,) = scenario.object_specs()
    assert (spec.name, spec.cls, spec.mass, spec.position) == ("a", "red", 0.2, (0.45, 0.0, 0.03))


def test_the_registry_matches_the_trees_and_perception():
    from cell import registry
    from cell.trees import BUILTIN_TREES as TREE_FACTORIES
    from skills.perception.phi import GaussianShape, PhiVariant, SigmaMode

    assert set(TREE_FACTORIES) == set(registry.BUILTIN_TREES)
    for name, path in registry.BUILTIN_TREES.items():
        assert TREE_FACTORIES[name].__module__ + ":" + TREE_FACTORIES[name].__name__ == path
    assert set(SIGMA_MODES) == set(get_args(SigmaMode))
    assert set(registry.GAUSSIANS) == set(get_args(GaussianShape))
    assert set(registry.PHI_VARIANTS) == set(get_args(PhiVariant))
    from robots.sensor_model import PRESETS

    assert set(registry.CAMERA_SENSORS) == set(PRESETS)


def random_scenario(tmp_path: Path, count: int = 12) -> object:
    data = variant(lambda s: s.update(random_objects={"count": count, "area": {"size": [0.12, 0.12]}}))
    data["sort"]["default"] = "left"
    return load_scenario(write(tmp_path, data))


def test_object_specs_are_explicit_then_random_and_deterministic(tmp_path):
    scenario = random_scenario(tmp_path)
    first, again, other = scenario.object_specs(5), scenario.object_specs(5), scenario.object_specs(6)
    assert first == again
    assert first != other
    assert [s.name for s in first] == ["a", "b"] + [f"rand{i}" for i in range(12)]
    assert scenario.object_specs() == scenario.object_specs(scenario.seed)


def test_random_drops_never_start_inside_another_object(tmp_path):
    specs = random_scenario(tmp_path, count=30).object_specs(1)
    for i, a in enumerate(specs):
        for b in specs[:i]:
            za = a.position[2] if a.position[2] is not None else a.rest_height
            zb = b.position[2] if b.position[2] is not None else b.rest_height
            apart = overlap_depth(footprint(a), footprint(b)) <= 0.0
            assert apart or abs(za - zb) >= (a.size[2] + b.size[2]) / 2, (a.name, b.name)
    assert max(s.position[2] for s in specs[2:]) > 0.2, "30 drops on a 12 cm square must pile up"


@pytest.mark.parametrize("path", SHIPPED, ids=[str(p.relative_to(SCENARIOS)) for p in SHIPPED])
def test_every_shipped_scenario_loads(path):
    scenario = load_scenario(path)
    classes = {o.cls for o in scenario.objects} | set(scenario.random_drop.classes if scenario.random_drop else ())
    assert classes <= scenario.sort.keys()
    if path.parent.name in ("challenging", "situations"):
        assert (scenario.protocol, scenario.policy, scenario.object_count) == ("paper-sim", "dqn", 11)
        assert scenario.random_drop is None and {o.shape for o in scenario.objects} == {"box"}
        assert all(0.03 <= side <= 0.06 for o in scenario.objects for side in o.size)
    if path.parent.name == "clutter10":
        assert (scenario.protocol, scenario.object_count) == ("paper-real", 10)
        assert scenario.objects and scenario.random_drop is not None
        assert {o.cls for o in scenario.objects} == set(CLASSES)


def test_the_shipped_collections_are_complete():
    assert len(list((SCENARIOS / "challenging").glob("*.yaml"))) >= 8
    assert len(list((SCENARIOS / "situations").glob("*.yaml"))) >= 8
    assert len(list((SCENARIOS / "clutter10").glob("*.yaml"))) >= 8
    for name in ("demo", "failure_gathering", "failure_covering", "failure_tilting"):
        assert (SCENARIOS / f"{name}.yaml").is_file()


def test_the_demo_settles_inside_the_workspace(make_cell):
    scenario = load_scenario(SCENARIOS / "demo.yaml")
    cell = make_cell(scenario.layout(), scenario.object_specs(), seed=scenario.seed)
    assert {state.location for state in cell.ground_truth()} == {"workspace"}


def test_every_key_is_declared_once_and_the_backends_settings_are_in_the_table():
    from cell.backends import settings_classes
    from cell.scenario.sections import ObjectSection, ScenarioFile
    from cell.settings import declared, keys

    paths = [(key.path, key.only_with) for key in keys(ScenarioFile)]
    assert len(paths) == len(set(paths)), "a key is declared twice"
    assert set(declared(ScenarioFile)) == {"name", "description", "seed", "tree", "cell", "objects", "random_objects",
                                           "sort", "perception", "policy", "protocol", "goal", "limits", "backend",
                                           "supply"}
    assert set(declared(ObjectSection)) == {"name", "shape", "class", "size", "position", "yaw_deg", "rpy_deg",
                                            "mass", "friction", "model", "scale"}
    for name, cls in settings_classes().items():  # every backend's settings, each under its kind
        for key in declared(cls):
            assert (f"backend.settings.{key}", f"kind: {name}") in paths


def test_weights_are_paths_relative_to_the_file(tmp_path):
    (tmp_path / "nets").mkdir()
    (tmp_path / "nets" / "dqn.pt").write_bytes(b"weights")
    data = variant(lambda s: s.update(perception={"weights": {"policy": "nets/dqn.pt"}}))
    scenario = load_scenario(write(tmp_path, data))
    assert scenario.perception.weights.policy == tmp_path / "nets" / "dqn.pt"
    assert scenario.perception.weights.affordance is None
    assert load_scenario(write(tmp_path, BASE, "plain.yaml")).perception.weights.policy is None
    data = variant(lambda s: s.update(perception={"weights": {"affordance": "nets/convnet.pt"}}))
    with pytest.raises(ScenarioError) as caught:
        load_scenario(write(tmp_path, data))
    assert caught.value.problems == [
        f"perception.weights.affordance: no file 'nets/convnet.pt' "
        f"(looked for {shown(str(tmp_path / 'nets/convnet.pt'), 160)}; paths are relative to the scenario file)"]


@pytest.mark.parametrize(("goal", "problem"), [
    ({"objects": 5}, "goal.objects: 5 objects to sort, but the scene starts with at most 2"),
    ({"objects": 2, "classes": ["red"]}, "goal.objects: 2 objects of class red to sort, but the scene starts with at "
                                         "most 1"),
    ({"classes": ["green"]}, "goal.classes: the scene holds no green object"),
    ({"classes": ["purple"]}, "goal.classes: unknown class 'purple'"),
    ({}, "goal: give objects and/or classes"),
    ({"objetcs": 1}, "goal.objetcs: unknown key (did you mean 'objects'?)"),
])
def test_a_goal_the_scene_cannot_meet_is_refused(tmp_path, goal, problem):
    with pytest.raises(ScenarioError) as caught:
        load_scenario(write(tmp_path, variant(lambda s: s.update(goal=goal))))
    assert len(caught.value.problems) == 1 and caught.value.problems[0].startswith(problem), caught.value.problems


def test_goal_sensor_and_backend_are_on_the_scenario(tmp_path):
    from behaviours.goal import Goal
    from cell.backends.sim import SimSettings
    from cell.backends.ur_emulated import EmulatedSettings

    plain = load_scenario(write(tmp_path, BASE, "plain.yaml"))
    assert plain.goal is None and plain.backend.settings == SimSettings()
    assert (plain.cell.camera.sensor, plain.cell.camera.pose_error_mm, plain.backend.kind) == ("ideal", 0.0, "sim")
    data = variant(lambda s: s.update(
        goal={"objects": 1, "classes": ["blue"]}, backend={"kind": "ur-emulated", "settings": {"host": "127.0.0.9"}},
        cell={"camera": {"sensor": "d435", "sensor_overrides": {"baseline_m": 0.05}, "pose_error": {"mm": 2}}}))
    scenario = load_scenario(write(tmp_path, data))
    assert scenario.goal == Goal(objects=1, classes=("blue",))
    assert (scenario.cell.camera.sensor, scenario.cell.camera.pose_error_mm) == ("d435", 2.0)  # the camera gets it
    assert scenario.cell.camera.sensor_model().baseline_m == 0.05
    assert scenario.backend.kind == "ur-emulated" and isinstance(scenario.backend.settings, EmulatedSettings)
    assert scenario.backend.settings.host == "127.0.0.9" and scenario.backend.settings.force_limit == 250.0
    with pytest.raises(TypeError):
        scenario.backend.given["host"] = "elsewhere"  # read-only, like the rest of a Scenario


@pytest.mark.parametrize(("overrides", "problem"), [
    ({"sensor": "d455"}, "cell.camera.sensor: unknown camera sensor 'd455' (did you mean 'd435'?)"),
    ({"policy": "dq"}, "policy: unknown policy 'dq' (did you mean 'dqn'?)"),
    ({"backend": "ur-emulatd"}, "backend.kind: unknown backend 'ur-emulatd' (did you mean 'ur-emulated'?)"),
    ({"backend_settings": {"arm_visual": False}}, "backend.settings.arm_visual: unknown key (did you mean "
                                                  "'arm_visuals'?)"),
    ({"backend": "ur"}, "backend.settings.host: missing (required)"),
    ({"resolution": (320, 200)}, "decision resolution 320x200 has another aspect ratio"),
    ({"goal": {"objects": 9}}, "goal.objects: 9 objects to sort, but the scene starts with at most 2"),
    ({"tree": "no_such_tree"}, "tree: unknown tree 'no_such_tree'"),
])
def test_overrides_are_checked_by_the_same_declarations_as_the_file(tmp_path, overrides, problem):
    scenario = load_scenario(write(tmp_path, BASE, "plain.yaml"))
    with pytest.raises(ScenarioError) as caught:
        scenario.with_overrides(**overrides)
    assert caught.value.problems[0].startswith(problem), caught.value.problems


def test_overrides_change_only_what_they_name(tmp_path):
    from behaviours.goal import Goal

    scenario = load_scenario(write(tmp_path, BASE, "plain.yaml"))
    changed = scenario.with_overrides(sensor="d435", resolution=(320, 240), policy="random", seed=7,
                                      goal=Goal(objects=1), backend_settings={"arm_visuals": False})
    assert (changed.cell.camera.sensor, changed.cell.camera.width, changed.cell.camera.height_px) == ("d435", 320, 240)
    assert (changed.policy, changed.seed, changed.goal, changed.backend.settings.arm_visuals) == (
        "random", 7, Goal(objects=1), False)
    assert changed.objects == scenario.objects and changed.cell.bins == scenario.cell.bins
    assert changed.perception == scenario.perception and changed.limits == scenario.limits
    emulated = scenario.with_overrides(backend="ur-emulated")  # the file's settings read again as that backend's
    assert emulated.backend.kind == "ur-emulated" and emulated.backend.settings.force_limit == 250.0


@pytest.mark.parametrize(("change", "problem"), [
    ({"cell": {"camera": {"sensor": "d453"}}},
     "cell.camera.sensor: unknown camera sensor 'd453' (did you mean 'd435'?)"),
    ({"cell": {"camera": {"sensor_overrides": {"baseline": "wide"}}}},
     "cell.camera.sensor_overrides: 'baseline': expected a number in [-1e+06, 1e+06], got 'wide'"),
    ({"cell": {"camera": {"sensor": "d435", "sensor_overrides": {"baseline": 0.05}}}},
     "cell.camera.sensor_overrides: unknown sensor parameter 'baseline' for preset 'd435'"),
    ({"cell": {"camera": {"pose_error": {"mm": -1}}}}, "cell.camera.pose_error.mm: expected a number in [0, 100] mm"),
    ({"cell": {"camera": {"pose_error": {"cm": 1}}}},
     "cell.camera.pose_error.cm: unknown key (expected one of: mm, deg)"),
    ({"backend": {"kind": "ur5"}}, "backend.kind: unknown backend 'ur5' (did you mean 'ur'?)"),
    ({"backend": {"host": "x"}}, "backend.host: unknown key (expected one of: kind, settings)"),
    ({"backend": {"settings": [1]}}, "backend.settings: expected a mapping, got [1]"),
])
def test_reserved_keys_have_clear_errors(tmp_path, change, problem):
    with pytest.raises(ScenarioError) as caught:
        load_scenario(write(tmp_path, variant(lambda s: s.update(change))))
    assert caught.value.problems == [problem] or caught.value.problems[0].startswith(problem), caught.value.problems


def test_the_example_tree_is_a_shipped_entry_point():
    import tomllib
    from py_trees.behaviour import Behaviour

    from cell import registry

    project = tomllib.loads((SCENARIOS.parent / "pyproject.toml").read_text())
    declared = project["project"]["entry-points"][registry.ENTRY_POINT_GROUP]
    assert declared["sort_only_red"] == "cell.examples.one_class:sort_only_red"
    factory = load_tree_factory(declared["sort_only_red"], allow_import=True)
    assert isinstance(factory(goal_objects=None), Behaviour)
    if "sort_only_red" in registry.installed_trees():  # installed from this checkout's pyproject
        assert load_tree_factory("sort_only_red") is factory
