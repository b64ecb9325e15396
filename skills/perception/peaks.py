"""The peaks of an affordance map: p_M, the lift point Φ judges (:func:`choose_peak`), and the
other peaks whose distance from it is Φ_d (:func:`other_peaks`); ``skills.perception.phi``.

Maps here are sanitised (``skills.perception.phi.sanitize_affordance``: float32 in [0, 1]); pixels
are (row, col).
"""

from __future__ import annotations

import cv2
import numpy as np

from robots.camera_geometry import world_height_of_depth
from robots.interface import RGBDFrame
from skills.perception.geometry import valid_depth

__all__ = ["HEIGHT_TIE_M", "MAX_DIP_TESTS", "choose_peak", "other_peaks", "plateau_tops"]

#: At most this many peaks inside p_M's region, the nearest, get the dip test (a bound for noisy maps).
MAX_DIP_TESTS = 64

#: Tied faces whose tops lie within this of the highest one's count as equally high (metres): the
#: step between objects lying on the table and one resting on them is a box's height, ≥ 2 cm.
HEIGHT_TIE_M = 0.01


def choose_peak(s: np.ndarray, tie: float, frame: RGBDFrame | None = None) -> tuple[tuple[int, int], np.ndarray]:
    """p_M of the sanitised map ``s`` (some value positive) and its plateau (bool HxW, True on p_M's
    own near-top pixels, which :func:`other_peaks` does not count as other peaks).

    The plateaus are the 8-connected components of ``s >= (1 - tie)·v_M``.  Of several, the highest
    wins, as a picker takes a pile from the top (lifting an object from under or beside a taller
    one topples it): with ``frame`` (the capture of ``s``, same pixel grid), each plateau's height
    is the median world z of its depth readings, and those within ``HEIGHT_TIE_M`` of the highest
    stay in the running.  Of these, the one whose centroid lies nearest the middle of the image
    wins (the face farthest from the workspace's walls, seen most squarely).  Heights and positions
    differ between faces by centimetres, so the choice is the same at any resolution, where their
    peak values differ by rounding and by the pixel-wide stencils.  p_M is the plateau's maximum
    (the middle one of its pixels at the maximum, where several are: the middle of a flat top, not
    its first pixel).  ``tie`` = 0: the argmax, first in row-major order on ties; its plateau is
    that pixel."""
    if tie <= 0:
        flat_index = int(np.argmax(s))
        plateau = np.zeros(s.shape, bool)
        plateau.flat[flat_index] = True
        return divmod(flat_index, s.shape[1]), plateau
    near = s >= s.max() * np.float32(1.0 - tie)
    count, labels, _, centroids = cv2.connectedComponentsWithStats(near.view(np.uint8), connectivity=8)
    candidates = np.arange(1, count)
    if frame is not None and count > 2:
        tops = plateau_tops(labels, count, frame)
        if np.isfinite(tops).any():
            candidates = candidates[tops >= np.nanmax(tops) - HEIGHT_TIE_M]  # NaN (no reading) drops out
    height, width = s.shape
    offsets = (centroids[candidates] - ((width - 1) / 2, (height - 1) / 2)) / width  # (x, y), image widths
    label = int(candidates[np.argmin(np.einsum("ij,ij->i", offsets, offsets))])
    plateau = labels == label
    rows, cols = np.nonzero(plateau)
    values = s[rows, cols]
    top = values == values.max()
    rows, cols = rows[top], cols[top]
    middle = int(np.argmin((rows - rows.mean()) ** 2 + (cols - cols.mean()) ** 2))
    return (int(rows[middle]), int(cols[middle])), plateau


def plateau_tops(labels: np.ndarray, count: int, frame: RGBDFrame) -> np.ndarray:
    """(count - 1,) the median world z (metres) of the depth readings of each plateau 1..count-1 of
    ``labels``; NaN for a plateau without one."""
    rows, cols = np.nonzero(labels)
    depth = np.asarray(frame.depth, dtype=np.float64)[rows, cols]
    read = valid_depth(depth)
    rows, cols, depth = rows[read], cols[read], depth[read]
    z = world_height_of_depth(frame.intrinsics, frame.world_T_camera, rows, cols, depth)
    which = labels[rows, cols]
    return np.array([np.median(z[which == k]) if np.any(which == k) else np.nan for k in range(1, count)])



def other_peaks(
    s: np.ndarray, p_max: tuple[int, int], own: np.ndarray, in_region: np.ndarray,
    window: int, floor: float, dip: float,
) -> tuple[tuple[int, int], ...]:
    """(row, col) of the peaks of ``s`` (the map divided by v_M) other than p_max's own, nearest first.

    A peak is a plateau of pixels equal to the maximum of their ``window`` square (pixels, odd), at
    least ``floor`` high, represented by its centroid.  A peak touching ``own`` (p_max's near-top
    plateau, :func:`choose_peak`) is not an other peak; a peak
    inside p_max's region (``in_region``, bool HxW) counts only if the map dips by ``dip`` below the lower of the two
    somewhere on the straight segment between them (otherwise it is a bump on the same hump); only
    the ``MAX_DIP_TESTS`` nearest such peaks are tested, farther ones are left out.
    """
    kernel = np.ones((window, window), np.uint8)
    is_peak = (s == cv2.dilate(s, kernel)) & (s >= np.float32(floor))
    count, labels = cv2.connectedComponents(is_peak.astype(np.uint8), connectivity=8)
    ids = np.arange(1, count)
    ids = ids[~np.isin(ids, labels[own])]
    if ids.size == 0:
        return ()
    peak_rows, peak_cols = np.nonzero(is_peak)
    peak_labels = labels[peak_rows, peak_cols]
    size = np.bincount(peak_labels, minlength=count)[ids]
    rows = np.rint(np.bincount(peak_labels, peak_rows, count)[ids] / size).astype(np.intp)
    cols = np.rint(np.bincount(peak_labels, peak_cols, count)[ids] / size).astype(np.intp)
    plateau_value = np.empty(count, np.float32)
    plateau_value[peak_labels] = s[peak_rows, peak_cols]
    distance = np.hypot(rows - p_max[0], cols - p_max[1])

    keep = ~in_region[rows, cols]
    inside = np.flatnonzero(~keep)
    inside = inside[np.argsort(distance[inside], kind="stable")[:MAX_DIP_TESTS]]
    if inside.size:
        lowest = _lowest_on_segments(s, p_max, rows[inside], cols[inside], distance[inside])
        keep[inside] = lowest < plateau_value[ids[inside]] - np.float32(dip)
    order = np.argsort(distance[keep], kind="stable")
    return tuple((int(r), int(c)) for r, c in zip(rows[keep][order], cols[keep][order], strict=True))


def _lowest_on_segments(
    s: np.ndarray, start: tuple[int, int], rows: np.ndarray, cols: np.ndarray, lengths: np.ndarray
) -> np.ndarray:
    """Minimum of ``s`` on each straight segment from ``start`` to (rows[i], cols[i]), sampled at
    about one point per pixel of its length (nearest pixel)."""
    samples = np.ceil(lengths).astype(np.intp) + 1
    segment = np.repeat(np.arange(samples.size), samples)
    first = np.cumsum(samples) - samples
    t = (np.arange(samples.sum()) - first[segment]) / np.maximum(samples[segment] - 1, 1)
    r = np.rint(start[0] + t * (rows[segment] - start[0])).astype(np.intp)
    c = np.rint(start[1] + t * (cols[segment] - start[1])).astype(np.intp)
    return np.minimum.reduceat(s[r, c], first)
