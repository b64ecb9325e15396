"""The pictures a run writes: GIF timing and views, overlays labelled with decisions, tree PNGs."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from PIL import Image

from cell.cell import Cell
from cell.commands.run import run_scenario
from cell.recording import FILM_PERIOD, FRAME_MS, VIEW_SIZE, RunRecorder
from cell.report import render_tree_png, tree_dot
from cell.scenario import parse_scenario
from cell.trees import build_tree
from skills.perception.overlay import Decision, draw_phi_overlay
from skills.perception.phi import evaluate_phi

SCENE = """
name: one box
tree: active_pick_and_sort
seed: 3
policy: random
sort: {red: left}
objects:
  - {name: r, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.45, 0.05]}
limits: {max_operations: 1}
"""


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pictures")
    scene = folder / "one_box.yaml"
    scene.write_text(SCENE)
    report = run_scenario(scene, report_dir=folder / "report", live=False)
    return folder / "report", report


def test_the_gif_plays_each_frame_for_its_delay_and_shows_two_views(report_dir):
    folder, report = report_dir
    with Image.open(folder / "run.gif") as gif:
        assert gif.size[0] == 2 * VIEW_SIZE[0] and gif.size[1] > VIEW_SIZE[1]
        delays = []
        for i in range(gif.n_frames):
            gif.seek(i)
            delays.append(gif.info["duration"])
    # one frame per FILM_PERIOD simulated seconds since the recorder started (the scene settles
    # for about a second before), each shown FRAME_MS (identical frames are merged, their delays added)
    filmed = sum(delays) / FRAME_MS
    assert report["sim_seconds"] / FILM_PERIOD - 6 <= filmed <= report["sim_seconds"] / FILM_PERIOD + 1
    assert all(d > 0 and d % FRAME_MS == 0 for d in delays), delays
    with Image.open(folder / "run.gif") as gif:
        gif.seek(gif.n_frames - 1)
        last = np.asarray(gif.convert("RGB"))
    top, overview = last[: VIEW_SIZE[1], : VIEW_SIZE[0]], last[: VIEW_SIZE[1], VIEW_SIZE[0]:]
    assert not np.array_equal(top, overview)
    assert (overview.std(axis=(0, 1)) > 10).all(), "the overview shows a scene, not a blank"


def test_overlays_name_the_decision_taken(tmp_path):
    """A touching pair: Φ passes, the lift on the junction fails, the map is cleared there, Φ drops
    and the tree pushes; each overlay names the decision taken."""
    pair = {"name": "red pair", "tree": "active_pick_and_sort", "seed": 7, "policy": "random",
            "sort": {"red": "left"}, "limits": {"max_operations": 2},
            "objects": [{"name": n, "shape": "box", "class": "red", "size": [0.05, 0.05, 0.04], "position": [0.46, y]}
                        for n, y in (("a", 0.055), ("b", 0.105))]}
    with Cell(parse_scenario(pair, "<red pair>")) as cell:
        recorder = RunRecorder(cell, tmp_path, film=False)
        report = cell.run()
        assert recorder.write_animation() is None  # nothing filmed
    assert [e["event"] for e in report["events"] if e["event"] in ("phi", "lift_attempt", "push")] == [
        "phi", "lift_attempt", "phi", "push"]
    first, second = report["phi_history"]
    assert first > 0.85 > second
    assert recorder.labels == ["decision: LIFT (a red object)", "decision: PUSH (7.7 cm along the arrow)"]
    assert sorted(p.name for p in (tmp_path / "overlays").iterdir()) == ["decision_000.png", "decision_001.png"]


def test_the_report_writes_only_the_tree_png_and_says_nothing(report_dir, capsys, tmp_path):
    folder, _ = report_dir
    assert (folder / "tree.png").is_file() == (shutil.which("dot") is not None)
    assert not list(folder.glob("tree.dot")) and not list(folder.glob("tree.svg"))
    if shutil.which("dot") is None:
        pytest.skip("Graphviz's dot is not installed")
    render_tree_png(build_tree("active_pick_and_sort", "pick-and-sort"), tmp_path)
    assert capsys.readouterr().out == ""
    assert [p.name for p in tmp_path.iterdir()] == ["tree.png"]


def test_tree_pictures_spell_out_the_marks_fonts_lack():
    dot = tree_dot(build_tree("active_pick_and_sort", "pick-and-sort"))
    assert "[memory] active pick and sort" in dot
    assert dot.isascii()


def test_verdicts_do_not_read_as_bin_names(report_dir):
    _, report = report_dir
    verdicts = {o["verdict"] for o in report["objects"].values()}
    assert verdicts and not verdicts & {"left", "right", "right bin", "wrong bin"}
    assert verdicts <= {"in its bin", "in another bin", "on the table", "out of the workspace", "dropped",
                        "in the hand", "removed"}


def test_an_overlay_with_a_decision_shows_it_and_its_marks():
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 255, (120, 160, 3), dtype=np.uint8)
    affordance = np.zeros((120, 160), np.float32)
    affordance[50:70, 60:90] = 1.0
    result = evaluate_phi(affordance)
    plain = draw_phi_overlay(rgb, affordance, result)
    push = Decision("push", "the last lift failed", pixel=(100, 20), end_pixel=(100, 60))
    assert push.label == "decision: PUSH (the last lift failed)"
    pushed = draw_phi_overlay(rgb, affordance, result, decision=push)
    changed = np.any(pushed != plain, axis=2)
    assert changed[98:103, 25:55].any(), "the push arrow is drawn along its path"
    assert not changed[110:, 100:].any(), "nothing else moves"
