"""source_revision: the commit a model was trained with, "+changes" when tracked files differ, None
outside a git checkout or without git."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from cell.training.revision import source_revision


def git(folder: Path, *args: str) -> str:
    return subprocess.run(["git", "-c", "user.name=test", "-c", "user.email=test@example.com", *args], cwd=folder,
                          capture_output=True, text=True, check=True).stdout.strip()


@pytest.fixture
def repository(tmp_path: Path, monkeypatch) -> Path:
    """A git repository of one commit, in a folder no repository above it is looked for from."""
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))
    folder = tmp_path / "repo"
    folder.mkdir()
    git(folder, "init", "-q")
    (folder / "trainer.py").write_text("steps = 10\n")
    git(folder, "add", "trainer.py")
    git(folder, "commit", "-q", "-m", "first")
    return folder


def test_a_clean_checkout_is_its_short_commit_and_untracked_files_do_not_count(repository):
    commit = git(repository, "log", "-1", "--format=%h")
    (repository / "notes.txt").write_text("not tracked")
    assert source_revision(repository) == commit


def test_a_changed_tracked_file_adds_changes(repository):
    commit = git(repository, "log", "-1", "--format=%h")
    (repository / "trainer.py").write_text("steps = 20\n")
    assert source_revision(repository) == f"{commit}+changes"


def test_outside_a_checkout_and_without_git_it_is_unknown(repository, monkeypatch):
    plain = repository.parent / "plain"
    plain.mkdir()
    assert source_revision(plain) is None
    monkeypatch.setenv("PATH", str(repository.parent / "no-programs-here"))
    assert source_revision(repository) is None
