"""The pages themselves: generated sections current, pictures present and small, no lab notebook."""

from __future__ import annotations

import re

import yaml

from tests.docs.pages import DOCS, PAGES, ROOT, blocks


def test_the_key_table_of_the_scenario_page_is_the_generated_one():
    from cell.scenario.keys import PAGE, page_with_table

    text = PAGE.read_text(encoding="utf-8")
    assert PAGE == DOCS / "scenarios.md"
    assert page_with_table(text) == text, "run: python -m cell.scenario.keys --write-docs"
    for key in ("cell.camera.sensor", "perception.weights.policy", "goal.objects", "backend.kind", "objects[].name"):
        assert f"| `{key}` |" in text


def test_the_tree_reference_page_is_the_generated_one():
    from cell.reference import PAGE, page_with_reference

    text = PAGE.read_text(encoding="utf-8")
    assert PAGE == DOCS / "tree-reference.md"
    assert page_with_reference(text) == text, "run: pickcell reference --write-docs"


def test_every_page_is_in_the_site_navigation():
    config = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    listed = set(re.findall(r":\s*([\w-]+\.md)\s*$", config, re.M))
    assert listed == {page.name for page in DOCS.glob("*.md")}


def test_the_readme_is_short_and_shows_the_picture():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 200
    for picture in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", readme):
        assert (ROOT / picture).is_file(), picture
    assert "docs/images/demo-run.png" in readme


def test_the_pictures_exist_and_are_small():
    shown = set()
    for page in DOCS.glob("*.md"):
        shown |= {DOCS / p for p in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", page.read_text(encoding="utf-8"))}
    assert shown, "the pages show pictures"
    for picture in shown:
        assert picture.is_file(), picture
        assert picture.stat().st_size < 300_000, f"{picture}: keep pictures under 300 kB"
    assert shown == set((DOCS / "images").glob("*.png")), "every committed picture is shown, every shown one committed"


def test_no_commit_hashes_on_user_pages():
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        hashes = [w for w in re.findall(r"\b[0-9a-f]{7,40}\b", text) if re.search(r"\d", w) and re.search("[a-f]", w)]
        assert not hashes, f"{page.relative_to(ROOT)}: commit hashes belong in git, not on a user page: {hashes}"


def test_the_real_cell_example_names_only_known_settings():
    from cell.backends.ur import URSettings
    from cell.settings import declared

    UR_KEYS = set(declared(URSettings))
    page = DOCS / "real-cell.md"
    examples = [yaml.safe_load(b.text) for b in blocks(page) if b.language == "yaml"]
    backend = next(e["backend"] for e in examples if isinstance(e, dict) and "backend" in e)
    assert backend["kind"] == "ur"
    assert set(backend["settings"]) <= set(UR_KEYS), set(backend["settings"]) - set(UR_KEYS)
    assert set(backend["settings"]) >= {"host", "workspace_box", "camera_serial", "calibration"}


def test_the_write_commands_rewrite_the_pages(tmp_path, monkeypatch, capsys):
    import cell.reference
    import cell.scenario.keys
    from cell.cli import main

    writers = ((cell.reference, "tree-reference.md", lambda: main(["reference", "--write-docs"])),
               (cell.scenario.keys, "scenarios.md", lambda: cell.scenario.keys.main(["--write-docs"])))
    for module, page, command in writers:
        copy = tmp_path / page
        stale = (DOCS / page).read_text(encoding="utf-8").replace("| `", "| `stale", 1).replace("- `", "- `stale", 1)
        copy.write_text(stale, encoding="utf-8")
        monkeypatch.setattr(module, "PAGE", copy)
        assert command() == 0
        assert copy.read_text(encoding="utf-8") == (DOCS / page).read_text(encoding="utf-8")
        assert str(copy) in capsys.readouterr().out
