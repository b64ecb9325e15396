"""Spawning the cell's objects (:mod:`robots.objects`) as PyBullet bodies.

A primitive is a box, cylinder or convex prism shape.  A model is a compound of the convex pieces
of its cached decomposition (:mod:`robots.pybullet.decomposition`; computed here the first time a
model is spawned on this machine) and draws its mesh in its class's colour (any texture or colour of
its file is not used: the cell sorts by colour); its mass is the spec's, its inertia the mesh's
(:mod:`robots.objects.models`), its pose that of its body frame (the centre of mass, the file's axes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from robots.objects import CLASS_COLOURS, MODEL, SHAPES, ObjectSpec, random_objects
from robots.objects.cache import cache_path, content_hash, write_atomically
from robots.objects.meshes import obj_text
from robots.objects.models import ModelGeometry, model_geometry
from robots.pybullet.bullet import pb
from robots.pybullet.decomposition import model_decomposition

__all__ = ["CLASS_COLOURS", "SHAPES", "ObjectSpec", "random_objects", "spawn"]


#: Rolling resistance of every object, m (Bullet: the rolling torque over the normal force).
ROLLING_FRICTION_M = 0.002


def _prism_vertices(size: tuple[float, float, float]) -> list[list[float]]:
    w, length, h = size
    tri = [(-w / 2, -h / 2), (w / 2, -h / 2), (0.0, h / 2)]
    return [[x, y, z] for y in (-length / 2, length / 2) for x, z in tri]


def spawn(spec: ObjectSpec, client: int) -> int:
    """Create the body of ``spec``; returns its PyBullet id."""
    colour = CLASS_COLOURS[spec.cls]
    if spec.shape == MODEL:
        return _spawn_model(spec, colour, client)
    if spec.shape == "box":
        half = [s / 2 for s in spec.size]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=colour, physicsClientId=client)
    elif spec.shape == "cylinder":
        radius, height = spec.size[0] / 2, spec.size[2]
        col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=radius, height=height, physicsClientId=client)
        vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=colour,
                                   physicsClientId=client)
    else:
        vertices = _prism_vertices(spec.size)
        col = pb.createCollisionShape(pb.GEOM_MESH, vertices=vertices, physicsClientId=client)
        indices = [0, 1, 2, 3, 5, 4, 0, 3, 4, 0, 4, 1, 1, 4, 5, 1, 5, 2, 2, 5, 3, 2, 3, 0]
        vis = pb.createVisualShape(pb.GEOM_MESH, vertices=vertices, indices=indices, rgbaColor=colour,
                                   physicsClientId=client)
    z = spec.position[2] if spec.position[2] is not None else spec.rest_height + 0.001
    quat = pb.getQuaternionFromEuler(spec.rpy)
    body = pb.createMultiBody(spec.mass, col, vis, basePosition=[spec.position[0], spec.position[1], z],
                              baseOrientation=quat, physicsClientId=client)
    _set_dynamics(body, spec, client)
    return body


def _set_dynamics(body: int, spec: ObjectSpec, client: int, **inertia: list[float]) -> None:
    # objects at rest sleep (Bullet wakes them on contact): most of the physics cost otherwise.
    # Rolling resistance ~2 mm (cardboard or plastic on a table): with Bullet's default of almost
    # none, a can knocked over by a push rolled 15 cm and more, out of the workspace.
    pb.changeDynamics(body, -1, lateralFriction=spec.friction, rollingFriction=ROLLING_FRICTION_M,
                      spinningFriction=1e-3,
                      activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client, **inertia)


def _spawn_model(spec: ObjectSpec, colour: tuple[float, float, float, float], client: int) -> int:
    geometry = model_geometry(spec.model)
    scale = [spec.scale] * 3
    col = pb.createCollisionShape(pb.GEOM_MESH, fileName=str(model_decomposition(spec.model).path), meshScale=scale,
                                  physicsClientId=client)
    vis = pb.createVisualShape(pb.GEOM_MESH, fileName=str(visual_file(geometry)), meshScale=scale, rgbaColor=colour,
                               physicsClientId=client)
    z = spec.position[2] if spec.position[2] is not None else spec.rest_height + 0.001
    body = pb.createMultiBody(spec.mass, col, vis, basePosition=[spec.position[0], spec.position[1], z],
                              baseOrientation=pb.getQuaternionFromEuler(spec.rpy), physicsClientId=client)
    inertia = geometry.inertia_per_kg * spec.scale**2 * spec.mass
    _set_dynamics(body, spec, client, localInertiaDiagonal=[float(i) for i in inertia])
    return body


def visual_file(geometry: ModelGeometry) -> Path:
    """The model's visual mesh in its body frame as an OBJ of the cache (no material: the class
    colour is the only colour), written the first time."""
    mesh = geometry.visual
    key = content_hash(np.ascontiguousarray(mesh.vertices, "<f8").tobytes(),
                       np.ascontiguousarray(mesh.faces, "<i8").tobytes())
    path = cache_path("visuals", f"{key[:40]}.obj")
    if not path.is_file():
        write_atomically(path, obj_text(mesh, f"visual mesh of {geometry.ref}").encode())
    return path
