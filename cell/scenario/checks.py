"""The scenario rules that relate several keys, each reported against the key it is about.

Each key's own type, range and default come from its declaration (:mod:`cell.scenario.sections`);
these are the rules no single key can state: the workspace within the arm's reach, the camera's
image covering the workspace, bins apart from the workspace and each other, objects inside the
workspace and not inside each other, the random drop's area and names, a bin for every class the
scene can hold, a goal the scene can reach.  Each turns sections into what the cell runs on
(:class:`robots.layout.CellLayout`, :class:`robots.objects.ObjectSpec`), or None where a problem
leaves nothing usable.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from behaviours.goal import Goal
from cell import registry
from cell.errors import clipped, shown
from cell.scenario.sections import (
    ARM_REACH,
    CLASSES,
    RANDOM_AREA_MARGIN,
    BinSection,
    CameraSection,
    ObjectSection,
    RandomObjectsSection,
)
from cell.settings import Node, suggest
from robots.layout import Bin, CameraMount, CellLayout
from robots.objects import MODEL, SHAPES, ObjectSpec, footprint, model_object, rectangles_overlap, starts_inside
from robots.objects.meshes import MeshError


def metres(value: float, decimals: int = 3) -> str:
    """A length for a message: fixed decimals, or 3 significant digits when it is absurdly large."""
    return f"{value:.{decimals}f}" if abs(value) < 1000 else f"{value:.3g}"


def out_of_reach(point: tuple[float, ...], what: str = "") -> str | None:
    """The reason a point (x, y) on the table is out of the arm's reach, or None."""
    distance = math.hypot(point[0], point[1])
    if distance <= ARM_REACH:
        return None
    return f"{what}{metres(distance, 2)} m from the robot base, out of the arm's reach ({ARM_REACH} m from the base)"


def check_tree(top: Node, tree: str, folder: Path, allow_import: bool | None) -> None:
    """A tree the cell can build: a built-in or installed name, or an allowed "module:function"
    (remembered with the scenario's folder, where its module is looked for; never imported here)."""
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


def workspace(node: Node, center: tuple[float, float] | None, size: tuple[float, float] | None
              ) -> CellLayout | None:
    """The workspace (in a layout with the default bins and camera), or None if unusable."""
    if center is None or size is None:
        return None
    far_corner = (abs(center[0]) + size[0] / 2, abs(center[1]) + size[1] / 2)
    if reason := out_of_reach(far_corner, "its far corner is "):
        node.problem(None, reason)
    return CellLayout(workspace_center=center, workspace_size=size)


def camera_mount(node: Node, camera: CameraSection, layout: CellLayout | None) -> CameraMount | None:
    """The camera mount, checked to see the whole workspace; None if unusable."""
    values = (camera.width, camera.height, camera.fov_y_deg, camera.mount_height, camera.depth_noise,
              camera.missing_depth, camera.sensor, camera.sensor_overrides, camera.pose_error.mm,
              camera.pose_error.deg)
    if layout is None or None in values or (camera.target is None and node.has("target")):
        return None
    center = layout.workspace_center
    try:
        mount = CameraMount(width=camera.width, height_px=camera.height, fov_y=camera.fov_y_deg,
                            height=camera.mount_height, depth_noise=camera.depth_noise,
                            missing_depth=camera.missing_depth, target=camera.target or center, sensor=camera.sensor,
                            sensor_overrides=dict(camera.sensor_overrides), pose_error_mm=camera.pose_error.mm,
                            pose_error_deg=camera.pose_error.deg)
    except ValueError as exc:  # a preset's parameter the model does not know, or a value it refuses
        node.problem("sensor_overrides", clipped(str(exc)))
        return None
    size = layout.workspace_size
    # image rows run along world x, columns along world y (CameraMount.world_T_camera)
    half_x = mount.height * math.tan(math.radians(mount.fov_y) / 2)
    half_y = half_x * mount.width / mount.height_px
    for axis, half in ((0, half_x), (1, half_y)):
        if abs(center[axis] - mount.target[axis]) + size[axis] / 2 > half + 1e-9:
            node.problem(None, f"the image sees {'xy'[axis]} in [{metres(mount.target[axis] - half)}, "
                               f"{metres(mount.target[axis] + half)}] m of the table, not the whole workspace; "
                               "raise mount_height, widen fov_y_deg or move target")
            return None
    return mount


def bins(cell: Node, sections: tuple[BinSection, ...] | None, layout: CellLayout | None) -> tuple[Bin, ...] | None:
    """The bins (the default ones when none are given), reachable, apart from the workspace and each other."""
    entries = cell.children.get("bins")
    if entries is None:
        return CellLayout().bins
    if not entries:
        cell.problem("bins", "needs at least one bin")
        return None
    found: list[tuple[Node, Bin]] = []
    for entry, section in zip(entries, sections, strict=True):
        if None in (section.name, section.center, section.size, section.wall_height):
            continue
        b = section.bin()
        if reason := out_of_reach(b.center, "is "):
            entry.problem("center", reason)
        if layout and rectangles_overlap(b.center, b.size, layout.workspace_center, layout.workspace_size):
            entry.problem(None, "overlaps the workspace")
        for other_entry, other in found:
            if other.name == b.name:
                entry.problem("name", f"bin {shown(b.name)} is also {other_entry.label}")
            elif rectangles_overlap(b.center, b.size, other.center, other.size):
                entry.problem(None, f"overlaps {other_entry.label}")
        found.append((entry, b))
    return tuple(b for _, b in found) if len(found) == len(entries) else None


def objects(top: Node, sections: tuple[ObjectSection, ...] | None, layout: CellLayout | None
            ) -> list[ObjectSpec] | None:
    """The explicit objects: unique names, inside the workspace, not inside each other; None if any is unusable."""
    entries = top.children.get("objects")
    if entries is None:
        return []
    read: list[ObjectSpec] = []
    first: dict[str, Node] = {}
    for entry, section in zip(entries, sections, strict=True):
        name = entry.node.get("name")
        if isinstance(name, str) and name in first:
            entry.problem("name", f"object {shown(name)} is also {first[name].label}")
        elif isinstance(name, str):
            first[name] = entry
        obj = object_spec(entry, section)
        if obj is None:
            continue
        if layout is not None:
            outline = footprint(obj)
            low, high = layout.workspace_bounds()
            span = outline.max(axis=0) - outline.min(axis=0)
            if obj.shape == MODEL and np.any(span > np.asarray(layout.workspace_size)):
                entry.problem("model", f"{shown(obj.model)} is {metres(span[0])} x {metres(span[1])} m on the "
                                       f"table, larger than the workspace ({metres(layout.workspace_size[0])} x "
                                       f"{metres(layout.workspace_size[1])} m); give a smaller scale")
                continue
            if np.any(outline < low - 1e-9) or np.any(outline > high + 1e-9):
                entry.problem("position", f"the object reaches outside the workspace x [{metres(low[0])}, "
                                          f"{metres(high[0])}], y [{metres(low[1])}, {metres(high[1])}] m")
        for other in read:
            if starts_inside(obj, other):
                entry.problem(None, f"starts inside object {shown(other.name)}; move one, or give a z to rest it "
                                    "on top")
        read.append(obj)
    return read if len(read) == len(entries) else None


def object_spec(entry: Node, section: ObjectSection) -> ObjectSpec | None:
    """One object's description, or None if a key of it is unusable."""
    shape, size, position = section.shape, section.size, section.position
    if shape != MODEL and not entry.has("size"):
        entry.problem("size", "missing (required)")
    for key in ("model", "scale"):
        if shape in SHAPES and entry.has(key):
            entry.problem(key, f"only a model has a {key} (shape: model)")
    if shape == MODEL and entry.has("size"):
        entry.problem("size", "a model's size comes from its mesh; give a scale instead")
    if shape == "cylinder" and size is not None and not math.isclose(size[0], size[1], abs_tol=1e-9):
        size = entry.fail("size", f"a cylinder's size is [diameter, diameter, height], got {list(size)}")
    if position is not None:
        z = position[2] if len(position) == 3 else None
        if reason := out_of_reach(position, f"[{position[0]:g}, {position[1]:g}] is "):
            position = entry.fail("position", reason)
        elif z is not None and z < 0:
            position = entry.fail("position", f"z {z:g} is below the table top (z = 0)")
        elif z is not None and z > ARM_REACH:
            position = entry.fail("position", f"z {z:g} m is above the arm's reach ({ARM_REACH} m)")
    if entry.has("yaw_deg") and entry.has("rpy_deg"):
        entry.problem(None, "give yaw_deg or rpy_deg, not both")
    rpy_deg = section.rpy_deg if entry.has("rpy_deg") else (
        None if section.yaw_deg is None else (0.0, 0.0, section.yaw_deg))
    read = dict(
        name=section.name, shape=shape, size=size, cls=section.cls,
        position=position if position is None or len(position) == 3 else (*position, None),
        rpy=None if rpy_deg is None else tuple(math.radians(a) for a in rpy_deg),
        mass=section.mass, friction=section.friction,
    )
    if shape == MODEL:
        return model_spec(entry, section, read)
    return None if None in read.values() else ObjectSpec(**read)


def model_spec(entry: Node, section: ObjectSection, read: dict[str, Any]) -> ObjectSpec | None:
    """A ``shape: model`` object: its model read (a usable solid), its mass the model's unless given,
    and a given z (the lowest point's height) turned into the height of its centre of mass."""
    if not entry.has("model"):
        entry.problem("model", "missing (required for shape: model)")
    read.pop("size")
    if section.model is None or section.scale is None or None in read.values():
        return None
    try:
        obj = model_object(read["name"], section.model, read["cls"], (*read["position"][:2], None), read["rpy"],
                           section.scale, read["mass"] if entry.has("mass") else None, read["friction"])
    except (MeshError, ValueError) as error:
        return entry.fail("model", clipped(str(error), 200))
    if read["position"][2] is not None:
        obj = replace(obj, position=(*read["position"][:2], read["position"][2] + obj.rest_height))
    return obj


def random_drop(top: Node, drop: RandomObjectsSection | None, layout: CellLayout | None,
                placed: list[ObjectSpec] | None) -> RandomObjectsSection | None:
    """The random drop with its area worked out (default: the workspace less a margin), inside the
    workspace, its names clear of the explicit objects'; None if absent or unusable."""
    if drop is None:
        return None
    node = top.children["random_objects"]
    area_node = node.children["area"]
    if layout is None:
        return None
    center = drop.area.center if drop.area.center is not None else (
        None if area_node.has("center") else layout.workspace_center)
    size = drop.area.size if drop.area.size is not None else (
        None if area_node.has("size") else tuple(s - 2 * RANDOM_AREA_MARGIN for s in layout.workspace_size))
    drop = replace(drop, area=replace(drop.area, center=center, size=size), models=drop.models or ())
    if None in (drop.count, drop.shapes, drop.classes, drop.size, center, size, drop.drop_height, drop.prefix) or (
            node.has("models") and not drop.models):
        return None
    low, high = layout.workspace_bounds()
    middle, half = np.asarray(center), np.asarray(size) / 2
    if np.any(middle - half < low - 1e-9) or np.any(middle + half > high + 1e-9):
        area_node.problem(None, "reaches outside the workspace")
    taken = {obj.name for obj in placed or ()} & set(drop.names())
    if taken:
        clash = clipped(", ".join(sorted(taken)))
        node.problem("prefix", f"the random objects' names clash with objects named {clash}")
    return drop


def sort_rule(top: Node, rules: Any, layout_bins: tuple[Bin, ...] | None, placed: list[ObjectSpec] | None,
              drop: RandomObjectsSection | None) -> MappingProxyType:
    """class -> bin for every class (those without a rule take ``default``); every class the scene can
    hold needs one."""
    node = top.children["sort"]
    if layout_bins is None or rules is None:  # the bins are unknown: nothing to check the rules against
        return MappingProxyType({})
    default_bin = rules.default
    if node.ok and "default" not in node.node:
        users: dict[str, list[str]] = {}
        for obj in placed or ():
            users.setdefault(obj.cls, []).append(shown(obj.name))
        for cls in drop.classes if drop else ():
            users.setdefault(cls, []).append(f"random_objects ({drop.prefix}*)")
        for cls, names in users.items():
            if cls not in node.node:
                node.problem(None, f"no bin for class {cls!r} (used by {clipped(', '.join(names))}); "
                                   f"add '{cls}: <bin>' or 'default: <bin>'")
    targets = {cls: getattr(rules, cls) or default_bin for cls in CLASSES}
    return MappingProxyType({cls: target for cls, target in targets.items() if target is not None})


def goal(top: Node, section: Any, placed: list[ObjectSpec] | None, drop: RandomObjectsSection | None) -> Goal | None:
    """The goal, checked against what the scene can hold."""
    if section is None:
        return None
    node = top.children["goal"]
    if not node.ok or not node.node:
        return None
    wanted_goal = section.goal()
    if placed is None:  # the objects are unknown: nothing to check the goal against
        return wanted_goal
    classes, wanted = section.classes, section.objects
    if classes is not None:
        held = {o.cls for o in placed} | set(drop.classes if drop else ())
        missing = [c for c in classes if c not in held]
        if missing:
            node.problem("classes", f"the scene holds no {', '.join(missing)} object")
    if wanted is not None:
        most = sum(1 for o in placed if classes is None or o.cls in classes)
        if drop is not None and (classes is None or set(classes) & set(drop.classes)):
            most += drop.count
        if wanted > most:
            which = f"of class {', '.join(classes)} " if classes else ""
            node.problem("objects", f"{wanted} objects {which}to sort, but the scene starts with at most {most}")
    return wanted_goal
