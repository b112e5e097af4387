"""turgor: plant tissue simulated cell by cell (SPH cell fluid, bonded-DEM cell wall).

Python API::

    from turgor.config import load_scenario
    from turgor.run import run_scenario
    summary = run_scenario(load_scenario("cell-inflate"), Path("out"))

    import turgor
    run = turgor.load_run("out")  # summary, resolved scenario, each CSV as a DataFrame
    run["timeseries"].plot(x="strain", y="force_bottom")
    table = turgor.sweep("sweep.toml", "sweep-out")  # a pandas DataFrame, one row a run

Lower level: :func:`turgor.construct.build` gives a model and a state,
:class:`turgor.engine.Engine` advances them, :class:`turgor.protocols.Inflate` drives
the inflation and :mod:`turgor.observe` reads per-cell quantities.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .provenance import __version__, configure_kernel_cache

configure_kernel_cache()  # before any kernel module is imported: see turgor.provenance

if TYPE_CHECKING:
    import pandas as pd

    from .results import Run


def load_run(folder: Any) -> Run:
    """A finished run folder read back (see :func:`turgor.results.load_run`)."""
    from .results import load_run as _load_run

    return _load_run(folder)


def sweep(source: Any, out: Any, **kwargs: Any) -> pd.DataFrame:
    """Run a parameter sweep on dask; the results table (see :func:`turgor.sweeps.sweep`)."""
    from .sweeps import sweep as _sweep

    return _sweep(source, out, **kwargs)


__all__ = ["__version__", "load_run", "sweep"]
