"""PlannedStep: the plan runs on the step's executor, the step it builds runs after it (inline: at
once, as if built before); a refused plan fails by name, a cancelled one builds nothing."""

from __future__ import annotations

import threading
import time

from skills.executor import ThreadExecutor
from skills.steps import CANCELLED, PlannedStep, Step, StepResult, StepStatus


class Recorded(Step):
    """A step that records what was done to it and succeeds on its second poll."""

    def __init__(self, log: list[str], planned: object) -> None:
        self.name, self.log, self.planned, self.polls = "recorded", log, planned, 0
        self.executor = None

    def use_executor(self, executor) -> None:
        self.executor = executor

    def start(self) -> None:
        self.log.append(f"start {self.planned}")

    def poll(self) -> StepResult:
        self.polls += 1
        return StepResult.success() if self.polls >= 2 else StepResult.running()

    def cancel(self) -> None:
        self.log.append("cancel")

    def pause(self) -> None:
        self.log.append("pause")


def planned_step(log: list[str], plan=lambda: "plan", refused=()):
    built = []

    def build(planned):
        built.append(Recorded(log, planned))
        return built[-1]

    def planning():
        log.append("plan")
        return plan()

    return PlannedStep("push", planning, build, refused), built


def test_inline_the_plan_is_made_and_the_built_step_started_inside_start():
    log = []
    step, built = planned_step(log)
    step.start()
    assert log == ["plan", "start plan"]
    assert step.poll().status is StepStatus.RUNNING and step.poll().status is StepStatus.SUCCESS
    assert built[0].executor is step._executor  # the built step plans where the step does


def test_a_refused_plan_fails_with_the_step_name_and_builds_nothing():
    class Refused(ValueError):
        pass

    def refuse():
        raise Refused("the start is outside the workspace")

    log = []
    step, built = planned_step(log, refuse, refused=Refused)
    step.start()
    assert step.poll() == StepResult.failure("push: the start is outside the workspace")
    assert built == []


def started_on_a_thread(log: list[str], result: str):
    """A planned step started on a thread executor, its plan held until the returned gate is set."""
    executor, gate = ThreadExecutor(), threading.Event()
    step, built = planned_step(log, lambda: gate.wait(5.0) and result)
    step.use_executor(executor)
    step.start()
    return executor, gate, step, built


def test_on_a_thread_the_step_runs_once_the_plan_is_there_and_a_cancelled_plan_builds_nothing():
    log = []
    executor, gate, step, built = started_on_a_thread(log, "slow plan")
    assert step.poll().status is StepStatus.RUNNING and built == []
    assert executor.running() == ["plan push"]
    gate.set()
    while step.poll().status is StepStatus.RUNNING and not built:
        pass
    assert log == ["plan", "start slow plan"]

    executor, gate, cancelled, never = started_on_a_thread([], "never built")
    cancelled.cancel()
    gate.set()
    executor.shutdown(timeout=5.0)
    assert cancelled.poll() == CANCELLED and never == []


def test_paused_while_planning_the_built_step_starts_on_resume():
    log = []
    executor, gate, step, built = started_on_a_thread(log, "plan")
    step.pause()
    gate.set()
    deadline = time.monotonic() + 5.0
    while executor.running() and time.monotonic() < deadline:  # the plan ends meanwhile
        time.sleep(0.01)
    assert step.poll().status is StepStatus.RUNNING and built == []  # held: not started
    step.resume()
    assert step.poll().status is StepStatus.RUNNING and log == ["plan", "start plan"]
    step.pause()
    assert log[-1] == "pause"  # now the built step holds
