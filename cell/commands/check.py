"""``pickcell check``: validate scenario files."""

from __future__ import annotations

import argparse
import sys

from cell import registry
from cell.errors import ScenarioError, UserError
from cell.scenario import load_scenario

EXIT_USER_ERROR = 2


def check_command(args: argparse.Namespace) -> int:
    """Validate every scenario file: ``ok  PATH`` on stdout, or each problem on stderr; 0 if all are valid.

    A file's tree is built too, unless it is a built-in (so a factory that fails, returns something
    else or lacks ``goal_objects`` is caught here); a "module:function" tree only with ``--allow-import``
    (without it the file is refused, and nothing is imported)."""
    status = 0
    for path in args.scenarios:
        try:
            scenario = load_scenario(path)
            if scenario.tree not in registry.BUILTIN_TREES:
                from cell.trees import build_tree  # only then: checking a file runs no tree code

                build_tree(scenario.tree, search=(scenario.folder,))
        except ScenarioError as error:
            print(error, file=sys.stderr)
            status = EXIT_USER_ERROR
        except UserError as error:
            print(f"{path}: {error}", file=sys.stderr)
            status = EXIT_USER_ERROR
        else:
            print(f"ok  {path}")
    return status
