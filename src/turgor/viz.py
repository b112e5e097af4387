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
    """Cells' turgor (mean and range) and wall stretch against time during inflation."""
    time = np.array([r["time"] for r in records]) * 1e6
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(5.5, 5), dpi=150, sharex=True)
    a1.plot(time, [r["mean_turgor"] / 1e3 for r in records], label="mean")
    a1.fill_between(
        time,
        [r["min_cell_turgor"] / 1e3 for r in records],
        [r["max_cell_turgor"] / 1e3 for r in records],
        alpha=0.3,
        label="cell range",
    )
    a1.axhline(target / 1e3, color="k", ls="--", lw=0.8, label="target")
    a1.set_ylabel("turgor (kPa)")
    a1.legend(fontsize=8)
    a2.plot(time, [r["max_stretch"] for r in records], label="max")
    a2.plot(time, [r["mean_stretch"] for r in records], label="mean")
    a2.set_ylabel("wall stretch l/l0")
    a2.set_xlabel("time (us)")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


MAX_ARROWS = 30_000  # a snapshot draws at most this many velocity arrows (60 cells: all)


def _map_axes(pos: np.ndarray):
    """A figure sized to the particles' extent (m), for a map drawn in um."""
    span = np.ptp(pos, axis=0)
    aspect = float(span[1] / span[0]) if span[0] > 0 else 1.0
    size = (5.5, 5.2) if 0.7 < aspect < 1.4 else (8.0, max(3.0, 6.2 * aspect + 1.2))
    return plt.subplots(figsize=size, dpi=150)


def _finish_map(fig, ax, path: Path, title: str) -> None:
    """Equal axes in um, the title above on the left; saved and closed."""
    ax.set_aspect("equal")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um)")
    if title:
        ax.set_title(title, fontsize=8, loc="left")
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
    """Particles (fluid coloured by pressure, walls green, middle-lamella bonds orange)
    in um, the plates as grey bars if given and, if ``quiver``, the fluid velocity field
    as arrows (m/s, scale in the legend)."""
    t = model.topology
    fluid = t.particle_kind == FLUID
    um = 1e6
    fig, ax = _map_axes(state.pos)
    lo, hi = np.percentile(pressure[fluid] / 1e3, [2, 98])
    # markers sized for the 60-cell tissue (1.1 mm wide), shrunk for wider ones so that
    # a larger tissue's fluid does not merge into one blot
    width = float(np.ptp(state.pos[:, 0]))
    sc = ax.scatter(
        state.pos[fluid, 0] * um,
        state.pos[fluid, 1] * um,
        c=pressure[fluid] / 1e3,
        s=6.0 * min(1.0, (1.2e-3 / width) ** 2) if width > 0 else 6.0,
        cmap="viridis",
        vmin=lo,
        vmax=hi,
        linewidths=0,
    )
    from matplotlib.collections import LineCollection

    alive = state.bond_alive  # walls as their intact bonds: a ruptured wall shows its gap
    walls = np.stack([state.pos[t.bond_a[alive]], state.pos[t.bond_b[alive]]], axis=1) * um
    ax.add_collection(LineCollection(walls, colors="forestgreen", linewidths=0.8))
    if model.n_lamella:
        alive = state.lamella_alive
        a, b = t.lamella_a[alive], t.lamella_b[alive]
        segs = np.stack([state.pos[a], state.pos[b]], axis=1) * um
        ax.add_collection(LineCollection(segs, colors="darkorange", linewidths=0.6))
    if plate_y is not None:
        for y in plate_y:
            ax.axhline(y * um, color="0.4", lw=2.5)
    if quiver:
        v = state.vel[fluid]
        speed = np.hypot(v[:, 0], v[:, 1])
        ref = float(np.percentile(speed, 95)) or 1.0
        every = max(1, int(np.ceil(len(v) / MAX_ARROWS)))  # one arrow per `every` particles
        q = ax.quiver(
            state.pos[fluid, 0][::every] * um,
            state.pos[fluid, 1][::every] * um,
            v[::every, 0],
            v[::every, 1],
            angles="xy",
            scale_units="xy",
            scale=ref / 8.0,
            width=0.003,
            color="k",
        )
        ax.quiverkey(q, 0.8, 1.02, ref, f"{ref:.2g} m/s", labelpos="E", fontproperties={"size": 8})
    fig.colorbar(sc, ax=ax, label="fluid pressure (kPa, 2-98 % range)")
    _finish_map(fig, ax, path, title)


def plot_damage_map(
    model: Model,
    state: State,
    path: Path,
    title: str = "",
    plate_y: tuple[float, float] | None = None,
    drained: np.ndarray | None = None,
):
    """The tissue with its damage (Fig 8, 11, 13), um: each cell filled by the share of
    its sap drained through its cracks (``drained``, per cell, 0-1; colour bar), a
    ruptured cell (a cracked or separated wall bond) outlined in crimson; intact wall
    bonds green, cracked ones thick orange, separated ones as black crosses; fluid of
    closed cells light blue, of opened cells (free to leave) red; intact lamella bonds
    orange and broken ones as magenta dots; the plates as grey bars."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.colors import Normalize

    from .observe import ruptured_cells

    t = model.topology
    um = 1e6
    pos = state.pos * um
    ruptured = ruptured_cells(model, state)
    fluid = t.particle_kind == FLUID
    fig, ax = _map_axes(state.pos)
    polys = ring_polygons(model, pos)
    share = np.zeros(model.n_cells) if drained is None else np.clip(drained, 0.0, 1.0)
    norm, cmap = Normalize(0.0, 100.0), plt.get_cmap("YlOrBr")
    ax.add_collection(
        PolyCollection(polys, facecolors=cmap(norm(share * 100)), edgecolors="none", alpha=0.55)
    )
    if ruptured.any():
        ax.add_collection(
            PolyCollection(
                [polys[c] for c in np.flatnonzero(ruptured)],
                facecolors="none",
                edgecolors="crimson",
                linewidths=1.4,
            )
        )
    open_fluid = fluid & state.open_cells()[t.particle_cell]
    ax.scatter(*pos[fluid & ~open_fluid].T, s=1.2, color="lightsteelblue", linewidths=0)
    ax.scatter(*pos[open_fluid].T, s=1.5, color="indianred", linewidths=0)
    alive = state.bond_alive
    cracked = alive & (state.bond_crack > 0.0)
    for which, colour, width, label in (
        (alive & ~cracked, "forestgreen", 0.7, None),
        (cracked, "darkorange", 1.6, "cracked wall bond"),
    ):
        segs = np.stack([pos[t.bond_a[which]], pos[t.bond_b[which]]], axis=1)
        ax.add_collection(LineCollection(segs, colors=colour, linewidths=width, label=label))
    if (~alive).any():
        mid = 0.5 * (pos[t.bond_a[~alive]] + pos[t.bond_b[~alive]])
        ax.scatter(*mid.T, marker="x", s=14, color="k", linewidths=0.8, label="separated wall bond")
    if model.n_lamella:
        la = state.lamella_alive
        segs = np.stack([pos[t.lamella_a[la]], pos[t.lamella_b[la]]], axis=1)
        ax.add_collection(LineCollection(segs, colors="darkorange", linewidths=0.5))
        if (~la).any():
            mid = 0.5 * (pos[t.lamella_a[~la]] + pos[t.lamella_b[~la]])
            ax.scatter(*mid.T, s=6, color="magenta", linewidths=0, label="broken lamella bond")
    if plate_y is not None:
        for y in plate_y:
            ax.axhline(y * um, color="0.4", lw=2.5)
    n_r = int(ruptured.sum())
    label = (
        f"ruptured cells (crimson) {n_r} of {model.n_cells}; wall bonds cracked "
        f"{int(cracked.sum())}, separated {int((~alive).sum())}"
    )
    if model.n_lamella:
        label += f"; broken lamella bonds {int((~state.lamella_alive).sum())} of {model.n_lamella}"
    if (~alive).any() or cracked.any() or (model.n_lamella and (~state.lamella_alive).any()):
        ax.legend(fontsize=7, loc="upper right")
    fig.colorbar(ScalarMappable(norm, cmap), ax=ax, label="sap drained through cracks (%)")
    ax.autoscale_view()
    _finish_map(fig, ax, path, f"{title}\n{label}" if title else label)  # caption above


def plot_failure_set(
    curves: dict[str, dict[str, np.ndarray]],
    path: Path,
    measure: str,
    title: str = "",
    n_cells: int = 60,
):
    """Fig 9, 10, 12: (a) the transmitted force against strain, (b) NRC (``measure`` =
    ``ruptured_cells``) or NFB (``failed_bond_fraction``, %) against strain, one line per
    run; the quasi-static run's curves dashed and the strain at which it first breaks
    marked by an arrow on both panels."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(5.5, 6.2), dpi=150, sharex=True)
    scale = 100.0 if measure == "failed_bond_fraction" else 1.0
    for label, c in curves.items():
        ls = "--" if label == "quasi-static" else "-"
        a1.plot(c["strain"] * 100, c["force_bottom"] * 1e3, ls, label=label)
        a2.plot(c["strain"] * 100, c[measure] * scale, ls, label=label)
        if label == "quasi-static":
            broke = np.flatnonzero(c[measure] > 0)
            if len(broke):
                e = c["strain"][broke[0]] * 100
                for ax in (a1, a2):
                    ax.annotate(
                        "",
                        xy=(e, 0),
                        xytext=(e, ax.get_ylim()[1] * 0.25 if ax is a1 else n_cells * 0.15),
                        arrowprops={"arrowstyle": "->", "color": "k"},
                    )
    a1.set_ylabel("transmitted force (mN)")
    a2.set_ylabel("failed lamella bonds (%)" if scale == 100.0 else "ruptured cells (NRC)")
    a2.set_xlabel("strain (%)")
    a1.legend(fontsize=8)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    if title:
        a1.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_cut_test(curves: dict[str, tuple[dict, dict[str, np.ndarray]]], path: Path):
    """The cut test: one row per case (bond, drained, knife), (a) ruptured cells and (b)
    the cut cells' turgor (kPa, dashed) and the lowest uncut cell's turgor over its
    turgor at 0 (solid, right axis) against time (us); one colour per law and damping.
    The control (``rest``, nothing cut) is drawn in grey in the bond row."""
    names = ("bond", "drained", "knife")
    row_of = {c: c for c in names} | {"rest": "bond"}
    used = {row_of[info["case"]] for info, _ in curves.values()}
    cases = [c for c in names if c in used]
    fig, axes = plt.subplots(
        len(cases), 2, figsize=(9.5, 2.8 * len(cases) + 0.4), dpi=150, squeeze=False
    )
    twins = [a2.twinx() for _, a2 in axes]
    colours: dict = {}
    for info, s in curves.values():
        row = cases.index(row_of[info["case"]])
        zeta = info["damping_ratio"]
        name = f"{info['law']}, " + ("Table 1 damping" if zeta is None else f"zeta {zeta:g}")
        if info["case"] == "rest":
            colour, name = "0.55", "control: nothing cut"
        else:
            key = (info["law"], zeta)
            colour = colours.setdefault(key, f"C{len(colours)}")
        a1, a2 = axes[row]
        a1.plot(s["time_us"], s["ruptured_cells"], color=colour, label=name)
        a2.plot(s["time_us"], s["cut_cell_turgor"] / 1e3, "--", color=colour)
        twins[row].plot(s["time_us"], s["uncut_turgor_min_ratio"], color=colour)
    for (a1, a2), twin, case in zip(axes, twins, cases, strict=True):
        a1.set_title(f"{case}: ruptured cells", fontsize=9, loc="left")
        a2.set_title(f"{case}: cut cells' turgor (dashed)", fontsize=9, loc="left")
        a1.set_ylabel("NRC")
        a2.set_ylabel("kPa")
        twin.set_ylim(0, 1.15)
        twin.set_ylabel("lowest uncut turgor / at 0", fontsize=8)
        for ax in (a1, a2):
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time after the cut (us)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_histogram(values: np.ndarray, path: Path, xlabel: str, title: str = "", marks=()):
    """A histogram of ``values`` with vertical dashed lines at ``marks`` (label, x)."""
    fig, ax = plt.subplots(figsize=(5.5, 3.8), dpi=150)
    ax.hist(values, bins=50, color="0.4")
    for label, x in marks:
        ax.axvline(x, color="crimson", ls="--", lw=0.8, label=label)
    if marks:
        ax.legend(fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("count")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_curves(
    curves: dict[str, tuple[np.ndarray, np.ndarray]],
    path: Path,
    ylabel: str,
    title: str = "",
    xlabel: str = "strain (%)",
    xscale: float = 100.0,
) -> None:
    """One line per labelled curve of (x, value): x times ``xscale`` (strain in % by
    default), value as given."""
    fig, ax = plt.subplots(figsize=(5.5, 4), dpi=150)
    for label, (strain, value) in curves.items():
        ax.plot(np.asarray(strain) * xscale, np.asarray(value), label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_force_strain(curves: dict[str, tuple[np.ndarray, np.ndarray]], path: Path, title=""):
    """Plate force (mN) against strain (%), one line per labelled curve."""
    scaled = {k: (e, np.asarray(f) * 1e3) for k, (e, f) in curves.items()}
    plot_curves(scaled, path, "plate force (mN)", title)


def plot_force_damage(
    strain: np.ndarray,
    force: np.ndarray,
    nrc: np.ndarray,
    nfb: np.ndarray,
    path: Path,
    title: str = "",
) -> None:
    """The paper's Fig 9 form: transmitted force (mN, left axis) and the share of ruptured
    cells and of failed bonds (%, right axis) against strain (%), on shared axes."""
    fig, ax = plt.subplots(figsize=(5.5, 4), dpi=150)
    e = np.asarray(strain) * 100
    ax.plot(e, np.asarray(force) * 1e3, color="k", label="transmitted force")
    ax.set_xlabel("strain (%)")
    ax.set_ylabel("transmitted (bottom-plate) force (mN)")
    ax.grid(alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(e, np.asarray(nrc) * 100, color="tab:red", label="ruptured cells (NRC)")
    ax2.plot(e, np.asarray(nfb) * 100, color="tab:blue", ls="--", label="failed bonds (NFB)")
    ax2.set_ylabel("share of cells / bonds (%)")
    ax2.set_ylim(0, 105)
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], fontsize=8, loc="upper left")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


class MovieRenderer:
    """Draws movie frames one at a time into GIF frames: fluid coloured by pressure
    (kPa, fixed range 0 to ``p_max``, arrows on the colour bar where it saturates),
    walls as their bond lines, the plates when they act, axes in um, the caption above.
    The view is fixed by the first frame's extent."""

    def __init__(self, fluid, bond_a, bond_b, p_max: float, first_pos, dpi: int = 100):
        from matplotlib.collections import LineCollection

        self.fluid = np.asarray(fluid, dtype=bool)
        self.bond_a, self.bond_b = bond_a, bond_b
        um = 1e6
        self.fig, ax = plt.subplots(figsize=(5.2, 4.5), dpi=dpi)
        p = np.asarray(first_pos, dtype=float) * um
        lo, hi = p.min(axis=0), p.max(axis=0)
        c, span = (lo + hi) / 2, (hi - lo).max()
        ax.set_xlim(c[0] - 0.65 * span, c[0] + 0.65 * span)
        ax.set_ylim(c[1] - 0.65 * span, c[1] + 0.65 * span)
        ax.set_aspect("equal")
        ax.set_xlabel("x (um)")
        ax.set_ylabel("y (um)")
        self.scatter = ax.scatter(
            p[self.fluid, 0],
            p[self.fluid, 1],
            c=np.zeros(self.fluid.sum()),
            s=5,
            cmap="viridis",
            vmin=0.0,
            vmax=p_max / 1e3,
            linewidths=0,
        )
        self.fig.colorbar(self.scatter, ax=ax, label="fluid pressure (kPa)", extend="max")
        self.walls = LineCollection([], colors="forestgreen", linewidths=0.8)
        ax.add_collection(self.walls)
        self.plates = [ax.axhline(0.0, color="0.4", lw=2.5, visible=False) for _ in range(2)]
        self.title = ax.set_title("", fontsize=8, loc="left")
        self.fig.tight_layout()
        # blitting: the axes, ticks and colour bar are drawn once; each frame redraws
        # only what moves (3 ms instead of 27 ms for a full draw of a 600-particle cell)
        self.ax = ax
        self.moving = [self.scatter, self.walls, *self.plates, self.title]
        for a in self.moving:
            a.set_animated(True)
        self.fig.canvas.draw()
        self.background = self.fig.canvas.copy_from_bbox(self.fig.bbox)
        self.images: list = []

    def add(self, pos, pressure, caption: str, plates, alive=None) -> None:
        """One frame; ``alive`` (bool per wall bond) leaves the broken bonds out."""
        from PIL import Image

        um = 1e6
        p = np.asarray(pos, dtype=float) * um
        self.scatter.set_offsets(p[self.fluid])
        self.scatter.set_array(np.asarray(pressure)[self.fluid] / 1e3)
        a, b = self.bond_a, self.bond_b
        if alive is not None:
            a, b = a[np.asarray(alive, dtype=bool)], b[np.asarray(alive, dtype=bool)]
        self.walls.set_segments(np.stack([p[a], p[b]], axis=1))
        for line, y in zip(self.plates, plates, strict=True):
            line.set_visible(bool(np.isfinite(y)))
            if np.isfinite(y):
                line.set_ydata([y * um, y * um])
        self.title.set_text(caption)
        canvas = self.fig.canvas
        canvas.restore_region(self.background)
        for a in self.moving:
            if a.get_visible():
                self.ax.draw_artist(a)
        rgba = np.asarray(canvas.buffer_rgba())
        frame = Image.fromarray(rgba[..., :3].copy())
        self.images.append(frame.quantize(colors=128, method=Image.Quantize.FASTOCTREE))

    def save(self, path: Path, fps: int = 10) -> int:
        """Write the GIF; returns the number of frames."""
        if self.images:
            self.images[0].save(
                path, save_all=True, append_images=self.images[1:], duration=1000 // fps, loop=0
            )
        plt.close(self.fig)
        return len(self.images)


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
