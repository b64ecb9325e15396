"""The simulated cell: PyBullet physics behind the robot interface of :mod:`robots.interface`.

Only this package imports pybullet.  :func:`robots.pybullet.cell.build_sim_cell` assembles a
:class:`robots.interface.Robot` with the UR5 + composite hand, the RGB-D camera, the table, the sort
bins and the objects.
"""

from robots.pybullet.cell import SimCell, build_sim_cell
from robots.pybullet.objects import ObjectSpec

__all__ = ["ObjectSpec", "SimCell", "build_sim_cell"]
