"""Where pickcell keeps what it computes once per machine: generated meshes, convex decompositions.

The folder is ``$PICKCELL_CACHE`` if set, else ``$XDG_CACHE_HOME/pickcell``, else
``~/.cache/pickcell``.  Every file in it is named by what it was computed from (a content hash, a
generator version), so a stale file is never read, and deleting the folder only costs the time to
compute it again.  Files are written to a temporary name and renamed, so that two processes filling
the cache at once (parallel evaluation workers) never read half a file.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

#: The environment variable that moves the cache.
CACHE_VARIABLE = "PICKCELL_CACHE"


def cache_dir() -> Path:
    """The cache folder (not created here)."""
    if override := os.environ.get(CACHE_VARIABLE):
        return Path(override).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base).expanduser() / "pickcell"


def cache_path(*parts: str) -> Path:
    """A path inside the cache folder, its parent folder created."""
    path = cache_dir().joinpath(*parts)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def write_atomically(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def content_hash(*chunks: bytes) -> str:
    """A hex SHA-256 of ``chunks`` (each length-prefixed, so that no two lists of chunks collide)."""
    digest = hashlib.sha256()
    for chunk in chunks:
        digest.update(len(chunk).to_bytes(8, "little"))
        digest.update(chunk)
    return digest.hexdigest()
