"""Where the hand can come down to lift by suction: the lowest surface it reaches at each place.

When the cup touches the lift point the open fingers hang beside it, their tips ``tip_rise`` above
the surface, and the palm above them; when the rod then pulls the sealed object in, whatever of it
stands higher than the lift point rises toward the palm, which stops it ``palm_rise`` above the
lift point (:func:`skills.grasp.hand_clearance` says how far both are for the composite hand).  So
the hand can lift at a point of a surface only at a yaw (its closing axis) where

- nothing under the two finger pads (each ``PAD_THICKNESS`` x ``PAD_WIDTH``, at the fingers' full
  opening) stands higher than the surface plus ``tip_rise``, and
- nothing under the palm (``PALM_LENGTH`` along the closing axis, ``PALM_WIDTH`` across) stands
  higher than the surface plus ``palm_rise``.

A mug's inside bottom fails the second at every yaw (its walls rise too high round it), a low box
beside a tall one the first at the yaws that put a finger over the tall one.  :func:`reach_map`
computes, from the frame's top-down height map (:func:`skills.perception.finger_map.top_view`),
the lowest surface the hand can come down to at each cell and each of :data:`YAWS`: dilations of the
height map by the palm's and the pads' footprints, turned to the yaw.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import cv2
import numpy as np

from robots.interface import HandGeometry, RGBDFrame
from skills.perception.finger_map import PAD_THICKNESS, PAD_WIDTH, top_view

#: The palm box of ``robots/description/composite_hand.urdf``: along the closing axis, across it, m.
PALM_LENGTH, PALM_WIDTH = 0.14, 0.05
#: Yaws of the closing axis tried (rad, half a turn: the hand is symmetric).
YAWS = np.radians(np.arange(0.0, 180.0, 15.0))
#: Side of the height map's cells, m.
CELL = 0.004
#: Heights a reading may stand above what the hand clears and still count as clear (depth noise), m.
TOLERANCE = 0.002


@dataclass(frozen=True)
class HandClearance:
    """How high above the lift point the hand's parts are when the cup touches it (m): the open
    fingers' tips, and the palm's underside once the rod has pulled the sealed object in."""

    tip_rise: float
    palm_rise: float


@dataclass(frozen=True)
class ReachMap:
    """The lowest surface the hand can come down to, per cell of a top-down grid and yaw.

    Attributes:
        lo: world (x, y) of the grid's corner, m; cell [i, j] covers x = lo_x + (i + 0.5) cell,
            y = lo_y + (j + 0.5) cell.
        cell: side of a cell, m.
        lowest: float32 (len(YAWS), nx, ny): the lowest surface height (m above the table) at which
            the hand, its closing axis at ``YAWS[k]``, clears what stands around the cell.
    """

    lo: np.ndarray
    cell: float
    lowest: np.ndarray

    def _index(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ij = np.floor((np.asarray(xy, float)[..., :2] - self.lo) / self.cell).astype(int)
        nx, ny = self.lowest.shape[1:]
        return np.clip(ij[..., 0], 0, nx - 1), np.clip(ij[..., 1], 0, ny - 1)

    def clear_yaws(self, point: np.ndarray) -> np.ndarray:
        """bool (len(YAWS),): the yaws at which the hand can lift at world ``point`` (x, y, z; z the
        surface's height above the table), m."""
        i, j = self._index(point)
        return self.lowest[:, i, j] <= float(point[2]) + TOLERANCE

    def reachable(self, points: np.ndarray) -> np.ndarray:
        """bool (...): whether the hand can lift, at some yaw, at each world point (..., 3), m
        (NaN points: False)."""
        points = np.asarray(points, float)
        finite = np.isfinite(points).all(axis=-1)
        i, j = self._index(np.where(finite[..., None], points, 0.0))
        with np.errstate(invalid="ignore"):
            return finite & (self.lowest.min(axis=0)[i, j] <= points[..., 2] + TOLERANCE)


def reach_map(frame: RGBDFrame, bounds: tuple[np.ndarray, np.ndarray], geometry: HandGeometry,
              clearance: HandClearance, cell: float = CELL) -> ReachMap:
    """The :class:`ReachMap` of ``frame`` over the world rectangle ``bounds`` ((x_min, y_min),
    (x_max, y_max), m), its height map reaching a finger's and a palm's length beyond it."""
    reach = max(geometry.finger_max_width / 2 + PAD_THICKNESS, PALM_LENGTH / 2)
    lo = np.asarray(bounds[0], float) - reach
    heights, _ = top_view(frame, lo, np.asarray(bounds[1], float) + reach, cell)
    nx, ny = heights.shape
    palm = cv2.getStructuringElement(cv2.MORPH_RECT, (_cells(PALM_WIDTH, cell), _cells(PALM_LENGTH, cell)))
    pad = cv2.getStructuringElement(cv2.MORPH_RECT, (_cells(PAD_WIDTH, cell), _cells(PAD_THICKNESS, cell)))
    pad_offset = int(round((geometry.finger_max_width + PAD_THICKNESS) / 2 / cell))
    lowest = np.empty((len(YAWS), nx, ny), np.float32)
    for k, (turn, back) in enumerate(_turns(nx, ny)):
        turned = cv2.remap(heights, *turn, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
        under_pad = cv2.dilate(turned, pad)
        under_pads = np.maximum(_shifted(under_pad, pad_offset), _shifted(under_pad, -pad_offset))
        need = np.maximum(cv2.dilate(turned, palm) - np.float32(clearance.palm_rise),
                          under_pads - np.float32(clearance.tip_rise))
        lowest[k] = cv2.remap(need, *back, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    return ReachMap(lo, cell, lowest)


@functools.cache
def _turns(nx: int, ny: int) -> list[tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]]:
    """For each of YAWS, the ``cv2.remap`` maps (x, y) that turn an nx x ny grid so that its rows run
    along the closing axis (into a square grid that holds it at any yaw), and those that turn it back."""
    centre = np.array([(nx - 1) / 2, (ny - 1) / 2])
    side = int(np.ceil(np.hypot(nx, ny))) + 2
    uv = np.stack(np.mgrid[0:side, 0:side], axis=-1) - (side - 1) / 2  # u along the closing axis, v across
    ij = np.stack(np.mgrid[0:nx, 0:ny], axis=-1) - centre
    maps = []
    for yaw in YAWS:
        axes = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])  # rows: along, across
        src = centre + uv @ axes
        dst = ij @ axes.T + (side - 1) / 2
        maps.append(((src[..., 1].astype(np.float32), src[..., 0].astype(np.float32)),
                     (dst[..., 1].astype(np.float32), dst[..., 0].astype(np.float32))))
    return maps


def _cells(length: float, cell: float) -> int:
    """An odd number of cells covering ``length`` m (a kernel centred on its cell)."""
    return max(1, int(round(length / cell)) // 2 * 2 + 1)


def _shifted(values: np.ndarray, rows: int) -> np.ndarray:
    """``values`` moved by ``rows`` along its first axis (out[r] = values[r + rows]; 0 beyond)."""
    out = np.zeros_like(values)
    if rows >= 0:
        out[:len(values) - rows] = values[rows:]
    else:
        out[-rows:] = values[:len(values) + rows]
    return out
