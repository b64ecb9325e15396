"""Spawning the cell's objects (:mod:`robots.objects`) as PyBullet bodies."""

from __future__ import annotations

from robots.objects import CLASS_COLOURS, SHAPES, ObjectSpec, random_objects
from robots.pybullet.bullet import pb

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
    # objects at rest sleep (Bullet wakes them on contact): most of the physics cost otherwise.
    # Rolling resistance ~2 mm (cardboard or plastic on a table): with Bullet's default of almost
    # none, a can knocked over by a push rolled 15 cm and more, out of the workspace.
    pb.changeDynamics(body, -1, lateralFriction=spec.friction, rollingFriction=ROLLING_FRICTION_M,
                      spinningFriction=1e-3,
                      activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client)
    return body
