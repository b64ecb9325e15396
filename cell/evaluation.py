"""``pickcell eval``: the paper's two experiments, push policies side by side on the same scenes.

Episode k of every policy runs scenario file k mod n (files in the order given, folders sorted)
with seed ``--seed + k``, so the policies meet the same scenes; with ``--jitter`` each explicit
scene is also moved by a small rigid jitter drawn from that seed (the same for every policy).  Each
episode is one run of the real behaviour tree through :class:`~cell.cell.Cell`.

- ``paper-sim`` (paper, "Experiment of DQN Performance in Simulation Environment"): the object at
  p_M is removed when Φ passes 0.85; a test succeeds when 5 are removed within 30 operations.
  Metrics: operations per test, Φ increment per push (mean over pushes of the Φ after minus the Φ
  before; a push that spends the last operation has no Φ after and is left out), test success rate.
- ``paper-real`` (paper, "Robotic Experiments"): every lift is real (the simulated seal); a test
  fails after 3 failed lifts in a row at the same object and succeeds when all objects are lifted
  (into their bins).  Metrics: objects grasped per test (distinct objects that ended in a bin),
  suction success rate (lifts succeeded / lift attempts, over all tests), test success rate.
  Policy ``none`` (reported as ``static``) is the static affordance map; ``dqn`` and ``random``
  are active exploration.

Beside the paper's, the metrics push-grasp benchmarks report (both protocols, pooled over the
tests): ``completion_rate`` (tests whose every object ended in a bin, or was removed),
``grasp_success_rate`` (lifts succeeded / lift attempts, both grasp modes) and
``grasp_success_rate_by_mode`` (every grasp mode of ``skills.grasp_modes`` apart;
``suction_success_rate`` is the suction mode's), and ``action_efficiency`` (objects picked /
operations).  The counts per grasp mode are the run record's (the report's
``lift_attempts_by_mode`` and ``lifts_succeeded_by_mode``).

``--out DIR`` receives ``summary.json`` (README, *Contracts*: ``protocol`` and one row per policy),
``episodes.json`` (one row per episode) and ``phi.png`` (mean Φ at each evaluated map, the paper's
"Metric Over Operations").  ``--workers N`` runs episodes in N processes; the results do not
depend on N.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import multiprocessing
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cell.envs.scenes import DEFAULT_JITTER, paper_sim, scenario_files
from cell.errors import UserError
from cell.registry import EVAL_PROTOCOLS
from cell.report import plot_phi, write_json
from cell.scenario import Weights, at_resolution, load_scenario
from skills.grasp_modes import grasp_mode_names

#: Names the command accepts for a policy -> the name the cell knows.
POLICY_ALIASES = {"static": "none", "none": "none", "random": "random", "dqn": "dqn"}
#: How a policy is reported (the cell's name -> the paper's).
REPORTED_NAME = {"none": "static", "random": "random", "dqn": "dqn"}
METHOD_LABEL = {"static": "Static affordance", "random": "Random operation", "dqn": "DQN (our model)"}


@dataclass(frozen=True)
class Episode:
    """One test to run: ``policy`` (the cell's name) on scenario ``path`` with ``seed``."""

    index: int
    policy: str
    path: str
    seed: int
    protocol: str
    jitter: bool
    sensor: str | None = None
    backend: str | None = None  # None: the scenario's
    weights: Weights | None = None  # None: the scenario's (``--policy-weights`` / ``--affordance-weights``)
    resolution: tuple[int, int] | None = None  # None: the scenario's camera (``--resolution``)


def plan_episodes(paths: Sequence[Path], policies: Sequence[str], episodes: int, seed: int, protocol: str,
                  jitter: bool, sensor: str | None = None) -> list[Episode]:
    """Episode k of every policy on file k mod len(paths) with seed ``seed + k``, policy by policy
    (``sensor``: the camera preset of every test, None for each scenario's own)."""
    return [Episode(k, policy, str(paths[k % len(paths)]), seed + k, protocol, jitter, sensor)
            for policy in policies for k in range(episodes)]


def run_episode(episode: Episode) -> dict:
    """Run one test through the cell; its per-episode row (no event log)."""
    from cell.cell import Cell

    scenario = load_scenario(episode.path)
    if episode.protocol == "paper-sim":
        scenario = paper_sim(scenario)
    if episode.jitter:
        scenario = DEFAULT_JITTER.apply(scenario, np.random.default_rng(episode.seed))
    with Cell(scenario, seed=episode.seed, policy=episode.policy, protocol=episode.protocol,
              sensor=episode.sensor, backend=episode.backend, weights=episode.weights,
              resolution=episode.resolution) as cell:
        report = cell.run()
    return {
        "policy": REPORTED_NAME[episode.policy],
        "episode": episode.index,
        "scenario": episode.path,
        "scenario_name": report["scenario_name"],
        "seed": episode.seed,
        "sensor": report["sensor"],
        **{key: report[key] for key in ("success", "stop_reason", "operations", "pushes", "lift_attempts",
                                        "lifts_succeeded", "lift_attempts_by_mode", "lifts_succeeded_by_mode",
                                        "objects_total", "objects_picked", "objects_removed",
                                        "objects_lost", "phi_history", "sim_seconds", "wall_seconds")},
        "phi_increments": phi_increments(report["events"]),
    }


def phi_increments(events: Iterable[dict]) -> list[float]:
    """Φ after minus Φ before, for every push followed by another evaluated map."""
    increments, before, pushed = [], None, False
    for event in events:
        if event["event"] == "phi":
            if pushed and before is not None:
                increments.append(round(event["phi"] - before, 4))
            before, pushed = event["phi"], False
        elif event["event"] == "push":
            pushed = True
    return increments


def _rate(succeeded: int, attempts: int) -> float | None:
    return round(succeeded / attempts, 4) if attempts else None


def grasp_metrics(rows: Sequence[dict]) -> dict:
    """The push-grasp benchmark metrics of a policy's episode rows, pooled over the tests:
    ``completion_rate``, ``grasp_success_rate`` (and ``..._by_mode``), ``action_efficiency``,
    and the suction mode's ``suction_success_rate``."""
    attempts = dict.fromkeys(grasp_mode_names(), 0)
    succeeded = dict(attempts)
    for row in rows:
        for mode, n in row["lift_attempts_by_mode"].items():
            attempts[mode] = attempts.get(mode, 0) + n
        for mode, n in row["lifts_succeeded_by_mode"].items():
            succeeded[mode] = succeeded.get(mode, 0) + n
    picked = [row["objects_picked"] + row["objects_removed"] for row in rows]
    operations = sum(row["operations"] for row in rows)
    completed = [row["objects_total"] > 0 and p >= row["objects_total"] for row, p in zip(rows, picked, strict=True)
                 if "objects_total" in row]
    return {
        "completion_rate": _mean(completed) if completed else None,
        "grasp_success_rate": _rate(sum(succeeded.values()), sum(attempts.values())),
        "grasp_success_rate_by_mode": {mode: _rate(succeeded.get(mode, 0), n) for mode, n in attempts.items()},
        "suction_success_rate": _rate(succeeded.get("suction", 0), attempts.get("suction", 0)),
        "action_efficiency": round(sum(picked) / operations, 4) if operations else None,
        "lift_attempts_by_mode": attempts,
        "lifts_succeeded_by_mode": succeeded,
    }


def summarise(rows: Sequence[dict]) -> dict:
    """One policy's metrics over its episode rows (the README's summary row, plus a few counts)."""
    increments = [d for row in rows for d in row["phi_increments"]]
    grasps = grasp_metrics(rows)
    return {
        "policy": rows[0]["policy"],
        "episodes": len(rows),
        "success_rate": _mean(row["success"] for row in rows),
        "operations_per_test": _mean(row["operations"] for row in rows),
        "phi_increment_per_push": _mean(increments) if increments else None,
        "objects_per_test": _mean(row["objects_picked"] + row["objects_removed"] for row in rows),
        "suction_success_rate": grasps.pop("suction_success_rate"),
        **grasps,
        "pushes_per_test": _mean(row["pushes"] for row in rows),
        "lift_attempts_per_test": _mean(row["lift_attempts"] for row in rows),
        "wall_seconds": round(sum(row["wall_seconds"] for row in rows), 1),
    }


def _mean(values: Iterable[float]) -> float:
    return round(float(np.mean([float(v) for v in values])), 4)


def mean_phi_by_operation(rows: Sequence[dict]) -> list[float]:
    """Mean Φ of the i-th evaluated map over the episodes that got that far, for each i."""
    longest = max(len(row["phi_history"]) for row in rows)
    return [float(np.mean([row["phi_history"][i] for row in rows if len(row["phi_history"]) > i]))
            for i in range(longest)]


def format_table(protocol: str, summary_rows: Sequence[dict]) -> str:
    """The paper's table: Table I for paper-sim, the comparison of Fig. "Comparison results" for paper-real."""
    if protocol == "paper-sim":
        title = "SIMULATION RESULT OF RANDOM OPERATION AND DQN"
        columns = ("Operation times", "Metric Φ increment", "Test success rate")
        cells = [(f"{r['operations_per_test']:.1f}", _number(r["phi_increment_per_push"], "{:.4f}"),
                  f"{r['success_rate']:.1%}") for r in summary_rows]
    else:
        title = "ROBOTIC EXPERIMENT: STATIC AFFORDANCE VS ACTIVE EXPLORATION"
        columns = ("Objects grasped per test", "Suction success rate", "Test success rate", "Completion",
                   f"Grasp success ({' / '.join(grasp_mode_names())})", "Objects / operation")
        cells = [(f"{r['objects_per_test']:.2f}", _number(r["suction_success_rate"], "{:.1%}"),
                  f"{r['success_rate']:.1%}", _number(r.get("completion_rate"), "{:.1%}"), _grasp_cell(r),
                  _number(r.get("action_efficiency"), "{:.2f}")) for r in summary_rows]
    names = [f"{METHOD_LABEL[r['policy']]} ({r['episodes']})" for r in summary_rows]
    widths = [max(len("Method (tests)"), *map(len, names))] + [
        max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(columns)]
    lines = [title, _row(["Method (tests)", *columns], widths), "-+-".join("-" * w for w in widths)]
    lines += [_row([name, *row], widths) for name, row in zip(names, cells, strict=True)]
    return "\n".join(lines)


def _grasp_cell(row: dict) -> str:
    """"overall (suction / fingers)" grasp success, "-" where a mode made no attempt."""
    by_mode = row.get("grasp_success_rate_by_mode") or {}
    modes = " / ".join(_number(by_mode.get(mode), "{:.0%}") for mode in grasp_mode_names())
    return f"{_number(row.get('grasp_success_rate'), '{:.1%}')} ({modes})"


def _row(values: Sequence[str], widths: Sequence[int]) -> str:
    return " | ".join(v.ljust(w) if i == 0 else v.rjust(w) for i, (v, w) in enumerate(zip(values, widths, strict=True)))


def _number(value: float | None, form: str) -> str:
    return "-" if value is None else form.format(value)


def evaluate(episodes: Sequence[Episode], workers: int = 1, show_progress: bool = True) -> list[dict]:
    """Run ``episodes`` (in ``workers`` processes when > 1); the rows in the order of ``episodes``."""
    from tqdm import tqdm

    bar = tqdm(total=len(episodes), unit="test", desc="eval", disable=not show_progress)
    rows: list[dict] = []
    try:
        if workers <= 1:
            _one_thread()
            for episode in episodes:
                rows.append(run_episode(episode))
                bar.update(1)
        else:
            context = multiprocessing.get_context("spawn")
            with context.Pool(workers, initializer=_one_thread) as pool:
                for row in pool.imap(run_episode, episodes):
                    rows.append(row)
                    bar.update(1)
    finally:
        bar.close()
    return rows


def _one_thread() -> None:
    """Each episode process uses one core (the Q-network and the affordance model)."""
    import torch

    torch.set_num_threads(1)


def eval_command(args: argparse.Namespace) -> int:
    """``pickcell eval SCENARIO... --policy NAME [...] --episodes N --protocol P [--seed N] [--out DIR]``
    (read when present: ``--workers N``, ``--jitter``, ``--ray [ADDRESS]``, ``--resolution WxH``)."""
    if args.protocol not in EVAL_PROTOCOLS:
        raise UserError(f"unknown protocol {args.protocol!r} (one of {', '.join(EVAL_PROTOCOLS)})")
    unknown = [p for p in args.policy if p not in POLICY_ALIASES]
    if unknown:
        raise UserError(f"unknown policy {unknown[0]!r} (one of {', '.join(POLICY_ALIASES)})")
    policies = list(dict.fromkeys(POLICY_ALIASES[p] for p in args.policy))
    paths = scenario_files(args.scenarios)
    scenarios = [load_scenario(path) for path in paths]  # every file is valid before the first test starts
    workers, jitter = int(getattr(args, "workers", 1) or 1), bool(getattr(args, "jitter", False))
    sensor = getattr(args, "sensor", None)
    episodes = plan_episodes(paths, policies, args.episodes, args.seed, args.protocol, jitter, sensor)
    backend = getattr(args, "backend", None)
    if backend == "ur" or (backend is None and any(s.backend.kind == "ur" for s in scenarios)):
        raise UserError("pickcell eval judges every test by an oracle; a real cell (backend ur) has none "
                        "(use --backend sim or ur-emulated)")
    if backend is not None:
        episodes = [dataclasses.replace(e, backend=backend) for e in episodes]
    from cell.cli import weights_option

    if (weights := weights_option(args)) is not None:
        episodes = [dataclasses.replace(e, weights=weights) for e in episodes]
    if (resolution := getattr(args, "resolution", None)) is not None:
        for scenario in scenarios:
            at_resolution(scenario, resolution)  # every file can decide at it before the first test starts
        episodes = [dataclasses.replace(e, resolution=resolution) for e in episodes]
    started = time.perf_counter()
    if getattr(args, "ray", None) is not None:  # hook: Ray tasks instead of local processes (cell/distributed.py)
        from cell.distributed import evaluate_on_ray

        rows = evaluate_on_ray(episodes, args.ray)
    else:
        rows = evaluate(episodes, workers)
    by_policy = {REPORTED_NAME[p]: [r for r in rows if r["policy"] == REPORTED_NAME[p]] for p in policies}
    summary_rows = [summarise(policy_rows) for policy_rows in by_policy.values()]
    print(format_table(args.protocol, summary_rows))
    print(f"{len(rows)} tests on {len(paths)} scene file(s), seeds {args.seed}..{args.seed + args.episodes - 1}"
          f"{', jittered' if jitter else ''}; {time.perf_counter() - started:.0f} s wall", file=sys.stderr)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "summary.json", {
            "protocol": args.protocol, "scenarios": [str(p) for p in paths], "episodes": args.episodes,
            "seed": args.seed, "jitter": jitter,
            "sensor": sensor or ",".join(sorted({s.cell.camera.sensor for s in scenarios})),
            "resolution": None if resolution is None else list(resolution), "rows": summary_rows})
        (out / "episodes.json").write_text(json.dumps(rows, indent=1) + "\n")
        plot_phi(out / "phi.png", {METHOD_LABEL[name]: mean_phi_by_operation(r) for name, r in by_policy.items()},
                 scenarios[0].perception.phi_threshold, f"{args.protocol}: mean Φ over the tests still running")
        print(f"summary: {out / 'summary.json'}", file=sys.stderr)
    return 0
