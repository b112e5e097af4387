"""The compiled engine: neighbour search, the per-step passes and the integrator.

This package is the only place that knows about Numba loops; the laws it calls live in
:mod:`turgor.physics`.
"""

from .core import Engine, SimulationUnstable

__all__ = ["Engine", "SimulationUnstable"]
