"""Grasp modes: the composite hand's ways of taking an object, each one registration.

A grasp mode (:class:`GraspMode`) says everything the rest of the cell needs to know about one way
of lifting an object:

- how to choose a grasp in a frame (:meth:`GraspMode.choose`: the target and the object's class,
  or why there is none);
- the stages of its pick (:meth:`GraspMode.pick_stages`: named steps built from the target) and of
  its placing (:meth:`GraspMode.place_stages`: the carry to a bin place, the release);
- how far the held object hangs below the cup face and how much it adds to a bin's stack;
- where the target is (for the same-object rule), what its ``lift_attempt`` event says, and how a
  failed lift is aborted.

The tree (``cell.trees``, through the behaviours of ``behaviours.lifting``) and the benchmarks
build a pick from the same stages (:meth:`GraspMode.pick_steps` is the stages' steps in order), and
every lift event the behaviours send carries the mode's ``name`` as ``mode``.

Built-ins: ``suction`` (the paper's composite grasp: :mod:`skills.grasp_modes.suction`) and
``fingers`` (the parallel fingers alone: :mod:`skills.grasp_modes.fingers`).  A package adds a mode
with an entry point of group ``pickcell.grasp_modes`` naming its :class:`GraspMode` subclass; a
cell builds one instance of every registered mode (:func:`build_grasp_modes`).  Adding a mode is a
skill (a subclass in a module of its own) and that one registration; a tree then names it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from importlib import metadata
from typing import Any, ClassVar, Generic, TypeVar

import numpy as np

from robots.interface import RGBDFrame
from robots.layout import Bin
from skills.grasp import GraspSkill
from skills.perception.phi import PhiResult
from skills.steps import ParallelStep, SequenceStep, Step

#: Entry-point group of the grasp modes installed packages add.
ENTRY_POINT_GROUP = "pickcell.grasp_modes"

T = TypeVar("T")


@dataclass(frozen=True)
class Stage(Generic[T]):
    """One stage of a pick or a placing: its name (the behaviour's name in the tree, and the
    ``behaviour`` of a ``step_failed`` event) and how a mode builds its step for a target:
    ``make(mode, target) -> Step``.  Stages are declared on the mode's class, so a tree knows them
    before any cell exists."""

    name: str
    make: Callable[[GraspMode, T], Step]


@dataclass(frozen=True)
class Placement:
    """Where a held object goes: ``place_xy`` (m, world) in ``bin``, lowered onto ``stack_height``
    (m above the table, what is there already); the object hangs ``hangs`` m below the cup face and
    is ``size`` (its width along the fingers' closing axis, between the pads, and its length across
    it; m, as the camera saw it on the table; None: not known); ``bin_top``: the highest stack in the
    bin once it is there (an upper bound, m above the table; 0: not known), which the hand rises
    over after the release."""

    bin: Bin
    place_xy: np.ndarray
    hangs: float
    stack_height: float
    size: tuple[float, float] | None = None
    bin_top: float = 0.0


@dataclass(frozen=True)
class GraspView:
    """What choosing a grasp may look at: the latest ``frame``, Φ's judgement of its affordance map
    (``phi``; None before one), the workspace's ``bounds`` ((x_min, y_min), (x_max, y_max), m),
    ``wanted``, whether an object of a class counts toward the run's goal, and ``failed``: the world
    points (m) where a lift of a mode that does not mark the suction map failed since the last push,
    each standing for the object within ``failed_radius`` m of it in the table plane."""

    frame: RGBDFrame
    phi: PhiResult | None
    bounds: tuple[np.ndarray, np.ndarray]
    wanted: Callable[[str | None], bool]
    failed: tuple[np.ndarray, ...] = ()
    failed_radius: float = 0.0

    def failed_near(self, position: np.ndarray) -> bool:
        """Whether a lift failed within ``failed_radius`` of ``position`` ((x, y) or (x, y, z), m; the
        table plane counts) since the last push."""
        xy = np.asarray(position, float)[:2]
        return any(np.linalg.norm(np.asarray(spot, float)[:2] - xy) < self.failed_radius for spot in self.failed)


@dataclass(frozen=True)
class GraspChoice:
    """A chosen grasp: its ``target`` (the mode's own type), the ``object_class`` seen there, and
    an event to send on choosing it (``(name, fields)``, or None)."""

    target: Any
    object_class: str | None
    event: tuple[str, dict] | None = None


class GraspMode(ABC):
    """One way the hand lifts an object (see the module docstring).

    Class attributes:
        name: the mode's name: the ``mode`` of its lift events, the key of the registry.
        title: how its behaviours are named (``Choose<title>Grasp``, ``Begin<title>Lift``, ...).
        target_key: the blackboard key the chosen target is kept under (``behaviours.base``).
        remembers_failed_spots: a failed lift marks the place on the suction map, so the cup is not
            sent there again before a push (``behaviours.base.FAILED_SUCTION_SPOTS``).
        carry_stage_name: the name of the placing's carry stage.
    """

    name: ClassVar[str]
    title: ClassVar[str]
    target_key: ClassVar[str]
    remembers_failed_spots: ClassVar[bool] = False
    carry_stage_name: ClassVar[str] = "MoveToBin"

    def __init__(self, grasp: GraspSkill) -> None:
        self.grasp = grasp
        self.robot = grasp.robot
        self.motions = grasp.motions
        self.geometry = grasp.geometry

    @abstractmethod
    def choose(self, view: GraspView) -> GraspChoice | str:
        """The grasp to take in ``view``, or why there is none (runs on the cell's executor)."""

    @classmethod
    @abstractmethod
    def pick_stages(cls) -> tuple[Stage, ...]:
        """The pick, from the observation pose to the object held and lifted, stage by stage."""

    @abstractmethod
    def hangs(self, target: Any) -> float:
        """How far below the (retracted) cup face the held object's bottom hangs, m."""

    @abstractmethod
    def stack_added(self, target: Any) -> float:
        """How much the object adds to the stack of the bin place it is put on, m (an upper bound)."""

    def size(self, target: Any) -> tuple[float, float] | None:
        """The held object's (width along the closing axis, length across it), m, on the table as the
        camera saw it (None: not known): how it lies in the bin (:meth:`GraspSkill.move_to_bin`)."""
        return None

    @abstractmethod
    def position(self, target: Any) -> np.ndarray:
        """Where the target is (world, m): the same-object rule compares failed lifts by it."""

    @abstractmethod
    def attempt_fields(self, target: Any) -> dict:
        """The fields of the ``lift_attempt`` event besides ``mode`` and ``object_class``."""

    def pick_steps(self, target: Any) -> list[Step]:
        """The steps of :meth:`pick_stages` for ``target``, in order (scripts, tests, benchmarks)."""
        return [stage.make(self, target) for stage in self.pick_stages()]

    @classmethod
    def place_stages(cls) -> tuple[Stage[Placement], Stage[Placement]]:
        """The placing: carry the held object to its place, the fingers gripping it meanwhile, and
        check it is still held (named :attr:`carry_stage_name`); then let it go (open the fingers,
        vent the cup; out of the placement's bin when one is given)."""
        return Stage(cls.carry_stage_name, _carry), Stage(
            "Release", lambda mode, place: mode.grasp.release(*(() if place is None else (place.bin, place.bin_top))))

    def place_steps(self, placement: Placement) -> list[Step]:
        """The steps of :meth:`place_stages` for ``placement``, in order."""
        return [stage.make(self, placement) for stage in self.place_stages()]

    def placement(self, target: Any, bin_: Bin, place_xy: np.ndarray | None = None,
                  stack_height: float = 0.0) -> Placement:
        """Where the object of ``target`` goes in ``bin_`` (its centre by default)."""
        xy = np.asarray(bin_.center if place_xy is None else place_xy, float)
        return Placement(bin_, xy, self.hangs(target), stack_height, self.size(target))

    def abort_steps(self) -> list[Step]:
        """After a failed lift: vacuum off, rod in, fingers open."""
        return self.grasp.abort_steps()


def _carry(mode: GraspMode, place: Placement) -> Step:
    grasp = mode.grasp
    move = grasp.move_to_bin(place.bin, place.place_xy, place.hangs, place.stack_height, place.size)
    return SequenceStep(f"carry to {place.bin.name}", [ParallelStep("carry, gripping", [move, grasp.grip()]),
                                                       grasp.check_held()])


def _builtin() -> dict[str, str]:
    return {"suction": "skills.grasp_modes.suction:SuctionMode", "fingers": "skills.grasp_modes.fingers:FingerMode"}


@cache
def grasp_mode_classes() -> Mapping[str, type[GraspMode]]:
    """Every registered mode by name: the built-ins, then the installed packages' entry points
    (group :data:`ENTRY_POINT_GROUP`; a name of a built-in is left out: the built-in wins)."""
    import importlib

    found: dict[str, type[GraspMode]] = {}
    for name, path in _builtin().items():
        module, _, attribute = path.partition(":")
        found[name] = getattr(importlib.import_module(module), attribute)
    for entry in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if entry.name not in found:
            mode = entry.load()
            if not (isinstance(mode, type) and issubclass(mode, GraspMode)):
                raise TypeError(f"grasp mode entry point {entry.name!r} ({entry.value}) is not a GraspMode subclass")
            found[entry.name] = mode
    for name, mode in found.items():
        if mode.name != name:
            raise TypeError(f"grasp mode {name!r} is registered as {mode.__name__}, whose name is {mode.name!r}")
    return found


def grasp_mode_names() -> tuple[str, ...]:
    """The registered modes' names, built-ins first."""
    return tuple(grasp_mode_classes())


def grasp_mode_class(name: str) -> type[GraspMode]:
    """The registered mode ``name``; KeyError naming the known ones."""
    modes = grasp_mode_classes()
    if name not in modes:
        raise KeyError(f"unknown grasp mode {name!r} (known: {', '.join(modes)})")
    return modes[name]


def build_grasp_modes(grasp: GraspSkill) -> dict[str, GraspMode]:
    """One instance of every registered mode over the cell's composite grasp."""
    return {name: mode(grasp) for name, mode in grasp_mode_classes().items()}
