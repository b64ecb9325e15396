"""Training the Affordance ConvNet: seal-model labels, the training loop, checkpoints and --resume,
and the committed weights."""

from __future__ import annotations

import argparse
import shutil

import numpy as np
import pytest

from cell.commands.train import train_affordance_command
from cell.errors import UserError
from cell.models import CONVNET_WEIGHTS, make_affordance
from cell.scenes.failure_cases import FAILURE_CASES
from cell.training import affordance_loop
from cell.training.affordance import HELDOUT_DATA_NAME, TRAIN_DATA_NAME, WEIGHTS_NAME
from cell.training.affordance_labels import DataSettings, cached_labels, seal_outcome
from cell.training.affordance_loop import CHECKPOINT_NAME, TrainingState, TrainSettings, label_metrics, train
from cell.training.affordance_scenes import heldout_seeds, procedural_scenario
from robots.interface import SuctionOutcome
from robots.objects.library import split_of
from robots.pybullet import ObjectSpec
from skills.perception.convnet import ConvNetConfig, load_weights

SEALED = SuctionOutcome.SEALED.value
TINY = DataSettings(scenes=2, heldout_scenes=1)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A folder holding the label sets of two training scenes and one held-out scene."""
    folder = tmp_path_factory.mktemp("tiny")
    cached_labels(folder / TRAIN_DATA_NAME, TINY.training_seeds(), (), TINY, ConvNetConfig(), "train")
    cached_labels(folder / HELDOUT_DATA_NAME, heldout_seeds(1), (), TINY, ConvNetConfig(), "held out")
    return folder


def command_args(out, steps: int, resume: bool = False) -> argparse.Namespace:
    return argparse.Namespace(scenarios=[], out=str(out), resume=resume, steps=steps, seed=0, scenes=2,
                              heldout_scenes=1)


def copy_labels(source, target) -> None:
    target.mkdir(exist_ok=True)
    for name in (TRAIN_DATA_NAME, HELDOUT_DATA_NAME):
        shutil.copy(source / name, target / name)


def test_procedural_scenes_are_valid_and_hold_every_failure_case():
    names = " ".join(o.name for seed in range(30) for o in procedural_scenario(seed).objects)
    for marker in ("a", "cover", "tilted"):
        assert f"p0{marker}" in names or f"p1{marker}" in names
    assert len(FAILURE_CASES) == 3
    counts = [procedural_scenario(seed).object_count for seed in range(30)]
    assert min(counts) >= 4 and max(counts) <= 11


def test_half_the_scenes_are_products_of_the_training_split_and_held_out_ones_of_validation():
    for seeds, split in ((range(24), "train"), (heldout_seeds(24), "validation")):
        scenes = [procedural_scenario(seed) for seed in seeds]
        products = [s for s in scenes if s.name.startswith("products-")]
        assert 6 <= len(products) <= 18, len(products)
        assert {split_of(o.model) for s in products for o in s.objects} == {split}
    assert set(DataSettings(seed=3).training_seeds()).isdisjoint(heldout_seeds())


def test_isolated_box_top_seals_and_a_junction_does_not(make_cell):
    boxes = [ObjectSpec("lone", "box", (0.05, 0.05, 0.04), "red", (0.45, 0.1, None)),
             ObjectSpec("left", "box", (0.05, 0.05, 0.04), "blue", (0.55, -0.025, None)),
             ObjectSpec("right", "box", (0.05, 0.05, 0.04), "blue", (0.55, 0.025, None))]
    sim = make_cell(objects=boxes)
    frame = sim.robot.camera.capture()

    def pixel(x: float, y: float) -> tuple[int, int]:
        return tuple(int(round(v)) for v in frame.project(np.array([x, y, 0.04])))

    assert seal_outcome(sim, frame, pixel(0.45, 0.1)) == SEALED
    assert seal_outcome(sim, frame, pixel(0.55, 0.0)) == SuctionOutcome.TWO_OBJECTS.value
    assert seal_outcome(sim, frame, pixel(0.3, -0.2)) != SEALED  # the table


def test_a_tiny_training_run_reduces_the_loss(tiny_run):
    labels = cached_labels(tiny_run / TRAIN_DATA_NAME, TINY.training_seeds(), (), TINY, ConvNetConfig(), "train")
    settings = TrainSettings(steps=40, batch=2, learning_rate=3e-3, checkpoint_every=1000)
    state = TrainingState.fresh(TINY, settings, ConvNetConfig())
    before = label_metrics(state.model, labels, pos_weight=1.0)["loss"]
    state = train(state, labels, tiny_run / "loop.pt")
    assert state.step == 40 and (tiny_run / "loop.pt").is_file()
    assert label_metrics(state.model, labels, pos_weight=1.0)["loss"] < 0.6 * before


def test_ctrl_c_saves_a_checkpoint_before_leaving(tiny_run, tmp_path, monkeypatch):
    labels = cached_labels(tiny_run / TRAIN_DATA_NAME, TINY.training_seeds(), (), TINY, ConvNetConfig(), "train")
    real_batch, batches = affordance_loop.training_batch, []

    def interrupted_on_the_third(*args, **kwargs):
        batches.append(None)
        if len(batches) == 3:
            raise KeyboardInterrupt
        return real_batch(*args, **kwargs)

    monkeypatch.setattr(affordance_loop, "training_batch", interrupted_on_the_third)
    state = TrainingState.fresh(TINY, TrainSettings(steps=10, batch=2, checkpoint_every=1000), ConvNetConfig())
    with pytest.raises(KeyboardInterrupt):
        train(state, labels, tmp_path / CHECKPOINT_NAME)
    assert TrainingState.load(tmp_path / CHECKPOINT_NAME).step == 2


def test_resume_continues_exactly_and_the_command_writes_weights(tiny_run, tmp_path):
    straight, resumed = tmp_path / "straight", tmp_path / "resumed"
    copy_labels(tiny_run, straight)
    copy_labels(tiny_run, resumed)
    train_affordance_command(command_args(straight, steps=4))
    train_affordance_command(command_args(resumed, steps=3))
    train_affordance_command(command_args(resumed, steps=4, resume=True))
    expected = TrainingState.load(straight / CHECKPOINT_NAME).losses
    assert TrainingState.load(resumed / CHECKPOINT_NAME).losses == expected and len(expected) == 4
    sidecar = (resumed / WEIGHTS_NAME).with_suffix(".json").read_text()
    assert '"top1_convnet"' in sidecar and '"steps": 4' in sidecar
    load_weights(resumed / WEIGHTS_NAME)


def test_resume_without_or_with_a_corrupt_checkpoint_names_the_problem(tmp_path):
    with pytest.raises(UserError, match=f"no checkpoint {CHECKPOINT_NAME} in {tmp_path}"):
        train_affordance_command(command_args(tmp_path, steps=2, resume=True))
    (tmp_path / CHECKPOINT_NAME).write_bytes(b"not a checkpoint")
    with pytest.raises(UserError, match=f"{tmp_path / CHECKPOINT_NAME}: not a readable training checkpoint"):
        train_affordance_command(command_args(tmp_path, steps=2, resume=True))


def test_committed_weights_give_a_map_of_camera_shape(make_cell):
    assert CONVNET_WEIGHTS.is_file() and CONVNET_WEIGHTS.stat().st_size <= 10 * 2**20
    sim = make_cell(objects=[ObjectSpec("box", "box", (0.05, 0.05, 0.04), "red", (0.5, 0.0, None))])
    frame = sim.robot.camera.capture()
    affordance = make_affordance("convnet")(frame)
    assert affordance.shape == frame.shape and affordance.dtype == np.float32
    assert 0.0 <= float(affordance.min()) and float(affordance.max()) <= 1.0
