"""Active exploration as behaviours: choose a push with the policy, execute it.

The decision state they read (pushes since the last lift, failed lifts in a row) is on the cell's
blackboard (``behaviours.base``); a push is counted by the run record from its ``push`` event.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
from py_trees.common import Status

from behaviours.base import (
    AFFORDANCE,
    FAILED_GRASP_SPOTS,
    FAILED_LIFTS,
    FAILED_SUCTION_SPOTS,
    FRAME,
    PHI,
    PUSH_ACTION,
    PUSHES_SINCE_LIFT,
    CellBehaviour,
    JobBehaviour,
    StepBehaviour,
)
from skills.policy.actions import push_distance_m
from skills.policy.patch import patch_centre_with_room
from skills.push import PushPlan, PushRefused, landing_point, plan_push, push_height_over
from skills.steps import PlannedStep, SequenceStep, Step
from skills.workspace import occupied_mask, table_point


class NoPushPolicy(CellBehaviour):
    """SUCCESS when the cell has no push policy (static affordance: lift whatever Φ says)."""

    def update(self) -> Status:
        return Status.SUCCESS if self.services.policy is None else Status.FAILURE


class LiftFailedSincePush(CellBehaviour):
    """SUCCESS when the last lift failed and no push came after it.

    A failed lift says the map is wrong there (a junction of touching objects looks like one face);
    lifting at the same map again would fail the same way, so the active tree pushes first.
    """

    reads = (FAILED_LIFTS, PUSHES_SINCE_LIFT)

    def update(self) -> Status:
        failed = self.read(FAILED_LIFTS) > 0 and self.read(PUSHES_SINCE_LIFT) == 0
        self.feedback_message = "last lift failed, no push since" if failed else "no failed lift since the last push"
        return Status.SUCCESS if failed else Status.FAILURE


class PushesExhausted(CellBehaviour):
    """SUCCESS when ``max_pushes_before_lift`` pushes were made in a row: stop exploring, lift."""

    reads = (PUSHES_SINCE_LIFT,)

    def update(self) -> Status:
        limit = self.services.max_pushes_before_lift
        done = self.read(PUSHES_SINCE_LIFT)
        self.feedback_message = f"{done} pushes since the last lift" + (f" (limit {limit})" if limit else "")
        return Status.SUCCESS if limit is not None and done >= limit else Status.FAILURE


class PushesWithoutLiftPoint(CellBehaviour):
    """FAILURE (and the run stops) once twice ``max_pushes_before_lift`` pushes came in a row.

    The active tree lifts after ``max_pushes_before_lift`` pushes whatever Φ says, so more pushes in
    a row mean the map had no lift point all along (a can lying on its side, an object just past
    the workspace edge): pushing on would spend the budget for nothing.  SUCCESS otherwise, and
    always when there is no push cap.  Like the guards it is checked before an operation, never
    during one; ending the run is the ``stopped`` event with the reason.
    """

    reads = (PUSHES_SINCE_LIFT,)

    def update(self) -> Status:
        services = self.services
        limit = services.max_pushes_before_lift
        pushes = self.read(PUSHES_SINCE_LIFT)
        self.feedback_message = f"{pushes} pushes since the last lift"
        if limit is not None and pushes >= 2 * limit:
            services.emit("stopped", reason=f"{pushes} pushes in a row and no lift point: nothing left the cup "
                                            "can seal on")
            return Status.FAILURE
        return Status.SUCCESS


class ChoosePush(JobBehaviour):
    """Ask the push policy (DQN, random, external) for a push around p_M; FAILURE when there is none (static).

    The patch is centred on p_M -- on the place of the latest failed suction lift while there is one
    since the last push (``FAILED_SUCTION_SPOTS``; the map is cleared there) -- or moved toward the
    nearest free table when no push around that centre could land on it (a mass wider than the
    patch: :func:`~skills.policy.patch.patch_centre_with_room`).

    The policy runs on the cell's executor (off the tick on hardware).  RUNNING ("waiting for the
    host's push") while the policy has no decision yet: an ``ExternalPushPolicy`` whose host has
    not called ``set_action``; the next tick asks again.
    """

    reads = (FRAME, AFFORDANCE, PHI, FAILED_SUCTION_SPOTS)
    writes = (PUSH_ACTION,)

    def make_job(self) -> Callable[[], Any]:
        services = self.services
        policy, layout, rng = services.policy, services.layout, services.rng
        if policy is None:
            return lambda: "no push policy (static affordance)"
        frame, affordance, p_max = self.read(FRAME), self.read(AFFORDANCE), self.read(PHI).p_max
        failed = self.read(FAILED_SUCTION_SPOTS)
        if failed:  # push where the seal failed (the map is cleared there, so p_M went elsewhere)
            p_max = _pixel_of(frame, failed[-1])

        def job():
            occupied = occupied_mask(frame, layout)
            centre = p_max or _occupied_centre(occupied)
            if centre is None:
                return "nothing to push"
            return policy.choose(frame, affordance, patch_centre_with_room(frame, occupied, centre), rng)
        return job

    def on_result(self, action) -> Status:
        if isinstance(action, str):  # why there is no push
            self.feedback_message = action
            return Status.FAILURE
        if action is None:
            self.feedback_message = "waiting for the host's push"
            return Status.RUNNING
        self.write(PUSH_ACTION, action)
        self.feedback_message = f"push {action.direction} at {action.image_rc}"
        return Status.SUCCESS


def _pixel_of(frame, point: np.ndarray) -> tuple[int, int]:
    """The image pixel (row, col) of world ``point``, clipped into the image."""
    row, col = frame.project(point)
    h, w = frame.shape
    return int(np.clip(round(row), 0, h - 1)), int(np.clip(round(col), 0, w - 1))


def _occupied_centre(occupied: np.ndarray) -> tuple[int, int] | None:
    """Pixel (row, col) at the centre of what occupies the workspace (``occupied``, HxW bool: where to
    push when the map is all zero)."""
    rows, cols = np.nonzero(occupied)
    if rows.size == 0:
        return None
    return int(np.median(rows)), int(np.median(cols))


class ExecutePush(StepBehaviour):
    """Sweep the closed fingers from the chosen start pixel; one operation (the ``push`` event),
    refused pushes included.

    The push is planned on the cell's executor (off the tick on hardware): the landing height is
    the tallest point of the frame's point cloud around the landing (:func:`~skills.push.push_height_over`).
    """

    reads = (FRAME, PUSH_ACTION, PUSHES_SINCE_LIFT)
    writes = (PUSHES_SINCE_LIFT, FAILED_SUCTION_SPOTS, FAILED_GRASP_SPOTS)

    def make_step(self) -> Step:
        services = self.services
        frame, action, layout = self.read(FRAME), self.read(PUSH_ACTION), services.layout
        self.write(PUSHES_SINCE_LIFT, self.read(PUSHES_SINCE_LIFT) + 1)
        self.write(FAILED_SUCTION_SPOTS, ())  # the push may have parted what looked like one face
        self.write(FAILED_GRASP_SPOTS, ())
        start = table_point(frame, action.image_rc)
        distance = push_distance_m(action)
        services.emit("push", direction=int(action.direction), start=start[:2].round(4).tolist(),
                      distance=round(distance, 4))

        def plan() -> PushPlan:
            planned = plan_push(layout, start[:2], action.angle_rad, distance)
            return replace(planned, height=push_height_over(frame, landing_point(planned)))

        return PlannedStep("push", plan, lambda planned: SequenceStep("push", services.push.steps(planned)),
                           refused=PushRefused)
