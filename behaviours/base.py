"""Base classes: a behaviour with the cell's blackboard, and one that runs a skill step."""

from __future__ import annotations

from abc import abstractmethod

import py_trees
from py_trees.common import Access, Status

from behaviours.services import SERVICES_KEY, CellServices
from skills.steps import Step, StepStatus

#: Blackboard keys the behaviours exchange (absolute, in the "/cell" namespace).
FRAME = "/cell/frame"  # robots.interface.RGBDFrame: the latest capture
AFFORDANCE = "/cell/affordance"  # np.ndarray HxW float32 in [0, 1]
PHI = "/cell/phi"  # skills.perception.phi.PhiResult of the latest map
LIFT_POINT = "/cell/lift_point"  # skills.grasp.LiftPoint chosen for the next lift
OBJECT_CLASS = "/cell/object_class"  # str | None: class of the object at the lift point
PUSH_ACTION = "/cell/push_action"  # skills.policy.actions.PushAction chosen by the policy

_STATUS = {StepStatus.RUNNING: Status.RUNNING, StepStatus.SUCCESS: Status.SUCCESS,
           StepStatus.FAILURE: Status.FAILURE}


class CellBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour with a blackboard client; subclasses list their keys in ``reads`` / ``writes``."""

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or type(self).__name__)
        self.bb = self.attach_blackboard_client(name=self.name)
        self.bb.register_key(key=SERVICES_KEY, access=Access.READ)
        for key in self.reads:
            self.bb.register_key(key=key, access=Access.READ)
        for key in self.writes:
            self.bb.register_key(key=key, access=Access.WRITE)

    @property
    def services(self) -> CellServices:
        return self.bb.get(SERVICES_KEY)

    def read(self, key: str):
        return self.bb.get(key)

    def write(self, key: str, value) -> None:
        self.bb.set(key, value, overwrite=True)


class StepBehaviour(CellBehaviour):
    """Runs one :class:`skills.steps.Step`: built and started in ``initialise()``, polled in
    ``update()`` (RUNNING until it ends), cancelled in ``terminate()`` when interrupted."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self._step: Step | None = None
        self._running = False

    @abstractmethod
    def make_step(self) -> Step:
        """The step to run this time (reads the blackboard as needed)."""

    def initialise(self) -> None:
        self._step = self.make_step()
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
        if new_status is Status.INVALID and self._running and self._step is not None:
            self._step.cancel()
        self._running = False
