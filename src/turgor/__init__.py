"""turgor: plant tissue simulated cell by cell (SPH cell fluid, bonded-DEM cell wall).

Python API::

    from turgor.config import load_scenario
    from turgor.run import run_scenario
    summary = run_scenario(load_scenario("cell-inflate"), Path("out"))

    import turgor
    table = turgor.sweep("sweep.toml", "sweep-out")  # a pandas DataFrame, one row a run

Lower level: :func:`turgor.build.build_single_cell` gives a model and a state,
:class:`turgor.engine.Engine` advances them, :class:`turgor.protocols.Inflate` drives
the inflation and :mod:`turgor.observe` reads per-cell quantities.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .provenance import __version__, configure_kernel_cache

configure_kernel_cache()  # before any kernel module is imported: see turgor.provenance

if TYPE_CHECKING:
    import pandas as pd


def sweep(source: Any, out: Any, **kwargs: Any) -> pd.DataFrame:
    """Run a parameter sweep on dask; the results table (see :func:`turgor.sweeps.sweep`)."""
    from .sweeps import sweep as _sweep

    return _sweep(source, out, **kwargs)


__all__ = ["__version__", "sweep"]
