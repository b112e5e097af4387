"""Figures of a 3D cell, as PNG (matplotlib, no display): a cross-section through its
centre (the sap coloured by pressure or speed, the shell's cut as a line, the plates)
and its shell's surface coloured by stretch."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .model import FLUID, Model  # noqa: E402
from .observe import triangle_stretch_tension  # noqa: E402
from .state import State  # noqa: E402
from .viz import velocity_arrows  # noqa: E402

UM = 1e6


def shell_cut(pos: np.ndarray, tris: np.ndarray, z: float) -> np.ndarray:
    """The segments (n, 2, 2; x and y in m) where the plane ``z`` cuts the triangles
    ``tris`` of ``pos``: each triangle with nodes on both sides gives the segment between
    the two edges it crosses (a node exactly on the plane counts as above it)."""
    p = pos[tris]  # (n_tri, 3 nodes, 3)
    above = p[:, :, 2] >= z
    cut = above.any(1) & ~above.all(1)
    segs = []
    for tri in p[cut]:
        pts = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            za, zb = tri[a, 2], tri[b, 2]
            if (za >= z) != (zb >= z):
                f = (z - za) / (zb - za)
                pts.append(tri[a, :2] + f * (tri[b, :2] - tri[a, :2]))
        segs.append(pts[:2])
    return np.array(segs).reshape(-1, 2, 2)


def plot_section(
    model: Model,
    state: State,
    values: np.ndarray,
    path: Path,
    label: str,
    title: str = "",
    plate_y: tuple[float, float] | None = None,
    cmap: str = "viridis",
    quiver: bool = False,
) -> None:
    """The cell cut through the centroid of its nodes, normal to z: the fluid particles
    within half a lattice spacing of the plane (the fluid's mean nearest-neighbour
    distance, at least) coloured by ``values`` (one per particle, in the colour bar's
    ``label`` units), the shell's cut as a green line and the plates as grey bars, in
    um; with ``quiver`` their velocity in the plane as arrows (scale in the legend)."""
    from matplotlib.collections import LineCollection

    t = model.topology
    fluid = t.particle_kind == FLUID
    nodes = ~fluid
    z0 = float(state.pos[nodes, 2].mean())
    half = 0.5 * float(np.cbrt(np.mean(state.mass[fluid] / model.params.rho0)))
    near = fluid & (np.abs(state.pos[:, 2] - z0) <= half)
    fig, ax = plt.subplots(figsize=(5.5, 5.2), dpi=150)
    vals = np.asarray(values)[near]
    lo, hi = np.percentile(vals, [2, 98]) if len(vals) else (0.0, 1.0)
    sc = ax.scatter(
        state.pos[near, 0] * UM,
        state.pos[near, 1] * UM,
        c=vals,
        s=14,
        cmap=cmap,
        vmin=lo,
        vmax=hi if hi > lo else lo + 1e-12,
        linewidths=0,
    )
    segs = shell_cut(state.pos, t.tri_nodes[state.tri_alive], z0) * UM
    ax.add_collection(LineCollection(segs, colors="forestgreen", linewidths=1.2))
    if plate_y is not None:
        for y in plate_y:
            ax.axhline(y * UM, color="0.4", lw=2.5)
    if quiver and near.any():
        velocity_arrows(ax, state.pos[near, :2] * UM, state.vel[near, :2])
    fig.colorbar(sc, ax=ax, label=label, extend="both")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (um)")
    ax.set_ylabel(f"y (um); the section z = {z0 * UM:.3g} um, +-{half * UM:.2g} um")
    if title:
        ax.set_title(title, fontsize=8, loc="left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_shell(model: Model, state: State, path: Path, title: str = "") -> None:
    """The shell's surface seen from above the x-z plane, each intact triangle coloured
    by its larger principal stretch ``lambda_1`` (the one its failure reads; a removed
    one leaves a hole), in um."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    t = model.topology
    lam, _ = triangle_stretch_tension(state.pos, t, model.params)
    on = state.tri_alive
    lam = lam[on]
    tri = state.pos[t.tri_nodes[on]] * UM
    fig = plt.figure(figsize=(6.0, 5.2), dpi=150)
    ax = fig.add_subplot(projection="3d")
    norm = plt.Normalize(float(lam[:, 0].min()), float(lam[:, 0].max()) + 1e-12)
    colours = plt.get_cmap("magma")(norm(lam[:, 0]))
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="none"))
    lo, hi = tri.reshape(-1, 3).min(0), tri.reshape(-1, 3).max(0)
    mid, span = 0.5 * (lo + hi), 0.5 * float((hi - lo).max())
    for set_lim, m in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid, strict=True):
        set_lim(m - span, m + span)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=20, azim=-60, vertical_axis="y")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um)")
    ax.set_zlabel("z (um)")
    mappable = plt.cm.ScalarMappable(norm=norm, cmap="magma")
    fig.colorbar(mappable, ax=ax, shrink=0.7, label="larger principal stretch lambda_1")
    removed = int((~on).sum())
    if removed:
        title = f"{title}\n{removed} triangles removed (holes)"
    if title:
        ax.set_title(title, fontsize=8, loc="left")
    fig.savefig(path)
    plt.close(fig)


def section_figures(
    model: Model, state: State, pressure: np.ndarray, folder: Path, stem: str, title: str
) -> list[Path]:
    """``{stem}_pressure.png`` and ``{stem}_speed.png`` (the section, the sap by pressure
    in kPa and by speed in m/s) and ``{stem}_shell.png`` (the surface by stretch) into
    ``folder``; returns their paths."""
    plates = tuple(state.plate_y) if model.params.plates else None
    speed = np.linalg.norm(state.vel, axis=1)
    out = [folder / f"{stem}_{k}.png" for k in ("pressure", "speed", "shell")]
    plot_section(model, state, pressure / 1e3, out[0], "fluid pressure (kPa)", title, plates)
    plot_section(
        model, state, speed, out[1], "speed (m/s)", title, plates, cmap="plasma", quiver=True
    )
    plot_shell(model, state, out[2], title)
    return out


def plot_beside_slab(
    slab: dict[str, tuple[np.ndarray, np.ndarray]],
    sphere: dict[str, tuple[np.ndarray, np.ndarray]],
    theory: dict[str, tuple[list, dict[str, list]]],
    path: Path,
    speed: float,
) -> None:
    """Fig 2b in 3D: left, the slab's curves (strain, force in N of its 100 um deep
    slab, shown in mN); right, the sphere's (deformation, force in N, shown in mN) with
    the membrane theory's points (``theory``: label -> (strains, {"incompressible":
    forces in mN, "compressible": ...}); entries that are not numbers are skipped)."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.0, 4.2), dpi=150)
    for label, (e, f) in slab.items():
        left.plot(np.asarray(e) * 100, np.asarray(f) * 1e3, label=label)
    left.set_title("the slab (Fig 2b): a 112.8 um circle, 100 um deep", fontsize=9)
    left.set_ylabel("plate force (mN)")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (label, (e, f)) in enumerate(sphere.items()):
        right.plot(np.asarray(e) * 100, np.asarray(f) * 1e3, label=label, color=colours[k])
        strains, forces = theory.get(label, ([], {}))
        for name, marker in (("incompressible", "o"), ("compressible", "x")):
            vals = forces.get(name, [])
            pts = [(s, v) for s, v in zip(strains, vals, strict=False) if isinstance(v, float)]
            if pts:
                xs, ys = np.array(pts).T
                right.plot(
                    xs * 100,
                    ys,
                    marker,
                    color=colours[k],
                    ms=4,
                    label=f"membrane theory, {name} sap" if k == 0 else None,
                )
    right.set_title(f"the sphere: 62 um across when turgid, plates at {speed:g} m/s", fontsize=9)
    right.set_ylabel("plate force (mN; mean of the two plates)")
    for ax in (left, right):
        ax.set_xlabel("deformation (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
