"""A loopback UR controller that the real ``ur-rtde`` client connects to.

:class:`URControllerEmulator` runs the servers (RTDE, dashboard, script ports, gripper socket) and
the control loop in threads of the current process.  The ``ur-rtde`` Python bindings hold the GIL
while they wait for the controller (the constructor waits for replies without releasing it), so a
client in the same process as the emulator deadlocks: run the emulator in another process --
:class:`~robots.ur.emulator.process.EmulatorProcess` (tests, benchmarks, the ``ur-emulated``
backend) or ``pickcell emulate-ur``.

``ur-rtde`` 1.6.5 connects to fixed ports (30004 RTDE, 29999 dashboard, 30003 script); only the
host is configurable.  Emulators side by side therefore differ by address: every 127.0.0.x routes to
the loopback interface on Linux.  The emulator binds only to 127.0.0.0/24 so that it can never
answer on a network where a real arm could be confused with it.
"""

from __future__ import annotations

import ipaddress
import logging
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from robots.ur.emulator.controller import Controller, ControllerConfig
from robots.ur.emulator.dashboard import DashboardHandler
from robots.ur.emulator.gripper_port import GripperHandler
from robots.ur.emulator.rtde_server import RtdeServer
from robots.ur.emulator.script_port import ScriptHandler
from robots.ur.emulator.tcp import TcpServer
from robots.ur.emulator.world import JointSpaceWorld, World

__all__ = ["EmulatorPorts", "URControllerEmulator", "check_loopback_host"]

log = logging.getLogger("robots.ur.emulator")


def check_loopback_host(host: str) -> str:
    """``host`` if it is an IPv4 address in 127.0.0.0/24, else ValueError with the reason."""
    try:
        address = ipaddress.IPv4Address(host)
    except ValueError:
        raise ValueError(f"emulator host {host!r} is not an IPv4 address; use 127.0.0.x") from None
    if address not in ipaddress.IPv4Network("127.0.0.0/24"):
        raise ValueError(f"emulator host {host} is not in 127.0.0.0/24; the emulator binds only to loopback 127.0.0.x")
    return host


@dataclass(frozen=True)
class EmulatorPorts:
    """TCP ports of the emulated controller (the real controller's; 0 picks a free one)."""

    rtde: int = 30004
    dashboard: int = 29999
    script: int = 30003
    secondary: int = 30002
    gripper: int = 63352


class URControllerEmulator:
    """The emulated controller: servers plus a control loop at the controller's rate.

    Args:
        host: 127.0.0.x address to listen on.
        ports: the ports to listen on.
        config: controller parameters (version, rate, limits, protective-stop hold-off).
        world: what the controller drives (default: :class:`JointSpaceWorld` at ``q0``).
        q0: initial joint positions when no world is given, rad.
    """

    def __init__(self, host: str = "127.0.0.1", ports: EmulatorPorts | None = None,
                 config: ControllerConfig | None = None, world: World | None = None,
                 q0: np.ndarray | None = None) -> None:
        self.host = check_loopback_host(host)
        self.ports = ports or EmulatorPorts()
        self.world = world if world is not None else JointSpaceWorld(q0)
        self.ctrl = Controller(self.world, config)
        self._servers: list[TcpServer] = []
        self._stop = threading.Event()
        self.max_late = 0.0
        self.overruns = 0
        self.ticks = 0
        try:
            self.rtde = RtdeServer(self.ctrl, host, self.ports.rtde)
            self._servers.append(self.rtde.server)
            for name, port, handler in (
                ("dashboard", self.ports.dashboard, DashboardHandler(self.ctrl)),
                ("script", self.ports.script, ScriptHandler(self.ctrl, f"script port {self.ports.script}")),
                ("secondary", self.ports.secondary, ScriptHandler(self.ctrl, f"secondary port {self.ports.secondary}")),
                ("gripper", self.ports.gripper, GripperHandler(self.ctrl)),
            ):
                self._servers.append(TcpServer(name, host, port, handler))
        except OSError:
            self.close()
            raise
        self._thread = threading.Thread(target=self._loop, name="ur-emu-control", daemon=True)
        self._thread.start()
        log.info("emulated UR controller on %s (%s) at %g Hz", host, self.addresses(), self.ctrl.config.rate)

    def addresses(self) -> dict[str, tuple[str, int]]:
        """Where each server listens: name -> (host, port)."""
        return {s.name: s.address for s in self._servers}

    # ------------------------------------------------------------------ control loop
    def _loop(self) -> None:
        dt = 1.0 / self.ctrl.config.rate
        next_t = time.perf_counter()
        while not self._stop.is_set():
            now = time.perf_counter()
            if now < next_t:
                self._stop.wait(next_t - now)
                continue
            self.max_late = max(self.max_late, now - next_t)
            self.ctrl.tick(dt)
            self.rtde.publish(self.ticks)
            self.ticks += 1
            next_t += dt
            if time.perf_counter() - next_t > 0.25:  # far behind (machine suspended): resynchronise
                self.overruns += 1
                next_t = time.perf_counter()

    def close(self) -> None:
        """Stop the loop and every server; RuntimeError if a thread does not end within 2 s."""
        self._stop.set()
        alive: list[str] = []
        if hasattr(self, "_thread"):
            self._thread.join(2.0)
            if self._thread.is_alive():
                alive.append(self._thread.name)
        for s in self._servers:
            alive += s.close()
        self._servers = []
        if alive:
            raise RuntimeError(f"emulator threads still running after close(): {alive}")

    def __enter__(self) -> URControllerEmulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ fault injection
    def protective_stop(self, reason: str = "injected protective stop") -> None:
        with self.ctrl.lock:
            self.ctrl.protective_stop(reason)

    def emergency_stop(self, reason: str = "injected emergency stop") -> None:
        with self.ctrl.lock:
            self.ctrl.emergency_stop(reason)

    def release_emergency_stop(self) -> None:
        with self.ctrl.lock:
            self.ctrl.release_emergency_stop()

    def drop_connections(self, refuse: bool = True,
                         servers: tuple[str, ...] = ("rtde", "dashboard", "script", "secondary", "gripper")) -> int:
        """Cut the clients of the named servers, as a pulled network cable does.  Returns how many were cut.

        With ``refuse`` the servers also stop listening until :meth:`restore_connections`, so the
        client's reconnection attempts are refused.  (``ur-rtde`` 1.6.5's control interface retries
        its reconnection without end when the reconnection succeeds, and eventually crashes.)
        """
        with self.ctrl.lock:
            tail = " and refusing new ones" if refuse else ""
            self.ctrl.event(f"fault: dropping connections of {', '.join(servers)}{tail}")
        chosen = [s for s in self._servers if s.name in servers]
        if refuse:  # refuse everywhere first, so no reconnection slips in between
            for s in chosen:
                s.refuse()
        return sum(s.drop_connections() for s in chosen)

    def restore_connections(self) -> None:
        """Listen again after :meth:`drop_connections` with ``refuse``."""
        for s in self._servers:
            s.accept_again()
        with self.ctrl.lock:
            self.ctrl.event("fault cleared: accepting connections again")

    def stall(self, stalled: bool = True) -> None:
        """Stop (or resume) sending RTDE data packages, as a hung controller would."""
        self.rtde.stalled = stalled
        with self.ctrl.lock:
            self.ctrl.event(f"fault: controller {'stalled' if stalled else 'resumed'}")

    # ------------------------------------------------------------------ world access
    def set_object_under_cup(self, present: bool) -> None:
        """Whether the emulated cup is on an object (the vacuum switch closes when the valve opens)."""
        with self.ctrl.lock:
            self.world.hand.object_under_cup = bool(present)  # type: ignore[attr-defined]

    def set_rod_obstacle(self, extension: float | None) -> None:
        """A surface the rod meets at ``extension`` metres (None: free stroke)."""
        with self.ctrl.lock:
            self.world.hand.rod_obstacle = extension  # type: ignore[attr-defined]

    def set_gripper_object(self, width: float | None) -> None:
        """An object of ``width`` metres between the fingers (None: nothing to grasp)."""
        with self.ctrl.lock:
            self.world.gripper.object_width = width

    def state(self) -> dict[str, Any]:
        """A snapshot for tests and tools: joints, I/O, program, safety, errors, events, loop timing."""
        with self.ctrl.lock:
            c = self.ctrl
            q, qd = self.world.joint_state()
            return {
                "t": c.t, "q": q.tolist(), "qd": qd.tolist(), "target_q": c.motion.q.tolist(),
                "motion_mode": c.motion.mode,
                "digital_outputs": c.digital_outputs, "digital_inputs": self.world.digital_in(),
                "program": c.program.name if c.program is not None else None,
                "commands_seen": {str(k): n for k, n in c.program.commands_seen.items()} if c.program else {},
                "safety_mode": c.safety.mode, "robot_mode": c.safety.robot_mode,
                "gripper_width": self.world.gripper.width(),
                "errors": list(c.errors), "events": list(c.events),
                "servo_gap_max": c.servo_gap_max, "servo_count": c.servo_count,
                "max_late": self.max_late, "overruns": self.overruns, "ticks": self.ticks,
                "rate": c.config.rate,
            }

    def reset_servo_stats(self) -> None:
        """Forget the servo-command timing and the control loop's lateness (e.g. after start-up)."""
        with self.ctrl.lock:
            self.ctrl.reset_servo_stats()
            self.max_late = 0.0

    def world_call(self, method: str, args: list[Any]) -> Any:
        """Call the world's ``rpc(method, *args)`` under the controller's lock (between two control
        periods): the PyBullet world's camera and oracle (``robots.ur.emulator.sim_world``)."""
        rpc = getattr(self.world, "rpc", None)
        if rpc is None:
            raise ValueError(f"the emulator's world ({type(self.world).__name__}) answers no world calls")
        with self.ctrl.lock:
            return rpc(method, *args)
