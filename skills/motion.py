"""Arm motion steps for the hand's frames: joint moves to a pose and straight Cartesian lines."""

from __future__ import annotations

import numpy as np

from robots.interface import JointTrajectory, Robot
from skills.kinematics import Kinematics
from skills.steps import ArmMotionStep
from skills.trajectory import MotionLimits, MotionPlanningError, plan_cartesian_line, plan_joint_move

#: Tool z pointing straight down at the table (x along world x).
DOWN = np.diag([1.0, -1.0, -1.0])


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

    def solve(self, target_T: np.ndarray, q_seed: np.ndarray, frame: str, rod_extension: float = 0.0) -> np.ndarray:
        """Joints reaching ``target_T`` for ``frame``; raises MotionPlanningError when unreachable.

        The seed is first turned about the base toward the target, which keeps the solver on the
        seed's elbow-up branch for long moves (a carry to a bin) instead of wandering to another.
        """
        turned = np.asarray(q_seed, float).copy()
        here = self.kin.fk(turned, frame, rod_extension)[:3, 3]
        there = target_T[:3, 3]
        turned[0] += np.arctan2(there[1], there[0]) - np.arctan2(here[1], here[0])
        result = self.kin.ik(target_T, turned, frame, rod_extension)
        if not result.success:
            result = self.kin.ik(target_T, q_seed, frame, rod_extension)
        if not result.success:
            where = np.round(target_T[:3, 3], 3).tolist()
            raise MotionPlanningError(f"{frame} pose at {where} m is unreachable: {result.message}")
        return result.q

    def to_joints(self, name: str, q_goal: np.ndarray) -> ArmMotionStep:
        """Time-optimal joint move to ``q_goal`` (rad)."""
        dt = self.robot.control_period

        def plan(q: np.ndarray) -> JointTrajectory:
            return plan_joint_move(q, self.kin.nearest_equivalent(q_goal, q), self.limits, dt)

        return ArmMotionStep(name, self.robot, plan, self.limits)

    def to_pose(self, name: str, target_T: np.ndarray, frame: str, rod_extension: float = 0.0) -> ArmMotionStep:
        """Time-optimal joint move that puts ``frame`` at ``target_T`` (IK from the start state)."""
        dt = self.robot.control_period

        def plan(q: np.ndarray) -> JointTrajectory:
            return plan_joint_move(q, self.solve(target_T, q, frame, rod_extension), self.limits, dt)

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
