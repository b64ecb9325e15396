"""Does a scene rest as built?  Build it in the simulator, let it settle, and watch it.

The check every shipped scene passes (``tests/cell/test_shipped_scenes.py``) and every generator
is tested with: after ``build_sim_cell``'s settle (1 s, and on while something still moves), every
object is in the workspace and none moves more than 3 mm in 2 s more.  :attr:`SettleCheck.shifted_m`
also says how far each object ended from where it was placed (hand-placed scenes keep it to a few millimetres).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robots.layout import CellLayout
from robots.objects import ObjectSpec
from robots.pybullet.cell import build_sim_cell

#: Largest movement, m, of a still object during the watch.
STILL_M = 0.003
#: Simulated seconds of the settle and of the watch after it.
SETTLE_S, WATCH_S = 1.0, 2.0


@dataclass(frozen=True)
class SettleCheck:
    """What became of each object (by name).

    Attributes:
        locations: ``ObjectState.location`` after the watch ("workspace", "table", "fallen", ...).
        moved_m: how far its centre moved during the watch, m.
        shifted_m: horizontal distance from where it was placed to where it ended, m.
    """

    locations: dict[str, str]
    moved_m: dict[str, float]
    shifted_m: dict[str, float]

    def problems(self, still_m: float = STILL_M, shift_m: float | None = None) -> list[str]:
        """One line per object out of the workspace, moving more than ``still_m`` during the watch,
        or (if ``shift_m`` is given) ending more than ``shift_m`` from where it was placed."""
        out = [f"{name} ended in {where}" for name, where in self.locations.items() if where != "workspace"]
        out += [f"{name} still moving ({moved * 1e3:.1f} mm in {WATCH_S:g} s)"
                for name, moved in self.moved_m.items() if moved > still_m]
        if shift_m is not None:
            out += [f"{name} moved {shift * 1e3:.1f} mm from where it was placed"
                    for name, shift in self.shifted_m.items() if shift > shift_m]
        return out


def settle_check(objects: Sequence[ObjectSpec], layout: CellLayout | None = None, seed: int = 0,
                 watch_s: float = WATCH_S) -> SettleCheck:
    """Build ``objects`` in a simulated cell (``layout``, default :class:`CellLayout`; its settle of
    :data:`SETTLE_S`), then watch it for ``watch_s`` simulated seconds."""
    sim = build_sim_cell(layout, objects, seed=seed, settle=SETTLE_S)
    try:
        before = {state.name: state.pose[:3, 3].copy() for state in sim.ground_truth()}
        sim.world.advance(watch_s)
        after = sim.ground_truth()
    finally:
        sim.close()
    placed = {spec.name: np.asarray(spec.position[:2], float) for spec in objects}
    return SettleCheck(
        locations={s.name: s.location for s in after},
        moved_m={s.name: round(float(np.linalg.norm(s.pose[:3, 3] - before[s.name])), 5) for s in after},
        shifted_m={s.name: round(float(np.linalg.norm(s.pose[:2, 3] - placed[s.name])), 5) for s in after},
    )
