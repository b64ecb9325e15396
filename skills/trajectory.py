"""Time-optimal, jerk-limited arm motions (Ruckig), sampled at the control period.

Three kinds of motion, each returned as a :class:`robots.interface.JointTrajectory` whose first
sample is the requested start state and whose last sample is the exact end of the motion (so
``trajectory.duration`` is Ruckig's time-optimal duration, not rounded up to a control period), with
positions, velocities and accelerations at every sample:

- :func:`plan_joint_move`: state to rest at a joint goal, or through it at a given velocity;
- :func:`plan_cartesian_line`: a straight line of a hand frame, from rest or from a motion already
  along the line, to rest or through the goal at a given speed;
- :func:`plan_stop`: from any state to a standstill (velocity control toward zero);
  :func:`plan_stop_during` brakes a trajectory being followed, from its commanded acceleration.

**Blending.**  A motion planned *through* its goal (a non-zero goal velocity) is returned by
:func:`through_then_stop` as a :class:`ThroughMotion`: the motion to the via point followed by the
quickest jerk-limited stop from there.  The arm that follows it passes the via point at speed; the
next motion, planned from the commanded state at that moment (:class:`ArmState`), replaces the stop,
so the arm does not halt between segments; if no motion follows, the stop brings it to rest with the
jerk limits kept.  Through motions last a whole number of control periods (Ruckig's minimum
duration), so the via point is passed exactly at a control tick.

Ruckig is used state to state only: its intermediate-waypoint feature needs a cloud service.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from ruckig import ControlInterface, InputParameter, Result, Ruckig, RuckigError, Trajectory

from robots.description import ARM_JOINTS
from robots.interface import JointTrajectory
from skills.kinematics import Kinematics
from skills.limits import MotionLimits

__all__ = ["ArmState", "MotionLimits", "MotionPlanningError", "NeedsRest", "ThroughMotion", "plan_cartesian_line",
           "plan_joint_move", "plan_stop", "plan_stop_during", "through_then_stop"]

_DOF = len(ARM_JOINTS)
#: A last control period shorter than this fraction of ``dt`` is merged into the one before, so
#: no two samples are closer than about a thousandth of a period.
_MERGE_FRACTION = 1e-3
#: How far the start pose of a Cartesian line may be from the pose of its start configuration.
_START_POSITION_TOLERANCE = 1e-3  # m
_START_ROTATION_TOLERANCE = np.radians(0.5)  # rad
#: A line shorter than this (m) and turning less than this (rad) does not move.
_STILL = 1e-9
#: A Cartesian line on which a joint would outrun its limit is slowed and planned again, at most this
#: many times, each time to this fraction of the speed that would just keep the fastest joint at its limit.
_SLOWER_LINES = 3
_SLOWER_MARGIN = 0.95



class MotionPlanningError(RuntimeError):
    """A motion cannot be planned within the limits (the message says where and why)."""


class NeedsRest(MotionPlanningError):
    """The motion cannot start from the arm's moving state (e.g. a straight line whose direction
    the arm is not moving along): start it once the arm is at rest."""


@dataclass(frozen=True)
class ArmState:
    """The arm's commanded state a motion starts from: positions (6,) rad, velocities (6,) rad/s,
    accelerations (6,) rad/s^2."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray

    @classmethod
    def rest(cls, q: np.ndarray) -> ArmState:
        """At rest at ``q`` (rad)."""
        q = np.asarray(q, float)
        return cls(q, np.zeros_like(q), np.zeros_like(q))

    @property
    def moving(self) -> bool:
        """Whether any joint moves faster than 1e-6 rad/s."""
        return bool(np.abs(self.v).max() > 1e-6)


@dataclass(frozen=True)
class ThroughMotion:
    """A motion through a via point, then a jerk-limited stop (see the module's *Blending*).

    Attributes:
        trajectory: the motion to the via point followed by the stop, one trajectory.
        through: seconds from the start at which the via point is passed (a sample time).
    """

    trajectory: JointTrajectory
    through: float


def plan_joint_move(
    q_start: np.ndarray,
    q_goal: np.ndarray,
    limits: MotionLimits,
    dt: float,
    v_start: np.ndarray | None = None,
    a_start: np.ndarray | None = None,
    v_goal: np.ndarray | None = None,
) -> JointTrajectory:
    """The time-optimal jerk-limited joint motion from a state to rest at ``q_goal``, or through it.

    Args:
        q_start, q_goal: (6,) joint positions, rad.
        limits: the joint limits used (the Cartesian ones are ignored).
        dt: control period, s: samples at 0, dt, 2 dt, ... and at the exact end.
        v_start: (6,) start velocity, rad/s (default rest).
        a_start: (6,) start acceleration, rad/s^2 (default zero).
        v_goal: (6,) velocity at ``q_goal``, rad/s (default rest), with zero acceleration there:
            the goal is a via point, and the motion lasts a whole number of control periods.

    Raises:
        MotionPlanningError: Ruckig rejects the input (e.g. a NaN in a state, a goal velocity
            beyond the limits).
    """
    inp = _joint_input(q_start, v_start, a_start, limits)
    inp.target_position = np.asarray(q_goal, float)
    if v_goal is None:
        return _sampled(_time_optimal(inp), dt)
    inp.target_velocity = np.asarray(v_goal, float)
    return _sampled(_whole_periods(inp, dt), dt)


def through_then_stop(trajectory: JointTrajectory, limits: MotionLimits, dt: float) -> ThroughMotion:
    """``trajectory`` (ending at a via point, at speed, with zero acceleration) followed by one
    control period at that constant joint velocity and the quickest stop from there
    (:func:`plan_stop`), as one :class:`ThroughMotion`.

    The coast keeps the commanded state on the via point's course until the next motion takes over
    (the tick that sees the via point passed comes up to one period later), so a straight line
    planned from it still starts along its direction."""
    end = trajectory.times[-1]
    q, v = trajectory.positions[-1], trajectory.velocities[-1]
    coast_q = q + v * dt
    stop = plan_stop(coast_q, v, np.zeros_like(v), limits, dt)
    return ThroughMotion(
        JointTrajectory(
            np.r_[trajectory.times, end + dt + stop.times],
            np.vstack((trajectory.positions, stop.positions)),
            np.vstack((trajectory.velocities, stop.velocities)),
            np.vstack((trajectory.accelerations, stop.accelerations)),
        ),
        float(end),
    )


def plan_stop(q: np.ndarray, v: np.ndarray, a: np.ndarray, limits: MotionLimits, dt: float) -> JointTrajectory:
    """The quickest jerk-limited stop from the state (``q`` rad, ``v`` rad/s, ``a`` rad/s^2).

    Ruckig in velocity control toward zero velocity and acceleration; where the arm comes to rest
    is whatever the braking distance makes it.  Samples as in :func:`plan_joint_move`.
    """
    inp = _joint_input(q, v, a, limits)
    inp.control_interface = ControlInterface.Velocity
    inp.target_velocity = np.zeros(_DOF)
    inp.target_acceleration = np.zeros(_DOF)
    return _sampled(_time_optimal(inp), dt)


def plan_stop_during(
    trajectory: JointTrajectory, elapsed: float, q: np.ndarray, v: np.ndarray, limits: MotionLimits, dt: float
) -> JointTrajectory:
    """The quickest jerk-limited stop of an arm ``elapsed`` seconds into following ``trajectory``.

    Starts from the measured state (``q`` rad, ``v`` rad/s) and the acceleration the trajectory
    commands at ``elapsed`` (rad/s^2; the arm's best-known acceleration, which no joint encoder
    measures), so braking mid-move keeps the acceleration continuous instead of jumping to zero.
    """
    _, _, a = trajectory.state(elapsed)
    return plan_stop(q, v, a, limits, dt)


def plan_cartesian_line(
    kin: Kinematics,
    q_start: np.ndarray,
    start_T: np.ndarray,
    goal_T: np.ndarray,
    frame: str,
    rod_extension: float,
    limits: MotionLimits,
    dt: float,
    v_start: np.ndarray | None = None,
    end_speed: float = 0.0,
) -> JointTrajectory:
    """A straight-line motion of ``frame`` from ``start_T`` to ``goal_T`` (4x4 world poses).

    The position moves along the segment and the orientation turns about one fixed axis (slerp),
    both following one jerk-limited Ruckig profile of the path parameter, timed so that neither
    the Cartesian nor the angular limits are exceeded.  Each control sample is converted to
    joints by IK warm-started from the sample before; joint velocities are finite differences
    inside, and at a moving end the Jacobian's (so that they meet the motion before or after).

    Args:
        kin: the kinematics of the arm.
        q_start: (6,) joint positions at the start, rad; ``start_T`` must be their pose.
        start_T, goal_T: world poses of ``frame`` at the ends.
        frame: the hand frame that moves straight (see :data:`skills.kinematics.HAND_FRAMES`).
        rod_extension: push-rod extension during the line, m.
        limits: Cartesian limits time the line; the joint velocity limits are checked, and where a
            joint would outrun its limit (near a singularity) the line is slowed until none does.
        dt: control period, s.
        v_start: (6,) joint velocities at the start, rad/s (default rest); the frame must be moving
            along the line toward the goal.
        end_speed: speed of the frame along the line at the goal, m/s (default 0: at rest); above
            zero the goal is a via point (zero path acceleration there) and the line lasts a whole
            number of control periods.

    Raises:
        NeedsRest: ``v_start`` does not move the frame along the line toward the goal.
        MotionPlanningError: ``start_T`` is not the pose of ``q_start``, IK fails at a sample
            (named), or a joint would exceed its velocity limit even on the line slowed
            ``_SLOWER_LINES`` times (named with the sample).
    """
    q_start = np.asarray(q_start, float)
    _check_start_pose(kin, q_start, start_T, frame, rod_extension)
    line = _StraightLine(start_T, goal_T)
    extent = line.length if line.length > _STILL else line.angle
    if end_speed > 0.0 and extent <= _STILL:
        raise MotionPlanningError(f"Cartesian line of {frame}: a line that does not move cannot end at speed")
    moving_start = v_start is not None and bool(np.abs(v_start).max() > 1e-9)
    start_rate = _path_rate_along(kin, q_start, np.asarray(v_start, float), line, frame, rod_extension,
                                  limits.cartesian_acceleration * dt / 2) if moving_start else 0.0
    # Near a singularity a joint outruns its limit at the Cartesian speed: the line is slowed (its
    # path speed scaled by how far the fastest joint went over, with a margin) and sampled again.
    speed_scale = 1.0
    for attempt in range(_SLOWER_LINES + 1):
        trajectory, excess = _sampled_line(kin, q_start, line, frame, rod_extension, limits, dt, speed_scale,
                                           start_rate, v_start if moving_start else None, end_speed / extent
                                           if end_speed > 0.0 else 0.0)
        if excess <= 1.0 or attempt == _SLOWER_LINES:
            break
        speed_scale *= _SLOWER_MARGIN / excess
    _check_joint_velocities(trajectory.times, trajectory.velocities, limits, f"Cartesian line of {frame}")
    return trajectory


def _sampled_line(kin: Kinematics, q_start: np.ndarray, line: _StraightLine, frame: str, rod_extension: float,
                  limits: MotionLimits, dt: float, speed_scale: float, start_rate: float,
                  v_start: np.ndarray | None, end_rate: float) -> tuple[JointTrajectory, float]:
    """The line of :func:`plan_cartesian_line` at ``speed_scale`` times its path speed limit, sampled
    and converted to joints, with the largest ratio of a joint's speed to its limit (> 1: too fast).
    ``start_rate`` / ``end_rate``: the path parameter's rate (1/s) at the ends; ``v_start``: the
    joint velocities at a moving start (None: at rest)."""
    inp = _path_input(line, limits)
    inp.max_velocity = [inp.max_velocity[0] * speed_scale]
    if v_start is not None:
        inp.current_velocity = [start_rate]
    if end_rate > 0.0:
        inp.target_velocity = [min(end_rate, inp.max_velocity[0])]
        profile = _whole_periods(inp, dt)
    else:
        profile = _time_optimal(inp)
    times = _sample_times(profile.duration, dt)
    positions = np.empty((len(times), _DOF))
    positions[0] = q_start
    for i in range(1, len(times)):
        s = profile.at_time(times[i])[0][0]
        result = kin.ik(line.pose(s), positions[i - 1], frame, rod_extension)
        if not result.success:
            raise MotionPlanningError(
                f"Cartesian line of {frame}: sample {i} of {len(times) - 1} (t = {times[i]:.3f} s, "
                f"{100 * s:.0f}% along) is unreachable: {result.message}"
            )
        positions[i] = result.q
    velocities = _rest_to_rest_velocities(times, positions)
    if v_start is not None:
        velocities[0] = v_start
    if end_rate > 0.0 and len(times) > 1:
        velocities[-1] = _joint_rates(kin, positions[-1], line.twist(inp.target_velocity[0]), frame, rod_extension)
    accelerations = _rest_to_rest_velocities(times, velocities)
    excess = float((np.abs(velocities) / limits.joint_velocity).max()) if len(times) else 0.0
    return JointTrajectory(times, positions, velocities, accelerations), excess


def _path_rate_along(kin: Kinematics, q: np.ndarray, v: np.ndarray, line: _StraightLine, frame: str,
                     rod_extension: float, tolerance: float) -> float:
    """The path-parameter rate (1/s) at which joint velocities ``v`` (rad/s) move ``frame`` along
    ``line``; raises :class:`NeedsRest` when they move it away from the goal, or off the line faster
    than ``tolerance`` m/s (the line's first control period takes that part out: with the tolerance
    half the Cartesian acceleration limit times the period, it does so within that limit)."""
    twist = kin.jacobian(q, frame, rod_extension) @ v
    unit = line.twist(1.0)
    rate = float(twist @ unit / (unit @ unit))
    off = float(np.linalg.norm(twist[:3] - rate * unit[:3]))
    if rate < 0.0 or off > tolerance:
        raise NeedsRest(f"Cartesian line of {frame}: the arm is moving {off:.3f} m/s off the line "
                        f"(path rate {rate:.2f} 1/s); start it from rest")
    return rate


def _joint_rates(kin: Kinematics, q: np.ndarray, twist: np.ndarray, frame: str, rod_extension: float) -> np.ndarray:
    """Joint velocities (rad/s) giving ``frame`` the world-aligned twist (v m/s, w rad/s) at ``q``."""
    return np.linalg.lstsq(kin.jacobian(q, frame, rod_extension), twist, rcond=None)[0]


class _StraightLine:
    """A pose segment: position linear in s in [0, 1], rotation about one fixed axis (geodesic)."""

    def __init__(self, start_T: np.ndarray, goal_T: np.ndarray) -> None:
        start, goal = pin.SE3(np.asarray(start_T, float)), pin.SE3(np.asarray(goal_T, float))
        self._start_rotation = start.rotation
        self._start_position = start.translation
        self._displacement = goal.translation - start.translation
        #: Axis-angle from the start orientation to the goal's, in the start frame, rad.
        self._rotation = pin.log3(start.rotation.T @ goal.rotation)
        self.length = float(np.linalg.norm(self._displacement))  # m
        self.angle = float(np.linalg.norm(self._rotation))  # rad

    def twist(self, rate: float) -> np.ndarray:
        """World-aligned twist (6,): (m/s, rad/s) of the frame moving at path rate ``rate`` (1/s)."""
        return rate * np.r_[self._displacement, self._start_rotation @ self._rotation]

    def pose(self, s: float) -> np.ndarray:
        """4x4 pose at path parameter ``s`` (0: start, 1: goal)."""
        pose = np.eye(4)
        pose[:3, :3] = self._start_rotation @ pin.exp3(s * self._rotation)
        pose[:3, 3] = self._start_position + s * self._displacement
        return pose


def _joint_input(q: np.ndarray, v: np.ndarray | None, a: np.ndarray | None, limits: MotionLimits) -> InputParameter:
    """Ruckig input from the state (rad, rad/s, rad/s^2) with the joint limits, at rest at the end."""
    inp = InputParameter(_DOF)
    inp.current_position = np.asarray(q, float)
    inp.current_velocity = np.zeros(_DOF) if v is None else np.asarray(v, float)
    inp.current_acceleration = np.zeros(_DOF) if a is None else np.asarray(a, float)
    inp.max_velocity = limits.joint_velocity
    inp.max_acceleration = np.full(_DOF, limits.joint_acceleration)
    inp.max_jerk = np.full(_DOF, limits.joint_jerk)
    return inp


def _path_input(line: _StraightLine, limits: MotionLimits) -> InputParameter:
    """1-DOF Ruckig input for the path parameter s: 0 -> 1 at rest, bounded so that the Cartesian
    and angular limits hold (ds/dt * length <= speed, ds/dt * angle <= angular speed, and so on)."""
    extents = np.array([line.length, line.angle])
    bounds = np.array(
        [
            [limits.cartesian_speed, limits.cartesian_acceleration, limits.cartesian_jerk],
            [limits.angular_speed, limits.angular_acceleration, limits.angular_jerk],
        ]
    )
    moving = extents > _STILL
    path_bounds = (bounds[moving] / extents[moving, None]).min(axis=0) if moving.any() else bounds[0]
    inp = InputParameter(1)
    inp.current_position = [0.0]
    inp.target_position = [1.0 if moving.any() else 0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = ([bound] for bound in path_bounds)
    return inp


def _time_optimal(inp: InputParameter) -> Trajectory:
    """Ruckig's offline time-optimal trajectory for ``inp``."""
    trajectory = Trajectory(inp.degrees_of_freedom)
    try:
        result = Ruckig(inp.degrees_of_freedom).calculate(inp, trajectory)
    except RuckigError as exc:
        raise MotionPlanningError(f"Ruckig rejected the motion: {str(exc).strip()}") from exc
    if result not in (Result.Working, Result.Finished):
        raise MotionPlanningError(f"Ruckig could not plan the motion: {result.name}")
    return trajectory


def _whole_periods(inp: InputParameter, dt: float) -> Trajectory:
    """As :func:`_time_optimal`, stretched to a whole number of control periods ``dt`` (s), so that
    a via point at its end is passed at a control tick (falls back to the unstretched motion where
    Ruckig cannot stretch it)."""
    trajectory = _time_optimal(inp)
    periods = np.ceil(trajectory.duration / dt - 1e-6)
    if abs(periods * dt - trajectory.duration) < 1e-9:
        return trajectory
    inp.minimum_duration = float(periods * dt)
    try:
        stretched = _time_optimal(inp)
    except MotionPlanningError:
        return trajectory
    return stretched if abs(stretched.duration - periods * dt) < 1e-6 else trajectory


def _sample_times(duration: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, ... and ``duration`` itself (s); a single 0 for a motion of no duration."""
    if not dt > 0.0:
        raise ValueError(f"the control period dt must be positive, got {dt} s")
    if duration <= 0.0:
        return np.zeros(1)
    periods = max(1, int(np.ceil(duration / dt - _MERGE_FRACTION)))
    return np.append(np.arange(periods) * dt, duration)


def _sampled(trajectory: Trajectory, dt: float) -> JointTrajectory:
    """A Ruckig trajectory sampled at the control period (see :func:`_sample_times`)."""
    times = _sample_times(trajectory.duration, dt)
    states = [trajectory.at_time(t) for t in times]
    positions = np.array([position for position, _, _ in states])
    velocities = np.array([velocity for _, velocity, _ in states])
    accelerations = np.array([acceleration for _, _, acceleration in states])
    return JointTrajectory(times, positions, velocities, accelerations)


def _rest_to_rest_velocities(times: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Joint velocities (rad/s) by central finite differences, zero at both ends (at rest); of
    velocities, the accelerations (rad/s^2) in the same way."""
    velocities = np.zeros_like(positions)
    if len(times) > 2:
        velocities[1:-1] = (positions[2:] - positions[:-2]) / (times[2:] - times[:-2])[:, None]
    return velocities


def _check_joint_velocities(times: np.ndarray, velocities: np.ndarray, limits: MotionLimits, motion: str) -> None:
    """Raise :class:`MotionPlanningError` naming the first joint and sample beyond its velocity limit."""
    excess = np.abs(velocities) > limits.joint_velocity
    if not excess.any():
        return
    sample, joint = np.argwhere(excess)[0]
    raise MotionPlanningError(
        f"{motion}: {ARM_JOINTS[joint]} would move at {abs(velocities[sample, joint]):.2f} rad/s at sample "
        f"{sample} (t = {times[sample]:.3f} s), above its limit {limits.joint_velocity[joint]:.2f} rad/s "
        "(slow the line, or keep it away from a singularity or a joint limit)"
    )


def _check_start_pose(
    kin: Kinematics, q_start: np.ndarray, start_T: np.ndarray, frame: str, rod_extension: float
) -> None:
    """Raise :class:`MotionPlanningError` unless ``start_T`` is the pose of ``frame`` at ``q_start``."""
    start_M = pin.SE3(kin.fk(q_start, frame, rod_extension)).actInv(pin.SE3(np.asarray(start_T, float)))
    position_error = float(np.linalg.norm(start_M.translation))
    rotation_error = float(np.linalg.norm(pin.log3(start_M.rotation)))
    if position_error > _START_POSITION_TOLERANCE or rotation_error > _START_ROTATION_TOLERANCE:
        raise MotionPlanningError(
            f"Cartesian line of {frame}: start_T is {position_error * 1e3:.1f} mm and "
            f"{np.degrees(rotation_error):.2f} deg away from the pose of q_start"
        )
