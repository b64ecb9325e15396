"""Arm motion steps for the hand's frames: joint moves to a pose and straight Cartesian lines."""

from __future__ import annotations

import numpy as np

from robots.interface import JointTrajectory, Robot
from skills.kinematics import Kinematics
from skills.steps import ArmMotionStep
from skills.trajectory import MotionLimits, MotionPlanningError, plan_cartesian_line, plan_joint_move

#: Tool z pointing straight down at the table (x along world x).
DOWN = np.diag([1.0, -1.0, -1.0])


#: A posture reaching down over the workspace (elbow up, tool vertical), rad.
READY_JOINTS = np.array([0.0, -1.6, 1.8, -1.771, -1.571, 0.0])
#: Lateral offset of the UR5's wrist line from the base axis (shoulder - elbow + wrist 1 offsets), m.
WRIST_OFFSET = 0.10915


def _pan_toward(point: np.ndarray) -> float:
    """Base angle (rad) that brings the offset wrist line over ``point``'s (x, y)."""
    r = max(float(np.hypot(point[0], point[1])), WRIST_OFFSET + 1e-3)
    return float(np.arctan2(point[1], point[0]) - np.arcsin(WRIST_OFFSET / r))


def _elbow_up(q: np.ndarray) -> bool:
    """The branch this cell works in: shoulder lifted (q1 < 0) with the elbow bent up (q2 > 0)."""
    return bool(-np.pi < q[1] < 0.0 and q[2] > 0.0)


def pose(position: np.ndarray, rotation: np.ndarray = DOWN) -> np.ndarray:
    """4x4 pose from a position (3,) in metres and a 3x3 rotation (default: pointing down)."""
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = position
    return t


def yaw_down(yaw: float) -> np.ndarray:
    """Rotation of a hand pointing down whose x axis is at ``yaw`` rad from world x."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


class ArmMotions:
    """Builds :class:`ArmMotionStep` s for one robot with its kinematics and limits.

    Args:
        robot: the cell's devices (the arm, its control period).
        kinematics: FK/IK of the arm with the hand.
        limits: joint and Cartesian limits of every motion.
    """

    def __init__(self, robot: Robot, kinematics: Kinematics, limits: MotionLimits | None = None) -> None:
        self.robot = robot
        self.kin = kinematics
        self.limits = limits or MotionLimits()

    def solve(self, target_T: np.ndarray, q_seed: np.ndarray, frame: str, rod_extension: float = 0.0,
              free_yaw: bool = False) -> np.ndarray:
        """Elbow-up joints reaching ``target_T`` for ``frame``, nearest ``q_seed`` (rad).

        IK is tried from the seed itself, from the seed turned about the base toward the target,
        and from a ready posture turned toward it; long moves (a carry to a bin) otherwise let
        the solver wander to another branch.  ``free_yaw`` leaves the spin about the frame's z
        axis free (a symmetric suction cup).  Raises MotionPlanningError when none reaches.
        """
        q_seed = np.asarray(q_seed, float)
        pan = _pan_toward(target_T[:3, 3])
        seeds = [q_seed, np.r_[pan, q_seed[1:]], np.r_[pan, READY_JOINTS[1:]]]
        best, best_distance, last = None, np.inf, None
        for seed in seeds:
            last = self.kin.ik(target_T, seed, frame, rod_extension, free_yaw=free_yaw)
            if not (last.success and _elbow_up(last.q)):
                continue
            q = self.kin.nearest_equivalent(last.q, q_seed)
            distance = float(np.abs(q - q_seed).max())
            if distance < best_distance:
                best, best_distance = q, distance
        if best is None:
            where = np.round(target_T[:3, 3], 3).tolist()
            raise MotionPlanningError(f"{frame} pose at {where} m is unreachable elbow-up: {last.message}")
        return best

    def to_joints(self, name: str, q_goal: np.ndarray) -> ArmMotionStep:
        """Time-optimal joint move to ``q_goal`` (rad)."""
        dt = self.robot.control_period

        def plan(q: np.ndarray) -> JointTrajectory:
            return plan_joint_move(q, self.kin.nearest_equivalent(q_goal, q), self.limits, dt)

        return ArmMotionStep(name, self.robot, plan, self.limits)

    def to_pose(self, name: str, target_T: np.ndarray, frame: str, rod_extension: float = 0.0,
                free_yaw: bool = False) -> ArmMotionStep:
        """Time-optimal joint move that puts ``frame`` at ``target_T`` (IK from the start state)."""
        dt = self.robot.control_period

        def plan(q: np.ndarray) -> JointTrajectory:
            q_goal = self.solve(target_T, q, frame, rod_extension, free_yaw)
            return plan_joint_move(q, q_goal, self.limits, dt)

        return ArmMotionStep(name, self.robot, plan, self.limits)

    def line_to(self, name: str, target_T: np.ndarray, frame: str, rod_extension: float = 0.0) -> ArmMotionStep:
        """Straight-line move of ``frame`` from where it is to ``target_T``."""
        dt = self.robot.control_period

        def plan(q: np.ndarray) -> JointTrajectory:
            start_T = self.kin.fk(q, frame, rod_extension)
            return plan_cartesian_line(self.kin, q, start_T, target_T, frame, rod_extension, self.limits, dt)

        return ArmMotionStep(name, self.robot, plan, self.limits)

    def line_by(self, name: str, offset: np.ndarray, frame: str, rod_extension: float = 0.0) -> ArmMotionStep:
        """Straight-line move of ``frame`` by a world offset (3,) m from wherever it is at the start."""
        dt = self.robot.control_period

        def plan(q: np.ndarray) -> JointTrajectory:
            start_T = self.kin.fk(q, frame, rod_extension)
            goal_T = start_T.copy()
            goal_T[:3, 3] += offset
            return plan_cartesian_line(self.kin, q, start_T, goal_T, frame, rod_extension, self.limits, dt)

        return ArmMotionStep(name, self.robot, plan, self.limits)
