"""How an emulator in a child process and its parent talk: JSON lines, with raw byte blobs after them.

Each request is ``[method, args]`` (one JSON line, ``method`` one of :data:`REMOTE_CALLS`); each
answer a JSON line ``["ok", result, sizes]`` or ``["err", message, []]`` followed by ``sizes`` raw
byte blobs: a ``bytes`` value in a result (a camera frame) travels raw, as ``{"$blob": i}`` in the
JSON, never as base64 text -- decoding megabytes of text would hold the caller's interpreter lock
for milliseconds, longer than a control period.  The child is ``robots.ur.emulator.child``, the
parent's side :class:`~robots.ur.emulator.process.EmulatorProcess`.
"""

from __future__ import annotations

import json
from typing import Any

__all__ = ["REMOTE_CALLS", "answer_chunks", "blobs_in", "blobs_out"]


def answer_chunks(status: str, value: Any) -> list[bytes]:
    """One answer, to be written in order: its JSON line (``status`` "ok" or "err"), then the blobs
    of ``value`` (written as they are: a frame is not copied)."""
    blobs: list[bytes] = []
    header = json.dumps([status, blobs_out(value, blobs), [len(b) for b in blobs]]) + "\n"
    return [header.encode(), *blobs]


def blobs_out(value: Any, blobs: list[bytes]) -> Any:
    """``value`` with every ``bytes`` inside replaced by ``{"$blob": i}`` (the bytes appended to ``blobs``)."""
    if isinstance(value, bytes | bytearray | memoryview):
        blobs.append(bytes(value))
        return {"$blob": len(blobs) - 1}
    if isinstance(value, dict):
        return {k: blobs_out(v, blobs) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [blobs_out(v, blobs) for v in value]
    return value


def blobs_in(value: Any, blobs: list[bytes]) -> Any:
    """The inverse of :func:`blobs_out`."""
    if isinstance(value, dict):
        if set(value) == {"$blob"}:
            return blobs[value["$blob"]]
        return {k: blobs_in(v, blobs) for k, v in value.items()}
    if isinstance(value, list):
        return [blobs_in(v, blobs) for v in value]
    return value


#: The :class:`~robots.ur.emulator.emulator.URControllerEmulator` methods a parent process may call.
REMOTE_CALLS = frozenset({
    "protective_stop", "emergency_stop", "release_emergency_stop", "drop_connections", "restore_connections", "stall",
    "set_object_under_cup", "set_rod_obstacle", "set_gripper_object", "state", "reset_servo_stats", "world_call",
})
