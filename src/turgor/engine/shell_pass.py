"""The 3D cell's wall in the step: a triangulated shell of wall nodes (docs/model.md 9).

The fluid's passes are the slab's (engine/passes.py, written once for both dimensions);
what a shell adds is here, called from them where ``pos`` has three columns:

1. ``shell_geometry`` (serial, over the triangles): each cell's shell area (m^2, in the
   cell's ``perimeter`` slot: the boundary's measure) and enclosed volume (m^3, in its
   ``area`` slot: the content's measure), so that the turgor (wall load over boundary
   x depth, depth 1) and osmosis (eq 7 with ``A_c`` the shell's area) read them as the
   slab reads its ring's.
2. ``shell_forces`` (parallel, over the triangles): each triangle's membrane forces on
   its three nodes (physics/membrane.py ``membrane_forces``), its area vector and its
   principal stretches, into per-triangle buffers, each triangle evaluated once.
3. ``node_forces`` (per wall node, inside the force pass): the LJ contacts (eq 9) of
   its listed fluid and of wall nodes it shares no mesh edge with, the face guards of
   its triangles against its listed fluid, its triangles' membrane forces gathered
   from the buffer, the damping of its edges, its lamella bond, and its own fluid's
   push along its normal (the area vectors of its triangles, summed) for the turgor.
   Two nodes of one mesh edge never meet by contact, even once the edge's triangles
   are removed: they stand a mesh spacing apart, below ``r0_ww``, and the contact would
   throw them apart at once (a 30 um cell at 3 um burst at 5 m/s sent a node off at
   137 m/s when it did).
4. ``face_guards_on_fluid`` (per fluid particle): the face guards of the intact
   triangles whose first node it lists.

Every loop gathers into its own particle or triangle, in a fixed order (no scatter, no
atomics), as the slab's passes do.
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..physics.contact import FACE_ON, face_push, face_shape, guard_lj
from ..physics.membrane import membrane_forces, triangle_stretches


@njit(cache=True)
def shell_geometry(pos, topo, alive, boundary, content):
    """Each cell's shell area (m^2) into ``boundary`` and enclosed volume (m^3, the
    divergence theorem: ``x0 . (x1 - x0) x (x2 - x0) / 6`` per outward triangle) into
    ``content``, serially in triangle order, over its intact triangles (``alive``): a
    shell with a hole has the area of what is left, and its "volume" is that part's
    divergence sum, no longer an enclosed volume."""
    boundary[:] = 0.0
    content[:] = 0.0
    for t in range(topo.tri_nodes.shape[0]):
        if not alive[t]:
            continue
        a, b, c = topo.tri_nodes[t, 0], topo.tri_nodes[t, 1], topo.tri_nodes[t, 2]
        nx, ny, nz = _area_vector(pos, a, b, c)
        cell = topo.tri_cell[t]
        boundary[cell] += 0.5 * math.sqrt(nx * nx + ny * ny + nz * nz)
        content[cell] += (pos[a, 0] * nx + pos[a, 1] * ny + pos[a, 2] * nz) / 6.0


@njit(inline="always", cache=True)
def _area_vector(pos, a, b, c):
    """``(x_b - x_a) x (x_c - x_a)``: the triangle's outward normal times twice its area
    (m^2)."""
    ux, uy, uz = pos[b, 0] - pos[a, 0], pos[b, 1] - pos[a, 1], pos[b, 2] - pos[a, 2]
    vx, vy, vz = pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2]
    return uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx


@njit(parallel=True, cache=True)
def shell_forces(pos, topo, p, alive, tri_force, tri_normal, tri_stretch, tri_face):
    """Per triangle: the membrane forces on its nodes (N; ``tri_force[t, 3 k + d]`` on
    its node ``k``, component ``d``), its area vector (m^2), its principal stretches
    ``lambda_1 >= lambda_2`` and what it brings to its face guard (``tri_face[t]``:
    physics/contact.py ``face_shape``, once a step instead of once per fluid
    particle in reach). A removed triangle (``alive`` False) brings nothing: no force,
    no area to its nodes' normals, no guard (its stretches are still measured)."""
    for t in prange(topo.tri_nodes.shape[0]):
        n0, n1, n2 = topo.tri_nodes[t, 0], topo.tri_nodes[t, 1], topo.tri_nodes[t, 2]
        if not alive[t]:
            for k in range(9):
                tri_force[t, k] = 0.0
            for k in range(3):
                tri_normal[t, k] = 0.0
            for k in range(6):
                tri_face[t, k] = 0.0
            tri_stretch[t, 0], tri_stretch[t, 1] = triangle_stretches(
                pos, n0, n1, n2, topo.tri_rest[t, 0], topo.tri_rest[t, 1], topo.tri_rest[t, 2]
            )
            continue
        r = topo.tri_rest[t]
        f1x, f1y, f1z, f2x, f2y, f2z, l1, l2 = membrane_forces(
            pos, n0, n1, n2, r[0], r[1], r[2], r[3], p.g, p.t0, p.a, p.b, p.beta
        )
        tri_force[t, 0] = -(f1x + f2x)
        tri_force[t, 1] = -(f1y + f2y)
        tri_force[t, 2] = -(f1z + f2z)
        tri_force[t, 3] = f1x
        tri_force[t, 4] = f1y
        tri_force[t, 5] = f1z
        tri_force[t, 6] = f2x
        tri_force[t, 7] = f2y
        tri_force[t, 8] = f2z
        nx, ny, nz = _area_vector(pos, n0, n1, n2)
        tri_normal[t, 0] = nx
        tri_normal[t, 1] = ny
        tri_normal[t, 2] = nz
        tri_stretch[t, 0] = l1
        tri_stretch[t, 1] = l2
        cx, cy, cz, rho, w, dw = face_shape(pos, n0, n1, n2, p.r0_wf)
        tri_face[t, 0] = cx
        tri_face[t, 1] = cy
        tri_face[t, 2] = cz
        tri_face[t, 3] = rho
        tri_face[t, 4] = w
        tri_face[t, 5] = dw


@njit(inline="always", cache=True)
def edge_intact(i, j, topo, alive):
    """Whether an intact triangle of node ``i`` has node ``j`` (the edge ``i-j`` is
    held)."""
    for e in range(topo.node_tri_start[i], topo.node_tri_start[i + 1]):
        t = topo.node_tri[e]
        if alive[t] and (
            topo.tri_nodes[t, 0] == j or topo.tri_nodes[t, 1] == j or topo.tri_nodes[t, 2] == j
        ):
            return True
    return False


@njit(inline="always", cache=True)
def adjacent(i, j, topo):
    """Whether nodes ``i`` and ``j`` share an edge of the shell (``node_edge`` of ``i``
    holds its edge neighbours ascending; a handful, searched in turn)."""
    for e in range(topo.node_edge_start[i], topo.node_edge_start[i + 1]):
        k = topo.node_edge[e]
        if k == j:
            return True
        if k > j:
            return False
    return False


@njit(inline="always", cache=True)
def _face(xf, yf, zf, tri_face, t, p):
    """The face guard of triangle ``t`` (its shape from ``tri_face``) on fluid at ``(xf,
    yf, zf)``: physics/contact.py ``face_push``."""
    f = tri_face[t]
    return face_push(xf, yf, zf, f[0], f[1], f[2], f[3], f[4], f[5], p.r0_wf, p.f0_wf)


@njit(cache=True)  # not inlined: the slab's fluid loop stays as lean as it was
def face_guards_on_fluid(i, pos, topo, p, nbr_idx, first, last, tri_face):
    """Force on fluid ``i`` (N) from the face guards of the triangles whose first node is
    among its listed wall neighbours, entries ``first:last`` (each triangle once)."""
    fx = 0.0
    fy = 0.0
    fz = 0.0
    xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
    for k in range(first, last):
        a = nbr_idx[k]
        for e in range(topo.node_tri_start[a], topo.node_tri_start[a + 1]):
            if topo.node_tri_slot[e] != 0:
                continue
            t = topo.node_tri[e]
            if tri_face[t, 4] == 0.0:
                continue
            _, px, py, pz, _ = _face(xi, yi, zi, tri_face, t, p)
            fx += px
            fy += py
            fz += pz
    return fx, fy, fz


@njit(inline="always", cache=True)
def _face_guards_on_node(i, pos, cell, own, topo, p, nbr_idx, first, last, tri_face):
    """Force on node ``i`` (N) from the face guards of its triangles against its listed
    fluid, entries ``first:last``: a third of each fluid's reaction and the spread term
    (physics/contact.py ``face_push``). Returns (x, y, z, and the reaction from
    fluid of cell ``own``, x, y, z)."""
    fx = 0.0
    fy = 0.0
    fz = 0.0
    ox = 0.0
    oy = 0.0
    oz = 0.0
    for e in range(topo.node_tri_start[i], topo.node_tri_start[i + 1]):
        t = topo.node_tri[e]
        if tri_face[t, 4] == 0.0:
            continue
        cx, cy, cz = tri_face[t, 0], tri_face[t, 1], tri_face[t, 2]
        for k in range(first, last):
            j = nbr_idx[k]
            _, px, py, pz, g = _face(pos[j, 0], pos[j, 1], pos[j, 2], tri_face, t, p)
            if px == 0.0 and py == 0.0 and pz == 0.0:
                continue
            fx += -px / 3.0 - g * (pos[i, 0] - cx)
            fy += -py / 3.0 - g * (pos[i, 1] - cy)
            fz += -pz / 3.0 - g * (pos[i, 2] - cz)
            if cell[j] == own:
                ox -= px / 3.0
                oy -= py / 3.0
                oz -= pz / 3.0
    return fx, fy, fz, ox, oy, oz


@njit(inline="always", cache=True)
def node_membrane(i, vel, topo, p, alive, tri_force, tri_normal):
    """Node ``i``'s share of its triangles' membrane forces plus the damping of its
    edges ``-gamma (v_i - v_j)`` (N; with rupture on, only of the edges an intact
    triangle holds), and the sum of its triangles' area vectors (m^2, along its outward
    normal). A removed triangle's buffers hold zeros."""
    fx = 0.0
    fy = 0.0
    fz = 0.0
    nx = 0.0
    ny = 0.0
    nz = 0.0
    for e in range(topo.node_tri_start[i], topo.node_tri_start[i + 1]):
        t = topo.node_tri[e]
        s = 3 * topo.node_tri_slot[e]
        fx += tri_force[t, s]
        fy += tri_force[t, s + 1]
        fz += tri_force[t, s + 2]
        nx += tri_normal[t, 0]
        ny += tri_normal[t, 1]
        nz += tri_normal[t, 2]
    for e in range(topo.node_edge_start[i], topo.node_edge_start[i + 1]):
        j = topo.node_edge[e]
        if p.rupture and not edge_intact(i, j, topo, alive):
            continue
        fx -= p.gamma * (vel[i, 0] - vel[j, 0])
        fy -= p.gamma * (vel[i, 1] - vel[j, 1])
        fz -= p.gamma * (vel[i, 2] - vel[j, 2])
    return fx, fy, fz, nx, ny, nz


@njit(inline="always", cache=True)
def node_inward_area(i, topo, tri_normal):
    """Node ``i``'s share of its intact triangles' area along the shell's inward normal
    (m^2, x y z): a third of each triangle's area vector, negated (``tri_normal`` holds
    twice the outward area; a removed triangle's holds zeros, so a node at a hole's rim
    carries only what is left of its patch)."""
    ax = 0.0
    ay = 0.0
    az = 0.0
    for e in range(topo.node_tri_start[i], topo.node_tri_start[i + 1]):
        t = topo.node_tri[e]
        ax -= tri_normal[t, 0]
        ay -= tri_normal[t, 1]
        az -= tri_normal[t, 2]
    return ax / 6.0, ay / 6.0, az / 6.0


@njit(inline="always", cache=True)
def node_guard_load(
    i, pos, cell, topo, p, nbr_idx, first, last, tri_face, fx, fy, fz, ox, oy, oz
):  # fmt: skip
    """Add node ``i``'s face-guard forces to the running sums ``(fx, fy, fz)`` and their
    own-fluid part to ``(ox, oy, oz)`` (N), when the guard is on."""
    if p.guard:
        gx, gy, gz, gox, goy, goz = _face_guards_on_node(
            i, pos, cell, cell[i], topo, p, nbr_idx, first, last, tri_face
        )
        return fx + gx, fy + gy, fz + gz, ox + gox, oy + goy, oz + goz
    return fx, fy, fz, ox, oy, oz


@njit(inline="always", cache=True)
def normal_load(ox, oy, oz, nx, ny, nz):
    """The push ``(ox, oy, oz)`` (N) along the unit normal of ``(nx, ny, nz)``."""
    n = math.sqrt(nx * nx + ny * ny + nz * nz)
    if n == 0.0:
        return 0.0
    return (ox * nx + oy * ny + oz * nz) / n


@njit(cache=True)
def shell_fluid_cut(pos, topo, p, alive, cut_w, skin):
    """How far apart a wall node and a fluid particle may be listed (m, before the skin)
    in 3D: ``cut_w``, or, once an intact triangle's nodes may spread past the face
    guard's onset before the list is rebuilt, ``r0_g + d_max + skin``: a fluid particle
    within the guard's reach ``r0_g`` of a centroid is within ``r0_g + d`` of each node,
    ``d`` its distance from the centroid, which grows by less than the skin before the
    next rebuild. At least the kernel's support ``2 s`` where the nodes are also the sap's
    boundary particles (``p.wall_sap_mass > 0``) or patches of its boundary
    (``p.wall_integral``)."""
    if p.wall_sap_mass > 0.0 or p.wall_integral:
        cut_w = max(cut_w, 2.0 * p.s)
    if not p.guard:
        return cut_w
    d_max = 0.0
    rho_max = 0.0
    for t in range(topo.tri_nodes.shape[0]):
        if not alive[t]:  # a removed triangle guards nothing (its nodes may be far apart)
            continue
        n0, n1, n2 = topo.tri_nodes[t, 0], topo.tri_nodes[t, 1], topo.tri_nodes[t, 2]
        total = 0.0
        for n in (n0, n1, n2):
            d2 = 0.0
            for k in range(3):
                c = (pos[n0, k] + pos[n1, k] + pos[n2, k]) / 3.0
                d2 += (pos[n, k] - c) ** 2
            total += d2
            d_max = max(d_max, math.sqrt(d2))
        rho_max = max(rho_max, math.sqrt(total / 3.0))
    if rho_max + skin <= FACE_ON * p.r0_wf:
        return cut_w
    r0g, _ = guard_lj(p.r0_wf, p.f0_wf)
    return max(cut_w, r0g + d_max + skin)
