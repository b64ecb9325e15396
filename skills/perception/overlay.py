"""Pictures of an affordance map, its Φ and the decision taken, for run reports and debugging.

The picture is the camera's RGB image blended with the map as a heat map (blue 0 -> red 1, more
opaque where the map is higher), with the map's maximum p_M (white cross), the region around it
(green contour, yellow bounding box), the other peaks (magenta circles) and, top left, the decision
the tree took after judging the map (:class:`Decision`: lift, push, ... with its lift point as a
cyan ring or its push as a cyan arrow) above the numbers Φ, Φ_f, Φ_d, v_M and σ.  Φ is shown
against the threshold, but the label is the decision: a tree may push although Φ is above the
threshold (the last lift failed there) or stop although it is below.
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
        """The first line of the overlay, e.g. ``"decision: PUSH (direction 3)"``."""
        return f"decision: {self.action.upper()}" + (f" ({self.detail})" if self.detail else "")


def draw_phi_overlay(
    rgb: np.ndarray, affordance: np.ndarray, result: PhiResult, title: str = "", decision: Decision | None = None
) -> np.ndarray:
    """The overlay picture, uint8 HxWx3 in RGB order (like the camera's ``rgb``, HxWx3 uint8), with
    ``decision`` (when given) as its label and marks."""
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
    lines = [title] if title else []
    if decision is not None:
        lines.append(decision.label)
    lines += [
        f"Phi = {result.phi:.3f} ({'above' if result.above_threshold else 'below'} the threshold)",
        f"Phi_f = {result.phi_f:.3f}  sigma = {result.sigma:.4f}",
        f"Phi_d = {result.phi_d:.3f}  peaks = {len(result.other_peaks)}",
        f"v_M = {result.v_max:.3f}",
    ]
    _write_lines(picture, lines)
    return picture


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


def _write_lines(picture: np.ndarray, lines: list[str]) -> None:
    """Write ``lines`` top-left, white on a dark translucent band, scaled to the picture's width."""
    scale = max(0.35, picture.shape[1] / 1280)
    thickness = 1 if scale < 0.8 else 2
    (_, text_height), baseline = cv2.getTextSize("Ag", _FONT, scale, thickness)
    step = text_height + baseline + 4
    widths = [cv2.getTextSize(line, _FONT, scale, thickness)[0][0] for line in lines]
    band = picture[: step * len(lines) + 6, : max(widths) + 12]
    band[:] = (band * 0.35).astype(np.uint8)
    for i, line in enumerate(lines):
        cv2.putText(
            picture, line, (6, 4 + text_height + i * step), _FONT, scale, _WHITE, thickness, cv2.LINE_AA
        )
