"""Where a held object goes in its bin: the places of a bin and the hand's yaw over each."""

from __future__ import annotations

import numpy as np

from robots.layout import Bin

#: Spacing of the places in a bin, m (a bin of 18 cm has 2 x 2 places, one of 25 cm 3 x 3).
SLOT_PITCH = 0.08

#: Yaws tried for the held object's long axis over a bin place (rad, half a turn).
RELEASE_YAWS = np.radians(np.arange(0.0, 180.0, 15.0))
#: Room to the walls on both sides of a place along every line through it (m) beyond which any yaw
#: will do there, for an object of unknown length: half the longest toy block (10 cm) plus 1 cm.
RELEASE_ROOM = 0.06
#: Room kept beyond half the held object's length where it is known, m.
RELEASE_MARGIN = 0.01


def release_yaw(target: Bin, place_xy: np.ndarray, length: float | None = None) -> float | None:
    """World yaw (rad, in [-pi/2, pi/2)) of the hand's closing axis over ``place_xy`` in ``target``:
    the held object's long axis -- across the closing axis, since the fingers close on its narrow
    side -- along the line through the place with the most room to the walls on both sides.  At
    a corner place that is the diagonal, at a place by one wall the line along it: a 10 cm object
    let go 4 cm from a wall with its length toward it lands on the wall's top and can tip out.
    None (any yaw) where every line has room for the object: half its ``length`` (m, the held
    object's longest horizontal extent as the camera saw it) plus RELEASE_MARGIN, or RELEASE_ROOM
    where the length is not known."""
    offset = np.asarray(place_xy, float)[:2] - np.asarray(target.center, float)
    half = np.asarray(target.size, float) / 2
    axes = np.stack([np.cos(RELEASE_YAWS), np.sin(RELEASE_YAWS)], axis=1)  # (K, 2)

    def to_the_walls(start: np.ndarray) -> np.ndarray:
        """Distance (m) from ``start`` (bin frame) to the walls along each of ``axes``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(np.abs(axes) > 1e-9, (half - np.sign(axes) * start) / np.abs(axes), np.inf).min(axis=1)

    room = np.minimum(to_the_walls(offset), to_the_walls(-offset))  # the line's two sides
    if room.min() >= (RELEASE_ROOM if length is None else length / 2 + RELEASE_MARGIN):
        return None
    return float(RELEASE_YAWS[int(np.argmax(room))] - np.pi / 2)  # long axis in [0, pi): closing axis


def bin_slots(target: Bin) -> list[np.ndarray]:
    """(x, y), m, of the places in ``target``: the centres of a grid of cells about SLOT_PITCH
    wide, so objects land side by side rather than on a pile they could bounce off and over a wall."""
    counts = [max(1, int(side // SLOT_PITCH)) for side in target.size]
    axes = [c + side * ((np.arange(n) + 0.5) / n - 0.5)
            for c, side, n in zip(target.center, target.size, counts, strict=True)]
    return [np.array([x, y]) for x in axes[0] for y in axes[1]]

