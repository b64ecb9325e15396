"""Fixtures of the behaviour tests: the two-object scene of the job tests."""

from __future__ import annotations

import pytest

from cell.scenario import parse_scenario

#: A red box and a blue cylinder apart from each other.
OBJECTS = [{"name": "red", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.04], "position": [0.48, 0.08]},
           {"name": "blue", "shape": "cylinder", "class": "blue", "size": [0.05, 0.05, 0.05],
            "position": [0.56, -0.09]}]


@pytest.fixture
def jobs_cell(new_cell):
    """Factory: ``jobs_cell(executor=None, objects=OBJECTS, policy="none")``, the scene's cell on the
    active tree.  Its simulated-time limit is generous, since unpaced the simulated clock runs on (one
    control period a tick) while a worker-thread job takes wall time, about 30 times as fast as the
    wall clock (benchmarks/tick_budget.py paces it as hardware does)."""

    def make(executor=None, objects=OBJECTS, policy: str = "none"):
        data = {"name": "jobs", "tree": "active_pick_and_sort", "policy": policy, "seed": 3,
                "sort": {"red": "left", "blue": "right"}, "objects": objects,
                "limits": {"max_operations": 8, "max_sim_seconds": 3000}}
        return new_cell(parse_scenario(data, "<jobs>"), executor=executor)

    return make
