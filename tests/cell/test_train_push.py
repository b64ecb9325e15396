"""The push DQN training loop: symmetries, checkpoints, validation with the best weights kept, and an
exact resume."""

from __future__ import annotations

import csv
import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import torch

from cell.envs.push_env import PushToPickEnv
from cell.errors import UserError
from cell.training.push_config import PushTrainingConfig
from cell.training.push_trainer import PushTrainer, validation_score
from cell.training.symmetries import Symmetries, _turn, symmetry_tables
from robots.layout import CameraMount
from skills.policy.actions import push_vector_image
from skills.policy.qnet import DEFAULT_WEIGHTS, load_weights
from skills.policy.replay import TransitionBatch

STAIRCASE = "scenarios/situations/staircase.yaml"


def test_symmetries_turn_the_push_with_the_patch():
    """Action ``tables[s, a]`` starts where ``a``'s start cell goes and pushes where ``a``'s push goes
    when the patch is turned by symmetry ``s`` (checked on marker images)."""
    tables, camera = symmetry_tables(), CameraMount().world_T_camera()
    for symmetry in range(8):
        assert np.array_equal(np.sort(tables[symmetry]), np.arange(8192))  # a permutation of the actions
        for action in (0, 1234, 3100, 5000, 7000, 8191):
            direction, (row, col) = action // 1024, divmod(action % 1024, 32)
            turned = int(tables[symmetry, action])
            start = np.zeros((32, 32))
            start[row, col] = 1.0
            assert np.argwhere(_turn(start, symmetry))[0].tolist() == list(divmod(turned % 1024, 32))
            assert np.argwhere(_turn(_arrow(direction, camera), symmetry)).tolist() == np.argwhere(
                _arrow(turned // 1024, camera)).tolist()


def test_symmetries_turn_the_next_allowed_actions_with_the_next_patch():
    """A push allowed next stays allowed as the push it becomes in the turned patch."""
    rng = np.random.default_rng(0)
    actions = rng.integers(8192, size=64)
    allowed = np.zeros((64, 8192), bool)
    allowed[np.arange(64), actions] = True  # each row allows the action it took, only
    batch = TransitionBatch(rng.random((64, 5, 32, 32), dtype=np.float32), actions, np.ones(64, np.float32),
                            rng.random((64, 5, 32, 32), dtype=np.float32), np.zeros(64, bool), allowed)
    turned = Symmetries(np.random.SeedSequence(1)).apply(batch)
    assert not np.array_equal(turned.actions, actions), "some rows were turned"
    assert np.array_equal(np.argmax(turned.next_allowed, axis=1), turned.actions)
    assert turned.next_allowed.sum() == 64


def _arrow(direction: int, world_T_camera: np.ndarray) -> np.ndarray:
    """A 5 x 5 image marking the centre and the pixel two steps along the push's image direction."""
    image = np.zeros((5, 5))
    d_row, d_col = push_vector_image(direction, world_T_camera)
    image[2, 2] = 1.0
    image[2 + round(2 * d_row), 2 + round(2 * d_col)] = 2.0
    return image


def tiny_config() -> PushTrainingConfig:
    """6 pushes, learning from the 4th; a validation every 2 updates and at the end, on 1 scene."""
    return PushTrainingConfig(steps=6, scenes="procedural", checkpoint_every=3, base_channels=4, batch_size=4,
                              learning_starts=4, target_sync_every=2, validation_every=2, validation_scenes=1)


@pytest.fixture
def quick_env(make_env) -> Callable[[], PushToPickEnv]:
    """Tests of 3 operations on the staircase scene (its first decision is a push), jittered."""
    return lambda: make_env(STAIRCASE, max_operations=3)


def test_an_interrupted_run_resumes_exactly(quick_env, tmp_path: Path):
    straight = PushTrainer(tiny_config(), tmp_path / "straight", env=quick_env(), validation_env=quick_env())
    (tmp_path / "straight").mkdir()
    result = straight.train(show_progress=False)
    straight.close()

    (tmp_path / "stopped").mkdir()
    stopped = PushTrainer(tiny_config(), tmp_path / "stopped", env=quick_env(), validation_env=quick_env())
    first = stopped.train(show_progress=False, episodes=1)  # as if stopped by Ctrl-C after an episode
    stopped.close()
    assert first["episodes"] == 1 and (tmp_path / "stopped" / "checkpoint.pt").is_file()
    assert stopped.agent.env_steps < 6

    resumed = PushTrainer.resume(tmp_path / "stopped", env=quick_env(), validation_env=quick_env())
    assert resumed.agent.env_steps == stopped.agent.env_steps and resumed.progress.episodes == 1
    assert resumed.agent.epsilon == stopped.agent.epsilon and len(resumed.agent.replay) == len(stopped.agent.replay)
    second = resumed.train(show_progress=False)
    assert second == result
    validations = straight.progress.validations
    assert resumed.progress.validations == validations
    updates = [row["updates"] for row in validations]  # after each episode that passed a multiple of 2 updates,
    assert updates == sorted(set(updates)) and updates[-1] == resumed.agent.updates == 3  # and at the end (once)
    pairs = zip(updates, updates[1:], strict=False)
    assert all(later // 2 > earlier // 2 or later == updates[-1] for earlier, later in pairs)
    assert result["best_validation"] in validations
    best = load_weights(tmp_path / "stopped" / "best.pt")
    for name, tensor in load_weights(tmp_path / "straight" / "best.pt").state_dict().items():
        assert torch.equal(tensor, best.state_dict()[name]), name
    rows = list(csv.DictReader((tmp_path / "stopped" / "validation.csv").read_text().splitlines()))
    assert len(rows) == len(validations) and sum(int(row["best"]) for row in rows) == 1
    for name, tensor in straight.agent.online.state_dict().items():
        assert torch.equal(tensor, resumed.agent.online.state_dict()[name]), name
    logs = [(tmp_path / run / "log.csv").read_text() for run in ("straight", "stopped")]
    assert logs[0] == logs[1]
    rows = list(csv.DictReader(logs[0].splitlines()))
    assert set(rows[0]) == {"step", "episode", "reward", "loss", "epsilon", "phi", "success"}
    assert any(row["loss"] for row in rows) and {row["reward"] for row in rows} <= {"1.0", "-1.0"}

    weights = resumed.write_results("pickcell train-push (test)")
    resumed.close()
    assert (tmp_path / "stopped" / "learning_curve.png").stat().st_size > 0
    model = load_weights(weights)
    assert model.base_channels == 4
    sidecar = (tmp_path / "stopped" / "push_dqn.json").read_text()
    assert '"command": "pickcell train-push (test)"' in sidecar and '"wall_seconds"' in sidecar


def test_validation_score_ranks_success_then_removals_then_fewer_operations():
    rows = [{"success_rate": 0.5, "mean_removed": 4.0, "mean_operations": 20.0},
            {"success_rate": 0.5, "mean_removed": 4.0, "mean_operations": 12.0},
            {"success_rate": 0.5, "mean_removed": 4.5, "mean_operations": 25.0},
            {"success_rate": 0.6, "mean_removed": 3.0, "mean_operations": 29.0}]
    assert sorted(rows, key=validation_score) == rows


def test_the_sensor_presets_and_resolution_of_a_run_survive_its_checkpoint(quick_env, tmp_path: Path):
    config = dataclasses.replace(tiny_config(), sensors=("ideal", "d435"), resolution=(160, 120))
    trainer = PushTrainer(config, tmp_path, env=quick_env(), validation_env=quick_env())
    trainer.save_checkpoint()
    trainer.close()
    resumed = PushTrainer.resume(tmp_path, env=quick_env(), validation_env=quick_env())
    assert resumed.config == config and resumed.config.sensors == ("ideal", "d435")
    assert resumed.config.resolution == (160, 120) and resumed.config.env_arguments()["resolution"] == (160, 120)
    resumed.close()


def test_a_fine_tuning_run_starts_from_the_given_weights_and_refuses_another_architecture(tmp_path):
    shipped = load_weights()
    config = dataclasses.replace(tiny_config(), base_channels=shipped.base_channels, init_weights=str(DEFAULT_WEIGHTS),
                                 epsilon_start=0.5)
    trainer = PushTrainer(config, tmp_path / "tune")
    for name, value in shipped.state_dict().items():
        assert torch.equal(trainer.agent.online.state_dict()[name], value), name
        assert torch.equal(trainer.agent.target.state_dict()[name], value), name
    assert trainer.agent.epsilon == 0.5
    fresh = PushTrainer(dataclasses.replace(config, init_weights=None), tmp_path / "fresh")
    assert not all(torch.equal(fresh.agent.online.state_dict()[n], v) for n, v in shipped.state_dict().items())
    with pytest.raises(UserError, match="push_dqn.pt: a push policy of .*this run's network"):
        PushTrainer(dataclasses.replace(config, base_channels=4), tmp_path / "other")
