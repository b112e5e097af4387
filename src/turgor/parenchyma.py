"""Irregular parenchyma: cells of unequal size from a Laguerre (power) diagram
(``tissue.layout = "voronoi"``, docs/model.md 5).

Plain Voronoi cells of random seeds have an area CV near 0.5 and Lloyd relaxation drives
it towards 0; neither is a knob. A power diagram gives each seed ``i`` a weight ``w_i``:
the cell of ``i`` is where ``|x - p_i|^2 - w_i`` is least, so a larger weight takes more
area. Each cell is given a target area (log-normal with the asked CV, scaled to fill the
region); the weights are moved until every cell has its target, and for
``tissue.lloyd_steps`` of those iterations the seeds also move to their cells'
centroids, which rounds the cells. Everything follows from ``seed``.

Each cell of the diagram is convex, and its edges know the neighbour across them, so
the shared faces (where the middle lamella bonds) come out of the construction. The
cells are shrunk by half the gap, their walls resampled at the wall spacing of the
default cell and their fluid laid on the default cell's lattice spacing, so particle
masses are those of the brick tissue and a cell's wall count follows its perimeter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import polygon_area, polygon_centroid

BOX = -1  # edge label of the region's boundary


def clip(
    pts: np.ndarray, labels: list[int], normal: np.ndarray, c: float, label: int
) -> tuple[np.ndarray, list[int]]:
    """The part of the convex polygon ``pts`` (anticlockwise; ``labels[k]`` names the
    edge from vertex k to k+1) where ``normal . x <= c``; the new edge along the line gets
    ``label``."""
    out, lab = [], []
    n = len(pts)
    side = pts @ normal - c
    for k in range(n):
        a, b, la = pts[k], pts[(k + 1) % n], labels[k]
        ia, ib = side[k] <= 0, side[(k + 1) % n] <= 0
        if ia:
            out.append(a)
            lab.append(la)
        if ia != ib:
            s = side[k] / (side[k] - side[(k + 1) % n])
            out.append(a + s * (b - a))
            lab.append(label if ia else la)
    return (np.array(out) if out else np.zeros((0, 2))), lab


def power_cells(
    seeds: np.ndarray, weights: np.ndarray, box: tuple[float, float, float, float]
) -> list[tuple[np.ndarray, list[int]]]:
    """Each seed's cell of the power diagram inside ``box`` (x0, x1, y0, y1), m: its
    vertices (anticlockwise) and the label of each edge (the neighbour's index, or
    :data:`BOX`)."""
    x0, x1, y0, y1 = box
    rect = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], dtype=float)
    sq = (seeds**2).sum(1)
    w_max = weights.max()
    cells = []
    for i in range(len(seeds)):
        pts, lab = rect, [BOX] * 4
        order = np.argsort(((seeds - seeds[i]) ** 2).sum(1))
        for j in order[1:]:
            if not len(pts):
                break
            d = seeds[j] - seeds[i]
            # |x - p_i|^2 - w_i <= |x - p_j|^2 - w_j  <=>  d . x <= c
            c = 0.5 * (sq[j] - sq[i] - weights[j] + weights[i])
            # the line lies (|d|^2 - (w_j - w_i)) / (2 |d|) from p_i: once that exceeds the
            # cell's reach for the largest weight, no farther seed can cut the cell
            reach = np.sqrt(((pts - seeds[i]) ** 2).sum(1).max())
            if np.sqrt(d @ d) > reach + np.sqrt(reach**2 + max(0.0, w_max - weights[i])):
                break
            pts, lab = clip(pts, lab, d, c, int(j))
        cells.append((pts, lab))
    return cells


def target_areas(n: int, total: float, cv: float, rng: np.random.Generator) -> np.ndarray:
    """``n`` areas (m^2) summing to ``total``, log-normal, whose coefficient of variation
    is ``cv`` exactly (the log-normal's spread fitted to these ``n`` draws; all equal for
    0)."""
    if cv <= 0 or n < 2:
        return np.full(n, total / n)
    z = rng.standard_normal(n)

    def cv_of(s: float) -> float:
        a = np.exp(s * z)
        return float(a.std() / a.mean())

    lo, hi = 0.0, 1.0
    while cv_of(hi) < cv:
        hi *= 2.0
    for _ in range(60):  # bisection: the CV grows with the spread
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cv_of(mid) < cv else (lo, mid)
    a = np.exp(0.5 * (lo + hi) * z)
    return a * total / a.sum()


@dataclass
class Diagram:
    """A tissue's cells as built from the diagram: per cell its outline (the power cell,
    m), its neighbours across each edge, and the seeds and weights that made it."""

    cells: list[tuple[np.ndarray, list[int]]]
    seeds: np.ndarray
    weights: np.ndarray

    def areas(self) -> np.ndarray:
        return np.array([polygon_area(p) if len(p) >= 3 else 0.0 for p, _ in self.cells])

    def neighbours(self, min_length: float = 0.0) -> list[set[int]]:
        """Per cell, the cells it shares an edge longer than ``min_length`` (m) with."""
        out = []
        for pts, lab in self.cells:
            near = set()
            for k, j in enumerate(lab):
                a, b = pts[k], pts[(k + 1) % len(pts)]
                if j != BOX and np.hypot(*(b - a)) > min_length:
                    near.add(j)
            out.append(near)
        return out

    def shared_edge(self, i: int, j: int) -> tuple[np.ndarray, np.ndarray] | None:
        """The edge of cell ``i`` that faces ``j`` (its two ends, m), or None."""
        pts, lab = self.cells[i]
        for k, jj in enumerate(lab):
            if jj == j:
                return pts[k], pts[(k + 1) % len(pts)]
        return None


def laguerre(
    n: int,
    box: tuple[float, float, float, float],
    cv: float,
    lloyd_steps: int,
    seed: int,
    iterations: int = 400,
    tolerance: float = 0.01,
) -> Diagram:
    """The power diagram of ``n`` cells filling ``box`` whose areas reach log-normal
    targets of coefficient of variation ``cv`` (each within ``tolerance`` of its target,
    or after ``iterations``); the seeds move to their centroids in the first
    ``lloyd_steps`` iterations. Bitwise the same for the same ``seed``."""
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = box
    total = (x1 - x0) * (y1 - y0)
    seeds = np.column_stack([rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)])
    target = np.sort(target_areas(n, total, cv, rng))
    # the largest targets to the seeds with the most room (fewest close neighbours)
    d2 = ((seeds[:, None, :] - seeds[None, :, :]) ** 2).sum(-1)
    room = np.sort(d2, axis=1)[:, 1:4].mean(1)
    target = target[np.argsort(np.argsort(room))]
    weights = np.zeros(n)
    spacing2 = total / n
    for it in range(iterations):
        cells = power_cells(seeds, weights, box)
        area = np.array([polygon_area(p) if len(p) >= 3 else 0.0 for p, _ in cells])
        if it < lloyd_steps:
            seeds = np.array(
                [
                    polygon_centroid(p) if len(p) >= 3 else s
                    for (p, _), s in zip(cells, seeds, strict=True)
                ]
            )
        elif np.all(np.abs(area - target) <= tolerance * target):
            return Diagram(cells, seeds, weights)  # these cells are of these weights
        # raising w_i by dw moves its edge with j out by dw / (2 |p_i - p_j|), so
        # dA_i/dw_i = sum over its edges of L_ij / (2 |p_i - p_j|): a damped Newton step
        slope = np.array([_area_slope(i, c, seeds) for i, c in enumerate(cells)])
        step = np.where(slope > 0, (target - area) / np.maximum(slope, 1e-30), 0.1 * spacing2)
        weights += 0.7 * step
        weights = np.clip(weights - weights.mean(), -10 * spacing2, 10 * spacing2)
    return Diagram(power_cells(seeds, weights, box), seeds, weights)


def _area_slope(i: int, cell: tuple[np.ndarray, list[int]], seeds: np.ndarray) -> float:
    """dA_i/dw_i (dimensionless) of cell ``i`` of a power diagram."""
    pts, lab = cell
    s = 0.0
    for k, j in enumerate(lab):
        if j != BOX:
            length = float(np.hypot(*(pts[(k + 1) % len(pts)] - pts[k])))
            s += length / (2.0 * float(np.hypot(*(seeds[j] - seeds[i]))))
    return s


def shrink(pts: np.ndarray, d: float) -> np.ndarray:
    """The convex polygon ``pts`` (anticlockwise) with every edge moved inward by ``d``
    (m): the cell inside half its gap to each neighbour."""
    out, lab = pts, [0] * len(pts)
    n = len(pts)
    for k in range(n):
        a, b = pts[k], pts[(k + 1) % n]
        t = b - a
        length = math.hypot(*t)
        if length == 0 or not len(out):
            continue
        outward = np.array([t[1], -t[0]]) / length  # right of an anticlockwise edge
        out, lab = clip(out, lab, outward, outward @ a - d, 0)
    return out


def resample(pts: np.ndarray, spacing: float) -> np.ndarray:
    """Points evenly spaced along the closed polygon ``pts``, about ``spacing`` apart (m),
    from its first vertex, anticlockwise."""
    seg = np.roll(pts, -1, axis=0) - pts
    length = np.hypot(seg[:, 0], seg[:, 1])
    perimeter = length.sum()
    n = max(3, round(perimeter / spacing))
    s = np.arange(n) * perimeter / n
    edge_start = np.concatenate([[0.0], np.cumsum(length)[:-1]])
    k = np.searchsorted(edge_start, s, side="right") - 1
    f = (s - edge_start[k]) / length[k]
    return pts[k] + f[:, None] * seg[k]


def lattice_over(pts: np.ndarray, spacing: float) -> np.ndarray:
    """The square lattice of ``spacing`` (m) through the centroid of the polygon ``pts``
    that covers its bounding box."""
    c = polygon_centroid(pts)
    lo, hi = pts.min(0), pts.max(0)
    kx = np.arange(math.floor((lo[0] - c[0]) / spacing), math.ceil((hi[0] - c[0]) / spacing) + 1)
    ky = np.arange(math.floor((lo[1] - c[1]) / spacing), math.ceil((hi[1] - c[1]) / spacing) + 1)
    xx, yy = np.meshgrid(c[0] + kx * spacing, c[1] + ky * spacing, indexing="ij")
    return np.column_stack([xx.ravel(), yy.ravel()])


def lattice_inside(pts: np.ndarray, spacing: float, margin: float) -> np.ndarray:
    """A square lattice of ``spacing`` (m) over the convex polygon ``pts``, the points at
    least ``margin`` inside every edge (centred on the polygon's centroid)."""
    inner = shrink(pts, margin)
    if len(inner) < 3:
        return np.zeros((0, 2))
    grid = lattice_over(inner, spacing)
    seg = np.roll(inner, -1, axis=0) - inner
    # inside a convex anticlockwise polygon: left of (or on) every edge
    cross = seg[None, :, 0] * (grid[:, None, 1] - inner[None, :, 1]) - seg[None, :, 1] * (
        grid[:, None, 0] - inner[None, :, 0]
    )
    return grid[np.all(cross >= -1e-18, axis=1)]
