"""The report folder of a run: ``report.json``, the Φ plot, the tree picture.

The per-decision overlays and the animation are written while the run goes (:mod:`cell.recording`).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Sequence
from pathlib import Path

import numpy as np


def write_json(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(data, indent=2, default=_jsonable) + "\n")
    return path


def _jsonable(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def plot_phi(path: Path, series: dict[str, Sequence[float]], threshold: float, title: str = "") -> Path:
    """Φ over operations, one line per series, with the threshold line (the paper's figure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=100)
    for name, values in series.items():
        ax.plot(range(1, len(values) + 1), values, marker="o", markersize=3, linewidth=1.5, label=name)
    ax.axhline(threshold, color="black", linewidth=1.2, label=f"threshold {threshold:.2f}")
    ax.set_xlabel("operation (evaluated map)")
    ax.set_ylabel("metric Φ")
    ax.set_ylim(0.0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def render_tree_png(root, directory: Path, name: str = "tree") -> Path | None:
    """``directory/name.png`` of the behaviour tree, or None when Graphviz's ``dot`` is missing."""
    if shutil.which("dot") is None:
        return None
    import py_trees

    py_trees.display.render_dot_tree(root, name=name, target_directory=str(directory), with_blackboard_variables=False)
    for suffix in (".dot", ".svg"):
        (directory / f"{name}{suffix}").unlink(missing_ok=True)
    return directory / f"{name}.png"
