"""The ``pickcell`` command line: one subcommand per job (run, tree, check, eval, train-*).

Each subcommand parses its arguments here and hands the ``argparse.Namespace`` to the function of
the module that owns the job, imported only when that subcommand runs (:data:`HANDLERS`).  A
handler returns the exit status (None means 0).  A :class:`cell.errors.UserError` it raises (a bad
scenario file, an unreachable target, missing weights) is printed to stderr without a traceback and
the exit status is 2; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence

from cell import registry
from cell.errors import ScenarioError, UserError
from cell.registry import AFFORDANCES, EVAL_PROTOCOLS, POLICIES

EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130

#: subcommand -> "module:function" that runs it, called with the parsed arguments.
HANDLERS: dict[str, str] = {
    "run": "cell.runner:run_command",
    "tree": "cell.trees:tree_command",
    "check": "cell.cli:check_command",
    "eval": "cell.evaluation:eval_command",
    "train-affordance": "cell.training:train_affordance_command",
    "train-push": "cell.training:train_push_command",
    "emulate-ur": "cell.backends:emulate_command",
    "calibrate": "cell.calibration:calibrate_command",
    "reference": "cell.reference:reference_command",
    "serve": "cell.line.command:serve_command",
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``pickcell`` with ``argv`` (default: the process's arguments); returns the exit status."""
    args = build_parser().parse_args(argv)
    if getattr(args, "allow_import", False):
        registry.allow_imports()
    try:
        return handler(args.command)(args) or 0
    except UserError as error:
        print(error, file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print(f"pickcell {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def check_command(args: argparse.Namespace) -> int:
    """Validate every scenario file: ``ok  PATH`` on stdout, or each problem on stderr; 0 if all are valid.

    A file's tree is built too, unless it is a built-in (so a factory that fails, returns something
    else or lacks ``goal_objects`` is caught here); a "module:function" tree only with ``--allow-import``
    (without it the file is refused, and nothing is imported)."""
    from cell.scenario import load_scenario

    status = 0
    for path in args.scenarios:
        try:
            scenario = load_scenario(path)
            if scenario.tree not in registry.BUILTIN_TREES:
                from cell.trees import build_tree

                build_tree(scenario.tree, search=(scenario.folder,))
        except ScenarioError as error:
            print(error, file=sys.stderr)
            status = EXIT_USER_ERROR
        except UserError as error:
            print(f"{path}: {error}", file=sys.stderr)
            status = EXIT_USER_ERROR
        else:
            print(f"ok  {path}")
    return status


def handler(command: str) -> Callable[[argparse.Namespace], int | None]:
    """The function that runs ``command``; a UserError if its module is not written yet."""
    module_name, _, function = HANDLERS[command].partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        if error.name != module_name:  # the module exists but something it imports is missing
            raise
        raise UserError(f"pickcell {command} is not available yet ({module_name} is not written)") from None
    found = getattr(module, function, None)
    if found is None:
        raise UserError(f"pickcell {command} is not available yet ({module_name} has no {function}())")
    return found


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pickcell", description="Behaviour-tree pick-and-sort cell: run, "
                                     "inspect, validate, evaluate and train.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = commands.add_parser("run", help="run a scenario's tree until it finishes and write its report")
    run.add_argument("scenario", metavar="SCENARIO.yaml")
    run.add_argument("--seed", type=_natural, help="seed of the run (default: the scenario's)")
    run.add_argument("--report", metavar="DIR", help="write DIR/report.json and the pictures of the run")
    run.add_argument("--gui", action="store_true", help="show the simulator's window (needs a display)")
    run.add_argument("--policy", choices=POLICIES, help="push policy instead of the scenario's")
    run.add_argument("--affordance", choices=AFFORDANCES, help="affordance model instead of the scenario's")
    _backend(run)
    _allow_import(run)
    run.add_argument("--sensor", choices=registry.CAMERA_SENSORS,
                     help="depth-camera sensor preset instead of the scenario's")
    _weights(run)

    tree = commands.add_parser("tree", help="print or render the behaviour tree a scenario builds")
    tree.add_argument("scenario", metavar="SCENARIO.yaml")
    tree.add_argument("--format", choices=("ascii", "dot", "png"), default="ascii")
    tree.add_argument("--output", metavar="FILE", help="write to FILE instead of standard output (png needs a file)")
    _allow_import(tree)

    reference = commands.add_parser("reference", help="print the reference for tree authors (Markdown, generated "
                                    "from the code: building blocks, behaviours' blackboard keys, services)")
    reference.add_argument("--write-readme", action="store_true",
                           help="rewrite README.md's section 'Reference for tree authors' instead of printing")

    check = commands.add_parser("check", help="validate scenario files (exit 0 if all are valid, 2 otherwise)")
    check.add_argument("scenarios", nargs="+", metavar="SCENARIO.yaml")
    _allow_import(check)

    evaluate = commands.add_parser("eval", help="run the paper's experiments, policies side by side")
    evaluate.add_argument("scenarios", nargs="+", metavar="SCENARIO.yaml")
    evaluate.add_argument("--policy", action="append", required=True, choices=(*POLICIES, "static"),
                          help="a push policy to evaluate (repeat to compare several; static = none)")
    evaluate.add_argument("--episodes", type=_positive, required=True, help="episodes per policy")
    evaluate.add_argument("--protocol", choices=EVAL_PROTOCOLS, required=True)
    evaluate.add_argument("--seed", type=_natural, default=0, help="seed of the first episode (default 0)")
    evaluate.add_argument("--out", metavar="DIR", help="write DIR/summary.json")
    evaluate.add_argument("--workers", type=_positive, default=1,
                          help="processes to spread the episodes over (the results do not depend on it)")
    evaluate.add_argument("--jitter", action="store_true",
                          help="move each scene by a small seeded rigid jitter (the same for every policy)")
    evaluate.add_argument("--ray", nargs="?", const="", metavar="ADDRESS",
                          help="run the episodes as Ray tasks on the cluster at ADDRESS (none: a local Ray); "
                               "needs the cluster extra")
    _backend(evaluate)
    _allow_import(evaluate)
    evaluate.add_argument("--sensor", choices=registry.CAMERA_SENSORS,
                          help="depth-camera sensor preset of every test instead of the scenarios'")
    evaluate.add_argument("--resolution", type=_resolution, metavar="WxH",
                          help="the resolution every test's camera renders and its cell decides at, e.g. 160x120 "
                               "(default: the scenarios' cell.camera)")
    _weights(evaluate)

    trainers = {}
    for name, what in (("train-affordance", "the affordance ConvNet"), ("train-push", "the push Q-network")):
        train = trainers[name] = commands.add_parser(name, help=f"train {what}")
        train.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml",
                           help="procedural scene sources to train on (train-push: procedural, clutter, packed, "
                                "tight; shipped scenario files are refused: they are the tests)")
        train.add_argument("--out", metavar="DIR", help="folder of the checkpoints and the trained weights")
        train.add_argument("--resume", action="store_true", help="continue from the last checkpoint in --out")
        train.add_argument("--steps", type=_positive, help="training steps")
        train.add_argument("--seed", type=_natural, default=0)
    for train in trainers.values():
        train.add_argument("--device", default="cpu",
                           help="torch device of the learner (cpu, cuda, cuda:1, ...; default cpu)")
    push = trainers["train-push"]
    push.add_argument("--envs", type=_positive, help="environments collecting in worker processes (default 1)")
    push.add_argument("--ray", nargs="?", const="", metavar="ADDRESS",
                      help="collect with Ray actors on the cluster at ADDRESS (none: a local Ray); needs the "
                           "cluster extra")
    push.add_argument("--actors", type=_positive, help="Ray actors, each owning a cell (with --ray; default 2)")
    push.add_argument("--weights-every", type=_positive,
                      help="gradient steps between weight broadcasts to the collectors (default 1: every round)")
    push.add_argument("--round-episodes", type=_positive, metavar="M",
                      help="episodes per collector in a round of --envs N / --ray: each goes to the next free "
                           "collector (default 1)")
    push.add_argument("--pipeline", action="store_true",
                      help="with --envs N / --ray: the collectors play the next round while the learner learns "
                           "from this one")
    push.add_argument("--prioritised", action="store_true",
                      help="prioritised replay on the learner (with --envs N or --ray, as in Ape-X)")
    push.add_argument("--validation-every", type=_natural,
                      help="updates between validations on the procedural validation set (default 1000; 0: never)")
    push.add_argument("--validation-scenes", type=_positive, help="scenes of the validation set (default 6)")
    push.add_argument("--resolution", type=_resolution, metavar="WxH",
                      help="the resolution the training and validation cells decide at, e.g. 160x120, the fast "
                           "path (default: the scenes' own, 640x480)")
    push.add_argument("--sensors", type=_sensor_list, metavar="KIND[,KIND...]",
                      help="depth-camera presets to draw one from for each training and validation scene "
                           f"({', '.join(registry.CAMERA_SENSORS)}; default: the scenes' own, ideal)")
    affordance = trainers["train-affordance"]
    affordance.add_argument("--scenes", type=_positive, help="training scenes to simulate and label (default 400)")
    affordance.add_argument("--heldout-scenes", type=_positive,
                            help="held-out scenes for validation and top-1 (default 30)")
    affordance.add_argument("--install", action="store_true",
                            help="copy the trained weights to skills/perception/weights/")

    calibrate = commands.add_parser("calibrate", help="find the camera's pose from views of a chessboard on the "
                                    "flange (simulated, emulated or real cell) and write the calibration file")
    calibrate.add_argument("scenario", metavar="SCENARIO.yaml")
    calibrate.add_argument("--poses", type=_positive, default=12, help="arm poses to take a view at (default 12)")
    calibrate.add_argument("--out", metavar="FILE", required=True, help="the calibration file to write (YAML)")
    calibrate.add_argument("--seed", type=_natural, default=0, help="seed of the pose choice (default 0)")
    calibrate.add_argument("--backend", choices=("sim", "ur-emulated", "ur"), default="sim",
                           help="where: the simulated cell (default), the emulated UR through the real client, "
                                "or a real cell (the scenario's backend settings)")

    from cell.line.command import add_arguments as serve_arguments
    from robots.ur.emulator.command import add_arguments as emulate_ur_arguments

    serve_arguments(commands.add_parser("serve", help="serve a scenario's cell to a line: PackML, orders, OPC UA"))

    emulate = commands.add_parser("emulate-ur", help="run a loopback UR controller for the ur-rtde "
                                  "client (a dry run before a real arm) until Ctrl-C")
    emulate_ur_arguments(emulate)
    emulate.add_argument("--scenario", metavar="SCENARIO.yaml",
                         help="drive the scenario's simulated cell (PyBullet: its objects on the table, the hand on "
                              "the I/O, contact forces raising protective stops) instead of a joint-space model")
    emulate.add_argument("--gui", action="store_true", help="with --scenario: show the simulated cell's window")
    return parser


def _backend(command: argparse.ArgumentParser) -> None:
    command.add_argument("--backend", choices=registry.BACKENDS,
                         help="where the cell runs instead of the scenario's backend.kind: sim (PyBullet), ur (a real "
                              "UR arm), ur-emulated (the real ur-rtde client against a loopback controller emulator "
                              "backed by the simulator)")


def _allow_import(command: argparse.ArgumentParser) -> None:
    command.add_argument("--allow-import", action="store_true",
                         help="let a 'module:function' tree import its module, which runs that module's code "
                              f"(or set {registry.ALLOW_IMPORT_ENV}=1); without it such a scenario is refused")


def _weights(parser: argparse.ArgumentParser) -> None:
    """``--policy-weights`` / ``--affordance-weights``: weight files instead of the scenario's
    ``perception.weights`` (or the committed ones)."""
    parser.add_argument("--policy-weights", type=_weight_file, metavar="PATH",
                        help="the push DQN's weight file (.pt, its .json sidecar beside it) instead of the scenario's")
    parser.add_argument("--affordance-weights", type=_weight_file, metavar="PATH",
                        help="the affordance ConvNet's weight file (.pt, its .json sidecar beside it) instead of the "
                             "scenario's")


def _weight_file(text: str) -> str:
    """An existing file, as an absolute path (argparse type; a missing one is a one-line usage error, exit 2)."""
    from pathlib import Path

    path = Path(text).expanduser()
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text}: no such file" if not path.exists() else f"{text}: not a file")
    return str(path.resolve())


def weights_option(args: argparse.Namespace):
    """The :class:`cell.scenario.Weights` the options ``--policy-weights`` / ``--affordance-weights`` give,
    or None when neither is given."""
    from pathlib import Path

    from cell.scenario import Weights

    policy, affordance = getattr(args, "policy_weights", None), getattr(args, "affordance_weights", None)
    if policy is None and affordance is None:
        return None
    return Weights(affordance=affordance and Path(affordance), policy=policy and Path(policy))


def _natural(text: str) -> int:
    """A whole number >= 0 (argparse type)."""
    return _whole(text, 0)


def _positive(text: str) -> int:
    """A whole number >= 1 (argparse type)."""
    return _whole(text, 1)


def _sensor_list(text: str) -> tuple[str, ...]:
    """Comma-separated depth-camera presets, each one of ``registry.CAMERA_SENSORS`` (argparse type)."""
    kinds = tuple(kind.strip() for kind in text.split(","))
    unknown = [kind for kind in kinds if kind not in registry.CAMERA_SENSORS]
    if unknown or not kinds:
        raise argparse.ArgumentTypeError(f"{', '.join(unknown) or repr(text)}: not a sensor preset "
                                         f"(choose from {', '.join(registry.CAMERA_SENSORS)})")
    return kinds


def _resolution(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` pixels (argparse type; the scenario checks the aspect ratio)."""
    from cell.scenario import MIN_RESOLUTION, parse_resolution

    try:
        width, height = parse_resolution(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if width < MIN_RESOLUTION[0] or height < MIN_RESOLUTION[1]:
        raise argparse.ArgumentTypeError(f"{text}: the smallest decision resolution is "
                                         f"{MIN_RESOLUTION[0]}x{MIN_RESOLUTION[1]}")
    return width, height


def _whole(text: str, least: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {value}")
    return value


if __name__ == "__main__":
    sys.exit(main())
