"""Scenario files: one YAML file says which cell, which objects on its table, and how to run it.

Format (every key but ``name``, ``tree`` and ``sort`` is optional; ``cell.schema.SCHEMA`` is the full
table of keys, ranges and defaults, and ``scenarios/README.md`` shows it; lengths in metres, angles
in degrees)::

    name: demo                        # required
    seed: 0                           # seeds the random drop and the run (CLI --seed overrides)
    tree: active_pick_and_sort        # required: a built-in or installed tree, or "module:function"
    cell:
      workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}   # all of it within 0.85 m of the base
      camera: {width: 640, height: 480, fov_y_deg: 45, mount_height: 0.70, sensor: ideal}
      bins: [{name: left, center: [0.25, 0.42]}, {name: right, center: [0.25, -0.42]}]
    objects:
      - {name: a, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.50, 0.00]}
    random_objects: {count: 4}        # dropped at random from the run's seed, after the explicit ones
    sort: {red: left, blue: right, default: left}   # required: class -> bin
    perception: {affordance: analytic, weights: {policy: my_dqn.pt}, phi: {threshold: 0.85}}
    policy: dqn
    protocol: pick-and-sort
    goal: {objects: 3, classes: [blue, green]}      # what done means (default: every object sorted)
    limits: {max_operations: 60}
    backend: {kind: sim}

This module holds what a validated scenario is (:class:`Scenario` and its parts) and the checks that
relate several keys; each key's own type, range and default come from :mod:`cell.schema`, the file is
read by :mod:`cell.yaml_safe` (size cap, no anchors or aliases, a key given twice is an error, ``1e-3``
is a number as in YAML 1.2), the names of trees, policies and protocols from :mod:`cell.registry`, and
the start geometry from :mod:`robots.objects`.  Validating a file never imports the module a
``module:function`` tree names (see :mod:`cell.registry`).

:func:`load_scenario` validates a file and returns a frozen :class:`Scenario`, or raises
:class:`ScenarioError` listing every problem, each as ``file: key.path: reason``; list items are
named by their ``name`` (``objects['a'].size``) where they have one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from cell import registry
from cell.errors import ScenarioError, clipped, shown
from cell.registry import AFFORDANCES, BACKENDS, CAMERA_SENSORS, GAUSSIANS, POLICIES, PROTOCOLS, SIGMA_MODES
from cell.schema import ARM_REACH, CLASSES, RANDOM_AREA_MARGIN, Node, default, suggest
from cell.yaml_safe import read_yaml
from robots.layout import Bin, CameraMount, CellLayout
from robots.objects import (
    ObjectSpec,
    footprint,
    raise_clear,
    random_objects,
    rectangles_overlap,
    starts_inside,
)

if TYPE_CHECKING:
    from skills.perception.phi import PhiConfig

__all__ = [
    "AFFORDANCES", "ARM_REACH", "BACKENDS", "CAMERA_SENSORS", "CLASSES", "GAUSSIANS", "POLICIES", "PROTOCOLS",
    "SIGMA_MODES", "Backend", "Goal", "Limits", "Perception", "RandomDrop", "Scenario", "ScenarioError", "Sensor",
    "Weights", "load_scenario", "load_tree_factory", "parse_scenario",
]

load_tree_factory = registry.load_tree_factory


@dataclass(frozen=True)
class RandomDrop:
    """Objects dropped at random (``robots.objects.random_objects``): ``count`` of them, each
    with a shape from ``shapes``, a class from ``classes``, sides in ``size_range`` (m), over the
    rectangle ``area_center`` ± ``area_size``/2 (m), the bottom ``drop_height`` (m) above the table."""

    count: int
    area_center: tuple[float, float]
    area_size: tuple[float, float]
    shapes: tuple[str, ...] = default("random_objects.shapes")
    classes: tuple[str, ...] = default("random_objects.classes")
    size_range: tuple[float, float] = default("random_objects.size")
    drop_height: tuple[float, float] = default("random_objects.drop_height")
    prefix: str = default("random_objects.prefix")

    def names(self) -> list[str]:
        """The names the dropped objects get."""
        return [f"{self.prefix}{i}" for i in range(self.count)]


@dataclass(frozen=True)
class Weights:
    """Weight files a scenario names instead of the committed ones (absolute paths; None: the committed)."""

    affordance: Path | None = None
    policy: Path | None = None


@dataclass(frozen=True)
class Perception:
    """The affordance model and the metric Φ = λ_f·Φ_f + λ_d·Φ_d + λ_v·v_M that judges its map."""

    affordance: str = default("perception.affordance")
    phi_weights: tuple[float, float, float] = default("perception.phi.weights")  # (λ_f, λ_d, λ_v)
    phi_threshold: float = default("perception.phi.threshold")
    sigma_mode: str = default("perception.phi.sigma")
    gaussian: str = default("perception.phi.gaussian")
    region_level: float = default("perception.phi.region_level")
    peak_tie: float = default("perception.phi.peak_tie")
    phi_variant: str = default("perception.phi.variant")
    weights: Weights = field(default_factory=Weights)

    def phi_config(self) -> PhiConfig:
        """These settings as the ``skills.perception.phi.PhiConfig`` of ``evaluate_phi``."""
        from skills.perception.phi import PhiConfig

        lambda_f, lambda_d, lambda_v = self.phi_weights
        return PhiConfig(lambda_f=lambda_f, lambda_d=lambda_d, lambda_v=lambda_v, threshold=self.phi_threshold,
                         sigma_mode=self.sigma_mode, gaussian=self.gaussian,  # type: ignore[arg-type]
                         region_level=self.region_level, peak_tie=self.peak_tie,
                         variant=self.phi_variant)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Limits:
    """When a run gives up: after ``max_operations`` pushes + lifts, ``max_failed_lifts_same_object``
    failed lifts in a row on one object, or ``max_sim_seconds`` of simulated time (s).
    ``max_pushes_before_lift``: pushes in a row after which the cell lifts whatever Φ says (None: no
    limit; the paper-sim protocol never lifts and ignores it)."""

    max_operations: int = default("limits.max_operations")
    max_failed_lifts_same_object: int = default("limits.max_failed_lifts_same_object")
    max_sim_seconds: float = default("limits.max_sim_seconds")
    max_pushes_before_lift: int | None = default("limits.max_pushes_before_lift")


@dataclass(frozen=True)
class Goal:
    """What done means when it is not "every object in its bin": ``objects`` objects sorted (None: all
    of them), counting only objects of ``classes`` (None: every class)."""

    objects: int | None = None
    classes: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Sensor:
    """The depth camera's model (``cell.camera.sensor``): ``kind`` (one of :data:`CAMERA_SENSORS`),
    parameters changed by name (``overrides``), and the error of its calibrated pose: the real camera
    is off by ``pose_error_mm`` (mm) and ``pose_error_deg`` (deg)."""

    kind: str = default("cell.camera.sensor")
    overrides: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    pose_error_mm: float = default("cell.camera.pose_error.mm")
    pose_error_deg: float = default("cell.camera.pose_error.deg")


@dataclass(frozen=True)
class Backend:
    """Where the cell runs (``backend.kind``, one of :data:`BACKENDS`) and the backend's own ``settings``."""

    kind: str = default("backend.kind")
    settings: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))


@dataclass(frozen=True)
class Scenario:
    """A validated scenario file.

    Attributes:
        source: the file it was read from (as given).
        seed: the default seed of the random drop and the run.
        tree: a built-in or installed tree's name, or "module:function" (see :mod:`cell.registry`).
        cell: table workspace, bins and camera mount.
        objects: the explicit objects; ``random_drop`` the random ones, or None.
        sort: the bin each object class goes to (only the classes the scene can hold, or all with a default).
        perception: the affordance model, Φ's settings, and weight files (``perception.weights``).
        policy, protocol: see :data:`POLICIES` and :data:`PROTOCOLS`.
        goal: what done means, or None for "every object in its bin".
        sensor: the camera's noise model and pose error; ``backend``: where the cell runs.
        supply: the ``supply:`` section's values (continuous work, ``cell.line.supply``), or None.
        folder: the folder of the file (relative weight paths and tree modules are looked up there).
    """

    source: str
    name: str
    description: str
    seed: int
    tree: str
    cell: CellLayout
    objects: tuple[ObjectSpec, ...]
    random_drop: RandomDrop | None
    sort: Mapping[str, str]
    perception: Perception = field(default_factory=Perception)
    policy: str = default("policy")
    protocol: str = default("protocol")
    limits: Limits = field(default_factory=Limits)
    goal: Goal | None = None
    sensor: Sensor = field(default_factory=Sensor)
    backend: Backend = field(default_factory=Backend)
    folder: Path = field(default_factory=Path)
    supply: Mapping[str, Any] | None = None

    @property
    def object_count(self) -> int:
        """How many objects the scene starts with."""
        return len(self.objects) + (self.random_drop.count if self.random_drop else 0)

    def layout(self) -> CellLayout:
        """The cell layout to build (``robots.pybullet.build_sim_cell(scenario.layout(), ...)``)."""
        return self.cell

    def object_specs(self, seed: int | None = None) -> list[ObjectSpec]:
        """The explicit objects, then the random drop from ``numpy.random.default_rng(seed)``
        (default: the scenario's seed), each drop raised clear of the objects before it."""
        placed = list(self.objects)
        drop = self.random_drop
        if drop is None:
            return placed
        rng = np.random.default_rng(self.seed if seed is None else seed)
        dropped = random_objects(rng, drop.count, drop.area_center, drop.area_size, drop.shapes, drop.classes,
                                 drop.size_range, drop.drop_height, drop.prefix)
        return raise_clear(placed, dropped)


#: The smallest decision resolution, (width, height) px: the push patch (0.155 m) spans about 32 px
#: there at the default mount, one pixel per cell of the 32 x 32 patch.
MIN_RESOLUTION = (160, 120)


def parse_resolution(text: str) -> tuple[int, int]:
    """``"WIDTHxHEIGHT"`` (e.g. ``"320x240"``) as (width, height) px; ValueError saying what is wrong."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(part.strip().isdigit() for part in parts):
        raise ValueError(f"resolution {text!r}: give WIDTHxHEIGHT in pixels, e.g. 320x240")
    return int(parts[0]), int(parts[1])


def at_resolution(scenario: Scenario, resolution: tuple[int, int]) -> Scenario:
    """``scenario`` with its camera rendering ``resolution`` = (width, height) px: the resolution
    the cell decides at (map, Φ, lift point, push patch; their sizes are in metres).  The aspect
    ratio must be the scenario camera's, since the field of view is vertical and another ratio would
    see another part of the table; at least :data:`MIN_RESOLUTION`.  ScenarioError otherwise."""
    width, height = (int(v) for v in resolution)
    camera = scenario.cell.camera
    if width < MIN_RESOLUTION[0] or height < MIN_RESOLUTION[1]:
        raise ScenarioError(scenario.source, [f"decision resolution {width}x{height} is below the smallest, "
                                              f"{MIN_RESOLUTION[0]}x{MIN_RESOLUTION[1]}"])
    if width * camera.height_px != height * camera.width:
        raise ScenarioError(scenario.source, [f"decision resolution {width}x{height} has another aspect ratio "
                                              f"than cell.camera's {camera.width}x{camera.height_px}"])
    return replace(scenario, cell=replace(scenario.cell, camera=replace(camera, width=width, height_px=height)))


def load_scenario(path: str | Path, allow_import: bool | None = None) -> Scenario:
    """Read and validate a scenario file; raises :class:`ScenarioError` naming every problem.
    ``allow_import``: whether a "module:function" tree is accepted (default
    :func:`cell.registry.imports_allowed`); it is not imported here either way."""
    return parse_scenario(read_yaml(path), str(path), Path(path).parent, allow_import)


def parse_scenario(data: Any, source: str = "<scenario>", folder: str | Path | None = None,
                   allow_import: bool | None = None) -> Scenario:
    """Validate the parsed YAML ``data`` of a scenario (``source`` names it in errors; relative paths
    are relative to ``folder``, default the working directory)."""
    problems: list[str] = []
    folder = Path(folder) if folder is not None else Path()
    top = Node(problems, data, "", context={"folder": folder})
    if not top.ok:
        raise ScenarioError(source, problems)
    head = top.values("name", "description", "seed", "tree")
    if head["tree"] is not None:
        _check_tree(top, head["tree"], folder, allow_import)
    cell_node = top.section("cell")
    workspace = _read_workspace(cell_node.section("workspace"))
    camera_node = cell_node.section("camera")
    sensor = _read_sensor(camera_node)
    camera = _read_camera(camera_node, workspace, sensor)
    bins = _read_bins(cell_node, workspace)
    cell = None if None in (workspace, camera, bins) else replace(workspace, camera=camera, bins=bins)
    objects = _read_objects(top, workspace)
    drop = _read_random_drop(top, workspace, objects)
    if objects == [] and not top.has("random_objects"):
        top.problem(None, "no objects: give 'objects' and/or 'random_objects'")
    sort = _read_sort(top, bins, objects, drop)
    scenario = Scenario(
        source=source, cell=cell, objects=tuple(objects or ()), random_drop=drop, sort=sort,
        perception=_read_perception(top.section("perception")), **top.values("policy", "protocol"),
        limits=_read_limits(top.section("limits")),
        goal=_read_goal(top, objects, drop), sensor=sensor,
        backend=Backend(**top.section("backend").values()), folder=folder, **head,
        supply=top.section("supply").values() if top.has("supply") else None,
    )
    if problems:
        raise ScenarioError(source, problems)
    return scenario


# -- sections: the checks that relate keys ------------------------------------------------------------------------


def _check_tree(top: Node, tree: str, folder: Path, allow_import: bool | None) -> None:
    if tree in registry.BUILTIN_TREES or tree in registry.installed_trees():
        return
    if ":" not in tree:
        top.problem("tree", f"unknown tree {shown(tree)}{suggest(tree, registry.tree_names())}; or give "
                            "'module:function'")
        return
    module, _, function = tree.partition(":")
    if not module or not function:
        top.problem("tree", f"{shown(tree)} is not of the form 'module:function'")
    elif not (registry.imports_allowed() if allow_import is None else allow_import):
        top.problem("tree", f"{shown(tree)} names a module to import, which runs its code; {registry.HOW_TO_ALLOW}")
    else:
        registry.note_tree_folder(tree, folder.resolve())


def _metres(value: float, decimals: int = 3) -> str:
    """A length for a message: fixed decimals, or 3 significant digits when it is absurdly large."""
    return f"{value:.{decimals}f}" if abs(value) < 1000 else f"{value:.3g}"


def _out_of_reach(point: tuple[float, ...], what: str = "") -> str | None:
    """The reason a point (x, y) on the table is out of the arm's reach, or None."""
    distance = math.hypot(point[0], point[1])
    if distance <= ARM_REACH:
        return None
    return f"{what}{_metres(distance, 2)} m from the robot base, out of the arm's reach ({ARM_REACH} m from the base)"


def _read_workspace(node: Node) -> CellLayout | None:
    """The workspace (in a layout with the default bins and camera), or None if unusable."""
    center, size = node.get("center"), node.get("size")
    if center is None or size is None:
        return None
    far_corner = (abs(center[0]) + size[0] / 2, abs(center[1]) + size[1] / 2)
    if reason := _out_of_reach(far_corner, "its far corner is "):
        node.problem(None, reason)
    return CellLayout(workspace_center=center, workspace_size=size)


def _read_camera(camera: Node, workspace: CellLayout | None, sensor: Sensor) -> CameraMount | None:
    read = camera.values("width", "height", "fov_y_deg", "mount_height", "depth_noise", "missing_depth", "target")
    if workspace is None or None in [v for k, v in read.items() if k != "target" or camera.has("target")]:
        return None
    if None in (sensor.kind, sensor.overrides, sensor.pose_error_mm, sensor.pose_error_deg):
        return None
    center = workspace.workspace_center
    try:
        mount = CameraMount(width=read["width"], height_px=read["height"], fov_y=read["fov_y_deg"],
                            height=read["mount_height"], depth_noise=read["depth_noise"],
                            missing_depth=read["missing_depth"], target=read["target"] or center,
                            sensor=sensor.kind, sensor_overrides=dict(sensor.overrides),
                            pose_error_mm=sensor.pose_error_mm, pose_error_deg=sensor.pose_error_deg)
    except ValueError as exc:  # a preset's parameter the model does not know, or a value it refuses
        camera.problem("sensor_overrides", clipped(str(exc)))
        return None
    size = workspace.workspace_size
    # image rows run along world x, columns along world y (CameraMount.world_T_camera)
    half_x = mount.height * math.tan(math.radians(mount.fov_y) / 2)
    half_y = half_x * mount.width / mount.height_px
    for axis, half in ((0, half_x), (1, half_y)):
        if abs(center[axis] - mount.target[axis]) + size[axis] / 2 > half + 1e-9:
            camera.problem(None, f"the image sees {'xy'[axis]} in [{_metres(mount.target[axis] - half)}, "
                                 f"{_metres(mount.target[axis] + half)}] m of the table, not the whole workspace; "
                                 "raise mount_height, widen fov_y_deg or move target")
            return None
    return mount


def _read_sensor(camera: Node) -> Sensor:
    pose = camera.section("pose_error").values()
    return Sensor(kind=camera.get("sensor"), overrides=camera.get("sensor_overrides"),
                  pose_error_mm=pose["mm"], pose_error_deg=pose["deg"])


def _read_bins(cell: Node, workspace: CellLayout | None) -> tuple[Bin, ...] | None:
    entries = cell.items("bins")
    if entries is None:
        return CellLayout().bins
    if not entries:
        cell.problem("bins", "needs at least one bin")
        return None
    bins: list[tuple[Node, Bin]] = []
    for entry in entries:
        b = Bin(**entry.values())
        if None in asdict(b).values():
            continue
        if reason := _out_of_reach(b.center, "is "):
            entry.problem("center", reason)
        if workspace and rectangles_overlap(b.center, b.size, workspace.workspace_center, workspace.workspace_size):
            entry.problem(None, "overlaps the workspace")
        for other_entry, other in bins:
            if other.name == b.name:
                entry.problem("name", f"bin {shown(b.name)} is also {other_entry.label}")
            elif rectangles_overlap(b.center, b.size, other.center, other.size):
                entry.problem(None, f"overlaps {other_entry.label}")
        bins.append((entry, b))
    return tuple(b for _, b in bins) if len(bins) == len(entries) else None


def _read_objects(top: Node, workspace: CellLayout | None) -> list[ObjectSpec] | None:
    entries = top.items("objects")
    if entries is None:
        return []
    read: list[ObjectSpec] = []
    first: dict[str, Node] = {}
    for entry in entries:
        name = entry.node.get("name")
        if isinstance(name, str) and name in first:
            entry.problem("name", f"object {shown(name)} is also {first[name].label}")
        elif isinstance(name, str):
            first[name] = entry
        obj = _read_object(entry)
        if obj is None:
            continue
        if workspace is not None:
            outline = footprint(obj)
            low, high = workspace.workspace_bounds()
            if np.any(outline < low - 1e-9) or np.any(outline > high + 1e-9):
                entry.problem("position", f"the object reaches outside the workspace x [{_metres(low[0])}, "
                                          f"{_metres(high[0])}], y [{_metres(low[1])}, {_metres(high[1])}] m")
        for other in read:
            if starts_inside(obj, other):
                entry.problem(None, f"starts inside object {shown(other.name)}; move one, or give a z to rest it "
                                    "on top")
        read.append(obj)
    return read if len(read) == len(entries) else None


def _read_object(entry: Node) -> ObjectSpec | None:
    value = entry.values("name", "shape", "class", "size", "position", "mass", "friction")
    shape, size, position = value["shape"], value["size"], value["position"]
    if shape == "cylinder" and size is not None and not math.isclose(size[0], size[1], abs_tol=1e-9):
        size = entry.fail("size", f"a cylinder's size is [diameter, diameter, height], got {list(size)}")
    if position is not None:
        z = position[2] if len(position) == 3 else None
        if reason := _out_of_reach(position, f"[{position[0]:g}, {position[1]:g}] is "):
            position = entry.fail("position", reason)
        elif z is not None and z < 0:
            position = entry.fail("position", f"z {z:g} is below the table top (z = 0)")
        elif z is not None and z > ARM_REACH:
            position = entry.fail("position", f"z {z:g} m is above the arm's reach ({ARM_REACH} m)")
    if entry.has("yaw_deg") and entry.has("rpy_deg"):
        entry.problem(None, "give yaw_deg or rpy_deg, not both")
    if entry.has("rpy_deg"):
        rpy_deg = entry.get("rpy_deg")
    else:
        yaw_deg = entry.get("yaw_deg")
        rpy_deg = None if yaw_deg is None else (0.0, 0.0, yaw_deg)
    read = dict(
        name=value["name"], shape=shape, size=size, cls=value["class"],
        position=position if position is None or len(position) == 3 else (*position, None),
        rpy=None if rpy_deg is None else tuple(math.radians(a) for a in rpy_deg),
        mass=value["mass"], friction=value["friction"],
    )
    return None if None in read.values() else ObjectSpec(**read)


def _read_random_drop(top: Node, workspace: CellLayout | None, objects: list[ObjectSpec] | None) -> RandomDrop | None:
    if not top.has("random_objects"):
        return None
    node = top.section("random_objects")
    area = node.section("area")
    value = node.values("count", "shapes", "classes", "size", "drop_height", "prefix")
    default_center = workspace.workspace_center if workspace else None
    default_size = tuple(s - 2 * RANDOM_AREA_MARGIN for s in workspace.workspace_size) if workspace else None
    drop = RandomDrop(
        count=value["count"], shapes=value["shapes"], classes=value["classes"], size_range=value["size"],
        area_center=area.get("center", default_center), area_size=area.get("size", default_size),
        drop_height=value["drop_height"], prefix=value["prefix"],
    )
    if None in asdict(drop).values() or workspace is None:
        return None
    low, high = workspace.workspace_bounds()
    center, half = np.asarray(drop.area_center), np.asarray(drop.area_size) / 2
    if np.any(center - half < low - 1e-9) or np.any(center + half > high + 1e-9):
        area.problem(None, "reaches outside the workspace")
    taken = {obj.name for obj in objects or ()} & set(drop.names())
    if taken:
        clash = clipped(", ".join(sorted(taken)))
        node.problem("prefix", f"the random objects' names clash with objects named {clash}")
    return drop


def _read_sort(top: Node, bins: tuple[Bin, ...] | None, objects: list[ObjectSpec] | None,
               drop: RandomDrop | None) -> Mapping[str, str]:
    if bins is None:  # the bins are unknown: nothing to check the rules against
        top.section("sort")  # still report unknown keys
        return MappingProxyType({})
    node = top.section("sort")
    node.context["bins"] = tuple(b.name for b in bins)
    rules = {key: node.get(key) for key in node.node if key in (*CLASSES, "default")}
    default_bin = rules.pop("default", None)
    if top.has("sort") and node.ok and "default" not in node.node:
        users: dict[str, list[str]] = {}
        for obj in objects or ():
            users.setdefault(obj.cls, []).append(shown(obj.name))
        for cls in drop.classes if drop else ():
            users.setdefault(cls, []).append(f"random_objects ({drop.prefix}*)")
        for cls, names in users.items():
            if cls not in node.node:
                node.problem(None, f"no bin for class {cls!r} (used by {clipped(', '.join(names))}); "
                                   f"add '{cls}: <bin>' or 'default: <bin>'")
    targets = {cls: rules.get(cls, default_bin) for cls in CLASSES}
    return MappingProxyType({cls: target for cls, target in targets.items() if target is not None})


def _read_perception(node: Node) -> Perception:
    phi = node.section("phi")
    read = phi.values()
    weights = read["weights"]
    if weights is not None and not math.isclose(sum(weights), 1.0, abs_tol=1e-6):
        weights = phi.fail("weights", f"(λ_f, λ_d, λ_v) must sum to 1, got {' + '.join(f'{w:g}' for w in weights)}"
                                      f" = {sum(weights):g}")
    return Perception(
        affordance=node.get("affordance"), phi_weights=weights, phi_threshold=read["threshold"],
        sigma_mode=read["sigma"], gaussian=read["gaussian"], region_level=read["region_level"],
        peak_tie=read["peak_tie"], phi_variant=read["variant"],
        weights=Weights(**node.section("weights").values()),
    )


def _read_limits(node: Node) -> Limits:
    read = node.values()
    read["max_pushes_before_lift"] = read["max_pushes_before_lift"] or None
    return Limits(**read)


def _read_goal(top: Node, objects: list[ObjectSpec] | None, drop: RandomDrop | None) -> Goal | None:
    if not top.has("goal"):
        return None
    node = top.section("goal")
    if not node.ok:
        return None
    read = node.values()
    if not node.node:
        node.problem(None, "give objects and/or classes (or leave goal out: every object sorted)")
    goal = Goal(**read)
    if objects is None:  # the objects are unknown: nothing to check the goal against
        return goal
    classes, wanted = read["classes"], read["objects"]
    if classes is not None:
        held = {o.cls for o in objects} | set(drop.classes if drop else ())
        missing = [c for c in classes if c not in held]
        if missing:
            node.problem("classes", f"the scene holds no {', '.join(missing)} object")
    if wanted is not None:
        most = sum(1 for o in objects if classes is None or o.cls in classes)
        if drop is not None and (classes is None or set(classes) & set(drop.classes)):
            most += drop.count
        if wanted > most:
            which = f"of class {', '.join(classes)} " if classes else ""
            node.problem("objects", f"{wanted} objects {which}to sort, but the scene starts with at most {most}")
    return goal
