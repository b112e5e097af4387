"""The per-step passes. The terms that share a loop are fused here, visibly:

0. ``fail_bonds``     (serial, over wall and lamella bonds, only with a failure law on):
   ruptures, cracks that run, separations and debonding at the step's positions
   (physics/failure.py); then, after the forces, ``crack_outflow`` (serial, over the
   cracked bonds): each cell's sap outflow through its cracks, driven by its turgor.
1. ``cell_geometry``  (loop over wall bonds): perimeter, area, depth h_c, surface A_c
2. ``equation_of_state`` (loop over fluid): rho = rho*/h_c, P (eq 4)
3. ``force_kick``     (three loops):
   wall i: wall-fluid and wall-wall LJ (eq 9) + the midpoint guards of its bonds
   (docs/model.md 4) + ring bonds (eq 15) + bond damping
   + its middle-lamella bond (gathered by partner index) + plate contacts
   (docs/model.md 7), whose reactions are summed per plate; and the outward load of its
   own cell's fluid, summed per cell into the cell's turgor (docs/model.md 6);
   then, by chunk of particles (one per thread), the pressure + viscosity term (eq 3)
   of each same-cell fluid pair, evaluated once by its lower particle and added to
   both ends (engine/neighbours.py);
   then, fluid i: its pair sums + wall-fluid LJ (eq 9) and guards; and for every
   particle the kick ``v_{n+1/2} = v_{n-1/2} + dt F / m`` into a second velocity buffer
   (less ``dt drag v_{n-1/2}`` while an inflation damps its motion with a drag).
4. ``continuity``     (by chunk, then over fluid, with ``v_{n+1/2}``): ``v_ij . grad
   W_ij`` of each pair, scattered as the forces are, then d rho*/dt (eq 6 + mass term)
   and dm/dt (eq 7, driven by the cell's turgor, less the cell's crack outflow). It
   reuses each pair's ``dW/dr / r`` that the force pass kept (same positions x_n), so it
   evaluates no kernel. With ``engine.integrator = "one-pass"`` the force pass sums the
   pair terms instead, with an extrapolated velocity (docs/model.md 8), and this pass
   keeps only the mass term.
5. ``drift``          (loop over particles): x, rho*, m advanced, the sap ledger of
   osmosis and drainage kept; stability check.

No two threads write the same particle (no atomics): the wall loops gather into their
own particle, and the fluid pairs are scattered within a chunk of particles. Each
particle sums its pair terms in the order a full neighbour list would
(engine/neighbours.py), so neither the half list nor the number of threads changes a
result, to the last bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..physics.contact import (
    GUARD_ON,
    guard_lj,
    guard_weight,
    lj_force_over_r,
    lj_potential,
    plate_force,
)
from ..physics.failure import (
    crack_ligament,
    crack_runs,
    crack_stress_intensity,
    hoop_stress,
    lamella_debonds,
    open_cell_pressure,
    slit_half_width,
    slit_outflow,
    triangle_ruptures,
    wall_bond_ruptures,
)
from ..physics.fluid import (
    continuity_pair,
    osmotic_mass_rate,
    pressure_pair_coef,
    tait_pressure,
    viscous_pair_coef,
    wall_pressure,
    wall_push_coef,
    wall_rate_coef,
)
from ..physics.kernel import kernel_dwdr, kernel_dwdr3, kernel_w3
from ..physics.lamella import lamella_tension
from ..physics.membrane import triangle_stretches
from ..physics.wall import cell_depth, wall_tension
from .neighbours import point, separation, squared_distance, squared_gap
from .shell_pass import (
    adjacent,
    face_guards_on_fluid,
    node_guard_load,
    node_inward_area,
    node_membrane,
    normal_load,
    shell_fluid_cut,
    shell_geometry,
)

FLUID = 0
WALL = 1
BREAK_SEPARATION = 0  # kinds in the break log: a wall bond separated,
BREAK_LAMELLA = 1  # a lamella bond broke,
BREAK_CRACK = 2  # a wall bond cracked (the crack law),
BREAK_TRIANGLE = 3  # a 3D shell's triangle was removed


@njit(cache=True)
def cell_geometry(pos, topo, p, alive, open_depth, perimeter, area, depth, surface):
    """Per-cell perimeter (m), area (m^2, shoelace), depth h_c (m) and surface A_c =
    perimeter h_c + 2 area (m^2), from the wall rings. A ruptured cell keeps the depth
    it had when its wall first broke (``open_depth > 0``): its wall no longer closes
    round its fluid, so the depth closure no longer applies. In 3D (``pos`` with three
    columns) the fluid's density is its own, ``rho = rho*``: every depth is 1;
    ``perimeter`` takes each shell's area (m^2), ``area`` its volume (m^3) and the
    surface of eq 7 is the shell's area (engine/shell_pass.py ``shell_geometry``)."""
    perimeter[:] = 0.0
    area[:] = 0.0
    if pos.shape[1] == 3:  # the shell's area and volume in the boundary and content slots
        shell_geometry(pos, topo, alive, perimeter, area)
        depth[:] = 1.0
        surface[:] = perimeter
        return
    for b in range(topo.bond_a.shape[0]):
        i, j, c = topo.bond_a[b], topo.bond_b[b], topo.bond_cell[b]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        perimeter[c] += math.sqrt(dx * dx + dy * dy)
        area[c] += 0.5 * (pos[i, 0] * pos[j, 1] - pos[j, 0] * pos[i, 1])
    for c in range(perimeter.shape[0]):
        h = p.z0
        if open_depth[c] > 0.0:
            h = open_depth[c]
        elif p.depth_closure and topo.cell_perimeter0[c] > 0.0:
            h = cell_depth(p.z0, perimeter[c] / topo.cell_perimeter0[c], p.beta)
        depth[c] = h
        surface[c] = perimeter[c] * h + 2.0 * area[c]


@njit(parallel=True, cache=True)
def equation_of_state(rho_star, kind, cell, depth, open_depth, p, rho, press, p_over_rho2):
    """3D density ``rho = rho*/h_c`` (kg/m^3; ``h_c = 1`` in 3D), Tait pressure (eq 4, Pa)
    and ``P/rho^2``
    (the per-particle factor of eq 3's pressure term) of the fluid; a ruptured cell's
    fluid carries no tension (physics/failure.py)."""
    for i in prange(rho_star.shape[0]):
        if kind[i] == FLUID:
            r = rho_star[i] / depth[cell[i]]
            rho[i] = r
            press[i] = tait_pressure(r, p.rho0, p.kappa, p.p0)
            if open_depth[cell[i]] > 0.0:
                press[i] = open_cell_pressure(press[i])
            p_over_rho2[i] = press[i] / (r * r)
        else:
            rho[i] = 0.0
            press[i] = 0.0
            p_over_rho2[i] = 0.0


@njit(inline="always", cache=True)
def _bond_force(i, j, b, pos, vel, topo, p, alive, crack):
    """Tension (eq 15) plus damping of ring bond ``b`` between ``i`` and ``j``, on ``i``;
    a cracked bond carries its intact part's (physics/failure.py ``crack_ligament``)."""
    if b < 0 or not alive[b]:
        return 0.0, 0.0
    dx = pos[i, 0] - pos[j, 0]
    dy = pos[i, 1] - pos[j, 1]
    r = math.sqrt(dx * dx + dy * dy)
    t = wall_tension(r / topo.bond_l0[b], p.g, p.z0, p.t0, p.beta, p.a, p.b)
    fx = -t * dx / r - p.gamma * (vel[i, 0] - vel[j, 0])
    fy = -t * dy / r - p.gamma * (vel[i, 1] - vel[j, 1])
    if crack[b] > 0.0:
        lig = crack_ligament(crack[b], p.z0)
        return lig * fx, lig * fy
    return fx, fy


@njit(inline="always", cache=True)
def _pair_terms(
    xi, yi, zi, vxi, vyi, vzi, mi, ri, pri, j, pos, vel, mass, rho, p_over_rho2, inv_h, p
):
    """Eq (3) between fluid ``i`` (its position, velocity, mass, density and ``P/rho^2``
    given) and fluid ``j``, from ``i``'s end: ``(g, dx, dy, dz, fx, fy, fz)`` with ``g =
    dW/dr / r`` (0 outside the support, and then no force), ``dx = x_i - x_j`` and the
    force on ``i`` (N). The z terms and the 3D kernel where ``pos`` has three columns."""
    three = pos.shape[1] == 3
    dx, dy, dz, r2 = separation(xi, yi, zi, pos, j)
    if r2 >= 4.0 * p.s * p.s or r2 == 0.0:
        return 0.0, dx, dy, dz, 0.0, 0.0, 0.0
    r = math.sqrt(r2)
    g = kernel_dwdr3(r, p.s) / r if three else kernel_dwdr(r, p.s) / r
    cp = pressure_pair_coef(mi, mass[j], pri, p_over_rho2[j], inv_h, g)
    cv = viscous_pair_coef(mi, mass[j], p.mu, p.mu, ri, rho[j], inv_h, g)
    fz = cp * dz + cv * (vzi - vel[j, 2]) if three else 0.0
    return g, dx, dy, dz, cp * dx + cv * (vxi - vel[j, 0]), cp * dy + cv * (vyi - vel[j, 1]), fz


@njit(inline="always", cache=True)
def _scatter_owned(
    i, pos, vel, vel_est, mass, rho, p_over_rho2, inv_h, p,
    start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
):  # fmt: skip
    """Eq (3) (and, one-pass, the pair sum of eq 6) for each fluid pair that fluid ``i``
    owns in a scattered half list (its arrays, :func:`scatter_chunk`), evaluated once:
    added to ``i``'s sums and, negated (the other end's terms to the bit), to ``j``'s,
    unless ``j`` is a chunk boundary particle; kept per entry (``pair_force``,
    ``pair_vg``) where either end is one. ``i``'s sums already hold every lower owner's
    terms of its chunk, in ascending order, so each particle adds its terms in a full
    list's order."""
    three = pos.shape[1] == 3
    xi, yi, zi = point(pos, i)
    vxi, vyi, vzi = point(vel, i)
    mi, ri, pri = mass[i], rho[i], p_over_rho2[i]
    kept_i = boundary[i]
    fx, fy, fz = point(pair_sum, i)
    acc = pair_rate[i]
    for k in range(start[i], split[i]):
        j = idx[k]
        g, dx, dy, dz, px, py, pz = _pair_terms(
            xi, yi, zi, vxi, vyi, vzi, mi, ri, pri, j, pos, vel, mass, rho, p_over_rho2, inv_h, p
        )
        pair_g[k] = g
        if g == 0.0:
            continue
        vg = 0.0
        if p.one_pass:
            vg = _pair_vg(vel_est, pos, i, j, g)
            acc += continuity_pair(mass[j], vg)
        fx += px
        fy += py
        if three:
            fz += pz
        if kept_i or boundary[j]:
            pair_force[k, 0] = px
            pair_force[k, 1] = py
            if three:
                pair_force[k, 2] = pz
            pair_vg[k] = vg
        if not boundary[j]:
            pair_sum[j, 0] -= px
            pair_sum[j, 1] -= py
            if three:
                pair_sum[j, 2] -= pz
            if p.one_pass:
                pair_rate[j] += continuity_pair(mi, vg)
    pair_sum[i, 0] = fx
    pair_sum[i, 1] = fy
    if three:
        pair_sum[i, 2] = fz
    pair_rate[i] = acc


@njit(inline="always", cache=True)
def scatter_chunk(
    c, bounds,
    start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
    pos, vel, vel_est, mass, rho, p_over_rho2, depth, kind, cell, p,
):  # fmt: skip
    """Chunk ``c`` of a scattered half list: its particles' sums zeroed, then each of its
    fluid owners' pairs in ascending order (:func:`_scatter_owned`). The list's arrays
    come one by one: Numba's parallel loops lose writes made through a named tuple's
    array fields, or a tuple's (numba/numba#7135, #10338, open), so the caller takes
    them out of the list before the loop."""
    for i in range(bounds[c], bounds[c + 1]):
        for d in range(pair_sum.shape[1]):
            pair_sum[i, d] = 0.0
        pair_rate[i] = 0.0
    for i in range(bounds[c], bounds[c + 1]):
        if kind[i] == FLUID:
            inv_h = 1.0 / depth[cell[i]]
            _scatter_owned(
                i, pos, vel, vel_est, mass, rho, p_over_rho2, inv_h, p,
                start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
            )  # fmt: skip


@njit(inline="always", cache=True)
def _scattered_sums(i, mass, nl):
    """Fluid ``i``'s pair sums from a scattered half list (N x y z; the rate of eq 6,
    one-pass or from :func:`_scatter_rate`): a boundary particle reads its terms back
    from the entries, those it does not own (negated) first, skipping any outside the
    support; any other has them in ``pair_sum``, ``pair_rate``. Reads only."""
    if not nl.boundary[i]:
        fx, fy, fz = point(nl.pair_sum, i)
        return fx, fy, fz, nl.pair_rate[i]
    three = nl.pair_sum.shape[1] == 3
    fx = 0.0
    fy = 0.0
    fz = 0.0
    acc = 0.0
    for r in range(nl.rev_start[i], nl.rev_start[i + 1]):
        k = nl.rev_entry[r]
        if nl.pair_g[k] == 0.0:
            continue
        fx += -nl.pair_force[k, 0]
        fy += -nl.pair_force[k, 1]
        if three:
            fz += -nl.pair_force[k, 2]
        acc += continuity_pair(mass[nl.rev_owner[r]], nl.pair_vg[k])
    for k in range(nl.start[i], nl.split[i]):
        if nl.pair_g[k] == 0.0:
            continue
        fx += nl.pair_force[k, 0]
        fy += nl.pair_force[k, 1]
        if three:
            fz += nl.pair_force[k, 2]
        acc += continuity_pair(mass[nl.idx[k]], nl.pair_vg[k])
    return fx, fy, fz, acc


@njit(inline="always", cache=True)
def _fluid_wall_terms(i, pos, alive, topo, p, nbr_idx, nbr_split, nbr_start, shell):
    """The LJ contacts (eq 9) of the wall particles listed near fluid ``i`` and the
    guards of their bonds (2D) or triangles (3D; ``shell`` the step's triangle buffers,
    :func:`force_kick`), N (x y z)."""
    cx, cy, cz, _, _, _ = _wall_fluid_contacts(
        i, pos, topo.particle_cell, -1, p, nbr_idx, nbr_split[i], nbr_start[i + 1]
    )
    if p.guard and pos.shape[1] == 3:
        gx, gy, gz = face_guards_on_fluid(
            i, pos, topo, p, nbr_idx, nbr_split[i], nbr_start[i + 1], shell[2]
        )
        cx += gx
        cy += gy
        cz += gz
    elif p.guard:
        gx, gy = _guards_on_fluid(i, pos, topo, alive, p, nbr_idx, nbr_split[i], nbr_start[i + 1])
        cx += gx
        cy += gy
    return cx, cy, cz


@njit(inline="always", cache=True)
def _boundary_pair(i, j, pos, vel, mass, p_over_rho2, p):
    """Fluid ``i`` and shell node ``j`` of its cell as a boundary particle of mass
    ``p.wall_sap_mass`` (docs/model.md 9): ``(fx, fy, fz, rate)``, eq (3)'s pressure
    term with the node's own ``P / rho^2`` taken as 0, the force on ``i`` (N; on ``j`` its
    opposite), and ``j``'s share of eq (6) in ``i``'s density rate (kg/(m^3 s)). The pair
    does work on the sap's internal energy at the rate its density term gives, so the pair
    conserves energy (the node has no pressure of its own)."""
    dx, dy, dz, r2 = separation(pos[i, 0], pos[i, 1], pos[i, 2], pos, j)
    if r2 >= 4.0 * p.s * p.s or r2 == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    r = math.sqrt(r2)
    g = kernel_dwdr3(r, p.s) / r
    cp = pressure_pair_coef(mass[i], p.wall_sap_mass, p_over_rho2[i], 0.0, 1.0, g)
    vg = g * (
        (vel[i, 0] - vel[j, 0]) * dx + (vel[i, 1] - vel[j, 1]) * dy + (vel[i, 2] - vel[j, 2]) * dz
    )
    return cp * dx, cp * dy, cp * dz, continuity_pair(p.wall_sap_mass, vg)


@njit(inline="always", cache=True)
def _boundary_on_node(i, pos, vel, mass, p_over_rho2, cell, p, nbr_idx, first, last):
    """The boundary pairs' reactions on node ``i`` from its own cell's fluid listed in
    entries ``first:last`` (N, x y z): the sap's pressure pushing on it."""
    fx = fy = fz = 0.0
    for k in range(first, last):
        j = nbr_idx[k]
        if cell[j] == cell[i]:
            bx, by, bz, _ = _boundary_pair(j, i, pos, vel, mass, p_over_rho2, p)
            fx -= bx
            fy -= by
            fz -= bz
    return fx, fy, fz


@njit(inline="always", cache=True)
def _integral_pair(i, j, pos, vel, mass, rho, p_over_rho2, topo, tri_normal, p):
    """Fluid ``i`` and shell node ``j`` of its cell as a patch of the sap's boundary
    (docs/model.md 9, ``fluid.wall_integral``): ``(fx, fy, fz, rate)``, the push on ``i``
    (N, eq W1; on ``j`` its opposite) and ``j``'s share of ``i``'s density rate
    (kg/(m^3 s), eq W2) at velocities ``vel``."""
    _, _, _, r2 = separation(pos[i, 0], pos[i, 1], pos[i, 2], pos, j)
    if r2 >= 4.0 * p.s * p.s:
        return 0.0, 0.0, 0.0, 0.0
    w = kernel_w3(math.sqrt(r2), p.s)
    ax, ay, az = node_inward_area(j, topo, tri_normal)
    c = wall_push_coef(mass[i], p_over_rho2[i] * rho[i], w)
    va = (vel[j, 0] - vel[i, 0]) * ax + (vel[j, 1] - vel[i, 1]) * ay + (vel[j, 2] - vel[i, 2]) * az
    return c * ax, c * ay, c * az, wall_rate_coef(rho[i], w, va)


@njit(inline="always", cache=True)
def _boundary_of_fluid(
    i, pos, vel, mass, rho, p_over_rho2, topo, tri_normal, p, nbr_idx, first, last
):
    """What its own cell's nodes listed in entries ``first:last`` do to fluid ``i`` as
    its sap's boundary: as boundary particles (:func:`_boundary_pair`) or as patches of
    its boundary (:func:`_integral_pair`, ``p.wall_integral``). Force on ``i`` (N, x y z)
    and density rate (kg/(m^3 s)) at velocities ``vel``."""
    fx = fy = fz = rate = 0.0
    cell = topo.particle_cell
    for k in range(first, last):
        j = nbr_idx[k]
        if cell[j] == cell[i]:
            if p.wall_integral:
                bx, by, bz, br = _integral_pair(
                    i, j, pos, vel, mass, rho, p_over_rho2, topo, tri_normal, p
                )
            else:
                bx, by, bz, br = _boundary_pair(i, j, pos, vel, mass, p_over_rho2, p)
            fx += bx
            fy += by
            fz += bz
            rate += br
    return fx, fy, fz, rate


@njit(inline="always", cache=True)
def _integral_on_node(i, pos, mass, rho, p_over_rho2, topo, tri_normal, p, nbr_idx, first, last):
    """The load of its own cell's sap (listed in entries ``first:last``) on node ``i``'s
    patch of the boundary (N, x y z): the sap's pressure at the node, kernel-interpolated
    (eq W3, physics/fluid.py ``wall_pressure``), over the patch's area along its outward
    normal; 0 where no sap is in reach."""
    xi, yi, zi = point(pos, i)
    cell = topo.particle_cell
    num = 0.0
    den = 0.0
    for k in range(first, last):
        j = nbr_idx[k]
        if cell[j] != cell[i]:
            continue
        _, _, _, r2 = separation(xi, yi, zi, pos, j)
        if r2 >= 4.0 * p.s * p.s:
            continue
        vw = mass[j] / rho[j] * kernel_w3(math.sqrt(r2), p.s)
        num += vw * p_over_rho2[j] * rho[j] * rho[j]
        den += vw
    if den == 0.0:
        return 0.0, 0.0, 0.0
    pw = wall_pressure(num, den)
    ax, ay, az = node_inward_area(i, topo, tri_normal)
    return -pw * ax, -pw * ay, -pw * az


@njit(inline="always", cache=True)
def _wall_fluid_contacts(i, pos, cell, own, p, nbr_idx, first, last):
    """Wall-fluid LJ contacts (eq 9) on ``i`` from list entries ``first:last`` (the
    other kind's segment of its list), N: (total x, y, z, and the part from particles
    of cell ``own``, x, y, z; pass ``own = -1`` for none). The z parts are 0 in 2D."""
    three = pos.shape[1] == 3
    xi, yi, zi = point(pos, i)
    r0wf2 = p.r0_wf * p.r0_wf
    fx = 0.0
    fy = 0.0
    fz = 0.0
    ox = 0.0
    oy = 0.0
    oz = 0.0
    for k in range(first, last):
        j = nbr_idx[k]
        dx, dy, dz, r2 = separation(xi, yi, zi, pos, j)
        if r2 < r0wf2 and r2 > 0.0:
            f = lj_force_over_r(math.sqrt(r2), p.f0_wf, p.r0_wf)
            fx += f * dx
            fy += f * dy
            if three:
                fz += f * dz
            if cell[j] == own:
                ox += f * dx
                oy += f * dy
                if three:
                    oz += f * dz
    return fx, fy, fz, ox, oy, oz


@njit(inline="always", cache=True)
def _guard(xf, yf, a, b, pos, p):
    """The midpoint guard of the wall bond ``a``-``b`` on a fluid particle at ``(xf, yf)``
    (docs/model.md 4): ``U = w(l) U_g(|x_f - c|)``, ``c`` the bond's midpoint, ``l`` its
    length, ``U_g`` the potential of eq (9) with the guard's ``r0_g, f0_g``
    (physics/contact.py ``guard_lj``) and ``w`` its guard weight.
    Returns the force on the fluid ``w f_k (x_f - c)`` (N, x and y) and the bond's own
    term ``U dw/dl (x_b - x_a)/l`` on ``a`` (N, x and y; ``b`` takes its negative); ``a``
    and ``b`` each also take half of the fluid's reaction. All zero when out of reach."""
    ex = pos[b, 0] - pos[a, 0]
    ey = pos[b, 1] - pos[a, 1]
    l2 = ex * ex + ey * ey
    on = GUARD_ON * p.r0_wf
    if l2 <= on * on:
        return 0.0, 0.0, 0.0, 0.0
    dx = xf - 0.5 * (pos[a, 0] + pos[b, 0])
    dy = yf - 0.5 * (pos[a, 1] + pos[b, 1])
    r2 = dx * dx + dy * dy
    r0g, f0g = guard_lj(p.r0_wf, p.f0_wf)
    if r2 >= r0g * r0g or r2 == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    l = math.sqrt(l2)
    r = math.sqrt(r2)
    w, dw = guard_weight(l, p.r0_wf)
    fk = w * lj_force_over_r(r, f0g, r0g)
    g = lj_potential(r, f0g, r0g, r0g) * dw / l
    return fk * dx, fk * dy, g * ex, g * ey


@njit(inline="always", cache=True)
def _guards_on_fluid(i, pos, topo, alive, p, nbr_idx, first, last):
    """Force on fluid ``i`` (N) from the midpoint guards of the intact wall bonds that
    start at its listed wall neighbours, entries ``first:last`` (each bond once, from its
    first particle; engine/neighbours.py lists every particle that a guard can reach)."""
    fx = 0.0
    fy = 0.0
    for k in range(first, last):
        a = nbr_idx[k]
        b = topo.bond_next[a]
        if b < 0 or not alive[b]:
            continue
        gx, gy, _, _ = _guard(pos[i, 0], pos[i, 1], a, topo.ring_next[a], pos, p)
        fx += gx
        fy += gy
    return fx, fy


@njit(inline="always", cache=True)
def _guard_of_bond(bond, a, b, sign, pos, cell, own, alive, p, nbr_idx, first, last):
    """The part of :func:`_guards_on_wall` from one bond ``a``-``b``, on ``a`` (``sign =
    1``) or on ``b`` (``sign = -1``)."""
    if bond < 0 or not alive[bond]:
        return 0.0, 0.0, 0.0, 0.0
    on = GUARD_ON * p.r0_wf
    if (pos[b, 0] - pos[a, 0]) ** 2 + (pos[b, 1] - pos[a, 1]) ** 2 <= on * on:
        return 0.0, 0.0, 0.0, 0.0
    fx = 0.0
    fy = 0.0
    ox = 0.0
    oy = 0.0
    for k in range(first, last):
        j = nbr_idx[k]
        px, py, gx, gy = _guard(pos[j, 0], pos[j, 1], a, b, pos, p)
        fx += sign * gx - 0.5 * px
        fy += sign * gy - 0.5 * py
        if cell[j] == own:
            ox -= 0.5 * px
            oy -= 0.5 * py
    return fx, fy, ox, oy


@njit(inline="always", cache=True)
def _guards_on_wall(i, pos, cell, own, topo, alive, p, nbr_idx, first, last):
    """Force on wall particle ``i`` (N) from the midpoint guards of its two ring bonds
    against its listed fluid neighbours, entries ``first:last``: half of each fluid's
    reaction and the bond's own term (:func:`_guard`). Returns (x, y, and the reaction
    from fluid of cell ``own``, x, y: that fluid's push on the wall)."""
    nx, ny, nox, noy = _guard_of_bond(
        topo.bond_next[i], i, topo.ring_next[i], 1.0, pos, cell, own, alive, p, nbr_idx,
        first, last,
    )  # fmt: skip
    px, py, pox, poy = _guard_of_bond(
        topo.bond_prev[i], topo.ring_prev[i], i, -1.0, pos, cell, own, alive, p, nbr_idx,
        first, last,
    )  # fmt: skip
    return nx + px, ny + py, nox + pox, noy + poy


@njit(cache=True)
def wall_fluid_cut(pos, topo, alive, p, cut_w, skin):
    """How far apart a wall and a fluid particle may be listed (m, before the skin):
    ``cut_w``, or, once an intact wall bond may pass its guard's onset before the list
    is rebuilt (``l_max + skin`` past it), ``r0_g + (l_max + skin) / 2``: a fluid
    particle within the guard's reach ``r0_g`` is within ``r0_g + l/2`` of both the
    bond's particles, and ``l`` grows by less than the skin before the next rebuild."""
    if pos.shape[1] == 3:
        return shell_fluid_cut(pos, topo, p, alive, cut_w, skin)
    if not p.guard:
        return cut_w
    l2max = 0.0
    for b in range(topo.bond_a.shape[0]):
        if alive[b]:
            i, j = topo.bond_a[b], topo.bond_b[b]
            l2max = max(l2max, (pos[j, 0] - pos[i, 0]) ** 2 + (pos[j, 1] - pos[i, 1]) ** 2)
    reach = math.sqrt(l2max) + skin
    if reach <= GUARD_ON * p.r0_wf:
        return cut_w
    r0g, _ = guard_lj(p.r0_wf, p.f0_wf)
    return max(cut_w, r0g + 0.5 * reach)


@njit(inline="always", cache=True)
def _outward_load(i, pos, topo, ox, oy):
    """The push ``(ox, oy)`` of a cell's own fluid on its wall particle ``i`` along the
    outward normal (N): the normal is perpendicular to the chord from the particle's
    ring predecessor to its successor (rings run anticlockwise)."""
    a, b = topo.ring_prev[i], topo.ring_next[i]
    if a < 0 or b < 0:
        return 0.0
    tx = pos[b, 0] - pos[a, 0]
    ty = pos[b, 1] - pos[a, 1]
    tn = math.sqrt(tx * tx + ty * ty)
    if tn == 0.0:
        return 0.0
    return (ox * ty - oy * tx) / tn


@njit(inline="always", cache=True)
def _lamella_partner(i, topo, lam_alive):
    """(partner, bond) of wall particle ``i``'s intact lamella bond, or (-1, -1)."""
    lb = topo.particle_lamella[i]
    if lb < 0 or not lam_alive[lb]:
        return -1, -1
    a = topo.lamella_a[lb]
    return (topo.lamella_b[lb] if a == i else a), lb


@njit(inline="always", cache=True)
def _lamella_force(i, j, lb, pos, topo, p):
    """Middle-lamella bond ``lb`` between ``i`` and ``j``, force on ``i`` (N, x y z; z 0
    in 2D)."""
    d = math.sqrt(squared_distance(pos, i, j))
    if d == 0.0:
        return 0.0, 0.0, 0.0
    t = lamella_tension(d, topo.lamella_d0[lb], p.k_lamella)
    dz = pos[i, 2] - pos[j, 2] if pos.shape[1] == 3 else 0.0
    return -t * (pos[i, 0] - pos[j, 0]) / d, -t * (pos[i, 1] - pos[j, 1]) / d, -t * dz / d


@njit(inline="always", cache=True)
def _wall_forces(
    i, pos, vel, cell, alive, crack, lam_alive, topo, p, nbr_start, nbr_split, nbr_idx
):
    """LJ contacts (eq 9) on wall ``i`` from fluid and non-bonded wall particles and
    the midpoint guards of its bonds against the fluid, plus its two ring bonds (eq 15
    and damping) and its middle-lamella bond, whose partner is excluded from the
    wall-wall repulsion."""
    fx, fy, _, ox, oy, _ = _wall_fluid_contacts(
        i, pos, cell, cell[i], p, nbr_idx, nbr_start[i], nbr_split[i]
    )
    if p.guard:
        gx, gy, gox, goy = _guards_on_wall(
            i, pos, cell, cell[i], topo, alive, p, nbr_idx, nbr_start[i], nbr_split[i]
        )
        fx += gx
        fy += gy
        ox += gox
        oy += goy
    load = _outward_load(i, pos, topo, ox, oy)
    prev, nxt = topo.ring_prev[i], topo.ring_next[i]
    bprev, bnext = topo.bond_prev[i], topo.bond_next[i]
    partner, lb = _lamella_partner(i, topo, lam_alive)
    fx, fy, _ = _wall_wall_contacts(
        i, pos, cell, alive, topo, p, nbr_idx, nbr_split[i], nbr_start[i + 1], partner,
        fx, fy, 0.0,
    )  # fmt: skip
    bx, by = _bond_force(i, nxt, bnext, pos, vel, topo, p, alive, crack)
    cx, cy = _bond_force(i, prev, bprev, pos, vel, topo, p, alive, crack)
    if partner >= 0:
        lx, ly, _ = _lamella_force(i, partner, lb, pos, topo, p)
        return fx + bx + cx + lx, fy + by + cy + ly, load
    return fx + bx + cx, fy + by + cy, load


@njit(inline="always", cache=True)
def _ring_neighbours(i, alive, topo):
    """The ring neighbours (previous, next) that an intact bond joins wall particle ``i``
    to in 2D, -1 for none (no LJ contact acts across a bond)."""
    prev = -1
    nxt = -1
    bp, bn = topo.bond_prev[i], topo.bond_next[i]
    if bp >= 0 and alive[bp]:
        prev = topo.ring_prev[i]
    if bn >= 0 and alive[bn]:
        nxt = topo.ring_next[i]
    return prev, nxt


@njit(inline="always", cache=True)
def _wall_wall_contacts(i, pos, cell, alive, topo, p, nbr_idx, first, last, partner, fx, fy, fz):
    """The running force sums ``(fx, fy, fz)`` on wall particle ``i`` (N) plus the LJ
    contacts (eq 9) of its listed wall neighbours, entries ``first:last``: of its own
    cell's wall at ``r0_ww, f0_ww``, of another cell's at ``r0_cc, f0_cc``; none with the
    particles the wall joins it to (an intact ring bond in 2D, a shell edge in 3D) or
    its lamella ``partner``."""
    three = pos.shape[1] == 3
    prev, nxt = -1, -1
    if not three:
        prev, nxt = _ring_neighbours(i, alive, topo)
    ci = cell[i]
    for k in range(first, last):
        j = nbr_idx[k]
        if j == prev or j == nxt or j == partner:  # noqa: SIM109 (a hot loop, kept plain)
            continue
        if three and adjacent(i, j, topo):  # even once its triangles are gone (module doc)
            continue
        r2 = squared_distance(pos, i, j)
        if cell[j] == ci:
            r0, f0 = p.r0_ww, p.f0_ww
        else:
            r0, f0 = p.r0_cc, p.f0_cc
        if r2 < r0 * r0 and r2 > 0.0:
            f = lj_force_over_r(math.sqrt(r2), f0, r0)
            fx += f * (pos[i, 0] - pos[j, 0])
            fy += f * (pos[i, 1] - pos[j, 1])
            if three:
                fz += f * (pos[i, 2] - pos[j, 2])
    return fx, fy, fz


@njit(cache=True)  # not inlined: the slab's force pass stays as lean as it was
def _node_forces(
    i, pos, vel, mass, rho, p_over_rho2, cell, alive, lam_alive, topo, p, nbr_start, nbr_split,
    nbr_idx, shell,
):  # fmt: skip
    """The forces on shell node ``i`` (N, x y z) and its own fluid's push along its
    normal (N, the wall load): LJ contacts (eq 9) from its listed fluid and from wall
    nodes it shares no edge with, its triangles' face guards against its fluid, its
    share of their membrane forces and its edges' damping (engine/shell_pass.py), and
    its middle-lamella bond. ``shell``: the step's triangle buffers (membrane forces,
    area vectors, face shapes; :func:`force_kick`)."""
    tri_force, tri_normal, tri_face = shell
    first, split, last = nbr_start[i], nbr_split[i], nbr_start[i + 1]
    fx, fy, fz, ox, oy, oz = _wall_fluid_contacts(i, pos, cell, cell[i], p, nbr_idx, first, split)
    fx, fy, fz, ox, oy, oz = node_guard_load(
        i, pos, cell, topo, p, nbr_idx, first, split, tri_face, fx, fy, fz, ox, oy, oz
    )
    if p.wall_sap_mass > 0.0 or p.wall_integral:  # its own sap's load on it, as its boundary
        if p.wall_integral:  # on its patch of the boundary
            bx, by, bz = _integral_on_node(
                i, pos, mass, rho, p_over_rho2, topo, tri_normal, p, nbr_idx, first, split
            )
        else:  # on it as a boundary particle
            bx, by, bz = _boundary_on_node(
                i, pos, vel, mass, p_over_rho2, cell, p, nbr_idx, first, split
            )
        fx += bx
        fy += by
        fz += bz
        ox += bx
        oy += by
        oz += bz
    partner, lb = _lamella_partner(i, topo, lam_alive)
    fx, fy, fz = _wall_wall_contacts(
        i, pos, cell, alive, topo, p, nbr_idx, split, last, partner, fx, fy, fz
    )
    mx, my, mz, nx, ny, nz = node_membrane(i, vel, topo, p, alive, tri_force, tri_normal)
    fx += mx
    fy += my
    fz += mz
    if partner >= 0:
        lx, ly, lz = _lamella_force(i, partner, lb, pos, topo, p)
        fx += lx
        fy += ly
        fz += lz
    return fx, fy, fz, normal_load(ox, oy, oz, nx, ny, nz)


@njit(inline="always", cache=True)
def _plate_push(i, pos, plate_y, k_plate, plate_push):
    """The plates' net push on particle ``i`` along y (N): ``plate_push[i]`` gets the
    push from the bottom plate (upwards) and from the top plate (downwards), both >= 0."""
    up = plate_force(plate_y[0] - pos[i, 1], k_plate)
    down = plate_force(pos[i, 1] - plate_y[1], k_plate)
    plate_push[i, 0] = up
    plate_push[i, 1] = down
    return up - down


@njit(inline="always", cache=True)
def _kick(i, dt, vel, force, mass, drag, vel_new):
    """``v_{n+1/2} = v_{n-1/2} + dt F / m`` of particle ``i`` (m/s), less ``dt drag
    v_{n-1/2}`` while an inflation damps its motion (a settling aid, 1/s)."""
    vel_new[i, 0] = vel[i, 0] + dt * force[i, 0] / mass[i]
    vel_new[i, 1] = vel[i, 1] + dt * force[i, 1] / mass[i]
    three = vel.shape[1] == 3
    if three:
        vel_new[i, 2] = vel[i, 2] + dt * force[i, 2] / mass[i]
    if drag > 0.0:
        vel_new[i, 0] -= dt * drag * vel[i, 0]
        vel_new[i, 1] -= dt * drag * vel[i, 1]
        if three:
            vel_new[i, 2] -= dt * drag * vel[i, 2]


@njit(parallel=True, cache=True)
def force_kick(
    dt,
    nl,
    pos,
    vel,
    vel_est,
    mass,
    rho,
    p_over_rho2,
    depth,
    alive,
    crack,
    lam_alive,
    topo,
    p,
    plate_y,
    force,
    vel_new,
    plate_push,
    wall_load,
    drho_pairs,
    shell,
):
    """Total force on every particle (N) and the kick into ``vel_new`` (see module), in
    three loops: the wall particles' forces; the fluid pair terms by chunk, each
    evaluated once by the pair's lower particle; then each fluid particle's sums, and
    every kick.
    ``wall_load[i]`` gets the outward push of wall particle i's own fluid (N), from
    which :func:`cell_turgor` makes each cell's turgor.
    ``plate_push[i]`` gets the push of the (bottom, top) plate on particle i (N, >= 0;
    the plates push fluid too, which only fluid that left a ruptured cell can reach;
    they are normal to y in 2D and in 3D);
    :func:`plate_totals` sums them in a fixed order, so the plate forces do not depend
    on how the threads split the loop. ``shell``: a 3D cell's triangle buffers from
    engine/shell_pass.py ``shell_forces`` (membrane forces, area vectors, face shapes;
    empty in 2D)."""
    kind, cell = topo.particle_kind, topo.particle_cell
    start, split, idx = nl.start, nl.split, nl.idx
    bounds, boundary, pair_g, pair_force = nl.bounds, nl.boundary, nl.pair_g, nl.pair_force
    pair_vg, pair_sum, pair_rate = nl.pair_vg, nl.pair_sum, nl.pair_rate
    dim = pos.shape[1]
    for i in prange(pos.shape[0]):
        if kind[i] == FLUID:
            continue  # its pairs are scattered below, by chunk
        if dim == 3:
            fx, fy, fz, wall_load[i] = _node_forces(
                i, pos, vel, mass, rho, p_over_rho2, cell, alive, lam_alive, topo, p, start, split,
                idx, shell,
            )  # fmt: skip
            force[i, 2] = fz
        else:
            fx, fy, wall_load[i] = _wall_forces(
                i, pos, vel, cell, alive, crack, lam_alive, topo, p, start, split, idx
            )
        if p.plates:
            fy += _plate_push(i, pos, plate_y, p.plate_k, plate_push)
        force[i, 0] = fx
        force[i, 1] = fy
    for c in prange(bounds.shape[0] - 1):  # each chunk's owners in order, one per thread
        scatter_chunk(
            c, bounds,
            start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
            pos, vel, vel_est, mass, rho, p_over_rho2, depth, kind, cell, p,
        )  # fmt: skip
    for i in prange(pos.shape[0]):
        if kind[i] == FLUID:
            fx, fy, fz, drho_pairs[i] = _scattered_sums(i, mass, nl)
            cx, cy, cz = _fluid_wall_terms(i, pos, alive, topo, p, idx, split, start, shell)
            fx += cx
            fy += cy
            fz += cz
            if p.wall_sap_mass > 0.0 or p.wall_integral:  # its cell's nodes, its boundary
                v = vel_est if p.one_pass else vel  # the rate is kept in one-pass only
                bx, by, bz, br = _boundary_of_fluid(
                    i, pos, v, mass, rho, p_over_rho2, topo, shell[1], p, idx, split[i],
                    start[i + 1],
                )  # fmt: skip
                fx += bx
                fy += by
                fz += bz
                drho_pairs[i] += br
            if p.plates:  # only fluid that has left its cell ever reaches a plate
                fy += _plate_push(i, pos, plate_y, p.plate_k, plate_push)
            force[i, 0] = fx
            force[i, 1] = fy
            if dim == 3:
                force[i, 2] = fz
        _kick(i, dt, vel, force, mass, p.drag, vel_new)


@njit(cache=True)
def cell_turgor(wall_load, kind, cell, perimeter, depth, turgor):
    """Each cell's turgor, Pa: the outward load of its fluid on its wall particles,
    summed, over the wall area perimeter x depth (docs/model.md 6). Serial, in particle
    order, so it does not depend on the thread count."""
    turgor[:] = 0.0
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            turgor[cell[i]] += wall_load[i]
    for c in range(turgor.shape[0]):
        area = perimeter[c] * depth[c]
        turgor[c] = turgor[c] / area if area > 0.0 else 0.0


@njit(cache=True)
def plate_totals(plate_push):
    """Compressive force on the (top, bottom) plate, N: the pushes of
    :func:`force_kick` summed serially over the particles."""
    f_top = 0.0
    f_bottom = 0.0
    for i in range(plate_push.shape[0]):
        f_bottom += plate_push[i, 0]
        f_top += plate_push[i, 1]
    return f_top, f_bottom


@njit(inline="always", cache=True)
def reads_cell_means(p):
    """Whether the step needs :func:`cell_means`: only eq 7 on each cell's mean density
    reads them (osmosis on, ``L_p > 0``, with ``osmosis_cell_mean``; see
    :func:`continuity`)."""
    return p.lp > 0.0 and p.osmosis_cell_mean


@njit(cache=True)
def cell_means(kind, cell, press, rho, n_cells):
    """Mean fluid pressure (Pa) and density (kg/m^3) of each cell."""
    p_sum = np.zeros(n_cells)
    r_sum = np.zeros(n_cells)
    cnt = np.zeros(n_cells)
    for i in range(kind.shape[0]):
        if kind[i] == FLUID:
            c = cell[i]
            p_sum[c] += press[i]
            r_sum[c] += rho[i]
            cnt[c] += 1.0
    for c in range(n_cells):
        if cnt[c] > 0:
            p_sum[c] /= cnt[c]
            r_sum[c] /= cnt[c]
    return p_sum, r_sum


@njit(inline="always", cache=True)
def _pair_vg(vel, pos, i, j, g):
    """``(v_i - v_j) . grad_i W_ij`` (1/(m^2 s) in 2D) from the pair's ``g = dW/dr / r``
    at the positions ``pos``; the same bits from either end (each product is of two
    negated factors)."""
    vg = (vel[i, 0] - vel[j, 0]) * (g * (pos[i, 0] - pos[j, 0])) + (vel[i, 1] - vel[j, 1]) * (
        g * (pos[i, 1] - pos[j, 1])
    )
    if vel.shape[1] == 3:
        vg += (vel[i, 2] - vel[j, 2]) * (g * (pos[i, 2] - pos[j, 2]))
    return vg


@njit(inline="always", cache=True)
def _scatter_rate(
    i, pos, vel, mass,
    start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
):  # fmt: skip
    """The pair sum of eq (6) over the pairs fluid ``i`` owns in a scattered half list
    (its arrays, :func:`scatter_chunk`), from the force pass's ``dW/dr / r`` of each
    entry, scattered as the forces are (:func:`_scatter_owned`)."""
    kept_i = boundary[i]
    acc = pair_rate[i]
    for k in range(start[i], split[i]):
        g = pair_g[k]
        if g == 0.0:
            continue
        j = idx[k]
        vg = _pair_vg(vel, pos, i, j, g)
        acc += continuity_pair(mass[j], vg)
        if kept_i or boundary[j]:
            pair_vg[k] = vg
        if not boundary[j]:
            pair_rate[j] += continuity_pair(mass[i], vg)
    pair_rate[i] = acc


@njit(inline="always", cache=True)
def scatter_rate_chunk(
    c, bounds,
    start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
    pos, vel, mass, kind,
):  # fmt: skip
    """Chunk ``c``'s rates zeroed, then each of its fluid owners' pairs in ascending
    order (:func:`_scatter_rate`; the arrays as for :func:`scatter_chunk`)."""
    for i in range(bounds[c], bounds[c + 1]):
        pair_rate[i] = 0.0
    for i in range(bounds[c], bounds[c + 1]):
        if kind[i] == FLUID:
            _scatter_rate(
                i, pos, vel, mass,
                start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
            )  # fmt: skip


@njit(parallel=True, cache=True)
def continuity(
    nl,
    pos,
    vel_new,
    mass,
    rho,
    press,
    rho_star,
    surface,
    cell_turgor,
    cell_rho,
    cell_drain,
    open_depth,
    topo,
    p,
    drho_pairs,
    drho_star,
    dmass,
    ddrain,
    tri_normal,
):
    """``d rho*_i/dt = sum_j m_j v_ij . grad W_ij + (rho*_i/m_i) dm_i/dt`` (eq 5-6, with
    the half-step velocity) and ``dm_i/dt`` for the fluid: the osmotic gain ``dmass[i]``
    (eq 7 with the cell's turgor, its wall load, and mean density; or each particle's
    own P and rho) less the loss through the cell's cracks ``ddrain[i]``, the cell's
    outflow ``cell_drain`` (kg/s, :func:`crack_outflow`) shared over its fluid
    particles. Both are a cell's water content changing, by the same route. The pair
    sums are scattered by chunk as the forces are, from each pair's ``dW/dr / r`` that
    the force pass kept at the same positions (:func:`scatter_rate_chunk`). An opened
    cell is no osmometer any more (its wall no longer encloses its fluid, which leaves
    as particles): its fluid's mass stays."""
    kind, cell = topo.particle_kind, topo.particle_cell
    start, split, idx = nl.start, nl.split, nl.idx
    bounds, boundary, pair_g, pair_force = nl.bounds, nl.boundary, nl.pair_g, nl.pair_force
    pair_vg, pair_sum, pair_rate = nl.pair_vg, nl.pair_sum, nl.pair_rate
    if not p.one_pass:  # each chunk's owners in order, one chunk per thread
        for c in prange(bounds.shape[0] - 1):
            scatter_rate_chunk(
                c, bounds,
                start, split, idx, boundary, pair_g, pair_force, pair_vg, pair_sum, pair_rate,
                pos, vel_new, mass, kind,
            )  # fmt: skip
    for i in prange(vel_new.shape[0]):
        if kind[i] != FLUID:
            drho_star[i] = 0.0
            dmass[i] = 0.0
            ddrain[i] = 0.0
            continue
        # one-pass: summed by the force pass, with the extrapolated velocity
        acc = drho_pairs[i] if p.one_pass else _scattered_sums(i, mass, nl)[3]
        if (p.wall_sap_mass > 0.0 or p.wall_integral) and not p.one_pass:  # its boundary
            # only the rate is read: the density stands in for P / rho^2, which it needs not
            acc += _boundary_of_fluid(
                i, pos, vel_new, mass, rho, rho, topo, tri_normal, p, idx, split[i], start[i + 1]
            )[3]
        c = cell[i]
        dm = 0.0
        if p.lp > 0.0 and open_depth[c] == 0.0:
            if p.osmosis_cell_mean:
                r_c, p_c = cell_rho[c], cell_turgor[c]
            else:
                r_c, p_c = rho[i], press[i]
            dm = osmotic_mass_rate(
                surface[c], p.lp, r_c, p_c, p.osmotic_potential, topo.cell_n_fluid[c]
            )
        dd = 0.0
        if cell_drain[c] > 0.0 and open_depth[c] == 0.0:
            dd = cell_drain[c] / topo.cell_n_fluid[c]
        dmass[i] = dm
        ddrain[i] = dd
        drho_star[i] = acc + rho_star[i] / mass[i] * (dm - dd)


@njit(parallel=True, cache=True)
def drift(
    dt,
    pos,
    vel,
    vel_new,
    rho_star,
    mass,
    drho_star,
    dmass,
    ddrain,
    sap_osmotic,
    sap_drained,
    pos_at_build,
    v_limit,
    p,
    force,
    force_prev,
    vel_est,
):
    """``x += dt v_{n+1/2}``, ``rho* += dt drho*``, ``m += dt (dm_osmotic - dm_drained)``
    with each term also added to the particle's sap ledger; ``vel`` takes the new
    half-step velocity. Returns (max squared displacement since the list was built,
    number of particles with a non-finite or too-large velocity)."""
    max_d2 = 0.0
    bad = 0
    lim2 = v_limit * v_limit
    three = pos.shape[1] == 3
    for i in prange(pos.shape[0]):
        vx, vy = vel_new[i, 0], vel_new[i, 1]
        vel[i, 0] = vx
        vel[i, 1] = vy
        pos[i, 0] += dt * vx
        pos[i, 1] += dt * vy
        v2 = vx * vx + vy * vy
        vz = 0.0
        if three:
            vz = vel_new[i, 2]
            vel[i, 2] = vz
            pos[i, 2] += dt * vz
            v2 += vz * vz
        rho_star[i] += dt * drho_star[i]
        mass[i] += dt * (dmass[i] - ddrain[i])
        sap_osmotic[i] += dt * dmass[i]
        sap_drained[i] += dt * ddrain[i]
        if p.one_pass:  # the next step's v_{n+3/2}: its force extrapolated, 2 F_n - F_{n-1}
            _extrapolate(i, 0, vx, dt, mass, p.drag, force, force_prev, vel_est)
            _extrapolate(i, 1, vy, dt, mass, p.drag, force, force_prev, vel_est)
            if three:
                _extrapolate(i, 2, vz, dt, mass, p.drag, force, force_prev, vel_est)
        max_d2 = max(max_d2, squared_gap(pos, i, pos_at_build, i))
        if not (v2 < lim2):
            bad += 1
    return max_d2, bad


@njit(inline="always", cache=True)
def _extrapolate(i, d, v, dt, mass, drag, force, force_prev, vel_est):
    """Component ``d`` of the one-pass scheme's next half-step velocity, from the force
    extrapolated as ``2 F_n - F_{n-1}`` (m/s); ``force_prev`` takes ``F_n``."""
    f = 2.0 * force[i, d] - force_prev[i, d]
    vel_est[i, d] = v + dt * f / mass[i] - dt * drag * v
    force_prev[i, d] = force[i, d]


@njit(inline="always", cache=True)
def _distance(pos, i, j):
    """|x_j - x_i|, m."""
    dx = pos[j, 0] - pos[i, 0]
    dy = pos[j, 1] - pos[i, 1]
    return math.sqrt(dx * dx + dy * dy)


@njit(inline="always", cache=True)
def _log_break(log, step, kind, bond, pos, i, j, gap):
    """Append one break, of the bond between ``i`` and ``j``, to the engine's break log
    (see :func:`break_bonds`), with the bond's midpoint."""
    k = log.count[0]
    log.step[k] = step
    log.kind[k] = kind
    log.bond[k] = bond
    log.x[k] = pos[i, 0] + 0.5 * (pos[j, 0] - pos[i, 0])
    log.y[k] = pos[i, 1] + 0.5 * (pos[j, 1] - pos[i, 1])
    log.z[k] = 0.0
    log.gap[k] = gap
    log.count[0] = k + 1


@njit(inline="always", cache=True)
def _remove_triangle(t, step, pos, alive, open_depth, topo, log, gap):
    """Triangle ``t`` of a 3D shell is removed: no force, no guard, no area; its cell
    opens (``open_depth`` takes the 3D depth, 1) if it is its first; logged
    (BREAK_TRIANGLE, its centroid)."""
    alive[t] = False
    c = topo.tri_cell[t]
    if open_depth[c] == 0.0:
        open_depth[c] = 1.0
    k = log.count[0]
    log.step[k] = step
    log.kind[k] = BREAK_TRIANGLE
    log.bond[k] = t
    n0, n1, n2 = topo.tri_nodes[t, 0], topo.tri_nodes[t, 1], topo.tri_nodes[t, 2]
    log.x[k] = (pos[n0, 0] + pos[n1, 0] + pos[n2, 0]) / 3.0
    log.y[k] = (pos[n0, 1] + pos[n1, 1] + pos[n2, 1]) / 3.0
    log.z[k] = (pos[n0, 2] + pos[n1, 2] + pos[n2, 2]) / 3.0
    log.gap[k] = gap
    log.count[0] = k + 1


@njit(inline="always", cache=True)
def _separate(b, alive, crack, open_depth, depth, topo, p):
    """Wall bond ``b`` separates: no force, no damping; its cell opens (``open_depth``
    takes the depth now) if this is its first separated bond."""
    alive[b] = False
    crack[b] = p.z0
    c = topo.bond_cell[b]
    if open_depth[c] == 0.0:
        open_depth[c] = depth[c]


@njit(cache=True)
def fail_bonds(
    step, dt, pos, alive, crack, lam_alive, open_depth, depth, plate_y, topo, p, ref, log
):
    """The failure laws at the step's positions (physics/failure.py). An intact wall bond
    stretched past ``lambda_c`` of its turgid length ``ref.bond_length`` ruptures: under
    the crack law it cracks (``crack`` takes the flaw size), under the literal law it
    separates. A cracked bond's crack runs by ``crack_speed dt`` while its stress
    intensity at the wall's hoop stress reaches the toughness, and separates once it
    spans the depth. An intact lamella bond loaded ``F_c`` past its
    ``ref.lamella_tension`` breaks. Each event is appended to ``log`` (BREAK_CRACK,
    BREAK_SEPARATION or BREAK_LAMELLA, the bond, the midpoint, the plate gap). Serial, in
    bond order, so the log does not depend on the threads. Returns the number of cracked
    (not separated) wall bonds."""
    gap = plate_y[1] - plate_y[0]
    cracked = 0
    if not p.rupture:  # cracks made by hand still drain
        for b in range(topo.bond_a.shape[0]):
            if alive[b] and crack[b] > 0.0:
                cracked += 1
    else:
        for b in range(topo.bond_a.shape[0]):
            i, j = topo.bond_a[b], topo.bond_b[b]
            if not alive[b]:
                continue
            length = _distance(pos, i, j)
            if crack[b] == 0.0:
                if not wall_bond_ruptures(length, ref.bond_length[b], p.critical_stretch):
                    continue
                if p.crack_law and p.flaw < p.z0:
                    crack[b] = p.flaw
                    cracked += 1
                    _log_break(log, step, BREAK_CRACK, b, pos, i, j, gap)
                else:
                    _separate(b, alive, crack, open_depth, depth, topo, p)
                    _log_break(log, step, BREAK_SEPARATION, b, pos, i, j, gap)
                continue
            lam = length / topo.bond_l0[b]
            force = crack_ligament(crack[b], p.z0) * wall_tension(
                lam, p.g, p.z0, p.t0, p.beta, p.a, p.b
            )
            k = crack_stress_intensity(hoop_stress(force, lam, p.z0, p.t0), crack[b], p.z0)
            if crack_runs(k, p.toughness):
                crack[b] = min(crack[b] + p.crack_speed * dt, p.z0)
            if crack[b] >= p.z0:
                _separate(b, alive, crack, open_depth, depth, topo, p)
                _log_break(log, step, BREAK_SEPARATION, b, pos, i, j, gap)
            else:
                cracked += 1
    if p.rupture:  # a 3D shell's triangles (none in the slab)
        for t in range(topo.tri_nodes.shape[0]):
            if not alive[t]:
                continue
            r = topo.tri_rest[t]
            n0, n1, n2 = topo.tri_nodes[t, 0], topo.tri_nodes[t, 1], topo.tri_nodes[t, 2]
            l1, _ = triangle_stretches(pos, n0, n1, n2, r[0], r[1], r[2])
            if triangle_ruptures(l1, ref.tri_stretch[t], p.critical_stretch):
                _remove_triangle(t, step, pos, alive, open_depth, topo, log, gap)
    if p.debond:
        for lb in range(topo.lamella_a.shape[0]):
            i, j = topo.lamella_a[lb], topo.lamella_b[lb]
            if not lam_alive[lb]:
                continue
            t = lamella_tension(_distance(pos, i, j), topo.lamella_d0[lb], p.k_lamella)
            if lamella_debonds(t, ref.lamella_tension[lb], p.lamella_force):
                lam_alive[lb] = False
                _log_break(log, step, BREAK_LAMELLA, lb, pos, i, j, gap)
    return cracked


@njit(inline="always", cache=True)
def _glued(i, topo, lam_alive):
    """Whether wall particle ``i`` is glued to a neighbour by an intact lamella bond."""
    lb = topo.particle_lamella[i]
    return lb >= 0 and lam_alive[lb]


@njit(cache=True)
def crack_outflow(pos, alive, crack, lam_alive, open_depth, topo, p, turgor, rate):
    """Each closed cell's sap outflow through the cracks of its wall, kg/s, into
    ``rate``: for every cracked bond, ``rho0`` times the flow (physics/failure.py
    ``slit_outflow``) through an elliptical hole as long as the crack (along the depth)
    and as wide as it opens at the strip's strain, driven by the cell's turgor ``turgor``
    (its wall load, Pa) against the pressure outside (0), with the sap's viscosity ``mu``.
    A crack in a strip glued to a neighbour at both ends (intact lamella bonds) opens
    onto the middle lamella and the neighbour's wall, not onto a free space: no
    pressure difference drives sap through it once that thin layer is full, so it does
    not drain (unless ``p.drain_glued``). Serial, in bond order."""
    rate[:] = 0.0
    for b in range(topo.bond_a.shape[0]):
        a = crack[b]
        c = topo.bond_cell[b]
        if a == 0.0 or not alive[b] or open_depth[c] > 0.0:
            continue
        if not p.drain_glued and (
            _glued(topo.bond_a[b], topo, lam_alive) and _glued(topo.bond_b[b], topo, lam_alive)
        ):
            continue
        strain = _distance(pos, topo.bond_a[b], topo.bond_b[b]) / topo.bond_l0[b] - 1.0
        half_width = slit_half_width(a, strain, p.opening_scale)
        rate[c] += p.rho0 * slit_outflow(turgor[c], 0.5 * a, half_width, p.mu, p.rho0)
