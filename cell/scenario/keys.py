"""The scenario file's key table, generated from the declarations (``cell.scenario.sections``).

::

    python -m cell.scenario.keys --markdown        # print the table
    python -m cell.scenario.keys --write-docs      # replace the table in docs/scenarios.md

A test checks that the page's table is the generated one.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from cell.generated import replace_section
from cell.scenario.sections import ScenarioFile
from cell.settings import markdown_table

#: The page that shows the table, and the markers around it.
PAGE = Path(__file__).resolve().parents[2] / "docs" / "scenarios.md"
TABLE_START = ("<!-- key table: generated from cell/scenario/sections.py by `python -m cell.scenario.keys --write-docs`"
               " -->")
TABLE_END = "<!-- end of the key table -->"


def key_table() -> str:
    """The scenario file's key table (Markdown), one row per key."""
    return markdown_table(ScenarioFile)


def page_with_table(text: str) -> str:
    """``text`` (the page) with the part between the table markers replaced by :func:`key_table`."""
    return replace_section(text, TABLE_START, TABLE_END, f"\n{key_table()}\n")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cell.scenario.keys --markdown | --write-docs``."""
    args = list(sys.argv[1:] if argv is None else argv)
    if args == ["--markdown"]:
        print(key_table())
        return 0
    if args == ["--write-docs"]:
        PAGE.write_text(page_with_table(PAGE.read_text(encoding="utf-8")), encoding="utf-8")
        print(f"wrote the key table into {PAGE}")
        return 0
    print("usage: python -m cell.scenario.keys --markdown | --write-docs", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
