"""``pickcell train-affordance``: train the Affordance ConvNet in the simulator, labelled by the suction
seal model itself.

The parts, one module each:

* :mod:`cell.training.affordance_scenes`: the seeded procedural scenes (4-11 objects with the
  paper's failure cases) and their seeds (training runs, held-out);
* :mod:`cell.training.affordance_labels`: labelling the pixels of a scene's frame with the seal
  model, and the cached label sets;
* :mod:`cell.training.affordance_loop`: the training loop (sparse BCE), its checkpoint and resume;
* :mod:`cell.training.affordance_top1`: the top-1 suction success of affordance maps;
* this module: the command, the weights' sidecar and ``--install``.

Files in the output folder (``--out``, default ``runs/affordance``):

* ``train_labels.npz``, ``heldout_labels.npz``: the generated inputs and labels (a resumed run, or
  a new one with the same data settings, loads them instead of simulating again);
* ``checkpoint.pt``: model, optimiser, step, losses and RNG states, written atomically every
  ``checkpoint_every`` steps and on Ctrl-C; ``--resume`` continues from it exactly;
* ``affordance_convnet.pt`` + ``.json``: the final weights and their sidecar (how they were
  trained, the held-out metrics); ``--install`` copies them to ``skills/perception/weights/``.

``--resume`` takes the data and training settings from the checkpoint (only ``--steps`` can change,
e.g. to extend the run); a run without it starts afresh and overwrites the checkpoint.

Held-out evaluation (:func:`~cell.training.affordance_top1.top1_success`): on procedural scenes
whose seeds no training run uses, the fraction of scenes where the map's maximum over the workspace
is a pixel the seal model would seal; the analytic map and the ConvNet are judged on the same frames.

The defaults (400 scenes x 400 labels, 1500 steps of 8 crops, one CPU thread) took 11 min on a
shared 2-core machine: about 3.5 min of labelling, 6-7 min of training, 20 s of evaluation.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from dataclasses import asdict, replace
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from cell.errors import UserError
from cell.models import CONVNET_WEIGHTS
from cell.scenes.sources import refuse_shipped
from cell.training.affordance_labels import DataSettings, LabelSet
from cell.training.affordance_loop import (
    TrainingState,
    TrainSettings,
)
from cell.training.affordance_scenes import HELDOUT_SEED0, SEEDS_PER_RUN
from skills.perception.convnet import ConvNetConfig
from skills.weights import sidecar_path

DEFAULT_OUT = Path("runs/affordance")
WEIGHTS_NAME = CONVNET_WEIGHTS.name
TRAIN_DATA_NAME, HELDOUT_DATA_NAME = "train_labels.npz", "heldout_labels.npz"


def settings_from_args(args: argparse.Namespace) -> tuple[DataSettings, TrainSettings]:
    """The data and training settings a command line asks for (defaults where it says nothing)."""
    train_settings = TrainSettings()
    data = DataSettings(seed=args.seed, scenarios=tuple(str(s) for s in args.scenarios or ()))
    data = replace(data, scenes=getattr(args, "scenes", None) or data.scenes,
                   heldout_scenes=getattr(args, "heldout_scenes", None) or data.heldout_scenes)
    train_settings = replace(train_settings, steps=args.steps or train_settings.steps)
    if data.seed * SEEDS_PER_RUN + data.scenes > HELDOUT_SEED0:
        raise UserError(f"--seed {data.seed}: too large (the scene seeds would reach the held-out ones); "
                        f"use a seed below {HELDOUT_SEED0 // SEEDS_PER_RUN}")
    refuse_shipped(data.scenarios, "train-affordance")
    if not 1 <= data.scenes <= SEEDS_PER_RUN:
        raise UserError(f"--scenes {data.scenes}: give 1 to {SEEDS_PER_RUN} scenes")
    return data, train_settings


def initial_state(args: argparse.Namespace, checkpoint: Path) -> TrainingState:
    """With --resume the checkpoint's state, its settings included (a larger --steps extends the
    run), else a fresh state from the command line's settings."""
    if not args.resume:
        data, train_settings = settings_from_args(args)
        if checkpoint.is_file():
            print(f"starting afresh: {checkpoint} will be overwritten (--resume continues it)", file=sys.stderr)
        return TrainingState.fresh(data, train_settings, ConvNetConfig())
    state = TrainingState.load(checkpoint)
    if args.steps:
        state.train = replace(state.train, steps=args.steps)
    return state


def training_sidecar(state: TrainingState, labels: LabelSet, heldout: LabelSet, metrics: dict,
                     started: float, revision: str | None = None) -> dict:
    """How the weights were trained, for the sidecar (JSON-ready)."""
    losses = state.losses
    return {
        "trainer": "cell.training.affordance", "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
        "source_revision": revision,
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "labels": "suction seal model (SimCell.suction_label) at lift_point_from_pixel's cup pose",
        "data": asdict(state.data), "train": asdict(state.train),
        "seeds": {"training": labels.meta["seeds"], "heldout": heldout.meta["seeds"]},
        "train_labels": labels.counts(), "heldout_labels": heldout.counts(), "steps": state.step,
        "loss_first_100": round(float(np.mean(losses[:100])), 4) if losses else None,
        "loss_last_100": round(float(np.mean(losses[-100:])), 4) if losses else None,
        "heldout": metrics, "wall_seconds_this_session": round(time.perf_counter() - started, 1),
    }


def install(weights: Path, target: Path = CONVNET_WEIGHTS) -> None:
    """Copy ``weights`` and its sidecar to where ``make_affordance("convnet")`` loads them."""
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(weights, target)
    shutil.copyfile(sidecar_path(weights), sidecar_path(target))
    print(f"installed {target} (+ {sidecar_path(target).name})", file=sys.stderr)
