"""``pickcell reference``: print the reference for tree authors (generated from the code), or rewrite
its page."""

from __future__ import annotations

import argparse

from cell.reference import README, readme_with_reference, reference


def reference_command(args: argparse.Namespace) -> int:
    """``pickcell reference [--write-readme]``: print the reference, or rewrite README.md's section."""
    if getattr(args, "write_readme", False):
        README.write_text(readme_with_reference(README.read_text(encoding="utf-8")), encoding="utf-8")
        print(f"wrote the tree reference of {README}")
    else:
        print(reference(), end="")
    return 0
