"""The emulated controller's TCP servers: RTDE (30004), dashboard (29999), script (30003/30002), gripper (63352).

Every server accepts on its own thread and serves each client on a thread of its own; every
blocking call has a timeout so :meth:`TcpServer.close` ends them all.  Handlers talk to the
:class:`~robots.ur.emulator.controller.Controller` only under its lock.
"""

from __future__ import annotations

import logging
import select
import socket
import struct
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from robots.ur.emulator.controller import Controller, RobotMode, SafetyMode
from robots.ur.emulator.rtde_protocol import (
    INPUT_TYPES,
    OUTPUT_TYPES,
    PacketReader,
    Type,
    decode_values,
    encode_packet,
    encode_text_message,
    encode_values,
)

__all__ = ["DashboardHandler", "GripperHandler", "RtdeServer", "ScriptHandler", "TcpServer"]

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


def _recv_lines(sock: socket.socket, stop: threading.Event):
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


# ---------------------------------------------------------------------------------------------- RTDE


@dataclass
class _OutputRecipe:
    names: list[str]
    types: list[str]
    decimation: int


@dataclass
class _RtdeClient:
    sock: socket.socket
    outputs: dict[int, _OutputRecipe] = field(default_factory=dict)
    inputs: dict[int, tuple[list[str], list[str]]] = field(default_factory=dict)
    started: bool = False
    send_lock: threading.Lock = field(default_factory=threading.Lock)

    def send(self, packet: bytes) -> None:
        with self.send_lock:
            self.sock.sendall(packet)


_SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)  # Linux


def _enable_kernel_timestamps(sock: socket.socket) -> bool:
    """Ask the kernel to stamp received data (``SO_TIMESTAMPNS``); False where it cannot."""
    try:
        sock.setsockopt(socket.SOL_SOCKET, _SO_TIMESTAMPNS, 1)
    except OSError:
        return False
    return True


def _recv_stamped(sock: socket.socket, stamped: bool, size: int) -> tuple[bytes, float]:
    """At most ``size`` received bytes and when they arrived, as ``time.perf_counter()`` seconds.

    The arrival is the kernel's timestamp of the data where the socket has them (``stamped``), so
    that neither the emulator's physics (which holds this process's interpreter lock) nor the
    controller's lock count as the client's lateness; else the time ``recv`` returned.  The kernel
    stamps the last segment a read takes, so the caller reads up to one packet's end at a time
    (``size``): packets that queued up while the emulator was busy keep their own arrival times.
    """
    if not stamped:
        data = sock.recv(size)
        return data, time.perf_counter()
    data, ancillary, _, _ = sock.recvmsg(size, socket.CMSG_SPACE(16))
    now_perf, now_real = time.perf_counter(), time.clock_gettime(time.CLOCK_REALTIME)
    for level, kind, value in ancillary:
        if level == socket.SOL_SOCKET and kind == _SO_TIMESTAMPNS and len(value) >= 16:
            sec, nsec = struct.unpack("qq", value[:16])
            return data, now_perf - max(now_real - (sec + nsec * 1e-9), 0.0)
    return data, now_perf


class RtdeServer:
    """RTDE protocol 2 with per-connection recipes; :meth:`publish` sends the data packages each period."""

    def __init__(self, ctrl: Controller, host: str, port: int) -> None:
        self.ctrl = ctrl
        self._clients: list[_RtdeClient] = []
        self._owners: dict[str, int] = {}  # input field -> id() of the client whose recipe writes it
        self._lock = threading.Lock()
        self.stalled = False
        self.server = TcpServer("rtde", host, port, self._handle)

    def _handle(self, sock: socket.socket, stop: threading.Event) -> None:
        client = _RtdeClient(sock)
        stamped = _enable_kernel_timestamps(sock)
        with self._lock:
            self._clients.append(client)
        reader = PacketReader()
        try:
            while not stop.is_set():
                try:
                    data, received = _recv_stamped(sock, stamped, reader.wanted if stamped else 65536)
                except TimeoutError:
                    continue
                if not data:
                    return
                for kind, payload in reader.feed(data):
                    self._packet(client, kind, payload, received)
        finally:
            with self._lock:
                self._clients.remove(client)
                for name in [n for n, owner in self._owners.items() if owner == id(client)]:
                    del self._owners[name]

    def _packet(self, client: _RtdeClient, kind: int, payload: bytes, received: float) -> None:
        ctrl = self.ctrl
        if kind == Type.REQUEST_PROTOCOL_VERSION:
            (version,) = struct.unpack(">H", payload)
            client.send(encode_packet(kind, struct.pack(">B", int(version == 2))))
            if version != 2:
                ctrl.error(f"RTDE client asked for protocol version {version}; only 2 is emulated")
        elif kind == Type.GET_URCONTROL_VERSION:
            client.send(encode_packet(kind, struct.pack(">IIII", *ctrl.config.version)))
        elif kind == Type.CONTROL_PACKAGE_SETUP_OUTPUTS:
            (frequency,) = struct.unpack_from(">d", payload)
            names = [n for n in payload[8:].decode().split(",") if n]
            types = [OUTPUT_TYPES.get(n, "NOT_FOUND") for n in names]
            rate = ctrl.config.rate
            if not 0 < frequency <= rate:
                ctrl.event(f"RTDE output frequency {frequency:g} Hz outside (0, {rate:g}]; using {rate:g} Hz")
                frequency = rate
            recipe_id = 0
            if "NOT_FOUND" not in types:
                recipe_id = len(client.outputs) + 1
                client.outputs[recipe_id] = _OutputRecipe(names, types, max(1, round(rate / frequency)))
                ctrl.event(f"RTDE output recipe {recipe_id} at {frequency:g} Hz: {','.join(names)}")
            else:
                unknown = [n for n, t in zip(names, types, strict=True) if t == "NOT_FOUND"]
                ctrl.error(f"RTDE output recipe asks for unknown fields {unknown}")
            client.send(encode_packet(kind, struct.pack(">B", recipe_id) + ",".join(types).encode()))
        elif kind == Type.CONTROL_PACKAGE_SETUP_INPUTS:
            names = [n for n in payload.decode().split(",") if n]
            with self._lock:
                types = []
                for n in names:
                    owner = self._owners.get(n)
                    types.append(INPUT_TYPES.get(n, "NOT_FOUND") if owner in (None, id(client)) else "IN_USE")
                recipe_id = 0
                if all(t not in ("NOT_FOUND", "IN_USE") for t in types):
                    recipe_id = len(client.inputs) + 1
                    client.inputs[recipe_id] = (names, types)
                    ctrl.event(f"RTDE input recipe {recipe_id}: {','.join(names)}")
                    for n in names:
                        self._owners[n] = id(client)
                else:
                    bad = [f"{n}={t}" for n, t in zip(names, types, strict=False) if t in ("NOT_FOUND", "IN_USE")]
                    ctrl.error(f"RTDE input recipe refused: {bad}")
            client.send(encode_packet(kind, struct.pack(">B", recipe_id) + ",".join(types).encode()))
        elif kind == Type.CONTROL_PACKAGE_START:
            client.started = bool(client.outputs) or bool(client.inputs)
            client.send(encode_packet(kind, struct.pack(">B", int(client.started))))
        elif kind == Type.CONTROL_PACKAGE_PAUSE:
            client.started = False
            client.send(encode_packet(kind, struct.pack(">B", 1)))
        elif kind == Type.DATA_PACKAGE:
            recipe_id = payload[0]
            recipe = client.inputs.get(recipe_id)
            if recipe is None:
                ctrl.error(f"RTDE data package for unknown input recipe {recipe_id}")
                return
            names, types = recipe
            try:
                values = decode_values(types, payload[1:])
            except ValueError as exc:
                ctrl.error(f"RTDE input recipe {recipe_id}: {exc}")
                return
            with ctrl.lock:
                ctrl.apply_inputs(names, values, received)
        elif kind == Type.TEXT_MESSAGE:
            ctrl.event(f"RTDE text message from client: {payload!r}")
        else:
            ctrl.error(f"RTDE packet type {kind} ({chr(kind)!r}) is not part of protocol 2")

    def publish(self, tick: int) -> None:
        """Send every started client the data packages due at control period ``tick`` (control thread)."""
        if self.stalled:
            return
        with self._lock:
            clients = [c for c in self._clients if c.started]
        if not clients:
            return
        messages = []
        with self.ctrl.lock:
            while self.ctrl.text_messages:
                messages.append(self.ctrl.text_messages.popleft())
            packets = []
            for c in clients:
                out = b""
                for rid, r in c.outputs.items():
                    if tick % r.decimation == 0:
                        data = encode_values(r.types, self.ctrl.output_values(r.names))
                        out += encode_packet(Type.DATA_PACKAGE, bytes([rid]) + data)
                packets.append(out)
        for c, out in zip(clients, packets, strict=False):
            for text, level in messages:
                out += encode_text_message(text, "emulated controller", level)
            if not out:
                continue
            try:
                c.send(out)
            except OSError:
                _shutdown(c.sock)


def _shutdown(sock: socket.socket) -> None:
    try:
        sock.shutdown(socket.SHUT_RDWR)
    except OSError:
        pass


# ---------------------------------------------------------------------------------------------- dashboard


class DashboardHandler:
    """The dashboard server's text commands (one per line, one answer line each)."""

    def __init__(self, ctrl: Controller) -> None:
        self.ctrl = ctrl

    def __call__(self, sock: socket.socket, stop: threading.Event) -> None:
        sock.sendall(b"Connected: Universal Robots Dashboard Server\n")
        for line in _recv_lines(sock, stop):
            answer = self.answer(line.strip())
            sock.sendall((answer + "\n").encode())
            if answer == "Disconnected":
                return

    def polyscope_version(self) -> str:
        major, minor, bugfix, build = self.ctrl.config.version
        return f"URSoftware {major}.{minor}.{bugfix}.{build} (Jan 01 2024)"

    def answer(self, command: str) -> str:
        """The real dashboard's answer to ``command`` (a subset; others: "could not understand")."""
        ctrl, low = self.ctrl, command.lower()
        with ctrl.lock:
            ctrl.event(f"dashboard: {command}")
            if command == "PolyscopeVersion":
                return self.polyscope_version()
            if low == "get serial number":
                return ctrl.config.serial_number
            if low == "get robot model":
                return ctrl.config.model
            if low == "is in remote control":
                return "true" if ctrl.config.remote_control else "false"
            if low == "robotmode":
                return f"Robotmode: {RobotMode.NAMES.get(ctrl.robot_mode, 'IDLE')}"
            if low in ("safetystatus", "safetymode"):
                word = "Safetystatus" if low == "safetystatus" else "Safetymode"
                return f"{word}: {SafetyMode.NAMES.get(ctrl.safety_mode, 'FAULT')}"
            if low == "running":
                return f"Program running: {'true' if ctrl.program is not None else 'false'}"
            if low == "programstate":
                name = ctrl.program.name if ctrl.program is not None else "<unnamed>"
                return f"{'PLAYING' if ctrl.program is not None else 'STOPPED'} {name}"
            if low == "stop":
                ctrl.stop_program("dashboard stop")
                return "Stopped"
            if low == "play":
                if ctrl.last_program is None:
                    return "Failed to execute: play"
                ctrl.load_script(*ctrl.last_program)
                return "Starting program" if ctrl.program is not None else "Failed to execute: play"
            if low == "pause":
                return "Failed to execute: pause"
            if low == "power on":
                if ctrl.safety_mode == SafetyMode.ROBOT_EMERGENCY_STOP:
                    return "Failed to execute: power on"
                if ctrl.robot_mode == RobotMode.POWER_OFF:
                    ctrl.robot_mode = RobotMode.IDLE
                return "Powering on"
            if low == "power off":
                ctrl.stop_program("dashboard power off")
                ctrl.robot_mode = RobotMode.POWER_OFF
                return "Powering off"
            if low == "brake release":
                if ctrl.robot_mode in (RobotMode.IDLE, RobotMode.POWER_ON):
                    ctrl.robot_mode = RobotMode.RUNNING
                return "Brake releasing"
            if low == "unlock protective stop":
                return ctrl.unlock_protective_stop()
            if low == "close safety popup":
                ctrl.popup_open = False
                return "closing safety popup"
            if low == "close popup":
                return "closing popup"
            if low == "restart safety":
                if ctrl.safety_mode == SafetyMode.PROTECTIVE_STOP:
                    ctrl.safety_mode = SafetyMode.NORMAL
                return "Restarting safety"
            if low.startswith("popup "):
                return "showing popup"
            if low.startswith("addtolog "):
                return "Added log message"
            if low == "quit":
                return "Disconnected"
            ctrl.event(f"dashboard command not emulated: {command!r}")
            return f"could not understand: '{command}'"


# ---------------------------------------------------------------------------------------------- script


class ScriptHandler:
    """A script port (30003 realtime, 30002 secondary): URScript text in, programs started.

    A program is complete at the first unindented ``end`` line after its ``def name():`` line; the
    controller then replaces any running program with it (as a real controller does).
    """

    def __init__(self, ctrl: Controller, port_name: str) -> None:
        self.ctrl, self.port_name = ctrl, port_name

    def __call__(self, sock: socket.socket, stop: threading.Event) -> None:
        program: list[str] = []
        for line in _recv_lines(sock, stop):
            if not program and not line.startswith("def "):
                if line.strip():
                    with self.ctrl.lock:
                        self.ctrl.error(f"{self.port_name}: URScript outside a program is not emulated: {line[:80]!r}")
                continue
            program.append(line)
            if line.rstrip() == "end":
                with self.ctrl.lock:
                    self.ctrl.load_script("\n".join(program) + "\n", self.port_name)
                program = []


# ---------------------------------------------------------------------------------------------- gripper


class GripperHandler:
    """The Robotiq URCap socket (63352).

    ``SET NAME value [NAME value ...]`` -> ``ack``; ``GET NAME`` -> ``NAME value``; anything else -> ``?``.
    """

    def __init__(self, ctrl: Controller) -> None:
        self.ctrl = ctrl

    def __call__(self, sock: socket.socket, stop: threading.Event) -> None:
        for line in _recv_lines(sock, stop):
            if line.strip():
                sock.sendall((self.answer(line.strip()) + "\n").encode())

    def answer(self, command: str) -> str:
        words = command.split()
        gripper = self.ctrl.world.gripper
        with self.ctrl.lock:
            try:
                if words[0] == "GET" and len(words) == 2:
                    return f"{words[1]} {gripper.get(words[1])}"
                if words[0] == "SET" and len(words) >= 3 and len(words) % 2 == 1:
                    for name, value in zip(words[1::2], words[2::2], strict=False):
                        gripper.set(name, int(value))
                    return "ack"
            except ValueError as exc:
                self.ctrl.error(f"gripper: {command!r}: {exc}")
                return "?"
            self.ctrl.error(f"gripper: command not understood: {command!r}")
            return "?"
