"""The child process of :class:`~robots.ur.emulator.process.EmulatorProcess`: an emulator answering its parent.

Usage: ``python -m robots.ur.emulator.child SPEC`` (SPEC: JSON, see :func:`serve_rpc`).
"""

from __future__ import annotations

import importlib
import json
import logging
import sys
from typing import Any

import numpy as np

from robots.ur.emulator.controller import ControllerConfig
from robots.ur.emulator.emulator import EmulatorPorts, URControllerEmulator
from robots.ur.emulator.wire import REMOTE_CALLS, answer_chunks

__all__ = ["serve_rpc"]


def serve_rpc(spec: dict[str, Any], stdin: Any, stdout: Any) -> int:
    """Run an emulator from ``spec`` and answer JSON-line calls on ``stdin`` until ``close`` or EOF.

    ``spec``: host, ports (dict), config (dict), q0 (list or null), world ("module:callable" or null,
    called in this process with the keyword arguments ``world_args``, a dict or null).  Requests and
    answers as ``robots.ur.emulator.wire`` says; ``stdin`` and ``stdout`` are binary streams.  The
    first answer reports the start.
    """

    def send(status: str, value: Any) -> None:
        for chunk in answer_chunks(status, value):
            stdout.write(chunk)
        stdout.flush()

    try:
        world = None
        if spec.get("world"):
            module, _, attr = spec["world"].partition(":")
            world = getattr(importlib.import_module(module), attr)(**(spec.get("world_args") or {}))
        config = dict(spec.get("config") or {})
        if "version" in config:
            config["version"] = tuple(config["version"])
        q0 = spec.get("q0")
        emu = URControllerEmulator(spec["host"], EmulatorPorts(**(spec.get("ports") or {})), ControllerConfig(**config),
                                   world, None if q0 is None else np.asarray(q0, float))
    except (OSError, ValueError, TypeError, ImportError, AttributeError) as exc:
        send("err", str(exc))
        return 2
    send("ok", emu.addresses())
    try:
        for line in stdin:
            method, args = json.loads(line)
            if method == "close":
                break
            if method not in REMOTE_CALLS:
                send("err", f"unknown emulator call {method!r}")
                continue
            try:
                send("ok", getattr(emu, method)(*args))
            except Exception as exc:  # noqa: BLE001 - every failure goes back to the caller
                send("err", f"{type(exc).__name__}: {exc}")
    finally:
        emu.close()
    send("ok", None)
    return 0


def main() -> int:
    spec = json.loads(sys.argv[1])
    logging.basicConfig(level=spec.get("log_level", logging.WARNING), stream=sys.stderr,
                        format=f"emulator[{spec.get('host')}] %(levelname)s %(message)s")
    return serve_rpc(spec, sys.stdin.buffer, sys.stdout.buffer)


if __name__ == "__main__":
    raise SystemExit(main())
