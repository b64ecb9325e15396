"""``pickcell train-push --envs N``: N collector processes feeding one learner, and an exact resume."""

from __future__ import annotations

import argparse
import csv
import dataclasses
import functools
from pathlib import Path

import numpy as np
import pytest
import torch

from cell.commands.train import collection_from_args
from cell.envs.push_env import PushToPickEnv
from cell.errors import UserError
from cell.scenes.sources import validation_seeds
from cell.training.collectors import ENV_STREAM, CollectorSettings, ProcessCollectors, seed_of, weights_of
from cell.training.episodes import EpisodeTask, play_episode, validation_task
from cell.training.push_config import PushTrainingConfig

STAIRCASE = "scenarios/situations/staircase.yaml"
#: Tests of 3 operations on the staircase scene (its first decision is a push), jittered.
QUICK_ENV = functools.partial(PushToPickEnv, STAIRCASE, max_operations=3)


def tiny_config() -> PushTrainingConfig:
    """A few pushes of a tiny network, without validation (six 30-operation scenes: most of the test's time)."""
    return PushTrainingConfig(steps=9, scenes="procedural", checkpoint_every=3, base_channels=4, batch_size=4,
                              learning_starts=4, target_sync_every=2, validation_every=0)


def two_envs(round_episodes: int = 1, pipeline: bool = False) -> CollectorSettings:
    return CollectorSettings(size=2, env_factory=QUICK_ENV, round_episodes=round_episodes, pipeline=pipeline)


@pytest.mark.parametrize("round_episodes, pipeline", [(1, False), (2, True)])
def test_two_collectors_resume_exactly(push_trainer, tmp_path: Path, round_episodes: int, pipeline: bool):
    """Stopped after one round and resumed, a 2-environment run ends as the same run never stopped
    (rounds of one episode per collector; and of two, the next round played while the learner learns)."""
    collection = two_envs(round_episodes, pipeline)
    config = dataclasses.replace(tiny_config(), steps=9 * round_episodes)  # two rounds at least
    (tmp_path / "straight").mkdir()
    straight = push_trainer(config, tmp_path / "straight", collection)
    try:
        result = straight.train(show_progress=False)
    finally:
        straight.close()
    assert result["pushes"] >= config.steps and straight.agent.env_steps == config.steps and straight.agent.updates
    assert result["episodes"] >= 4 * round_episodes

    (tmp_path / "stopped").mkdir()
    stopped = push_trainer(config, tmp_path / "stopped", collection)
    try:
        first = stopped.train(show_progress=False, episodes=1)  # one round, as if stopped by Ctrl-C
    finally:
        stopped.close()
    assert first["episodes"] == 2 * round_episodes and stopped.agent.env_steps < config.steps
    assert (stopped._ahead is not None) == pipeline  # the next round was in flight at the checkpoint

    resumed = push_trainer.resume(tmp_path / "stopped", collection=collection)
    try:
        assert resumed.agent.env_steps == stopped.agent.env_steps and resumed._sent_at == stopped._sent_at
        second = resumed.train(show_progress=False)
    finally:
        resumed.close()
    assert second == result
    for name, tensor in straight.agent.online.state_dict().items():
        assert torch.equal(tensor, resumed.agent.online.state_dict()[name]), name
    logs = [(tmp_path / run / "log.csv").read_text() for run in ("straight", "stopped")]
    assert logs[0] == logs[1]
    rows = list(csv.DictReader(logs[0].splitlines()))
    assert {row["episode"] for row in rows} >= {"0", "1", "2", "3"}  # both collectors' episodes, in order
    assert [int(row["episode"]) for row in rows] == sorted(int(row["episode"]) for row in rows)


def test_the_collectors_validate_as_the_learner_would_and_the_run_goes_on_unchanged(push_trainer, tmp_path: Path):
    """A pipelined run that validates every 3 updates learns exactly what it learns without validating;
    its validations, played by the collectors, score as the one-environment trainer's would."""
    collection = two_envs(round_episodes=1, pipeline=True)
    runs = {}
    for name, every in (("plain", 0), ("validated", 3)):
        (tmp_path / name).mkdir()
        runs[name] = push_trainer(dataclasses.replace(tiny_config(), validation_every=every, validation_scenes=2),
                                  tmp_path / name, collection)
        try:
            runs[name].train(show_progress=False)
        finally:
            runs[name].close()
    plain, validated = runs["plain"], runs["validated"]
    assert (tmp_path / "plain" / "log.csv").read_text() == (tmp_path / "validated" / "log.csv").read_text()
    for name, tensor in plain.agent.online.state_dict().items():
        assert torch.equal(tensor, validated.agent.online.state_dict()[name]), name
    rows = validated.progress.validations
    assert len(rows) >= 1 and (tmp_path / "validated" / "best.pt").is_file()

    tasks = [validation_task(i, seed) for i, seed in enumerate(validation_seeds(2))]
    try:
        weights = weights_of(validated.agent.online)
        ours = validated.collectors.validate(tasks, weights)  # on the collectors (started again), the final weights
        serial = push_trainer(validated.config, tmp_path / "validated", validation_env=QUICK_ENV())
        serial.agent.online.load_state_dict(validated.agent.online.state_dict())
        theirs = serial.collectors.validate(tasks, weights)
    finally:
        validated.close()
        serial.close()
    assert [(e.success, e.removed, e.operations) for e in ours] == [(e.success, e.removed, e.operations)
                                                                    for e in theirs]
    assert rows[-1]["mean_operations"] == np.mean([e.operations for e in ours])
    assert [[p.transition.action for p in e.pushes] for e in ours] == [[p.transition.action for p in e.pushes]
                                                                       for e in theirs]


def test_an_episode_follows_its_seeds_alone(make_env):
    """A collector's episode depends only on its task: the same task twice gives the same pushes."""
    env = make_env(STAIRCASE, max_operations=3)
    try:
        task = EpisodeTask(5, seed_of(0, ENV_STREAM, 5), 11, 1.0, 10)
        first, second = play_episode(env, None, task), play_episode(env, None, task)
    finally:
        env.close()
    assert len(first.pushes) >= 1 and len(first.pushes) == len(second.pushes)
    for a, b in zip(first.pushes, second.pushes, strict=True):
        assert a.transition.action == b.transition.action and a.phi == b.phi
        assert np.array_equal(a.transition.next_observation, b.transition.next_observation)
    assert seed_of(0, ENV_STREAM, 5) != seed_of(0, ENV_STREAM, 6) != seed_of(1, ENV_STREAM, 6)


def test_a_round_hands_its_episodes_to_the_next_free_collector(make_env):
    """Three episodes on two processes come back in the order of their tasks, each as its task alone plays it."""
    tasks = [EpisodeTask(k, seed_of(0, ENV_STREAM, k), 100 + k, 1.0, 2) for k in range(3)]
    collectors = ProcessCollectors(CollectorSettings(size=2), QUICK_ENV, base_channels=4)
    try:
        played = collectors.play(tasks)
    finally:
        collectors.close()
    env = make_env(STAIRCASE, max_operations=3)
    try:
        alone = [play_episode(env, None, task) for task in tasks]
    finally:
        env.close()
    assert [episode.task for episode in played] == tasks
    for ours, theirs in zip(played, alone, strict=True):
        assert [p.transition.action for p in ours.pushes] == [p.transition.action for p in theirs.pushes]
        assert [p.phi for p in ours.pushes] == [p.phi for p in theirs.pushes]


def test_the_command_picks_the_collectors_and_refuses_a_changed_collection(push_trainer, tmp_path: Path):
    def args(**given) -> argparse.Namespace:
        return argparse.Namespace(**{"resume": False, "envs": None, "ray": None, "actors": None,
                                     "weights_every": None, "prioritised": False, "round_episodes": None,
                                     "pipeline": False, **given})

    assert collection_from_args(args(), tmp_path) is None  # one environment
    assert collection_from_args(args(envs=1), tmp_path) is None
    parallel = collection_from_args(args(envs=3, weights_every=5), tmp_path)
    assert parallel.size == 3 and parallel.weights_every == 5 and not parallel.ray
    assert collection_from_args(args(ray="", actors=4), tmp_path).ray
    assert collection_from_args(args(ray="", prioritised=True), tmp_path).prioritised
    with pytest.raises(UserError, match="--prioritised: prioritised replay is the parallel learner's"):
        collection_from_args(args(prioritised=True), tmp_path)
    assert collection_from_args(args(envs=2, round_episodes=4), tmp_path).round_episodes == 4
    with pytest.raises(UserError, match="--round-episodes: rounds are the parallel learner's"):
        collection_from_args(args(round_episodes=4), tmp_path)
    assert collection_from_args(args(envs=2, pipeline=True), tmp_path).pipeline
    with pytest.raises(UserError, match="--pipeline: rounds are the parallel learner's"):
        collection_from_args(args(pipeline=True), tmp_path)

    run = tmp_path / "run"
    run.mkdir()
    trainer = push_trainer(tiny_config(), run, CollectorSettings(size=3, weights_every=5))
    trainer.save_checkpoint()  # a run collected with --envs 3, before its first round
    trainer.close()
    again = collection_from_args(args(resume=True), run)  # --envs not said again: as saved
    assert again.size == 3 and again.weights_every == 5
    assert again.round_episodes == 1
    for changed in (args(resume=True, envs=2), args(resume=True, ray=""), args(resume=True, round_episodes=2),
                    args(resume=True, pipeline=True)):
        with pytest.raises(UserError, match="collected with --envs 3"):
            push_trainer.resume(run, collection=collection_from_args(changed, run))
