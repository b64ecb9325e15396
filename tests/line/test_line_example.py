"""The Python host example (cell/examples/line_host.py) runs its two orders to Complete."""

from __future__ import annotations

import pytest

from cell.examples.line_host import main, run_orders

pytestmark = pytest.mark.slow


def test_the_host_example_completes_its_orders(capsys):
    orders = run_orders()
    assert {o["id"]: o["state"] for o in orders.values()} == {"order-1": "Completed", "order-2": "Completed"}
    assert [r["picked"] for r in orders["order-1"]["lines"]] == [2, 1]
    printed = capsys.readouterr().out
    assert "order_ended" in printed and "placed per class:" in printed
    assert callable(main)
