"""How much does the DQN's result depend on its training seed?  The documented experiments
(docs/benchmarks.md), once per weight file.

Run from the repository root::

    python benchmarks/seeds.py WEIGHTS.pt [WEIGHTS.pt ...] [--workers 2] [--experiments NAME ...]

Each weight file is a push DQN (``pickcell train-push`` writes ``best.pt``, the checkpoint that
scored best on its procedural validation scenes; its ``.json`` sidecar must lie beside it), e.g.
the committed ``skills/policy/weights/push_dqn.pt`` and the ``best.pt`` of runs with other
``--seed`` s.  Each runs the DQN, alone, through the experiments of docs/benchmarks.md -- the same
episodes, seeds and jitter as ``pickcell eval`` (``cell.evaluation``), every scene one it never
trained on:

- ``challenging``: ``scenarios/challenging/`` under the paper's simulation protocol, 36 tests,
  jittered (test success, operations per test);
- ``mixed_tight``: ``scenarios/mixed_tight/``, robot protocol, 48 tests, jittered (completion,
  grasp success, action efficiency);
- ``clutter10``: ``scenarios/clutter10/``, robot protocol, 24 tests (test success, suction success).

It prints one line per weight file and experiment, then the mean ± sample standard deviation over
the weight files of each metric; the last line is one JSON object: ``{experiment: {metric:
{"values": [...], "mean": m, "sd": s}}}`` (sd is null with one file).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from cell.evaluation import evaluate, plan_episodes, summarise
from cell.scenario import WeightFiles
from cell.scenes.sources import scenario_files

ROOT = Path(__file__).resolve().parents[1]
#: name -> (scenario folder, protocol, episodes, jitter, metrics of the summary row reported).
EXPERIMENTS = {
    "challenging": ("scenarios/challenging", "paper-sim", 36, True, ("success_rate", "operations_per_test")),
    "mixed_tight": ("scenarios/mixed_tight", "paper-real", 48, True,
                    ("completion_rate", "grasp_success_rate", "action_efficiency")),
    "clutter10": ("scenarios/clutter10", "paper-real", 24, False, ("success_rate", "suction_success_rate")),
}


def run_experiment(name: str, weights: Path, workers: int) -> dict:
    """The DQN's summary row (``cell.evaluation.summarise``) of experiment ``name`` with ``weights``."""
    folder, protocol, episodes, jitter, _ = EXPERIMENTS[name]
    paths = scenario_files([str(ROOT / folder)])
    chosen = WeightFiles(policy=weights.resolve())
    planned = plan_episodes(paths, ["dqn"], episodes, 0, protocol, jitter, {"weights": chosen})
    return summarise(evaluate(planned, workers, show_progress=False))


def mean_and_sd(values: list[float]) -> dict:
    """``{"values", "mean", "sd"}`` (sample standard deviation; None for fewer than two values)."""
    return {"values": values, "mean": round(statistics.fmean(values), 4),
            "sd": round(statistics.stdev(values), 4) if len(values) > 1 else None}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("weights", nargs="+", type=Path, help="push DQN weight files (.pt with a .json beside)")
    parser.add_argument("--workers", type=int, default=2, help="processes per experiment (results do not depend on it)")
    parser.add_argument("--experiments", nargs="+", choices=list(EXPERIMENTS), default=list(EXPERIMENTS))
    args = parser.parse_args(argv)
    missing = [str(w) for w in args.weights if not w.is_file() or not w.with_suffix(".json").is_file()]
    if missing:
        parser.error(f"no weight file with its .json sidecar at: {', '.join(missing)}")
    values: dict[str, dict[str, list[float]]] = {name: {} for name in args.experiments}
    for weights in args.weights:
        for name in args.experiments:
            started = time.perf_counter()
            row = run_experiment(name, weights, args.workers)
            metrics = {metric: row[metric] for metric in EXPERIMENTS[name][4]}
            for metric, value in metrics.items():
                values[name].setdefault(metric, []).append(value)
            shown = ", ".join(f"{metric} {value}" for metric, value in metrics.items())
            print(f"{weights}  {name}: {shown}  ({time.perf_counter() - started:.0f} s)", flush=True)
    result = {name: {metric: mean_and_sd(v) for metric, v in metrics.items()} for name, metrics in values.items()}
    for name, metrics in result.items():
        shown = ", ".join(f"{metric} {m['mean']}" + (f" ± {m['sd']}" if m["sd"] is not None else "")
                          for metric, m in metrics.items())
        print(f"mean ± sd over {len(args.weights)} weight files, {name}: {shown}")
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
