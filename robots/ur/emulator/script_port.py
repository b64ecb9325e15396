"""The emulated controller's script ports (30003 realtime, 30002 secondary): URScript programs in."""

from __future__ import annotations

import socket
import threading

from robots.ur.emulator.controller import Controller
from robots.ur.emulator.tcp import recv_lines

__all__ = ["ScriptHandler"]


class ScriptHandler:
    """A script port (30003 realtime, 30002 secondary): URScript text in, programs started.

    A program is complete at the first unindented ``end`` line after its ``def name():`` line; the
    controller then replaces any running program with it (as a real controller does).
    """

    def __init__(self, ctrl: Controller, port_name: str) -> None:
        self.ctrl, self.port_name = ctrl, port_name

    def __call__(self, sock: socket.socket, stop: threading.Event) -> None:
        program: list[str] = []
        for line in recv_lines(sock, stop):
            if not program and not line.startswith("def "):
                if line.strip():
                    with self.ctrl.lock:
                        self.ctrl.error(f"{self.port_name}: URScript outside a program is not emulated: {line[:80]!r}")
                continue
            program.append(line)
            if line.rstrip() == "end":
                with self.ctrl.lock:
                    self.ctrl.load_script("\n".join(program) + "\n", self.port_name)
                program = []
