"""Entry point of :class:`~robots.ur.emulator.emulator.EmulatorProcess`'s child.

Usage: ``python -m robots.ur.emulator.child SPEC`` (SPEC: JSON, see ``serve_rpc``).
"""

from __future__ import annotations

import json
import logging
import sys

from robots.ur.emulator.emulator import serve_rpc


def main() -> int:
    spec = json.loads(sys.argv[1])
    logging.basicConfig(level=spec.get("log_level", logging.WARNING), stream=sys.stderr,
                        format=f"emulator[{spec.get('host')}] %(levelname)s %(message)s")
    return serve_rpc(spec, sys.stdin.buffer, sys.stdout.buffer)


if __name__ == "__main__":
    raise SystemExit(main())
