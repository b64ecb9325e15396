"""The one list of every name a scenario file or the command line may use, and where trees come from.

This module imports nothing heavy (no py_trees, no torch, no simulator), so validating a scenario
file (``pickcell check``) is quick and runs no tree code.  Every other list of these names (the CLI's
choices, the schema's allowed values, ``cell.trees.BUILTIN_TREES``) is derived from here.

Trees (the scenario's ``tree:``) come from three places, tried in this order:

1. the built-ins, :data:`BUILTIN_TREES`: name -> "module:function" of the factory in ``cell.trees``,
   imported only when a tree is built;
2. installed packages' entry points of group ``pickcell.trees`` (:data:`ENTRY_POINT_GROUP`), so a
   package can ship trees: in its ``pyproject.toml``::

       [project.entry-points."pickcell.trees"]
       sort_only_red = "cell.examples.one_class:sort_only_red"

   Listing the names (:func:`installed_trees`) reads the packages' metadata and imports nothing;
   the module is imported when the tree is built;
3. a "module:function" path, which imports a module the scenario names, so it runs that module's
   import-time code.  pickcell does this only when the user allows it: ``--allow-import`` on
   ``pickcell check``, ``run``, ``tree`` and ``eval``, or the environment variable
   ``PICKCELL_ALLOW_IMPORT=1`` (:data:`ALLOW_IMPORT_ENV`; ``--allow-import`` sets it, so worker
   processes inherit the permission).  The module is looked up on ``sys.path``, then in the folder
   of the scenario file that names it and in the working directory (appended to ``sys.path``, after
   the standard library and the installed packages, so a file there cannot shadow them).

A tree factory is a callable ``factory(goal_objects: int | None = None) -> py_trees Behaviour``;
:func:`load_tree_factory` checks the first half of that contract (callable, takes ``goal_objects``),
``cell.trees.build_tree`` the second (what it returns).
"""

from __future__ import annotations

import importlib
import inspect
import os
import sys
from collections.abc import Callable, Iterable
from importlib import metadata
from pathlib import Path
from typing import Any

from cell.errors import UserError, clipped, shown

#: Push policies (``policy:``, ``--policy``): DQN, random pushes, none (lift from the static map).
POLICIES = ("dqn", "random", "none")
#: How a run is judged (``protocol:``).
PROTOCOLS = ("pick-and-sort", "paper-sim", "paper-real")
#: The paper's two experiments, the protocols ``pickcell eval`` runs.
EVAL_PROTOCOLS = ("paper-sim", "paper-real")
#: Affordance models (``perception.affordance:``, ``--affordance``).
AFFORDANCES = ("analytic", "convnet")
#: How Φ's σ aggregates the Gaussian-fit residual, and the fitted Gaussian's shape
#: (``skills.perception.phi.SigmaMode`` and ``GaussianShape``; a test keeps them equal).
SIGMA_MODES = ("rms", "paper")
GAUSSIANS = ("isotropic", "full")
#: Φ variants (``perception.phi.variant``; ``skills.perception.phi``; a test keeps them equal).
PHI_VARIANTS = ("boundary", "paper")
#: Depth-camera models (``cell.camera.sensor``): an ideal pinhole, or a named sensor's noise model.
CAMERA_SENSORS = ("ideal", "kinect_v1", "d415", "d435")
#: Named object sets a line's simulated totes are drawn from (``supply.set``; cell/line/supply.py defines them).
SUPPLY_SETS = ("toy_blocks", "mixed")

#: Built-in tree name -> "module:function" of its factory.
BUILTIN_TREES: dict[str, str] = {
    "static_pick_and_sort": "cell.trees:static_pick_and_sort",
    "active_pick_and_sort": "cell.trees:active_pick_and_sort",
    "paper_sim": "cell.trees:paper_sim",
}
ENTRY_POINT_GROUP = "pickcell.trees"
ALLOW_IMPORT_ENV = "PICKCELL_ALLOW_IMPORT"
HOW_TO_ALLOW = f"pass --allow-import (or set {ALLOW_IMPORT_ENV}=1) to let pickcell import it"

#: Folders to search for a tree module, by the tree string of the scenario files that named them.
_tree_folders: dict[str, list[str]] = {}


def installed_trees() -> dict[str, metadata.EntryPoint]:
    """Trees installed packages declare (entry points of group ``pickcell.trees``), by name; imports
    nothing.  A name of a built-in tree is left out (the built-in wins)."""
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP) if ep.name not in BUILTIN_TREES}


def tree_names() -> list[str]:
    """Every tree a scenario can name without a module path: the built-ins, then the installed ones."""
    return [*BUILTIN_TREES, *sorted(installed_trees())]


def imports_allowed() -> bool:
    """True if the user allowed pickcell to import a module a scenario names (see the module docstring)."""
    return os.environ.get(ALLOW_IMPORT_ENV, "").strip().lower() in ("1", "true", "yes", "on")


def allow_imports() -> None:
    """Allow imports of tree modules for this process and the processes it starts (``--allow-import``)."""
    os.environ[ALLOW_IMPORT_ENV] = "1"


def note_tree_folder(tree: str, folder: str | Path) -> None:
    """Remember that the scenario file in ``folder`` names ``tree``, so that a module beside it is found."""
    folders = _tree_folders.setdefault(tree, [])
    if str(folder) not in folders:
        folders.append(str(folder))


def load_tree_factory(tree: str, search: Iterable[str | Path] = (), allow_import: bool | None = None
                      ) -> Callable[..., Any]:
    """The factory a tree names (built-in, installed, or "module:function"); raises :class:`UserError`,
    one line, saying why it cannot: unknown name, imports not allowed, module not found or failing
    on import, no such attribute, not callable, no ``goal_objects`` parameter.

    Args:
        tree: the scenario's ``tree`` value.
        search: folders to look in for a "module:function" module after ``sys.path`` (besides the
            folders of the scenario files that named it, and the working directory).
        allow_import: whether a "module:function" path may be imported (default :func:`imports_allowed`).
    """
    what = f"tree {shown(tree)}"
    if tree in BUILTIN_TREES:
        factory = _resolve(BUILTIN_TREES[tree], what, ())
    elif (entry := installed_trees().get(tree)) is not None:
        try:
            factory = entry.load()
        except Exception as error:  # an installed package's own code may fail in any way
            raise UserError(f"{what} (installed by {entry.value}): cannot load it "
                            f"({type(error).__name__}: {clipped(str(error))})") from None
    elif ":" in tree:
        if not (imports_allowed() if allow_import is None else allow_import):
            raise UserError(f"{what} names a module to import, which runs its code; {HOW_TO_ALLOW}")
        factory = _resolve(tree, what, [*search, *_tree_folders.get(tree, ()), os.getcwd()])
    else:
        raise UserError(f"unknown {what}; expected one of {', '.join(tree_names())} or 'module:function'")
    if not callable(factory):
        raise UserError(f"{what} is not callable (it is a {type(factory).__name__})")
    if not _takes_goal_objects(factory):
        raise UserError(f"{what}: the factory must take a goal_objects parameter "
                        "(def factory(goal_objects: int | None = None) -> Behaviour)")
    return factory


def _resolve(path: str, what: str, search: Iterable[str | Path]) -> Any:
    """The object "module:attribute" names, the module looked up on ``sys.path`` and then in ``search``
    (the folders stay on ``sys.path``, as a script's folder does, for the module's own later imports)."""
    module_name, _, attribute = path.partition(":")
    if not module_name or not attribute:
        raise UserError(f"{what} is not of the form 'module:function'")
    added = [folder for folder in dict.fromkeys(str(f) for f in search) if folder not in sys.path]
    sys.path.extend(added)  # after the standard library and the installed packages: nothing there is shadowed
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        if error.name is not None and (module_name == error.name or module_name.startswith(error.name + ".")):
            raise UserError(f"{what}: no module {shown(module_name)} (looked in sys.path, the scenario's folder "
                            "and the working directory; put it beside the scenario file, or set PYTHONPATH)"
                            ) from None
        raise UserError(f"{what}: cannot import module {shown(module_name)} "
                        f"(ModuleNotFoundError: {clipped(str(error))})") from None
    except Exception as error:  # the module's own code may fail in any way
        raise UserError(f"{what}: cannot import module {shown(module_name)} "
                        f"({type(error).__name__}: {clipped(str(error))})") from None
    found = getattr(module, attribute, None)
    if found is None:
        raise UserError(f"{what}: module {shown(module_name)} has no {shown(attribute)}")
    return found


def _takes_goal_objects(factory: Callable[..., Any]) -> bool:
    try:
        parameters = inspect.signature(factory).parameters.values()
    except (TypeError, ValueError):  # no signature to read (some builtins): let the call decide
        return True
    return any(p.name == "goal_objects" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
               or p.kind is p.VAR_KEYWORD for p in parameters)
