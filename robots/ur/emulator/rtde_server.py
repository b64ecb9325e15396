"""The emulated controller's RTDE server (port 30004): protocol 2, recipes per connection, data packages.

:meth:`RtdeServer.publish` sends every started client its output recipes' data packages each control
period (from the control loop); input data packages are applied to the controller as they arrive,
each stamped with its arrival time (the kernel's, where the socket has it) for the servo timing.
"""

from __future__ import annotations

import socket
import struct
import threading
import time
from dataclasses import dataclass, field

from robots.ur.emulator.controller import Controller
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
from robots.ur.emulator.tcp import TcpServer

__all__ = ["RtdeServer"]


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
