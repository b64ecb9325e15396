"""The report folder of a run: ``report.json``, the Φ plot, the tree picture, and the run in words.

The per-decision overlays and the animation are written while the run goes (:mod:`cell.recording`).
The words (the tree and its policy, the verdict, the clock) are shared by the summary ``pickcell
run`` prints, the Φ plot and the animation's last frame.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from behaviours.pushing import ChoosePush


def write_json(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(data, indent=2, default=_jsonable) + "\n")
    return path


def _jsonable(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def tree_pushes(root) -> bool:
    """Whether the tree under ``root`` can push: it holds a push behaviour
    (:class:`behaviours.pushing.ChoosePush`).  A tree without one never asks its push policy."""
    return any(isinstance(node, ChoosePush) for node in root.iterate())


def tree_and_policy(report: dict) -> str:
    """The run's tree and its push policy in words, from the report's ``tree``, ``tree_pushes`` and
    ``policy``: "tree active_pick_and_sort, policy dqn", "tree static_pick_and_sort, no pushes
    (policy dqn unused)", "tree active_pick_and_sort, no push policy"."""
    tree, policy = report["tree"], report["policy"]
    if not report.get("tree_pushes", True):
        return f"tree {tree}, no pushes" + ("" if policy == "none" else f" (policy {policy} unused)")
    return f"tree {tree}, " + ("no push policy" if policy == "none" else f"policy {policy}")


def verdict(report: dict) -> str:
    """The run's outcome in one line: "success: goal reached, every object (6 placed in a bin)" or
    "stopped: <the stop reason>"."""
    if not report["success"]:
        return f"stopped: {report['stop_reason']}"
    done = [f"{n} {what}" for n, what in ((report["objects_picked"], "placed in a bin"),
                                          (report["objects_removed"], "removed")) if n]
    return f"success: goal reached, {report['goal']} ({', '.join(done) or 'nothing to do'})"


def run_times(report: dict) -> str:
    """How long the run took on its clock and in the tree's ticks: "simulated 26.8 s, wall 13.6 s",
    or on a robot "robot clock (wall time) 31.2 s, 30.9 s of it in the tree's ticks"."""
    seconds, ticking = report.get("clock_seconds", report.get("sim_seconds")), report["wall_seconds"]
    if report.get("clock", "simulated") == "simulated":
        return f"simulated {seconds:.1f} s, wall {ticking:.1f} s"
    return f"robot clock (wall time) {seconds:.1f} s, {ticking:.1f} s of it in the tree's ticks"


#: What the tree did after judging a map, as the Φ plot marks it: (matplotlib marker, colour).
OUTCOME_MARKS: dict[str, tuple[str, str]] = {
    "push": (">", "tab:orange"),
    "lift succeeded": ("o", "tab:green"),
    "lift failed": ("X", "tab:red"),
    "finger lift succeeded": ("D", "tab:green"),
    "finger lift failed": ("D", "tab:red"),
    "lift interrupted": ("o", "tab:gray"),
    "removed": ("s", "tab:purple"),
    "no operation": (".", "tab:gray"),
}


def map_outcomes(events: Sequence[dict]) -> list[str]:
    """For every evaluated map (``phi`` event), what the tree did next (a key of
    :data:`OUTCOME_MARKS`): the following ``push``, ``removed`` or lift (``lift_attempt``, by the
    cup or the fingers, then the last ``lift_succeeded`` or ``lift_failed`` before the next map: a
    lift that held the object but failed in the carry is a failed lift); "no operation" when the
    next event of note is another map or the end of the run, "lift interrupted" for a lift without
    an outcome."""
    outcomes: list[str] = []
    lifting: str | None = None  # "lift" or "finger lift" once the latest map was followed by a lift
    for event in events:
        name = event["event"]
        if name == "phi":
            outcomes.append("no operation")
            lifting = None
        elif not outcomes:
            continue
        elif lifting is None and outcomes[-1] == "no operation" and name in ("push", "removed"):
            outcomes[-1] = name
        elif lifting is None and outcomes[-1] == "no operation" and name == "lift_attempt":
            lifting = "finger lift" if event.get("mode") == "fingers" else "lift"
            outcomes[-1] = "lift interrupted"  # until its outcome comes
        elif lifting is not None and name in ("lift_succeeded", "lift_failed"):
            outcomes[-1] = f"{lifting} {name.removeprefix('lift_')}"
    return outcomes


def plot_phi(path: Path, series: dict[str, Sequence[float]], threshold: float, title: str = "",
             outcomes: Sequence[str] | None = None) -> Path:
    """Write :func:`phi_figure` to ``path`` (PNG) and return it."""
    import matplotlib.pyplot as plt

    fig = phi_figure(series, threshold, title, outcomes)
    fig.savefig(path)
    plt.close(fig)
    return path


def phi_figure(series: dict[str, Sequence[float]], threshold: float, title: str = "",
               outcomes: Sequence[str] | None = None):
    """Φ over operations, one line per series, with the threshold line (the paper's figure), as a
    matplotlib figure (Agg).

    ``outcomes``: for a single series, what the tree did after each map (:func:`map_outcomes`):
    each point is marked by it (:data:`OUTCOME_MARKS`; a scatter whose ``gid`` is the outcome),
    with a legend entry per outcome shown.  The operation axis has whole-number ticks."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    if outcomes is not None and (len(series) != 1 or len(outcomes) != len(next(iter(series.values())))):
        raise ValueError("outcomes mark the points of one series, one outcome per point")
    fig, ax = plt.subplots(figsize=(8.0, 3.6), dpi=100)
    for name, values in series.items():
        x = np.arange(1, len(values) + 1)
        if outcomes is None:
            ax.plot(x, values, marker="o", markersize=3, linewidth=1.5, label=name)
            continue
        ax.plot(x, values, color="tab:blue", linewidth=1.2, label=name, zorder=1)
        for outcome, (marker, colour) in OUTCOME_MARKS.items():
            chosen = [i for i, o in enumerate(outcomes) if o == outcome]
            if chosen:
                ax.scatter(x[chosen], np.asarray(values)[chosen], marker=marker, color=colour, s=42,
                           edgecolors="black", linewidths=0.5, label=f"then {outcome}", zorder=2, gid=outcome)
    ax.axhline(threshold, color="black", linewidth=1.2, label=f"threshold {threshold:.2f}")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("operation (evaluated map)")
    ax.set_ylabel("metric Φ")
    ax.set_ylim(0.0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)  # beside the plot
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


#: How the tree picture draws each kind of node: (Graphviz shape, fill colour, what it means).
TREE_NODE_KINDS: dict[str, tuple[str, str, str]] = {
    "sequence": ("box", "orange", "sequence: ticks its children in order,\nfails at the first that fails"),
    "selector": ("octagon", "cyan", "selector: ticks its children in order,\nsucceeds at the first that succeeds"),
    "parallel": ("parallelogram", "gold", "parallel: ticks all its children at once\n(its policy under its name)"),
    "decorator": ("ellipse", "white", "decorator: changes its child's result\n(its kind under its name)"),
    "behaviour": ("ellipse", "gray80", "behaviour: a condition or an action"),
}
#: What the double border of a composite says.
MEMORY_NOTE = ("double border: with memory, a child still running\nis resumed at the next tick (single: the "
               "composite\nstarts again from its first child every tick)")


def _node_kind(node) -> str:
    from py_trees import composites, decorators

    for cls, kind in ((composites.Selector, "selector"), (composites.Sequence, "sequence"),
                      (composites.Parallel, "parallel"), (decorators.Decorator, "decorator")):
        if isinstance(node, cls):
            return kind
    return "behaviour"


def _quoted(text: str) -> str:
    """A Graphviz quoted string (a newline is a centred line break)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def tree_dot(root) -> str:
    """The Graphviz source of the behaviour tree under ``root``: one node per behaviour, labelled
    with its plain name (py_trees' own export appends ``*`` to a name it has already drawn, since it
    names Graphviz nodes by behaviour name; here every node has its own id), shaped and coloured by
    its kind, composites with memory drawn with a double border, and a key to all of it
    (:data:`TREE_NODE_KINDS`, :data:`MEMORY_NOTE`)."""
    lines = ["digraph tree {", '  graph [ordering=out, fontname="Helvetica", ranksep=0.35, nodesep=0.2];',
             '  node [fontname="Helvetica", fontsize=10, style=filled, penwidth=1];']
    lines += ['  subgraph cluster_key {', '    label="key"; fontsize=11; style=rounded; color=gray50;']
    keys = [*TREE_NODE_KINDS.items(), ("memory", ("box", "orange", MEMORY_NOTE))]
    for i, (kind, (shape, fill, meaning)) in enumerate(keys):
        extra = ", peripheries=2" if kind == "memory" else ""
        lines.append(f"    key{i} [shape={shape}, fillcolor={fill}, fontsize=9, label={_quoted(meaning)}{extra}];")
    lines.append("    " + " -> ".join(f"key{i}" for i in range(len(keys))) + " [style=invis];")
    lines.append("  }")
    ids: dict[int, str] = {}
    for node in root.iterate():
        ids[id(node)] = f"n{len(ids)}"
    for node in root.iterate():
        kind = _node_kind(node)
        shape, fill, _ = TREE_NODE_KINDS[kind]
        label = node.name
        if kind == "decorator" and type(node).__name__ != node.name:
            label += f"\n({type(node).__name__})"
        if kind == "parallel":
            label += f"\n({type(node.policy).__name__})"
        extra = ", peripheries=2" if getattr(node, "memory", False) else ""
        lines.append(f"  {ids[id(node)]} [shape={shape}, fillcolor={fill}, label={_quoted(label)}{extra}];")
    for node in root.iterate():
        for child in getattr(node, "children", []):
            lines.append(f"  {ids[id(node)]} -> {ids[id(child)]};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_tree_png(root, directory: Path, name: str = "tree") -> Path | None:
    """Write ``directory/name.png`` of the behaviour tree (:func:`tree_dot`) and return it, or None
    when Graphviz's ``dot`` is missing.  Only the PNG is written (no .dot or .svg beside it) and
    nothing is printed.

    Raises:
        OSError: ``dot`` failed (the message has its error output).
    """
    dot = shutil.which("dot")
    if dot is None:
        return None
    path = directory / f"{name}.png"
    done = subprocess.run([dot, "-Tpng", "-o", str(path)], input=tree_dot(root).encode("utf-8"),
                          capture_output=True, check=False)
    if done.returncode != 0:
        raise OSError(f"{path}: Graphviz dot failed ({done.stderr.decode(errors='replace').strip()[:300]})")
    return path
