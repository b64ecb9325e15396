"""The DQN learner: replay buffer, schedules, TD loss, training, exact resume from checkpoints."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest
import torch

from skills.policy import dqn
from skills.policy.dqn import (
    DQNAgent,
    DQNConfig,
    ReplayBuffer,
    Transition,
    TransitionBatch,
    load_checkpoint,
    save_checkpoint,
)
from skills.weights import WeightsError

OBS_SHAPE = (5, 32, 32)
#: A small, fast learner: 4-channel branches, epsilon mid-way after a few steps.
SMALL = DQNConfig(
    base_channels=4,
    replay_capacity=32,
    batch_size=4,
    learning_starts=4,
    target_sync_every=3,
    epsilon_decay_steps=20,
    learning_rate_decay_updates=10,
)


def transitions(seed: int, count: int) -> list[Transition]:
    """``count`` random transitions (rewards +-1 as in the paper)."""
    rng = np.random.default_rng(seed)
    return [
        Transition(
            observation=rng.random(OBS_SHAPE, dtype=np.float32),
            action=int(rng.integers(8192)),
            reward=float(rng.choice([-1.0, 1.0])),
            next_observation=rng.random(OBS_SHAPE, dtype=np.float32),
            done=bool(rng.random() < 0.2),
        )
        for _ in range(count)
    ]


def batch_of(items: list[Transition]) -> TransitionBatch:
    return TransitionBatch(
        observations=np.stack([t.observation for t in items]),
        actions=np.array([t.action for t in items], np.int64),
        rewards=np.array([t.reward for t in items], np.float32),
        next_observations=np.stack([t.next_observation for t in items]),
        dones=np.array([t.done for t in items]),
    )


def assert_same_batch(a: TransitionBatch, b: TransitionBatch) -> None:
    for field in dataclasses.fields(TransitionBatch):
        np.testing.assert_array_equal(getattr(a, field.name), getattr(b, field.name))


def test_replay_buffer_is_a_ring():
    buffer = ReplayBuffer(3, OBS_SHAPE, seed=0)
    items = transitions(0, 5)
    for t in items:
        buffer.add(t)
    assert len(buffer) == 3
    assert sorted(buffer.actions) == sorted(t.action for t in items[2:])
    assert buffer.sample(6).observations.shape == (6, *OBS_SHAPE)


def test_replay_buffer_state_round_trip_samples_the_same():
    buffer = ReplayBuffer(8, OBS_SHAPE, seed=1)
    for t in transitions(1, 5):
        buffer.add(t)
    buffer.sample(2)
    restored = ReplayBuffer(8, OBS_SHAPE, seed=99)
    restored.load_state_dict(copy.deepcopy(buffer.state_dict()))
    assert_same_batch(buffer.sample(4), restored.sample(4))
    with pytest.raises(ValueError, match="does not fit"):
        ReplayBuffer(4, OBS_SHAPE, seed=0).load_state_dict(buffer.state_dict())


def test_the_replay_keeps_the_next_allowed_actions_and_an_older_state_allows_every_action():
    buffer = ReplayBuffer(8, OBS_SHAPE, seed=1)
    rng = np.random.default_rng(3)
    masks = rng.random((5, 8192)) < 0.1
    for t, mask in zip(transitions(1, 5), masks, strict=True):
        buffer.add(dataclasses.replace(t, next_allowed=mask))
    buffer.add(transitions(2, 1)[0])  # no mask: every action allowed
    batch = buffer._batch(np.arange(6))
    assert np.array_equal(batch.next_allowed[:5], masks) and batch.next_allowed[5].all()
    state = copy.deepcopy(buffer.state_dict())
    del state["next_allowed_bits"]  # a checkpoint written before the masks were kept
    restored = ReplayBuffer(8, OBS_SHAPE, seed=99)
    restored.load_state_dict(state)
    assert restored._batch(np.arange(6)).next_allowed.all()
    with pytest.raises(ValueError, match="next_allowed has shape"):
        buffer.add(dataclasses.replace(transitions(3, 1)[0], next_allowed=np.ones(10, bool)))


def test_schedules_follow_the_paper_range():
    config = DQNConfig(epsilon_decay_steps=100, learning_rate_decay_updates=200)
    assert [config.epsilon_at(s) for s in (0, 50, 100, 10_000)] == pytest.approx([1.0, 0.6, 0.2, 0.2])
    assert config.learning_rate_at(0) == pytest.approx(1e-3)
    assert config.learning_rate_at(200) == config.learning_rate_at(5000) == pytest.approx(2.5e-4)
    with pytest.raises(ValueError, match="never learn"):
        DQNConfig(replay_capacity=10, learning_starts=20)


def test_td_loss_matches_the_bellman_target():
    agent = DQNAgent(SMALL, seed=0)
    batch = batch_of(transitions(2, 6))
    with torch.no_grad():
        q = agent.online(torch.from_numpy(batch.observations)).flatten(1)
        next_q = agent.target(torch.from_numpy(batch.next_observations)).flatten(1).amax(1).numpy()
    taken = q[np.arange(6), batch.actions].numpy()
    target = batch.rewards + 0.6 * np.where(batch.dones, 0.0, next_q)
    error = np.abs(taken - target)
    huber = np.where(error < 1.0, 0.5 * error**2, error - 0.5).mean()
    assert agent.td_loss(batch).item() == pytest.approx(huber, rel=1e-5)


def test_training_reduces_the_td_loss_on_a_fixed_batch():
    agent = DQNAgent(DQNConfig(base_channels=4, replay_capacity=8, learning_starts=8, target_sync_every=1000), seed=0)
    batch = batch_of(transitions(3, 8))
    losses = [agent.train_on_batch(batch) for _ in range(25)]
    assert agent.td_loss(batch).item() < 0.5 * losses[0]
    assert agent.updates == 25


def test_learn_waits_for_enough_transitions_and_syncs_the_target():
    agent = DQNAgent(SMALL, seed=0)
    items = transitions(4, 6)
    for t in items[:3]:
        agent.observe(t)
    assert agent.learn() is None
    for t in items[3:]:
        agent.observe(t)
    for _ in range(3):
        loss = agent.learn()
        assert isinstance(loss, float) and math.isfinite(loss) and loss > 0  # the TD loss of random transitions
    for online, target in zip(agent.online.parameters(), agent.target.parameters(), strict=True):
        assert torch.equal(online, target)
    assert agent.env_steps == 6 and agent.epsilon == pytest.approx(1.0 - 0.8 * 6 / 20)


def run(agent: DQNAgent, items: list[Transition]) -> list[tuple[int, float | None]]:
    """The training loop: act, observe, learn; returns (action, loss) per step."""
    steps = []
    for t in items:
        action = agent.act(t.observation)
        agent.observe(t)
        steps.append((action, agent.learn()))
    return steps


def test_checkpoint_resume_is_bit_identical(tmp_path):
    items = transitions(5, 16)
    agent = DQNAgent(SMALL, seed=3)
    run(agent, items[:10])
    path = tmp_path / "push_dqn.ckpt"
    save_checkpoint(path, agent)
    resumed = load_checkpoint(path)

    for a, b in zip(agent.online.state_dict().values(), resumed.online.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    for a, b in zip(agent.target.state_dict().values(), resumed.target.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    for state_a, state_b in zip(
        agent.optimizer.state_dict()["state"].values(), resumed.optimizer.state_dict()["state"].values(), strict=True
    ):
        assert all(torch.equal(state_a[key], state_b[key]) for key in state_a)
    assert (resumed.env_steps, resumed.updates) == (agent.env_steps, agent.updates)

    continued, after_resume = run(agent, items[10:]), run(resumed, items[10:])
    assert continued == after_resume  # same actions, bit-identical losses
    assert all(loss is not None for _, loss in continued)
    assert_same_batch(agent.replay.sample(4), resumed.replay.sample(4))


def test_interrupted_save_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    agent = DQNAgent(SMALL, seed=0)
    path = tmp_path / "push_dqn.ckpt"
    save_checkpoint(path, agent)
    run(agent, transitions(6, 5))

    def power_cut(obj, f):
        f.write(b"half a checkpoint")
        raise KeyboardInterrupt

    monkeypatch.setattr(dqn.torch, "save", power_cut)
    with pytest.raises(KeyboardInterrupt):
        save_checkpoint(path, agent)
    monkeypatch.undo()
    assert load_checkpoint(path).env_steps == 0
    assert [p.name for p in tmp_path.iterdir()] == ["push_dqn.ckpt"]


def test_bad_checkpoints_give_clear_errors(tmp_path):
    path = tmp_path / "push_dqn.ckpt"
    with pytest.raises(WeightsError, match="push_dqn.ckpt: DQN checkpoint file not found"):
        load_checkpoint(path)
    path.write_bytes(b"garbage")
    with pytest.raises(WeightsError, match="push_dqn.ckpt: not a readable DQN checkpoint file"):
        load_checkpoint(path)
    torch.save({"weights": torch.zeros(3)}, path)
    with pytest.raises(WeightsError, match="not a pickcell.push-dqn/1 checkpoint"):
        load_checkpoint(path)
    state = DQNAgent(SMALL, seed=0).state_dict()
    del state["replay"]
    torch.save(state, path)
    with pytest.raises(WeightsError, match="damaged DQN checkpoint.*replay"):
        load_checkpoint(path)


def test_the_target_maximum_runs_over_the_actions_allowed_next():
    agent = DQNAgent(SMALL, seed=0)
    batch = batch_of(transitions(2, 6))
    rng = np.random.default_rng(4)
    allowed = rng.random((6, 8192)) < 0.01
    allowed[5] = False  # allows nothing: the maximum over every action
    masked = dataclasses.replace(batch, next_allowed=allowed)
    with torch.no_grad():
        q = agent.online(torch.from_numpy(batch.observations)).flatten(1).numpy()
        next_q = agent.target(torch.from_numpy(batch.next_observations)).flatten(1).numpy()
    best = np.array([next_q[i][allowed[i]].max() if allowed[i].any() else next_q[i].max() for i in range(6)])
    assert (best[:5] < next_q[:5].max(1)).all(), "the allowed actions' maximum is below the unmasked one"
    taken = q[np.arange(6), batch.actions]
    error = np.abs(taken - (batch.rewards + 0.6 * np.where(batch.dones, 0.0, best)))
    huber = np.where(error < 1.0, 0.5 * error**2, error - 0.5).mean()
    assert agent.td_loss(masked).item() == pytest.approx(huber, rel=1e-5)
