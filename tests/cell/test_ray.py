"""Ray (the cluster extra) on a local Ray of 2 CPUs: the same evaluation as a local run, and a
short Ape-X style training run (actors, prioritised replay on the learner) that checkpoints and resumes."""

from __future__ import annotations

import argparse
import functools
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from cell.commands.eval import eval_command
from cell.envs.push_env import PushToPickEnv
from cell.training.collectors import CollectorSettings
from cell.training.push_config import PushTrainingConfig
from cell.training.push_trainer import PushTrainer

ray = pytest.importorskip("ray")

ROOT = Path(__file__).resolve().parents[2]
QUICK_ENV = functools.partial(PushToPickEnv, str(ROOT / "scenarios/situations/staircase.yaml"), max_operations=3)


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, logging_level="warning",
             runtime_env={"env_vars": {"PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}})
    yield
    ray.shutdown()


def test_a_ray_eval_writes_the_summary_of_a_local_one(local_ray, tmp_path: Path, two_boxes: Path):
    summaries = {}
    for name, extra in (("local", {}), ("ray", {"ray": ""})):
        args = argparse.Namespace(scenarios=[str(two_boxes)], policy=["random"], episodes=2, protocol="paper-sim",
                                  seed=3, out=str(tmp_path / name), workers=1, **extra)
        assert eval_command(args) == 0
        summaries[name] = json.loads((tmp_path / name / "summary.json").read_text())
        episodes = json.loads((tmp_path / name / "episodes.json").read_text())
        assert [row["seed"] for row in episodes] == [3, 4]
        for row in summaries[name]["rows"]:
            row.pop("wall_seconds")  # the only thing that depends on where it ran
    assert summaries["ray"] == summaries["local"]
    assert summaries["local"]["rows"][0]["episodes"] == 2


def test_ray_actors_train_checkpoint_and_resume(local_ray, tmp_path: Path):
    config = PushTrainingConfig(steps=6, checkpoint_every=3, base_channels=4, batch_size=4, learning_starts=4,
                                target_sync_every=2, validation_every=0)  # no six-scene validation at the end
    collection = CollectorSettings(size=2, ray=True, weights_every=2, prioritised=True, env_factory=QUICK_ENV)
    (tmp_path / "straight").mkdir()
    straight = PushTrainer(config, tmp_path / "straight", collection)
    try:
        result = straight.train(show_progress=False)
    finally:
        straight.close()
    assert straight.agent.env_steps == 6 and result["episodes"] >= 2 and straight.agent.updates > 0
    priorities = straight.agent.replay.priorities[:6]
    assert len(set(priorities.round(6))) > 1  # the learner's TD errors set them (Ape-X: prioritised on the learner)

    (tmp_path / "stopped").mkdir()
    stopped = PushTrainer(config, tmp_path / "stopped", collection)
    try:
        first = stopped.train(show_progress=False, episodes=1)
    finally:
        stopped.close()
    assert first["episodes"] == 2 and (tmp_path / "stopped" / "checkpoint.pt").is_file()
    resumed = PushTrainer.resume(tmp_path / "stopped", collection=collection)
    try:
        second = resumed.train(show_progress=False)
    finally:
        resumed.close()
    assert second == result
    for name, tensor in straight.agent.online.state_dict().items():
        assert torch.equal(tensor, resumed.agent.online.state_dict()[name]), name
    assert (tmp_path / "straight" / "log.csv").read_text() == (tmp_path / "stopped" / "log.csv").read_text()
    assert np.array_equal(straight.agent.replay.priorities, resumed.agent.replay.priorities)
