"""Figures: particle snapshots and time series, as PNG (matplotlib, no display)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .model import FLUID, Model  # noqa: E402
from .observe import ring_polygons  # noqa: E402
from .state import State  # noqa: E402


def plot_cells(model: Model, state: State, pressure: np.ndarray, path: Path, title: str = ""):
    """Fluid particles coloured by pressure (kPa), walls as closed green rings (um)."""
    t = model.topology
    fluid = t.particle_kind == FLUID
    um = 1e6
    fig, ax = plt.subplots(figsize=(5.5, 4.8), dpi=150)
    lo, hi = np.percentile(pressure[fluid] / 1e3, [2, 98]) if fluid.any() else (0.0, 1.0)
    sc = ax.scatter(
        state.pos[fluid, 0] * um,
        state.pos[fluid, 1] * um,
        c=pressure[fluid] / 1e3,
        s=6,
        cmap="viridis",
        vmin=lo,
        vmax=hi,
        linewidths=0,
    )
    for poly in ring_polygons(model, state.pos):
        closed = np.vstack([poly, poly[:1]]) * um
        ax.plot(closed[:, 0], closed[:, 1], "-", color="forestgreen", lw=0.8)
        ax.plot(poly[:, 0] * um, poly[:, 1] * um, ".", color="darkgreen", ms=2)
    fig.colorbar(sc, ax=ax, label="fluid pressure (kPa, 2-98 % range)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um)")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_inflation(records: list[dict], target: float, path: Path):
    """Mean cell pressure and max wall stretch against time during inflation."""
    time = np.array([r["time"] for r in records]) * 1e6
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(5.5, 5), dpi=150, sharex=True)
    a1.plot(time, [r["mean_turgor"] / 1e3 for r in records], label="mean")
    a1.fill_between(
        time,
        [r["min_cell_pressure"] / 1e3 for r in records],
        [r["max_cell_pressure"] / 1e3 for r in records],
        alpha=0.3,
        label="cell range",
    )
    a1.axhline(target / 1e3, color="k", ls="--", lw=0.8, label="target")
    a1.set_ylabel("cell pressure (kPa)")
    a1.legend(fontsize=8)
    a2.plot(time, [r["max_stretch"] for r in records], label="max")
    a2.plot(time, [r["mean_stretch"] for r in records], label="mean")
    a2.set_ylabel("wall stretch l/l0")
    a2.set_xlabel("time (us)")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
