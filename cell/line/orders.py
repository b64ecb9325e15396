"""Orders a line sends the cell, in the manner of ISA-95 job control (OPC 10031-4), and their book.

An :class:`Order` ("3 blue to tote A, 2 red to tote B") is a list of :class:`OrderLine` s, each a
class, a count and a bin.  The :class:`OrderBook` keeps the orders in the order they were stored:
the first one not ended is the one the cell works on.  Each order ends ``Completed`` (every line
picked in full) or ``Failed`` (cancelled while running, or the run was stopped or aborted), with
per-line results: picked, short (count - picked), handed off (items of the line's class the cell
gave to an operator while the line was open).  A stored order that is cancelled before it ran ends
``Cancelled``.

Everything here is plain data and its rules; :class:`LineError` carries the OPC UA status an
adapter returns for a refusal (``BadInvalidArgument``, ``BadNotFound``, ``BadInvalidState``).
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field


class LineError(ValueError):
    """A command or an order the line does not take, and why; nothing changed.  ``status`` is the OPC UA
    status name an adapter answers with: ``BadInvalidArgument`` (a bad order, an unknown bin),
    ``BadNotFound`` (no such order or hand-off), ``BadInvalidState`` (not allowed in the current state)."""

    def __init__(self, message: str, status: str = "BadInvalidArgument") -> None:
        super().__init__(message)
        self.status = status


class OrderState(enum.Enum):
    """Where an order is (ISA-95 job order states, simplified): stored, running, or ended."""

    STORED = "Stored"
    RUNNING = "Running"
    COMPLETED = "Completed"
    FAILED = "Failed"
    CANCELLED = "Cancelled"

    @property
    def ended(self) -> bool:
        return self in (OrderState.COMPLETED, OrderState.FAILED, OrderState.CANCELLED)


@dataclass(frozen=True)
class OrderLine:
    """``count`` objects of class ``cls`` to bin ``bin``."""

    cls: str
    count: int
    bin: str

    @classmethod
    def of(cls, value: OrderLine | Sequence | Mapping) -> OrderLine:
        """A line from a line, a ``(class, count, bin)`` triple or a mapping with ``class``, ``count``, ``bin``."""
        if isinstance(value, OrderLine):
            return value
        if isinstance(value, Mapping):
            missing = {"class", "count", "bin"} - set(value)
            if missing:
                raise LineError(f"an order line needs class, count and bin; missing {sorted(missing)}")
            return cls(value["class"], value["count"], value["bin"])
        if isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 3:
            return cls(*value)
        raise LineError(f"an order line is (class, count, bin), not {value!r}")


@dataclass
class LineResult:
    """How far one line of an order got."""

    line: OrderLine
    picked: int = 0
    handed_off: int = 0

    @property
    def short(self) -> int:
        return max(0, self.line.count - self.picked)

    @property
    def open(self) -> bool:
        return self.picked < self.line.count

    def as_dict(self) -> dict:
        return {"class": self.line.cls, "count": self.line.count, "bin": self.line.bin, "picked": self.picked,
                "short": self.short, "handed_off": self.handed_off}


@dataclass
class Order:
    """One order: its id, its lines' results, its state and (ended) why.

    Build it with :meth:`of` (``Order.of("o1", [("blue", 3, "A"), ("red", 2, "B")])``); the book
    validates it when it is stored."""

    id: str
    results: list[LineResult]
    state: OrderState = OrderState.STORED
    reason: str = ""

    @classmethod
    def of(cls, order_id: str, lines: Iterable[OrderLine | Sequence | Mapping]) -> Order:
        return cls(order_id, [LineResult(OrderLine.of(line)) for line in lines])

    @property
    def lines(self) -> tuple[OrderLine, ...]:
        return tuple(r.line for r in self.results)

    def open_lines(self) -> list[LineResult]:
        return [r for r in self.results if r.open]

    def line_for(self, cls: str | None, bin_name: str | None = None) -> LineResult | None:
        """The first open line of class ``cls`` (to bin ``bin_name`` if given)."""
        return next((r for r in self.results if r.open and r.line.cls == cls
                     and (bin_name is None or r.line.bin == bin_name)), None)

    def as_dict(self) -> dict:
        return {"id": self.id, "state": self.state.value, "reason": self.reason,
                "lines": [r.as_dict() for r in self.results]}


@dataclass
class OrderBook:
    """The orders in the order they were stored; the first not ended is the current one.

    Args:
        classes: the classes the cell can tell apart (an order naming another is refused).
        bins: the cell's bin names.
        keep_ended: ended orders kept for reading (the oldest are forgotten beyond it; their ids
            stay refused as duplicates).
    """

    classes: tuple[str, ...]
    bins: tuple[str, ...]
    keep_ended: int = 50
    orders: list[Order] = field(default_factory=list)
    _ids: set[str] = field(default_factory=set)

    def check(self, order: Order) -> None:
        """LineError (BadInvalidArgument) when ``order`` cannot be stored; nothing changes."""
        if not isinstance(order.id, str) or not order.id.strip():
            raise LineError(f"the order id must be a non-empty text, not {order.id!r}")
        if order.id in self._ids:
            raise LineError(f"order {order.id!r} exists already (order ids are unique)")
        if not order.results:
            raise LineError(f"order {order.id!r} has no lines")
        for i, line in enumerate(order.lines):
            where = f"order {order.id!r}, line {i}"
            if line.cls not in self.classes:
                raise LineError(f"{where}: unknown class {line.cls!r} (the cell knows {', '.join(self.classes)})")
            if isinstance(line.count, bool) or not isinstance(line.count, int) or line.count < 1:
                raise LineError(f"{where}: the count must be a whole number >= 1, not {line.count!r}")
            if line.bin not in self.bins:
                raise LineError(f"{where}: no bin {line.bin!r} (the cell has {', '.join(self.bins)})")

    def store(self, order: Order) -> None:
        """Store ``order`` after the others (LineError when :meth:`check` refuses it)."""
        self.check(order)
        self.orders.append(order)
        self._ids.add(order.id)

    def get(self, order_id: str) -> Order:
        order = next((o for o in self.orders if o.id == order_id), None)
        if order is None:
            raise LineError(f"no order {order_id!r}", status="BadNotFound")
        return order

    def current(self) -> Order | None:
        """The order the cell works on, or would take next: the first one not ended."""
        return next((o for o in self.orders if not o.state.ended), None)

    def waiting(self) -> int:
        """Orders not ended."""
        return sum(not o.state.ended for o in self.orders)

    def end(self, order: Order, state: OrderState, reason: str = "") -> None:
        """End ``order`` as ``state`` with ``reason``; forget the oldest ended orders beyond ``keep_ended``."""
        order.state, order.reason = state, reason
        ended = [o for o in self.orders if o.state.ended]
        for old in ended[:max(0, len(ended) - self.keep_ended)]:
            self.orders.remove(old)
