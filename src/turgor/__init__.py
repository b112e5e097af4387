"""turgor: plant tissue simulated cell by cell (SPH cell fluid, bonded-DEM cell wall).

Python API::

    from turgor.config import load_scenario
    from turgor.run import run_scenario
    summary = run_scenario(load_scenario("cell-inflate"), Path("out"))

Lower level: :func:`turgor.build.build_single_cell` gives a model and a state,
:class:`turgor.engine.Engine` advances them, :class:`turgor.protocols.Inflate` drives
the inflation and :mod:`turgor.observe` reads per-cell quantities.
"""

from .provenance import __version__, configure_kernel_cache

configure_kernel_cache()  # before any kernel module is imported: see turgor.provenance

__all__ = ["__version__"]
