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


def plot_snapshot(
    model: Model,
    state: State,
    pressure: np.ndarray,
    path: Path,
    title: str = "",
    plate_y: tuple[float, float] | None = None,
    quiver: bool = False,
):
    """Particles (fluid coloured by pressure, walls green) in um, the plates as grey bars
    if given and, if ``quiver``, the fluid velocity field as arrows (m/s, scale in the
    legend)."""
    t = model.topology
    fluid = t.particle_kind == FLUID
    um = 1e6
    fig, ax = plt.subplots(figsize=(5.5, 5.2), dpi=150)
    lo, hi = np.percentile(pressure[fluid] / 1e3, [2, 98])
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
    if plate_y is not None:
        for y in plate_y:
            ax.axhline(y * um, color="0.4", lw=2.5)
    if quiver:
        v = state.vel[fluid]
        speed = np.hypot(v[:, 0], v[:, 1])
        ref = float(np.percentile(speed, 95)) or 1.0
        q = ax.quiver(
            state.pos[fluid, 0] * um,
            state.pos[fluid, 1] * um,
            v[:, 0],
            v[:, 1],
            angles="xy",
            scale_units="xy",
            scale=ref / 8.0,
            width=0.003,
            color="k",
        )
        ax.quiverkey(q, 0.8, 1.02, ref, f"{ref:.2g} m/s", labelpos="E", fontproperties={"size": 8})
    fig.colorbar(sc, ax=ax, label="fluid pressure (kPa, 2-98 % range)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um)")
    if title:
        ax.set_title(title, fontsize=8, loc="left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_force_strain(curves: dict[str, tuple[np.ndarray, np.ndarray]], path: Path, title=""):
    """Plate force (mN) against strain (%), one line per labelled curve."""
    fig, ax = plt.subplots(figsize=(5.5, 4), dpi=150)
    for label, (strain, force) in curves.items():
        ax.plot(np.asarray(strain) * 100, np.asarray(force) * 1e3, label=label)
    ax.set_xlabel("strain (%)")
    ax.set_ylabel("plate force (mN)")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_movie(model: Model, frames: list[tuple[np.ndarray, np.ndarray, str]], path: Path):
    """Animated GIF of (positions, pressures, caption) frames (Pillow, through matplotlib)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    t = model.topology
    fluid = t.particle_kind == FLUID
    um = 1e6
    allp = np.concatenate([f[1][fluid] for f in frames]) / 1e3
    lo, hi = np.percentile(allp, [2, 98])
    fig, ax = plt.subplots(figsize=(4.5, 4.5), dpi=100)
    pos0 = frames[0][0]
    sc = ax.scatter(
        pos0[fluid, 0] * um,
        pos0[fluid, 1] * um,
        c=frames[0][1][fluid] / 1e3,
        s=5,
        vmin=lo,
        vmax=hi,
        linewidths=0,
    )
    (wl,) = ax.plot(pos0[~fluid, 0] * um, pos0[~fluid, 1] * um, ".", color="darkgreen", ms=2)
    span = np.ptp(np.concatenate([f[0] for f in frames]), axis=0).max() * um
    c = pos0.mean(axis=0) * um
    ax.set_xlim(c[0] - 0.6 * span, c[0] + 0.6 * span)
    ax.set_ylim(c[1] - 0.6 * span, c[1] + 0.6 * span)
    ax.set_aspect("equal")
    txt = ax.set_title(frames[0][2], fontsize=8)

    def update(k):
        pos, p, cap = frames[k]
        sc.set_offsets(pos[fluid] * um)
        sc.set_array(p[fluid] / 1e3)
        wl.set_data(pos[~fluid, 0] * um, pos[~fluid, 1] * um)
        txt.set_text(cap)
        return sc, wl, txt

    anim = FuncAnimation(fig, update, frames=len(frames))
    anim.save(path, writer=PillowWriter(fps=10))
    plt.close(fig)


def plot_cavity(res, fd, path: Path, title: str = ""):
    """Centreline velocities of the SPH cavity (points) against the finite-difference
    solution (lines), in box-size and lid-speed units."""
    x_fd, u_fd, v_fd = fd
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8, 3.8), dpi=150)
    a1.plot(u_fd, x_fd, "-", label="finite differences")
    a1.plot(res.u, res.y, "o", ms=3, label="SPH + LJ wall")
    a1.set_xlabel("u / U on x = L/2")
    a1.set_ylabel("y / L")
    a2.plot(x_fd, v_fd, "-", label="finite differences")
    a2.plot(res.x, res.v, "o", ms=3, label="SPH + LJ wall")
    a2.set_xlabel("x / L")
    a2.set_ylabel("v / U on y = L/2")
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
