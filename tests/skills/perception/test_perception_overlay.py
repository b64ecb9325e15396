"""Overlay pictures of an affordance map and its Φ."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from skills.perception.overlay import Decision, draw_phi_overlay, write_phi_overlay
from skills.perception.phi import evaluate_phi


@pytest.fixture(scope="module")
def scene():
    rows, cols = np.mgrid[0:240, 0:320]
    affordance = np.maximum(
        np.exp(-((rows - 120.0) ** 2 + (cols - 150.0) ** 2) / 200), 0.6 * np.exp(-((cols - 250.0) ** 2) / 100)
    )
    rgb = np.full((240, 320, 3), 90, np.uint8)
    return rgb, affordance, evaluate_phi(affordance)


def test_draws_marks_and_text(scene):
    rgb, affordance, result = scene
    picture = draw_phi_overlay(rgb, affordance, result, title="test")
    assert picture.shape[0] > rgb.shape[0] and picture.shape[1:] == rgb.shape[1:] and picture.dtype == np.uint8
    row, col = result.p_max
    assert tuple(picture[row, col]) == (255, 255, 255)  # the white cross on p_M
    assert (picture[5:60, 5:100] == 90).all()  # no words on the scene: the image shows through where the map is 0
    assert tuple(picture[230, 5]) == (90, 90, 90)
    assert picture[240:].max() == 255  # white words in the panel under it


def test_a_lift_that_turns_the_fingers_draws_their_closing_axis(scene):
    rgb, affordance, result = scene
    pads = ((200.0, 40.0), (200.0, 100.0))  # away from the map's marks
    lift = Decision("lift", pixel=(200.0, 70.0), finger_pixels=pads)
    picture = draw_phi_overlay(rgb, affordance, result, decision=lift)
    plain = draw_phi_overlay(rgb, affordance, result, decision=Decision("lift", pixel=(200.0, 70.0)))
    yellow = (picture[..., 0] > 200) & (picture[..., 1] > 180) & (picture[..., 2] < 80)
    assert yellow[200, 45] and yellow[200, 95], "the bar between the pads"
    assert not ((plain[..., 0] > 200) & (plain[..., 1] > 180) & (plain[..., 2] < 80))[195:206, 35:106].any()


def test_writes_a_readable_png(scene, tmp_path):
    rgb, affordance, result = scene
    path = write_phi_overlay(tmp_path / "phi.png", rgb, affordance, result)
    written = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
    np.testing.assert_array_equal(written, draw_phi_overlay(rgb, affordance, result))
    with pytest.raises(OSError, match="could not write"):
        write_phi_overlay(tmp_path / "phi.unknown", rgb, affordance, result)


def test_a_map_with_nothing_to_lift_still_draws():
    blank = np.zeros((60, 80))
    picture = draw_phi_overlay(np.zeros((60, 80, 3), np.uint8), blank, evaluate_phi(blank))
    assert picture.shape[0] > 60 and picture.shape[1:] == (80, 3)
    assert not picture[:60].any(), "nothing to mark, no words on the scene"


def test_mismatched_or_empty_inputs_are_refused(scene):
    rgb, affordance, result = scene
    with pytest.raises(ValueError, match="must be uint8 of shape"):
        draw_phi_overlay(rgb[:100], affordance, result)
    with pytest.raises(ValueError, match="empty"):
        draw_phi_overlay(np.zeros((0, 0, 3), np.uint8), np.zeros((0, 0)), evaluate_phi(np.zeros((0, 0))))


def test_unwritable_path_is_named(scene, tmp_path):
    rgb, affordance, result = scene
    with pytest.raises(OSError, match="missing/phi.png: could not write"):
        write_phi_overlay(tmp_path / "missing" / "phi.png", rgb, affordance, result)
