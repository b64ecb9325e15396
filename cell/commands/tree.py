"""``pickcell tree``: print or render the behaviour tree a scenario builds."""

from __future__ import annotations

import argparse
from pathlib import Path

from cell.errors import UserError
from cell.report import render_tree_png
from cell.scenario import load_scenario
from cell.trees import build_tree, render_tree


def tree_command(args: argparse.Namespace) -> int:
    """``pickcell tree SCENARIO --format ascii|dot|png [--output FILE]``."""
    scenario = load_scenario(args.scenario)
    root = build_tree(scenario.tree, scenario.protocol, search=(scenario.folder,))
    if args.format == "png":
        target = Path(args.output or f"{Path(args.scenario).stem}_tree.png")
        written = render_tree_png(root, target.parent, target.stem)
        if written is None:
            raise UserError("pickcell tree --format png needs Graphviz's `dot` (apt-get install graphviz)")
        print(written)
        return 0
    text = render_tree(root, args.format)
    if args.output:
        Path(args.output).write_text(text + "\n")
    else:
        print(text)
    return 0
