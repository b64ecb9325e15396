"""Heavy work off the tick: the job behaviours and arm-motion planning on the cell's executor.

Inline (simulation) a job behaviour ends in the tick that starts it and no simulated time passes,
as when the work ran in ``update()``; on the thread executor the tick returns at once while the
job runs, the run still completes, and a job cancelled by ``terminate`` writes nothing and leaves
no thread running.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import py_trees
from py_trees.common import Status

from behaviours.base import AFFORDANCE, FINGER_GRASP, FRAME, LIFT_POINT, PHI
from behaviours.lifting import ChooseGrasp
from behaviours.perception import Capture, EvaluatePhi, ScoreAffordance
from behaviours.pushing import ChoosePush, ExecutePush
from cell.cell import Cell
from skills.executor import InlineExecutor, JobHandle, ThreadExecutor
from skills.steps import CANCELLED, StepStatus

SLOW = 0.2  # s, the deliberately slow affordance model's extra time


def slow(model, seconds: float = SLOW):
    """The real affordance model, ``seconds`` slower (a long inference)."""
    def slowed(frame):
        time.sleep(seconds)
        return model(frame)
    return slowed


class GatedExecutor(ThreadExecutor):
    """A thread executor whose jobs wait for ``gate`` before they run (to hold a plan under way)."""

    def __init__(self) -> None:
        super().__init__()
        self.gate = threading.Event()

    def submit(self, job, name: str = "job") -> JobHandle:
        return super().submit(lambda: self.gate.wait(10.0) and job(), name)


def wait_no_threads(executor: ThreadExecutor, timeout: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout
    while executor.threads() and time.monotonic() < deadline:
        time.sleep(0.01)
    return not executor.threads()


def test_inline_job_behaviours_end_in_their_first_tick_without_simulated_time(jobs_cell):
    with jobs_cell() as cell:
        perceive = py_trees.composites.Sequence("perceive", memory=True, children=[
            Capture(), ScoreAffordance(), EvaluatePhi(), ChooseGrasp("suction"), ChooseGrasp("fingers")])
        for behaviour in perceive.children:
            behaviour.setup(services=cell.services)
        assert isinstance(cell.services.executor, InlineExecutor)
        t0 = cell.robot.clock.now()
        perceive.tick_once()
        assert perceive.status is Status.SUCCESS
        assert cell.robot.clock.now() == t0
        for key in (FRAME, AFFORDANCE, PHI, LIFT_POINT, FINGER_GRASP):
            assert cell.blackboard.exists(key), key
        assert cell.blackboard.get(PHI).p_max is not None
        assert [e["event"] for e in cell.record.events].count("phi") == 1


def test_thread_executor_keeps_ticks_short_while_a_slow_model_runs_and_the_run_completes(jobs_cell):
    executor = ThreadExecutor()
    with jobs_cell(executor) as cell:
        cell.services.affordance = slow(cell.services.affordance)
        during: list[float] = []  # tree tick wall times while the affordance job was under way
        state = {}

        def before(_tree):
            state["busy"] = "ScoreAffordance" in executor.running()
            state["t"] = time.perf_counter()

        def after(_tree):
            if state["busy"] or "ScoreAffordance" in executor.running():
                during.append(time.perf_counter() - state["t"])

        cell.tree.add_pre_tick_handler(before)
        cell.tree.add_post_tick_handler(after)
        report = cell.run()
    assert report["success"], report["stop_reason"]
    assert report["objects_sorted_correctly"] == 2
    ticks = np.array(during)
    # each affordance job spans many ticks (it takes >= 0.2 s of wall time) ...
    assert ticks.size >= 5 * report["lift_attempts"]
    # ... and no tick waited for it: a tick that did would last the job's SLOW seconds or more.  (How
    # short the ticks are against the control period is measured by benchmarks/tick_budget.py,
    # not asserted here: wall-time figures depend on what else the machine runs.)
    assert ticks.max() < SLOW, ticks.max()
    assert wait_no_threads(executor)


def test_terminate_cancels_the_job_writes_nothing_and_leaves_no_thread(jobs_cell):
    executor = ThreadExecutor()
    with jobs_cell(executor) as cell:
        cell.services.affordance = slow(cell.services.affordance, 0.3)
        cell.blackboard.set(FRAME, cell.robot.camera.capture())
        score = ScoreAffordance()
        score.setup(services=cell.services)
        score.tick_once()
        assert score.status is Status.RUNNING and executor.running() == ["ScoreAffordance"]
        score.stop(Status.INVALID)  # what a pre-empting parent does: terminate(INVALID)
        assert score.feedback_message == "interrupted"
        assert wait_no_threads(executor), executor.running()
        assert not cell.blackboard.exists(AFFORDANCE)
        assert not any(t.name.startswith("pickcell-job") for t in threading.enumerate())


def _goal(cell: Cell) -> np.ndarray:
    return cell.robot.arm.joint_positions() + np.array([0.3, -0.1, 0.1, 0.0, 0.2, 0.0])


def test_arm_motion_plans_on_the_executor_then_follows(jobs_cell):
    executor = GatedExecutor()
    with jobs_cell(executor) as cell:
        clock, arm = cell.robot.clock, cell.robot.arm
        goal = _goal(cell)
        step = cell.services.motions.to_joints("test move", goal)
        step.use_executor(executor)
        q0 = arm.joint_positions()
        step.start()
        for _ in range(5):  # planning: RUNNING, the arm holds
            assert step.poll().status is StepStatus.RUNNING
            clock.advance(cell.robot.control_period)
        assert np.abs(arm.joint_positions() - q0).max() < 1e-3
        executor.gate.set()
        deadline = time.monotonic() + 30.0
        while (result := step.poll()).status is StepStatus.RUNNING and time.monotonic() < deadline:
            clock.advance(cell.robot.control_period)
        assert result.status is StepStatus.SUCCESS, result.message
        assert step.planned_duration > 0
        assert np.abs(arm.joint_positions() - goal).max() < 0.01


def test_arm_motion_cancelled_or_paused_while_planning(jobs_cell):
    executor = GatedExecutor()
    with jobs_cell(executor) as cell:
        clock, arm, period = cell.robot.clock, cell.robot.arm, cell.robot.control_period
        q0 = arm.joint_positions()
        cancelled = cell.services.motions.to_joints("cancelled move", _goal(cell))
        cancelled.use_executor(executor)
        cancelled.start()
        cancelled.cancel()
        assert cancelled.poll() == CANCELLED
        executor.gate.set()  # the plan finishes on its thread and is dropped
        assert wait_no_threads(executor)
        for _ in range(10):
            clock.advance(period)
        assert cancelled.poll() == CANCELLED
        assert np.abs(arm.joint_positions() - q0).max() < 1e-3
        # paused while planning: the plan is dropped, resume plans again from where the arm is
        executor.gate.clear()
        goal = _goal(cell)
        paused = cell.services.motions.to_joints("paused move", goal)
        paused.use_executor(executor)
        paused.start()
        paused.pause()
        executor.gate.set()
        assert wait_no_threads(executor)
        assert paused.poll().status is StepStatus.RUNNING  # held
        paused.resume()
        deadline = time.monotonic() + 30.0
        while (result := paused.poll()).status is StepStatus.RUNNING and time.monotonic() < deadline:
            clock.advance(period)
        assert result.status is StepStatus.SUCCESS, result.message
        assert np.abs(arm.joint_positions() - goal).max() < 0.01


def test_the_push_is_planned_on_the_executor_while_the_tick_returns(jobs_cell):
    executor = GatedExecutor()
    executor.gate.set()
    with jobs_cell(executor, policy="random") as cell:
        clock, arm, period = cell.robot.clock, cell.robot.arm, cell.robot.control_period
        choose = py_trees.composites.Sequence("choose", memory=True, children=[
            Capture(), ScoreAffordance(), EvaluatePhi(), ChoosePush()])
        for behaviour in choose.children:
            behaviour.setup(services=cell.services)
        deadline = time.monotonic() + 30.0
        while choose.status is not Status.SUCCESS and time.monotonic() < deadline:
            choose.tick_once()
        assert choose.status is Status.SUCCESS, choose.tip().feedback_message
        executor.gate.clear()
        push = ExecutePush()
        push.setup(services=cell.services)
        q0 = arm.joint_positions()
        push.tick_once()
        assert [e["event"] for e in cell.record.events][-1] == "push"  # sent when the push starts
        for _ in range(5):  # planning: RUNNING, the arm holds
            assert push.status is Status.RUNNING and executor.running() == ["plan push"]
            clock.advance(period)
            push.tick_once()
        assert np.abs(arm.joint_positions() - q0).max() < 1e-3
        executor.gate.set()
        deadline = time.monotonic() + 60.0
        while push.status is Status.RUNNING and time.monotonic() < deadline:
            clock.advance(period)
            push.tick_once()
        assert push.status is Status.SUCCESS, push.feedback_message
        assert np.abs(arm.joint_positions() - q0).max() > 0.1  # it went and pushed
