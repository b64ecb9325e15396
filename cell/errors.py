"""Errors a user can cause and fix: a bad scenario file, an unreachable target, missing weights."""

from __future__ import annotations


class UserError(Exception):
    """A problem with the user's input, not a bug: the CLI prints the message (which names the file,
    key or value and the reason) to stderr without a traceback and exits with status 2."""
