"""Forward and inverse kinematics of the UR5 with the composite hand (Pinocchio).

The model is the combined URDF of :mod:`robots.description` reduced to the six arm joints: the
fingers and the push rod are locked at zero and the hand's frames are kept.  The rod is prismatic
along the tool z axis, so the cup face at an extension ``e`` is the reduced model's ``cup_tip``
frame translated by ``e`` along its own z; the extension is a parameter of every call instead of a
joint of the model.

Notation as in Pinocchio's examples: ``model``/``data`` split, ``oMf`` the placement of a frame in
the world (the arm's base frame, which the layout puts at the world origin), ``fMg`` the goal seen
from the current frame.  Poses come in and go out as 4x4 homogeneous matrices, SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots.description import (
    ARM_JOINTS,
    COMPOSITE_HAND,
    CUP_TIP_FRAME,
    FINGER_JOINTS,
    FINGER_MID_FRAME,
    FINGER_TIP_FRAME,
    ROD_JOINT,
    TOOL_FRAME,
    arm_with_hand_urdf_text,
)

__all__ = ["HAND_FRAMES", "IKResult", "Kinematics"]

#: The frames :class:`Kinematics` answers for.
HAND_FRAMES = (TOOL_FRAME, CUP_TIP_FRAME, FINGER_MID_FRAME, FINGER_TIP_FRAME)

_TWO_PI = 2.0 * np.pi
#: Task rows of the 6D error (linear xyz, angular xyz in the frame): all, or all but the rotation
#: about the frame's own z axis (free yaw).
_FULL_POSE_ROWS = np.arange(6)
_FREE_YAW_ROWS = np.arange(5)
#: Fraction of the distance back to the seed configuration that each free-yaw IK iteration moves
#: along the cup's spin (the task's null space): the preference for the current configuration.
_SEED_PULL_GAIN = 0.1
#: An IK step whose largest joint change is below this (rad) means the solver is stuck.
_STALL_STEP = 1e-10


@dataclass(frozen=True)
class IKResult:
    """The outcome of one inverse-kinematics solve.

    Attributes:
        q: (6,) joint positions, radians (the best found, also when ``success`` is False).
        success: True when both errors are within the requested tolerances.
        position_error: distance from the frame to the target, metres.
        rotation_error: angle between the frame and the target orientation, radians (with free
            yaw: the angle between their z axes).
        iterations: solver iterations used.
        message: a sentence saying how the solve ended, with the residual when it failed.
    """

    q: np.ndarray
    success: bool
    position_error: float
    rotation_error: float
    iterations: int
    message: str


@dataclass(frozen=True)
class _FramePoint:
    """A model frame, possibly translated along its z (the cup face on the extended rod)."""

    frame_id: int
    offset: pin.SE3
    #: Maps twists of the model frame to twists of the offset frame (6x6).
    offset_adjoint: np.ndarray


class Kinematics:
    """FK, Jacobians and damped-least-squares IK of the six arm joints.

    One instance owns one Pinocchio ``data``: it is cheap to call repeatedly but not thread-safe;
    build one per thread.  Joint order is :data:`robots.description.ARM_JOINTS`.
    """

    def __init__(self) -> None:
        full = pin.buildModelFromXML(arm_with_hand_urdf_text())
        locked = [full.getJointId(name) for name in (*FINGER_JOINTS, ROD_JOINT)]
        self.model = pin.buildReducedModel(full, locked, pin.neutral(full))
        self.data = self.model.createData()
        if tuple(self.model.names[1:]) != ARM_JOINTS:
            raise RuntimeError(f"reduced model joints {tuple(self.model.names[1:])} are not {ARM_JOINTS}")
        self._lower = self.model.lowerPositionLimit.copy()
        self._upper = self.model.upperPositionLimit.copy()
        self._lower.flags.writeable = self._upper.flags.writeable = False
        self._frame_ids = {name: self.model.getFrameId(name) for name in HAND_FRAMES}

    @property
    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) joint position limits from the URDF, radians, each (6,), read-only."""
        return self._lower, self._upper

    def fk(self, q: np.ndarray, frame: str = TOOL_FRAME, rod_extension: float = 0.0) -> np.ndarray:
        """World pose (4x4) of ``frame`` at joint positions ``q`` (rad).

        ``rod_extension`` (m, in [0, rod travel]) moves only ``cup_tip``; the other hand frames
        are on the palm and ignore it.
        """
        point = self._frame_point(frame, rod_extension)
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        return (pin.updateFramePlacement(self.model, self.data, point.frame_id) * point.offset).homogeneous

    def chain_points(self, q: np.ndarray) -> np.ndarray:
        """World positions (N x 3, m) along the arm at joint positions ``q`` (rad), base to hand: the
        six joints' origins, then tool0, the fingers' middle and their tips (the rod retracted)."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        joints = [self.data.oMi[i].translation for i in range(1, self.model.njoints)]
        hand = [pin.updateFramePlacement(self.model, self.data, self._frame_ids[name]).translation
                for name in (TOOL_FRAME, FINGER_MID_FRAME, FINGER_TIP_FRAME)]
        return np.array([*joints, *hand], float)

    def jacobian(self, q: np.ndarray, frame: str = TOOL_FRAME, rod_extension: float = 0.0) -> np.ndarray:
        """(6, 6) Jacobian of ``frame`` in LOCAL_WORLD_ALIGNED: rows (v [m/s], w [rad/s]) per rad/s.

        The linear rows are the velocity of the frame's origin, expressed in world axes.
        """
        point = self._frame_point(frame, rod_extension)
        oMf, local = self._placement_and_jacobian(np.asarray(q, float), point)
        rotation = oMf.rotation
        return np.vstack((rotation @ local[:3], rotation @ local[3:]))

    def ik(
        self,
        target_T: np.ndarray,
        q_init: np.ndarray,
        frame: str = CUP_TIP_FRAME,
        rod_extension: float = 0.0,
        *,
        free_yaw: bool = False,
        position_tolerance: float = 1e-4,
        rotation_tolerance: float = np.radians(0.1),
        max_iterations: int = 100,
        damping: float = 1e-4,
    ) -> IKResult:
        """Joint positions that put ``frame`` at the world pose ``target_T`` (4x4).

        Levenberg-Marquardt damped least squares on the SE3 log error, warm-started from
        ``q_init`` (rad).  The damping grows with the squared error: short, stable steps far from
        the goal, Gauss-Newton near it.  A joint beyond its URDF limit is turned by 2*pi when that
        brings it inside (the same pose) and clamped otherwise.  The solver thus stays on
        ``q_init``'s branch: a nearby target gives a nearby solution (no wrist flips).  With free
        yaw, each step also drifts the cup's spin back toward ``q_init``.  The result is the
        2*pi-equivalent nearest to ``q_init``.

        Args:
            target_T: 4x4 world pose of the frame.
            q_init: (6,) seed, radians; normally the current or previous configuration.
            frame: one of :data:`HAND_FRAMES`.
            rod_extension: push-rod extension, metres (moves ``cup_tip`` only).
            free_yaw: leave the rotation about the frame's z axis free (the suction cup is
                symmetric); the yaw stays near the seed's.
            position_tolerance: metres.
            rotation_tolerance: radians.
            max_iterations: solver iterations before giving up.
            damping: the constant part of the Levenberg-Marquardt damping (bounds the step near
                singularities).

        Returns:
            An :class:`IKResult`; ``success`` is False (with the residual in ``message``) when the
            target is out of reach, never a silently wrong configuration.
        """
        point = self._frame_point(frame, rod_extension)
        oMgoal = pin.SE3(np.asarray(target_T, float))
        rows = _FREE_YAW_ROWS if free_yaw else _FULL_POSE_ROWS
        seed = np.clip(np.asarray(q_init, float), self._lower, self._upper)
        q = seed.copy()
        identity = np.eye(6)
        for iteration in range(max_iterations + 1):
            oMf, local = self._placement_and_jacobian(q, point)
            fMg = oMf.actInv(_yaw_aligned(oMgoal, oMf) if free_yaw else oMgoal)
            position_error = float(np.linalg.norm(fMg.translation))
            rotation_error = float(np.linalg.norm(pin.log3(fMg.rotation)))
            if position_error <= position_tolerance and rotation_error <= rotation_tolerance:
                return self._result(q, seed, True, position_error, rotation_error, iteration, frame)
            if iteration == max_iterations:
                break
            error = pin.log6(fMg).vector[rows]
            task = (pin.Jlog6(fMg.inverse()) @ local)[rows]
            hessian = task.T @ task + (damping + 0.5 * error @ error) * identity
            step = np.linalg.solve(hessian, task.T @ error)
            if free_yaw:
                step += _null_space_pull(task, seed - q)
            q = np.clip(self._turned_into_limits(q + step), self._lower, self._upper)
            if np.abs(step).max() < _STALL_STEP:
                break
        return self._result(q, seed, False, position_error, rotation_error, iteration, frame)

    def nearest_equivalent(self, q: np.ndarray, seed: np.ndarray) -> np.ndarray:
        """The configuration equal to ``q`` modulo 2*pi per joint, within limits, nearest ``seed``.

        All six UR5 joints are revolute, so ``q + 2*pi*k`` is the same pose; this picks the one a
        motion from ``seed`` travels least to reach.  ``q`` is expected within the limits (rad).
        """
        q = np.asarray(q, float)
        candidate = self._turned_into_limits(q + _TWO_PI * np.round((np.asarray(seed, float) - q) / _TWO_PI))
        inside = (candidate >= self._lower) & (candidate <= self._upper)
        return np.where(inside, candidate, q)

    def _turned_into_limits(self, q: np.ndarray) -> np.ndarray:
        """``q`` with each joint beyond a limit turned by one 2*pi the other way (may stay beyond)."""
        q = np.where(q > self._upper, q - _TWO_PI, q)
        return np.where(q < self._lower, q + _TWO_PI, q)

    def _result(
        self,
        q: np.ndarray,
        seed: np.ndarray,
        success: bool,
        position_error: float,
        rotation_error: float,
        iterations: int,
        frame: str,
    ) -> IKResult:
        if success:
            message = f"converged in {iterations} iterations"
        else:
            message = (
                f"no IK solution for {frame}: residual {position_error * 1e3:.2f} mm, "
                f"{np.degrees(rotation_error):.2f} deg after {iterations} iterations "
                "(target out of reach or blocked by a joint limit)"
            )
        return IKResult(
            q=self.nearest_equivalent(q, seed),
            success=success,
            position_error=position_error,
            rotation_error=rotation_error,
            iterations=iterations,
            message=message,
        )

    def _frame_point(self, frame: str, rod_extension: float) -> _FramePoint:
        if frame not in self._frame_ids:
            raise ValueError(f"unknown frame {frame!r}; Kinematics knows {', '.join(HAND_FRAMES)}")
        if not 0.0 <= rod_extension <= COMPOSITE_HAND.rod_travel:
            raise ValueError(f"rod_extension {rod_extension} m is outside [0, {COMPOSITE_HAND.rod_travel}] m")
        offset = pin.SE3(np.eye(3), np.array([0.0, 0.0, rod_extension if frame == CUP_TIP_FRAME else 0.0]))
        return _FramePoint(self._frame_ids[frame], offset, offset.toActionMatrixInverse())

    def _placement_and_jacobian(self, q: np.ndarray, point: _FramePoint) -> tuple[pin.SE3, np.ndarray]:
        """World placement of ``point`` and its (6, 6) Jacobian in its own (LOCAL) frame."""
        pin.computeJointJacobians(self.model, self.data, q)
        oMf = pin.updateFramePlacement(self.model, self.data, point.frame_id) * point.offset
        local = pin.getFrameJacobian(self.model, self.data, point.frame_id, pin.LOCAL)
        return oMf, point.offset_adjoint @ local


def _null_space_pull(task: np.ndarray, toward_seed: np.ndarray) -> np.ndarray:
    """A joint step along the null space of a (5, 6) ``task`` Jacobian, toward the seed (rad).

    With free yaw the null space is the cup's spin about its own axis; drifting along it is
    harmless for the task, so the solver spends it on staying near the seed.
    """
    spin = np.linalg.svd(task)[2][-1]
    return spin * (spin @ (_SEED_PULL_GAIN * toward_seed))


def _yaw_aligned(oMgoal: pin.SE3, oMf: pin.SE3) -> pin.SE3:
    """``oMgoal`` turned about its own z axis to the yaw nearest to the current placement ``oMf``.

    The remaining rotation from ``oMf`` to the result is a pure tilt (its axis is normal to z),
    whose angle is the angle between the two z axes.
    """
    relative = oMgoal.rotation.T @ oMf.rotation
    yaw = np.arctan2(relative[1, 0] - relative[0, 1], relative[0, 0] + relative[1, 1])
    c, s = np.cos(yaw), np.sin(yaw)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return pin.SE3(oMgoal.rotation @ turn, oMgoal.translation)
