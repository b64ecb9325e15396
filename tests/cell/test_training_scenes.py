"""Training and test scenes stay apart, and every procedural generator builds scenes that rest.

The push DQN trains on procedural scenes only and keeps the checkpoint that scores best on a
separate procedural validation set; the shipped scenario files (``scenarios/**/*.yaml``) are the
test scenes.  Checked here: no training or validation scene is a shipped one, even moved or turned
(compared by a signature that a rigid move keeps: the objects' shapes and sizes and the distances
between their centres); the training sources never open a file under ``scenarios/``; the trainer
refuses the shipped sources; and the generated scenes settle in the workspace and hold still.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from cell.errors import UserError
from cell.scenario import load_scenario
from cell.scenes.products import ProductClutter
from cell.scenes.sources import (
    PROCEDURAL_SOURCES,
    TRAINING_SCENES,
    SceneJitter,
    ShippedScenes,
    make_scene_source,
    validation_seeds,
)
from cell.scenes.toy_blocks import TOYS, tight_arrangement
from cell.training.affordance import settings_from_args
from cell.training.push_config import PushTrainingConfig
from cell.training.push_trainer import PushTrainer, check_training_scenes
from robots.objects import OVERLAP_TOLERANCE, footprint, overlap_depth
from robots.objects.library import split_of

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SHIPPED = sorted(SCENARIOS.rglob("*.yaml"))
TRAINING_DRAWS = 30


def signature(objects) -> tuple:
    """What a rigid move of a scene keeps: the sorted (shape, size) of its objects and the sorted
    distances between their centres (x, y, z at rest), to 1 mm."""
    kinds = sorted((o.shape, tuple(round(s, 3) for s in o.size)) for o in objects)
    centres = np.array([[o.position[0], o.position[1], o.position[2] if o.position[2] is not None else o.size[2] / 2]
                        for o in objects])
    distances = np.linalg.norm(centres[:, None] - centres[None], axis=-1)[np.triu_indices(len(objects), 1)]
    return tuple(kinds), tuple(np.round(np.sort(distances), 3))


@pytest.fixture(scope="module")
def shipped() -> dict[tuple, str]:
    """The signature of every shipped scene with fixed objects -> its path under scenarios/."""
    scenarios = {path: load_scenario(path) for path in SHIPPED}
    return {signature(s.objects): str(path.relative_to(SCENARIOS)) for path, s in scenarios.items() if s.objects}


def test_the_signature_sees_a_shipped_scene_through_a_rigid_move(shipped):
    path = SCENARIOS / "situations" / "pairs.yaml"
    scenario = load_scenario(path)
    moved = SceneJitter(shift_m=0.01, turn_deg=10).apply(scenario, np.random.default_rng(1))
    assert moved.objects != scenario.objects and signature(moved.objects) == signature(scenario.objects)
    assert shipped[signature(moved.objects)] == "situations/pairs.yaml"


def test_no_training_or_validation_scene_is_a_shipped_one(shipped):
    assert len(shipped) >= 40  # challenging, situations, clutter10, mixed_tight and the single files
    draws = {f"training draw {seed}": TRAINING_SCENES.sample(np.random.default_rng(seed))
             for seed in range(TRAINING_DRAWS)}
    draws |= {f"validation scene {seed}": TRAINING_SCENES.sample(np.random.default_rng(seed))
              for seed in validation_seeds(PushTrainingConfig().validation_scenes)}
    names = {scenario.name for scenario in draws.values()}
    assert names == {"procedural_clutter", "procedural_packed", "procedural_tight"}  # every kind was drawn
    for what, scenario in draws.items():
        assert signature(scenario.objects) not in shipped, f"{what} is {shipped[signature(scenario.objects)]}"
    training = {signature(draws[f"training draw {seed}"].objects) for seed in range(TRAINING_DRAWS)}
    assert not any(signature(draws[f"validation scene {s}"].objects) in training
                   for s in validation_seeds(PushTrainingConfig().validation_scenes))


def test_the_training_sources_never_open_a_scenario_file():
    opened: list[str] = []
    recording = [False]

    def hook(event: str, args: tuple) -> None:
        if recording[0] and event == "open" and isinstance(args[0], (str, bytes, Path)):
            opened.append(str(Path(args[0] if not isinstance(args[0], bytes) else args[0].decode()).resolve()))

    sys.addaudithook(hook)  # audit hooks cannot be removed: this one only records while the flag is set
    recording[0] = True
    try:
        for name in PROCEDURAL_SOURCES:
            source = make_scene_source(name)
            for seed in (0, 1, *validation_seeds(2)):
                source.sample(np.random.default_rng(seed))
        shipped_reads = len(opened)
        ShippedScenes.from_paths([SCENARIOS / "demo.yaml"])  # the hook sees a file that is read
    finally:
        recording[0] = False
    scenario_dir = str(SCENARIOS.resolve())
    assert not [p for p in opened[:shipped_reads] if p.startswith(scenario_dir)]
    assert str((SCENARIOS / "demo.yaml").resolve()) in opened[shipped_reads:]


@pytest.mark.parametrize("scenes", ["shipped", "mixed", ("scenarios/challenging",),
                                    ("scenarios/mixed_tight/mixed_tight_01.yaml",)])
def test_the_trainer_refuses_the_shipped_scenes(scenes):
    with pytest.raises(UserError, match="shipped test scene|draws the shipped test scenes"):
        check_training_scenes(scenes)
    with pytest.raises(UserError):
        PushTrainer(PushTrainingConfig(scenes=scenes), Path("unused"))


def test_train_affordance_refuses_the_shipped_scenes(tmp_path):
    args = argparse.Namespace(scenarios=["scenarios/clutter10"], out=str(tmp_path), resume=False, steps=1, seed=0)
    with pytest.raises(UserError, match="clutter10/bricks.yaml: a shipped test scene"):
        settings_from_args(args)


def test_the_trainer_takes_procedural_scenes_and_the_users_own_files(tmp_path):
    assert PushTrainingConfig().scenes in PROCEDURAL_SOURCES
    for name in PROCEDURAL_SOURCES:
        check_training_scenes(name)
    own = tmp_path / "mine.yaml"
    shutil.copy(SCENARIOS / "demo.yaml", own)
    check_training_scenes((str(own),))
    with pytest.raises(UserError, match="--seed 2147483648"):
        PushTrainer(PushTrainingConfig(seed=validation_seeds(1).start), tmp_path)


@pytest.mark.parametrize("name", PROCEDURAL_SOURCES[1:])
def test_each_procedural_source_settles_in_the_workspace(settle, name):
    source = make_scene_source(name)
    for seed in range(3):
        scenario = source.sample(np.random.default_rng(seed))
        problems = settle(scenario.object_specs(), scenario.layout()).problems()
        assert not problems, f"{name} draw {seed}: {problems}"


def test_tight_arrangements_rest_as_placed_and_hold_every_toy(settle):
    seen = set()
    for seed in range(8):
        arrangement = tight_arrangement(np.random.default_rng(100 + seed), count=3 + seed % 6)
        assert len(arrangement.objects) == 3 + seed % 6
        seen |= {o.name.rstrip("0123456789") for o in arrangement.objects}
        problems = settle(arrangement.objects).problems(shift_m=0.005)
        assert not problems, f"arrangement {seed}: {problems}"
    draws = [tight_arrangement(np.random.default_rng(seed)) for seed in range(40)]
    seen |= {o.name.rstrip("0123456789") for a in draws for o in a.objects}
    singles = {t for t in TOYS if t not in ("stacked", "leaning")}
    toys = {"lean_board", "lean_support", "stack_base", "stack_top", *singles}
    assert seen == toys


def test_product_scenes_draw_training_identities_and_their_validation_scenes_validation_ones():
    source = make_scene_source("products")
    for validation, split in ((False, "train"), (True, "validation")):
        for seed in range(4):
            scenario = source.sample(np.random.default_rng(seed), validation=validation)
            models = [o.model for o in scenario.objects]
            assert 6 <= len(models) <= 9 and all(o.shape == "model" for o in scenario.objects)
            assert {split_of(m) for m in models} == {split}, (seed, models)
            assert len({m.split(":")[1] for m in models}) >= 2  # mixed families
    with pytest.raises(ValueError, match="not a training split"):
        ProductClutter(split="everyday:test").sample(np.random.default_rng(0), validation=True)


def test_product_scenes_are_clutters_of_touching_and_stacked_products():
    touching = stacked = 0
    for seed in range(6):
        objects = make_scene_source("products").sample(np.random.default_rng(seed)).objects
        resting = [o for o in objects if o.position[2] is None]
        stacked += len(objects) - len(resting)
        outlines = [footprint(o) for o in resting]
        depths = [overlap_depth(a, b) for i, a in enumerate(outlines) for b in outlines[i + 1:]]
        assert max(depths) <= OVERLAP_TOLERANCE  # none starts inside another
        touching += sum(d > -0.002 for d in depths)  # outlines within 2 mm
    assert touching >= 12 and stacked >= 2, (touching, stacked)
