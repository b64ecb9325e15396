"""The object library: split names, disjoint splits, deterministic products of suitable size and mass."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from robots.description import COMPOSITE_HAND
from robots.objects import library
from robots.objects.everyday import PRODUCTS
from robots.objects.library import FAMILIES, generate, parse_identity, split_members, split_of
from robots.objects.models import model_geometry

EVERYDAY = [f for f in FAMILIES.values() if f.product is not None]


def _mesh_hash(mesh) -> str:
    return hashlib.sha256(np.round(mesh.vertices, 9).tobytes() + mesh.faces.tobytes()).hexdigest()


def test_split_names_cover_each_family_and_the_everyday_mix():
    assert len(split_members("random_urdfs:train")) == 700
    assert split_members("random_urdfs:validation")[0] == "random_urdfs:700"
    assert split_members("random_urdfs:test") == tuple(f"random_urdfs:{i}" for i in range(850, 1000))
    mixed = split_members("everyday:test")
    assert len(mixed) == 30 * len(PRODUCTS) and set(split_members("everyday:bottles:test")) < set(mixed)
    assert {parse_identity(name)[0].product for name in mixed} == set(PRODUCTS)
    for bad in ("everyday:tests", "everyday:bottle:test", "random_urdfs", "blobs:train"):
        with pytest.raises(ValueError):
            split_members(bad)


def test_identity_names_are_checked():
    assert split_of("random_urdfs:849") == "validation" and split_of("everyday:mugs:170") == "test"
    for bad, reason in [("everyday:mug:3", "no model family"), ("random_urdfs:1000", "0 to 999"),
                        ("everyday:mugs:200", "0 to 199"), ("mugs", "not an identity")]:
        with pytest.raises(ValueError, match=reason):
            parse_identity(bad)


def test_the_splits_of_every_family_are_disjoint_and_complete():
    for family in FAMILIES.values():
        parts = [set(family.indices(split)) for split in library.SPLITS]
        assert not (parts[0] & parts[1] or parts[0] & parts[2] or parts[1] & parts[2])
        assert set.union(*parts) == set(range(family.count))


@pytest.fixture(scope="module")
def every_identity_mesh() -> dict[str, str]:
    """Every identity of the everyday families' test, train and validation splits, generated: its
    name -> the hash of its mesh."""
    return {name: _mesh_hash(generate(*parse_identity(name)))
            for split in ("test", "train", "validation") for name in split_members(f"everyday:{split}")}


def test_training_never_sees_a_test_identity(every_identity_mesh):
    """Every identity of everyday:train and everyday:validation, generated: none is a test identity,
    by family and index, nor by the content of its mesh."""
    test = split_members("everyday:test")
    test_hashes = {every_identity_mesh[name]: name for name in test}
    assert len(test_hashes) == len(test), "two test identities share a mesh"
    seen = set()
    for split in ("train", "validation"):
        for name in split_members(f"everyday:{split}"):
            assert name not in test and split_of(name) == split
            digest = every_identity_mesh[name]
            assert digest not in test_hashes, f"{name} has the mesh of test identity {test_hashes[digest]}"
            seen.add(digest)
    assert len(seen) == 170 * len(PRODUCTS)
    assert not set(split_members("random_urdfs:train")) & set(split_members("random_urdfs:test"))


def test_products_are_deterministic_and_cached_as_generated(tmp_path, monkeypatch):
    monkeypatch.setenv("PICKCELL_CACHE", str(tmp_path))
    for family in EVERYDAY:
        first, again = generate(family, 7), generate(family, 7)
        assert np.array_equal(first.vertices, again.vertices) and np.array_equal(first.faces, again.faces)
        assert _mesh_hash(first) != _mesh_hash(generate(family, 8))
        cached = library.read_identity(family.name(7))
        assert library.identity_file(family.name(7)).is_relative_to(tmp_path)
        assert np.abs(cached.vertices - first.vertices).max() < 1e-8 and np.array_equal(cached.faces, first.faces)


@pytest.mark.parametrize("family", EVERYDAY, ids=lambda f: f.product)
def test_products_are_closed_solids_sized_for_the_hand(family):
    for index in range(0, family.count, 10):
        mesh = generate(family, index)
        assert mesh.welded().is_closed(), f"{family.name(index)} is not watertight"
        volume = mesh.mass_properties()[0]
        extents = mesh.extents()
        assert 0.03 <= extents.max() <= 0.15, f"{family.name(index)}: {extents}"
        assert min(extents[:2]) <= 0.09 < COMPOSITE_HAND.finger_max_width, f"{family.name(index)}: {extents}"
        assert extents.min() >= 0.01
        assert mesh.vertices[:, 2].min() == pytest.approx(0.0, abs=1e-9)
        mass = volume * family.density
        assert 0.003 <= mass <= 0.5, f"{family.name(index)}: {mass:.3f} kg"


def test_mass_comes_from_volume_and_density(tmp_path, monkeypatch):
    monkeypatch.setenv("PICKCELL_CACHE", str(tmp_path))
    for name in ("everyday:boxes:3", "everyday:mugs:3", "random_urdfs:900"):
        geometry = model_geometry(name)
        family = parse_identity(name)[0]
        assert geometry.mass == pytest.approx(geometry.volume * family.density)
    box = generate(*parse_identity("everyday:boxes:3"))
    assert model_geometry("everyday:boxes:3").volume == pytest.approx(np.prod(box.extents()), rel=1e-6)
    blob = model_geometry("random_urdfs:900")
    assert blob.mass != 0.1 and "random_urdfs" in blob.mass_from  # the file's 0.1 kg is a placeholder
