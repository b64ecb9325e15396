"""The emulator in a child Python process, driven from this one (tests, benchmarks, the ``ur-emulated`` backend).

``ur-rtde`` holds the interpreter lock while it waits for the controller, so the client and the
emulator cannot share a process (``robots.ur.emulator.emulator``): :class:`EmulatorProcess` starts
``python -m robots.ur.emulator.child`` and forwards the emulator's fault-injection and world calls
to it.
"""

from __future__ import annotations

import json
import logging
import os
import select
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from robots.ur.emulator.controller import ControllerConfig
from robots.ur.emulator.emulator import EmulatorPorts, check_loopback_host
from robots.ur.emulator.wire import REMOTE_CALLS, blobs_in

__all__ = ["EmulatorProcess"]


class EmulatorProcess:
    """:class:`URControllerEmulator` in a child Python process, with its fault-injection API forwarded.

    Calls travel as JSON lines (answers with raw byte blobs, ``robots.ur.emulator.wire``) over the
    child's stdin/stdout; each waits at most ``timeout`` seconds
    (TimeoutError otherwise).  The child's log goes to this process's stderr.

    Args:
        host, ports, config, q0: as for :class:`URControllerEmulator`.
        world: "module:callable" building the world in the child (default JointSpaceWorld at ``q0``).
        world_args: JSON-able keyword arguments of that callable.
        log_level: the child's logging level.
    """

    def __init__(self, host: str, ports: EmulatorPorts | None = None, config: ControllerConfig | None = None,
                 world: str | None = None, q0: np.ndarray | None = None,
                 log_level: int = logging.WARNING, timeout: float = 10.0, world_args: dict | None = None) -> None:
        check_loopback_host(host)
        self.host, self.timeout = host, timeout
        spec = {"host": host, "ports": asdict(ports or EmulatorPorts()), "config": asdict(config or ControllerConfig()),
                "q0": None if q0 is None else [float(v) for v in q0], "world": world, "log_level": log_level,
                "world_args": world_args}
        env = dict(os.environ)
        root = str(Path(__file__).resolve().parents[3])  # the checkout that holds this robots package
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        self._lock = threading.Lock()
        self._buffer = bytearray()
        self._proc: subprocess.Popen | None = subprocess.Popen(
            [sys.executable, "-m", "robots.ur.emulator.child", json.dumps(spec)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, cwd=root)
        try:
            self.addresses = self._reply("start")
        except BaseException:
            self._kill()
            raise

    def _read(self, what: str, deadline: float) -> None:
        """Append one read of the child's stdout to the buffer (waiting at most until ``deadline``)."""
        assert self._proc is not None and self._proc.stdout is not None
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError(f"emulator on {self.host}: no answer to {what} within {self.timeout:g} s")
        ready, _, _ = select.select([self._proc.stdout.fileno()], [], [], left)
        if ready:
            chunk = os.read(self._proc.stdout.fileno(), 1 << 20)
            if not chunk:
                raise RuntimeError(f"emulator on {self.host} exited (code {self._proc.poll()}) during {what}")
            self._buffer += chunk

    def _reply(self, what: str) -> Any:
        deadline = time.monotonic() + self.timeout
        scanned = 0
        while (end := self._buffer.find(b"\n", scanned)) < 0:
            scanned = len(self._buffer)
            self._read(what, deadline)
        status, value, sizes = json.loads(self._buffer[:end])
        del self._buffer[:end + 1]
        while len(self._buffer) < sum(sizes):
            self._read(what, deadline)
        blobs = []
        for size in sizes:
            blobs.append(bytes(self._buffer[:size]))
            del self._buffer[:size]
        if status != "ok":
            raise RuntimeError(f"emulator on {self.host}: {what}: {value}")
        return blobs_in(value, blobs)

    def call(self, method: str, *args: Any) -> Any:
        """Call ``URControllerEmulator.method(*args)`` in the child and return its (JSON) result."""
        with self._lock:
            if self._proc is None or self._proc.poll() is not None:
                raise RuntimeError(f"emulator on {self.host} is not running")
            assert self._proc.stdin is not None
            self._proc.stdin.write((json.dumps([method, list(args)]) + "\n").encode())
            self._proc.stdin.flush()
            return self._reply(method)

    def __getattr__(self, name: str) -> Callable[..., Any]:
        if name.startswith("_") or name not in REMOTE_CALLS:
            raise AttributeError(name)
        return lambda *args: self.call(name, *args)

    def close(self) -> None:
        """Stop the child (its servers and threads) and wait for it; safe to call twice."""
        if self._proc is None:
            return
        try:
            if self._proc.poll() is None:
                with self._lock:
                    assert self._proc.stdin is not None
                    self._proc.stdin.write(b'["close", []]\n')
                    self._proc.stdin.flush()
                    self._reply("close")
                self._proc.wait(5.0)
        except (OSError, TimeoutError, RuntimeError, subprocess.TimeoutExpired):
            pass
        finally:
            self._kill()

    def _kill(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(2.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(2.0)
        for stream in (proc.stdin, proc.stdout):
            if stream is not None:
                stream.close()

    def __enter__(self) -> EmulatorProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
