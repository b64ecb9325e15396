"""``pickcell train-push`` and ``pickcell train-affordance``: the training jobs of the cell's learned models."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import torch

from cell.errors import UserError
from cell.scenario import load_scenario
from cell.training.affordance import DEFAULT_OUT as AFFORDANCE_OUT
from cell.training.affordance import (
    HELDOUT_DATA_NAME,
    TRAIN_DATA_NAME,
    WEIGHTS_NAME,
    initial_state,
    install,
    training_sidecar,
)
from cell.training.affordance_labels import cached_labels
from cell.training.affordance_loop import CHECKPOINT_NAME, label_metrics, positive_weight, train
from cell.training.affordance_scenes import heldout_seeds
from cell.training.affordance_top1 import top1_success
from cell.training.collectors import CollectorSettings, checkpoint_collectors
from cell.training.device import place_agent, resolve_device
from cell.training.push_config import PushTrainingConfig
from cell.training.push_log import WINDOW
from cell.training.push_trainer import BEST_NAME, DEFAULT_OUT, PushTrainer
from cell.training.revision import source_revision
from skills.perception.analytic import analytic_affordance
from skills.perception.convnet import save_weights
from skills.weights import WeightsError


def train_push_command(args: argparse.Namespace) -> int:
    """``pickcell train-push [SCENARIO ...] [--out DIR] [--resume] [--steps N] [--seed N]`` (read when
    present: ``--envs N``, ``--ray [ADDRESS] --actors N``, ``--weights-every K``, ``--round-episodes M``,
    ``--pipeline``, ``--prioritised``, ``--validation-every``, ``--validation-scenes``, ``--sensors``,
    ``--resolution``, ``--device``)."""
    torch.set_num_threads(1)
    out = Path(args.out) if args.out else DEFAULT_OUT
    device = resolve_device(getattr(args, "device", None))
    try:
        collection = collection_from_args(args, out)
        if args.resume:
            trainer = PushTrainer.resume(out, args.steps, collection)
        else:
            if (out / "checkpoint.pt").exists():
                raise UserError(f"{out} already holds a run: continue it with --resume or choose another --out")
            config = PushTrainingConfig(
                steps=args.steps or PushTrainingConfig.steps,
                scenes=tuple(args.scenarios) if args.scenarios else PushTrainingConfig.scenes, seed=args.seed,
                validation_every=_option(args, "validation_every", PushTrainingConfig.validation_every),
                validation_scenes=_option(args, "validation_scenes", PushTrainingConfig.validation_scenes),
                sensors=getattr(args, "sensors", None), resolution=getattr(args, "resolution", None),
                init_weights=getattr(args, "init_weights", None),
                epsilon_start=_option(args, "epsilon_start", PushTrainingConfig.epsilon_start))
            trainer = PushTrainer(config, out, collection)
            out.mkdir(parents=True, exist_ok=True)
    except WeightsError as exc:
        raise UserError(str(exc)) from None
    place_agent(trainer.agent, device)
    trainer.command = " ".join(["pickcell", *sys.argv[1:]])
    try:
        result = trainer.train()
        weights = trainer.write_results(trainer.command)
    finally:
        trainer.close()
    best = result["best_validation"]
    print(f"{result['pushes']} pushes in {result['episodes']} episodes; success rate of the last {WINDOW}: "
          f"{_percent(result[f'success_rate_last_{WINDOW}'])}; weights {weights}"
          + ("" if best is None else f"; best on validation {out / BEST_NAME} (after {best['updates']} updates: "
             f"{_percent(best['success_rate'])} of {trainer.config.validation_scenes} scenes)"))
    return 130 if result["interrupted"] else 0


def collection_from_args(args: argparse.Namespace, out: Path) -> CollectorSettings | None:
    """How ``pickcell train-push`` collects: one environment (None), ``--envs N`` (N > 1) worker
    processes or ``--ray [ADDRESS]`` actors (``--actors N``).  With ``--resume`` the checkpoint says
    how the run was collected and fills what is left out (``--envs``, ``--actors``, ``--round-episodes``;
    a Ray run needs ``--ray`` again, to say where); asking otherwise is refused by the resume."""
    ray = getattr(args, "ray", None)
    envs, actors = getattr(args, "envs", None), getattr(args, "actors", None)
    rounds, pipeline = getattr(args, "round_episodes", None), bool(getattr(args, "pipeline", False))
    asked = None
    if ray is not None or (envs or 1) > 1:
        asked = CollectorSettings(size=(actors or 2) if ray is not None else envs, ray=ray is not None,
                                  ray_address=ray or None, weights_every=int(getattr(args, "weights_every", None) or 1),
                                  prioritised=bool(getattr(args, "prioritised", False)),
                                  round_episodes=int(rounds or 1), pipeline=pipeline)
    path = out / "checkpoint.pt"
    if not (args.resume and path.is_file()):
        for option, given in (("--round-episodes", rounds is not None), ("--pipeline", pipeline),
                              ("--prioritised", bool(getattr(args, "prioritised", False)))):
            if asked is None and given:
                what = "prioritised replay is" if option == "--prioritised" else "rounds are"
                raise UserError(f"{option}: {what} the parallel learner's; add --envs N (N > 1) or --ray")
        return asked
    saved = checkpoint_collectors(path)
    if saved is None:
        return asked
    before = CollectorSettings.from_state(saved, ray or None)
    if asked is None and before.ray:
        return None  # a Ray run resumes only with --ray (where the cluster is): refused by the resume
    base = before if asked is None else replace(asked, size=(actors if ray is not None else envs) or before.size)
    return replace(base, round_episodes=int(rounds or before.round_episodes), pipeline=pipeline or before.pipeline,
                   prioritised=bool(getattr(args, "prioritised", False)) or before.prioritised,
                   weights_every=int(getattr(args, "weights_every", None) or before.weights_every))


def train_affordance_command(args: argparse.Namespace) -> int:
    """``pickcell train-affordance [SCENARIO.yaml ...] [--out DIR] [--resume] [--steps N] [--seed S]``
    (extra options read when the parser has them: ``--scenes N``, ``--install``)."""
    started = time.perf_counter()
    device = resolve_device(getattr(args, "device", None))  # --device (cell/training/device.py)
    revision = source_revision()  # the code this session runs (HEAD may move on while it trains)
    out = Path(args.out or AFFORDANCE_OUT)
    checkpoint = out / CHECKPOINT_NAME
    state = initial_state(args, checkpoint)
    torch.set_num_threads(state.train.threads)
    out.mkdir(parents=True, exist_ok=True)
    scenarios = [load_scenario(path) for path in state.data.scenarios]
    config = state.model.config
    labels = cached_labels(out / TRAIN_DATA_NAME, state.data.training_seeds(), scenarios, state.data, config,
                           "training scenes")
    heldout = cached_labels(out / HELDOUT_DATA_NAME, heldout_seeds(state.data.heldout_scenes), (), state.data,
                            config, "held-out scenes")
    train(state, labels, checkpoint, device)
    model = state.model.eval()
    metrics = label_metrics(model, heldout, positive_weight(labels, state.train.max_pos_weight))
    top1 = top1_success({"analytic": analytic_affordance, "convnet": model.predict},
                        heldout_seeds(state.data.heldout_scenes), progress=True)
    metrics |= {f"top1_{name}": value for name, value in top1.items()}
    weights = save_weights(out / WEIGHTS_NAME, model, training_sidecar(state, labels, heldout, metrics, started,
                                                                        revision))
    print(json.dumps({"weights": str(weights), **metrics}))
    if getattr(args, "install", False):
        install(weights)
    return 0




def _option(args: argparse.Namespace, name: str, default: int) -> int:
    """``args.name`` where the parser has that option and it was given, else ``default``."""
    value = getattr(args, name, None)
    return default if value is None else value


def _percent(value: float | None) -> str:
    return "-" if value is None or math.isnan(value) else f"{value:.0%}"
