"""Non-blocking skill steps: the unit a behaviour starts, polls and cancels.

A :class:`Step` is one primitive of a skill (an arm motion, a finger closure, a vacuum check).  It
is started once, polled every control period until it reports success or a failure with its
reason, and cancelled if its owner is interrupted.  Skills are lists of steps; behaviours wrap one
step each (``behaviours/``), and :func:`run_steps` executes a list directly for scripts, tests and
benchmarks.  :class:`SequenceStep` runs steps one after the other as one step, :class:`ParallelStep`
at the same time (motions of different devices that are safe together); arm motions hand the arm on
to the next one without a stop through a shared :class:`ArmHandoff` (blending).

Cancelling is final: the arm brakes along a jerk-limited stop (:func:`brake`), a finger or rod
motion stops where it is and holds, a waiting condition stops waiting (and runs its ``on_cancel``),
and every later ``poll`` reports a failure "cancelled".  Pausing is not: ``pause`` brakes the arm
and holds the hand the same way, ``resume`` takes the step on to its original goal (an arm motion
re-planned as a joint move from where it stopped to the end of the motion it was following; a hand
motion re-commanded; a condition's remaining timeout restored).

A step never blocks its poller: an arm motion's planning (IK + Ruckig) runs on the executor the
step is given (:meth:`Step.use_executor`, ``skills.executor``).  Inline (simulation, and the
default) it is planned and started inside ``start`` as before; on a thread it is planned while the
step polls RUNNING, and the arm, holding where it is, starts following when the plan is there.
"""

from __future__ import annotations

import enum
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from robots.interface import JointTrajectory, MotionHandle, MotionStatus, Robot
from skills.executor import Executor, InlineExecutor, JobHandle
from skills.limits import MotionLimits
from skills.trajectory import (
    ArmState,
    MotionPlanningError,
    NeedsRest,
    ThroughMotion,
    plan_joint_move,
    plan_stop,
)


class StepStatus(enum.Enum):
    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


@dataclass(frozen=True)
class StepResult:
    """A step's status and, when it failed, why (or what it achieved)."""

    status: StepStatus
    message: str = ""

    @classmethod
    def running(cls) -> StepResult:
        return cls(StepStatus.RUNNING)

    @classmethod
    def success(cls, message: str = "") -> StepResult:
        return cls(StepStatus.SUCCESS, message)

    @classmethod
    def failure(cls, message: str) -> StepResult:
        return cls(StepStatus.FAILURE, message)


#: The result every poll of a cancelled step gives.
CANCELLED = StepResult(StepStatus.FAILURE, "cancelled")


class Step(ABC):
    """One primitive of a skill; ``start`` once, ``poll`` until not RUNNING, ``cancel`` to abort,
    ``pause`` / ``resume`` to hold it and go on."""

    name: str = "step"

    @abstractmethod
    def start(self) -> None: ...

    @abstractmethod
    def poll(self) -> StepResult: ...

    def cancel(self) -> None:  # noqa: B027 - steps without motion have nothing to stop
        """Stop what the step started (default: nothing to stop)."""

    def pause(self) -> None:  # noqa: B027 - steps without motion have nothing to hold
        """Hold what the step started until :meth:`resume` (default: nothing to hold)."""

    def resume(self) -> None:  # noqa: B027
        """Go on after :meth:`pause` toward the step's goal (default: nothing to restart)."""

    def use_executor(self, executor: Executor) -> None:  # noqa: B027 - steps without planning run nothing there
        """Run this step's heavy work (planning) on ``executor``; call before :meth:`start`
        (default: the step has none)."""


#: Joint speed (rad/s) below which the arm counts as still (a brake holds it at once).
STILL_SPEED = 1e-3


def brake(robot: Robot, limits: MotionLimits, acceleration: np.ndarray | None = None) -> MotionHandle | None:
    """Brake the arm from its measured state along the quickest jerk-limited stop (Ruckig velocity
    control to zero), then hold where it comes to rest; None when it is already still.

    ``acceleration`` (rad/s^2) is the arm's best-known acceleration -- what the followed trajectory
    commands now, since no encoder measures it -- so braking mid-move stays continuous in
    acceleration; None: from rest acceleration (zero).
    """
    arm = robot.arm
    velocities = arm.joint_velocities()
    if float(np.abs(velocities).max()) < STILL_SPEED:
        arm.stop()
        return None
    a = np.zeros(len(velocities)) if acceleration is None else acceleration
    stop = plan_stop(arm.joint_positions(), velocities, a, limits, robot.control_period)
    return arm.follow(stop)



class ArmHandoff:
    """The trajectory the arm follows now, shared by the :class:`ArmMotionStep` s of one arm, so
    that a step starts from the commanded state of the motion before it (blending).

    Each step records what it follows; the next one to start asks :meth:`state`: while the recorded
    motion still runs (a :class:`skills.trajectory.ThroughMotion` past its via point, on its stop)
    that is the trajectory's commanded state now; once it has ended, been replaced or cancelled, the
    arm is at rest where it is measured.
    """

    def __init__(self) -> None:
        self._trajectory: JointTrajectory | None = None
        self._started_at = 0.0
        self._motion: MotionHandle | None = None

    def record(self, trajectory: JointTrajectory, started_at: float, motion: MotionHandle) -> None:
        """The arm follows ``trajectory`` since clock time ``started_at`` (s) under ``motion``."""
        self._trajectory, self._started_at, self._motion = trajectory, started_at, motion

    def moving(self) -> bool:
        """Whether the recorded motion still runs."""
        return self._motion is not None and not self._motion.done()

    def state(self, robot: Robot) -> ArmState:
        """The state the next motion starts from (commanded while moving, measured at rest)."""
        if self.moving():
            return ArmState(*self._trajectory.state(robot.clock.now() - self._started_at))
        return ArmState.rest(robot.arm.joint_positions())


class ArmMotionStep(Step):
    """Follow a trajectory planned when the step starts, from the arm's state at that moment.

    The planning runs on the step's executor (:meth:`use_executor`; inline by default): inline the
    motion starts inside :meth:`start`; on a thread the step polls RUNNING until the plan is there,
    then starts following it (the arm holds still meanwhile, so the plan's start is still where the
    arm is).  Cancelled or paused while planning, the plan is dropped (``resume`` plans again).

    **Blending.**  With a ``handoff`` shared with the step before, the plan starts from that step's
    commanded state: when it ended passing a via point at speed, from that moving state, so the arm
    does not stop in between.  A plan that returns a :class:`~skills.trajectory.ThroughMotion`
    makes this step succeed at its via point, leaving the arm on the motion's stop for the next
    step to take over (or to come to rest, jerk-limited, if none does).  A moving start needs the
    plan to be ready in the same control period (the inline executor): a plan that comes later is
    made again from where the arm is by then, and once the stop has ended, from rest.  A plan that
    cannot start from the motion (:class:`~skills.trajectory.NeedsRest`) waits for the stop to end.

    Args:
        name: what the motion is for (shown in failures).
        robot: the cell's devices.
        plan: maps the start state (:class:`~skills.trajectory.ArmState`) to the trajectory to
            follow, or to a through motion; may raise :class:`MotionPlanningError`, reported as
            the step's failure.
        limits: used to plan the smooth stop on cancel.
        handoff: shared by the steps of one arm (default: a fresh one, i.e. start from rest).

    Attributes:
        planned_duration: Ruckig's duration of the motion followed, s (to the via point for a
            through motion).
        executed_duration: clock seconds from following the motion to the step's success.
    """

    def __init__(self, name: str, robot: Robot, plan: Callable[[ArmState], JointTrajectory | ThroughMotion],
                 limits: MotionLimits, handoff: ArmHandoff | None = None) -> None:
        self.name = name
        self._robot = robot
        self._plan = plan
        self._limits = limits
        self._handoff = handoff or ArmHandoff()
        self._motion: MotionHandle | None = None
        self._goal: np.ndarray | None = None  # the joints (rad) the motion ends at (its via point)
        self._trajectory: JointTrajectory | None = None  # what is followed, and since when (clock s)
        self._started_at = 0.0
        self._through: float | None = None  # s into the trajectory at which the step succeeds
        self._error = ""
        self._held = False  # paused: braking or holding, goal kept
        self._cancelled = False
        self._executor: Executor = InlineExecutor()
        self._job: JobHandle | None = None  # the plan under way
        self._planned_at: float | None = None  # clock s of a plan from a moving state
        self._await_rest = False  # the plan needs the arm at rest: plan again once it is
        self._replan = False  # paused while planning: plan again on resume
        self.planned_duration = 0.0
        self.executed_duration = 0.0

    def use_executor(self, executor: Executor) -> None:
        self._executor = executor

    def start(self) -> None:
        self._submit_plan()

    def _submit_plan(self) -> None:
        start, plan = self._handoff.state(self._robot), self._plan
        self._planned_at = self._robot.clock.now() if start.moving else None
        self._job = self._executor.submit(lambda: plan(start), name=f"plan {self.name}")
        self._take_plan()

    def _take_plan(self) -> None:
        """Start following the plan once its job is done (the error is the step's failure)."""
        if self._job is None or not self._job.done():
            return
        job, self._job = self._job, None
        try:
            planned = job.result()
        except NeedsRest:
            self._await_rest = True
            return
        except MotionPlanningError as exc:
            self._error = str(exc)
            return
        if self._planned_at is not None and self._robot.clock.now() != self._planned_at:
            self._submit_plan()  # the arm has moved on along its stop since: plan from where it is
            return
        self._follow(planned)

    def _follow(self, planned: JointTrajectory | ThroughMotion) -> None:
        through = isinstance(planned, ThroughMotion)
        trajectory = planned.trajectory if through else planned
        self._through = planned.through if through else None
        self.planned_duration = planned.through if through else trajectory.duration
        self._goal = trajectory.state(planned.through)[0] if through else trajectory.positions[-1].copy()
        self._trajectory, self._started_at = trajectory, self._robot.clock.now()
        self._motion = self._robot.arm.follow(trajectory)
        self._handoff.record(trajectory, self._started_at, self._motion)

    def poll(self) -> StepResult:
        if self._cancelled:
            return CANCELLED
        if self._held:
            return StepResult.running()
        if self._await_rest:
            if self._handoff.moving():
                return StepResult.running()
            self._await_rest = False
            self._submit_plan()
        if self._job is not None:
            self._take_plan()
            if self._job is not None or self._await_rest:
                return StepResult.running()
        if self._motion is None:
            return StepResult.failure(f"{self.name}: {self._error}")
        status = self._motion.status
        elapsed = self._robot.clock.now() - self._started_at
        if status is MotionStatus.RUNNING:
            if self._through is not None and elapsed >= self._through - 1e-9:
                self.executed_duration = elapsed
                return StepResult.success("passed the via point")
            return StepResult.running()
        if status is MotionStatus.SUCCEEDED:
            self.executed_duration = elapsed if self._through is None else min(elapsed, self._through)
            return StepResult.success()
        return StepResult.failure(f"{self.name}: {self._motion.message or status.value}")

    def cancel(self) -> None:
        """Brake smoothly (:func:`brake`, from the acceleration the trajectory commands now) instead of
        stopping dead; the step is over."""
        moving = self._motion is not None and (self._held or not self._motion.done())
        self._cancelled = True
        if self._job is not None:  # still planning: the arm holds, nothing to brake
            self._job.cancel()
            self._job = None
        if moving:
            self._motion = brake(self._robot, self._limits, None if self._held else self._commanded_acceleration())

    def _commanded_acceleration(self) -> np.ndarray | None:
        """What the followed trajectory commands now, rad/s^2 (None before it started)."""
        if self._trajectory is None:
            return None
        return self._trajectory.state(self._robot.clock.now() - self._started_at)[2]

    def pause(self) -> None:
        """Brake as :meth:`cancel` does, keeping the goal for :meth:`resume` (while planning:
        drop the plan, :meth:`resume` plans again)."""
        if self._cancelled or self._held:
            return
        if self._job is not None:
            self._job.cancel()
            self._job, self._held, self._replan = None, True, True
            return
        if self._motion is None or self._motion.done():
            return
        self._held = True
        self._motion = brake(self._robot, self._limits, self._commanded_acceleration())

    def resume(self) -> None:
        """Go on to the goal of the motion that was paused: a time-optimal joint move from where
        the arm came to rest (for a Cartesian line a joint move over the few millimetres left of
        the braking, not a straight line)."""
        if not self._held:
            return
        self._held = False
        if self._replan:
            self._replan = False
            self._submit_plan()
            return
        q = self._robot.arm.joint_positions()
        try:
            trajectory = plan_joint_move(q, self._goal, self._limits, self._robot.control_period)
        except MotionPlanningError as exc:
            self._motion, self._error = None, f"resuming: {exc}"
            return
        self._follow(trajectory)  # to the via point, at rest there


class HandMotionStep(Step):
    """Start a finger or rod motion and judge how it ended.

    Args:
        name: what the motion is for.
        command: starts the motion and returns its handle.
        expect: the end statuses that count as success, with the failure message for the others,
            e.g. ``{MotionStatus.BLOCKED}`` for "close until the object stops the fingers".
        failure: message when the motion ends in any other status.
    """

    def __init__(self, name: str, command: Callable[[], MotionHandle], expect: set[MotionStatus],
                 failure: str = "") -> None:
        self.name = name
        self._command = command
        self._expect = expect
        self._failure = failure
        self._motion: MotionHandle | None = None
        self._held = False
        self._cancelled = False

    def start(self) -> None:
        self._motion = self._command()

    def poll(self) -> StepResult:
        if self._cancelled:
            return CANCELLED
        if self._held:
            return StepResult.running()
        status = self._motion.status
        if status is MotionStatus.RUNNING:
            return StepResult.running()
        if status in self._expect:
            return StepResult.success(self._motion.message)
        reason = self._failure or f"ended {status.value}"
        return StepResult.failure(f"{self.name}: {reason}")

    def cancel(self) -> None:
        """The finger or rod stops where it is and holds (the backend's cancel)."""
        self._cancelled = True
        if self._motion is not None:
            self._motion.cancel()

    def pause(self) -> None:
        """Stop and hold as :meth:`cancel` does; :meth:`resume` sends the same command again."""
        if self._cancelled or self._held or self._motion is None or self._motion.done():
            return
        self._held = True
        self._motion.cancel()

    def resume(self) -> None:
        if self._held:
            self._held = False
            self._motion = self._command()


class ConditionStep(Step):
    """Wait until a sensor condition holds, or fail with a reason after ``timeout`` seconds.

    ``on_start`` runs when the step starts (e.g. switch the vacuum on), ``on_cancel`` when it is
    cancelled while waiting (undo what ``on_start`` did, when that is the safe thing to do).
    """

    def __init__(self, name: str, robot: Robot, condition: Callable[[], bool], timeout: float,
                 reason: Callable[[], str], on_start: Callable[[], None] | None = None,
                 on_cancel: Callable[[], None] | None = None) -> None:
        self.name = name
        self._robot = robot
        self._condition = condition
        self._timeout = timeout
        self._reason = reason
        self._on_start = on_start
        self._on_cancel = on_cancel
        self._deadline = 0.0
        self._remaining: float | None = None  # seconds of timeout left while paused
        self._cancelled = False

    def start(self) -> None:
        if self._on_start is not None:
            self._on_start()
        self._deadline = self._robot.clock.now() + self._timeout

    def cancel(self) -> None:
        """Stop waiting (every later poll fails "cancelled") and run ``on_cancel``."""
        if self._cancelled:
            return
        self._cancelled = True
        if self._on_cancel is not None:
            self._on_cancel()

    def pause(self) -> None:
        """Stop the timeout's count (the time paused is not time waited)."""
        if self._remaining is None and not self._cancelled:
            self._remaining = max(0.0, self._deadline - self._robot.clock.now())

    def resume(self) -> None:
        if self._remaining is not None:
            self._deadline = self._robot.clock.now() + self._remaining
            self._remaining = None

    def poll(self) -> StepResult:
        if self._cancelled:
            return CANCELLED
        if self._remaining is not None:
            return StepResult.running()
        if self._condition():
            return StepResult.success()
        if self._robot.clock.now() >= self._deadline:
            return StepResult.failure(f"{self.name}: {self._reason()}")
        return StepResult.running()


class CompositeStep(Step):
    """A step made of several steps (:class:`SequenceStep`, :class:`ParallelStep`): each of them runs
    its planning on the composite's executor."""

    def __init__(self, name: str, steps: Sequence[Step]) -> None:
        self.name = name
        self._steps = list(steps)
        self._cancelled = False

    def use_executor(self, executor: Executor) -> None:
        for step in self._steps:
            step.use_executor(executor)

    @property
    def steps(self) -> tuple[Step, ...]:
        """The steps it is made of, in the order given."""
        return tuple(self._steps)


class SequenceStep(CompositeStep):
    """Several steps run one after the other as one step (fails at the first failure)."""

    def __init__(self, name: str, steps: Sequence[Step]) -> None:
        super().__init__(name, steps)
        self._index = 0

    def start(self) -> None:
        self._index = 0
        self._steps[0].start()

    def poll(self) -> StepResult:
        if self._cancelled:
            return CANCELLED
        while True:
            result = self._steps[self._index].poll()
            if result.status is not StepStatus.SUCCESS or self._index == len(self._steps) - 1:
                return result
            self._index += 1
            self._steps[self._index].start()

    def cancel(self) -> None:
        """Cancel the step under way; the steps after it never start."""
        self._cancelled = True
        self._steps[self._index].cancel()

    def pause(self) -> None:
        self._steps[self._index].pause()

    def resume(self) -> None:
        self._steps[self._index].resume()


class ParallelStep(CompositeStep):
    """Several steps run at the same time as one step: it succeeds once every one has succeeded,
    and fails at the first failure, cancelling the others still running (an arm motion brakes, a
    hand motion holds where it is).

    For motions of different devices that are safe together (e.g. the fingers opening while the
    arm approaches); what is safe is the skill's decision, written where it builds the step.
    """

    def __init__(self, name: str, steps: Sequence[Step]) -> None:
        super().__init__(name, steps)
        self._done = [False] * len(self._steps)

    def start(self) -> None:
        self._done = [False] * len(self._steps)
        for step in self._steps:
            step.start()

    def poll(self) -> StepResult:
        if self._cancelled:
            return CANCELLED
        for i, step in enumerate(self._steps):
            if self._done[i]:
                continue
            result = step.poll()
            if result.status is StepStatus.FAILURE:
                self._done[i] = True
                self._cancel_running()
                return result
            self._done[i] = result.status is StepStatus.SUCCESS
        return StepResult.success() if all(self._done) else StepResult.running()

    def _cancel_running(self) -> None:
        for step, done in zip(self._steps, self._done, strict=True):
            if not done:
                step.cancel()

    def cancel(self) -> None:
        """Cancel the steps still running."""
        self._cancelled = True
        self._cancel_running()

    def pause(self) -> None:
        for step, done in zip(self._steps, self._done, strict=True):
            if not done:
                step.pause()

    def resume(self) -> None:
        for step, done in zip(self._steps, self._done, strict=True):
            if not done:
                step.resume()


class PlannedStep(Step):
    """A step made from a plan that is too heavy for a tick (a push's landing height, read from the
    frame's point cloud): ``plan()`` runs on the step's executor (:meth:`use_executor`; inline by
    default) when the step starts, and ``build(result)`` then makes the step that runs, on the
    polling thread (it is given the same executor and started at once).

    Inline the plan is made and the built step started inside :meth:`start`, exactly as if it had
    been built before; on a thread the step polls RUNNING until the plan is there.  A plan that
    raises one of ``refused`` fails the step with ``"<name>: <the error>"`` (nothing moves); any
    other exception is raised by :meth:`poll`.  Cancelled while planning, the plan is dropped;
    paused while planning, the built step starts on :meth:`resume`.
    """

    def __init__(self, name: str, plan: Callable[[], object], build: Callable[[object], Step],
                 refused: type[Exception] | tuple[type[Exception], ...] = ()) -> None:
        self.name = name
        self._plan, self._build, self._refused = plan, build, refused
        self._executor: Executor = InlineExecutor()
        self._job: JobHandle | None = None
        self._step: Step | None = None  # the built step, once the plan is there
        self._error = ""
        self._held = False
        self._cancelled = False

    def use_executor(self, executor: Executor) -> None:
        self._executor = executor

    def start(self) -> None:
        self._job = self._executor.submit(self._plan, name=f"plan {self.name}")
        self._take_plan()

    def _take_plan(self) -> None:
        """Build and start the step once the plan's job is done (a refusal is the step's failure)."""
        if self._job is None or not self._job.done() or self._held:
            return
        job, self._job = self._job, None
        try:
            planned = job.result()
        except self._refused as exc:
            self._error = str(exc)
            return
        self._step = self._build(planned)
        self._step.use_executor(self._executor)
        self._step.start()

    def poll(self) -> StepResult:
        if self._cancelled:
            return CANCELLED
        if self._job is not None:
            self._take_plan()
            if self._job is not None:
                return StepResult.running()
        if self._step is None:
            return StepResult.failure(f"{self.name}: {self._error}")
        return self._step.poll()

    def cancel(self) -> None:
        """Drop the plan under way, or cancel the built step."""
        self._cancelled = True
        if self._job is not None:
            self._job.cancel()
            self._job = None
        elif self._step is not None:
            self._step.cancel()

    def pause(self) -> None:
        if self._step is not None:
            self._step.pause()
        else:
            self._held = True

    def resume(self) -> None:
        if self._step is not None:
            self._step.resume()
        else:
            self._held = False


@dataclass(frozen=True)
class SkillReport:
    """What :func:`run_steps` did: success, the failing step's message, and per-step timing."""

    success: bool
    message: str
    step_times: tuple[tuple[str, float], ...]

    @property
    def duration(self) -> float:
        """Seconds of clock time from the first step's start to the last step's end."""
        return sum(t for _, t in self.step_times)


def run_steps(robot: Robot, steps: Sequence[Step], timeout: float = 60.0) -> SkillReport:
    """Run ``steps`` in order, advancing the clock one control period between polls.

    Stops at the first failure.  ``timeout`` (clock seconds) bounds the whole sequence.
    """
    clock = robot.clock
    deadline = clock.now() + timeout
    times: list[tuple[str, float]] = []
    for step in steps:
        t0 = clock.now()
        step.start()
        result = step.poll()
        while result.status is StepStatus.RUNNING:
            if clock.now() > deadline:
                step.cancel()
                times.append((step.name, clock.now() - t0))
                return SkillReport(False, f"{step.name}: timed out after {timeout:.0f} s", tuple(times))
            clock.advance(robot.control_period)
            result = step.poll()
        times.append((step.name, clock.now() - t0))
        if result.status is StepStatus.FAILURE:
            return SkillReport(False, result.message, tuple(times))
    return SkillReport(True, "", tuple(times))
