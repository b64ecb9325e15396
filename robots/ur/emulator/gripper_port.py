"""The emulated Robotiq gripper's URCap socket (63352): ``SET``/``GET`` text commands on the gripper model."""

from __future__ import annotations

import socket
import threading

from robots.ur.emulator.controller import Controller
from robots.ur.emulator.tcp import recv_lines

__all__ = ["GripperHandler"]


class GripperHandler:
    """The Robotiq URCap socket (63352).

    ``SET NAME value [NAME value ...]`` -> ``ack``; ``GET NAME`` -> ``NAME value``; anything else -> ``?``.
    """

    def __init__(self, ctrl: Controller) -> None:
        self.ctrl = ctrl

    def __call__(self, sock: socket.socket, stop: threading.Event) -> None:
        for line in recv_lines(sock, stop):
            if line.strip():
                sock.sendall((self.answer(line.strip()) + "\n").encode())

    def answer(self, command: str) -> str:
        words = command.split()
        gripper = self.ctrl.world.gripper
        with self.ctrl.lock:
            try:
                if words[0] == "GET" and len(words) == 2:
                    return f"{words[1]} {gripper.get(words[1])}"
                if words[0] == "SET" and len(words) >= 3 and len(words) % 2 == 1:
                    for name, value in zip(words[1::2], words[2::2], strict=False):
                        gripper.set(name, int(value))
                    return "ack"
            except ValueError as exc:
                self.ctrl.error(f"gripper: {command!r}: {exc}")
                return "?"
            self.ctrl.error(f"gripper: command not understood: {command!r}")
            return "?"
