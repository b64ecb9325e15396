"""``pickcell run``: run a scenario's tree to the end with a live progress line, then write the report."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from cell.commands.options import scenario_overrides
from cell.scenario import Scenario, load_scenario

if TYPE_CHECKING:
    from cell.cell import Cell


def progress_line(cell: Cell) -> str:
    """One line of the run's state: objects picked, operations, Φ, times."""
    record = cell.record
    phi = f"{record.phi_history[-1]:.3f}" if record.phi_history else "  -  "
    total = cell.scenario.object_count
    clock = "sim" if getattr(cell.robot.clock, "simulated", False) else "robot clock"
    return (f"picked {record.lifts_succeeded}/{total}  ops {record.operations:3d} (pushes {record.pushes}, "
            f"lifts {record.lift_attempts})  Φ {phi}  {clock} "
            f"{cell.robot.clock.now():6.1f} s  "
            f"wall {cell.wall_seconds:5.1f} s")


def run_scenario(path: str | Path, seed: int | None = None, report_dir: Path | None = None, gui: bool = False,
                 live: bool = True, **options) -> dict:
    """Run one scenario; write ``report_dir`` (report.json, phi.png, tree.png, overlays/, run.gif).

    The file is read and checked first: the cell's own imports (torch, PyBullet) take seconds, and a
    bad file is refused before them."""
    scenario = path if isinstance(path, Scenario) else load_scenario(path)
    from cell.cell import Cell
    from cell.recording import RunRecorder
    from cell.report import map_outcomes, plot_phi, render_tree_png, tree_and_policy, write_json

    cell = Cell.from_scenario(scenario, seed=seed, gui=gui, **options)
    stream = sys.stderr
    recorder = None
    if report_dir is not None:
        report_dir.mkdir(parents=True, exist_ok=True)
        recorder = RunRecorder(cell, report_dir, film=cell.sim is not None)  # films need the simulator's view
        render_tree_png(cell.root, report_dir)
    interactive = live and stream.isatty()

    def show(c: Cell) -> None:
        if interactive:
            stream.write("\r\033[K" + progress_line(c))
        else:
            stream.write(progress_line(c) + "\n")
        stream.flush()

    started = time.perf_counter()
    try:
        cell.run(progress=show if live else None)
    except KeyboardInterrupt:
        cell.stop("interrupted by the user")  # the motion under way brakes smoothly before the report is taken
        raise
    finally:
        if interactive:
            stream.write("\n")
        report = cell.report()
        if report_dir is not None:
            write_json(report_dir / "report.json", report)
            plot_phi(report_dir / "phi.png", {"Φ of each map": report["phi_history"]}, cell.services.phi.threshold,
                     f"{cell.scenario.name}: Φ over operations\n{tree_and_policy(report)}",
                     outcomes=map_outcomes(report["events"]))
            recorder.write_animation(report)
        cell.close()
    report["wall_seconds_total"] = round(time.perf_counter() - started, 3)
    return report


def summary(report: dict) -> str:
    """The closing lines printed after a run: its verdict, the tree and policy, the counts, the times."""
    from cell.report import run_times, tree_and_policy, verdict  # the report's module loads the behaviours

    return (f"{report['scenario_name']} (seed {report['seed']}): {verdict(report)}\n"
            f"  {tree_and_policy(report)}, affordance {report['affordance']}, backend {report['backend']}\n"
            f"  objects {report['objects_total']}: sorted correctly {report['objects_sorted_correctly']}, "
            f"picked {report['objects_picked']}, lost {report['objects_lost']}\n"
            f"  operations {report['operations']} (pushes {report['pushes']}, lift attempts {report['lift_attempts']}, "
            f"lifts succeeded {report['lifts_succeeded']})\n"
            f"  {run_times(report)}")


def run_command(args: argparse.Namespace) -> int:
    """``pickcell run SCENARIO [--seed N] [--report DIR] [--gui]`` and the overrides (``--policy``,
    ``--affordance``, ``--sensor``, ``--backend``, ``--policy-weights``, ``--affordance-weights``)."""
    report_dir = Path(args.report) if args.report else None
    report = run_scenario(args.scenario, seed=args.seed, report_dir=report_dir, gui=args.gui,
                          **scenario_overrides(args))
    print(summary(report))
    if report_dir is not None:
        print(f"  report: {report_dir / 'report.json'}")
    return 0
