"""Neighbour search: a bin grid over the particles, then a Verlet list with a skin, in
two or three dimensions (the columns of the positions; one code for both).

The list is stored CSR-style: the neighbours of ``i`` are
``nbr_idx[nbr_start[i]:nbr_start[i+1]]``, fluid ones first, in ascending order, up to
``nbr_split[i]``, then wall ones (so the loops need no kind test per pair). A pair is
listed only if it can interact:

* fluid-fluid of the same cell within ``cut_ff + skin`` (``cut_ff = 2 s``), listed
  *once*, by its lower index (a half list: the SPH pair terms, most of the work, are
  evaluated once per pair);
* wall-wall pairs within ``cut_w + skin`` (``cut_w`` = largest LJ cutoff), and wall-fluid
  pairs within ``cut_wf + skin`` (``cut_wf >= cut_w`` reaches further once a wall
  bond's midpoint guard may act, engine/passes.py ``wall_fluid_cut``), from both sides.

Fluid of different cells never interacts (docs/model.md section 1), so it is never listed.

Each fluid pair's SPH terms are evaluated once, by its lower particle (the pair's
*owner*), and added to both ends in the order a full list would sum them: each particle
its neighbours' terms in ascending neighbour order. The particles are cut into
contiguous *chunks* (``bounds``, one per thread, about as many fluid entries each); a
chunk's owners are taken in ascending order, each adding its pair terms to its own sums
and, negated, to its partner's. A particle whose owners all lie in its own chunk has
received every lower owner's term, in order, before it adds its own, so its sums come
out in the full list's order. A particle with an owner in a lower chunk (``boundary``:
the few planes of particles within reach of each cut) would get them out of order, so
its pairs' terms are kept per entry instead, and it sums them afterwards: first the
*reverse* list's, ``rev_entry[rev_start[j]:rev_start[j+1]]`` the entries ``k`` with
``nbr_idx[k] = j`` (owners ascending; ``rev_owner`` the owner), then its own. No two
threads write the same particle, and the results are the same to the last bit whatever
the number of chunks or threads (tests/test_fluid3d.py, tests/test_golden.py).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

FLUID = 0


class NeighbourList(NamedTuple):
    """CSR neighbour list: ``idx[start[i]:split[i]]`` fluid neighbours ``j > i`` of fluid
    particle ``i`` (all fluid neighbours of a wall particle), ``idx[split[i]:start[i+1]]``
    wall neighbours; the reverse of the fluid half (see the module)."""

    start: np.ndarray  # (N+1,) int64
    split: np.ndarray  # (N,) int64
    idx: np.ndarray  # (n_entries,) int32
    rev_start: np.ndarray  # (N+1,) int64
    rev_entry: np.ndarray  # (n_half,) int64: entries k whose neighbour is the particle
    rev_owner: np.ndarray  # (n_half,) int32: the lower particle of each of them
    # scratch, each step: the chunks' bounds, (chunks+1,) int64, and which particles are
    # chunk boundary particles, (N,) bool (module docstring); per entry, the pair's dW/dr
    # / r (1/m^5 in 2D; 0 outside the support), its force on the owner (N) and v_ij .
    # grad_i W_ij (1/(m^2 s)), kept where an end is a boundary particle; per particle,
    # the pair sums of the force (N) and of eq 6's rate
    bounds: np.ndarray
    boundary: np.ndarray
    pair_g: np.ndarray  # (n_entries,)
    pair_force: np.ndarray  # (n_entries, dim)
    pair_vg: np.ndarray  # (n_entries,)
    pair_sum: np.ndarray  # (N, dim), float64
    pair_rate: np.ndarray  # (N,), float64


@njit(inline="always", cache=True)
def pair_listed(
    i: int,
    j: int,
    ki: int,
    kj: int,
    ci: int,
    cj: int,
    r2: float,
    cff2: float,
    cw2: float,
    cwf2: float,
) -> bool:
    """Whether the entry (i, j) at squared distance ``r2`` belongs in ``i``'s list (a
    fluid pair once, by its lower particle)."""
    if ki == FLUID and kj == FLUID:
        return j > i and ci == cj and r2 < cff2
    if ki != kj:
        return r2 < cwf2
    return r2 < cw2


@njit(cache=True)
def bin_sort(pos: np.ndarray, bin_size: float):
    """Counting sort of the particles into square (2D) or cubic (3D) bins of side
    ``bin_size``; the dimension is ``pos.shape[1]``.

    Returns ``(lo, nb, bin_start, order)``: ``lo`` the least coordinate along each axis
    (3 entries, the third 0 in 2D), ``nb`` the bins along each (the third 1 in 2D); the
    particles of bin ``b = (bz nby + by) nbx + bx`` are ``order[bin_start[b]:bin_start[b+1]]``.
    """
    n = pos.shape[0]
    three = pos.shape[1] == 3
    x_min, y_min = pos[0, 0], pos[0, 1]
    x_max, y_max = x_min, y_min
    for i in range(n):
        x_min = min(x_min, pos[i, 0])
        x_max = max(x_max, pos[i, 0])
        y_min = min(y_min, pos[i, 1])
        y_max = max(y_max, pos[i, 1])
    z_min = 0.0
    z_max = 0.0
    if three:
        z_min = z_max = pos[0, 2]
        for i in range(n):
            z_min = min(z_min, pos[i, 2])
            z_max = max(z_max, pos[i, 2])
    lo = np.array([x_min, y_min, z_min])
    nb = np.array(
        [
            int((x_max - x_min) / bin_size) + 1,
            int((y_max - y_min) / bin_size) + 1,
            int((z_max - z_min) / bin_size) + 1,
        ]
    )
    n_bins = nb[0] * nb[1] * nb[2]
    bin_of = np.empty(n, dtype=np.int64)
    bin_start = np.zeros(n_bins + 1, dtype=np.int64)
    for i in range(n):
        b = int((pos[i, 1] - y_min) / bin_size) * nb[0] + int((pos[i, 0] - x_min) / bin_size)
        if three:
            b += int((pos[i, 2] - z_min) / bin_size) * nb[0] * nb[1]
        bin_of[i] = b
        bin_start[b + 1] += 1
    for b in range(n_bins):
        bin_start[b + 1] += bin_start[b]
    cursor = bin_start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        b = bin_of[i]
        order[cursor[b]] = i
        cursor[b] += 1
    return lo, nb, bin_start, order


@njit(inline="always", cache=True)
def _bin_coords(pos, i, lo, bin_size):
    """The bin of particle ``i`` along each axis (the third 0 in 2D)."""
    bx = int((pos[i, 0] - lo[0]) / bin_size)
    by = int((pos[i, 1] - lo[1]) / bin_size)
    bz = 0
    if pos.shape[1] == 3:
        bz = int((pos[i, 2] - lo[2]) / bin_size)
    return bx, by, bz


@njit(inline="always", cache=True)
def point(a, i):
    """Row ``i`` of a position (or velocity) array as x, y, z; z 0 in 2D."""
    if a.shape[1] == 3:
        return a[i, 0], a[i, 1], a[i, 2]
    return a[i, 0], a[i, 1], 0.0


@njit(inline="always", cache=True)
def separation(xi, yi, zi, pos, j):
    """``x_i - x_j`` and its square length (m, m^2) from ``x_i = (xi, yi, zi)`` (of
    :func:`point`, taken out of a loop over ``j``); dz 0 in 2D, where ``r2`` is ``dx^2 +
    dy^2`` in that order."""
    dx = xi - pos[j, 0]
    dy = yi - pos[j, 1]
    r2 = dx * dx + dy * dy
    dz = 0.0
    if pos.shape[1] == 3:
        dz = zi - pos[j, 2]
        r2 += dz * dz
    return dx, dy, dz, r2


@njit(inline="always", cache=True)
def squared_gap(a, i, b, j):
    """``|a_i - b_j|^2`` (m^2) between rows of two position arrays, in 2D or 3D (their
    columns); in 2D the same operations, in the same order, as ``dx^2 + dy^2``."""
    dx = a[i, 0] - b[j, 0]
    dy = a[i, 1] - b[j, 1]
    r2 = dx * dx + dy * dy
    if a.shape[1] == 3:
        dz = a[i, 2] - b[j, 2]
        r2 += dz * dz
    return r2


@njit(inline="always", cache=True)
def squared_distance(pos, i, j):
    """``|x_i - x_j|^2`` (m^2) of two particles (:func:`squared_gap`)."""
    return squared_gap(pos, i, pos, j)


@njit(inline="always", cache=True)
def _scan(
    i,
    pos,
    kind,
    cell,
    lo,
    nb,
    bin_size,
    bin_start,
    order,
    cff2,
    cw2,
    cwf2,
    out,
    first_fluid,
    first_wall,
    wall_step,
    room,
):
    """Visit the 3x3 (2D) or 3x3x3 (3D) bins around particle ``i``: count its fluid and
    its wall entries, writing the k-th fluid one to ``out[first_fluid + k]`` and the k-th
    wall one to ``out[first_wall + wall_step k]`` while fewer than ``room`` have been
    found."""
    bx, by, bz = _bin_coords(pos, i, lo, bin_size)
    nbx, nby, nbz = nb[0], nb[1], nb[2]
    xi, yi, zi = point(pos, i)
    ki, ci = kind[i], cell[i]
    kf = 0
    kw = 0
    for gz in range(max(bz - 1, 0), min(bz + 2, nbz)):
        for gy in range(max(by - 1, 0), min(by + 2, nby)):
            for gx in range(max(bx - 1, 0), min(bx + 2, nbx)):
                b = (gz * nby + gy) * nbx + gx
                for t in range(bin_start[b], bin_start[b + 1]):
                    j = order[t]
                    if j == i:
                        continue
                    r2 = separation(xi, yi, zi, pos, j)[3]
                    if pair_listed(i, j, ki, kind[j], ci, cell[j], r2, cff2, cw2, cwf2):
                        if kind[j] == FLUID:
                            if kf + kw < room:
                                out[first_fluid + kf] = j
                            kf += 1
                        else:
                            if kf + kw < room:
                                out[first_wall + wall_step * kw] = j
                            kw += 1
    return kf, kw


@njit(inline="always", cache=True)
def _sort_segment(idx, a, b):
    """Sort ``idx[a:b]`` ascending in place (insertion sort: segments are short, and
    no allocation happens inside the parallel loop)."""
    for k in range(a + 1, b):
        v = idx[k]
        m = k - 1
        while m >= a and idx[m] > v:
            idx[m + 1] = idx[m]
            m -= 1
        idx[m + 1] = v


ROW = 48  # entries per particle in the one-pass build; a particle with more is rescanned


@njit(parallel=True, cache=True)
def build_neighbour_list(
    pos,
    kind,
    cell,
    cut_ff: float,
    cut_w: float,
    cut_wf: float,
    skin: float,
    pair_dtype=np.float64,
    chunks: int = 1,
):
    """Verlet list (CSR) of the entries that can interact, with a skin, its particles
    cut into ``chunks`` (see module); the per-entry scratch in ``pair_dtype``.

    One scan per particle writes its fluid entries from the front of a scratch row of
    ``ROW`` and its wall entries from the back; the rows
    are then packed, each segment sorted ascending. A particle whose row overflowed is
    scanned again straight into the packed list."""
    n = pos.shape[0]
    row = ROW
    bin_size = max(cut_ff, cut_w, cut_wf) + skin
    lo, nb, bin_start, order = bin_sort(pos, bin_size)
    cff2 = (cut_ff + skin) ** 2
    cw2 = (cut_w + skin) ** 2
    cwf2 = (cut_wf + skin) ** 2
    n_fluid = np.empty(n, dtype=np.int64)
    n_wall = np.empty(n, dtype=np.int64)
    rows = np.empty((n, row), dtype=np.int32)
    for i in prange(n):
        n_fluid[i], n_wall[i] = _scan(
            i, pos, kind, cell, lo, nb, bin_size, bin_start, order, cff2, cw2, cwf2, rows[i],
            0, row - 1, -1, row,
        )  # fmt: skip
    nbr_start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        nbr_start[i + 1] = nbr_start[i] + n_fluid[i] + n_wall[i]
    nbr_idx = np.empty(nbr_start[n], dtype=np.int32)
    nbr_split = np.empty(n, dtype=np.int64)
    for i in prange(n):
        a, nf, nw = nbr_start[i], n_fluid[i], n_wall[i]
        split = a + nf
        if nf + nw <= row:
            for k in range(nf):
                nbr_idx[a + k] = rows[i, k]
            for k in range(nw):
                nbr_idx[split + k] = rows[i, row - 1 - k]
        else:
            _scan(
                i, pos, kind, cell, lo, nb, bin_size, bin_start, order, cff2, cw2, cwf2,
                nbr_idx, a, split, 1, nf + nw,
            )  # fmt: skip
        _sort_segment(nbr_idx, a, split)
        _sort_segment(nbr_idx, split, nbr_start[i + 1])
        nbr_split[i] = split
    m, dim = nbr_idx.shape[0], pos.shape[1]
    rev_start, rev_entry, rev_owner = _reverse(nbr_start, nbr_split, nbr_idx, kind)
    bounds = chunk_bounds(nbr_start, nbr_split, kind, max(chunks, 1))
    return NeighbourList(
        nbr_start,
        nbr_split,
        nbr_idx,
        rev_start,
        rev_entry,
        rev_owner,
        bounds,
        chunk_boundary(rev_start, rev_owner, bounds),
        np.empty(m, pair_dtype),  # scratch, written before it is read (engine/passes.py)
        np.empty((m, dim), pair_dtype),
        np.empty(m, pair_dtype),
        np.empty((n, dim)),
        np.empty(n),
    )


@njit(cache=True)
def chunk_bounds(nbr_start, nbr_split, kind, chunks):
    """``chunks`` + 1 bounds cutting the particles into contiguous chunks that own about
    as many fluid half-list entries each (the scattered layout's unit of work)."""
    n = nbr_split.shape[0]
    total = 0
    for i in range(n):
        if kind[i] == FLUID:
            total += nbr_split[i] - nbr_start[i]
    bounds = np.full(chunks + 1, n, dtype=np.int64)
    bounds[0] = 0
    c = 1
    seen = 0
    for i in range(n):
        while c < chunks and seen * chunks >= c * total:
            bounds[c] = i
            c += 1
        if kind[i] == FLUID:
            seen += nbr_split[i] - nbr_start[i]
    return bounds


@njit(cache=True)
def chunk_boundary(rev_start, rev_owner, bounds):
    """Whether each particle is owned by a pair of a lower chunk: its lowest owner (the
    reverse list's first, owners ascending) lies below its chunk's first particle."""
    n = rev_start.shape[0] - 1
    out = np.zeros(n, dtype=np.bool_)
    for c in range(bounds.shape[0] - 1):
        for j in range(bounds[c], bounds[c + 1]):
            if rev_start[j + 1] > rev_start[j] and rev_owner[rev_start[j]] < bounds[c]:
                out[j] = True
    return out


@njit(cache=True)
def _reverse(nbr_start, nbr_split, nbr_idx, kind):
    """The reverse of the fluid half list (module docstring), filled in entry order so
    each particle's owners come out ascending."""
    n = nbr_split.shape[0]
    rev_start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        if kind[i] == FLUID:
            for k in range(nbr_start[i], nbr_split[i]):
                rev_start[nbr_idx[k] + 1] += 1
    for i in range(n):
        rev_start[i + 1] += rev_start[i]
    cursor = rev_start[:-1].copy()
    rev_entry = np.empty(rev_start[n], dtype=np.int64)
    rev_owner = np.empty(rev_start[n], dtype=np.int32)
    for i in range(n):
        if kind[i] == FLUID:
            for k in range(nbr_start[i], nbr_split[i]):
                j = nbr_idx[k]
                rev_entry[cursor[j]] = k
                rev_owner[cursor[j]] = i
                cursor[j] += 1
    return rev_start, rev_entry, rev_owner


def brute_force_pairs(
    pos, kind, cell, cut_ff: float, cut_w: float, cut_wf: float | None = None
) -> set[tuple[int, int]]:
    """All entries (i, j) the list must hold, by an O(N^2) NumPy scan (for tests):
    fluid-fluid pairs once, as (lower, higher); pairs with a wall from both sides
    (wall-fluid ones within ``cut_wf``, ``cut_w`` if not given)."""
    cut_wf = cut_w if cut_wf is None else cut_wf
    d2 = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1)
    both_fluid = (kind[:, None] == FLUID) & (kind[None, :] == FLUID)
    same = cell[:, None] == cell[None, :]
    upper = np.arange(len(pos))[None, :] > np.arange(len(pos))[:, None]
    mixed = kind[:, None] != kind[None, :]
    wall_cut = np.where(mixed, d2 < cut_wf**2, d2 < cut_w**2)
    ok = np.where(both_fluid, same & upper & (d2 < cut_ff**2), wall_cut)
    np.fill_diagonal(ok, False)
    return set(zip(*np.nonzero(ok), strict=True))
