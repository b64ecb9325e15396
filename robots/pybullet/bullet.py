"""The ``pybullet`` module, imported without its build banner.

PyBullet's C extension prints ``pybullet build time: <date>`` when it is first imported, on every
command and in every process that imports it (the ``ur-emulated`` backend's emulator process too);
pybullet 3.2.7 writes it to standard error, other builds to standard output.  Every module of the
cell takes pybullet from here (``from robots.pybullet.bullet import pb``) so that the banner goes
nowhere: file descriptors 1 and 2 point at the null device during that first import, and C's
output buffers are flushed before they are put back (where the output is a pipe or a file, C
buffers the line and would write it later).  This works whatever ``sys.stdout`` and
``sys.stderr`` are (a terminal, a pipe, pytest's capture, a ``StringIO``): the redirection is of
the descriptors, not of the Python streams.  A descriptor that is not open is left alone.  An
error in the import is raised after the descriptors are back (nothing of it is lost).
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import os
import sys
from collections.abc import Iterator
from types import ModuleType

__all__ = ["import_quietly", "pb", "silenced"]

#: The descriptors silenced during the import: standard output and standard error.
_DESCRIPTORS = (1, 2)


def _flush_all() -> None:
    """Flush Python's standard streams and C's stdio buffers (``fflush(NULL)``), so that what was
    written before the redirection is not sent to the null device and what the import writes is
    not written after it."""
    for stream in (sys.stdout, sys.stderr, sys.__stdout__, sys.__stderr__):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):  # a closed or detached stream
            pass
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):  # no C library to call (an unusual platform)
        pass


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """Descriptors 1 and 2 sent to the null device for the block (what C code prints there: the
    import's banner, V-HACD's progress), C's buffers flushed on the way in and out."""
    saved = {}
    for fd in _DESCRIPTORS:
        try:
            saved[fd] = os.dup(fd)
        except OSError:  # not open: nothing to silence there
            pass
    if not saved:
        yield
        return
    _flush_all()
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(null, fd)
        yield
    finally:
        _flush_all()  # what is still in C's buffer goes to the null device
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(null)


def import_quietly(name: str = "pybullet") -> ModuleType:
    """Import module ``name`` (once per process) with descriptors 1 and 2 sent to the null device
    while it loads, and return it."""
    if name in sys.modules:
        return sys.modules[name]
    with silenced():
        return importlib.import_module(name)


pb = import_quietly()
