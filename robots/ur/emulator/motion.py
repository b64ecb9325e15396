"""The emulated arm's joint-space motion generator: servoJ, speedJ, moveJ, stopJ and the halt of a stop.

:class:`JointMotion` makes the controller's set-point (q, qd) every control period from the latest
command of the control script (``robots.ur.emulator.program``); the world follows the set-point.
Joints in rad, speeds in rad/s, accelerations in rad/s^2, times in s.
"""

from __future__ import annotations

import numpy as np

__all__ = ["JointMotion"]


class JointMotion:
    """Joint-space motion generator: servoJ lookahead filter, speedJ, trapezoidal moveJ, stopJ.

    servoJ: every period the set-point moves towards the latest target with the velocity
    ``(target - q) / lookahead_time``, clipped to the joint speed limit -- a first-order filter
    whose time constant is the lookahead time, which is how the real ``servoj`` trades lag for
    smoothness.
    """

    def __init__(self, q: np.ndarray, max_speed: float, max_acc: float) -> None:
        self.q = np.asarray(q, float).copy()
        self.qd = np.zeros_like(self.q)
        self.max_speed, self.max_acc = max_speed, max_acc
        self.mode = "idle"
        self._target = self.q.copy()
        self._lookahead = 0.1
        self._acc = max_acc
        self._move: tuple[np.ndarray, np.ndarray, float, float, float, float] | None = None
        self._t = 0.0

    @property
    def moving(self) -> bool:
        return self.mode != "idle"

    def servo(self, target: np.ndarray, lookahead: float) -> None:
        self.mode, self._target = "servo", np.asarray(target, float).copy()
        self._lookahead = float(np.clip(lookahead, 0.03, 0.2))

    def speed(self, qd: np.ndarray, acc: float) -> None:
        self.mode, self._target, self._acc = "speed", np.asarray(qd, float).copy(), max(acc, 1e-3)

    def move(self, q: np.ndarray, speed: float, acc: float) -> None:
        """Start a synchronised trapezoidal move to ``q`` with peak ``speed`` and ``acc``."""
        q = np.asarray(q, float)
        delta = q - self.q
        d = float(np.max(np.abs(delta)))
        v, a = min(max(speed, 1e-3), self.max_speed), min(max(acc, 1e-3), self.max_acc)
        if d < 1e-9:
            self.mode = "idle"
            self.qd[:] = 0
            return
        if d < v * v / a:  # triangular profile
            v = float(np.sqrt(d * a))
        t_acc = v / a
        duration = d / v + t_acc
        self.mode, self._move, self._t = "move", (self.q.copy(), delta / d, d, v, a, duration), 0.0

    def stop(self, decel: float) -> None:
        """Decelerate every joint to rest at ``decel`` rad/s^2."""
        if self.mode != "idle":
            self.mode, self._acc = "stop", max(decel, 1e-3)

    def halt(self) -> None:
        """Stop at once (a protective or emergency stop)."""
        self.mode = "idle"
        self.qd[:] = 0

    def step(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``dt`` seconds; the new (q, qd) set-point."""
        if self.mode == "servo":
            qd = np.clip((self._target - self.q) / max(self._lookahead, dt), -self.max_speed, self.max_speed)
            self.q, self.qd = self.q + qd * dt, qd
        elif self.mode == "speed":
            dv = np.clip(self._target - self.qd, -self._acc * dt, self._acc * dt)
            self.qd = np.clip(self.qd + dv, -self.max_speed, self.max_speed)
            self.q = self.q + self.qd * dt
        elif self.mode == "stop":
            mag = np.abs(self.qd)
            new = np.maximum(mag - self._acc * dt, 0.0)
            self.qd = np.sign(self.qd) * new
            self.q = self.q + self.qd * dt
            if not np.any(new > 0):
                self.mode = "idle"
        elif self.mode == "move" and self._move is not None:
            q0, direction, d, v, a, duration = self._move
            self._t = t = min(self._t + dt, duration)
            t_acc = v / a
            if t < t_acc:
                s, sd = 0.5 * a * t * t, a * t
            elif t < duration - t_acc:
                s, sd = 0.5 * a * t_acc * t_acc + v * (t - t_acc), v
            else:
                r = duration - t
                s, sd = d - 0.5 * a * r * r, a * r
            self.q, self.qd = q0 + direction * s, direction * sd
            if t >= duration:
                self.mode, self.qd = "idle", np.zeros_like(self.q)
        return self.q.copy(), self.qd.copy()
