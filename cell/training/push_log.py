"""What a push training run writes as it goes: ``log.csv`` (one row per push), ``validation.csv``
(one row per validation) and ``learning_curve.png``."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

VALIDATION_FIELDS = ("updates", "pushes", "success_rate", "mean_removed", "mean_operations")
LOG_FIELDS = ("step", "episode", "reward", "loss", "epsilon", "phi", "success")
#: Episodes in the running means of the progress bar, the curve and the sidecar.
WINDOW = 50


def write_validations(path: Path, rows: list[dict], best: dict | None) -> None:
    """The validation rows as CSV (``best`` = 1 on the row whose weights are best.pt)."""
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([*VALIDATION_FIELDS, "best"])
        for row in rows:
            writer.writerow([*(row[k] for k in VALIDATION_FIELDS), int(row == best)])


def open_log(path: Path, keep_rows: int) -> tuple:
    """``path`` opened for appending after its first ``keep_rows`` rows (a resumed run drops the rows
    logged after its checkpoint); the header is written to a new log."""
    rows: list[list[str]] = []
    if keep_rows and path.is_file():
        with path.open(newline="") as f:
            rows = list(csv.reader(f))[1: keep_rows + 1]
    f = path.open("w", newline="")
    log = csv.writer(f)
    log.writerow(LOG_FIELDS)
    log.writerows(rows)
    return f, log


def plot_learning_curve(log_path: Path, target: Path) -> Path:
    """Episode return and success rate (trailing means over ``WINDOW`` episodes) and the TD loss
    (over 200 updates) against the pushes made, from the run's ``log.csv``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with log_path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    ends, returns, total = [], [], 0.0
    for row in rows:
        total += float(row["reward"])
        if row["success"] != "":
            ends.append(row)
            returns.append(total)
            total = 0.0
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.5), dpi=100, sharex=True)
    if ends:
        steps = [int(row["step"]) for row in ends]
        top.plot(steps, returns, ".", color="tab:blue", alpha=0.25, markersize=3)
        top.plot(steps, _trailing_mean(returns, WINDOW), color="tab:blue", label=f"return (mean of {WINDOW})")
        twin = top.twinx()
        twin.plot(steps, _trailing_mean([float(row["success"]) for row in ends], WINDOW), color="tab:green")
        twin.set_ylim(0, 1.02)
        twin.set_ylabel(f"success rate (mean of {WINDOW})", color="tab:green")
    top.set_ylabel("episode return (sum of ±1)", color="tab:blue")
    top.set_title("push DQN: 5 removals within 30 operations")
    top.grid(alpha=0.3)
    losses = [(int(row["step"]), float(row["loss"])) for row in rows if row["loss"]]
    if losses:
        x, y = zip(*losses, strict=True)
        bottom.plot(x, _trailing_mean(list(y), 200), color="tab:red")
    bottom.set_ylabel("TD loss (Huber, mean of 200)")
    bottom.set_xlabel("pushes")
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(target)
    plt.close(fig)
    return target


def _trailing_mean(values: list[float], window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each index (fewer at the start)."""
    sums = np.cumsum(np.concatenate([[0.0], values]))
    idx = np.arange(1, len(values) + 1)
    return (sums[idx] - sums[np.maximum(idx - window, 0)]) / np.minimum(idx, window)
