"""Ticking one behaviour of a cell on its own, as the runner ticks the tree (for the behaviour tests)."""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.common import Status


def run(cell, behaviour: Behaviour, timeout: float = 10.0) -> Status:
    """Set ``behaviour`` up on ``cell`` and tick it, one control period of the cell's clock apart,
    until it is no longer RUNNING or ``timeout`` clock seconds have passed; its status."""
    behaviour.setup(services=cell.services)
    deadline = cell.robot.clock.now() + timeout
    behaviour.tick_once()
    while behaviour.status is Status.RUNNING and cell.robot.clock.now() < deadline:
        cell.robot.clock.advance(cell.robot.control_period)
        behaviour.tick_once()
    return behaviour.status
