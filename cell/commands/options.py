"""What several commands read the same way: the scenario overrides of ``run`` and ``eval``, and the
argument types of the parser."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any


def weight_files(args: argparse.Namespace) -> Any:
    """The :class:`~cell.scenario.WeightFiles` that ``--policy-weights`` / ``--affordance-weights``
    give, or None when neither is given."""
    from cell.scenario import WeightFiles

    policy, affordance = getattr(args, "policy_weights", None), getattr(args, "affordance_weights", None)
    if policy is None and affordance is None:
        return None
    return WeightFiles(affordance=affordance and Path(affordance), policy=policy and Path(policy))


def scenario_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The keywords of ``Scenario.with_overrides`` the command's options give (only those given)."""
    given = {name: getattr(args, name, None) for name in ("policy", "affordance", "sensor", "backend", "resolution",
                                                          "tree", "goal")}
    given["weights"] = weight_files(args)
    return {name: value for name, value in given.items() if value is not None}


def natural(text: str) -> int:
    """A whole number >= 0 (argparse type)."""
    return _whole(text, 0)


def positive(text: str) -> int:
    """A whole number >= 1 (argparse type)."""
    return _whole(text, 1)


def probability(text: str) -> float:
    """A number in [0, 1] (argparse type)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number from 0 to 1, got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number from 0 to 1, got {text}")
    return value


def _whole(text: str, least: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {value}")
    return value


def resolution(text: str) -> tuple[int, int]:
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


def weight_file(kind: str) -> Callable[[str], str]:
    """The argparse type of a weight file of ``kind`` (``skills.weights.PUSH_POLICY`` or
    ``AFFORDANCE_CONVNET``): the file as an absolute path, or one line saying what it is instead
    (no such file, not a weight file, the other model's weights)."""
    from skills.weights import WeightsError, expect_weights

    def read(text: str) -> str:
        path = Path(text).expanduser()
        if not path.is_file():
            raise argparse.ArgumentTypeError(f"{text}: no such file" if not path.exists() else f"{text}: not a file")
        try:
            expect_weights(path, kind)
        except WeightsError as error:
            raise argparse.ArgumentTypeError(f"{text}: {error.reason}") from None
        return str(path.resolve())

    read.__name__ = "weight file"  # argparse names the type in its messages
    return read


def goal_text(text: str) -> dict[str, Any]:
    """``"[N] [CLASS,...]"`` as the mapping of a scenario's ``goal:`` (argparse type): ``"3 blue,green"``
    is 3 objects of those classes, ``"red"`` every red object, ``"2"`` any 2 objects.  The classes and
    the count are checked against the scene by the scenario (``Scenario.with_overrides``)."""
    words = text.replace(",", " , ").split()
    goal: dict[str, Any] = {}
    if words and words[0].isdigit():
        goal["objects"] = int(words.pop(0))
    classes = [word for word in " ".join(words).replace(" , ", ",").replace(" ", ",").split(",") if word]
    if classes:
        goal["classes"] = classes
    if not goal:
        raise argparse.ArgumentTypeError(f"{text!r}: give a count and/or classes, e.g. \"3 blue,green\"")
    return goal
