"""Where and when a tissue breaks: the measures of wall rupture and lamella debonding
(paper 3.3, docs/model.md 5; defined in docs/outputs.md).

* NRC, ``ruptured_cells``: cells with at least one ruptured wall bond, cracked or
  separated (and as a share of the cells); NFB, ``failed_bond_fraction``: broken
  lamella bonds over those intact when the press began. Both are in every record of a
  press.
* Three-cell junctions: the points where three cells meet, found on the turgid tissue
  (:func:`junction_points`); a break is *at a junction* if its bond's midpoint lies
  within :data:`JUNCTION_RADIUS` cell sizes of one. The share of all wall bonds that
  lie so near one is reported beside it, so "mainly at junctions" is a comparison.
* Depth: a cell's distance from the impacted (top) plate, centroid to plate, at the
  press start, in m and in cell rows.
"""

from __future__ import annotations

import numpy as np

from .geometry import polygon_area
from .model import WALL, Model
from .observe import ring_polygons

JUNCTION_RADIUS = 0.15  # of the mean cell size (sqrt of the mean cell area)


def cell_centroids(model: Model, pos: np.ndarray) -> np.ndarray:
    """Mean position of each cell's wall particles, m, (n_cells, 2)."""
    t = model.topology
    wall = t.particle_kind == WALL
    n = np.bincount(t.particle_cell[wall], minlength=model.n_cells)
    out = np.zeros((model.n_cells, 2))
    for k in range(2):
        out[:, k] = np.bincount(
            t.particle_cell[wall], weights=pos[wall, k], minlength=model.n_cells
        )
    return out / np.maximum(n, 1)[:, None]


def cell_rows(y: np.ndarray, size: float) -> np.ndarray:
    """Row of each cell counted from the top (0) by its centroid height ``y`` (m): cells
    whose heights differ by less than half a cell ``size`` (m) share a row."""
    order = np.argsort(-y)
    rows = np.zeros(len(y), dtype=int)
    row, top = 0, y[order[0]] if len(y) else 0.0
    for c in order:
        if top - y[c] > 0.5 * size:
            row += 1
            top = y[c]
        rows[c] = row
    return rows


def cell_neighbours(model: Model) -> list[set[int]]:
    """Per cell, the cells it shares a lamella bond with (the cell adjacency graph)."""
    t = model.topology
    near: list[set[int]] = [set() for _ in range(model.n_cells)]
    for a, b in zip(t.particle_cell[t.lamella_a], t.particle_cell[t.lamella_b], strict=True):
        near[a].add(int(b))
        near[b].add(int(a))
    return near


def adjacent_triples(model: Model) -> list[tuple[int, int, int]]:
    """Triples of cells that share lamella bonds pairwise (the cell adjacency graph's
    triangles), in index order."""
    near = cell_neighbours(model)
    return [
        (i, j, k)
        for i in range(model.n_cells)
        for j in sorted(n for n in near[i] if n > i)
        for k in sorted(n for n in near[j] if n > j)
        if k in near[i]
    ]


def junction_points(model: Model, pos: np.ndarray, by_adjacency: bool = False) -> np.ndarray:
    """Points where three cells meet, m, (n, 2). Each triple of mutually neighbouring
    cells gives one: a Delaunay triangle of the centroids with no edge over 1.6 cell
    sizes (the brick tissue), or with ``by_adjacency`` a triangle of the cell adjacency
    graph (:func:`adjacent_triples`; irregular tissues, whose neighbours can lie farther
    apart). Starting from the triple's centroid, the point is moved ten times to the mean
    of the three cells' wall particles nearest to it, which settles where the three walls
    come together (in a void, at its middle)."""
    from scipy.spatial import Delaunay

    t = model.topology
    if model.n_cells < 3:
        return np.zeros((0, 2))
    cen = cell_centroids(model, pos)
    size = mean_cell_size(model, pos)
    walls = [pos[(t.particle_kind == WALL) & (t.particle_cell == c)] for c in range(model.n_cells)]
    if by_adjacency:
        triples = [np.array(s) for s in adjacent_triples(model)]
    else:
        try:
            tri = Delaunay(cen)
        except Exception:  # collinear centroids (a single row): no three cells meet
            return np.zeros((0, 2))
        triples = []
        for simplex in tri.simplices:
            corners = cen[simplex]
            edges = np.linalg.norm(corners - np.roll(corners, 1, axis=0), axis=1)
            if edges.max() <= 1.6 * size:
                triples.append(simplex)
    points = []
    for simplex in triples:
        q = cen[simplex].mean(axis=0)
        for _ in range(10):
            nearest = [
                w[np.argmin(((w - q) ** 2).sum(axis=1))] for w in (walls[c] for c in simplex)
            ]
            q = np.mean(nearest, axis=0)
        points.append(q)
    return np.array(points) if points else np.zeros((0, 2))


def mean_cell_size(model: Model, pos: np.ndarray) -> float:
    """Square root of the mean cell area (the wall rings' shoelace area), m."""
    areas = [abs(polygon_area(poly)) for poly in ring_polygons(model, pos)]
    return float(np.sqrt(np.mean(areas)))


def distance_to_nearest(points: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Distance (m) from each row of ``xy`` to the nearest of ``points`` (inf if none)."""
    xy = np.atleast_2d(xy)
    if len(points) == 0:
        return np.full(len(xy), np.inf)
    d2 = ((xy[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)
    return np.sqrt(d2.min(axis=1))


def bond_midpoints(model: Model, pos: np.ndarray) -> np.ndarray:
    t = model.topology
    return 0.5 * (pos[t.bond_a] + pos[t.bond_b])


def first_crossing(strain: np.ndarray, value: np.ndarray, level: float) -> float:
    """First strain at which ``value`` reaches ``level`` (NaN if it never does)."""
    hit = np.flatnonzero(np.asarray(value) >= level)
    return float(strain[hit[0]]) if len(hit) else float("nan")


def sigmoid_fit(strain: np.ndarray, share: np.ndarray) -> dict[str, float]:
    """How NRC grows (the paper: like a sigmoid). Least squares of a logistic
    ``share = A / (1 + exp(-(strain - e50) / w))`` through the NRC share against strain,
    and of a straight line through the same points from the first damage on. Returns A,
    e50, w, the RMS residual of each, and ``sigmoid``: the logistic fits at least twice
    as well as the line and its inflection ``e50`` lies inside the strain range, so the
    growth has been seen to speed up and then slow down. NaN (and False) where fewer
    than 4 records lie between the first damage and the end."""
    import warnings

    from scipy.optimize import OptimizeWarning, curve_fit
    from scipy.special import expit

    strain, share = np.asarray(strain, float), np.asarray(share, float)
    out = {k: float("nan") for k in ("amplitude", "e50", "width", "rms", "rms_line")}
    out["sigmoid"] = False
    grown = np.flatnonzero(share > 0)
    if len(grown) == 0 or len(strain) - grown[0] < 4:
        return out

    def logistic(e, a, e50, w):
        return a * expit((e - e50) / w)  # a / (1 + exp(-(e - e50) / w)), no overflow

    top = max(float(share.max()), 1e-9)
    guess = (top, float(strain[np.argmin(np.abs(share - 0.5 * top))]), 0.02)
    try:
        with warnings.catch_warnings():  # the fit's covariance is not used
            warnings.simplefilter("ignore", OptimizeWarning)
            (a, e50, w), _ = curve_fit(logistic, strain, share, p0=guess, maxfev=20000)
    except RuntimeError:
        return out
    rms = float(np.sqrt(np.mean((logistic(strain, a, e50, w) - share) ** 2)))
    s0 = grown[0]
    line = np.polyval(np.polyfit(strain[s0:], share[s0:], 1), strain[s0:])
    rms_line = float(np.sqrt(np.mean((line - share[s0:]) ** 2)))
    out.update(amplitude=float(a), e50=float(e50), width=float(w), rms=rms, rms_line=rms_line)
    out["sigmoid"] = bool(rms <= 0.5 * rms_line and strain[s0] < e50 < strain[-1] and w > 0)
    return out
