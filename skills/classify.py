"""Sort class of the object at a pixel, from the colour of the RGB patch around it (OpenCV HSV).

The cell's objects are colour-coded by class.  The classifier looks only at the image: it takes the
saturated pixels in a disc around the lift point and votes by hue against a table of class hues,
so it works the same on camera images from the simulator and from hardware (recalibrate the hues
for real lighting by passing another table).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

#: Class -> hue on OpenCV's 0..180 scale.
DEFAULT_HUES: dict[str, float] = {"red": 0.0, "yellow": 27.0, "green": 62.0, "blue": 113.0}
#: Pixels less saturated or darker than these (0..255) carry no colour (table, shadows).
MIN_SATURATION = 90
MIN_VALUE = 50


@dataclass(frozen=True)
class Classification:
    """The class voted for, the fraction of coloured pixels that voted for it, and how many voted."""

    cls: str | None
    confidence: float
    votes: int


def class_mask(rgb: np.ndarray, cls: str, hues: dict[str, float] = DEFAULT_HUES) -> np.ndarray:
    """HxW bool: coloured pixels of ``rgb`` (uint8 RGB) whose nearest class hue is ``cls``'s."""
    if cls not in hues:
        raise ValueError(f"unknown class {cls!r} (known: {', '.join(hues)})")
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV)
    coloured = (hsv[..., 1] >= MIN_SATURATION) & (hsv[..., 2] >= MIN_VALUE)
    nearest = _nearest_class(hsv[..., 0].astype(float), hues)
    return coloured & (nearest == list(hues).index(cls))


def _nearest_class(pixel_hues: np.ndarray, hues: dict[str, float]) -> np.ndarray:
    """Index (into ``hues``) of the class hue nearest each hue of ``pixel_hues`` (circular, 0..180)."""
    centres = np.array(list(hues.values()))
    distance = np.abs(pixel_hues[..., None] - centres)
    return np.argmin(np.minimum(distance, 180.0 - distance), axis=-1)


def classify_colour(rgb: np.ndarray, pixel: tuple[int, int], radius_px: int = 8,
                    hues: dict[str, float] = DEFAULT_HUES) -> Classification:
    """Class of the object under ``pixel`` (row, col) of ``rgb`` (uint8 HxWx3, RGB order).

    Returns ``cls=None`` when fewer than 5 coloured pixels lie within ``radius_px``.
    """
    h, w = rgb.shape[:2]
    row, col = int(pixel[0]), int(pixel[1])
    r0, r1, c0, c1 = max(0, row - radius_px), min(h, row + radius_px + 1), max(0, col - radius_px), \
        min(w, col + radius_px + 1)
    patch = cv2.cvtColor(np.ascontiguousarray(rgb[r0:r1, c0:c1]), cv2.COLOR_RGB2HSV)
    rr, cc = np.mgrid[r0:r1, c0:c1]
    disc = (rr - row) ** 2 + (cc - col) ** 2 <= radius_px**2
    coloured = disc & (patch[..., 1] >= MIN_SATURATION) & (patch[..., 2] >= MIN_VALUE)
    pixel_hues = patch[..., 0][coloured].astype(float)
    if pixel_hues.size < 5:
        return Classification(None, 0.0, int(pixel_hues.size))
    names = list(hues)
    counts = np.bincount(_nearest_class(pixel_hues, hues), minlength=len(names))
    best = int(np.argmax(counts))
    return Classification(names[best], float(counts[best] / pixel_hues.size), int(pixel_hues.size))
