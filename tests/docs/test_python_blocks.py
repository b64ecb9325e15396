"""Every Python block of the documentation runs, as written, from the repository root.

The blocks of docs/embedding.md and docs/writing-trees.md (and the others) are whole programs: each
runs in a fresh interpreter and must exit 0.  A block shown from a file (``--8<-- "FILE"``) runs
that file's text.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.docs.pages import ROOT, python_blocks

BLOCKS = python_blocks()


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
    done = subprocess.run([sys.executable, "-c", block.text], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, (f"{block.where}, block {_id(index)}: exit {done.returncode}\n{block.text}\n"
                                  f"{done.stdout[-2000:]}\n{done.stderr[-3000:]}")
