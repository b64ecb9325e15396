"""``pickcell reference``: print the reference for tree authors (generated from the code), or rewrite
its documentation page."""

from __future__ import annotations

import argparse

import cell.reference as pages


def reference_command(args: argparse.Namespace) -> int:
    """``pickcell reference [--write-docs]``: print the reference, or rewrite it into docs/tree-reference.md."""
    if getattr(args, "write_docs", False):
        page = pages.PAGE
        page.write_text(pages.page_with_reference(page.read_text(encoding="utf-8")), encoding="utf-8")
        print(f"wrote the tree reference into {page}")
    else:
        print(pages.reference(), end="")
    return 0
