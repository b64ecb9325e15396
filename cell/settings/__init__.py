"""Settings declared once: kinds of value, declared sections, the reader and the key table.

A file format (the scenario file, a backend's settings) is a tree of frozen dataclasses whose fields
are declared with :func:`setting`, :func:`section`, :func:`items` and :func:`variant`; the reader
(:class:`Node`), the validation, the defaults and the key table (:func:`markdown_table`) all come from
those declarations.
"""

from cell.settings.declare import Declared, Key, declared, items, keys, section, setting, variant
from cell.settings.kinds import (
    REQUIRED,
    FilePath,
    Flag,
    FreeMapping,
    Invalid,
    Kind,
    ListOf,
    Number,
    Numbers,
    OneOf,
    Span,
    Text,
    Whole,
    suggest,
)
from cell.settings.reader import Node
from cell.settings.table import markdown_table

__all__ = ["REQUIRED", "Declared", "FilePath", "Flag", "FreeMapping", "Invalid", "Key", "Kind", "ListOf", "Node",
           "Number", "Numbers", "OneOf", "Span", "Text", "Whole", "declared", "items", "keys", "markdown_table",
           "section", "setting", "suggest", "variant"]
