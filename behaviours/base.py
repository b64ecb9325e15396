"""Base classes: a behaviour with its cell's services and blackboard, one that runs a skill step,
and one that runs a heavy job off the tick.

Services come with the tree's ``setup(services=CellServices)`` (py_trees hands the keyword
arguments of ``BehaviourTree.setup`` to every behaviour); the blackboard keys below are relative
to the cell's namespace (``services.namespace``, e.g. ``/cell_1/frame``), so two cells in one
process never see each other's data.  A behaviour lists the keys it uses in ``reads`` / ``writes``
and gets them registered, with that access, in ``setup()``.

The time model.  The runner owns time: every tick it ticks the tree once, then advances the
clock by one control period (in simulation the physics steps; on hardware the clock waits for the
period boundary and the arm sends its next servo target there).  Behaviours never block and never
advance the clock: a tick must return well within one control period, or a real arm misses its
servo targets.  So every behaviour is started in ``initialise()``, polled in ``update()`` (RUNNING
until its work is over) and cancelled in ``terminate()``:

- a motion is a :class:`StepBehaviour` (the backend moves the arm while the tree polls), its
  planning (IK + Ruckig) a job on the executor (``skills.steps.ArmMotionStep``);
- heavy perception and decisions (capture, the emptiness check, affordance inference, Φ, the lift
  point, the push policy, the finger grasp map)
  are :class:`JobBehaviour` s: ``make_job()`` (on the tick, reading the blackboard) returns a
  callable the cell's executor (``services.executor``, ``skills.executor``) runs, and
  ``on_result(result)`` (on the tick again) writes the blackboard and sends the events.

In simulation the executor is inline (the job runs inside ``initialise()``; a tick costs no
simulated time, so runs are deterministic and unchanged); on hardware it runs jobs on worker
threads and the tick returns at once.
"""
from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable
from typing import Any

import py_trees
from py_trees.common import Access, Status

from behaviours.services import CellServices
from robots.interface import Hand
from skills.executor import JobHandle
from skills.steps import Step, StepStatus

#: Blackboard keys the behaviours exchange (relative to the cell's namespace).
FRAME = "frame"  # robots.interface.RGBDFrame: the latest capture
AFFORDANCE = "affordance"  # np.ndarray HxW float32 in [0, 1]
PHI = "phi"  # skills.perception.phi.PhiResult of the latest map
LIFT_POINT = "lift_point"  # skills.grasp.LiftPoint chosen for the next lift
OBJECT_CLASS = "object_class"  # str | None: class of the object at the lift point
PUSH_ACTION = "push_action"  # skills.policy.actions.PushAction chosen by the policy
FINGER_GRASP = "finger_grasp"  # skills.perception.finger_map.FingerGrasp chosen for the next pinch, or None
PLACEMENT = "placement"  # skills.grasp_modes.Placement: where the object being carried goes
#: The decision state: what the tree remembers between operations.
PUSHES_SINCE_LIFT = "pushes_since_lift"  # int: pushes made since the last lift attempt
FAILED_LIFTS = "failed_lifts"  # int: failed lifts in a row at the same place
LAST_FAILED_LIFT = "last_failed_lift"  # np.ndarray (3,) world point of the last failed lift, or None
FAILED_SUCTION_SPOTS = "failed_suction_spots"  # tuple of np.ndarray (3,): failed suction lifts since the last push
FAILED_GRASP_SPOTS = "failed_grasp_spots"  # tuple of np.ndarray (3,): the other modes' failed lifts since the last push
BIN_STACKS = "bin_stacks"  # dict bin name -> list of heights (m) stacked at each place (skills.grasp.bin_slots)

DATA_KEYS = (FRAME, AFFORDANCE, PHI, LIFT_POINT, OBJECT_CLASS, PUSH_ACTION, FINGER_GRASP, PLACEMENT)
#: Initial values of the decision state (a fresh copy for each cell).
DECISION_STATE: dict[str, Any] = {PUSHES_SINCE_LIFT: 0, FAILED_LIFTS: 0, LAST_FAILED_LIFT: None,
                                  FAILED_SUCTION_SPOTS: (), FAILED_GRASP_SPOTS: (),
                                  BIN_STACKS: {}}

_STATUS = {StepStatus.RUNNING: Status.RUNNING, StepStatus.SUCCESS: Status.SUCCESS,
           StepStatus.FAILURE: Status.FAILURE}


def cell_blackboard(namespace: str, name: str = "cell") -> py_trees.blackboard.Client:
    """A client with write access to every key of the cell in ``namespace``, the decision state set
    to its initial values (what the cell owning the namespace makes once, before the first tick)."""
    client = py_trees.blackboard.Client(name=name, namespace=namespace)
    for key in (*DATA_KEYS, *DECISION_STATE):
        client.register_key(key=key, access=Access.WRITE)
    for key, value in DECISION_STATE.items():
        client.set(key, dict(value) if isinstance(value, dict) else value)
    return client


def leave_hand_safe(hand: Hand) -> None:
    """The hand's state after an interrupt (see ``behaviours/lifting.py``): the vacuum stays on
    only while the cup holds a seal or the fingers hold an object, otherwise it is vented; the
    fingers and the rod are left holding where their cancelled motion stopped them."""
    if hand.vacuum_on() and not (hand.vacuum_sealed() or hand.holding()):
        hand.set_vacuum(False)


class CellBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour of a cell; subclasses list their blackboard keys in ``reads`` / ``writes``.

    ``setup(services=...)`` must run before the first tick (``BehaviourTree.setup`` does it).
    """

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or type(self).__name__)
        self._services: CellServices | None = None
        self.bb: py_trees.blackboard.Client | None = None

    def setup(self, **kwargs: Any) -> None:
        """Keep the cell's services (``services=``) and register the keys in its namespace."""
        services = kwargs.get("services")
        if not isinstance(services, CellServices):
            raise TypeError(f"{self.name}: setup() needs services=CellServices (BehaviourTree.setup(services=...))")
        self._services = services
        if self.bb is not None:
            self.bb.unregister(clear=False)
            self.blackboards.remove(self.bb)
        self.bb = self.attach_blackboard_client(name=self.name, namespace=services.namespace)
        for key in set(self.reads) - set(self.writes):  # write access reads too
            self.bb.register_key(key=key, access=Access.READ)
        for key in self.writes:
            self.bb.register_key(key=key, access=Access.WRITE)

    @property
    def services(self) -> CellServices:
        if self._services is None:
            raise RuntimeError(f"{self.name} was ticked before setup(services=...)")
        return self._services

    def read(self, key: str):
        return self.bb.get(key)

    def write(self, key: str, value) -> None:
        self.bb.set(key, value, overwrite=True)


class StepBehaviour(CellBehaviour):
    """Runs one :class:`skills.steps.Step`: built and started in ``initialise()``, polled in
    ``update()`` (RUNNING until it ends), cancelled in ``terminate()`` when interrupted, which also
    leaves the hand safe (:func:`leave_hand_safe`).  :meth:`pause` / :meth:`resume` hold the step
    and take it on (``Cell.pause``)."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self._step: Step | None = None
        self._running = False

    @abstractmethod
    def make_step(self) -> Step:
        """The step to run this time (reads the blackboard as needed)."""

    def initialise(self) -> None:
        self._step = self.make_step()
        self._step.use_executor(self.services.executor)  # its planning runs there
        self._step.start()
        self._running = True

    def update(self) -> Status:
        result = self._step.poll()
        self.feedback_message = result.message
        status = _STATUS[result.status]
        if status is not Status.RUNNING:
            self._running = False
            if status is Status.FAILURE:
                self.on_failure(result.message)
        return status

    def on_failure(self, message: str) -> None:
        """Hook for failures (default: log an event)."""
        self.services.emit("step_failed", behaviour=self.name, reason=message)

    def terminate(self, new_status: Status) -> None:
        """Interrupted (``INVALID`` while its step runs): cancel the step, leave the hand safe."""
        if new_status is Status.INVALID and self._running and self._step is not None:
            self._step.cancel()
            leave_hand_safe(self.services.robot.hand)
            self.feedback_message = "interrupted"
        self._running = False

    def pause(self) -> None:
        """Hold the running step (the arm brakes, the hand holds) until :meth:`resume`."""
        if self._running and self._step is not None:
            self._step.pause()

    def resume(self) -> None:
        if self._running and self._step is not None:
            self._step.resume()


class JobBehaviour(CellBehaviour):
    """Runs one heavy job on the cell's executor (``services.executor``) without blocking the tick.

    ``initialise()`` submits :meth:`make_job`'s callable; ``update()`` is RUNNING until the job is
    done, then returns :meth:`on_result` of its value (an exception the job raised is raised here,
    on the ticking thread); ``terminate()`` while the job runs cancels it (its result is never
    delivered, nothing is written).  When :meth:`on_result` returns RUNNING (e.g. the host has not
    decided yet) the next tick submits a fresh job.  With the inline executor of simulation the
    job runs inside ``initialise()`` and the behaviour ends in its first tick, as a behaviour doing
    the work in ``update()`` would.

    Subclasses read the blackboard in :meth:`make_job` (the job gets values, never the
    blackboard) and write it, and send events, only in :meth:`on_result`.
    """

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self._job: JobHandle | None = None

    @abstractmethod
    def make_job(self) -> Callable[[], Any]:
        """The work to do this time, as a callable without arguments (runs on the executor)."""

    @abstractmethod
    def on_result(self, result: Any) -> Status:
        """Take the job's result on the ticking thread: write the blackboard, send events, and say
        how the behaviour ended (RUNNING: submit a fresh job next tick)."""

    def _submit(self) -> None:
        self._job = self.services.executor.submit(self.make_job(), name=self.name)

    def initialise(self) -> None:
        self._submit()

    def update(self) -> Status:
        if self._job is None:
            self._submit()
        if not self._job.done():
            self.feedback_message = "working"
            return Status.RUNNING
        job, self._job = self._job, None
        return self.on_result(job.result())

    def terminate(self, new_status: Status) -> None:
        """Interrupted while the job runs: cancel it (no result will be written)."""
        if self._job is not None:
            self._job.cancel()
            self._job = None
            if new_status is Status.INVALID:
                self.feedback_message = "interrupted"
