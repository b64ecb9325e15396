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
    room = _room(target, place_xy)
    if room.min() >= (RELEASE_ROOM if length is None else length / 2 + RELEASE_MARGIN):
        return None
    return float(RELEASE_YAWS[int(np.argmax(room))] - np.pi / 2)  # long axis in [0, pi): closing axis


def _room(target: Bin, place_xy: np.ndarray) -> np.ndarray:
    """(len(RELEASE_YAWS),): the distance (m) from ``place_xy`` to the nearer wall along each line
    through it at RELEASE_YAWS (the shorter of the line's two sides)."""
    offset = np.asarray(place_xy, float)[:2] - np.asarray(target.center, float)
    half = np.asarray(target.size, float) / 2
    axes = np.stack([np.cos(RELEASE_YAWS), np.sin(RELEASE_YAWS)], axis=1)  # (K, 2)

    def to_the_walls(start: np.ndarray) -> np.ndarray:
        """Distance (m) from ``start`` (bin frame) to the walls along each of ``axes``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(np.abs(axes) > 1e-9, (half - np.sign(axes) * start) / np.abs(axes), np.inf).min(axis=1)

    return np.minimum(to_the_walls(offset), to_the_walls(-offset))


def choose_place(target: Bin, places: list[np.ndarray], stacks: list[float], height: float,
                 size: tuple[float, float] | None) -> int:
    """Index of the place of ``target`` (``places``, with what is stacked at each, ``stacks``, m) a held
    object goes to: the least filled; for an object that may topple when let go -- taller (``height``,
    m) than its narrower side on the table (``size``, m, as the camera saw it) -- the least filled of
    those from which it falls inside the walls whichever way it topples (half its height plus
    RELEASE_MARGIN to the walls along every line), where there is one not filled higher than the
    least filled by more than half its height: a 10 cm post let go at a corner place toppled over the
    wall."""
    least = int(np.argmin(stacks))
    if size is None or height <= min(size):
        return least
    roomy = [k for k, place in enumerate(places) if _room(target, place).min() >= height / 2 + RELEASE_MARGIN
             and stacks[k] <= stacks[least] + height / 2]
    return min(roomy, key=lambda k: stacks[k]) if roomy else least


def bin_slots(target: Bin) -> list[np.ndarray]:
    """(x, y), m, of the places in ``target``: the centres of a grid of cells about SLOT_PITCH
    wide, so objects land side by side rather than on a pile they could bounce off and over a wall."""
    counts = [max(1, int(side // SLOT_PITCH)) for side in target.size]
    axes = [c + side * ((np.arange(n) + 0.5) / n - 0.5)
            for c, side, n in zip(target.center, target.size, counts, strict=True)]
    return [np.array([x, y]) for x in axes[0] for y in axes[1]]



def inside_walls(target: Bin, place_xy: np.ndarray, yaw: float | None, half_sides: tuple[float, float]) -> bool:
    """Whether a rectangle of ``half_sides`` (m: along the closing axis at world ``yaw``, rad, and
    across it) centred on ``place_xy`` lies inside ``target``'s walls with RELEASE_MARGIN to spare; at
    every yaw where ``yaw`` is None.  What does can be let go inside the bin, below its walls' top."""
    offset = np.asarray(place_xy, float)[:2] - np.asarray(target.center, float)
    room = np.asarray(target.size, float) / 2 - RELEASE_MARGIN - np.abs(offset)
    a, b = half_sides
    if yaw is None:
        reach = np.full(2, float(np.hypot(a, b)))
    else:
        c, s = abs(np.cos(yaw)), abs(np.sin(yaw))
        reach = np.array([a * c + b * s, a * s + b * c])  # the turned rectangle's half extents along x, y
    return bool(np.all(reach <= room))
