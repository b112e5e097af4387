"""Observers: quantities read off a state, per cell from the start.

Nothing here changes the state or is called by the engine; protocols and the run
folder call these between engine chunks.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from matplotlib.path import Path as MplPath
from numba import njit, prange

from .engine.passes import _guards_on_wall, _outward_load, _wall_fluid_contacts
from .engine.shell_pass import adjacent
from .geometry import clip_to_convex, convex_hull, polygon_area, polygon_centroid
from .model import FLUID, Model
from .physics.contact import face_guard, guard_lj, guard_weight, lj_potential
from .physics.fluid import tait_specific_energy
from .physics.membrane import (
    deformation_gradient,
    membrane_energy,
    membrane_forces,
    principal_stretches,
    principal_tensions,
    stretch_invariant,
)
from .physics.wall import wall_tension
from .state import State


@njit(cache=True)
def bond_stretch_tension(pos, topo, p):
    """Stretch ``l/l0`` and tension (N, eq 15) of every wall bond."""
    nb = topo.bond_a.shape[0]
    lam = np.empty(nb)
    ten = np.empty(nb)
    for b in range(nb):
        i, j = topo.bond_a[b], topo.bond_b[b]
        d = np.sqrt((pos[i, 0] - pos[j, 0]) ** 2 + (pos[i, 1] - pos[j, 1]) ** 2)
        lam[b] = d / topo.bond_l0[b]
        ten[b] = wall_tension(lam[b], p.g, p.z0, p.t0, p.beta, p.a, p.b)
    return lam, ten


@njit(cache=True)
def triangle_stretch_tension(pos, topo, p):
    """Principal stretches ``lambda_1 >= lambda_2`` and Cauchy tensions ``T_1, T_2``
    (N/m, force per current length) of every shell triangle: (n_tri, 2) each, from its
    deformation gradient (physics/membrane.py ``membrane_forces``, ``principal_tensions``)."""
    nt = topo.tri_nodes.shape[0]
    lam = np.empty((nt, 2))
    ten = np.empty((nt, 2))
    for t in range(nt):
        r = topo.tri_rest[t]
        n0, n1, n2 = topo.tri_nodes[t, 0], topo.tri_nodes[t, 1], topo.tri_nodes[t, 2]
        f = membrane_forces(pos, n0, n1, n2, r[0], r[1], r[2], r[3], p.g, p.t0, p.a, p.b, p.beta)
        lam[t, 0], lam[t, 1] = f[6], f[7]
        ten[t, 0], ten[t, 1] = principal_tensions(f[6], f[7], p.g, p.t0, p.a, p.b, p.beta)
    return lam, ten


class WallStretch(NamedTuple):
    """The stretch of each wall element (a 2D wall bond, a 3D shell triangle):
    ``stretch`` (a bond's ``l / l0``; a triangle's equibiaxial ``sqrt(lambda_1
    lambda_2)``), ``peak`` (a bond's ``l / l0``; a triangle's larger ``lambda_1``, which
    its failure reads), ``cell`` (each element's cell) and ``intact`` (mask of the
    elements whose stretch says how far the wall is loaded)."""

    stretch: np.ndarray
    peak: np.ndarray
    cell: np.ndarray
    intact: np.ndarray


def wall_stretch(model: Model, state: State) -> WallStretch:
    """:class:`WallStretch` of the state's wall, in 2D or 3D."""
    t = model.topology
    if model.n_triangles:
        lam, _ = triangle_stretch_tension(state.pos, t, model.params)
        mean = np.sqrt(lam[:, 0] * lam[:, 1])
        return WallStretch(mean, lam[:, 0], t.tri_cell, state.tri_alive.copy())
    lam, _ = bond_stretch_tension(state.pos, t, model.params)
    return WallStretch(lam, lam, t.bond_cell, intact_bonds(state))


def cell_mean_stretch(model: Model, ws: WallStretch) -> np.ndarray:
    """Each cell's mean stretch over its intact wall elements (0 where none is left)."""
    n = np.bincount(ws.cell[ws.intact], minlength=model.n_cells)
    total = np.bincount(ws.cell[ws.intact], weights=ws.stretch[ws.intact], minlength=model.n_cells)
    return total / np.maximum(n, 1)


@njit(parallel=True, cache=True)
def winding_numbers(points, pos, tris):
    """How many times the closed, outward triangulated surface ``tris`` (indices into
    ``pos``) winds around each of ``points``: 1 inside, 0 outside (the solid angles of
    its triangles seen from the point, summed, over 4 pi; Van Oosterom & Strackee 1983)."""
    out = np.empty(points.shape[0])
    for k in prange(points.shape[0]):
        total = 0.0
        for t in range(tris.shape[0]):
            ax = pos[tris[t, 0], 0] - points[k, 0]
            ay = pos[tris[t, 0], 1] - points[k, 1]
            az = pos[tris[t, 0], 2] - points[k, 2]
            bx = pos[tris[t, 1], 0] - points[k, 0]
            by = pos[tris[t, 1], 1] - points[k, 1]
            bz = pos[tris[t, 1], 2] - points[k, 2]
            cx = pos[tris[t, 2], 0] - points[k, 0]
            cy = pos[tris[t, 2], 1] - points[k, 1]
            cz = pos[tris[t, 2], 2] - points[k, 2]
            la = math.sqrt(ax * ax + ay * ay + az * az)
            lb = math.sqrt(bx * bx + by * by + bz * bz)
            lc = math.sqrt(cx * cx + cy * cy + cz * cz)
            triple = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
            den = (
                la * lb * lc
                + (ax * bx + ay * by + az * bz) * lc
                + (ax * cx + ay * cy + az * cz) * lb
                + (bx * cx + by * cy + bz * cz) * la
            )
            total += 2.0 * math.atan2(triple, den)
        out[k] = total / (4.0 * math.pi)
    return out


def shell_nodes(model: Model, cell: int) -> np.ndarray:
    """The nodes of ``cell``'s shell (a 3D cell), ascending."""
    t = model.topology
    return np.unique(t.tri_nodes[t.tri_cell == cell])


def wall_distance(model: Model, state: State) -> tuple[np.ndarray, np.ndarray]:
    """The fluid particles' indices and each one's distance (m) to the nearest wall
    particle (any cell's): how deep in its sap a particle sits."""
    from scipy.spatial import cKDTree

    kind = model.topology.particle_kind
    fluid = np.flatnonzero(kind == FLUID)
    wall = state.pos[kind != FLUID]
    if not len(wall) or not len(fluid):
        return fluid, np.full(len(fluid), np.inf)
    dist, _ = cKDTree(wall).query(state.pos[fluid], k=1)
    return fluid, dist


def outside_own_shell(model: Model, state: State) -> np.ndarray:
    """Indices of the fluid particles outside their own cell's shell (a 3D cell): those
    farther from its nodes' centroid than its nearest node are tested by their winding
    number (:func:`winding_numbers` < 1/2)."""
    t, pos = model.topology, state.pos
    out = []
    for c in range(model.n_cells):
        tris = t.tri_nodes[t.tri_cell == c]
        nodes = shell_nodes(model, c)
        centre = pos[nodes].mean(0)
        idx = np.flatnonzero((t.particle_kind == FLUID) & (t.particle_cell == c))
        r_in = np.linalg.norm(pos[nodes] - centre, axis=1).min()
        far = idx[np.linalg.norm(pos[idx] - centre, axis=1) >= r_in]
        if len(far):
            out.append(far[winding_numbers(pos[far], pos, tris) < 0.5])
    return np.concatenate(out) if out else np.zeros(0, dtype=int)


def shell_table(model: Model, state: State, work) -> dict[str, np.ndarray]:
    """One row per 3D cell: the centroid of its nodes ``x, y, z`` (m), ``mean_radius``
    (m, their mean distance from it), the shell's ``area`` (m^2) and enclosed ``volume``
    (m^3), ``turgor`` (Pa, the wall load over the shell's area, averaged over the
    engine's last run, docs/model.md 6), ``eos_pressure`` (Pa, its fluid's mean),
    ``wall_tension`` (N/m: each triangle's mean principal Cauchy tension, weighted by
    its rest area), ``mean_stretch`` (the shell's area stretch ``sqrt(A / A0)``),
    ``max_stretch`` (its triangles' largest ``lambda_1``), each over its intact
    triangles, ``fluid_particles`` and ``removed_triangles``."""
    t, nc, pos = model.topology, model.n_cells, state.pos
    lam, ten = triangle_stretch_tension(pos, t, model.params)
    fluid = t.particle_kind == FLUID
    n_f = np.bincount(t.particle_cell[fluid], minlength=nc)
    p_sum = np.bincount(t.particle_cell[fluid], weights=work.press[fluid], minlength=nc)
    on = state.tri_alive
    a0 = t.tri_rest[on, 3]
    weight = np.bincount(t.tri_cell[on], weights=a0, minlength=nc)
    tension = np.bincount(t.tri_cell[on], weights=a0 * ten[on].mean(1), minlength=nc)
    tension = tension / np.maximum(weight, 1e-300)
    peak = np.full(nc, -np.inf)
    np.maximum.at(peak, t.tri_cell[on], lam[on, 0])
    centre = np.zeros((nc, 3))
    radius = np.zeros(nc)
    for c in range(nc):
        nodes = shell_nodes(model, c)
        centre[c] = pos[nodes].mean(0)
        radius[c] = np.linalg.norm(pos[nodes] - centre[c], axis=1).mean()
    return {
        "cell": np.arange(nc),
        "x": centre[:, 0],
        "y": centre[:, 1],
        "z": centre[:, 2],
        "mean_radius": radius,
        "area": work.cell_perimeter.copy(),
        "volume": work.cell_area.copy(),
        "turgor": work.turgor_mean.copy(),
        "eos_pressure": p_sum / np.maximum(n_f, 1),
        "wall_tension": tension,
        "mean_stretch": np.sqrt(work.cell_perimeter / t.cell_perimeter0),
        "max_stretch": peak,
        "fluid_particles": n_f,
        "removed_triangles": removed_triangles(model, state),
    }


def shell_laplace_error(cells: dict[str, np.ndarray], pressure: str) -> np.ndarray:
    """Relative error of a 3D cell's Laplace law ``T = P R / 2`` (:func:`shell_table`'s
    ``wall_tension`` against its column ``pressure`` times ``mean_radius`` over 2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return cells["wall_tension"] / (cells[pressure] * cells["mean_radius"] / 2) - 1.0


@njit(cache=True)
def contact_load(pos, topo, p, nl, n_cells, alive):
    """Per cell, the outward normal force (N) its own fluid exerts on its wall through the
    wall-fluid contact (eq 9) and the midpoint guards (docs/model.md 4), summed over the
    wall particles: what the force pass gathers into the turgor, at ``pos`` and with the
    list ``nl``. The normal at a wall particle is perpendicular to the chord from its
    ring predecessor to its successor (rings run anticlockwise)."""
    load = np.zeros(n_cells)
    kind, cell = topo.particle_kind, topo.particle_cell
    for i in range(pos.shape[0]):
        if kind[i] == FLUID:
            continue
        first, last = nl.start[i], nl.split[i]
        _, _, _, ox, oy, _ = _wall_fluid_contacts(i, pos, cell, cell[i], p, nl.idx, first, last)
        if p.guard:
            _, _, gx, gy = _guards_on_wall(
                i, pos, cell, cell[i], topo, alive, p, nl.idx, first, last
            )
            ox += gx
            oy += gy
        load[cell[i]] += _outward_load(i, pos, topo, ox, oy)
    return load


def ring_polygons(model: Model, pos: np.ndarray) -> list[np.ndarray]:
    """Each cell's wall as a closed polygon, in ring order (n_w, 2)."""
    t = model.topology
    return [pos[t.bond_a[t.bond_cell == c]] for c in range(model.n_cells)]


def removed_triangles(model: Model, state: State) -> np.ndarray:
    """Per cell, the triangles removed from its shell (a 3D cell; int, n_cells)."""
    t = model.topology
    return np.bincount(t.tri_cell[~state.tri_alive], minlength=model.n_cells)


def freed_nodes(model: Model, state: State) -> int:
    """The shell nodes left with no intact triangle (a 3D cell): free particles now."""
    t = model.topology
    held = np.zeros(model.n_particles, dtype=bool)
    held[t.tri_nodes[state.tri_alive].ravel()] = True
    nodes = np.zeros(model.n_particles, dtype=bool)
    nodes[t.tri_nodes.ravel()] = True
    return int((nodes & ~held).sum())


def ruptured_cells(model: Model, state: State) -> np.ndarray:
    """Bool per cell: at least one of its wall bonds has ruptured (cracked or separated;
    NRC counts these cells), or, in 3D, a triangle of its shell has been removed."""
    if model.n_triangles:
        return removed_triangles(model, state) > 0
    t = model.topology
    return np.bincount(t.bond_cell, weights=state.bond_crack > 0.0, minlength=model.n_cells) > 0


def opened_cells(model: Model, state: State) -> np.ndarray:
    """Bool per cell: a wall bond has separated, so its wall is no longer a closed ring
    and its polygon (area, centroid) means nothing; in 3D, a triangle has been removed
    (a hole)."""
    if model.n_triangles:
        return removed_triangles(model, state) > 0
    t = model.topology
    return np.bincount(t.bond_cell, weights=~state.bond_alive, minlength=model.n_cells) > 0


# a cracked cell whose wall is still closed counts as drained once it has lost this share
# of its sap (since the press began) through its cracks
DRAINED_SHARE = 0.5
# what a cell's wall has become, in the order each overrides the last (cell_states)
CELL_STATES = ("intact", "cracked", "drained", "opened")


def cell_states(model: Model, state: State, drained_share: np.ndarray) -> np.ndarray:
    """Per cell, its index in :data:`CELL_STATES`: ``opened`` (a wall bond separated, so
    its sap is free to leave), else ``drained`` (its wall cracked, still closed, and it
    has lost at least :data:`DRAINED_SHARE` of its sap through the cracks;
    ``drained_share`` per cell, 0-1), else ``cracked`` (a wall bond holds a crack), else
    ``intact``. Cracked, drained and opened cells are the ruptured ones NRC counts."""
    out = np.zeros(model.n_cells, dtype=np.int64)
    out[ruptured_cells(model, state)] = 1
    out[(out == 1) & (np.asarray(drained_share) >= DRAINED_SHARE)] = 2
    out[opened_cells(model, state)] = 3
    return out


def state_counts(states: np.ndarray) -> dict[str, int]:
    """``{"intact_cells": n, "cracked_cells": n, "drained_cells": n, "opened_cells": n}``
    of :func:`cell_states`' array."""
    n = np.bincount(states, minlength=len(CELL_STATES))
    return {f"{name}_cells": int(k) for name, k in zip(CELL_STATES, n, strict=True)}


def cell_rows(model: Model, state: State, cells: dict[str, np.ndarray]) -> dict:
    """:func:`cell_table`'s columns as written to cells.csv and cells_timeseries.csv:
    with ``ruptured`` (:func:`ruptured_cells`) and ``opened`` (:func:`opened_cells`), and
    an opened cell's geometry (``x``, ``y``, ``area``, ``perimeter``) NaN."""
    out = dict(cells)
    opened = opened_cells(model, state)
    for k in ("x", "y", "area", "perimeter"):
        if k in out:
            out[k] = np.where(opened, np.nan, out[k])
    out["ruptured"] = ruptured_cells(model, state)
    out["opened"] = opened
    return out


def wall_bond_states(model: Model, state: State) -> dict[str, np.ndarray]:
    """Per cell, its wall bonds that are ``cracked`` (holding a crack) and ``separated``
    (int arrays, n_cells)."""
    t, nc = model.topology, model.n_cells
    cracked = state.bond_alive & (state.bond_crack > 0.0)
    return {
        "cracked": np.bincount(t.bond_cell[cracked], minlength=nc),
        "separated": np.bincount(t.bond_cell[~state.bond_alive], minlength=nc),
    }


def outside_own_cell(model: Model, state: State) -> np.ndarray:
    """Indices of the fluid particles that are not inside their own cell's wall polygon
    (the ring of its wall particles, through any gap a separated bond left), or, in 3D,
    its shell (:func:`outside_own_shell`)."""
    if model.n_triangles:
        return outside_own_shell(model, state)
    t = model.topology
    out = []
    for c, poly in enumerate(ring_polygons(model, state.pos)):
        idx = np.flatnonzero((t.particle_kind == FLUID) & (t.particle_cell == c))
        out.append(idx[~MplPath(poly).contains_points(state.pos[idx])])
    return np.concatenate(out) if out else np.zeros(0, dtype=int)


def leaked_fluid(model: Model, state: State, outside: np.ndarray | None = None) -> np.ndarray:
    """Indices of the fluid particles that are not inside their own cell's wall polygon
    while that wall is closed: fluid through an intact wall, a defect of the model (0
    expected). The fluid of an opened cell (one with a separated wall bond) is free to
    leave and is escaped (:func:`escaped_fluid`), not leaked. ``outside``:
    :func:`outside_own_cell`, if already at hand."""
    outside = outside_own_cell(model, state) if outside is None else outside
    return outside[~state.open_cells()[model.topology.particle_cell[outside]]]


def escaped_fluid(model: Model, state: State, outside: np.ndarray | None = None) -> np.ndarray:
    """Indices of the fluid particles of opened cells (a separated wall bond) that are
    outside every cell's wall polygon: sap spilled out of the cells, a result. Fluid out
    of a closed cell is leaked (:func:`leaked_fluid`, a defect), never escaped.
    ``outside``: :func:`outside_own_cell`, if at hand; only those are tested against
    the other cells."""
    outside = outside_own_cell(model, state) if outside is None else outside
    outside = outside[state.open_cells()[model.topology.particle_cell[outside]]]
    if len(outside) == 0 or model.n_triangles:  # a 3D cell: out of its own shell (one cell)
        return outside
    pts = state.pos[outside]
    free = np.ones(len(outside), dtype=bool)
    for poly in ring_polygons(model, state.pos):
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        near = free & np.all((pts >= lo) & (pts <= hi), axis=1)
        if near.any():
            free[np.flatnonzero(near)[MplPath(poly).contains_points(pts[near])]] = False
    return outside[free]


def sap_ledger(model: Model, state: State, escaped: np.ndarray | None = None) -> dict:
    """Per cell (n_cells arrays, kg): the mass of its fluid now (``fluid``), gained by
    osmosis (``osmotic``) and lost through its cracks (``drained``) since it was built,
    and the mass of its fluid that has escaped every wall polygon (``escaped``: needs
    :func:`escaped_fluid`'s indices, else zeros). ``fluid = initial + osmotic - drained``
    to round-off."""
    t, nc = model.topology, model.n_cells
    fluid = t.particle_kind == FLUID
    cells = t.particle_cell[fluid]

    def per_cell(values):
        return np.bincount(cells, weights=values[fluid], minlength=nc)

    out = {
        "fluid": per_cell(state.mass),
        "osmotic": per_cell(state.sap_osmotic),
        "drained": per_cell(state.sap_drained),
        "escaped": np.zeros(nc),
    }
    if escaped is not None and len(escaped):
        out["escaped"] = np.bincount(
            t.particle_cell[escaped], weights=state.mass[escaped], minlength=nc
        )
    return out


def intact_bonds(state: State) -> np.ndarray:
    """Mask of the wall bonds neither cracked nor separated: the ones whose stretch says
    how far the wall is loaded (a broken bond's length says how far its ends parted)."""
    return state.bond_alive & (state.bond_crack == 0.0)


def volumetric_modulus(
    p: np.ndarray, volume: np.ndarray, target: float, band: float = 0.03
) -> np.ndarray:
    """Each cell's volumetric elastic modulus ``epsilon = V dP/dV = dP / d(ln V)`` (Pa),
    the quantity pressure-probe studies report, from its inflation: the least-squares
    slope of turgor ``P`` (Pa) against ``ln V`` (``V`` in m^3, area x depth) over the
    records where ``P`` lies within ``band`` of ``target``, as the cell approaches and
    settles at its turgid state. ``band``: on the 112.8 um circle at 200 kPa, whose
    tangent from eq 15 and Laplace is 0.985 MPa, 3 % gives 1.01 MPa (eq 15's curvature
    biases wider bands up: 10 % gives 1.14), 1 % 0.63 (the load's noise dominates).
    ``p``, ``volume``: (records, cells). NaN for a cell with fewer than 3 such records or
    no spread of volume among them."""
    out = np.full(p.shape[1], np.nan)
    for c in range(p.shape[1]):
        near = np.abs(p[:, c] - target) <= band * target
        x, y = np.log(volume[near, c]), p[near, c]
        if len(x) >= 3 and np.ptp(x) > 0:
            dx = x - x.mean()
            out[c] = float(dx @ (y - y.mean()) / (dx @ dx))
    return out


def kinetic_energy(state: State) -> float:
    """``sum m v^2 / 2`` in J (with the stored half-step velocities)."""
    return 0.5 * float(np.sum(state.mass * (state.vel**2).sum(axis=1)))


def cell_table(model: Model, state: State, work, nl) -> dict[str, np.ndarray]:
    """One row per cell: centroid x, y (m), area (m^2), perimeter (m), depth (m), turgor
    (Pa: the load its fluid puts on its wall per wall area, docs/model.md 6, averaged over
    the steps of the engine's last run; the instantaneous load is noisy, +-20 % in an
    inflated cell), turgor_now (Pa, the same now: :func:`contact_load` over perimeter x
    depth), eos_pressure (Pa, the mean equation-of-state pressure of its fluid
    particles), mean wall tension (N) and max wall stretch ``l/l0`` over its intact
    bonds (:func:`intact_bonds`; NaN if none is left). Pass the engine's
    work buffers and neighbour list (``engine.work``, ``engine.nl``)."""
    t = model.topology
    lam, ten = bond_stretch_tension(state.pos, t, model.params)
    ten = ten * (1.0 - state.bond_crack / model.params.z0)  # a cracked strip's net section
    nc = model.n_cells
    fluid = t.particle_kind == FLUID
    n_f = np.bincount(t.particle_cell[fluid], minlength=nc)
    p_mean = np.bincount(t.particle_cell[fluid], weights=work.press[fluid], minlength=nc)
    alive = state.bond_alive
    n_b = np.bincount(t.bond_cell[alive], minlength=nc)
    ten_mean = np.bincount(t.bond_cell[alive], weights=ten[alive], minlength=nc)
    intact = intact_bonds(state)
    max_lam = np.full(nc, -np.inf)
    np.maximum.at(max_lam, t.bond_cell[intact], lam[intact])
    max_lam[np.isinf(max_lam)] = np.nan  # a cell with no intact wall bond left
    cx, cy = np.array([polygon_centroid(poly) for poly in ring_polygons(model, state.pos)]).T
    return {
        "cell": np.arange(nc),
        "x": cx,
        "y": cy,
        "area": work.cell_area.copy(),
        "perimeter": work.cell_perimeter.copy(),
        "depth": work.cell_depth.copy(),
        "turgor": work.turgor_mean.copy(),
        "turgor_now": contact_load(state.pos, t, model.params, nl, nc, state.bond_alive)
        / (work.cell_perimeter * work.cell_depth),
        "eos_pressure": p_mean / np.maximum(n_f, 1),
        "wall_tension": ten_mean / np.maximum(n_b, 1),
        "max_stretch": max_lam,
    }


def wall_energy(model: Model, state: State, order: int = 24) -> float:
    """Elastic energy of the wall bonds, J: ``sum l0 int_1^lambda F_e(x) dx`` (eq 15), by
    Gauss-Legendre quadrature of the force law itself; a cracked bond's times its intact
    share ``1 - a/z0`` (at a fixed crack its force is the intact one's times that)."""
    p, t = model.params, model.topology
    lam, _ = bond_stretch_tension(state.pos, t, p)
    xg, wg = np.polynomial.legendre.leggauss(order)
    total = 0.0
    for b in np.flatnonzero(state.bond_alive):
        x = 1.0 + (lam[b] - 1.0) * (xg + 1.0) / 2.0
        f = np.array([wall_tension(v, p.g, p.z0, p.t0, p.beta, p.a, p.b) for v in x])
        lig = 1.0 - state.bond_crack[b] / p.z0
        total += lig * t.bond_l0[b] * (lam[b] - 1.0) / 2.0 * float(f @ wg)
    return total


def contact_energy(model: Model, state: State) -> float:
    """LJ energy (eq 9, shifted to zero at the cutoff) of the non-bonded pairs, J, and
    the guards' (brute force: for tests and small systems). In 2D or 3D; no contact acts
    across an intact ring bond (2D) or a shell edge (3D)."""
    p, t = model.params, model.topology
    wall = np.flatnonzero(t.particle_kind != FLUID)
    pos = state.pos
    three = pos.shape[1] == 3
    total = 0.0
    for i in wall:
        d = np.linalg.norm(pos - pos[i], axis=1)
        for j in np.flatnonzero((d < max(p.r0_wf, p.r0_ww, p.r0_cc)) & (d > 0)):
            if t.particle_kind[j] == FLUID:
                total += lj_potential(d[j], p.f0_wf, p.r0_wf, p.r0_wf)
            elif j > i:
                if three:
                    bonded = adjacent(i, j, t)
                else:
                    bonded = (j == t.ring_prev[i] and state.bond_alive[t.bond_prev[i]]) or (
                        j == t.ring_next[i] and state.bond_alive[t.bond_next[i]]
                    )
                if bonded:
                    continue
                same = t.particle_cell[j] == t.particle_cell[i]
                r0, f0 = (p.r0_ww, p.f0_ww) if same else (p.r0_cc, p.f0_cc)
                total += lj_potential(d[j], f0, r0, r0)
    if p.guard:
        total += face_guard_energy(model, state) if three else guard_energy(model, state)
    return total


def guard_energy(model: Model, state: State) -> float:
    """Energy of the midpoint guards (docs/model.md 4), J: ``sum w(l) U_g(|x_f - c|)``
    over intact wall bonds and fluid particles within the guard's reach ``r0_g`` of the
    bond's midpoint ``c`` (brute force: for tests and small systems)."""
    p, t = model.params, model.topology
    r0g, f0g = guard_lj(p.r0_wf, p.f0_wf)
    fluid = state.pos[t.particle_kind == FLUID]
    total = 0.0
    for b in np.flatnonzero(state.bond_alive):
        xa, xb = state.pos[t.bond_a[b]], state.pos[t.bond_b[b]]
        w, _ = guard_weight(float(np.hypot(*(xb - xa))), p.r0_wf)
        if w == 0.0:
            continue
        d = np.hypot(*(fluid - 0.5 * (xa + xb)).T)
        for r in d[(d < r0g) & (d > 0)]:
            total += w * lj_potential(r, f0g, r0g, r0g)
    return total


def face_guard_energy(model: Model, state: State) -> float:
    """Energy of a 3D shell's face guards (docs/model.md 9), J: ``sum w(rho) U_g(|x_f -
    c|)`` over the triangles and the fluid within the guard's reach of their centroids
    (physics/contact.py ``face_guard``; brute force: for tests and small systems)."""
    p, t = model.params, model.topology
    r0g, _ = guard_lj(p.r0_wf, p.f0_wf)
    fluid = state.pos[t.particle_kind == FLUID]
    total = 0.0
    for tri in t.tri_nodes:
        x = state.pos[tri]
        near = fluid[np.linalg.norm(fluid - x.mean(0), axis=1) < r0g]
        for xf in near:
            total += face_guard(xf, x[0], x[1], x[2], p.r0_wf, p.f0_wf)[0]
    return total


def shell_energy(model: Model, state: State) -> float:
    """Elastic energy of a 3D shell, J: ``sum A0 W(I)`` over its triangles, ``W`` the
    membrane's energy per rest area at each triangle's invariant (physics/membrane.py
    ``membrane_energy``)."""
    p, t = model.params, model.topology
    total = 0.0
    for tri, rest in zip(t.tri_nodes, t.tri_rest, strict=True):
        inv = np.array([[rest[0], rest[1]], [0.0, rest[2]]])
        l1, l2 = principal_stretches(deformation_gradient(*state.pos[tri], inv))
        w = membrane_energy(stretch_invariant(l1, l2), p.g, p.t0, p.a, p.b, p.beta)
        total += rest[3] * w
    return total


def fluid_energy(model: Model, state: State, depth: np.ndarray) -> float:
    """Internal (compression) energy of the fluid, J: ``sum m_i e(rho_i)`` with ``e`` of
    :func:`turgor.physics.fluid.tait_specific_energy`."""
    p, t = model.params, model.topology
    f = np.flatnonzero(t.particle_kind == FLUID)
    rho = state.rho_star[f] / depth[t.particle_cell[f]]
    e = np.array([tait_specific_energy(r, p.rho0, p.kappa, p.p0) for r in rho])
    return float(np.sum(state.mass[f] * e))


def laplace_error(cells: dict[str, np.ndarray], n_wall: int, pressure: str) -> np.ndarray:
    """Relative error of Laplace's law ``T = P R h`` per cell, with ``P`` the column
    ``pressure`` of the cell table and R the circumradius of the wall polygon
    (perimeter / (2 N sin(pi/N))). Meaningful for round cells only."""
    r = cells["perimeter"] / (2 * n_wall * math.sin(math.pi / n_wall))
    expected = cells[pressure] * r * cells["depth"]
    with np.errstate(divide="ignore", invalid="ignore"):  # a flaccid cell: undefined (NaN)
        return cells["wall_tension"] / expected - 1.0


def void_fraction(model: Model, state: State) -> float:
    """Share of the tissue that no cell covers: inside the convex hull of the cell
    centroids, ``1 - (cell area inside the hull) / (hull area)``; each cell's wall
    polygon is clipped to the hull (docs/model.md 6). NaN for fewer than 3 cells."""
    polys = ring_polygons(model, state.pos)
    if len(polys) < 3:
        return float("nan")
    centroids = np.array([polygon_centroid(p) for p in polys])
    hull = convex_hull(centroids)
    hull_area = polygon_area(hull)
    if hull_area <= 0:
        return float("nan")
    covered = sum(polygon_area(clip_to_convex(p, hull)) for p in polys)
    return 1.0 - covered / hull_area


OUTLINE_PIXEL = 1e-6  # m: the raster the irregular tissue's outline is measured on


def outline_void_fraction(model: Model, state: State, close: float) -> float:
    """Share of an irregular tissue's outline that no cell covers: the cells' wall
    polygons rasterised at :data:`OUTLINE_PIXEL`, their union closed (a dilation then an
    erosion by a disc of radius ``close``, m: gaps narrower than ``2 close`` are inside)
    and its holes filled, so that the voids between cells count and the bays along the
    tissue's edge do not. NaN for fewer than 3 cells."""
    from matplotlib.path import Path
    from scipy import ndimage

    polys = ring_polygons(model, state.pos)
    if len(polys) < 3:
        return float("nan")
    lo = np.min([p.min(0) for p in polys], axis=0) - 2 * close
    hi = np.max([p.max(0) for p in polys], axis=0) + 2 * close
    nx, ny = (np.ceil((hi - lo) / OUTLINE_PIXEL)).astype(int) + 1
    xs = lo[0] + (np.arange(nx) + 0.5) * OUTLINE_PIXEL
    ys = lo[1] + (np.arange(ny) + 0.5) * OUTLINE_PIXEL
    cells = np.zeros((nx, ny), dtype=bool)
    for poly in polys:
        i0, j0 = np.searchsorted(xs, poly.min(0)[0]), np.searchsorted(ys, poly.min(0)[1])
        i1, j1 = np.searchsorted(xs, poly.max(0)[0]), np.searchsorted(ys, poly.max(0)[1])
        gx, gy = np.meshgrid(xs[i0:i1], ys[j0:j1], indexing="ij")
        inside = Path(poly).contains_points(np.column_stack([gx.ravel(), gy.ravel()]))
        cells[i0:i1, j0:j1] |= inside.reshape(gx.shape)
    # closing by a disc, through distance transforms: dilate (within r of a cell), then
    # erode (farther than r from outside the dilation)
    r = close / OUTLINE_PIXEL
    grown = ndimage.distance_transform_edt(~cells) <= r
    closed = ndimage.distance_transform_edt(grown) > r
    outline = ndimage.binary_fill_holes(closed | cells)
    return 1.0 - cells.sum() / outline.sum()


def tissue_void_fraction(model: Model, state: State, layout: str, size: float) -> float:
    """The void fraction of a tissue of ``layout`` (``tissue.layout``): the brick
    tissue's inside the hull of its centroids (:func:`void_fraction`), an irregular
    one's inside its outline closed over gaps narrower than a cell of ``size`` (m)
    (:func:`outline_void_fraction`)."""
    if layout == "brick":
        return void_fraction(model, state)
    return outline_void_fraction(model, state, size / 2)


def lamella_forces(model: Model, state: State) -> np.ndarray:
    """Tension of every middle-lamella bond, N (positive pulls the cells together;
    ``k (|d| - d0)``); broken bonds give 0."""
    t, p = model.topology, model.params
    d = np.linalg.norm(state.pos[t.lamella_a] - state.pos[t.lamella_b], axis=1)
    return np.where(state.lamella_alive, p.k_lamella * (d - t.lamella_d0), 0.0)
