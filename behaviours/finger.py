"""When the fingers pinch instead of the cup: the finger grasp's quality threshold.

The active tree (``cell.trees.lift_or_push``) pinches with the fingers (the ``fingers`` grasp mode,
``skills.grasp_modes.fingers``) when Φ says the suction map is not good enough but the finger grasp
map finds an object the fingers can take (:data:`FINGER_GRASP_THRESHOLD`), and pushes only when
neither grasp is good.  Lifts by either mode count in the same ``RunRecord`` counters and toward
the same three-failed-lifts rule; their events say which mode each was (``mode``).
"""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from behaviours.base import FAILED_LIFTS, FINGER_GRASP, LAST_FAILED_LIFT, PUSHES_SINCE_LIFT, CellBehaviour

#: Least finger-grasp score (skills.perception.finger_map, in [0, 1]) the cell pinches at instead of
#: pushing.  A lone thin box scores about 0.9-1.0, one turned between two of the map's 16
#: directions about 0.85; an object that only just fits the opening (10 cm, e.g. a touching pair
#: of 5 cm cubes held across both) scores at most 0.5, a neighbour under a finger or a step inside
#: the grip 0.  Two touching objects of the same height held side by side between the pads look
#: like one object to the depth image and score high: a failed lift there makes the tree push
#: before it pinches there again (:class:`FingerGraspGood`).
FINGER_GRASP_THRESHOLD = 0.7
#: Least finger-grasp score the cell pinches at when nothing else can lift and no push can help
#: (no push policy, or the pushes in a row exhausted, and the cup has no lift point): a grasp the
#: map scores low -- a tray 9 cm across leaves the 11 cm opening little room -- is still worth a
#: try before the run stops.
FINGER_GRASP_FLOOR = 0.3


class FingerGraspGood(CellBehaviour):
    """SUCCESS when the chosen finger grasp scores at least :data:`FINGER_GRASP_THRESHOLD` and no
    lift failed there since the last push.

    A failed lift says the images mislead there (two touching objects look like one, on the cup's
    map and on the fingers'): the tree pushes first, as the paper's rule does after a failed
    suction lift.  "There" is within ``same_object_radius`` in the table plane.
    """

    reads = (FINGER_GRASP, FAILED_LIFTS, PUSHES_SINCE_LIFT, LAST_FAILED_LIFT)

    def __init__(self, threshold: float = FINGER_GRASP_THRESHOLD, name: str | None = None) -> None:
        super().__init__(name)
        self.threshold = threshold

    def _failed_here_since_the_last_push(self, position: np.ndarray) -> bool:
        last = self.read(LAST_FAILED_LIFT)
        if self.read(FAILED_LIFTS) == 0 or self.read(PUSHES_SINCE_LIFT) > 0 or last is None:
            return False
        return bool(np.linalg.norm((last - position)[:2]) < self.services.same_object_radius)

    def update(self) -> Status:
        grasp = self.read(FINGER_GRASP)
        if grasp is not None and self._failed_here_since_the_last_push(grasp.position):
            self.feedback_message = "a lift failed here, no push since"
            return Status.FAILURE
        score = grasp.score if grasp is not None else 0.0
        self.feedback_message = f"finger grasp {score:.2f} vs {self.threshold:.2f}"
        return Status.SUCCESS if score >= self.threshold else Status.FAILURE
