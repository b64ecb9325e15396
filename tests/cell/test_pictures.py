"""The pictures a run writes: GIF timing, views and result, overlays labelled with decisions (their
words beside the scene, not on it), tree PNGs with their key."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from PIL import Image

from cell.cell import Cell
from cell.commands.run import run_scenario
from cell.recording import (
    FILM_PERIOD,
    FRAME_MS,
    RESULT_MARGIN,
    RESULT_MS,
    STOPPED_RGB,
    SUCCESS_RGB,
    VIEW_SIZE,
    RunRecorder,
)
from cell.report import TREE_NODE_KINDS, render_tree_png, tree_dot
from cell.scenario import parse_scenario
from cell.trees import build_tree
from skills.perception.overlay import PANEL_RGB, Decision, draw_phi_overlay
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
    # for about a second before), each shown FRAME_MS (identical frames are merged, their delays
    # added), then the result, held RESULT_MS
    assert delays[-1] == RESULT_MS
    filmed = sum(delays[:-1]) / FRAME_MS
    assert report["sim_seconds"] / FILM_PERIOD - 6 <= filmed <= report["sim_seconds"] / FILM_PERIOD + 1
    assert all(d > 0 and d % FRAME_MS == 0 for d in delays), delays
    with Image.open(folder / "run.gif") as gif:
        gif.seek(gif.n_frames - 2)
        last = np.asarray(gif.convert("RGB"))
    top, overview = last[: VIEW_SIZE[1], : VIEW_SIZE[0]], last[: VIEW_SIZE[1], VIEW_SIZE[0]:]
    assert not np.array_equal(top, overview)
    assert (overview.std(axis=(0, 1)) > 10).all(), "the overview shows a scene, not a blank"


def run_touching_pair(new_cell, folder, policy: str) -> tuple[Cell, RunRecorder, dict]:
    """Two touching red boxes, two operations, recorded without a film into ``folder``."""
    pair = {"name": "red pair", "tree": "active_pick_and_sort", "seed": 7, "policy": policy,
            "sort": {"red": "left"}, "limits": {"max_operations": 2},
            "objects": [{"name": n, "shape": "box", "class": "red", "size": [0.05, 0.05, 0.04], "position": [0.46, y]}
                        for n, y in (("a", 0.055), ("b", 0.105))]}
    with new_cell(parse_scenario(pair, "<red pair>")) as cell:
        recorder = RunRecorder(cell, folder, film=False)
        report = cell.run()
        assert recorder.write_animation() is None  # nothing filmed
    return cell, recorder, report


def test_overlays_name_the_decision_taken(new_cell, tmp_path):
    """A touching pair: Φ passes, the lift on the junction fails, the map is cleared there, Φ drops
    and the tree pushes; each overlay names the decision taken."""
    _, recorder, report = run_touching_pair(new_cell, tmp_path, "random")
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


def test_the_gifs_last_frame_shows_the_result_over_the_dimmed_views(report_dir):
    folder, report = report_dir
    with Image.open(folder / "run.gif") as gif:
        gif.seek(gif.n_frames - 2)
        before = np.asarray(gif.convert("RGB")).astype(int)
        gif.seek(gif.n_frames - 1)
        result = np.asarray(gif.convert("RGB")).astype(int)
    views, inner = result[: VIEW_SIZE[1]], result[: VIEW_SIZE[1], RESULT_MARGIN: -RESULT_MARGIN]
    assert views.mean() < 0.5 * before[: VIEW_SIZE[1]].mean(), "the views are dimmed under the result"
    panel = (np.abs(inner - PANEL_RGB) <= 8).all(axis=2)
    rows = np.nonzero(panel.mean(axis=1) > 0.5)[0]
    assert rows.size >= 40, "a panel of text several lines high over the views"
    text = inner[rows.min(): rows.max() + 1]
    assert ((text > 180).all(axis=2)).sum() > 300, "white words in it"
    colour = SUCCESS_RGB if report["success"] else STOPPED_RGB
    assert (np.abs(text - colour) <= 40).all(axis=2).sum() > 50, "the verdict in its colour"


def _red_columns(view: np.ndarray) -> np.ndarray:
    red = (view[..., 0] > 150) & (view[..., 1] < 90) & (view[..., 2] < 90)
    return np.nonzero(red)[1]


def test_both_views_of_the_gif_agree_on_left_and_right(new_cell, tmp_path):
    """A red box on the arm's left (+y): on the left half of the camera view and of the cell view."""
    scene = {"name": "left box", "tree": "static_pick_and_sort", "seed": 1, "policy": "none", "sort": {"red": "left"},
             "objects": [{"name": "r", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05],
                          "position": [0.5, 0.15]}]}
    with new_cell(parse_scenario(scene, "<left box>")) as cell:
        recorder = RunRecorder(cell, tmp_path)
        cell.tick()  # films the first frame
        frame = recorder.frames[0]
    width, height = VIEW_SIZE
    for name, view in (("camera", frame[:height, :width]), ("cell", frame[:height, width:])):
        columns = _red_columns(view)
        assert columns.size > 20, f"the box shows in the {name} view"
        assert columns.max() < width / 2, f"the box is on the left of the {name} view (columns {columns.min()}..)"


def test_the_tree_picture_has_a_key_and_plain_names():
    """Every node once under its own name (py_trees' export appends '*' to a repeated name), memory
    composites with a double border, and a key to the shapes."""
    root = build_tree("active_pick_and_sort", "pick-and-sort")
    dot = tree_dot(root)
    assert "*" not in dot and "[memory]" not in dot and "\u24c2" not in dot
    names = [node.name for node in root.iterate()]
    releases = names.count("Release")  # one per grasp mode's lift, and the pinch's
    assert releases >= 2 and dot.count('label="Release"') == releases
    good = names.count("map good, no failed lift since the last push")
    assert good >= 2 and dot.count('label="map good, no failed lift since the last push"') == good
    assert 'label="map not good\\n(Inverter)"' in dot, "a decorator says what it does"
    assert "subgraph cluster_key" in dot
    for _, _, meaning in TREE_NODE_KINDS.values():
        assert meaning.replace("\n", "\\n") in dot
    memory = sum(bool(getattr(node, "memory", False)) for node in root.iterate())
    assert dot.count("peripheries=2") == memory + 1  # the composites with memory and the key's example


def test_the_overlay_words_are_under_the_scene_not_on_it():
    rng = np.random.default_rng(1)
    rgb = rng.integers(0, 255, (120, 160, 3), dtype=np.uint8)
    affordance = np.zeros((120, 160), np.float32)
    affordance[50:70, 60:90] = 1.0
    picture = draw_phi_overlay(rgb, affordance, evaluate_phi(affordance), "decision 0 | op 1 | t 1.0 s",
                               Decision("lift", "a red object; Phi below the threshold: no push policy"))
    assert picture.shape[0] > 120 + 40 and picture.shape[1:] == (160, 3)
    away = np.ones((120, 160), bool)
    away[40:80, 50:100] = False  # the map's region and its marks
    assert np.array_equal(picture[:120][away], rgb[away]), "the scene where the map is 0 is the camera's image"
    words = picture[120:]
    assert ((words > 200).all(axis=2)).sum() > 100, "the words are in the panel"


def test_a_lift_below_the_threshold_says_why_in_a_run(new_cell, tmp_path):
    """The touching pair without a push policy: the first lift fails, Φ drops below the threshold,
    the finger grasp is not good enough, and the tree lifts by suction because it cannot push."""
    cell, recorder, report = run_touching_pair(new_cell, tmp_path, "none")
    assert report["phi_history"][1] < cell.services.phi.threshold
    assert recorder.labels[:2] == ["decision: LIFT (a red object)",
                                   "decision: LIFT (a red object; Phi below the threshold: no push policy)"]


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
    changed = np.any(pushed[:120] != plain[:120], axis=2)  # the scene (the words are under it)
    assert changed[98:103, 25:55].any(), "the push arrow is drawn along its path"
    assert not changed[110:, 100:].any(), "nothing else moves"
