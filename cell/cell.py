"""The cell as a whole: a scenario's devices, skills, models and tree, driven one tick at a time.

Embedding API for a host controller::

    cell = Cell.from_scenario("scenarios/demo.yaml", seed=3)
    cell.on_event(lambda e: print(e["t"], e["event"]))
    while not cell.done:
        cell.tick()            # one tree tick, then one control period of the world
    print(cell.report()["objects_sorted_correctly"])
    cell.close()

or simply ``report = cell.run()``.  The cell runs on any backend's :class:`robots.interface.Robot`
(the scenario's ``backend``, or ``Cell.from_scenario(path, backend="ur-emulated")``, built by its
registration in :mod:`cell.backends`, or a host's own ``parts=``); where the backend has an oracle
(the simulator, the emulator) a :class:`cell.judge.SimJudge` gives the report's object verdicts,
elsewhere the report says "unknown".  A backend that can fail (a UR arm: protective stop, dropped link) is checked after
every tick and its fault stops the run.  The runner owns time: each tick advances the robot's clock by one
control period after ticking the tree; behaviours never block.

Holding and ending a run: :meth:`Cell.stop` (end it now, with a reason), :meth:`Cell.pause` and
:meth:`Cell.resume` (hold it, then go on), :meth:`Cell.interrupt` (halt the pass, keep the run).
All four may be called from an event hook or from another thread: they post a request
(:mod:`cell.requests`) that the ticking thread serves (at the end of the tick under way, or at the
next tick); called on the ticking thread between ticks, they act at once.  The report is assembled
by :mod:`cell.run_report`.  Every cell has its own blackboard namespace (``/cell_N``) and services,
so several cells can run in one process, ticked in any interleaving.
"""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Status

from behaviours.base import (
    BIN_STACKS,
    DECISION_STATE,
    CellBehaviour,
    StepBehaviour,
    cell_blackboard,
    leave_hand_safe,
)
from behaviours.goal import Goal
from behaviours.services import CellServices, EventHook, RunRecord
from cell.backends import BackendParts, backend, build_backend
from cell.errors import UserError
from cell.judge import DONE_VERDICTS, IN_A_BIN, IN_ANOTHER_BIN, IN_ITS_BIN, VERDICT_OF_LOCATION, SimJudge
from cell.models import make_affordance, make_policy
from cell.requests import RequestBox
from cell.run_report import judge_goal, object_accounting, run_report
from cell.scenario import Scenario, load_scenario
from cell.trees import build_tree
from robots.display import display_problem
from skills.executor import Executor, InlineExecutor
from skills.grasp import GraspSkill
from skills.grasp_modes import build_grasp_modes
from skills.kinematics import Kinematics
from skills.limits import MotionLimits
from skills.motion import ArmMotions
from skills.policy.policies import PushPolicy
from skills.push import PushSkill
from skills.steps import brake

#: A tree pass failing this many times in a row (not by a guard) ends the run.
MAX_FAILED_PASSES = 5
#: Objects lifted (or removed) that end a test, per protocol (None: until the workspace is empty).
PROTOCOL_GOALS: dict[str, int | None] = {"pick-and-sort": None, "paper-sim": 5, "paper-real": None}
#: After a stop the clock runs on (the tree no longer ticked) until the arm is this still, rad/s ...
STILL_SPEED = 0.01
#: ... or this many seconds passed (a stop from full speed takes about 0.2 s).
SETTLE_TIMEOUT = 2.0
#: After the robot reports a fault (protective stop, dropped link), the tree may run this long
#: (s) to abort what it was doing -- the lift's vent and retract -- before the run is stopped.
FAULT_GRACE = 0.5

_CELL_NUMBERS = itertools.count(1)
#: The keywords of :meth:`Cell.from_scenario` that change the scenario (:meth:`Scenario.with_overrides`).
OVERRIDES = ("goal", "sensor", "resolution", "weights", "backend", "backend_settings", "affordance", "protocol")


__all__ = ["DONE_VERDICTS", "IN_ANOTHER_BIN", "IN_A_BIN", "IN_ITS_BIN", "VERDICT_OF_LOCATION", "Cell"]


class Cell:
    """One pick cell running one scenario's tree on any backend's robot."""

    def __init__(self, scenario: Scenario, seed: int | None = None, *, policy: PushPolicy | None = None,
                 tree: py_trees.behaviour.Behaviour | None = None, parts: BackendParts | None = None,
                 executor: Executor | None = None, gui: bool = False) -> None:
        """Build the cell of ``scenario`` on its backend and its tree.

        What to run is the scenario's: change it with :meth:`Scenario.with_overrides` (the sensor,
        the decision resolution, weight files, the backend, the policy's name, the goal, ...), or
        with the same keywords of :meth:`from_scenario`.

        Args:
            scenario: the scene, tree, policy, goal, limits and backend.
            seed: the run's seed (default the scenario's): object drops, camera noise, policies.
            policy: a push policy object instead of the scenario's named one (a host's own, or an
                :class:`~skills.policy.policies.ExternalPushPolicy` the host feeds).
            tree: an already built tree to run instead of building the scenario's (the same object may
                run in one cell after another, on any backend: the cell sets it up with its services).
            parts: an already built backend (a host's own Robot, with a judge or None); the cell
                closes it.  The cell's layout is the scenario's either way.
            executor: where the behaviours' heavy work runs (``skills.executor``); default the
                backend's (inline on a simulated clock: deterministic runs; a worker thread on a
                real-time one: the tick keeps its period).
            gui: open the simulator's window (a backend that has one).

        The goal (what done means) is the scenario's ``goal``, else the tree's own (``root.goal``),
        else the protocol's (every object; 5 removals for paper-sim).
        """
        if gui and (problem := display_problem(os.environ.get("DISPLAY"))) is not None:
            raise UserError(f"--gui needs a display ({problem}); run without --gui for a headless run")
        self.scenario = scenario
        self.seed = scenario.seed if seed is None else int(seed)
        self.protocol = scenario.protocol
        if policy is not None:
            push_policy, self.policy_name = policy, policy.name
        else:
            self.policy_name = scenario.policy
            push_policy = make_policy(self.policy_name, scenario.perception.weights.policy,
                                      workspace=scenario.layout().workspace_bounds())
        self.affordance_name = scenario.perception.affordance
        if self.protocol == "paper-sim" and parts is None and not backend(scenario.backend.kind).judged:
            raise UserError(f"{scenario.source}: the paper-sim protocol removes objects by the simulator's "
                            f"oracle; the {scenario.backend.kind} backend has none")
        given = scenario.goal
        protocol_goal = PROTOCOL_GOALS.get(self.protocol)
        goal_objects = given.objects if given is not None and given.objects is not None else protocol_goal
        self.root = tree if tree is not None else build_tree(scenario.tree, self.protocol, goal_objects,
                                                             search=(scenario.folder,))
        self.parts = parts or build_backend(scenario, self.seed, gui)
        try:
            self.backend = self.parts.kind
            self.judge: SimJudge | None = self.parts.judge
            self.robot = self.parts.robot
            kinematics = Kinematics()
            self.limits: MotionLimits = self.parts.limits
            motions = ArmMotions(self.robot, kinematics, self.limits)
            limits = scenario.limits
            self.namespace = f"/cell_{next(_CELL_NUMBERS)}"
            grasp = GraspSkill(self.robot, motions)
            if executor is None:
                executor = self.parts.backend.make_executor() if self.parts.backend is not None else InlineExecutor()
            self.services = CellServices(
                robot=self.robot, layout=scenario.layout(), motions=motions, grasp=grasp,
                push=PushSkill(self.robot, motions), grasp_modes=build_grasp_modes(grasp),
                affordance=make_affordance(self.affordance_name, scenario.perception.weights.affordance),
                affordance_name=self.affordance_name, phi=scenario.perception.phi.config(),
                policy=push_policy, sort_rule=dict(scenario.sort), namespace=self.namespace,
                max_operations=limits.max_operations, max_failed_lifts=limits.max_failed_lifts_same_object,
                max_pushes_before_lift=limits.push_cap, rng=np.random.default_rng(self.seed),
                remove_object_at=(self.judge.remove_object_at if self.protocol == "paper-sim" and self.judge is not None
                                  else None),
                executor=executor,
            )
            if self.judge is not None:  # it follows the run to name what moved an object out of the workspace
                self.services.events.subscribe(self.judge.observe)
            self.max_sim_seconds = limits.max_sim_seconds
            self.blackboard = cell_blackboard(self.namespace, name=f"cell{self.namespace}")
            self.goal: Goal = given or getattr(self.root, "goal", None) or Goal(objects=protocol_goal)
            self.services.goal = self.goal
            self.tree = py_trees.trees.BehaviourTree(self.root)
            # no timeout: py_trees times setup out with a signal (main thread only)
            self.tree.setup(services=self.services)
        except BaseException:
            self.parts.closer()  # the backend (an emulator process, connections) must not outlive a failed build
            raise
        self._failed_passes = 0
        self._fault_since: float | None = None
        self._wall = 0.0
        self.passes = 0
        # stop / pause / resume / interrupt, served on the ticking thread (cell.requests)
        self._requests = RequestBox()
        self._handlers = {"stop": self._halt, "pause": self._hold, "resume": self._go_on_after_hold,
                          "interrupt": self._interrupt}
        self.paused = False
        self._closed = False

    @classmethod
    def from_scenario(cls, path: str | Path | Scenario, seed: int | None = None, **options: Any) -> Cell:
        """Load (and validate) a scenario file and build its cell.

        ``options`` are :class:`Cell`'s keywords (``policy`` as an object, ``tree``, ``parts``,
        ``executor``, ``gui``) and :meth:`Scenario.with_overrides`'s (``goal``, ``sensor``,
        ``resolution``, ``weights``, ``backend``, ``backend_settings``, ``policy`` as a name,
        ``affordance``, ``protocol``, ``tree`` as a name), e.g.
        ``Cell.from_scenario("scenarios/demo.yaml", seed=3, goal=Goal(objects=3))``."""
        scenario = path if isinstance(path, Scenario) else load_scenario(path)
        overrides = {key: options.pop(key) for key in list(options) if key in OVERRIDES}
        for key in ("policy", "tree"):  # a name is the scenario's, an object the cell's
            if isinstance(options.get(key), str):
                overrides[key] = options.pop(key)
        if overrides:
            scenario = scenario.with_overrides(**overrides)
        return cls(scenario, seed, **options)

    # -- driving ------------------------------------------------------------------------------------
    @property
    def record(self) -> RunRecord:
        return self.services.record

    @property
    def done(self) -> bool:
        """True once the run reached its goal, a guard or :meth:`stop` ended it, or its time is up."""
        return self.record.finished or bool(self.record.stop_reason)

    @property
    def wall_seconds(self) -> float:
        """Wall time spent in :meth:`tick` so far, s."""
        return self._wall

    def on_event(self, hook: EventHook) -> None:
        """Call ``hook(event_dict)`` for every event from now on (e.g. to forward to a host); the
        run record has counted the event when the hook sees it."""
        self.services.events.subscribe(hook)

    def tick(self) -> Status:
        """Tick the tree once, then advance the world by one control period.

        Paused or done, the tree is not ticked; the clock still advances.
        """
        start = time.perf_counter()
        requests = self._requests
        if not requests.attention or self._serve():
            requests.ticking = True
            try:
                self._tick_tree()
            finally:
                requests.ticking = False
            status = self.root.status
            if status is not Status.RUNNING:
                self.passes += 1
                self._end_of_pass(status)
            if requests.attention:
                self._serve()  # a stop or pause asked during this tick (an event hook) acts before time moves on
            self._check_health(status)
        self.robot.clock.advance(self.robot.control_period)
        if self.robot.clock.now() > self.max_sim_seconds and not self.done:
            self._halt(f"simulated time limit of {self.max_sim_seconds:.0f} s reached")
        self._wall += time.perf_counter() - start
        return self.root.status

    def _tick_tree(self) -> None:
        """One tick of the tree: ``BehaviourTree.tick()``, without its walk over every node for
        visitors when the tree has none (py_trees walks all of them each tick, visitors or not; for
        the paper's tree of 130 nodes ticked 50 times a simulated second, a few per cent of a push)."""
        tree = self.tree
        if tree.visitors or tree.pre_tick_handlers or tree.post_tick_handlers:
            tree.tick()
            return
        for _ in tree.root.tick():
            pass
        tree.count += 1

    @property
    def sim(self):
        """The simulated cell (:class:`robots.pybullet.cell.SimCell`) of the ``sim`` backend, else None
        (evaluation, recording and tests only)."""
        return self.parts.sim

    def _check_health(self, status: Status) -> None:
        """Stop the run when the robot reports a fault (protective or emergency stop, the control script
        stopped, a dropped or stalled link): at once when the tree's pass has ended, else after
        :data:`FAULT_GRACE` seconds in which the tree aborts what it was doing."""
        if self.parts.health is None or self.done:
            return
        problem = self.parts.health()
        if not problem:
            self._fault_since = None
            return
        now = self.robot.clock.now()
        if self._fault_since is None:
            self._fault_since = now
        if status is not Status.RUNNING or now - self._fault_since >= FAULT_GRACE:
            self._halt(f"robot fault: {problem}", settle=False)

    def _end_of_pass(self, status: Status) -> None:
        if self.done:
            self._requests.attend()
            return
        if status is Status.SUCCESS:
            self._failed_passes = 0
            return
        self._failed_passes += 1
        tip = self.root.tip()
        reason = f"{tip.name}: {tip.feedback_message}" if tip is not None else "unknown"
        self.services.emit("pass_failed", reason=reason)
        if self._failed_passes >= MAX_FAILED_PASSES:
            self._halt(f"the tree failed {MAX_FAILED_PASSES} passes in a row ({reason})")

    def run(self, progress: Callable[[Cell], None] | None = None) -> dict:
        """Tick until done (``progress(cell)`` after every pass); returns :meth:`report`."""
        self._requests.own()
        passes = self.passes
        while not self.done:
            self.tick()
            if progress is not None and self.passes != passes:
                passes = self.passes
                progress(self)
        return self.report()

    # -- stop, pause, resume ------------------------------------------------------------------------------
    def stop(self, reason: str = "stopped by the host") -> None:
        """End the run: halt the tree (every running behaviour's ``terminate``: the arm brakes, the
        hand is left as ``behaviours/lifting.py`` says), let the clock run until the arm is still,
        send ``stopped`` with ``reason``; ``done`` is then True and the report's ``stop_reason`` is
        ``reason``.  On a run that is already over it only makes sure nothing moves.

        Safe from an event hook or another thread: the halt happens on the ticking thread, at the
        end of the tick under way or at the next :meth:`tick` (or :meth:`close`).
        """
        self._request("stop", reason)

    def pause(self) -> None:
        """Hold the run: the running step brakes the arm and holds the hand (the vacuum as it is),
        the tree is no longer ticked, the clock runs on (``paused`` event).  Served like :meth:`stop`."""
        self._request("pause")

    def resume(self) -> None:
        """Go on after :meth:`pause` (the held step goes on to its goal) or :meth:`interrupt` (a fresh
        pass starts): ``resumed`` event."""
        self._request("resume")

    def interrupt(self) -> None:
        """Halt the tree at once as :meth:`stop` does (the arm brakes, the hand is left safe) but keep the
        run: the cell stays paused (``interrupted`` event) until :meth:`resume`, which starts a fresh
        pass.  A line's Abort (``cell.line``).  Served like :meth:`stop`."""
        self._request("interrupt")

    # -- continuous work: a host that runs one cell through many goals (cell.line) -----------------------
    @property
    def pass_running(self) -> bool:
        """True while a pass of the tree is under way (between passes a host may change the goal)."""
        return self.root.status is Status.RUNNING

    def set_goal(self, goal: Goal | Mapping, sort_rule: Mapping[str, str] | None = None) -> None:
        """Work toward ``goal`` from the next pass on, sorting by ``sort_rule`` (class -> bin; None:
        keep the rule).  Call it between passes (:attr:`pass_running` False) from the ticking thread:
        the pass under way chose its bin by the old rule.  Continue a run that has ended with :meth:`go_on`."""
        goal = Goal.from_value(goal)
        if sort_rule is not None:
            layout = self.services.layout
            for name in sort_rule.values():
                layout.bin(name)  # an unknown bin raises here, before anything changes
            self.services.sort_rule = dict(sort_rule)
        self.goal = self.services.goal = goal

    def go_on(self) -> None:
        """Continue a run its tree ended (its goal reached, a guard's or a halt's ``stopped``): the
        record's ``finished``, ``reached`` and ``stop_reason`` are cleared (its events stay) and the next
        tick starts a fresh pass.  From the ticking thread, between ticks."""
        record = self.record
        record.finished, record.reached, record.stop_reason = False, None, ""
        self._failed_passes = 0
        self._requests.attend()

    def forget_decisions(self) -> None:
        """Reset the tree's memory of the latest operations (pushes since the last lift, failed lifts in
        a row and where, failed suction spots) to its start values, the bins' stacks kept: after an
        operator changed the workspace (took an object the cell gave up on).  From the ticking thread,
        between ticks."""
        for key, value in DECISION_STATE.items():
            if key != BIN_STACKS:
                self.blackboard.set(key, value)

    def empty_bin(self, name: str) -> list[str]:
        """The bin ``name`` was emptied (an operator took its tote away): the next carries stack from its
        floor again, and where the backend has an oracle (the simulator) the objects in it leave the
        world.  Returns the names of the objects taken out (empty without an oracle).  From the ticking
        thread, between ticks; KeyError for an unknown bin."""
        self.services.layout.bin(name)
        stacks = dict(self.blackboard.get(BIN_STACKS))
        stacks.pop(name, None)
        self.blackboard.set(BIN_STACKS, stacks)
        taken = []
        if self.judge is not None:
            for state in self.judge.oracle.ground_truth():
                if state.location == f"bin:{name}":
                    self.judge.oracle.remove_object(state.name)
                    taken.append(state.name)
        return taken

    def _request(self, kind: str, reason: str = "") -> None:
        if self._requests.post(kind, reason):  # the ticking thread, between ticks: at once
            self._serve()

    def _serve(self) -> bool:
        """Serve the pending requests (ticking thread only); True when the tree may be ticked."""
        return self._requests.serve(self._handlers, lambda: self.paused or self.done)

    def _hold(self, _reason: str = "") -> None:
        """``pause``: the running steps brake and hold, the tree is no longer ticked."""
        if not self.paused and not self.done:
            for behaviour in self._running_steps():
                behaviour.pause()
            self.paused = True
            self.services.emit("paused")

    def _go_on_after_hold(self, _reason: str = "") -> None:
        """``resume``: the held steps go on to their goals (after an interrupt, a fresh pass starts)."""
        if self.paused and not self.done:
            for behaviour in self._running_steps():
                behaviour.resume()
            self.paused = False
            self.services.emit("resumed")

    def _interrupt(self, _reason: str = "") -> None:
        """``interrupt``: halt the tree, keep the run, stay paused."""
        self._halt(None)
        self.paused = True
        self.services.emit("interrupted")

    def _running_steps(self) -> list[StepBehaviour]:
        return [b for b in self.root.iterate() if isinstance(b, StepBehaviour) and b.status is Status.RUNNING]

    def _halt(self, reason: str | None, settle: bool = True) -> None:
        """Interrupt the tree, brake the arm, leave the hand safe; ``settle``: run the clock until the
        arm is still; then, with ``reason``, end the run with ``stopped`` (ignored when it is already
        over): a hook that hears ``stopped`` finds the arm still."""
        ending = bool(reason) and not self.done
        self.root.stop(Status.INVALID)
        self.paused = False
        try:
            leave_hand_safe(self.robot.hand)
            brake(self.robot, self.limits)
        except RuntimeError as exc:  # a real robot's link may be gone; the controller stops the arm itself
            if self.parts.health is None or not self.parts.health():
                raise
            self.services.emit("halt_incomplete", reason=str(exc))
        self._requests.attend()
        if settle:
            clock, arm = self.robot.clock, self.robot.arm
            deadline = clock.now() + SETTLE_TIMEOUT
            while np.abs(arm.joint_velocities()).max() > STILL_SPEED and clock.now() < deadline:
                clock.advance(self.robot.control_period)
        if ending:
            self.services.emit("stopped", reason=reason)

    def close(self) -> None:
        """Halt what runs (a pending stop is served first), free the cell's blackboard keys and
        close the backend.  Idempotent."""
        if self._closed:
            return
        self._serve()
        self._halt(None, settle=False)
        for behaviour in self.root.iterate():
            for client in behaviour.blackboards:
                client.unregister(clear=True)
            behaviour.blackboards.clear()  # released: a later cell running the same tree attaches its own
            if isinstance(behaviour, CellBehaviour):
                behaviour.bb = None
        self.blackboard.unregister(clear=True)
        self.services.executor.shutdown()
        self._closed = True
        self.parts.closer()

    def __enter__(self) -> Cell:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- evaluation (the judge's oracle, where the backend has one) -----------------------------------
    def object_accounting(self) -> dict[str, dict]:
        """Where every object ended and whether it is where the sort rule wants it (the judge's
        verdicts); without a judge (a real cell) every scenario object with location and verdict
        "unknown" (:func:`cell.run_report.object_accounting`)."""
        return object_accounting(self.judge, self.services.bin_for, self.scenario, self.seed)

    def judge_goal(self, objects: dict[str, dict]) -> tuple[bool, str]:
        """Whether the goal the tree reported reached holds in the judge's verdicts (see
        :func:`cell.judge.check_goal`); without a judge the tree's word is all there is."""
        return judge_goal(self.judge, self.record, objects)

    def report(self) -> dict:
        """The run's report (``report.json``; docs/getting-started.md lists the keys), assembled by
        :func:`cell.run_report.run_report`.

        ``success``: the goal was reached (``goal_reached``) and the judge's ground truth agrees
        (:meth:`judge_goal`); ``stop_reason`` says why whenever ``success`` is false.  Without a judge
        (a real cell) the object counts are "unknown" and ``success`` is the tree's word
        (``judged_by`` says which).  ``tree_pushes``: the tree has a push behaviour (without one
        ``policy`` is never asked).  ``clock``: "simulated" or "robot (wall time)" (the robot clock's
        ``simulated``), ``clock_seconds`` the run's time on it, ``sim_seconds`` the same on a
        simulated clock and None on wall time."""
        return run_report(self)
