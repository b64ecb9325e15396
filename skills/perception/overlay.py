"""Pictures of an affordance map, its Φ and the decision taken, for run reports and debugging.

The picture is the camera's RGB image blended with the map as a heat map (blue 0 -> red 1, more
opaque where the map is higher), with the map's maximum p_M (white cross), the region around it
(green contour, yellow bounding box), the other peaks (magenta circles) and the decision the tree
took after judging the map (:class:`Decision`: its lift point as a cyan ring or its push as a cyan
arrow).  The words are in a panel of their own under the image (no pixel of the scene is covered):
the title, the decision (lift, push, ... and why), then Φ, Φ_f, Φ_d, v_M and σ.  Φ is shown against
the threshold, but the label is the decision: a tree may push although Φ is above the threshold
(the last lift failed there) or lift although it is below (no push policy, the push cap reached).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from skills.perception.phi import PhiResult, sanitize_affordance

_FONT = cv2.FONT_HERSHEY_SIMPLEX
_WHITE, _BLACK = (255, 255, 255), (0, 0, 0)
_GREEN, _YELLOW, _MAGENTA, _CYAN = (0, 255, 0), (255, 220, 0), (255, 0, 255), (0, 255, 255)


@dataclass(frozen=True)
class Decision:
    """What the tree did after judging a map, as the overlay shows it.

    Attributes:
        action: the operation, e.g. "lift", "push", "stop" (written in capitals).
        detail: a short note after it (why, or what it aimed at); may be empty.
        pixel: (row, col) of the chosen lift point or of the push's start, or None.
        end_pixel: (row, col) where a push ends (drawn as an arrow from ``pixel``), or None.
        finger_pixels: (row, col) of the two finger pads where a suction lift turns the fingers to
            the face under the cup (drawn as a yellow bar across the ring), or None.
    """

    action: str
    detail: str = ""
    pixel: tuple[float, float] | None = None
    end_pixel: tuple[float, float] | None = None
    finger_pixels: tuple[tuple[float, float], tuple[float, float]] | None = None

    @property
    def label(self) -> str:
        """The decision as the overlay writes it, e.g. ``"decision: PUSH (direction 3)"``."""
        return f"decision: {self.action.upper()}" + (f" ({self.detail})" if self.detail else "")


def draw_phi_overlay(
    rgb: np.ndarray, affordance: np.ndarray, result: PhiResult, title: str = "", decision: Decision | None = None
) -> np.ndarray:
    """The overlay picture, uint8 (H + panel)xWx3 in RGB order: the camera's ``rgb`` (HxWx3 uint8)
    blended with the map and marked in its top H rows, the text panel (:func:`text_panel`) under
    it, with ``decision`` (when given) as its label and marks."""
    s = sanitize_affordance(affordance)
    rgb = np.asarray(rgb)
    if s.size == 0:
        raise ValueError("cannot draw an overlay of an empty affordance map")
    if rgb.shape != (*s.shape, 3) or rgb.dtype != np.uint8:
        raise ValueError(
            f"rgb must be uint8 of shape {(*s.shape, 3)} to match the affordance map, "
            f"got {rgb.dtype} {rgb.shape}"
        )
    heat = cv2.cvtColor(
        cv2.applyColorMap(np.round(s * 255).astype(np.uint8), cv2.COLORMAP_JET), cv2.COLOR_BGR2RGB
    )
    alpha = (np.float32(0.7) * s)[..., None]  # the heat map shows where the map is high
    picture = np.round(rgb * (1 - alpha) + heat * alpha).astype(np.uint8)
    marker = max(9, min(s.shape) // 30)
    if result.region_box is not None:
        box = result.region_box
        contours, _ = cv2.findContours(
            result.region_mask.astype(np.uint8),
            cv2.RETR_EXTERNAL,
            cv2.CHAIN_APPROX_SIMPLE,
            offset=(box.col, box.row),
        )
        cv2.drawContours(picture, contours, -1, _GREEN, 1, cv2.LINE_AA)
        cv2.rectangle(
            picture, (box.col, box.row), (box.col + box.width - 1, box.row + box.height - 1), _YELLOW, 1
        )
    for row, col in result.other_peaks:
        cv2.circle(picture, (col, row), marker // 2, _MAGENTA, 1, cv2.LINE_AA)
    if result.p_max is not None:
        row, col = result.p_max
        cv2.drawMarker(picture, (col, row), _BLACK, cv2.MARKER_CROSS, marker + 2, 3)
        cv2.drawMarker(picture, (col, row), _WHITE, cv2.MARKER_CROSS, marker, 1)
    if decision is not None:
        _draw_decision(picture, decision, marker)
    lines = [(title, _WHITE)] if title else []
    if decision is not None:
        lines.append((decision.label, _CYAN))
    lines += [(text, _WHITE) for text in (
        f"Phi = {result.phi:.3f} ({'above' if result.above_threshold else 'below'} the threshold)",
        f"Phi_f = {result.phi_f:.3f}  sigma = {result.sigma:.4f}   Phi_d = {result.phi_d:.3f}  "
        f"peaks = {len(result.other_peaks)}   v_M = {result.v_max:.3f}",
    )]
    return np.vstack([picture, text_panel(lines, picture.shape[1])])


def write_phi_overlay(
    path: str | Path, rgb: np.ndarray, affordance: np.ndarray, result: PhiResult, title: str = "",
    decision: Decision | None = None,
) -> Path:
    """Draw the overlay (see :func:`draw_phi_overlay`) and write it to ``path`` (PNG, JPEG, ... by
    suffix); returns ``path``."""
    path = Path(path)
    picture = draw_phi_overlay(rgb, affordance, result, title, decision)
    try:
        written = cv2.imwrite(str(path), cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))
    except cv2.error as exc:  # no encoder for the suffix
        raise OSError(f"{path}: could not write the overlay image ({exc.err})") from exc
    if not written:
        raise OSError(f"{path}: could not write the overlay image (missing or read-only folder?)")
    return path


def _draw_decision(picture: np.ndarray, decision: Decision, marker: int) -> None:
    """The decision's marks: a ring on the lift point (cyan, black-edged) with the fingers' closing
    axis across it where they turn to the face (yellow), an arrow along the push (cyan)."""
    if decision.pixel is None:
        return
    start = (int(round(decision.pixel[1])), int(round(decision.pixel[0])))  # cv2 points are (x, y)
    if decision.finger_pixels is not None:
        pads = [(int(round(c)), int(round(r))) for r, c in decision.finger_pixels]
        for colour, width in ((_BLACK, 4), (_YELLOW, 2)):
            cv2.line(picture, pads[0], pads[1], colour, width, cv2.LINE_AA)
        for pad in pads:
            cv2.circle(picture, pad, max(2, marker // 3), _YELLOW, -1, cv2.LINE_AA)
    if decision.end_pixel is None:
        for colour, width in ((_BLACK, 3), (_CYAN, 1)):
            cv2.circle(picture, start, marker, colour, width, cv2.LINE_AA)
        return
    end = (int(round(decision.end_pixel[1])), int(round(decision.end_pixel[0])))
    for colour, width in ((_BLACK, 4), (_CYAN, 2)):
        cv2.arrowedLine(picture, start, end, colour, width, cv2.LINE_AA, tipLength=0.2)


#: Background of the text panels (dark grey), RGB.
PANEL_RGB = (32, 32, 32)


def fitted_lines(text: str, width: int, scale: float, thickness: int = 1) -> list[str]:
    """``text`` broken at spaces into lines no wider than ``width`` pixels in OpenCV's Hershey simplex
    font at ``scale`` (a word wider than that stays whole, on a line of its own)."""
    lines: list[str] = []
    for word in text.split(" "):
        line = f"{lines[-1]} {word}" if lines else word
        if lines and cv2.getTextSize(line, _FONT, scale, thickness)[0][0] <= width:
            lines[-1] = line
        else:
            lines.append(word)
    return lines


def text_panel(lines: list[tuple[str, tuple[int, int, int]]], width: int, scale: float | None = None) -> np.ndarray:
    """A uint8 panel ``width`` pixels wide (RGB, :data:`PANEL_RGB`) with ``lines`` of (text, RGB colour)
    one under the other, each broken to fit (:func:`fitted_lines`); the font scales with ``width``
    unless ``scale`` is given."""
    scale = scale if scale is not None else max(0.35, width / 1280)
    thickness = 1 if scale < 0.8 else 2
    (_, text_height), baseline = cv2.getTextSize("Ag", _FONT, scale, thickness)
    step = text_height + baseline + 4
    rows = [(piece, colour) for text, colour in lines for piece in fitted_lines(text, width - 12, scale, thickness)]
    panel = np.empty((step * len(rows) + 8, width, 3), np.uint8)
    panel[:] = PANEL_RGB
    for i, (text, colour) in enumerate(rows):
        cv2.putText(panel, text, (6, 4 + text_height + i * step), _FONT, scale, colour, thickness, cv2.LINE_AA)
    return panel
