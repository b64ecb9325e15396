"""Every ``everyday:test`` product picked alone: isolated lift success per family, and why lifts fail.

Run from the repository root: ``python benchmarks/objects.py [--identities N] [--yaws 5] [--seed 0]
[--workers 2] [--families bottles,mugs]``.  Each identity of ``everyday:test`` (30 per family; the
first ``--identities`` of each family with the option) is placed alone near the middle of the
workspace at ``--yaws`` random yaws (a seeded draw per identity) and picked by the active tree
without a push policy (``active_pick_and_sort``, ``policy: none``): it lifts by suction where Φ
passes and pinches with the fingers where it does not or after a failed suction lift, and never
pushes.  That tree, not ``static_pick_and_sort`` (suction only), because it is the cell's own
choice between the two modes; without pushes, because a lone object gives a push nothing to part
and a push would only move the test.  The protocol is the paper's robot test (``paper-real``: 3
failed lifts in a row end it); a test succeeds when the object ends in its class's bin.

An identity counts toward ``isolated_lift_success`` when its geometry, resting as the library
makes it, offers the hand a grasp (:func:`graspable`): a face the cup seals on that the hand can
come down to (the seal model's verdict, cup straight down, on a 4 mm grid over the object's top,
with the palm clear of the object), or a horizontal width that fits the fingers' opening with
margin (``finger_max_width`` less 2 x ``MIN_MARGIN``) and a height the pads can hold
(``GRIP_LEVELS[0] + MIN_OVERLAP``).  Nothing of it comes from the outcome.

Each failed lift is counted under its reason (the ``lift_failed`` event's, by :func:`reason_of`);
a failed test without a failed lift under the reason the cell gave for taking no grasp (each
mode's answer on the last frame) or for ending.  ``unreasoned_failures`` counts failed tests of
which the cell named no reason, and failed lifts whose reason fits none of :data:`REASONS`.

Then the cost of an operation: a 10-model scene (``everyday:test``) beside a 10-block one, the
same drop, one cell each built again per repeat, the same active tree (DQN) run for
``--ops`` operations; ``operation_ratio`` is the models' median seconds per operation over the
blocks' (the issue's target: at most 1.5).

The last line is one JSON object: ``isolated_lift_success`` (over the graspable identities'
tests), ``by_family`` (tests, graspable, success, suction and finger lift success, failure reasons
counted), ``unreasoned_failures``, ``failure_reasons`` (all families), ``ungraspable`` (the
identities left out and why), ``operation_s_models``, ``operation_s_blocks``, ``operation_ratio``,
``wall_s``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robots.objects.library import FAMILIES, split_members  # noqa: E402

CLASSES = ("red", "green", "blue", "yellow")
SORT = {"red": "left", "yellow": "left", "green": "right", "blue": "right"}
#: Where the lone object stands: the workspace's middle, moved by up to this much along x and y, m.
PLACE_JITTER = 0.04
#: Operations of each isolated test (3 failed lifts in a row end it sooner).
TEST_OPERATIONS = 6
#: Failure reasons, by a phrase of the cell's message (first match wins).
REASONS = (
    ("rim over an edge", "rim over an edge"), ("curvature beyond the bellows", "curvature beyond the bellows"),
    ("surface too small", "surface too small"), ("rim over two objects", "rim over two objects"),
    ("tilted", "surface tilted"), ("too heavy", "too heavy"), ("no contact", "no contact"), ("leak", "leak"),
    ("did not come between the fingers", "did not come between the fingers"),
    ("slipped out", "slipped out of the hand"), ("closed on nothing", "fingers closed on nothing"),
    ("fingers did not open", "fingers could not open"), ("fingers could not open", "fingers could not open"),
    ("full travel without touching", "cup found no surface"), ("would move at", "arm motion refused"),
    ("unreachable", "arm cannot reach"), ("no IK", "arm cannot reach"), ("joint limit", "arm cannot reach"),
    ("collid", "hand collides"), ("would not rest on one surface", "lift point off one surface"),
    ("palm", "hand cannot come down"), ("cannot come down", "hand cannot come down"),
)


def reason_of(message: str) -> str | None:
    """The named reason of a cell's failure message, or None when it names none of :data:`REASONS`."""
    text = message.lower()
    return next((name for phrase, name in REASONS if phrase.lower() in text), None)


def scenario_of(identity: str, yaw_deg: float, xy: tuple[float, float], cls: str):
    from cell.scenario import parse_scenario

    data = {"name": f"alone {identity}", "tree": "active_pick_and_sort", "policy": "none", "protocol": "paper-real",
            "objects": [{"name": "product", "shape": "model", "model": identity, "class": cls,
                         "position": [round(xy[0], 4), round(xy[1], 4)], "yaw_deg": round(yaw_deg, 2)}],
            "sort": SORT, "limits": {"max_operations": TEST_OPERATIONS}}
    return parse_scenario(data, f"benchmarks/objects.py {identity} at {yaw_deg:.0f} deg")


def no_grasp_reason(cell) -> str:
    """Why neither mode takes a grasp in a fresh frame of ``cell`` (the arm at its observation pose)."""
    from skills.grasp_modes import GraspView
    from skills.perception.phi import evaluate_phi

    frame = cell.robot.camera.capture()
    phi = evaluate_phi(cell.services.affordance(frame), cell.services.phi, frame)
    view = GraspView(frame, phi, cell.services.layout.workspace_bounds(), lambda cls: True)
    said = []
    for name, mode in cell.services.grasp_modes.items():
        choice = mode.choose(view)
        said.append(f"{name}: {choice}" if isinstance(choice, str) else
                    f"{name}: a grasp scoring {getattr(choice.target, 'score', float('nan')):.2f}")
    return f"Φ {phi.phi:.2f}; " + "; ".join(said)


def run_test(job: tuple[str, float, tuple[float, float], str]) -> dict:
    """One isolated test: the row of what happened."""
    from cell.cell import Cell

    identity, yaw, xy, cls = job
    with Cell(scenario_of(identity, yaw, xy, cls), 0) as cell:
        report = cell.run()
        events = report["events"]
        failures = [e["reason"] for e in events if e["event"] == "lift_failed"]
        attempts = [e["mode"] for e in events if e["event"] == "lift_attempt"]
        succeeded = [e["mode"] for e in events if e["event"] == "lift_succeeded"]
        success = report["objects"]["product"]["verdict"] == "in its bin"
        ended = ""
        if not success and not failures:
            ended = no_grasp_reason(cell) if report["lift_attempts"] == 0 else report["stop_reason"]
    return {"identity": identity, "yaw_deg": yaw, "success": success, "attempts": attempts, "succeeded": succeeded,
            "failures": failures, "ended": ended, "verdict": report["objects"]["product"]["verdict"],
            "stop_reason": report["stop_reason"]}


def lift_rate(rows: list[dict], mode: str) -> float | None:
    """Lifts by ``mode`` that held over those tried, in ``rows`` (None: none tried)."""
    tried = sum(r["attempts"].count(mode) for r in rows)
    return round(sum(r["succeeded"].count(mode) for r in rows) / tried, 3) if tried else None


def graspable(identity: str) -> tuple[bool, str]:
    """Whether the resting product offers the hand a grasp (module docstring), and which or why not."""
    from robots.description import COMPOSITE_HAND as hand
    from robots.objects import model_object
    from robots.objects.models import model_geometry
    from robots.pybullet import build_sim_cell
    from robots.pybullet.bullet import pb
    from skills.perception.finger_map import GRIP_LEVELS, MIN_MARGIN, MIN_OVERLAP

    outline = model_geometry(identity).outline((0.0, 0.0, 0.0))
    yaws = np.radians(np.arange(0.0, 180.0, 5.0))
    widths = [float(np.ptp(outline @ np.array([np.cos(a), np.sin(a)]))) for a in yaws]
    below, above = model_geometry(identity).spans((0.0, 0.0, 0.0))
    height = below + above
    fits = min(widths) + 2 * MIN_MARGIN <= hand.finger_max_width and height >= GRIP_LEVELS[0] + MIN_OVERLAP
    sim = build_sim_cell(objects=[model_object("product", identity, "red", (0.5, 0.0, None))], settle=0.0,
                         arm_visuals=False)
    try:
        palm = hand.cup_tip_z_retracted - 0.030 + hand.rod_travel  # the palm's underside above the sealed surface
        xs, ys = (np.arange(-0.5, 0.5001, 0.004) * size + centre
                  for size, centre in zip(np.ptp(outline, axis=0), (0.5, 0.0), strict=True))
        top = below + above
        for x in xs:
            for y in ys:
                hit = pb.rayTest([x, y, top + 0.05], [x, y, -0.01], physicsClientId=sim.world.client)[0]
                if hit[0] != sim.bodies["product"]:
                    continue
                cup = np.eye(4)
                cup[:3, :3] = np.diag([1.0, -1.0, -1.0])
                cup[:3, 3] = [x, y, hit[3][2] + 0.001]
                if sim.suction_label(cup)[0].value == "sealed" and top - hit[3][2] < palm:
                    return True, "a face the cup seals on" + (" and a width the fingers fit" if fits else "")
    finally:
        sim.close()
    if fits:
        return True, "a width the fingers fit"
    return False, f"no face the cup seals on; {min(widths) * 1e3:.0f} mm wide, {height * 1e3:.0f} mm tall"


def operation_cost(repeats: int, operations: int, seed: int) -> tuple[float, float]:
    """Median wall seconds per operation of the active tree (DQN) on ten everyday:test models and on
    ten boxes dropped over the same area (each cell built anew per repeat, the build not counted)."""
    from cell.cell import Cell
    from cell.scenario import parse_scenario

    def scene(objects: dict) -> dict:
        return {"name": "ten", "tree": "active_pick_and_sort", "policy": "dqn", "protocol": "pick-and-sort",
                "random_objects": {"count": 10, "area": {"size": [0.30, 0.30]}, "drop_height": [0.005, 0.02],
                                   **objects},
                "sort": SORT, "limits": {"max_operations": operations}}

    seconds: dict[str, list[float]] = {"models": [], "blocks": []}
    scenes = {"models": scene({"models": "everyday:test"}), "blocks": scene({"shapes": ["box"]})}
    for repeat in range(repeats):
        for kind, data in scenes.items():
            with Cell(parse_scenario(data, f"ten {kind}"), seed + repeat) as cell:
                report = cell.run()
            seconds[kind].append(report["wall_seconds"] / max(1, report["operations"]))
    return statistics.median(seconds["models"]), statistics.median(seconds["blocks"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--identities", type=int, default=None, help="the first N of each family (default all 30)")
    parser.add_argument("--yaws", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--families", default="", help="comma-separated families (default all seven)")
    parser.add_argument("--repeats", type=int, default=3, help="repeats of the operation-cost scenes")
    parser.add_argument("--ops", type=int, default=8, help="operations of each operation-cost scene (0: skip)")
    args = parser.parse_args()
    started = time.perf_counter()
    families = [f for f in args.families.split(",") if f] or [f.split(":")[1] for f in FAMILIES
                                                               if f.startswith("everyday:")]
    identities = [i for family in families for i in split_members(f"everyday:{family}:test")[:args.identities]]
    jobs = []
    for k, identity in enumerate(identities):
        rng = np.random.default_rng([args.seed, k])
        for j in range(args.yaws):
            xy = (0.5 + rng.uniform(-PLACE_JITTER, PLACE_JITTER), rng.uniform(-PLACE_JITTER, PLACE_JITTER))
            jobs.append((identity, float(rng.uniform(-180.0, 180.0)), xy, CLASSES[(k + j) % len(CLASSES)]))
    if args.workers > 1:
        with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
            rows = pool.map(run_test, jobs, chunksize=1)
            eligible = dict(zip(identities, pool.map(graspable, identities), strict=True))
    else:
        rows = [run_test(job) for job in jobs]
        eligible = {identity: graspable(identity) for identity in identities}

    by_family: dict[str, dict] = {}
    all_reasons: Counter = Counter()
    unreasoned: list[str] = []
    for family in families:
        mine = [r for r in rows if r["identity"].split(":")[1] == family]
        counted = [r for r in mine if eligible[r["identity"]][0]]
        reasons: Counter = Counter()
        for r in mine:
            for message in r["failures"]:
                name = reason_of(message)
                reasons[name or "unreasoned"] += 1
                if name is None:
                    unreasoned.append(f"{r['identity']} at {r['yaw_deg']:.0f} deg: lift failed: {message}")
            if not r["success"] and not r["failures"]:
                if r["ended"]:
                    reasons["no grasp taken" if r["stop_reason"].startswith("the tree failed") else "ended"] += 1
                else:
                    unreasoned.append(f"{r['identity']} at {r['yaw_deg']:.0f} deg: {r['verdict']}, {r['stop_reason']}")
                    reasons["unreasoned"] += 1


        by_family[family] = {
            "tests": len(mine), "graspable_tests": len(counted),
            "success": round(sum(r["success"] for r in counted) / len(counted), 3) if counted else None,
            "suction_lift_success": lift_rate(mine, "suction"), "finger_lift_success": lift_rate(mine, "fingers"),
            "suction_lifts": sum(r["attempts"].count("suction") for r in mine),
            "finger_lifts": sum(r["attempts"].count("fingers") for r in mine),
            "failure_reasons": dict(reasons.most_common()),
        }
        all_reasons.update(reasons)
        failed = [f"{r['identity']} {r['yaw_deg']:.0f}: {(r['failures'] or [r['ended'] or r['stop_reason']])[-1][:90]}"
                  for r in mine if not r["success"]]
        print(f"{family:8s} {sum(r['success'] for r in mine)}/{len(mine)} picked; suction "
              f"{by_family[family]['suction_lift_success']}, fingers {by_family[family]['finger_lift_success']}; "
              f"{dict(reasons)}", *(f"    {line}" for line in failed), sep="\n", flush=True)
    counted = [r for r in rows if eligible[r["identity"]][0]]
    result = {
        "isolated_lift_success": round(sum(r["success"] for r in counted) / len(counted), 4) if counted else None,
        "tests": len(rows), "graspable_tests": len(counted), "identities": len(identities), "yaws": args.yaws,
        "by_family": by_family, "unreasoned_failures": len(unreasoned), "unreasoned": unreasoned[:20],
        "failure_reasons": dict(all_reasons.most_common()),
        "ungraspable": {identity: why for identity, (ok, why) in eligible.items() if not ok},
    }
    if args.ops > 0:
        models, blocks = operation_cost(args.repeats, args.ops, args.seed)
        result |= {"operation_s_models": round(models, 3), "operation_s_blocks": round(blocks, 3),
                   "operation_ratio": round(models / blocks, 3), "target_ratio": 1.5}
        print(f"an operation: {models:.2f} s on ten models, {blocks:.2f} s on ten blocks (ratio {models / blocks:.2f}, "
              "target <= 1.5)")
    result["wall_s"] = round(time.perf_counter() - started, 1)
    print(f"isolated lift success {result['isolated_lift_success']} over {len(counted)} tests of graspable "
          f"identities; {len(unreasoned)} failures without a named reason")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
