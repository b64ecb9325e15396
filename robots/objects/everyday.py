"""Procedural everyday products: bottles, boxes, tubes, cans, mugs, trays, pouches.

Each family draws its products' dimensions from a ``numpy.random.Generator`` (the library seeds it
from the family and the product's index, :mod:`robots.objects.library`) and builds a closed solid
with manifold3d, whose operations (revolve, hull, union, difference) give watertight, consistently
oriented meshes by construction.  A product stands in its resting orientation (bottom at z = 0,
centred on the z axis); lengths in metres.  Sizes suit the composite hand: the largest side is 3 to
15 cm, and every product has a horizontal width the fingers (open to 11 cm) can close across.

Densities are effective ones (mass over the closed volume) and are stated with each family.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robots.objects.meshes import Triangles

#: Raise when a generator changes what it makes: the cached meshes of the old one are not read again.
GENERATOR_VERSION = 1
#: Segments of a full circle.
SEGMENTS = 40


@dataclass(frozen=True)
class Product:
    """One family of products.

    Attributes:
        name: the family's name in identities and split names (``everyday:<name>:<index>``).
        what: one line for people.
        density: effective density, kg/m^3 (the product's mass over its closed volume).
        make: draws one product from a generator: its closed surface, resting, metres.
    """

    name: str
    what: str
    density: float
    make: Callable[[np.random.Generator], Triangles]


def _mesh(solid) -> Triangles:
    """The surface of a manifold3d solid."""
    mesh = solid.to_mesh64()
    return Triangles(np.asarray(mesh.vert_properties, float)[:, :3].copy(), np.asarray(mesh.tri_verts, np.int64))


def _revolve(profile: list[tuple[float, float]]):
    """The solid of revolution of a (radius, height) outline, counter-clockwise, about the z axis."""
    import manifold3d

    return manifold3d.CrossSection([profile]).revolve(SEGMENTS)


def _resting(mesh: Triangles, lying: bool = False) -> Triangles:
    """``mesh`` centred on the z axis (its bounding box) and resting at z = 0; ``lying``: first turned
    onto its side (its z axis along x)."""
    vertices = mesh.vertices[:, [2, 1, 0]] * (1.0, 1.0, -1.0) if lying else mesh.vertices
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    return Triangles(vertices - ((low[0] + high[0]) / 2, (low[1] + high[1]) / 2, low[2]), mesh.faces)


def bottle(rng: np.random.Generator) -> Triangles:
    """A bottle: body, rounded shoulder, neck, cap; standing (60 %) or lying (40 %)."""
    radius = rng.uniform(0.021, 0.038)
    height = rng.uniform(0.10, 0.15)
    shoulder = height * rng.uniform(0.52, 0.70)
    neck_radius = radius * rng.uniform(0.32, 0.45)
    neck_top = height - rng.uniform(0.010, 0.018)
    neck_base = shoulder + (neck_top - shoulder) * rng.uniform(0.55, 0.75)
    cap_radius = min(neck_radius * rng.uniform(1.05, 1.25), 0.7 * radius)
    chamfer = 0.15 * radius
    curve = [(neck_radius + (radius - neck_radius) * math.cos(t * math.pi / 2),
              shoulder + (neck_base - shoulder) * math.sin(t * math.pi / 2)) for t in np.linspace(0, 1, 7)[1:]]
    profile = [(0.0, 0.0), (radius - chamfer, 0.0), (radius, chamfer), (radius, shoulder), *curve,
               (neck_radius, neck_top), (cap_radius, neck_top), (cap_radius, height), (0.0, height)]
    solid = _revolve(profile)
    return _resting(_mesh(solid), lying=rng.uniform() < 0.4)


def box(rng: np.random.Generator) -> Triangles:
    """A carton from a cube to a flat envelope: sides drawn log-uniformly in ratio to the longest;
    lying on its largest face, or (a quarter of the thicker ones) standing on a side."""
    import manifold3d

    longest = rng.uniform(0.05, 0.15)
    second = longest * math.exp(rng.uniform(math.log(0.35), 0.0))
    third = max(0.01, longest * math.exp(rng.uniform(math.log(0.06), 0.0)))
    a, b, c = sorted((longest, min(second, 0.09), min(third, 0.09)), reverse=True)
    size = (a, b, c) if c < 0.025 or rng.uniform() < 0.75 else (a, c, b)
    return _resting(_mesh(manifold3d.Manifold.cube(size)))


def _loft(sections: list[tuple[float, float, float]]) -> Triangles:
    """The closed surface through elliptic sections (z, half-width along x, half-width along y),
    in increasing z (two sections may share a z: a flat step), capped at both ends."""
    angles = np.linspace(0.0, 2 * np.pi, SEGMENTS, endpoint=False)
    rings = [np.stack([ax * np.cos(angles), ay * np.sin(angles), np.full(SEGMENTS, z)], axis=1)
             for z, ax, ay in sections]
    count = len(rings) * SEGMENTS
    vertices = np.concatenate([*rings, [[0.0, 0.0, sections[0][0]], [0.0, 0.0, sections[-1][0]]]])
    k = np.arange(SEGMENTS)
    faces = []
    for r in range(len(rings) - 1):
        a, b = r * SEGMENTS + k, r * SEGMENTS + (k + 1) % SEGMENTS
        faces += [np.stack([a, b, b + SEGMENTS], axis=1), np.stack([a, b + SEGMENTS, a + SEGMENTS], axis=1)]
    last = (len(rings) - 1) * SEGMENTS
    faces += [np.stack([np.full(SEGMENTS, count), (k + 1) % SEGMENTS, k], axis=1),
              np.stack([np.full(SEGMENTS, count + 1), last + k, last + (k + 1) % SEGMENTS], axis=1)]
    return Triangles(vertices, np.concatenate(faces).astype(np.int64))


def tube(rng: np.random.Generator) -> Triangles:
    """A squeeze tube lying on the table: a screw cap, a round body flattening into a sealed crimp."""
    radius = rng.uniform(0.011, 0.022)
    length = rng.uniform(0.08, 0.15)
    cap_length = rng.uniform(0.008, 0.014)
    cap_radius = radius * rng.uniform(0.55, 0.80)
    crimp = (length - cap_length) * rng.uniform(0.30, 0.45)
    seal_half_width = radius * rng.uniform(1.35, 1.55)
    seal_half_thickness = 0.0012
    sections = [(0.0, cap_radius, cap_radius), (cap_length, cap_radius, cap_radius), (cap_length, radius, radius)]
    for t in np.linspace(0.0, 1.0, 6) ** 0.8:
        sections.append((length - crimp * (1.0 - t), radius + (seal_half_thickness - radius) * t,
                         radius + (seal_half_width - radius) * t))
    return _resting(_loft(sections), lying=True)


def can(rng: np.random.Generator) -> Triangles:
    """A can with rolled rims at the top and bottom and a recessed lid; standing (75 %) or lying."""
    radius = rng.uniform(0.026, 0.045)
    height = rng.uniform(0.045, 0.13)
    profile = [(0.0, 0.004), (radius - 0.006, 0.004), (radius - 0.004, 0.0), (radius - 0.0015, 0.0),
               (radius - 0.0005, 0.004), (radius, 0.008), (radius, height - 0.008), (radius - 0.002, height - 0.005),
               (radius - 0.001, height - 0.0015), (radius - 0.0015, height), (radius - 0.004, height),
               (radius - 0.0045, height - 0.003), (0.0, height - 0.003)]
    solid = _revolve(profile)
    return _resting(_mesh(solid), lying=rng.uniform() < 0.25)


def mug(rng: np.random.Generator) -> Triangles:
    """A mug: a thick-walled cup and a ring handle, standing."""
    import manifold3d

    radius = rng.uniform(0.033, 0.043)
    height = rng.uniform(0.075, 0.105)
    wall = rng.uniform(0.004, 0.0055)
    bottom = rng.uniform(0.006, 0.010)
    cup = _revolve([(0.0, 0.0), (radius - 0.003, 0.0), (radius, 0.003), (radius, height), (radius - wall, height),
                    (radius - wall, bottom), (0.0, bottom)])
    ring_radius = rng.uniform(0.017, 0.022) if height > 0.085 else rng.uniform(0.015, 0.019)
    thickness = rng.uniform(0.0045, 0.0065)
    ring = manifold3d.CrossSection.circle(thickness, SEGMENTS // 2).translate((ring_radius, 0.0)).revolve(SEGMENTS)
    ring = ring.rotate((90.0, 0.0, 0.0)).translate((radius + 0.3 * ring_radius, 0.0, height * rng.uniform(0.5, 0.6)))
    cavity = manifold3d.Manifold.cylinder(height, radius - wall / 2, radius - wall / 2, SEGMENTS).translate(
        (0.0, 0.0, bottom))
    return _resting(_mesh(cup + (ring - cavity)))


def _rounded_rectangle(length: float, width: float, corner: float):
    import manifold3d

    inner = manifold3d.CrossSection.square((length - 2 * corner, width - 2 * corner), center=True)
    return inner.offset(corner, manifold3d.JoinType.Round, quality=SEGMENTS)


def tray(rng: np.random.Generator) -> Triangles:
    """A blister-like shallow tray: an open thermoformed cavity with a flat flange round its top."""
    length = rng.uniform(0.08, 0.15)
    width = min(rng.uniform(0.06, 0.09), length)
    depth = rng.uniform(0.015, 0.04)
    flange = rng.uniform(0.005, 0.010)
    wall = 0.003
    corner = rng.uniform(0.008, 0.015)
    body = _rounded_rectangle(length - 2 * flange, width - 2 * flange, corner).extrude(depth)
    cavity = _rounded_rectangle(length - 2 * flange - 2 * wall, width - 2 * flange - 2 * wall,
                                corner - wall).extrude(depth).translate((0.0, 0.0, wall))
    rim = _rounded_rectangle(length, width, corner + flange).extrude(wall).translate((0.0, 0.0, depth - wall))
    return _resting(_mesh((body - cavity) + (rim - cavity)))


def pouch(rng: np.random.Generator) -> Triangles:
    """A soft-edged pouch: a pillow, boxy in plan, full in the middle, thinning to its seams."""
    import manifold3d

    half_length = rng.uniform(0.045, 0.075)
    half_width = min(rng.uniform(0.03, 0.045), half_length)
    half_thickness = rng.uniform(0.008, 0.02)
    squareness = rng.uniform(3.0, 6.0)  # the superellipse exponent of its outline (2: an ellipse)

    def warp(points: np.ndarray) -> np.ndarray:
        x, y, z = points[:, 0], points[:, 1], points[:, 2]
        rho = np.hypot(x, y)
        angle = np.arctan2(y, x)
        c, s = np.cos(angle), np.sin(angle)
        outline = (np.abs(c) ** squareness + np.abs(s) ** squareness) ** (-1.0 / squareness)
        reach = rho ** 0.7 * outline
        return np.stack([half_length * reach * c, half_width * reach * s,
                         half_thickness * np.sign(z) * np.abs(z) ** 0.6], axis=1)

    solid = manifold3d.Manifold.sphere(1.0, SEGMENTS).warp_batch(warp)
    return _resting(_mesh(solid))


#: The families, by name.  Densities (kg/m^3, effective): a part-filled drink bottle 550, a carton of
#: packaged goods 250, a squeeze tube of paste 500, a filled can 600, a ceramic mug 1900 (its
#: material: the mesh is its shell), a thermoformed tray 950 (its shell), a filled pouch 300.
PRODUCTS: dict[str, Product] = {p.name: p for p in (
    Product("bottles", "bottles with a shoulder, neck and cap, standing or lying", 550.0, bottle),
    Product("boxes", "cartons from a cube to a flat envelope", 250.0, box),
    Product("tubes", "squeeze tubes with a crimped seal and a cap, lying", 500.0, tube),
    Product("cans", "cans with rolled rims and a recessed lid, standing or lying", 600.0, can),
    Product("mugs", "mugs with a ring handle", 1900.0, mug),
    Product("trays", "blister-like shallow open trays with a flange", 950.0, tray),
    Product("pouches", "soft-edged pillow pouches", 300.0, pouch),
)}


def make_product(family: str, rng: np.random.Generator) -> Triangles:
    """One product of ``family`` drawn from ``rng``: its closed surface, metres."""
    return PRODUCTS[family].make(rng)
