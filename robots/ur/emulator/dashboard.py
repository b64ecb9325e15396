"""The emulated controller's dashboard server (port 29999): one text command per line, one answer line each.

A subset of the real dashboard's commands with its answers: modes, program state, play/stop,
power and brakes, unlocking a protective stop (after its hold-off), pop-ups; any other command is
answered "could not understand" and logged as not emulated.
"""

from __future__ import annotations

import socket
import threading

from robots.ur.emulator.controller import Controller
from robots.ur.emulator.safety import RobotMode, SafetyMode
from robots.ur.emulator.tcp import recv_lines

__all__ = ["DashboardHandler"]


class DashboardHandler:
    """The dashboard server's text commands (one per line, one answer line each)."""

    def __init__(self, ctrl: Controller) -> None:
        self.ctrl = ctrl

    def __call__(self, sock: socket.socket, stop: threading.Event) -> None:
        sock.sendall(b"Connected: Universal Robots Dashboard Server\n")
        for line in recv_lines(sock, stop):
            answer = self.answer(line.strip())
            sock.sendall((answer + "\n").encode())
            if answer == "Disconnected":
                return

    def polyscope_version(self) -> str:
        major, minor, bugfix, build = self.ctrl.config.version
        return f"URSoftware {major}.{minor}.{bugfix}.{build} (Jan 01 2024)"

    def answer(self, command: str) -> str:
        """The real dashboard's answer to ``command`` (a subset; others: "could not understand")."""
        ctrl, low = self.ctrl, command.lower()
        with ctrl.lock:
            ctrl.event(f"dashboard: {command}")
            if command == "PolyscopeVersion":
                return self.polyscope_version()
            if low == "get serial number":
                return ctrl.config.serial_number
            if low == "get robot model":
                return ctrl.config.model
            if low == "is in remote control":
                return "true" if ctrl.config.remote_control else "false"
            if low == "robotmode":
                return f"Robotmode: {RobotMode.NAMES.get(ctrl.safety.robot_mode, 'IDLE')}"
            if low in ("safetystatus", "safetymode"):
                word = "Safetystatus" if low == "safetystatus" else "Safetymode"
                return f"{word}: {SafetyMode.NAMES.get(ctrl.safety.mode, 'FAULT')}"
            if low == "running":
                return f"Program running: {'true' if ctrl.program is not None else 'false'}"
            if low == "programstate":
                name = ctrl.program.name if ctrl.program is not None else "<unnamed>"
                return f"{'PLAYING' if ctrl.program is not None else 'STOPPED'} {name}"
            if low == "stop":
                ctrl.stop_program("dashboard stop")
                return "Stopped"
            if low == "play":
                if ctrl.last_program is None:
                    return "Failed to execute: play"
                ctrl.load_script(*ctrl.last_program)
                return "Starting program" if ctrl.program is not None else "Failed to execute: play"
            if low == "pause":
                return "Failed to execute: pause"
            if low == "power on":
                return "Powering on" if ctrl.safety.power_on() else "Failed to execute: power on"
            if low == "power off":
                ctrl.stop_program("dashboard power off")
                ctrl.safety.power_off()
                return "Powering off"
            if low == "brake release":
                ctrl.safety.brake_release()
                return "Brake releasing"
            if low == "unlock protective stop":
                return ctrl.unlock_protective_stop()
            if low == "close safety popup":
                ctrl.safety.popup_open = False
                return "closing safety popup"
            if low == "close popup":
                return "closing popup"
            if low == "restart safety":
                ctrl.safety.restart()
                return "Restarting safety"
            if low.startswith("popup "):
                return "showing popup"
            if low.startswith("addtolog "):
                return "Added log message"
            if low == "quit":
                return "Disconnected"
            ctrl.event(f"dashboard command not emulated: {command!r}")
            return f"could not understand: '{command}'"
