"""The key table of a file format, generated from its declared sections (:mod:`cell.settings.declare`).

One row per key: its path, what it means (and who reads it), its default and what is allowed.  The
documentation's key tables are this output (a test keeps them equal).
"""

from __future__ import annotations

from cell.settings.declare import Key, keys
from cell.settings.kinds import REQUIRED


def render_default(key: Key) -> str:
    """The "default" cell of ``key``'s row."""
    meta = key.declared
    if meta.default_doc:
        return meta.default_doc
    value = meta.default
    if value is REQUIRED:
        return "required"
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"`{value}`" if value else '`""`'
    if isinstance(value, tuple) and all(isinstance(v, str) for v in value):
        return "all"
    if isinstance(value, tuple):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def markdown_table(cls: type) -> str:
    """The key table of the format whose top section is ``cls``."""
    rows = ["| key | meaning | default | allowed |", "|---|---|---|---|"]
    for key in keys(cls):
        meta = key.declared
        meaning = meta.doc + (f" (used by {meta.used_by})" if meta.used_by else "")
        meaning += f" (with `{key.only_with}`)" if key.only_with else ""
        allowed = "; ".join(part for part in (meta.kind.allowed(), meta.allowed_doc) if part)
        rows.append(f"| `{key.path}` | {meaning} | {render_default(key)} | {allowed} |")
    return "\n".join(rows)
