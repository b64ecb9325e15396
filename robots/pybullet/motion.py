"""The simulated backend's :class:`robots.interface.MotionHandle`."""

from __future__ import annotations

from collections.abc import Callable

from robots.interface import MotionStatus


class SimMotion:
    """A motion driven by a per-physics-step controller; polled and cancelled by the layers above."""

    def __init__(self, on_cancel: Callable[[], None] | None = None) -> None:
        self._status = MotionStatus.RUNNING
        self._message = ""
        self._on_cancel = on_cancel

    @property
    def status(self) -> MotionStatus:
        return self._status

    @property
    def message(self) -> str:
        return self._message

    def done(self) -> bool:
        return self._status is not MotionStatus.RUNNING

    def finish(self, status: MotionStatus, message: str = "") -> None:
        """Called by the controller when the motion ends (first call wins)."""
        if self._status is MotionStatus.RUNNING:
            self._status = status
            self._message = message

    def cancel(self) -> None:
        if self._status is MotionStatus.RUNNING:
            self.finish(MotionStatus.CANCELLED, "cancelled")
            if self._on_cancel is not None:
                self._on_cancel()
