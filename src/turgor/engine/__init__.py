"""The compiled engine: neighbour search, the per-step passes and the integrator.

This package is the only place that knows about Numba loops; the laws it calls live in
:mod:`turgor.physics`.
"""

from .memory import configure_allocator
from .threads import configure_threading

configure_threading()  # before any parallel loop runs (the layer is fixed at the first)
configure_allocator()  # large arrays reused, not mapped anew at each rebuild

from .core import Engine, SimulationUnstable  # noqa: E402

__all__ = ["Engine", "SimulationUnstable"]
