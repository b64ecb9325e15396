"""Scenario files: one YAML file says which cell, which objects on its table, and how to run it.

Format (every key but ``name``, ``tree`` and ``sort`` is optional; the key table of the
documentation is generated from the declarations of :mod:`cell.scenario.sections`, the one place
each key is declared; lengths in metres, angles in degrees)::

    name: demo                        # required
    seed: 0                           # seeds the random drop and the run (CLI --seed overrides)
    tree: active_pick_and_sort        # required: a built-in or installed tree, or "module:function"
    cell:
      workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}   # all of it within 0.85 m of the base
      camera: {width: 640, height: 480, fov_y_deg: 45, mount_height: 0.70, sensor: ideal}
      bins: [{name: left, center: [0.25, 0.42]}, {name: right, center: [0.25, -0.42]}]
    objects:
      - {name: a, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.50, 0.00]}
      - {name: m, shape: model, model: "everyday:mugs:3", class: blue, position: [0.6, 0.1]}  # or a URDF/OBJ/STL
    random_objects: {count: 4}        # dropped at random from the run's seed, after the explicit ones
                                      # ({count: 4, models: "everyday:test"}: models of a split)
    sort: {red: left, blue: right, default: left}   # required: class -> bin
    perception: {affordance: analytic, weights: {policy: my_dqn.pt}, phi: {threshold: 0.85}}
    policy: dqn
    protocol: pick-and-sort
    goal: {objects: 3, classes: [blue, green]}      # what done means (default: every object sorted)
    limits: {max_operations: 60}
    backend: {kind: sim, settings: {...}}           # the backend's own settings (cell.backends)
    supply: {tote: 8, when: low, bin_capacity: 16}  # continuous work on a line (pickcell serve, cell.line)

:func:`load_scenario` validates a file and returns a frozen :class:`Scenario`, or raises
:class:`~cell.errors.ScenarioError` listing every problem, each as ``file: key.path: reason``; list
items are named by their ``name`` (``objects['a'].size``) where they have one.  The file is read by
:mod:`cell.yaml_safe` (size cap, no anchors or aliases, a key given twice is an error, ``1e-3`` is a
number as in YAML 1.2); validating never imports the module a ``module:function`` tree names (see
:mod:`cell.registry`).

:meth:`Scenario.with_overrides` is how the command line, the evaluation, the environment and the
trainer change a validated scenario (the sensor, the decision resolution, the weight files, the
backend and its settings, the policy, the goal, ...): each value is checked by the same declaration
as in a file, so a bad one is the same one-line problem naming the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from behaviours.goal import Goal
from cell.errors import ScenarioError
from cell.scenario import checks
from cell.scenario.sections import (
    ARM_REACH,
    CLASSES,
    BackendSection,
    CameraSection,
    LimitsSection,
    PerceptionSection,
    RandomObjectsSection,
    ScenarioFile,
    SupplySection,
    WeightFiles,
)
from cell.settings import Node
from cell.yaml_safe import read_yaml
from robots.layout import CellLayout
from robots.objects import ObjectSpec, raise_clear, random_models, random_objects

__all__ = ["ARM_REACH", "CLASSES", "MIN_RESOLUTION", "Scenario", "ScenarioError", "WeightFiles", "load_scenario",
           "parse_resolution", "parse_scenario"]

#: The smallest decision resolution, (width, height) px: the push patch (0.155 m) spans about 32 px
#: there at the default mount, one pixel per cell of the 32 x 32 patch.
MIN_RESOLUTION = (160, 120)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario file.

    Attributes:
        source: the file it was read from (as given).
        name, description: for reports and people.
        seed: the default seed of the random drop and the run.
        tree: a built-in or installed tree's name, or "module:function" (see :mod:`cell.registry`).
        cell: table workspace, bins and camera mount (the camera's noise model and pose error included).
        objects: the explicit objects; ``random_drop`` the random ones (its area worked out), or None.
        sort: the bin each object class goes to (only the classes the scene can hold, or all with a default).
        perception: the affordance model, Φ's settings, and weight files (``perception.weights``).
        policy, protocol: see :data:`cell.registry.POLICIES` and :data:`cell.registry.PROTOCOLS`.
        limits: when a run gives up.
        goal: what done means, or None for "every object in its bin".
        backend: where the cell runs: the backend's name and its declared settings.
        supply: the ``supply:`` section (continuous work on a line, :mod:`cell.line.supply`), or None.
        folder: the folder of the file (relative weight paths and tree modules are looked up there).
    """

    source: str
    name: str
    description: str
    seed: int
    tree: str
    cell: CellLayout
    objects: tuple[ObjectSpec, ...]
    random_drop: RandomObjectsSection | None
    sort: Mapping[str, str]
    perception: PerceptionSection = field(default_factory=PerceptionSection)
    policy: str = "dqn"
    protocol: str = "pick-and-sort"
    limits: LimitsSection = field(default_factory=LimitsSection)
    goal: Goal | None = None
    backend: BackendSection = field(default_factory=BackendSection)
    folder: Path = field(default_factory=Path)
    supply: SupplySection | None = None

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
        if drop.models:
            dropped = random_models(rng, drop.count, drop.area.center, drop.area.size, drop.models, drop.classes,
                                    drop.drop_height, drop.prefix)
        else:
            dropped = random_objects(rng, drop.count, drop.area.center, drop.area.size, drop.shapes, drop.classes,
                                     drop.size, drop.drop_height, drop.prefix)
        return raise_clear(placed, dropped)

    def with_overrides(self, *, seed: int | None = None, tree: str | None = None, policy: str | None = None,
                       affordance: str | None = None, protocol: str | None = None, sensor: str | None = None,
                       resolution: tuple[int, int] | None = None, weights: WeightFiles | None = None,
                       goal: Goal | Mapping | None = None, backend: str | None = None,
                       backend_settings: Mapping[str, Any] | None = None, allow_import: bool | None = None
                       ) -> Scenario:
        """This scenario with the given values instead of the file's (None: the file's), each checked
        by the key's declaration as in a file; :class:`~cell.errors.ScenarioError` naming the key
        otherwise.

        Args:
            seed, tree, policy, protocol: the top-level keys of the same names.
            affordance: ``perception.affordance``.
            sensor: ``cell.camera.sensor``.
            resolution: (width, height) px the camera renders and the cell decides at (map, Φ, lift
                point, push patch; their sizes are in metres): the aspect ratio must be the file
                camera's (the field of view is vertical, another ratio would see another part of the
                table), at least :data:`MIN_RESOLUTION`.
            weights: weight files (``perception.weights``; its None fields keep the file's).
            goal: a :class:`~behaviours.goal.Goal` or a mapping with ``objects`` and/or ``classes``.
            backend: ``backend.kind``; the file's settings are read again as that backend's.
            backend_settings: settings changed key by key (merged into the file's).
            allow_import: whether a "module:function" ``tree`` is accepted (default: the environment's).
        """
        problems: list[str] = []
        context = {"folder": self.folder}
        changes: dict[str, Any] = {}
        top = Node(problems, {k: v for k, v in (("seed", seed), ("tree", tree), ("policy", policy),
                                                ("protocol", protocol)) if v is not None}, ScenarioFile,
                   context=context, partial=True)
        for key, value in (("seed", seed), ("policy", policy), ("protocol", protocol)):
            if value is not None:
                changes[key] = top.get(key)
        if tree is not None:
            changes["tree"] = top.get("tree")
            if changes["tree"] is not None:
                checks.check_tree(top, changes["tree"], self.folder, allow_import)
        perception = self.perception
        if affordance is not None:
            node = Node(problems, {"affordance": affordance}, PerceptionSection, "perception", context)
            perception = replace(perception, affordance=node.get("affordance"))
        if weights is not None:
            given = {k: str(v) for k, v in (("affordance", weights.affordance), ("policy", weights.policy))
                     if v is not None}
            read = Node(problems, given, WeightFiles, "perception.weights", context).read()
            perception = replace(perception, weights=replace(
                perception.weights, **{k: getattr(read, k) for k in given}))
        changes["perception"] = perception
        camera = self.cell.camera
        if sensor is not None:
            node = Node(problems, {"sensor": sensor}, CameraSection, "cell.camera", context)
            if (kind := node.get("sensor")) is not None:
                camera = replace(camera, sensor=kind)
        if resolution is not None:
            camera = self._at_resolution(camera, resolution, problems)
        changes["cell"] = replace(self.cell, camera=camera)
        if goal is not None:
            changes["goal"] = self._goal(goal, problems)
        if backend is not None or backend_settings is not None:
            changes["backend"] = self._backend(backend or self.backend.kind, backend_settings, problems, context)
        if problems:
            raise ScenarioError(self.source, problems)
        return replace(self, **changes)

    @staticmethod
    def _at_resolution(camera: Any, resolution: tuple[int, int], problems: list[str]) -> Any:
        width, height = (int(v) for v in resolution)
        if width < MIN_RESOLUTION[0] or height < MIN_RESOLUTION[1]:
            problems.append(f"decision resolution {width}x{height} is below the smallest, "
                            f"{MIN_RESOLUTION[0]}x{MIN_RESOLUTION[1]}")
        elif width * camera.height_px != height * camera.width:
            problems.append(f"decision resolution {width}x{height} has another aspect ratio than cell.camera's "
                            f"{camera.width}x{camera.height_px}")
        else:
            return replace(camera, width=width, height_px=height)
        return camera

    def _goal(self, goal: Goal | Mapping, problems: list[str]) -> Goal | None:
        value = goal if isinstance(goal, Mapping) else {k: v for k, v in (
            ("objects", goal.objects), ("classes", None if goal.classes is None else list(goal.classes)))
            if v is not None}
        top = Node(problems, {"goal": dict(value)}, ScenarioFile, partial=True)
        section = top.section("goal").read()
        return checks.goal(top, section, list(self.objects), self.random_drop)

    def _backend(self, kind: str, settings: Mapping[str, Any] | None, problems: list[str],
                 context: dict[str, Any]) -> BackendSection:
        given = {**self.backend.given, **dict(settings or {})}
        node = Node(problems, {"kind": kind, "settings": given}, BackendSection, "backend", context)
        read = node.read()
        return replace(read, given=MappingProxyType(given))


def parse_resolution(text: str) -> tuple[int, int]:
    """``"WIDTHxHEIGHT"`` (e.g. ``"320x240"``) as (width, height) px; ValueError saying what is wrong."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(part.strip().isdigit() for part in parts):
        raise ValueError(f"resolution {text!r}: give WIDTHxHEIGHT in pixels, e.g. 320x240")
    return int(parts[0]), int(parts[1])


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
    top = Node(problems, data, ScenarioFile, context={"folder": folder})
    if not top.ok:
        raise ScenarioError(source, problems)
    head = {key: top.get(key) for key in ("name", "description", "seed", "tree")}
    if head["tree"] is not None:
        checks.check_tree(top, head["tree"], folder, allow_import)
    cell_node = top.section("cell")
    cell_section = cell_node.read()
    layout = checks.workspace(cell_node.children["workspace"], cell_section.workspace.center,
                              cell_section.workspace.size)
    camera = checks.camera_mount(cell_node.children["camera"], cell_section.camera, layout)
    bins = checks.bins(cell_node, cell_section.bins, layout)
    cell = None if None in (layout, camera, bins) else replace(layout, camera=camera, bins=bins)
    object_nodes = top.items("objects")
    object_sections = None if object_nodes is None else tuple(node.read() for node in object_nodes)
    placed = checks.objects(top, object_sections, layout)
    drop = checks.random_drop(top, top.section("random_objects").read() if top.has("random_objects") else None,
                              layout, placed)
    if placed == [] and not top.has("random_objects"):
        top.problem(None, "no objects: give 'objects' and/or 'random_objects'")
    sort_node = top.section("sort")
    sort_node.context["bins"] = tuple(b.name for b in bins) if bins is not None else ()
    rules = sort_node.read() if bins is not None else None
    sort = checks.sort_rule(top, rules, bins, placed, drop)
    goal_section = top.section("goal").read() if top.has("goal") else None
    backend = top.section("backend").read()
    given = top.node.get("backend", {}).get("settings", {}) if isinstance(top.node.get("backend"), dict) else {}
    scenario = Scenario(
        source=source, cell=cell, objects=tuple(placed or ()), random_drop=drop, sort=sort,
        perception=top.section("perception").read(), policy=top.get("policy"), protocol=top.get("protocol"),
        limits=top.section("limits").read(), goal=checks.goal(top, goal_section, placed, drop),
        backend=replace(backend, given=MappingProxyType(dict(given) if isinstance(given, dict) else {})),
        folder=folder, supply=top.section("supply").read() if top.has("supply") else None, **head,
    )
    if problems:
        raise ScenarioError(source, problems)
    return scenario
