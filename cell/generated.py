"""Documentation sections generated from the code (the scenario key table, the tree reference).

A generated section sits between two marker lines of its page (``docs/``); :func:`replace_section`
puts a new body there, and the tests compare the page with what the code generates now.
"""

from __future__ import annotations


def replace_section(text: str, start: str, end: str, body: str) -> str:
    """``text`` with what lies between the markers ``start`` and ``end`` replaced by ``body``;
    ValueError if either marker is missing."""
    head, found_start, rest = text.partition(start)
    _, found_end, tail = rest.partition(end)
    if not found_start or not found_end:
        raise ValueError(f"the page has no {start!r} ... {end!r} markers")
    return f"{head}{start}{body}{end}{tail}"
