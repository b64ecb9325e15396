"""Arm motion steps for the hand's frames: joint moves to a pose and straight Cartesian lines."""

from __future__ import annotations

import numpy as np

from robots.interface import JointTrajectory, Robot
from skills.kinematics import Kinematics
from skills.limits import MotionLimits
from skills.steps import ArmHandoff, ArmMotionStep
from skills.trajectory import (
    ArmState,
    MotionPlanningError,
    ThroughMotion,
    plan_cartesian_line,
    plan_joint_move,
    through_then_stop,
)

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

    Every step it builds shares one :class:`ArmHandoff`, so a step starts from the commanded state
    the step before left the arm in: a motion planned *through* its goal (``through_velocity`` of
    :meth:`to_pose`, ``end_speed`` of the lines) passes it at speed and the next one takes over
    without a stop (``skills.trajectory``, *Blending*).

    Args:
        robot: the cell's devices (the arm, its control period).
        kinematics: FK/IK of the arm with the hand.
        limits: joint and Cartesian limits of every motion.
    """

    def __init__(self, robot: Robot, kinematics: Kinematics, limits: MotionLimits | None = None) -> None:
        self.robot = robot
        self.kin = kinematics
        self.limits = limits or MotionLimits()
        self.handoff = ArmHandoff()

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

    def _step(self, name: str, plan) -> ArmMotionStep:
        return ArmMotionStep(name, self.robot, plan, self.limits, self.handoff)

    def to_joints(self, name: str, q_goal: np.ndarray) -> ArmMotionStep:
        """Time-optimal joint move to ``q_goal`` (rad)."""
        dt = self.robot.control_period

        def plan(start: ArmState) -> JointTrajectory:
            return plan_joint_move(start.q, self.kin.nearest_equivalent(q_goal, start.q), self.limits, dt,
                                   start.v, start.a)

        return self._step(name, plan)

    def to_pose(self, name: str, target_T: np.ndarray, frame: str, rod_extension: float = 0.0,
                free_yaw: bool = False, through_velocity: np.ndarray | None = None,
                stop_within: float | None = None) -> ArmMotionStep:
        """Time-optimal joint move that puts ``frame`` at ``target_T`` (IK from the start state).

        ``through_velocity``: world velocity (3,) m/s of ``frame`` at the target, which it then
        passes without stopping (a via point; scaled down where a joint would exceed 90 % of its
        limit); the step succeeds there and the next arm step takes over.  ``stop_within`` (m):
        should none take over, the stop after the via point must end at most this far past it along
        ``through_velocity`` (e.g. short of the end of the next segment); the speed is halved until
        it does (four times at most, then the move ends at rest at the target).
        """
        dt = self.robot.control_period

        def plan(start: ArmState) -> JointTrajectory | ThroughMotion:
            q_goal = self.solve(target_T, start.q, frame, rod_extension, free_yaw)
            if through_velocity is not None:
                direction = through_velocity / np.linalg.norm(through_velocity)
                for halving in range(5):
                    velocity = np.r_[through_velocity * 0.5**halving, 0.0, 0.0, 0.0]
                    v_goal = self._joint_rates(q_goal, velocity, frame, rod_extension)
                    move = plan_joint_move(start.q, q_goal, self.limits, dt, start.v, start.a, v_goal)
                    through = through_then_stop(move, self.limits, dt)
                    if stop_within is None or self._overshoot(through, direction, frame, rod_extension) <= stop_within:
                        return through
            return plan_joint_move(start.q, q_goal, self.limits, dt, start.v, start.a)

        return self._step(name, plan)

    def _overshoot(self, through: ThroughMotion, direction: np.ndarray, frame: str, rod_extension: float) -> float:
        """How far (m) the stop of ``through`` takes ``frame`` past its via point along ``direction``."""
        trajectory = through.trajectory
        via = self.kin.fk(trajectory.state(through.through)[0], frame, rod_extension)[:3, 3]
        after = trajectory.positions[trajectory.times > through.through]
        return max(float((self.kin.fk(q, frame, rod_extension)[:3, 3] - via) @ direction) for q in after)

    def line_to(self, name: str, target_T: np.ndarray, frame: str, rod_extension: float = 0.0,
                end_speed: float = 0.0) -> ArmMotionStep:
        """Straight-line move of ``frame`` from where it is to ``target_T``; with ``end_speed`` (m/s)
        it passes the target at that speed along the line (a via point, as in :meth:`to_pose`)."""
        def goal(start_T: np.ndarray) -> np.ndarray:
            return target_T

        return self._line(name, goal, frame, rod_extension, end_speed)

    def line_by(self, name: str, offset: np.ndarray, frame: str, rod_extension: float = 0.0,
                end_speed: float = 0.0) -> ArmMotionStep:
        """Straight-line move of ``frame`` by a world offset (3,) m from wherever it is at the start
        (``end_speed`` as in :meth:`line_to`)."""
        def goal(start_T: np.ndarray) -> np.ndarray:
            goal_T = start_T.copy()
            goal_T[:3, 3] += offset
            return goal_T

        return self._line(name, goal, frame, rod_extension, end_speed)

    def line_to_position(self, name: str, position: np.ndarray, frame: str, rod_extension: float = 0.0,
                         end_speed: float = 0.0) -> ArmMotionStep:
        """Straight-line move of ``frame``'s origin to a world ``position`` (3,) m, keeping the
        orientation it has at the start (``end_speed`` as in :meth:`line_to`).  An absolute goal:
        where the motion before stopped short of or past its via point, the line still ends there."""
        def goal(start_T: np.ndarray) -> np.ndarray:
            goal_T = start_T.copy()
            goal_T[:3, 3] = position
            return goal_T

        return self._line(name, goal, frame, rod_extension, end_speed)

    def rise_to(self, name: str, height: float, frame: str, rod_extension: float = 0.0) -> ArmMotionStep:
        """Straight up until ``frame``'s origin is ``height`` m above the table, keeping its x, y and
        orientation (no motion where it is that high already)."""
        def goal(start_T: np.ndarray) -> np.ndarray:
            goal_T = start_T.copy()
            goal_T[2, 3] = max(goal_T[2, 3], height)
            return goal_T

        return self._line(name, goal, frame, rod_extension, 0.0)

    def _line(self, name: str, goal, frame: str, rod_extension: float, end_speed: float) -> ArmMotionStep:
        """A line from the start pose to ``goal(start pose)``; from a moving start only when the
        arm moves along it (otherwise the step waits for rest, ``NeedsRest``)."""
        dt = self.robot.control_period

        def plan(start: ArmState) -> JointTrajectory | ThroughMotion:
            start_T = self.kin.fk(start.q, frame, rod_extension)
            line = plan_cartesian_line(self.kin, start.q, start_T, goal(start_T), frame, rod_extension, self.limits,
                                       dt, start.v if start.moving else None, end_speed)
            return through_then_stop(line, self.limits, dt) if end_speed > 0.0 else line

        return self._step(name, plan)

    def _joint_rates(self, q: np.ndarray, twist: np.ndarray, frame: str, rod_extension: float) -> np.ndarray:
        """Joint velocities (rad/s) for the world twist (m/s, rad/s) of ``frame`` at ``q``, scaled
        down so that no joint exceeds 90 % of its velocity limit."""
        rates = np.linalg.lstsq(self.kin.jacobian(q, frame, rod_extension), twist, rcond=None)[0]
        worst = float(np.max(np.abs(rates) / (0.9 * self.limits.joint_velocity)))
        return rates / worst if worst > 1.0 else rates
