"""Weight files: atomic writes, weights-only reads, and clear words for files that are not weights."""

from __future__ import annotations

import os
import pickle

import pytest
import torch

from skills.perception.convnet import AffordanceConvNet, ConvNetConfig, load_weights, save_weights
from skills.weights import WeightsError, atomic_write, describe_non_weights, load_torch, save_torch

LFS_POINTER = (
    b"version https://git-lfs.github.com/spec/v1\n"
    b"oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
    b"size 498069\n"
)


class Payload:
    """An arbitrary class: unpickling it would run code of the file's choosing."""

    def __reduce__(self):
        return (os.getcwd, ())


def test_state_dicts_round_trip(tmp_path):
    path = tmp_path / "w.pt"
    save_torch(path, {"a": torch.arange(4.0)})
    assert torch.equal(load_torch(path, "weight")["a"], torch.arange(4.0))
    assert [p.name for p in tmp_path.iterdir()] == ["w.pt"]  # no temporary file left


@pytest.mark.parametrize("how", ["torch.save", "pickle"])
def test_a_pickled_arbitrary_object_is_refused_without_advice_to_disable_the_check(tmp_path, how):
    path = tmp_path / "w.pt"
    if how == "torch.save":
        torch.save({"model": Payload()}, path)
    else:
        path.write_bytes(pickle.dumps(Payload(), protocol=2))
    refusal = r"w\.pt: not a readable weight file: it holds Python objects \(such as posix.getcwd\)"
    with pytest.raises(WeightsError, match=refusal) as info:
        load_torch(path, "weight")
    assert "weights_only=False" not in str(info.value)
    assert "\n" not in str(info.value)


def test_a_git_lfs_pointer_says_so_and_how_to_fetch_the_weights(tmp_path):
    path = tmp_path / "affordance_convnet.pt"
    path.write_bytes(LFS_POINTER)
    with pytest.raises(WeightsError, match="Git LFS pointer to a 498,069-byte file") as info:
        load_torch(path, "PyTorch weight")
    assert "git lfs pull" in str(info.value)
    # the same through the ConvNet loader, whose sidecar is fine
    save_weights(tmp_path / "affordance_convnet.pt", AffordanceConvNet(ConvNetConfig(width=4)), {})
    path.write_bytes(LFS_POINTER)
    lfs = "affordance_convnet.pt: not a weight file: it is a Git LFS pointer"
    with pytest.raises(WeightsError, match=lfs):
        load_weights(path)


def test_truncated_empty_html_and_annex_files_are_named(tmp_path):
    path = tmp_path / "w.pt"
    save_torch(path, {"a": torch.zeros(1000)})
    path.write_bytes(path.read_bytes()[:3000])
    assert "truncated" in describe_non_weights(path)
    with pytest.raises(WeightsError, match="truncated or damaged.*fetch the file again"):
        load_torch(path, "weight")
    path.write_bytes(b"")
    assert "empty (0 bytes)" in describe_non_weights(path)
    path.write_bytes(b"\n<!DOCTYPE html>\n<html><head><title>Sign in</title></head></html>\n")
    assert "HTML page" in describe_non_weights(path)
    link = tmp_path / "annexed.pt"
    link.symlink_to(".git/annex/objects/Xx/Yy/SHA256E-s498069--4d7a.pt/SHA256E-s498069--4d7a.pt")
    with pytest.raises(WeightsError, match="git-annex link.*git annex get annexed.pt"):
        load_torch(link, "weight")
    save_torch(path, {"a": torch.zeros(3)})
    assert describe_non_weights(path) is None


def test_an_interrupted_write_leaves_the_old_file_intact(tmp_path):
    path = tmp_path / "w.pt"
    save_torch(path, {"version": torch.tensor(1)})
    before = path.read_bytes()

    def half_then_fail(f):
        f.write(b"PK\x03\x04 half of a new file")
        raise KeyboardInterrupt  # Ctrl-C in the middle of a save

    with pytest.raises(KeyboardInterrupt):
        atomic_write(path, half_then_fail)
    assert path.read_bytes() == before
    assert load_torch(path, "weight")["version"] == 1
    assert [p.name for p in tmp_path.iterdir()] == ["w.pt"]


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(WeightsError, match=r"nothing\.pt: Q-network weight file not found"):
        load_torch(tmp_path / "nothing.pt", "Q-network weight")
