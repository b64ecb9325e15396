"""Tree factories: the cell's tasks composed from the behaviours of ``behaviours/``.

A tree factory is any callable ``factory(goal_objects: int | None = None) -> Behaviour`` returning the
root of a tree whose one pass is one *operation* (a push or a lift): the runner ticks the root until
it is no longer RUNNING, then starts the next pass.  The run is over when a pass sends
``goal_reached`` (the :func:`finished` block: the goal's count of objects placed, or none of the
goal's classes left in the workspace), when a guard sends ``stopped`` (the operations budget, the
paper's three-failed-lifts rule; guards are checked before each operation, see
``behaviours/guards.py``), or when the cell is stopped.

The goal is the scenario's ``goal:`` (or ``Cell.from_scenario(..., goal=...)``); a tree states its own
default by building its root with :func:`operation_tree`'s ``goal`` (kept as ``root.goal``), as
``cell/examples/one_class.py`` does.

Built-in factories, by name (``tree:`` in a scenario file):

- ``static_pick_and_sort``: always lift at the affordance map's best point;
- ``active_pick_and_sort``: the paper's pipeline: push (policy: DQN or random) until Φ reaches the
  threshold, then lift; without a policy it falls back to lifting; where Φ does not pass but the
  fingers can take an object, they pinch it (``behaviours/finger.py``);
- ``paper_sim``: the paper's simulation protocol: remove the object at p_M once Φ passes the
  threshold, push otherwise;
Write your own in a module and name it ``module:function`` in the scenario (imported only with
``--allow-import``), or ship it in a package as an entry point of group ``pickcell.trees`` and name it
by that name (see :mod:`cell.registry`); ``cell/examples/one_class.py`` is a documented example
(sort only the red objects), installed as the tree ``sort_only_red``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

import py_trees
from py_trees.behaviour import Behaviour
from py_trees.composites import Selector, Sequence
from py_trees.decorators import FailureIsSuccess, Inverter

from behaviours.finger import FINGER_GRASP_FLOOR, FingerGraspGood
from behaviours.goal import Goal
from behaviours.guards import GoalReached, LiftFailureGuard, ObjectsPlaced, OperationsBudget
from behaviours.lifting import (
    AbortLift,
    BeginLift,
    CarryToBin,
    ChooseGrasp,
    LiftSucceeded,
    Release,
    RemoveAtLiftPoint,
    pick_stages,
)
from behaviours.perception import (
    Capture,
    EvaluatePhi,
    MoveToObservePose,
    PhiAboveThreshold,
    ScoreAffordance,
    WorkspaceEmpty,
)
from behaviours.pushing import (
    ChoosePush,
    ExecutePush,
    LiftFailedSincePush,
    NoPushPolicy,
    PushesExhausted,
    PushesWithoutLiftPoint,
)
from cell import registry
from cell.errors import UserError, clipped, shown

TreeFactory = Callable[..., Behaviour]


# -- building blocks ---------------------------------------------------------------------------------
def guards() -> Behaviour:
    """The run's stop rules, checked before each operation (at the start of a pass; a running
    operation is never cut by them: see ``behaviours/guards.py``)."""
    return Sequence("guards", memory=False, children=[OperationsBudget(), LiftFailureGuard()])


def observe() -> Behaviour:
    """Arm out of the camera's view, then capture."""
    return Sequence("observe", memory=True, children=[MoveToObservePose(), Capture()])


def judge(*refine: Behaviour) -> Behaviour:
    """Affordance map (then the ``refine`` behaviours, e.g. a mask), then Φ."""
    return Sequence("judge", memory=True, children=[ScoreAffordance(), *refine, EvaluatePhi()])


def park() -> Behaviour:
    """The arm to its observation pose wherever it is (it may be over a bin: the frame that found the
    run over was taken from there)."""
    return MoveToObservePose("park at the observation pose", when_in_view=False)


def finished(goal_objects: int | None = None, done: Behaviour | None = None) -> Behaviour:
    """SUCCESS, with the ``goal_reached`` event once the arm is parked (:func:`park`), when the run's
    goal is reached: ``goal_objects`` objects of the goal's classes placed (default: the cell's
    goal's count, if any), or ``done`` succeeds (default :class:`~behaviours.perception.WorkspaceEmpty`:
    none of the goal's classes left in the workspace)."""
    counted = Sequence("enough objects", memory=True, children=[
        ObjectsPlaced(goal_objects), park(), GoalReached(counted=True, count=goal_objects)])
    done_now = Sequence("done", memory=True, children=[done or WorkspaceEmpty(), park(), GoalReached()])
    return Selector("finished?", memory=False, children=[counted, done_now])


def lift(mode: str) -> Behaviour:
    """A lift by grasp ``mode`` (``skills.grasp_modes``): choose the grasp (and the object's class),
    send ``lift_attempt``, run the mode's pick stage by stage, then carry to the class's bin and
    release.  A failure anywhere aborts the lift (the mode's abort: vent, retract, open) and counts
    toward the same-object rule; the operation itself then ends normally."""
    return Sequence(f"{mode} lift", memory=True, children=[ChooseGrasp(mode), *_attempt(mode)])


def _attempt(mode: str) -> list[Behaviour]:
    """``lift_attempt``, then the pick, carry and release, or the abort."""
    attempt = Sequence(f"{mode} pick and place", memory=True, children=[
        *pick_stages(mode), LiftSucceeded(mode), CarryToBin(mode), Release(mode)])
    return [BeginLift(mode), Selector(f"{mode} lift or abort", memory=True, children=[attempt, AbortLift(mode)])]


def pick_and_place() -> Behaviour:
    """The paper's grasp: suction lift, retract between the fingers, close, lift, carry, release.

    Without stops between segments (``skills.grasp``, *Cycle time*): the fingers open during the
    approach, the rod retracts during the lift and the fingers close during the lift and the carry,
    and the arm passes its via points at speed (the stages of ``skills.grasp_modes.suction``).
    """
    return lift("suction")


def pinch_when_suction_cannot() -> Behaviour:
    """Pinch with the fingers when the suction map is not good (Φ below the threshold, or the last
    suction lift failed) and the finger grasp map has a grasp good enough; FAILURE otherwise."""
    return Sequence("pinch when the cup cannot lift", memory=True, children=[
        Inverter("map not good", _map_good()), ChooseGrasp("fingers"), FingerGraspGood(), *_attempt("fingers")])


def pinch_as_a_last_resort() -> Behaviour:
    """Pinch at any finger grasp scoring at least ``FINGER_GRASP_FLOOR`` when no push can help (no
    push policy, or the pushes in a row exhausted) -- the cup having found no lift point; FAILURE
    otherwise."""
    return Sequence("pinch when nothing else can lift", memory=True, children=[
        Selector("no push can help?", memory=False, children=[NoPushPolicy(), PushesExhausted()]),
        ChooseGrasp("fingers"), FingerGraspGood(FINGER_GRASP_FLOOR, name="FingerGraspAboveFloor"),
        *_attempt("fingers")])


def _map_good() -> Behaviour:
    """SUCCESS when Φ passes and no lift failed since the last push (re-checked every tick)."""
    return Sequence("map good, no failed lift since the last push", memory=False, children=[
        Inverter("not just failed", LiftFailedSincePush()), PhiAboveThreshold()])


def push() -> Behaviour:
    """Ask the policy for a push and make it; a refused or failed push still ends the operation."""
    return Sequence("push", memory=True, children=[ChoosePush(), FailureIsSuccess("push done", ExecutePush())])


def operation_tree(name: str, operate: Behaviour, goal_objects: int | None = None, judgement: Behaviour | None = None,
                   done: Behaviour | None = None, goal: Goal | None = None) -> Behaviour:
    """One pass: guards, observe, then finish (:func:`finished` with ``goal_objects`` and ``done``)
    or judge (default :func:`judge`) and ``operate``.  ``goal``: the tree's own goal, used when
    neither the host nor the scenario gives one (stored as ``root.goal``)."""
    work = Sequence("judge and operate", memory=True, children=[judgement or judge(), operate])
    root = Sequence(name, memory=True, children=[
        guards(), observe(), Selector("finish or operate", memory=True, children=[finished(goal_objects, done), work])])
    root.goal = goal
    return root


# -- the built-in trees -----------------------------------------------------------------------------------
def static_pick_and_sort(goal_objects: int | None = None) -> Behaviour:
    """Lift at the best affordance every time (the paper's "static affordance map" baseline)."""
    return operation_tree("static pick and sort", pick_and_place(), goal_objects)


def lift_or_push() -> Behaviour:
    """The paper's decision: lift when Φ passes the threshold (or when there is no push policy, or
    the pushes since the last lift are exhausted), push otherwise.  A lift that just failed is
    followed by a push even when Φ passes: the same map would send the cup to the same place.  The
    run stops after twice the push cap in a row (no lift point appeared).

    Beyond the paper, before any of this: when Φ does not pass, the fingers pinch an object the
    finger grasp map finds good enough (:func:`pinch_when_suction_cannot`), so that the cell
    pushes only when neither mode can lift; and where no push can help and the cup has no lift
    point, the fingers pinch at a grasp the map scores lower (:func:`pinch_as_a_last_resort`)."""
    map_good = _map_good()
    lift_now = Selector("lift now?", memory=False, children=[map_good, NoPushPolicy(), PushesExhausted()])
    return Selector("lift or push", memory=True, children=[
        pinch_when_suction_cannot(),
        Sequence("lift when the map is good", memory=True, children=[lift_now, pick_and_place()]),
        pinch_as_a_last_resort(),
        Sequence("push while it can help", memory=True, children=[PushesWithoutLiftPoint(), push()]),
    ])


def active_pick_and_sort(goal_objects: int | None = None) -> Behaviour:
    """Push until Φ reaches the threshold, then lift (the paper's active exploration)."""
    return operation_tree("active pick and sort", lift_or_push(), goal_objects)


def paper_sim(goal_objects: int | None = 5) -> Behaviour:
    """The paper's simulation protocol: remove the object at p_M when Φ passes, else push."""
    decide = Selector("remove or push", memory=True, children=[
        Sequence("good map: remove", memory=True, children=[PhiAboveThreshold(), ChooseGrasp("suction"),
                                                            RemoveAtLiftPoint()]),
        push(),
    ])
    return operation_tree("paper simulation protocol", decide, goal_objects)


#: The built-in factories by name, as :data:`cell.registry.BUILTIN_TREES` lists them (the one list of names).
BUILTIN_TREES: dict[str, TreeFactory] = {
    name: globals()[path.partition(":")[2]] for name, path in registry.BUILTIN_TREES.items()}


def build_tree(tree: str, protocol: str = "pick-and-sort", goal_objects: int | None = None,
               search: Iterable[str | Path] = ()) -> Behaviour:
    """The root for a scenario's ``tree`` under ``protocol``; the paper-sim protocol always uses
    :func:`paper_sim` (its goal defaults to 5 removals).  ``tree`` is found as
    :func:`cell.registry.load_tree_factory` says (a "module:function" only with imports allowed;
    ``search``: folders to look in for its module, e.g. the scenario's).  A factory that is not a
    built-in and raises, or returns something other than a py_trees behaviour, is a :class:`UserError`
    (one line: the CLI exits 2)."""
    if protocol == "paper-sim":
        return paper_sim() if goal_objects is None else paper_sim(goal_objects)
    factory = registry.load_tree_factory(tree, search)
    if tree in BUILTIN_TREES:
        return factory(goal_objects=goal_objects)
    try:
        root = factory(goal_objects=goal_objects)
    except UserError:
        raise
    except Exception as error:  # the user's factory may fail in any way: say so in one line
        raise UserError(f"tree {shown(tree)}: the factory raised {type(error).__name__}: {clipped(str(error))}"
                        ) from None
    if not isinstance(root, Behaviour):
        raise UserError(f"tree {shown(tree)} returned {shown(root)} (a {type(root).__name__}), not a py_trees "
                        "behaviour")
    return root


def render_tree(root: Behaviour, fmt: str = "ascii") -> str:
    """The tree as text: ``ascii`` (py_trees' unicode art) or ``dot`` (Graphviz source)."""
    if fmt == "ascii":
        return py_trees.display.unicode_tree(root)
    if fmt == "dot":
        return py_trees.display.dot_tree(root).to_string()
    raise ValueError(f"unknown tree format {fmt!r} (ascii, dot, png)")
