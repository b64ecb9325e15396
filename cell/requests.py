"""The cell's request box: what other threads (and event hooks) ask of the ticking thread.

Everything that touches a cell's tree and devices runs on one thread, the *ticking thread* (the
one calling ``Cell.tick``).  A host may ask from any thread to stop the run, pause it, resume it
or interrupt the pass under way; an event hook may ask the same in the middle of a tick.  Each ask
is posted here (:meth:`RequestBox.post`, under a lock held for microseconds) and served by the
ticking thread (:meth:`RequestBox.serve`): at the end of the tick under way, so that what a hook
asked acts before time moves on, or at the start of the next tick.  Posted on the ticking thread
between ticks, a request is served at once.  So no caller waits for a tick and no tick waits for
a caller.

What each request does is the cell's business: the box only keeps the requests in the order they
were posted and hands each to its handler.  :attr:`RequestBox.attention` is the tick's fast path:
it is False only while nothing is pending and the cell may tick (not paused, its run not over), so
a tick that has nothing to serve takes no lock.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass

__all__ = ["REQUEST_KINDS", "Request", "RequestBox"]

#: What may be asked: end the run (``stop``), hold it (``pause``), go on (``resume``), halt the pass
#: under way but keep the run (``interrupt``).
REQUEST_KINDS = ("stop", "pause", "resume", "interrupt")


@dataclass(frozen=True)
class Request:
    """One request: its ``kind`` (one of :data:`REQUEST_KINDS`) and the ``reason`` given (a stop's)."""

    kind: str
    reason: str = ""


class RequestBox:
    """The requests posted for one cell's ticking thread (see the module docstring).

    Attributes:
        attention: True while a request is pending, or the cell asked for the slow path
            (:meth:`attend`: it is paused, its run is over or goes on); the ticking thread then
            calls :meth:`serve` before ticking the tree.
        ticking: True while the ticking thread is inside the tree's tick (a request posted then
            waits for the end of that tick).
        owner: the ticking thread's id (``threading.get_ident()``): the thread that made the box,
            until :meth:`own` names another.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._pending: list[Request] = []
        self.attention = False
        self.ticking = False
        self.owner = threading.get_ident()

    def own(self) -> None:
        """The calling thread ticks the cell from now on."""
        self.owner = threading.get_ident()

    def post(self, kind: str, reason: str = "") -> bool:
        """Post a request; True when the caller should serve it now (it is the ticking thread, between
        ticks).  ValueError for a kind not in :data:`REQUEST_KINDS`."""
        if kind not in REQUEST_KINDS:
            raise ValueError(f"unknown request {kind!r} (known: {', '.join(REQUEST_KINDS)})")
        with self._lock:
            self._pending.append(Request(kind, reason))
            self.attention = True
        return threading.get_ident() == self.owner and not self.ticking

    def attend(self) -> None:
        """Make the next tick take the slow path (serve, then tick only if the cell may)."""
        self.attention = True

    def serve(self, handlers: Mapping[str, Callable[[str], None]], holding: Callable[[], bool]) -> bool:
        """Serve the pending requests in the order posted, ``handlers[kind](reason)`` each (ticking
        thread only; a handler may post more, served at the next call).  True when the tree may be
        ticked: nothing is pending and ``holding()`` is False (the cell is neither paused nor done);
        :attr:`attention` is then cleared."""
        with self._lock:
            requests, self._pending = self._pending, []
        for request in requests:
            handlers[request.kind](request.reason)
        with self._lock:
            ready = not (self._pending or holding())
            if ready:
                self.attention = False
        return ready
