"""Example: a Python host running a cell on a line, without OPC UA (``docs/line.md``).

The host is what a PLC or an MES would be: it resets the cell, sends orders, answers the cell's
calls for help (a full bin, an item handed to the operator) and reads the counters.  Every call
here is a method of :class:`cell.line.line.Line`, the same the OPC UA server calls, so the cell
behaves the same whichever way it is commanded.

Run it::

    python -m cell.examples.line_host            # scenarios/line/toy_blocks.yaml, two orders
"""

from __future__ import annotations

import sys
from pathlib import Path

from cell.line.line import Line
from cell.line.orders import Order
from cell.line.states import State

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "line" / "toy_blocks.yaml"


def run_orders(scenario: str | Path = SCENARIO, max_seconds: float = 600.0) -> dict:
    """Reset the cell, run two orders to Complete (emptying full bins and confirming hand-offs on the
    way, as an operator would), and return the orders' results."""
    line = Line(scenario)
    line.on_event(lambda e: print(f"t={e['t']:7.2f} s  {e['event']:16s} "
                                  + " ".join(f"{k}={v}" for k, v in e.items() if k not in ("t", "event", "lines"))))
    try:
        line.reset()
        line.run_until(lambda x: x.state is State.IDLE, 30)
        line.store(Order.of("order-1", [("blue", 2, "B"), ("red", 1, "A")]))
        line.store(Order.of("order-2", [("yellow", 1, "B")]))
        line.start()

        def attend(x: Line) -> bool:
            """The operator's and the controller's part: what the host does between steps."""
            status = x.status()
            for full in (b for b in status.bins if b.full):
                x.empty_bin(full.name)  # the tote was taken away
            if status.state is State.HELD and status.handoffs:
                x.confirm_handoff()  # the operator took the item the cell gave up on
                x.unhold()
            return status.state is State.COMPLETE

        if not line.run_until(attend, max_seconds):
            raise RuntimeError(f"the orders did not complete in {max_seconds} s of the cell's clock")
        status = line.status()
        print("placed per class:", {c.name: c.count for c in status.processed})
        return {o["id"]: o for o in status.orders}
    finally:
        line.close()


def main() -> int:
    orders = run_orders()
    for order in orders.values():
        print(order["id"], order["state"], [(r["class"], r["picked"], r["short"]) for r in order["lines"]])
    return 0 if all(o["state"] == "Completed" for o in orders.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
