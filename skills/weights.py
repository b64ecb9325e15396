"""Safe writing and clear reading of weight, sidecar and checkpoint files.

- Writes are atomic: the bytes go to a temporary file in the destination folder, are flushed and
  ``os.fsync``-ed, then renamed over the destination with :func:`os.replace`, and the folder itself
  is fsync-ed so the rename survives a power cut.  A write interrupted at any point (an exception,
  Ctrl-C, a crash) leaves the previous file as it was.
- Reads use ``torch.load(..., weights_only=True)``: a file that holds arbitrary Python objects is
  refused unread, never executed.
- Before torch sees a file, :func:`describe_non_weights` checks that it is one: an empty or
  truncated file, a Git LFS pointer (what a clone without ``git lfs`` holds instead of the weights),
  a git-annex link whose content is absent, or an HTML page saved by a download get a message that
  says what the file is and how to get the real one.
- What a weight file holds is told by its sidecar (:func:`weight_kind`): a push policy's or an
  affordance ConvNet's; :func:`expect_weights` refuses the other kind by name ("an affordance
  ConvNet's weights, not a push policy's") and anything that is not weights ("not a weight file").
- Every failure is a :class:`WeightsError` naming the file and the reason (the cell reports it as a
  user error: one line, exit status 2).
"""

from __future__ import annotations

import json
import os
import pickle
import re
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

__all__ = [
    "AFFORDANCE_CONVNET",
    "AFFORDANCE_CONVNET_WEIGHTS",
    "PUSH_DQN_WEIGHTS",
    "PUSH_POLICY",
    "WeightsError",
    "atomic_write",
    "describe_non_weights",
    "expect_weights",
    "load_torch",
    "read_json",
    "save_torch",
    "sidecar_path",
    "weight_kind",
    "write_json",
]

#: The committed weights of the cell's models (each with a JSON sidecar of the same name).  Paths
#: only: this module imports torch when it reads or writes, so naming a default costs nothing.
AFFORDANCE_CONVNET_WEIGHTS = Path(__file__).resolve().parent / "perception" / "weights" / "affordance_convnet.pt"
PUSH_DQN_WEIGHTS = Path(__file__).resolve().parent / "policy" / "weights" / "push_dqn.pt"

#: The kinds of weight file the cell loads, as messages name them.
PUSH_POLICY, AFFORDANCE_CONVNET = "a push policy", "an affordance ConvNet"

#: The first line of a Git LFS pointer file.
LFS_POINTER_PREFIX = b"version https://git-lfs.github.com/spec/"
#: How many leading bytes are read to recognise a file.
_HEAD_BYTES = 1024
#: A pointer or link stub is a few hundred bytes; real weights are far larger.
_STUB_MAX_BYTES = 1024


class WeightsError(RuntimeError):
    """A weight, sidecar or checkpoint file is missing, unreadable, not weights, or does not fit.

    Attributes:
        path: the file.
        reason: why, without the path (the message is ``"{path}: {reason}"``).
    """

    def __init__(self, path: str | os.PathLike, reason: str) -> None:
        super().__init__(f"{os.fspath(path)}: {reason}")
        self.path = Path(path)
        self.reason = reason


def atomic_write(path: str | os.PathLike, write: Callable[[IO[bytes]], None]) -> None:
    """Call ``write(file)`` on a temporary file beside ``path``, then move it to ``path`` in one step.

    If ``write`` raises (or the process is interrupted), ``path`` keeps its previous content and
    the temporary file is removed.
    """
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
    _fsync_directory(path.parent)


def save_torch(path: str | os.PathLike, obj: Any) -> None:
    """``torch.save(obj)`` to ``path`` atomically (see :func:`atomic_write`)."""
    import torch

    atomic_write(path, lambda f: torch.save(obj, f))


def load_torch(path: str | os.PathLike, what: str) -> Any:
    """``torch.load(path, map_location="cpu", weights_only=True)`` of a checked file.

    Args:
        path: the file.
        what: the kind of file for messages, e.g. "Q-network weight" ("... weight file not found").

    Raises:
        WeightsError: the file is missing, is not a PyTorch file (see :func:`describe_non_weights`),
            holds Python objects other than tensors and containers, or torch cannot read it.
    """
    path = Path(path)
    if not path.is_file() and not path.is_symlink():
        raise WeightsError(path, f"{what} file not found")
    problem = describe_non_weights(path)
    if problem is not None:
        raise WeightsError(path, f"not a readable {what} file: {problem}")
    import torch

    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        raise WeightsError(path, f"not a readable {what} file: {_refusal(exc)}") from exc
    except Exception as exc:  # torch raises many types (zip, runtime, EOF) for damaged files
        raise WeightsError(path, f"not a readable {what} file ({type(exc).__name__}: {_first_line(exc)})") from exc


def describe_non_weights(path: str | os.PathLike) -> str | None:
    """What ``path`` is when it is clearly not a PyTorch file, with how to get the real one; None
    when it looks like one (a complete zip archive, as ``torch.save`` writes, or a legacy pickle)."""
    path = Path(path)
    if path.is_symlink() and not path.exists():
        target = os.readlink(path)
        if "annex/objects" in target:
            return (f"it is a git-annex link whose content is not in this clone; fetch it with "
                    f"`git annex get {path.name}` in the repository")
        return f"it is a broken symbolic link to {target}"
    size = path.stat().st_size
    if size == 0:
        return ("the file is empty (0 bytes): a download or checkout did not finish; fetch it again "
                "(`git lfs pull` where the repository keeps weights in Git LFS)")
    with path.open("rb") as f:
        head = f.read(_HEAD_BYTES)
    if head.startswith(LFS_POINTER_PREFIX):
        real = re.search(rb"^size (\d+)", head, re.MULTILINE)
        real_size = f" to a {int(real.group(1)):,}-byte file" if real else ""
        return (f"it is a Git LFS pointer{real_size} ({size} bytes), not the weights: this clone was made "
                "without Git LFS; run `git lfs install && git lfs pull` in the repository")
    if size <= _STUB_MAX_BYTES and b"annex/objects/" in head:
        return (f"it is a git-annex pointer ({size} bytes), not the weights; fetch the content with "
                f"`git annex get {path.name}` in the repository")
    start = head.lstrip().lower()
    if start.startswith((b"<!doctype html", b"<html", b"<?xml", b"<head", b"<body")):
        return (f"it is an HTML page ({size:,} bytes), not weights: a download saved a web page (a login, "
                "an error or a file viewer) instead of the file; download the raw file again")
    if head.startswith(b"PK\x03\x04"):
        if not zipfile.is_zipfile(path):
            return (f"it is truncated or damaged ({size:,} bytes, a zip archive without its directory at the "
                    "end): the download or copy stopped early; fetch the file again")
        return None
    if head[:1] == b"\x80":  # a pickle, as torch's legacy format starts; torch.load judges it
        return None
    shown = head[:24].decode("ascii", "backslashreplace")
    return f"it is not a PyTorch file ({size:,} bytes starting with {shown!r})"


def sidecar_path(weights_path: str | os.PathLike) -> Path:
    """The JSON sidecar of a weight file: same name, ``.json`` suffix (how the weights were trained,
    and the network's architecture)."""
    return Path(weights_path).with_suffix(".json")


def weight_kind(path: str | os.PathLike) -> str:
    """What the weight file ``path`` holds: :data:`PUSH_POLICY` or :data:`AFFORDANCE_CONVNET`, as its
    sidecar says (a ConvNet's names its ``network``, a push policy's gives its ``architecture``).

    Raises:
        WeightsError: the file is missing, not weights ("not a weight file": not a PyTorch file, or
            an LFS pointer, an HTML page, ... with how to get the real one), or has no sidecar
            saying what it is.
    """
    path = Path(path)
    if not path.is_file() and not path.is_symlink():
        raise WeightsError(path, "weight file not found")
    problem = describe_non_weights(path)
    if problem is not None:
        raise WeightsError(path, f"not a weight file: {problem}")
    sidecar = sidecar_path(path)
    if not sidecar.is_file():
        raise WeightsError(path, f"no sidecar {sidecar.name} beside it (pickcell's weight files come with one "
                                 "saying what they are)")
    data = read_json(sidecar, "weight sidecar")
    if data.get("network") == "AffordanceConvNet":
        return AFFORDANCE_CONVNET
    if isinstance(data.get("architecture"), dict) and "in_channels" in data["architecture"]:
        return PUSH_POLICY
    raise WeightsError(path, f"not a weight file of the cell's: its sidecar {sidecar.name} names neither a push "
                             "policy nor an affordance ConvNet")


def expect_weights(path: str | os.PathLike, kind: str) -> Path:
    """``path`` as a :class:`~pathlib.Path` when it holds weights of ``kind``; WeightsError otherwise
    ("an affordance ConvNet's weights, not a push policy's")."""
    found = weight_kind(path)
    if found != kind:
        raise WeightsError(path, f"{found}'s weights, not {kind}'s")
    return Path(path)


def write_json(path: str | os.PathLike, data: dict) -> None:
    """Write ``data`` as indented JSON, atomically."""
    text = json.dumps(data, indent=2, sort_keys=True) + "\n"
    atomic_write(path, lambda f: f.write(text.encode("utf-8")))


def read_json(path: str | os.PathLike, what: str) -> dict:
    """Read a JSON object; ``what`` names the kind of file in errors.

    Raises:
        WeightsError: the file is missing, not JSON (an LFS pointer is named as one), or not an object.
    """
    path = Path(path)
    if not path.is_file():
        raise WeightsError(path, f"{what} file not found")
    try:
        text = path.read_text(encoding="utf-8")
        if text.encode("utf-8").startswith(LFS_POINTER_PREFIX):
            raise WeightsError(path, f"not a readable {what} file: {describe_non_weights(path)}")
        data = json.loads(text)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise WeightsError(path, f"not a readable {what} file ({exc})") from exc
    if not isinstance(data, dict):
        raise WeightsError(path, f"{what} file must hold a JSON object, not {type(data).__name__}")
    return data


def _fsync_directory(directory: Path) -> None:
    """Flush a folder's entries (the rename) to disk; a no-op where folders cannot be opened."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems refuse fsync on folders; the rename itself is still atomic
    finally:
        os.close(fd)


def _refusal(exc: pickle.UnpicklingError) -> str:
    """Why ``weights_only`` loading refused a file, without torch's advice to turn the check off."""
    found = re.search(r"(?:unsupported|Unsupported global:) GLOBAL ([\w.]+)", str(exc))
    what = f" (such as {found.group(1)})" if found else ""
    return (f"it holds Python objects{what}, not only tensors; weight files never need them, so it is "
            "refused unread: it is not a pickcell weight file, or it is damaged")


def _first_line(exc: BaseException) -> str:
    """The first line of an exception's message (torch's are long), never advice to disable checks."""
    lines = str(exc).strip().splitlines()
    line = lines[0] if lines else repr(exc)
    return "refused by weights-only loading" if "weights_only" in line else line[:300]
