"""What the documentation shows: its pages, their fenced code blocks, the commands in them.

The tests of this folder run every command and every Python block these functions find, so a page
cannot show a command that does not work.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
#: Where ``--8<-- "FILE"`` lines (pymdownx.snippets) find their files, in order: mkdocs.yml's ``base_path``.
SNIPPETS = (DOCS / "examples", ROOT / "cell" / "examples")
#: Every page a user reads: the site's pages, the README, the scenarios folder's pointer.
PAGES = (*sorted(DOCS.glob("*.md")), ROOT / "README.md", ROOT / "scenarios" / "README.md")
#: Fenced blocks in these languages hold shell commands.
SHELL = ("sh", "bash", "console", "shell")
#: A shell line is a command the tests must run when it starts with one of these programs.
PROGRAMS = ("pickcell", "make", "python", "ray")

_FENCE = re.compile(r"^```([\w-]*)[^\n]*\n(.*?)^```\s*$", re.M | re.S)
_SNIPPET = re.compile(r'^--8<-- "([^"]+)"\s*$', re.M)


@dataclass(frozen=True)
class Block:
    """One fenced code block: its page, its language and its text (snippets resolved)."""

    page: Path
    language: str
    text: str

    @property
    def where(self) -> str:
        return self.page.relative_to(ROOT).as_posix()


def blocks(page: Path) -> list[Block]:
    """The fenced code blocks of ``page``, in order, with ``--8<-- "FILE"`` lines replaced by the file."""
    found = []
    for match in _FENCE.finditer(page.read_text(encoding="utf-8")):
        text = _SNIPPET.sub(lambda m: snippet(m.group(1)), match.group(2))
        found.append(Block(page, match.group(1).lower(), text))
    return found


def snippet(name: str) -> str:
    """The text of the file a ``--8<-- "name"`` line shows (the first of :data:`SNIPPETS` that has it)."""
    for folder in SNIPPETS:
        if (folder / name).is_file():
            return (folder / name).read_text(encoding="utf-8")
    raise FileNotFoundError(f"--8<-- {name!r}: in none of {[str(f) for f in SNIPPETS]}")


def commands(block: Block) -> list[str]:
    """The commands of a shell block: continuation lines joined, a ``$ `` prompt, a trailing
    ``# comment`` and a ``.venv/bin/`` prefix removed, whitespace collapsed; only lines that start
    with one of :data:`PROGRAMS`."""
    joined = re.sub(r"\\\n\s*", " ", block.text)
    found = []
    for line in joined.splitlines():
        line = re.sub(r"^\$\s+", "", line.strip())
        line = re.sub(r"\s+#.*$", "", line)
        line = re.sub(r"^\.venv/bin/", "", " ".join(line.split()))
        if line.split(" ", 1)[0] in PROGRAMS:
            found.append(line)
    return found


def documented_commands() -> dict[str, list[str]]:
    """Every command the pages show -> the pages that show it."""
    shown: dict[str, list[str]] = {}
    for page in PAGES:
        for block in blocks(page):
            if block.language in SHELL:
                for command in commands(block):
                    shown.setdefault(command, [])
                    if block.where not in shown[command]:
                        shown[command].append(block.where)
    return shown


def python_blocks() -> list[Block]:
    """Every Python block of the pages (each is run by a test)."""
    return [block for page in PAGES for block in blocks(page) if block.language == "python"]
