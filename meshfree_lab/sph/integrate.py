"""SPH dynamics in one import: state, boundaries, model and the time loop.

The method lives in five modules, each one concept: ``state`` (``ParticleState``),
``boundaries`` (``Free``, ``Walls``, ``Periodic``), ``_neighbour_list``
(``NeighborCache``, the Verlet list, also re-exported by ``model``), ``model``
(``SPHModel``, ``Rates``: the right-hand sides and the time step) and ``time_loop``
(``run``, ``History``: the leapfrog).  This module re-exports their public names so
that ``from meshfree_lab.sph.integrate import SPHModel, run`` keeps working.
"""

from meshfree_lab.sph._neighbour_list import NeighborCache, NeighbourCache
from meshfree_lab.sph.boundaries import Free, Periodic, Walls
from meshfree_lab.sph.model import Rates, SPHModel
from meshfree_lab.sph.state import ParticleState
from meshfree_lab.sph.time_loop import History, run

__all__ = [
    "ParticleState",
    "Free",
    "Walls",
    "Periodic",
    "SPHModel",
    "Rates",
    "NeighborCache",
    "NeighbourCache",
    "History",
    "run",
]
