"""The ``pickcell`` command line: one subcommand per job (run, tree, check, eval, train-*, serve, ...).

Each subcommand parses its arguments here and hands the ``argparse.Namespace`` to the function of
``cell.commands`` that owns the job, imported only when that subcommand runs (:data:`HANDLERS`).  A
handler returns the exit status (None means 0).  A :class:`cell.errors.UserError` it raises (a bad
scenario file, an unreachable target, missing weights) is printed to stderr without a traceback and
the exit status is 2; anything else is a bug and keeps its traceback.

A mistake on the command line is one line too, from the subcommand's own parser, with "did you
mean" for a flag or a choice that is close to one it knows (:class:`OneLineParser`), and exit 2.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

from cell import registry
from cell.backends import backend_names, registered
from cell.commands.options import goal_text, natural, positive, probability, resolution, weight_file
from cell.errors import UserError
from cell.registry import AFFORDANCES, EVAL_PROTOCOLS, POLICIES
from skills.weights import AFFORDANCE_CONVNET, PUSH_POLICY

EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130

#: subcommand -> "module:function" that runs it, called with the parsed arguments.
HANDLERS: dict[str, str] = {
    "run": "cell.commands.run:run_command",
    "tree": "cell.commands.tree:tree_command",
    "check": "cell.commands.check:check_command",
    "eval": "cell.commands.eval:eval_command",
    "train-affordance": "cell.commands.train:train_affordance_command",
    "train-push": "cell.commands.train:train_push_command",
    "emulate-ur": "cell.commands.emulate:emulate_command",
    "calibrate": "cell.commands.calibrate:calibrate_command",
    "reference": "cell.commands.reference:reference_command",
    "serve": "cell.commands.serve:serve_command",
}


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose mistakes are one line on stderr (``PROG: what is wrong``, with
    "did you mean" where a flag or a choice is close to one it knows) and exit status 2, instead of
    argparse's usage block."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: {self._with_suggestion(message)}", file=sys.stderr)
        raise SystemExit(EXIT_USER_ERROR)

    def _with_suggestion(self, message: str) -> str:
        choice = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)$", message)
        if choice:
            close = _closest(choice.group(1), re.findall(r"'([^']+)'", choice.group(2)))
            if close:
                return f"{message[:choice.start(0)]}invalid choice: {choice.group(1)!r} (did you mean {close!r}?)"
            return message
        unknown = re.search(r"unrecognized arguments: (\S+)", message)
        if unknown:
            flags = [flag for action in self._actions for flag in action.option_strings]
            close = _closest(unknown.group(1).split("=")[0], flags)
            return f"{message} (did you mean {close}?)" if close else message
        return message


def _closest(word: str, options: Sequence[str]) -> str | None:
    close = difflib.get_close_matches(word, options, n=1, cutoff=0.6)
    return close[0] if close else None


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``pickcell`` with ``argv`` (default: the process's arguments); returns the exit status."""
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # said by the subcommand's parser, which knows the flags it could have been
        parser.subcommands[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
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


def build_parser() -> OneLineParser:
    """The parser of every subcommand; ``parser.subcommands`` holds each subcommand's own, by name."""
    parser = OneLineParser(prog="pickcell", description="Behaviour-tree pick-and-sort cell: run, inspect, validate, "
                           "evaluate and train.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=OneLineParser)
    parser.subcommands = commands.choices

    run = commands.add_parser("run", help="run a scenario's tree until it finishes and write its report")
    run.add_argument("scenario", metavar="SCENARIO.yaml")
    run.add_argument("--seed", type=natural, help="seed of the run (default: the scenario's)")
    run.add_argument("--report", metavar="DIR", help="write DIR/report.json and the pictures of the run")
    run.add_argument("--gui", action="store_true", help="show the simulator's window (needs a display)")
    run.add_argument("--policy", choices=POLICIES, help="push policy instead of the scenario's")
    run.add_argument("--affordance", choices=AFFORDANCES, help="affordance model instead of the scenario's")
    _backend(run)
    _allow_import(run)
    run.add_argument("--sensor", choices=registry.CAMERA_SENSORS,
                     help="depth-camera sensor preset instead of the scenario's")
    run.add_argument("--tree", metavar="NAME|module:function",
                     help="the tree to run instead of the scenario's: a built-in or installed tree's name, or "
                          "module:function (with --allow-import)")
    run.add_argument("--goal", type=goal_text, metavar='"[N] [CLASS,...]"',
                     help='what done means instead of the scenario\'s goal, e.g. "3 blue,green" (3 objects of those '
                          'classes), "red" (every red object), "2" (any 2 objects)')
    _weights(run)

    tree = commands.add_parser("tree", help="print or render the behaviour tree a scenario builds")
    tree.add_argument("scenario", metavar="SCENARIO.yaml")
    tree.add_argument("--format", choices=("ascii", "dot", "png"), default="ascii")
    tree.add_argument("--output", metavar="FILE", help="write to FILE instead of standard output (png needs a file)")
    _allow_import(tree)

    reference = commands.add_parser("reference", help="print the reference for tree authors (Markdown, generated "
                                    "from the code: building blocks, behaviours' blackboard keys, services)")
    reference.add_argument("--write-docs", action="store_true",
                           help="rewrite the reference in docs/tree-reference.md instead of printing it")

    check = commands.add_parser("check", help="validate scenario files (exit 0 if all are valid, 2 otherwise)")
    check.add_argument("scenarios", nargs="+", metavar="SCENARIO.yaml")
    _allow_import(check)

    evaluate = commands.add_parser("eval", help="run the paper's experiments, policies side by side")
    evaluate.add_argument("scenarios", nargs="+", metavar="SCENARIO.yaml")
    evaluate.add_argument("--policy", action="append", required=True, choices=(*POLICIES, "static"),
                          help="a push policy to evaluate (repeat to compare several; static = none)")
    evaluate.add_argument("--episodes", type=positive, required=True, help="episodes per policy")
    evaluate.add_argument("--protocol", choices=EVAL_PROTOCOLS, required=True)
    evaluate.add_argument("--seed", type=natural, default=0, help="seed of the first episode (default 0)")
    evaluate.add_argument("--out", metavar="DIR", help="write DIR/summary.json")
    evaluate.add_argument("--workers", type=positive, default=1,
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
    evaluate.add_argument("--resolution", type=resolution, metavar="WxH",
                          help="the resolution every test's camera renders and its cell decides at, e.g. 160x120 "
                               "(default: the scenarios' cell.camera)")
    _weights(evaluate)

    trainers = {}
    for name, what in (("train-affordance", "the affordance ConvNet"), ("train-push", "the push Q-network")):
        train = trainers[name] = commands.add_parser(name, help=f"train {what}")
        train.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml",
                           help="procedural scene sources to train on (train-push: world, the default: toy blocks "
                                "and everyday:train products; procedural, clutter, packed, tight, products; shipped "
                                "scenario files are refused: they are the tests)")
        train.add_argument("--out", metavar="DIR", help="folder of the checkpoints and the trained weights")
        train.add_argument("--resume", action="store_true", help="continue from the last checkpoint in --out")
        train.add_argument("--steps", type=positive, help="training steps")
        train.add_argument("--seed", type=natural, default=0)
    for train in trainers.values():
        train.add_argument("--device", default="cpu",
                           help="torch device of the learner (cpu, cuda, cuda:1, ...; default cpu)")
    push = trainers["train-push"]
    push.add_argument("--envs", type=positive, help="environments collecting in worker processes (default 1)")
    push.add_argument("--ray", nargs="?", const="", metavar="ADDRESS",
                      help="collect with Ray actors on the cluster at ADDRESS (none: a local Ray); needs the "
                           "cluster extra")
    push.add_argument("--actors", type=positive, help="Ray actors, each owning a cell (with --ray; default 2)")
    push.add_argument("--weights-every", type=positive,
                      help="gradient steps between weight broadcasts to the collectors (default 1: every round)")
    push.add_argument("--round-episodes", type=positive, metavar="M",
                      help="episodes per collector in a round of --envs N / --ray: each goes to the next free "
                           "collector (default 1)")
    push.add_argument("--pipeline", action="store_true",
                      help="with --envs N / --ray: the collectors play the next round while the learner learns "
                           "from this one")
    push.add_argument("--prioritised", action="store_true",
                      help="prioritised replay on the learner (with --envs N or --ray, as in Ape-X)")
    push.add_argument("--validation-every", type=natural,
                      help="updates between validations on the procedural validation set (default 1000; 0: never)")
    push.add_argument("--validation-scenes", type=positive, help="scenes of the validation set (default 6)")
    push.add_argument("--resolution", type=resolution, metavar="WxH",
                      help="the resolution the training and validation cells decide at, e.g. 160x120, the fast "
                           "path (default: the scenes' own, 640x480)")
    push.add_argument("--init-weights", type=weight_file(PUSH_POLICY), metavar="PATH",
                      help="fine-tune: start from this push policy's weights (e.g. the shipped "
                           "skills/policy/weights/push_dqn.pt) instead of a fresh network")
    push.add_argument("--epsilon-start", type=probability, metavar="EPS",
                      help="exploration at the first push, decaying to 0.2 by half the run (default 1.0; "
                           "fine-tuning: 0.5)")
    push.add_argument("--sensors", type=_sensor_list, metavar="KIND[,KIND...]",
                      help="depth-camera presets to draw one from for each training and validation scene "
                           f"({', '.join(registry.CAMERA_SENSORS)}; default: the scenes' own, ideal)")
    affordance = trainers["train-affordance"]
    affordance.add_argument("--scenes", type=positive, help="training scenes to simulate and label (default 400)")
    affordance.add_argument("--heldout-scenes", type=positive,
                            help="held-out scenes for validation and top-1 (default 30)")
    affordance.add_argument("--install", action="store_true",
                            help="copy the trained weights to skills/perception/weights/")

    calibrate = commands.add_parser("calibrate", help="find the camera's pose from views of a chessboard on the "
                                    "flange (simulated, emulated or real cell) and write the calibration file")
    calibrate.add_argument("scenario", metavar="SCENARIO.yaml")
    calibrate.add_argument("--poses", type=positive, default=12, help="arm poses to take a view at (default 12)")
    calibrate.add_argument("--out", metavar="FILE", required=True, help="the calibration file to write (YAML)")
    calibrate.add_argument("--seed", type=natural, default=0, help="seed of the pose choice (default 0)")
    calibrate.add_argument("--backend", choices=backend_names(), default="sim",
                           help="where: the simulated cell (default), the emulated UR through the real client, "
                                "a real cell (the scenario's backend settings), or another registered backend")

    from cell.commands.serve import DEFAULT_CERTIFICATE, DEFAULT_PRIVATE_KEY, DEFAULT_URL

    serve = commands.add_parser("serve", help="serve a scenario's cell to a line: PackML states, orders, OPC UA "
                                "(the line extra), until Ctrl-C or SIGTERM")
    serve.add_argument("scenario", nargs="?", metavar="SCENARIO.yaml", help="the cell to serve")
    serve.add_argument("--opcua", default=DEFAULT_URL, metavar="URL",
                       help=f"where the OPC UA server listens (default {DEFAULT_URL}); any address but loopback, "
                            "or --users, needs Basic256Sha256 SignAndEncrypt and user names")
    serve.add_argument("--users", metavar="FILE", help="the users file (roles operator and viewer); with it, "
                       "anonymous sessions may only read")
    serve.add_argument("--certificate", type=Path, default=DEFAULT_CERTIFICATE, metavar="FILE",
                       help=f"the server's certificate, DER (default {DEFAULT_CERTIFICATE})")
    serve.add_argument("--private-key", type=Path, default=DEFAULT_PRIVATE_KEY, metavar="FILE",
                       help=f"its private key, PEM (default {DEFAULT_PRIVATE_KEY})")
    serve.add_argument("--trust", type=Path, metavar="DIR",
                       help="accept only the client certificates in DIR (default: any, the users still log in)")
    serve.add_argument("--make-certificate", action="store_true",
                       help="write a self-signed certificate and key to --certificate / --private-key and exit")
    serve.add_argument("--hostname", help="the host name in the certificate (default this machine's)")
    serve.add_argument("--add-user", metavar="NAME", help="add or replace a user in --users (password on stdin) "
                       "and exit")
    serve.add_argument("--role", choices=("operator", "viewer"), default="operator", help="with --add-user")
    serve.add_argument("--speed", choices=("realtime", "max"), default="realtime",
                       help="simulated cells: tick at the wall clock's pace (default) or as fast as they compute")
    serve.add_argument("--free-compute", action="store_true",
                       help="simulated cells: perception and decisions cost no simulated time (deterministic runs); "
                            "by default their wall time is charged to the simulated clock")
    serve.add_argument("--seed", type=natural, help="seed of the run (default: the scenario's)")
    _backend(serve)
    serve.add_argument("--report", metavar="DIR", help="write DIR/report.json (the shift) when the server stops")

    from robots.ur.emulator.command import add_arguments as emulate_ur_arguments

    emulate = commands.add_parser("emulate-ur", help="run a loopback UR controller for the ur-rtde "
                                  "client (a dry run before a real arm) until Ctrl-C")
    emulate_ur_arguments(emulate)
    emulate.add_argument("--scenario", metavar="SCENARIO.yaml",
                         help="drive the scenario's simulated cell (PyBullet: its objects on the table, the hand on "
                              "the I/O, contact forces raising protective stops) instead of a joint-space model")
    emulate.add_argument("--gui", action="store_true", help="with --scenario: show the simulated cell's window")
    return parser


def _backend(command: argparse.ArgumentParser) -> None:
    command.add_argument("--backend", choices=backend_names(),
                         help="where the cell runs instead of the scenario's backend.kind: " + "; ".join(
                             f"{name} ({plugin.summary})" for name, plugin in registered().items()))


def _allow_import(command: argparse.ArgumentParser) -> None:
    command.add_argument("--allow-import", action="store_true",
                         help="let a 'module:function' tree import its module, which runs that module's code "
                              f"(or set {registry.ALLOW_IMPORT_ENV}=1); without it such a scenario is refused")


def _weights(parser: argparse.ArgumentParser) -> None:
    """``--policy-weights`` / ``--affordance-weights``: weight files instead of the scenario's
    ``perception.weights`` (or the committed ones)."""
    parser.add_argument("--policy-weights", type=weight_file(PUSH_POLICY), metavar="PATH",
                        help="the push DQN's weight file (.pt, its .json sidecar beside it) instead of the scenario's")
    parser.add_argument("--affordance-weights", type=weight_file(AFFORDANCE_CONVNET), metavar="PATH",
                        help="the affordance ConvNet's weight file (.pt, its .json sidecar beside it) instead of the "
                             "scenario's")


def _sensor_list(text: str) -> tuple[str, ...]:
    """Comma-separated depth-camera presets, each one of ``registry.CAMERA_SENSORS`` (argparse type)."""
    kinds = tuple(kind.strip() for kind in text.split(","))
    unknown = [kind for kind in kinds if kind not in registry.CAMERA_SENSORS]
    if unknown or not kinds:
        raise argparse.ArgumentTypeError(f"{', '.join(unknown) or repr(text)}: not a sensor preset "
                                         f"(choose from {', '.join(registry.CAMERA_SENSORS)})")
    return kinds


if __name__ == "__main__":
    sys.exit(main())
