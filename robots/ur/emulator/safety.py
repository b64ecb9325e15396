"""The emulated arm's power and safety state: robot mode, safety mode, protective and emergency stops.

Modelled as on a real controller: a protective stop is unlocked from the dashboard no sooner than
``holdoff`` seconds after it happened (5 s on a real controller); an emergency stop also powers
the arm off until it is released, powered on and its brakes released.  :class:`Safety` holds the
state and its transitions; the controller halts the joints and stops the program when a stop
happens (``robots.ur.emulator.controller``).
"""

from __future__ import annotations

__all__ = ["RobotMode", "Safety", "SafetyMode"]


class RobotMode:
    """``robot_mode`` values (RTDE guide)."""

    POWER_OFF = 3
    POWER_ON = 4
    IDLE = 5
    RUNNING = 7
    NAMES = {3: "POWER_OFF", 4: "POWER_ON", 5: "IDLE", 7: "RUNNING"}


class SafetyMode:
    """``safety_mode`` values."""

    NORMAL = 1
    PROTECTIVE_STOP = 3
    ROBOT_EMERGENCY_STOP = 7
    NAMES = {1: "NORMAL", 3: "PROTECTIVE_STOP", 7: "ROBOT_EMERGENCY_STOP"}


#: safety_status_bits bits: 0 normal, 2 protective stopped, 6 robot emergency stopped, 7 emergency stopped.
SAFETY_BIT_NORMAL, SAFETY_BIT_PROTECTIVE, SAFETY_BIT_ROBOT_ESTOP, SAFETY_BIT_ESTOPPED = 0, 2, 6, 7


class Safety:
    """Robot mode (power), safety mode and the protective stop's hold-off of one emulated arm.

    Args:
        holdoff: seconds after a protective stop before it may be unlocked.

    Attributes:
        robot_mode, mode: the :class:`RobotMode` and :class:`SafetyMode` values.
        stopped_at: controller time (s) of the protective stop in force, None without one.
        reason: why the last stop happened.
        popup_open: the safety pop-up a stop opens is still shown (dashboard ``close safety popup``).
    """

    def __init__(self, holdoff: float) -> None:
        self.holdoff = holdoff
        self.robot_mode = RobotMode.RUNNING
        self.mode = SafetyMode.NORMAL
        self.stopped_at: float | None = None
        self.reason = ""
        self.popup_open = False

    @property
    def ready(self) -> bool:
        """A program may start: the arm is running (powered, brakes released) and no stop is in force."""
        return self.robot_mode == RobotMode.RUNNING and self.mode == SafetyMode.NORMAL

    @property
    def powered(self) -> bool:
        return self.robot_mode in (RobotMode.POWER_ON, RobotMode.IDLE, RobotMode.RUNNING)

    def describe(self) -> str:
        """``robot mode RUNNING, safety NORMAL``: for refusals."""
        return f"robot mode {RobotMode.NAMES.get(self.robot_mode)}, safety {SafetyMode.NAMES.get(self.mode)}"

    def protective_stop(self, t: float, reason: str) -> bool:
        """Stop at controller time ``t`` (s); False (nothing changes) if a stop is already in force."""
        if self.mode != SafetyMode.NORMAL:
            return False
        self.mode, self.stopped_at, self.reason = SafetyMode.PROTECTIVE_STOP, t, reason
        self.popup_open = True
        return True

    def emergency_stop(self, reason: str) -> None:
        """Stop and power the arm off (until released, powered on and its brakes released)."""
        self.mode, self.reason = SafetyMode.ROBOT_EMERGENCY_STOP, reason
        self.robot_mode = RobotMode.POWER_OFF
        self.popup_open = True

    def release_emergency_stop(self) -> bool:
        """Release the emergency stop button; False if there was no emergency stop."""
        if self.mode != SafetyMode.ROBOT_EMERGENCY_STOP:
            return False
        self.mode = SafetyMode.NORMAL
        return True

    def unlock_protective_stop(self, t: float) -> tuple[bool, str]:
        """Dashboard ``unlock protective stop`` at controller time ``t``: (unlocked now, the real
        controller's answer)."""
        if self.mode != SafetyMode.PROTECTIVE_STOP:
            return False, "Protective stop releasing"
        since = t - (self.stopped_at if self.stopped_at is not None else -1e9)
        if since < self.holdoff:
            return False, (f"Cannot unlock protective stop until {self.holdoff:g}s after occurrence. "
                           "Always inspect cause of protective stop before unlocking")
        self.mode, self.stopped_at = SafetyMode.NORMAL, None
        return True, "Protective stop releasing"

    def restart(self) -> None:
        """Dashboard ``restart safety``: clears a protective stop (not an emergency stop)."""
        if self.mode == SafetyMode.PROTECTIVE_STOP:
            self.mode = SafetyMode.NORMAL

    def power_on(self) -> bool:
        """Dashboard ``power on``: False while the emergency stop is pressed."""
        if self.mode == SafetyMode.ROBOT_EMERGENCY_STOP:
            return False
        if self.robot_mode == RobotMode.POWER_OFF:
            self.robot_mode = RobotMode.IDLE
        return True

    def power_off(self) -> None:
        self.robot_mode = RobotMode.POWER_OFF

    def brake_release(self) -> None:
        """Dashboard ``brake release``: a powered arm starts running."""
        if self.robot_mode in (RobotMode.IDLE, RobotMode.POWER_ON):
            self.robot_mode = RobotMode.RUNNING

    def status_bits(self) -> int:
        """The RTDE ``safety_status_bits`` of the safety mode."""
        if self.mode == SafetyMode.NORMAL:
            return 1 << SAFETY_BIT_NORMAL
        if self.mode == SafetyMode.PROTECTIVE_STOP:
            return 1 << SAFETY_BIT_PROTECTIVE
        return (1 << SAFETY_BIT_ROBOT_ESTOP) | (1 << SAFETY_BIT_ESTOPPED)
