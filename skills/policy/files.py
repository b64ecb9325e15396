"""Safe writing and clear reading of the policy's files (weights, sidecars, checkpoints).

Writes go to a temporary file in the destination folder, are flushed to disk, then renamed over
the destination with :func:`os.replace`, so an interrupted write leaves the previous file intact.
Reads use ``torch.load(..., weights_only=True)`` and turn every failure into a
:class:`PolicyFileError` naming the file and the reason.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import torch

__all__ = ["PolicyFileError", "atomic_write", "load_torch_file", "read_json", "write_json"]


class PolicyFileError(RuntimeError):
    """A weight, sidecar or checkpoint file is missing, unreadable or does not fit."""

    def __init__(self, path: str | os.PathLike, reason: str) -> None:
        super().__init__(f"{os.fspath(path)}: {reason}")
        self.path = Path(path)
        self.reason = reason


def atomic_write(path: str | os.PathLike, write: Callable[[IO[bytes]], None]) -> None:
    """Call ``write(file)`` on a temporary file, then move it to ``path`` in one step."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp_name, 0o644)  # mkstemp makes it private; weights and checkpoints are ordinary files
        os.replace(tmp_name, path)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise


def load_torch_file(path: str | os.PathLike, what: str) -> Any:
    """``torch.load(path, weights_only=True)``; ``what`` names the kind of file in errors."""
    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(path, f"{what} file not found")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for truncated or foreign files
        raise PolicyFileError(path, f"not a readable {what} file ({type(exc).__name__}: {exc})") from exc


def write_json(path: str | os.PathLike, data: dict) -> None:
    """Write ``data`` as indented JSON, atomically."""
    text = json.dumps(data, indent=2, sort_keys=True) + "\n"
    atomic_write(path, lambda f: f.write(text.encode("utf-8")))


def read_json(path: str | os.PathLike, what: str) -> dict:
    """Read a JSON object; ``what`` names the kind of file in errors."""
    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(path, f"{what} file not found")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PolicyFileError(path, f"not a readable {what} file ({exc})") from exc
    if not isinstance(data, dict):
        raise PolicyFileError(path, f"{what} file must hold a JSON object, not {type(data).__name__}")
    return data
