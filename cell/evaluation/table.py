"""The paper's tables, as ``pickcell eval`` prints them."""

from __future__ import annotations

from collections.abc import Sequence

from skills.grasp_modes import grasp_mode_names

METHOD_LABEL = {"static": "Static affordance", "random": "Random operation", "dqn": "DQN (our model)"}


def format_table(protocol: str, summary_rows: Sequence[dict]) -> str:
    """The paper's table: Table I for paper-sim, the comparison of Fig. "Comparison results" for paper-real."""
    if protocol == "paper-sim":
        title = "SIMULATION RESULT OF RANDOM OPERATION AND DQN"
        columns = ("Operation times", "Metric Φ increment", "Test success rate")
        cells = [(f"{r['operations_per_test']:.1f}", _number(r["phi_increment_per_push"], "{:.4f}"),
                  f"{r['success_rate']:.1%}") for r in summary_rows]
    else:
        title = "ROBOTIC EXPERIMENT: STATIC AFFORDANCE VS ACTIVE EXPLORATION"
        columns = ("Objects grasped per test", "Suction success rate", "Test success rate", "Completion",
                   f"Grasp success ({' / '.join(grasp_mode_names())})", "Objects / operation")
        cells = [(f"{r['objects_per_test']:.2f}", _number(r["suction_success_rate"], "{:.1%}"),
                  f"{r['success_rate']:.1%}", _number(r.get("completion_rate"), "{:.1%}"), _grasp_cell(r),
                  _number(r.get("action_efficiency"), "{:.2f}")) for r in summary_rows]
    names = [f"{METHOD_LABEL[r['policy']]} ({r['episodes']})" for r in summary_rows]
    widths = [max(len("Method (tests)"), *map(len, names))] + [
        max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(columns)]
    lines = [title, _row(["Method (tests)", *columns], widths), "-+-".join("-" * w for w in widths)]
    lines += [_row([name, *row], widths) for name, row in zip(names, cells, strict=True)]
    return "\n".join(lines)


def _grasp_cell(row: dict) -> str:
    """"overall (suction / fingers)" grasp success, "-" where a mode made no attempt."""
    by_mode = row.get("grasp_success_rate_by_mode") or {}
    modes = " / ".join(_number(by_mode.get(mode), "{:.0%}") for mode in grasp_mode_names())
    return f"{_number(row.get('grasp_success_rate'), '{:.1%}')} ({modes})"


def _row(values: Sequence[str], widths: Sequence[int]) -> str:
    return " | ".join(v.ljust(w) if i == 0 else v.rjust(w) for i, (v, w) in enumerate(zip(values, widths, strict=True)))


def _number(value: float | None, form: str) -> str:
    return "-" if value is None else form.format(value)
