"""The Q-network of 8 parallel tiny U-Nets and its weight files."""

from __future__ import annotations

import json

import pytest
import torch

from skills.policy.qnet import PushQNetwork, load_weights, save_weights
from skills.weights import WeightsError, sidecar_path


@pytest.fixture
def model() -> PushQNetwork:
    torch.manual_seed(0)
    return PushQNetwork()


@pytest.mark.parametrize("batch", [1, 3])
def test_output_shape(model, batch):
    assert model(torch.rand(batch, 5, 32, 32)).shape == (batch, 8, 32, 32)


def test_size_is_a_few_tens_of_k_parameters_per_branch(model):
    per_branch = sum(p.numel() for p in model.parameters()) / 8
    assert 10_000 <= per_branch <= 50_000


def test_q_values_are_indexed_like_the_actions(model):
    x = torch.rand(1, 5, 32, 32)
    q = model.q_values(x[0].numpy())
    assert q.shape == (8 * 32 * 32,)
    direction, row, col = 5, 7, 30
    assert q[direction * 1024 + row * 32 + col] == pytest.approx(model(x)[0, direction, row, col].item())


def test_branches_are_independent(model):
    """The gradient of branch i's output w.r.t. every other branch's weights is exactly zero."""
    x = torch.rand(2, 5, 32, 32)
    params = list(model.parameters())
    for i in range(8):
        grads = torch.autograd.grad(model(x)[:, i].sum(), params)
        for grad in grads:
            chunks = grad.chunk(8, dim=0)
            assert chunks[i].abs().sum() > 0
            assert all(torch.count_nonzero(chunk) == 0 for j, chunk in enumerate(chunks) if j != i)


def test_changing_one_branch_changes_only_its_output(model):
    x = torch.rand(1, 5, 32, 32)
    before = model(x).detach()
    with torch.no_grad():
        for p in model.parameters():
            p.chunk(8, dim=0)[3].add_(0.5)
    after = model(x).detach()
    changed = [not torch.equal(before[:, i], after[:, i]) for i in range(8)]
    assert changed == [i == 3 for i in range(8)]


def test_weights_round_trip_with_sidecar(model, tmp_path):
    path = tmp_path / "push_qnet.pt"
    save_weights(path, model, {"trained_on": "unit test", "episodes": 0})
    loaded = load_weights(path)
    x = torch.rand(2, 5, 32, 32)
    assert torch.equal(model(x), loaded(x))
    sidecar = json.loads(sidecar_path(path).read_text())
    assert sidecar == {"trained_on": "unit test", "episodes": 0, "architecture": model.architecture}


def test_missing_corrupt_and_mismatched_weights_give_clear_errors(model, tmp_path):
    path = tmp_path / "push_qnet.pt"
    with pytest.raises(WeightsError, match="push_qnet.pt: weight file not found"):
        load_weights(path)

    save_weights(path, model, {})
    path.unlink()
    with pytest.raises(WeightsError, match="push_qnet.pt: weight file not found"):
        load_weights(path)

    path.write_bytes(b"\x80\x02 certainly not a torch file")
    with pytest.raises(WeightsError, match="push_qnet.pt: not a readable Q-network weight file: it holds Python"):
        load_weights(path)

    save_weights(path, model, {})
    path.write_bytes(path.read_bytes()[:5000])  # an interrupted copy
    with pytest.raises(WeightsError, match="push_qnet.pt: not a weight file: it is truncated"):
        load_weights(path)

    torch.save(PushQNetwork(base_channels=4).state_dict(), path)
    with pytest.raises(WeightsError, match=r"push_qnet.pt: does not fit PushQNetwork.*size mismatch"):
        load_weights(path)


def test_a_weight_file_is_told_by_kind_and_anything_else_is_not_a_weight_file(tmp_path):
    from skills.weights import (
        AFFORDANCE_CONVNET,
        AFFORDANCE_CONVNET_WEIGHTS,
        PUSH_DQN_WEIGHTS,
        PUSH_POLICY,
        expect_weights,
        weight_kind,
    )

    assert weight_kind(PUSH_DQN_WEIGHTS) == PUSH_POLICY
    assert weight_kind(AFFORDANCE_CONVNET_WEIGHTS) == AFFORDANCE_CONVNET
    with pytest.raises(WeightsError, match="affordance_convnet.pt: an affordance ConvNet's weights, not a push "
                                           "policy's"):
        load_weights(AFFORDANCE_CONVNET_WEIGHTS)
    text = tmp_path / "README.md"
    text.write_text("# pickcell\n\nA behaviour-tree framework.\n")
    with pytest.raises(WeightsError, match=r"README.md: not a weight file: it is not a PyTorch file"):
        expect_weights(text, PUSH_POLICY)
    lone = tmp_path / "lone.pt"
    lone.write_bytes(PUSH_DQN_WEIGHTS.read_bytes())
    with pytest.raises(WeightsError, match="lone.pt: no sidecar lone.json beside it"):
        weight_kind(lone)
