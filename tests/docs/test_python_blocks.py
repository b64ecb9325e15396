"""Every Python block of the documentation runs, as written, from the repository root.

The blocks of docs/embedding.md and docs/writing-trees.md (and the others) are whole programs: each
runs in a fresh interpreter and must exit 0.  A block shown from a file (``--8<-- "FILE"``) runs
that file's text.  A block that talks to ``pickcell serve`` at its default address (docs/line.md)
runs against one served here, on a free loopback port, the URL in the block changed to it.
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator

import pytest

from tests.docs.pages import ROOT, python_blocks

BLOCKS = python_blocks()
#: The address ``pickcell serve`` listens on by default, and the scenario a block talking to it is served.
SERVE_URL = "opc.tcp://127.0.0.1:4840"
SERVED_SCENARIO = "scenarios/line/toy_blocks.yaml"


def _id(index: int) -> str:
    block = BLOCKS[index]
    same_page = [b for b in BLOCKS[:index] if b.page == block.page]
    return f"{block.page.name}-{len(same_page) + 1}"


def test_the_embedding_and_tree_writing_pages_have_python_blocks():
    pages = {block.page.name for block in BLOCKS}
    assert {"embedding.md", "writing-trees.md", "gymnasium.md"} <= pages


@pytest.mark.slow
@pytest.mark.parametrize("index", range(len(BLOCKS)), ids=[_id(i) for i in range(len(BLOCKS))])
def test_a_python_block_runs(index):
    block = BLOCKS[index]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)}
    with contextlib.ExitStack() as stack:
        text = block.text
        if SERVE_URL in text:
            text = text.replace(SERVE_URL, stack.enter_context(served(env)))
        done = subprocess.run([sys.executable, "-c", text], cwd=ROOT, env=env, capture_output=True, text=True,
                              timeout=600)
    assert done.returncode == 0, (f"{block.where}, block {_id(index)}: exit {done.returncode}\n{block.text}\n"
                                  f"{done.stdout[-2000:]}\n{done.stderr[-3000:]}")


@contextlib.contextmanager
def served(env: dict) -> Iterator[str]:
    """``pickcell serve`` of :data:`SERVED_SCENARIO` on a free port of 127.0.0.1, as fast as it computes;
    its URL.  Stopped with SIGTERM (the cell halted safely) at the end."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        url = f"opc.tcp://127.0.0.1:{s.getsockname()[1]}"
    with tempfile.TemporaryFile("w+") as log:
        server = subprocess.Popen([sys.executable, "-m", "cell.cli", "serve", SERVED_SCENARIO, "--opcua", url,
                                   "--speed", "max"], cwd=ROOT, env={**env, "PYTHONUNBUFFERED": "1"}, stdout=log,
                                  stderr=subprocess.STDOUT, text=True)
        try:
            deadline = time.monotonic() + 120
            while "\nserving " not in "\n" + said(log):
                assert server.poll() is None and time.monotonic() < deadline, f"no server:\n{said(log)}"
                time.sleep(0.2)
            yield url
        finally:
            server.terminate()
            server.wait(timeout=60)


def said(log) -> str:
    log.seek(0)
    return log.read()
