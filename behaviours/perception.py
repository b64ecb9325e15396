"""Seeing and judging: the observation pose, capture, affordance, Φ, the lift/push decision, emptiness.

Capture, the emptiness check, the affordance map and Φ are :class:`~behaviours.base.JobBehaviour` s:
their work runs on the cell's executor, off the tick on hardware; what they write and send is
written and sent on the ticking thread when the result is there.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import cv2
import numpy as np
from py_trees.common import Status

from behaviours.base import (
    AFFORDANCE,
    FAILED_SUCTION_SPOTS,
    FRAME,
    PHI,
    CellBehaviour,
    JobBehaviour,
    StepBehaviour,
)
from skills.arm_view import arm_hides_workspace, seen_height
from skills.classify import class_mask
from skills.grasp import hand_clearance
from skills.kinematics import Kinematics
from skills.perception.depth_filter import prepared
from skills.perception.phi import evaluate_phi
from skills.perception.reach import reach_map
from skills.steps import ConditionStep, Step
from skills.workspace import occupied_area, tallest_in, workspace_mask

#: Below this occupied table area (m²) the workspace counts as empty (a 2.5 cm cube covers 6.25 cm²).
EMPTY_AREA = 2e-4
#: Fewer pixels of a class than this over the workspace mean none of that class is left.
MIN_CLASS_PIXELS = 60


def class_pixels(frame, layout, classes: tuple[str, ...]) -> np.ndarray:
    """Boolean H x W mask of the pixels of colour ``classes`` over the workspace, grown by 2 px to
    cover their edges (what "objects of these classes" look like in the image)."""
    mask = np.zeros(frame.shape, bool)
    for cls in classes:
        mask |= class_mask(frame.rgb, cls)
    mask &= workspace_mask(frame, layout)
    return cv2.dilate(mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)


class MoveToObservePose(StepBehaviour):
    """Take the arm to its observation pose, out of the camera's view -- unless, with ``when_in_view``
    (the default), it hides no part of the workspace where it is (:mod:`skills.arm_view`; e.g. just
    after a place in a bin beside the workspace): then the step ends at once and the frame is taken
    from there.  ``when_in_view=False`` always goes there (to park the arm at the end of a run).

    How high over the workspace the camera must see is what the latest frame showed there
    (:func:`skills.arm_view.seen_height`); before the first frame the arm always goes."""

    reads = (FRAME,)

    def __init__(self, name: str | None = None, when_in_view: bool = True) -> None:
        super().__init__(name)
        self.when_in_view = when_in_view
        self._kinematics: Kinematics | None = None  # the ticking thread's own (a Kinematics is not thread-safe)

    def make_step(self) -> Step:
        services = self.services
        if self.when_in_view and self.bb.exists(FRAME) and not self.arm_hides_workspace():
            return ConditionStep("the arm is out of the workspace's view", services.robot, lambda: True, 0.0, str)
        return services.motions.to_joints("move to the observation pose", np.asarray(services.layout.home_joints))

    def arm_hides_workspace(self) -> bool:
        """Whether the arm, where it is now, may hide part of the workspace from the camera."""
        if self._kinematics is None:
            self._kinematics = Kinematics()
        services = self.services
        frame, robot, bounds = self.read(FRAME), services.robot, services.layout.workspace_bounds()
        return arm_hides_workspace(self._kinematics, robot.arm.joint_positions(), robot.world_T_base,
                                   frame.world_T_camera, bounds, seen_height(tallest_in(frame, bounds)))


class Capture(JobBehaviour):
    """Take an RGB-D frame (the arm must be out of the camera's view)."""

    writes = (FRAME,)

    def make_job(self) -> Callable[[], Any]:
        return self.services.robot.camera.capture

    def on_result(self, frame) -> Status:
        self.write(FRAME, frame)
        self.feedback_message = f"captured {frame.shape[1]}x{frame.shape[0]}"
        return Status.SUCCESS


class WorkspaceEmpty(JobBehaviour):
    """SUCCESS (and the ``workspace_empty`` event) when the latest frame shows no object of the
    goal's classes in the workspace (no object at all when the goal names no class).  The colour
    masks (about 0.1 s for three classes) run on the cell's executor.

    Args:
        classes: the classes to look for (default: the cell's goal's, ``services.goal.classes``).
    """

    reads = (FRAME,)

    def __init__(self, classes: tuple[str, ...] | None = None, name: str | None = None) -> None:
        super().__init__(name or ("No" + "".join(c.capitalize() for c in classes) + "Left" if classes else None))
        self.classes = tuple(classes) if classes else None

    def make_job(self) -> Callable[[], Any]:
        frame, layout = self.read(FRAME), self.services.layout
        classes = self.classes or self.services.goal.classes

        def job() -> tuple[bool, str]:
            if classes:
                left = int(class_pixels(frame, layout, classes).sum())
                return left < MIN_CLASS_PIXELS, f"{left} {'/'.join(classes)} pixels left"
            area = occupied_area(frame, layout)
            return area < EMPTY_AREA, f"occupied {area * 1e4:.1f} cm^2"
        return job

    def on_result(self, result: tuple[bool, str]) -> Status:
        empty, self.feedback_message = result
        if empty:
            classes = self.classes or self.services.goal.classes
            self.services.emit("workspace_empty", classes=list(classes) if classes else None)
            return Status.SUCCESS
        return Status.FAILURE


#: Radius around a failed suction lift, beyond the cup's own, where the map is not trusted, m.
FAILED_SPOT_MARGIN = 0.01


class ScoreAffordance(JobBehaviour):
    """The suction affordance map of the latest frame (configured model), zero outside the workspace
    (objects already in the bins are in view but not to be picked), where the hand cannot come down
    to the surface at any yaw (:mod:`skills.perception.reach`: a mug's inside, a low face between
    tall neighbours) and around the places where a suction lift failed since the last push
    (``FAILED_SUCTION_SPOTS``: within the cup's radius plus :data:`FAILED_SPOT_MARGIN`).  Two
    touching objects of one height and colour look like one face to the map and to Φ; after the
    seal failed on their junction the cup goes elsewhere instead of coming back to it after every
    other lift.

    When clearing them would leave nothing positive on the map, the spots are forgotten instead
    (written back empty) and the map is kept whole: a tree that cannot push (the static baseline)
    would otherwise have nothing left to lift after one passing failure on each object, and stop.
    The same-object rule (:class:`~behaviours.guards.LiftFailureGuard`) still ends hopeless cases."""

    reads = (FRAME, FAILED_SUCTION_SPOTS)
    writes = (AFFORDANCE, FAILED_SUCTION_SPOTS)

    def make_job(self) -> Callable[[], Any]:
        frame, model, layout = self.read(FRAME), self.services.affordance, self.services.layout
        spots = self.read(FAILED_SUCTION_SPOTS)
        geometry = self.services.robot.hand.geometry
        radius = geometry.cup_radius + FAILED_SPOT_MARGIN

        def job() -> tuple[np.ndarray, bool]:
            reach = reach_map(frame, layout.workspace_bounds(), geometry, hand_clearance(geometry))
            whole = model(frame) * workspace_mask(frame, layout) * reach.reachable(prepared(frame).point_cloud())
            if not spots:
                return whole, False
            affordance = whole.copy()
            for spot in spots:
                _clear_disc(affordance, frame, spot, radius)
            if affordance.max() <= 0 < whole.max():
                return whole, True
            return affordance, False
        return job

    def on_result(self, result: tuple[np.ndarray, bool]) -> Status:
        affordance, forgot = result
        self.write(AFFORDANCE, affordance)
        self.feedback_message = f"max affordance {float(affordance.max()):.2f}"
        if forgot:
            self.write(FAILED_SUCTION_SPOTS, ())
            self.feedback_message += " (failed-suction spots forgotten: they covered the whole map)"
        return Status.SUCCESS


def _clear_disc(affordance: np.ndarray, frame, point: np.ndarray, radius: float) -> None:
    """Zero ``affordance`` (in place) within ``radius`` m of the world ``point`` as the frame sees it."""
    row, col = frame.project(point)
    depth = float((np.linalg.inv(frame.world_T_camera) @ np.append(point, 1.0))[2])  # along the optical axis
    if not depth > 0:
        return
    radius_px = radius * frame.intrinsics.fx / depth
    cv2.circle(affordance, (int(round(col)), int(round(row))), int(np.ceil(radius_px)), 0.0, thickness=-1)


class EvaluatePhi(JobBehaviour):
    """Judge the map with Φ and send it (the ``phi`` event; p_M is None when the map has no positive value)."""

    reads = (AFFORDANCE, FRAME)
    writes = (PHI,)

    def make_job(self) -> Callable[[], Any]:
        affordance, config, frame = self.read(AFFORDANCE), self.services.phi, self.read(FRAME)
        return lambda: evaluate_phi(affordance, config, frame)

    def on_result(self, result) -> Status:
        services = self.services
        self.write(PHI, result)
        services.emit("phi", phi=round(result.phi, 4), phi_f=round(result.phi_f, 4), phi_d=round(result.phi_d, 4),
                      v_max=round(result.v_max, 4), p_max=list(result.p_max) if result.p_max else None)
        self.feedback_message = f"phi {result.phi:.3f}"
        return Status.SUCCESS


class PhiAboveThreshold(CellBehaviour):
    """The paper's decision: SUCCESS when Φ > threshold (lift), FAILURE otherwise (push)."""

    reads = (PHI,)

    def update(self) -> Status:
        result = self.read(PHI)
        self.feedback_message = f"phi {result.phi:.3f} vs {self.services.phi.threshold:.2f}"
        return Status.SUCCESS if result.above_threshold else Status.FAILURE
