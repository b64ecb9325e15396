"""``pickcell eval``: the paper's two experiments, push policies side by side on the same scenes
(the protocols and metrics: :mod:`cell.evaluation`)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from cell.backends import backend
from cell.commands.options import scenario_overrides
from cell.errors import UserError
from cell.evaluation import (
    METHOD_LABEL,
    POLICY_ALIASES,
    REPORTED_NAME,
    evaluate,
    format_table,
    mean_phi_by_operation,
    plan_episodes,
    summarise,
)
from cell.registry import EVAL_PROTOCOLS
from cell.report import plot_phi, write_json
from cell.scenario import load_scenario
from cell.scenes.sources import scenario_files


def eval_command(args: argparse.Namespace) -> int:
    """``pickcell eval SCENARIO... --policy NAME [...] --episodes N --protocol P [--seed N] [--out DIR]``
    (read when present: ``--workers N``, ``--jitter``, ``--ray [ADDRESS]``, ``--resolution WxH``,
    ``--sensor``, ``--backend``, ``--policy-weights``, ``--affordance-weights``)."""
    if args.protocol not in EVAL_PROTOCOLS:
        raise UserError(f"unknown protocol {args.protocol!r} (one of {', '.join(EVAL_PROTOCOLS)})")
    unknown = [p for p in args.policy if p not in POLICY_ALIASES]
    if unknown:
        raise UserError(f"unknown policy {unknown[0]!r} (one of {', '.join(POLICY_ALIASES)})")
    policies = list(dict.fromkeys(POLICY_ALIASES[p] for p in args.policy))
    paths = scenario_files(args.scenarios)
    overrides = {k: v for k, v in scenario_overrides(args).items() if k not in ("policy", "affordance")}
    # every file is valid, and can take the overrides, before the first test starts
    scenarios = [load_scenario(path).with_overrides(**overrides) for path in paths]
    for scenario in scenarios:
        if not backend(scenario.backend.kind).judged:
            raise UserError(f"pickcell eval judges every test by an oracle; {scenario.source} runs on the "
                            f"{scenario.backend.kind} backend, which has none (use --backend sim or ur-emulated)")
    workers, jitter = int(getattr(args, "workers", 1) or 1), bool(getattr(args, "jitter", False))
    episodes = plan_episodes(paths, policies, args.episodes, args.seed, args.protocol, jitter, overrides)
    started = time.perf_counter()
    rows = evaluate(episodes, workers, ray_address=getattr(args, "ray", None))
    by_policy = {REPORTED_NAME[p]: [r for r in rows if r["policy"] == REPORTED_NAME[p]] for p in policies}
    summary_rows = [summarise(policy_rows) for policy_rows in by_policy.values()]
    print(format_table(args.protocol, summary_rows))
    print(f"{len(rows)} tests on {len(paths)} scene file(s), seeds {args.seed}..{args.seed + args.episodes - 1}"
          f"{', jittered' if jitter else ''}; {time.perf_counter() - started:.0f} s wall", file=sys.stderr)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        resolution = overrides.get("resolution")
        write_json(out / "summary.json", {
            "protocol": args.protocol, "scenarios": [str(p) for p in paths], "episodes": args.episodes,
            "seed": args.seed, "jitter": jitter,
            "sensor": ",".join(sorted({s.cell.camera.sensor for s in scenarios})),
            "resolution": None if resolution is None else list(resolution), "rows": summary_rows})
        (out / "episodes.json").write_text(json.dumps(rows, indent=1) + "\n")
        plot_phi(out / "phi.png", {METHOD_LABEL[name]: mean_phi_by_operation(r) for name, r in by_policy.items()},
                 scenarios[0].perception.phi.threshold, f"{args.protocol}: mean Φ over the tests still running")
        print(f"summary: {out / 'summary.json'}", file=sys.stderr)
    return 0
