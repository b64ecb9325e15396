"""The simulated UR5: joint position servos that follow a :class:`JointTrajectory`."""

from __future__ import annotations

import numpy as np

from robots.interface import JointTrajectory, MotionStatus
from robots.motion import DeviceMotion
from robots.pybullet.bullet import pb
from robots.pybullet.world import SimWorld

#: Joint torque limits of the UR5 (base, shoulder, elbow: 150 N m; wrists: 28 N m).
UR5_EFFORT = np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0])
#: A trajectory ends once every joint is this close to its final sample, rad.
GOAL_TOLERANCE = 2e-3
#: Time allowed after a trajectory's last sample for the servos to settle, s.
SETTLE_TIME = 0.5


class SimArm:
    """The arm's six joints under PyBullet position control, updated every physics step."""

    def __init__(self, world: SimWorld, body: int, joint_indices: list[int], names: tuple[str, ...]) -> None:
        self._world = world
        self._body = body
        self._joints = joint_indices
        self._names = names
        self._trajectory: JointTrajectory | None = None
        self._motion: DeviceMotion | None = None
        self._first_step = 0  # the world's step count when the trajectory started
        self._reference: tuple[np.ndarray, np.ndarray] | None = None  # the trajectory at each physics step
        self._hold = self.joint_positions()
        self._hold_velocity = np.zeros(len(joint_indices))
        self._hold_sent = False  # the motors hold _hold already (a motor keeps its last command)
        self._gains = {"forces": UR5_EFFORT.tolist(), "positionGains": [0.3] * len(joint_indices),
                       "velocityGains": [1.0] * len(joint_indices)}
        world.on_pre_step(self._servo)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._names

    def joint_positions(self) -> np.ndarray:
        states = pb.getJointStates(self._body, self._joints, physicsClientId=self._world.client)
        return np.array([s[0] for s in states])

    def joint_velocities(self) -> np.ndarray:
        states = pb.getJointStates(self._body, self._joints, physicsClientId=self._world.client)
        return np.array([s[1] for s in states])

    def reset(self, q: np.ndarray) -> None:
        """Teleport the joints to ``q`` at rest (scene set-up only, never during a task)."""
        for j, value in zip(self._joints, q, strict=True):
            pb.resetJointState(self._body, j, float(value), 0.0, physicsClientId=self._world.client)
        self._abort(MotionStatus.CANCELLED, "arm reset")
        self._hold = np.asarray(q, float).copy()
        self._hold_velocity = np.zeros(len(self._joints))
        self._hold_sent = False

    def follow(self, trajectory: JointTrajectory) -> DeviceMotion:
        if trajectory.positions.shape[1] != len(self._joints):
            raise ValueError(
                f"trajectory has {trajectory.positions.shape[1]} joints, the arm has {len(self._joints)}"
            )
        self._abort(MotionStatus.CANCELLED, "replaced by a new trajectory")
        self._trajectory = trajectory
        self._first_step = self._world.step_count
        self._reference = None
        self._motion = DeviceMotion(on_cancel=self.stop)
        return self._motion

    def stop(self) -> None:
        self._abort(MotionStatus.CANCELLED, "stopped")
        self._hold = self.joint_positions()
        self._hold_velocity[:] = 0.0
        self._hold_sent = False

    def servo(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Stream a joint set-point: hold ``q`` (rad) with the velocity feed-forward ``qd`` (rad/s)
        from the next physics step on, replacing any trajectory.

        For a controller that computes its own set-point every period (the emulated UR controller's
        servoJ filter drives the simulated arm through this); the layers above use :meth:`follow`.
        """
        if self._trajectory is not None:
            self._abort(MotionStatus.CANCELLED, "replaced by a streamed set-point")
        self._hold = np.asarray(q, float).copy()
        self._hold_velocity = np.asarray(qd, float).copy()
        self._hold_sent = False

    def _abort(self, status: MotionStatus, message: str) -> None:
        if self._motion is not None:
            self._motion.finish(status, message)
        self._trajectory = None
        self._motion = None

    def _servo(self) -> None:
        if self._trajectory is None:
            if self._hold_sent:
                return
            q_ref, v_ref = self._hold, self._hold_velocity
        else:
            k = self._world.step_count - self._first_step
            q_ref, v_ref = self._sample_step(k)
            t = self._world.now() - self._started_at()
            if t >= self._trajectory.duration:
                self._check_arrival(q_ref, t - self._trajectory.duration)
        pb.setJointMotorControlArray(self._body, self._joints, pb.POSITION_CONTROL, targetPositions=q_ref,
                                     targetVelocities=v_ref, physicsClientId=self._world.client, **self._gains)
        if self._trajectory is None:
            self._hold_sent = True  # the hold, or the trajectory's last sample on arriving: the goal at rest

    def _sample_step(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The trajectory's set-point at the ``k``-th physics step since it started: what
        ``trajectory.sample(now - start)`` gives, bit for bit, sampled for every step of the trajectory at
        once when it starts (one interpolation per step otherwise costs more than a third of a step's
        control time); past its end, the last sample at rest."""
        if self._reference is None:
            count = int(np.ceil(self._trajectory.duration / self._world.dt)) + 2
            steps = np.arange(self._first_step, self._first_step + count, dtype=float)
            self._reference = self._trajectory.states(steps * self._world.dt - self._started_at())[:2]
        q, v = self._reference
        if k >= len(q):
            k = len(q) - 1  # after the end: the last sample at rest, as at every step past it
        return q[k], v[k]

    def _started_at(self) -> float:
        """Simulated time the trajectory started, s (``world.now()`` then)."""
        return self._first_step * self._world.dt

    def _check_arrival(self, q_goal: np.ndarray, overtime: float) -> None:
        error = float(np.max(np.abs(self.joint_positions() - q_goal)))
        if error <= GOAL_TOLERANCE:
            self._motion.finish(MotionStatus.SUCCEEDED)
        elif overtime > SETTLE_TIME:
            self._motion.finish(
                MotionStatus.FAILED, f"arm stopped {np.degrees(error):.1f} deg short of its goal (blocked?)"
            )
        else:
            return
        self._hold = q_goal
        self._hold_velocity = np.zeros(len(self._joints))
        self._hold_sent = False
        self._trajectory = None
        self._motion = None
