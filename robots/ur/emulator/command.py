"""``pickcell emulate-ur``: run the emulated UR controller in the foreground until Ctrl-C.

A dry run of a tree against the real ``ur-rtde`` client before touching an arm: start this, then
point the UR backend at the same 127.0.0.x address from another process.  ``ur-rtde`` itself always
connects to the default ports, so change ports only for other clients.
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading

from robots.ur.emulator.controller import ControllerConfig
from robots.ur.emulator.emulator import EmulatorPorts, URControllerEmulator
from robots.ur.emulator.world import World

EXIT_USER_ERROR = 2
#: Exit status after Ctrl-C (128 + SIGINT), as ``cell.cli.EXIT_INTERRUPTED``.
EXIT_INTERRUPTED = 130


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The subcommand's options (called by the ``pickcell`` parser)."""
    defaults = EmulatorPorts()
    parser.add_argument("--host", default="127.0.0.1", help="127.0.0.x address to listen on (default 127.0.0.1)")
    for name in ("rtde", "dashboard", "script", "secondary", "gripper"):
        parser.add_argument(f"--{name}-port", type=int, default=getattr(defaults, name), metavar="PORT",
                            help=f"{name} port (default {getattr(defaults, name)})")
    parser.add_argument("--frequency", type=float,
                        help="control and RTDE rate, Hz (default: 125 on CB3, 500 on e-Series)")
    parser.add_argument("--controller-version", default="3.15.7.106331", metavar="MAJOR.MINOR.BUGFIX.BUILD",
                        help="software version to report (3.x: CB3, 5.x: e-Series; default 3.15.7.106331)")
    parser.add_argument("--protective-stop-holdoff", type=float, default=5.0, metavar="S",
                        help="seconds before a protective stop may be unlocked (default 5, as on a real arm)")
    parser.add_argument("--verbose", action="store_true", help="log every event (commands, I/O, faults)")


def emulate_command(args: argparse.Namespace, stop: threading.Event | None = None, world: World | None = None) -> int:
    """Run the emulator until Ctrl-C (or ``stop`` is set): 0 when stopped by ``stop``, 130 with the line
    "... stopped (Ctrl-C)" on stderr after Ctrl-C; 2 with one line on a bad option or a busy port.

    ``world``: what the controller drives (default the joint-space model; ``pickcell emulate-ur
    --scenario`` passes the scenario's PyBullet cell, ``robots.ur.emulator.sim_world``)."""
    try:
        parts = tuple(int(p) for p in args.controller_version.split("."))
        if len(parts) != 4:
            raise ValueError
    except ValueError:
        print(f"pickcell emulate-ur: --controller-version {args.controller_version!r} is not "
              "MAJOR.MINOR.BUGFIX.BUILD", file=sys.stderr)
        return EXIT_USER_ERROR
    if args.frequency is not None and not 0 < args.frequency <= 1000:
        print(f"pickcell emulate-ur: --frequency {args.frequency} is outside (0, 1000] Hz", file=sys.stderr)
        return EXIT_USER_ERROR
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(asctime)s %(message)s")
    ports = EmulatorPorts(args.rtde_port, args.dashboard_port, args.script_port, args.secondary_port, args.gripper_port)
    config = ControllerConfig(version=parts, frequency=args.frequency,  # type: ignore[arg-type]
                              protective_stop_holdoff=args.protective_stop_holdoff)
    try:
        emu = URControllerEmulator(args.host, ports, config, world)
    except (ValueError, OSError) as error:
        print(f"pickcell emulate-ur: {error}", file=sys.stderr)
        return EXIT_USER_ERROR
    addresses = ", ".join(f"{name} {port}" for name, (_, port) in emu.addresses().items())
    stop = stop or threading.Event()
    interrupted = False
    try:  # the line first inside: a Ctrl-C the moment it is out still closes the emulator and says so
        print(f"emulated UR controller on {args.host} ({addresses}) at {emu.ctrl.config.rate:g} Hz; Ctrl-C stops it",
              flush=True)
        while not stop.wait(0.5):
            pass
    except KeyboardInterrupt:
        interrupted = True
    finally:
        emu.close()
    if interrupted:
        print(f"pickcell emulate-ur: stopped (Ctrl-C); the emulated controller on {args.host} is closed",
              file=sys.stderr, flush=True)
        return EXIT_INTERRUPTED
    return 0
