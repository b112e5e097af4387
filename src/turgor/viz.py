"""Figures: particle snapshots and time series, as PNG (matplotlib, no display)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .model import FLUID, Model  # noqa: E402
from .observe import ring_polygons, wall_distance  # noqa: E402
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


def _finish_map(fig, ax, path: Path, title: str, tight: bool = False) -> None:
    """Equal axes in um, the title above on the left; saved and closed. ``tight``: the
    saved image is cut to what is drawn (a legend outside the axes included)."""
    ax.set_aspect("equal")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um)")
    if title:
        ax.set_title(title, fontsize=8, loc="left")
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight" if tight else None)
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
    lo, hi, n_over = interior_range(model, state, pressure)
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
        velocity_arrows(ax, state.pos[fluid] * um, state.vel[fluid])
    reach = 2.0 * model.params.s * um
    label = (
        f"fluid pressure (kPa): 2-98 % of the particles\nover {reach:.3g} um (the kernel's "
        "support) from a wall"
    )
    if n_over:
        label += f";\n{n_over} of the layer at the walls above it"
    fig.colorbar(sc, ax=ax, label=label, extend="both")
    _finish_map(fig, ax, path, title)


def velocity_arrows(ax, xy: np.ndarray, v: np.ndarray) -> None:
    """The in-plane velocities ``v`` (m/s, x and y columns) as arrows at ``xy`` (in the
    axes' units), at most :data:`MAX_ARROWS` of them, scaled so that the 95th percentile
    speed spans 8 units of x, with its key above the axes."""
    speed = np.hypot(v[:, 0], v[:, 1])
    ref = float(np.percentile(speed, 95)) or 1.0
    every = max(1, int(np.ceil(len(v) / MAX_ARROWS)))  # one arrow per `every` particles
    q = ax.quiver(
        xy[::every, 0],
        xy[::every, 1],
        v[::every, 0],
        v[::every, 1],
        angles="xy",
        scale_units="xy",
        scale=ref / 8.0,
        width=0.003,
        color="k",
    )
    ax.quiverkey(q, 0.8, 1.02, ref, f"{ref:.2g} m/s", labelpos="E", fontproperties={"size": 8})


def interior_range(model: Model, state: State, pressure: np.ndarray) -> tuple[float, float, int]:
    """The colour range of a pressure picture (kPa, lo and hi) and how many fluid
    particles lie above it: the 2-98 % range of the fluid particles further than the
    kernel's support ``2 s`` from every wall particle, so the over-pressured layer of
    fluid at the wall (docs/model.md 6: several times the turgor) does not set the scale
    and every cell's interior is read at its own pressure. All the fluid where no
    particle is that far in."""
    fluid, dist = wall_distance(model, state)
    p = pressure[fluid] / 1e3
    inner = dist > 2.0 * model.params.s
    if inner.sum() < 10:
        inner[:] = True
    lo, hi = np.percentile(p[inner], [2, 98]) if len(p) else (0.0, 1.0)
    if hi <= lo:
        hi = lo + 1.0
    return float(lo), float(hi), int((p > hi).sum() - (p[inner] > hi).sum())


# each cell's fluid (and fill) by what its wall has become (observe.CELL_STATES)
STATE_COLOURS = {
    "intact": "lightsteelblue",
    "cracked": "gold",
    "drained": "darkorange",
    "opened": "crimson",
}
STATE_LABELS = {
    "intact": "intact",
    "cracked": "cracked, wall closed",
    "drained": "drained: closed, >= {share:.0%} of its sap lost through cracks",
    "opened": "opened: a wall bond separated, sap free to escape",
}


def damage_caption(states: np.ndarray | None, n_cells: int, lamella: tuple[int, int] | None):
    """The damage map's counts in words, the same as the summary's: the cells by state
    (``states``: observe.cell_states, None where wall rupture is off) and the broken
    lamella bonds (``(broken, of)``, None where debonding is off)."""
    from .observe import CELL_STATES, state_counts

    if states is None:
        cells = f"{n_cells} cells: wall rupture off"
    else:
        n = state_counts(states)
        cells = f"{n_cells} cells: " + ", ".join(
            f"{name} {n[f'{name}_cells']}" for name in CELL_STATES
        )
    bonds = (
        "debonding off" if lamella is None else f"lamella bonds broken {lamella[0]} of {lamella[1]}"
    )
    return f"{cells}; {bonds}"


def plot_damage_map(
    model: Model,
    state: State,
    path: Path,
    title: str = "",
    plate_y: tuple[float, float] | None = None,
    states: np.ndarray | None = None,
    debonding: bool = True,
):
    """The tissue with its damage (Fig 8, 11, 13), um. Each cell's fluid and fill show
    what its wall has become (``states``: observe.cell_states per cell; None: wall
    rupture is off and every cell is drawn intact): intact, cracked (the wall closed),
    drained (closed, most of its sap lost through its cracks) or opened (a separated
    bond: its sap free to escape, and the fluid that escaped with it). Intact wall bonds
    green, cracked ones thick brown, separated ones as black crosses; intact lamella bonds
    tan, broken ones as magenta dots (``debonding`` False: that law is off and none can
    break); the plates as grey bars. The legend, outside the map, names every colour
    and mark with its count; the title has the counts the summary gives."""
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.lines import Line2D

    from .observe import CELL_STATES, DRAINED_SHARE

    t = model.topology
    um = 1e6
    pos = state.pos * um
    fluid = t.particle_kind == FLUID
    rupture = states is not None
    st = np.zeros(model.n_cells, dtype=np.int64) if states is None else np.asarray(states)
    colours = [STATE_COLOURS[name] for name in CELL_STATES]
    fig, ax = _map_axes(state.pos)
    w, h = fig.get_size_inches()
    fig.set_size_inches(w + 3.0, h)  # room for the legend beside the map
    polys = ring_polygons(model, pos)
    ax.add_collection(
        PolyCollection(
            polys, facecolors=[colours[k] for k in st], edgecolors="none", alpha=0.35, zorder=1
        )
    )
    handles = []
    for k, name in enumerate(CELL_STATES):
        mine = fluid & (st[t.particle_cell] == k)
        if mine.any():
            ax.scatter(*pos[mine].T, s=1.3, color=colours[k], linewidths=0, zorder=2)
        if rupture or k == 0:
            label = STATE_LABELS[name].format(share=DRAINED_SHARE)
            n = int((st == k).sum())
            label = f"{n} {'cell' if n == 1 else 'cells'} {label}"
            handles.append(Line2D([], [], ls="", marker="s", ms=7, color=colours[k], label=label))
    alive = state.bond_alive
    cracked = alive & (state.bond_crack > 0.0)
    for which, colour, width in (
        (alive & ~cracked, "forestgreen", 0.7),
        (cracked, "saddlebrown", 1.8),
    ):
        segs = np.stack([pos[t.bond_a[which]], pos[t.bond_b[which]]], axis=1)
        ax.add_collection(LineCollection(segs, colors=colour, linewidths=width, zorder=3))
    handles.append(Line2D([], [], color="forestgreen", lw=1, label="intact wall"))
    if rupture:
        handles.append(
            Line2D(
                [], [], color="saddlebrown", lw=2, label=f"cracked wall bond: {int(cracked.sum())}"
            )
        )
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="x",
                color="k",
                label=f"separated wall bond: {int((~alive).sum())}",
            )
        )
    if (~alive).any():
        mid = 0.5 * (pos[t.bond_a[~alive]] + pos[t.bond_b[~alive]])
        ax.scatter(*mid.T, marker="x", s=14, color="k", linewidths=0.8, zorder=4)
    lamella = None
    if model.n_lamella:
        la = state.lamella_alive
        segs = np.stack([pos[t.lamella_a[la]], pos[t.lamella_b[la]]], axis=1)
        ax.add_collection(LineCollection(segs, colors="tan", linewidths=0.5, zorder=3))
        handles.append(Line2D([], [], color="tan", lw=1, label="middle lamella"))
        if (~la).any():
            mid = 0.5 * (pos[t.lamella_a[~la]] + pos[t.lamella_b[~la]])
            ax.scatter(*mid.T, s=6, color="magenta", linewidths=0, zorder=4)
        if debonding:
            lamella = (int((~la).sum()), model.n_lamella)
            handles.append(
                Line2D(
                    [],
                    [],
                    ls="",
                    marker="o",
                    ms=3,
                    color="magenta",
                    label=f"broken lamella bond: {lamella[0]}",
                )
            )
    if plate_y is not None:
        for y in plate_y:
            ax.axhline(y * um, color="0.4", lw=2.5)
        handles.append(Line2D([], [], color="0.4", lw=2.5, label="plates"))
    if not rupture:
        handles.append(Line2D([], [], ls="", label="wall rupture off"))
    if model.n_lamella and not debonding:
        handles.append(Line2D([], [], ls="", label="debonding off"))
    ax.legend(
        handles=handles,
        fontsize=7,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        borderaxespad=0.0,
        frameon=False,
    )
    caption = damage_caption(states, model.n_cells, lamella)
    ax.autoscale_view()
    _finish_map(fig, ax, path, f"{title}\n{caption}" if title else caption, tight=True)


def plot_failure_set(
    curves: dict[str, dict[str, np.ndarray]],
    path: Path,
    measure: str,
    title: str = "",
    n_cells: int = 60,
    depth: float = 100e-6,
):
    """Fig 9, 10, 12: (a) the transmitted force (mN, of a slab ``depth`` m deep) against
    strain, (b) NRC (``measure`` =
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
    a1.set_ylabel(f"transmitted force (mN; slab {depth * 1e6:.3g} um deep)")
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
    spans: dict | None = None,
) -> None:
    """One line per labelled curve of (x, value): x times ``xscale`` (strain in % by
    default), value as given; ``spans``: the intervals of x where a plate lost contact
    (:func:`shade_lost_contact`), shaded."""
    fig, ax = plt.subplots(figsize=(5.5, 4), dpi=150)
    for label, (strain, value) in curves.items():
        ax.plot(np.asarray(strain) * xscale, np.asarray(value), label=label)
    if spans:
        shade_lost_contact(ax, spans, xscale)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def shade_lost_contact(ax, gaps: dict, scale: float = 100.0) -> None:
    """Shade the strain intervals where a plate lost contact (``gaps``: press.lost_contact,
    strain as a fraction, drawn times ``scale``), each labelled for the legend: a force of
    0 there is no material response."""
    for side, colour in (("bottom", "0.6"), ("top", "tab:cyan")):
        for k, (lo, hi) in enumerate(gaps.get(side, [])):
            hi = ax.get_xlim()[1] / scale if not np.isfinite(hi) else hi
            ax.axvspan(
                lo * scale,
                hi * scale,
                color=colour,
                alpha=0.18,
                lw=0,
                label=f"off the {side} plate (its force 0: no contact)" if k == 0 else None,
            )


def depth_label(depth: float) -> str:
    """The force axis of a slab run: per its depth ``z0`` (m), in N/m."""
    return f"plate force per depth (N/m; slab {depth * 1e6:.3g} um deep)"


def plot_force_strain(
    curves: dict[str, tuple[np.ndarray, np.ndarray]],
    path: Path,
    title="",
    depth: float | None = None,
    lost_contact: dict | None = None,
    xlabel: str = "strain (%)",
    xscale: float = 100.0,
    per_depth: bool = True,
):
    """Plate force against strain (%), one line per labelled curve: per depth (N/m) where
    the slab's ``depth`` (m) is given, else (or with ``per_depth`` False) in mN, naming
    the depth if given; the intervals where a plate lost contact (``lost_contact``:
    press.lost_contact, in the x variable) shaded."""
    if depth is None or not per_depth:
        scaled = {k: (e, np.asarray(f) * 1e3) for k, (e, f) in curves.items()}
        ylabel = "plate force (mN)"
        if depth is not None:
            ylabel = f"plate force (mN; slab {depth * 1e6:.3g} um deep)"
    else:
        scaled = {k: (e, np.asarray(f) / depth) for k, (e, f) in curves.items()}
        ylabel = depth_label(depth)
    plot_curves(scaled, path, ylabel, title, xlabel=xlabel, xscale=xscale, spans=lost_contact)


def plot_force_damage(
    strain: np.ndarray,
    force_top: np.ndarray,
    force_bottom: np.ndarray,
    nrc: np.ndarray | None,
    nfb: np.ndarray | None,
    path: Path,
    title: str = "",
    depth: float = 100e-6,
    lost_contact: dict | None = None,
) -> None:
    """The paper's Fig 9 form: the transmitted (bottom-plate) force, with the top plate's
    beside it, per depth (N/m, left axis; ``force_*`` already divided by ``depth``) and
    the share of ruptured cells (NRC) and of failed lamella bonds (NFB) (%, right axis)
    against strain (%), on shared axes. A law that is off (``nrc`` or ``nfb`` None) has
    no line and is named in the title; where a plate lost contact the strain is shaded."""
    fig, ax = plt.subplots(figsize=(6.2, 4.2), dpi=150)
    e = np.asarray(strain) * 100
    ax.plot(e, np.asarray(force_bottom), color="k", label="transmitted force (bottom plate)")
    ax.plot(e, np.asarray(force_top), color="0.55", lw=0.9, ls=":", label="top plate force")
    ax.set_xlabel("strain (%)")
    ax.set_ylabel(depth_label(depth))
    ax.grid(alpha=0.3)
    if lost_contact:
        shade_lost_contact(ax, lost_contact)
    ax2 = ax.twinx()
    off = []
    if nrc is not None:
        ax2.plot(e, np.asarray(nrc) * 100, color="tab:red", label="ruptured cells (NRC)")
    else:
        off.append("wall rupture off")
    if nfb is not None:
        ax2.plot(e, np.asarray(nfb) * 100, color="tab:blue", ls="--", label="failed bonds (NFB)")
    else:
        off.append("debonding off")
    ax2.set_ylabel("share of cells / lamella bonds (%)")
    ax2.set_ylim(0, 105)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(  # below the axes: the curves stay readable
        h1 + h2, l1 + l2, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2
    )
    full = "; ".join([title, *off]) if title else "; ".join(off)
    if full:
        ax.set_title(full, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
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
