"""``pickcell calibrate``: calibrate a cell's camera and write the calibration file."""

from __future__ import annotations

import argparse
import math

from cell.calibration import calibrate_cell
from cell.errors import UserError
from cell.scenario import load_scenario
from skills.calibration import MIN_VIEWS, CalibrationError, Chessboard, write_calibration


def calibrate_command(args: argparse.Namespace) -> int:
    """``pickcell calibrate SCENARIO.yaml [--backend KIND] --poses N --out FILE``: calibrate the scenario's cell."""
    if args.poses < MIN_VIEWS:  # said before a cell is built and moved for nothing
        raise UserError(f"pickcell calibrate: --poses {args.poses}: the eye-to-hand calibration needs at least "
                        f"{MIN_VIEWS} views")
    scenario = load_scenario(args.scenario).with_overrides(backend=getattr(args, "backend", None) or "sim")
    board = Chessboard()
    try:
        outcome = calibrate_cell(scenario, args.poses, seed=args.seed, board=board)
    except CalibrationError as error:
        raise UserError(f"pickcell calibrate {args.scenario}: {error}") from None
    for line in outcome.collection.skipped:
        print(f"  skipped {line}")
    path = write_calibration(args.out, outcome.result, outcome.world_T_base, board, outcome.intrinsics)
    print(f"calibration: {outcome.result.summary()}")
    error = (f"{outcome.position_error_m * 1000:.2f} mm, {math.degrees(outcome.rotation_error_rad):.3f} deg")
    if outcome.truth_known:
        print(f"  {scenario.backend.kind} cell, error against the true camera pose: {error}")
    else:
        print(f"  distance from the cell file's nominal camera mount: {error}")
    print(f"  wrote {path}")
    return 0
