"""A safety wrapper for a real arm: every trajectory is checked before it is sent.

:class:`GuardedArm` refuses (a FAILED motion naming the sample and the bound, and the arm holds) a
trajectory whose joint speeds exceed the limits or whose tool flange leaves an axis-aligned
workspace box, found by forward kinematics of every sample (``fk``, given by the caller: this layer
knows no kinematics of its own).  Everything else is the wrapped arm's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from robots.interface import JointTrajectory, MotionHandle, MotionStatus

__all__ = ["GuardedArm", "WorkspaceBox"]

#: Tolerance on the joint speed check: a planner's limit, not a cap on its rounding, rad/s.
SPEED_SLACK = 1e-3


@dataclass(frozen=True)
class WorkspaceBox:
    """An axis-aligned box the tool flange must stay in, metres in the world frame."""

    low: np.ndarray
    high: np.ndarray

    def outside(self, point: np.ndarray) -> bool:
        return bool(np.any(point < self.low) or np.any(point > self.high))


class _Refused:
    """A motion refused before it started (FAILED with the reason)."""

    def __init__(self, message: str) -> None:
        self._message = message

    @property
    def status(self) -> MotionStatus:
        return MotionStatus.FAILED

    @property
    def message(self) -> str:
        return self._message

    def done(self) -> bool:
        return True

    def cancel(self) -> None:
        pass


class GuardedArm:
    """An arm whose every trajectory is checked before it is sent: joint speeds within
    ``max_speed`` (rad/s, per joint) and the tool flange (``fk(q)``: the 4x4 base-frame pose of the
    flange) inside ``box`` (world frame, through ``world_T_base``).  A refused trajectory returns a
    FAILED motion at once and the arm holds."""

    def __init__(self, arm: Any, fk: Callable[[np.ndarray], np.ndarray], box: WorkspaceBox | None,
                 max_speed: np.ndarray, world_T_base: np.ndarray | None = None) -> None:
        self._arm, self._fk, self.box, self.max_speed = arm, fk, box, np.asarray(max_speed, float)
        self._world_T_base = np.eye(4) if world_T_base is None else np.asarray(world_T_base, float)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._arm, name)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._arm.joint_names

    def joint_positions(self) -> np.ndarray:
        return self._arm.joint_positions()

    def joint_velocities(self) -> np.ndarray:
        return self._arm.joint_velocities()

    def stop(self) -> None:
        self._arm.stop()

    def check(self, trajectory: JointTrajectory) -> str:
        """Why ``trajectory`` is refused ("" when it is not)."""
        over = np.abs(trajectory.velocities) - self.max_speed
        if np.any(over > SPEED_SLACK):
            i, j = np.unravel_index(int(np.argmax(over)), over.shape)
            speed = abs(trajectory.velocities[i, j])
            return (f"refused: joint {j} at {speed:.3f} rad/s at t={trajectory.times[i]:.3f} s "
                    f"exceeds the speed limit of {self.max_speed[j]:.3f} rad/s")
        if self.box is not None:
            for t, q in zip(trajectory.times, trajectory.positions, strict=True):
                p = (self._world_T_base @ self._fk(q))[:3, 3]
                if self.box.outside(p):
                    return (f"refused: the tool flange would reach {np.round(p, 3).tolist()} m at t={t:.3f} s, outside "
                            f"the workspace box {self.box.low.tolist()}..{self.box.high.tolist()} m")
        return ""

    def follow(self, trajectory: JointTrajectory) -> MotionHandle:
        problem = self.check(trajectory)
        if problem:
            self._arm.stop()
            return _Refused(problem)
        return self._arm.follow(trajectory)
