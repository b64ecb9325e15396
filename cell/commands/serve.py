"""``pickcell serve``: a scenario's cell as a line's cell, commanded over OPC UA (see docs/line.md).
``cell.cli`` declares its arguments; the line itself is :mod:`cell.line`.

::

    pickcell serve SCENARIO [--opcua opc.tcp://127.0.0.1:4840] [--users FILE] [--report DIR]
    pickcell serve --make-certificate [--certificate FILE --private-key FILE]
    pickcell serve --users FILE --add-user NAME --role operator|viewer      (the password on stdin)

The line ticks on its own thread (at the wall clock's pace, or ``--speed max``); the server runs on
the main thread's asyncio loop until SIGINT or SIGTERM.  Then the cell is stopped safely (the tree
halts, the arm brakes and settles, the hand holds what it holds), ``--report DIR`` gets the shift's
``report.json``, and the process ends; its last line says how still the arm was.  A killed process
(SIGKILL) takes the simulated cell with it; on ``ur`` and ``ur-emulated`` the servo-streaming child
(``robots.ur.streamer``) sees its parent go and stops the arm, and the emulator ends with its pipe.
"""

from __future__ import annotations

import argparse
import asyncio
import getpass
import json
import logging
import signal
import sys
import time
from pathlib import Path

from cell.errors import UserError
from cell.scenario import load_scenario

DEFAULT_URL = "opc.tcp://127.0.0.1:4840"
DEFAULT_CERTIFICATE = Path("pickcell-opcua/server_cert.der")
DEFAULT_PRIVATE_KEY = Path("pickcell-opcua/server_key.pem")
#: The interpreter's thread switch interval while serving, s.
SWITCH_INTERVAL = 0.0005


def serve_command(args: argparse.Namespace) -> int:
    """Run ``pickcell serve`` (see the module docstring)."""
    from cell.line.security import UserFile, make_certificate, needs_security

    if args.make_certificate:
        make_certificate(args.certificate, args.private_key, args.hostname)
        print(f"wrote {args.certificate} and {args.private_key}")
        return 0
    if args.add_user:
        if not args.users:
            raise UserError("--add-user needs --users FILE")
        prompt = f"password for {args.add_user}: "
        password = getpass.getpass(prompt) if sys.stdin.isatty() else sys.stdin.readline().rstrip("\n")
        UserFile(args.users).add(args.add_user, args.role, password)
        print(f"{args.users}: {args.add_user} ({args.role})")
        return 0
    if not args.scenario:
        raise UserError("pickcell serve: give a SCENARIO (or --make-certificate, or --users FILE --add-user NAME)")
    scenario = load_scenario(args.scenario)  # a bad file is refused before the cell's imports (seconds)
    try:
        import asyncua  # noqa: F401
    except ImportError:
        raise UserError("pickcell serve needs the OPC UA package of the 'line' extra: pip install 'pickcell[line]'") \
            from None
    secure = needs_security(args.opcua, args.users)
    users = None
    if secure:
        if not args.users:
            raise UserError(f"--opcua {args.opcua} is not a loopback address: give --users FILE (operators, viewers)")
        if not Path(args.users).is_file():
            raise UserError(f"--users {args.users}: no such file (add users with --users FILE --add-user NAME)")
        users = UserFile(args.users)
        for path in (args.certificate, args.private_key):
            if not Path(path).is_file():
                raise UserError(f"{path}: no such file; make the server's certificate with pickcell serve "
                                "--make-certificate (or give --certificate and --private-key)")
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    logging.getLogger("pickcell.serve").setLevel(logging.INFO)
    from cell.line.line import Line

    line = Line(scenario, seed=args.seed, backend=args.backend, count_compute=not args.free_compute)
    # The cell ticks on its thread without a pause at --speed max: let the server's thread have the
    # interpreter within half a millisecond of asking (Python's default is 5 ms), so calls stay quick.
    sys.setswitchinterval(SWITCH_INTERVAL)
    line.on_event(_print_event)
    try:
        asyncio.run(_serve(line, args, users, secure))
    finally:
        speed = line.halt("the server was stopped")
        try:
            if args.report:
                folder = Path(args.report)
                folder.mkdir(parents=True, exist_ok=True)
                (folder / "report.json").write_text(json.dumps(line.report(), indent=1, default=str))
                print(f"report: {folder / 'report.json'}")
        finally:
            line.close()
    print(f"stopped: the cell is halted, the arm braked (largest joint speed {speed:.4f} rad/s)", flush=True)
    if line.failure is not None:
        print(f"the line failed: {type(line.failure).__name__}: {line.failure}", file=sys.stderr)
        return 1
    return 0


async def _serve(line, args, users, secure: bool) -> None:
    from cell.line.opcua_server import LineServer

    server = LineServer(line, args.opcua, users, secure, args.certificate, args.private_key, args.trust)
    await server.start()
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)
    line.run_in_thread(realtime=args.speed == "realtime")
    mode = "Basic256Sha256 SignAndEncrypt, users from " + args.users if secure else "no security (loopback bench)"
    print(f"serving {line.scenario.name} on {args.opcua} ({mode}); state {line.state.label}", flush=True)
    watch = asyncio.create_task(_watch(line, stop))
    try:
        await server.run(stop)
    finally:
        watch.cancel()
        await server.stop()


async def _watch(line, stop: asyncio.Event) -> None:
    """End the server when the line's thread failed."""
    while not stop.is_set():
        if line.failure is not None:
            stop.set()
        await asyncio.sleep(0.2)


def _print_event(event: dict) -> None:
    if event["event"] in ("state", "order_started", "order_ended", "handoff", "bin_full", "bin_emptied", "refused"):
        fields = " ".join(f"{k}={v}" for k, v in event.items() if k not in ("t", "event", "lines"))
        print(f"[{time.strftime('%H:%M:%S')} t={event['t']:.1f}s] {event['event']} {fields}", flush=True)
