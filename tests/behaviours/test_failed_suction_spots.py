"""Where a suction lift failed, the map is not trusted again until a push (or a lift nearby) changed the scene."""

from __future__ import annotations

import numpy as np
import py_trees
from py_trees.common import Status

from behaviours.base import AFFORDANCE, FAILED_SUCTION_SPOTS, FRAME, LIFT_POINT, OBJECT_CLASS, PHI
from behaviours.lifting import ChooseGrasp, LiftSucceeded
from behaviours.perception import Capture, EvaluatePhi, ScoreAffordance


def perceive(cell) -> None:
    sequence = py_trees.composites.Sequence("perceive", memory=True, children=[
        Capture(), ScoreAffordance(), EvaluatePhi(), ChooseGrasp("suction")])
    for behaviour in sequence.children:
        behaviour.setup(services=cell.services)
    sequence.tick_once()
    assert sequence.status is Status.SUCCESS


def test_the_cup_goes_elsewhere_after_its_seal_failed_at_a_spot(jobs_cell):
    with jobs_cell() as cell:
        perceive(cell)
        first = cell.blackboard.get(LIFT_POINT).position
        cell.blackboard.set(FAILED_SUCTION_SPOTS, (first.copy(),))
        perceive(cell)
        frame, affordance = cell.blackboard.get(FRAME), cell.blackboard.get(AFFORDANCE)
        row, col = (int(round(v)) for v in frame.project(first))
        assert affordance[row, col] == 0.0
        second = cell.blackboard.get(LIFT_POINT).position
        assert np.linalg.norm((second - first)[:2]) > cell.robot.hand.geometry.cup_radius
        assert cell.blackboard.get(PHI).p_max != (row, col)
        (kept,) = cell.blackboard.get(FAILED_SUCTION_SPOTS)  # it left the rest of the map: kept
        assert np.array_equal(kept, first)


def test_a_lift_that_succeeds_nearby_makes_the_cell_forget_the_failed_spot_there(jobs_cell):
    with jobs_cell() as cell:
        perceive(cell)
        taken = cell.blackboard.get(LIFT_POINT).position
        near, far = taken + np.array([0.03, 0.0, 0.0]), taken + np.array([0.0, 0.2, 0.0])
        cell.blackboard.set(FAILED_SUCTION_SPOTS, (near, far))
        cell.blackboard.set(OBJECT_CLASS, "red")
        succeeded = LiftSucceeded("suction")
        succeeded.setup(services=cell.services)
        succeeded.tick_once()
        (kept,) = cell.blackboard.get(FAILED_SUCTION_SPOTS)
        assert np.array_equal(kept, far)


def test_spots_that_would_clear_the_whole_map_are_forgotten_and_the_map_kept(jobs_cell):
    """A tree that cannot push would otherwise have nothing left to lift (and stop)."""
    with jobs_cell() as cell:
        perceive(cell)
        frame, whole = cell.blackboard.get(FRAME), cell.blackboard.get(AFFORDANCE).copy()
        lift = cell.blackboard.get(LIFT_POINT).position.copy()
        rows, cols = np.nonzero(whole > 0)
        points = frame.point_cloud()[rows[::7], cols[::7]]
        cell.blackboard.set(FAILED_SUCTION_SPOTS, tuple(points))
        perceive(cell)
        assert cell.blackboard.get(FAILED_SUCTION_SPOTS) == ()
        assert np.allclose(cell.blackboard.get(AFFORDANCE), whole)
        assert np.allclose(cell.blackboard.get(LIFT_POINT).position, lift, atol=1e-3)  # the same map, the same lift
