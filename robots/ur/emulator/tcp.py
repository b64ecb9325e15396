"""The emulated controller's TCP servers' common part: a listening socket whose clients each get a thread.

Every server accepts on its own thread and serves each client on a thread of its own; every
blocking call has a timeout (:data:`POLL`) so :meth:`TcpServer.close` ends them all.  Handlers
talk to the :class:`~robots.ur.emulator.controller.Controller` only under its lock.
"""

from __future__ import annotations

import logging
import select
import socket
import threading
from collections.abc import Callable

__all__ = ["POLL", "TcpServer", "recv_lines"]

log = logging.getLogger("robots.ur.emulator")
POLL = 0.05  # seconds every blocking call waits at most before it checks for shutdown


class TcpServer:
    """A listening socket on ``host:port`` whose clients are each served by ``handler(sock, stop)``."""

    def __init__(self, name: str, host: str, port: int, handler: Callable[[socket.socket, threading.Event], None]):
        self.name, self.handler = name, handler
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._clients: dict[socket.socket, threading.Thread] = {}
        self._listener: socket.socket | None = self._listen(host, port)
        self.address = self._listener.getsockname()
        self._thread = threading.Thread(target=self._accept, name=f"ur-emu-{name}-accept", daemon=True)
        self._thread.start()

    def _listen(self, host: str, port: int) -> socket.socket:
        listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            listener.bind((host, port))
        except OSError as exc:
            listener.close()
            raise OSError(f"emulated UR {self.name} server cannot listen on {host}:{port}: {exc.strerror}") from exc
        listener.listen(8)
        return listener

    def _accept(self) -> None:
        while not self._stop.is_set():
            listener = self._listener
            if listener is None:  # refusing connections (a cut cable)
                self._stop.wait(POLL)
                continue
            try:
                ready, _, _ = select.select([listener], [], [], POLL)
                if not ready:
                    continue
                sock, peer = listener.accept()
            except (OSError, ValueError):
                continue
            sock.settimeout(POLL)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            log.debug("%s: client %s connected", self.name, peer)
            t = threading.Thread(target=self._serve, args=(sock,), name=f"ur-emu-{self.name}-client", daemon=True)
            with self._lock:
                self._clients[sock] = t
            t.start()

    def refuse(self) -> None:
        """Close the listening socket: new connections are refused (as to an unplugged controller)."""
        with self._lock:
            listener, self._listener = self._listener, None
        if listener is not None:
            _close(listener)

    def accept_again(self) -> None:
        """Listen again on the same address after :meth:`refuse`."""
        with self._lock:
            if self._listener is None and not self._stop.is_set():
                self._listener = self._listen(*self.address)

    def _serve(self, sock: socket.socket) -> None:
        try:
            self.handler(sock, self._stop)
        except (OSError, ValueError) as exc:
            log.debug("%s: client ended: %s", self.name, exc)
        finally:
            with self._lock:
                self._clients.pop(sock, None)
            _close(sock)

    def drop_connections(self) -> int:
        """Cut every connected client (a dropped cable); the server keeps listening.  Returns the count."""
        with self._lock:
            socks = list(self._clients)
        for s in socks:
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        return len(socks)

    def close(self, timeout: float = 2.0) -> list[str]:
        """Stop accepting, cut the clients and join every thread; names of threads still alive."""
        self._stop.set()
        self.drop_connections()
        self.refuse()
        self._thread.join(timeout)
        with self._lock:
            threads = list(self._clients.values())
        for t in threads:
            t.join(timeout)
        return [t.name for t in [self._thread, *threads] if t.is_alive()]


def _close(sock: socket.socket) -> None:
    try:
        sock.close()
    except OSError:
        pass


def recv_lines(sock: socket.socket, stop: threading.Event):
    """Yield text lines (without the newline) until the peer closes or ``stop`` is set."""
    buffer = b""
    while not stop.is_set():
        try:
            data = sock.recv(4096)
        except TimeoutError:
            continue
        if not data:
            return
        buffer += data
        while b"\n" in buffer:
            line, buffer = buffer.split(b"\n", 1)
            yield line.decode(errors="replace").strip("\r")
