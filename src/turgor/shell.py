"""The 3D cell's geometry (docs/model.md 9): a closed triangulated shell of wall nodes
and the fluid lattice inside it.

A free cell's shell is a geodesic sphere: the icosahedron with each face cut into
``n^2`` triangles and every node pushed out onto the sphere, then moved along it to even
the edges out (:func:`relaxed`): ``10 n^2 + 2`` nodes and ``20 n^2`` near-equilateral
triangles (edges within 1.25x of one another), with ``n`` chosen so that the mean edge
is the asked node spacing. Triangles run
anticlockwise seen from outside (their normals point out).
"""

from __future__ import annotations

import math

import numpy as np

PHI = (1.0 + math.sqrt(5.0)) / 2.0
_ICO_NODES = np.array(
    [
        [-1, PHI, 0],
        [1, PHI, 0],
        [-1, -PHI, 0],
        [1, -PHI, 0],
        [0, -1, PHI],
        [0, 1, PHI],
        [0, -1, -PHI],
        [0, 1, -PHI],
        [PHI, 0, -1],
        [PHI, 0, 1],
        [-PHI, 0, -1],
        [-PHI, 0, 1],
    ],
    dtype=float,
)
_ICO_FACES = np.array(
    [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ]
)


def geodesic_sphere(n: int, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(nodes (N, 3) m, triangles (T, 3) node indices) of the icosahedron's faces each cut
    into ``n^2`` triangles, projected onto the sphere of ``radius``: ``10 n^2 + 2``
    nodes, ``20 n^2`` triangles, outward-facing."""
    if n < 1:
        raise ValueError(f"n = {n}: the subdivision must be at least 1")
    index: dict[tuple, int] = {}
    points: list[np.ndarray] = []

    def node(a: int, b: int, c: int, i: int, j: int) -> int:
        # the point (i, j) of face (a, b, c): a + i/n (b - a) + j/n (c - a), keyed so that
        # the nodes shared by two faces (their edges and corners) are made once
        k = n - i - j
        weights = {a: k, b: i, c: j}
        key = tuple(sorted((v, w) for v, w in weights.items() if w > 0))
        if key not in index:
            p = (k * _ICO_NODES[a] + i * _ICO_NODES[b] + j * _ICO_NODES[c]) / n
            index[key] = len(points)
            points.append(p / np.linalg.norm(p))
        return index[key]

    tris = []
    for a, b, c in _ICO_FACES:
        for i in range(n):
            for j in range(n - i):
                p, q, r = node(a, b, c, i, j), node(a, b, c, i + 1, j), node(a, b, c, i, j + 1)
                tris.append((p, q, r))
                if i + j < n - 1:
                    s = node(a, b, c, i + 1, j + 1)
                    tris.append((q, s, r))
    tris = np.array(tris, dtype=np.int64)
    nodes = relaxed(np.array(points), tris) * radius
    outward = np.einsum("ij,ij->i", triangle_normals(nodes, tris), nodes[tris].mean(axis=1))
    tris[outward < 0] = tris[outward < 0][:, ::-1]
    return nodes, tris


def relaxed(unit: np.ndarray, tris: np.ndarray, steps: int = 100) -> np.ndarray:
    """Nodes on the unit sphere moved along it until the edges are as even as springs of
    one rest length make them: the projected subdivision's edges spread by 1.42x (max
    over min) at n = 14, these by 1.25x (4 % RMS), the triangles' angles 54-72 deg."""
    e = edges(tris)
    x = unit.copy()
    for _ in range(steps):
        d = x[e[:, 1]] - x[e[:, 0]]
        length = np.linalg.norm(d, axis=1)
        pull = ((length - length.mean()) / length)[:, None] * d
        move = np.zeros_like(x)
        np.add.at(move, e[:, 0], pull)
        np.add.at(move, e[:, 1], -pull)
        x = x + 0.2 * move
        x /= np.linalg.norm(x, axis=1)[:, None]
    return x


def triangle_normals(nodes: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Each triangle's normal times twice its area, ``(x1 - x0) x (x2 - x0)`` (m^2)."""
    a, b, c = nodes[tris[:, 0]], nodes[tris[:, 1]], nodes[tris[:, 2]]
    return np.cross(b - a, c - a)


def edges(tris: np.ndarray) -> np.ndarray:
    """The shell's edges, each once, as sorted node pairs (E, 2)."""
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0)


def sphere_for_spacing(radius: float, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """The geodesic sphere of ``radius`` (m) whose mean edge is nearest ``spacing`` (m)."""
    guess = max(1, round(1.0515 * radius / spacing))  # the icosahedron's edge is 1.0515 R
    best = None
    for n in range(max(1, guess - 2), guess + 3):
        nodes, tris = geodesic_sphere(n, radius)
        e = edges(tris)
        mean = float(np.linalg.norm(nodes[e[:, 0]] - nodes[e[:, 1]], axis=1).mean())
        if best is None or abs(mean - spacing) < best[0]:
            best = (abs(mean - spacing), nodes, tris)
    return best[1], best[2]


def shell_area(nodes: np.ndarray, tris: np.ndarray) -> float:
    """The shell's area (m^2)."""
    return float(0.5 * np.linalg.norm(triangle_normals(nodes, tris), axis=1).sum())


def shell_volume(nodes: np.ndarray, tris: np.ndarray) -> float:
    """The volume the closed, outward-facing shell encloses (m^3), by the divergence
    theorem: ``sum (x0 . (x1 - x0) x (x2 - x0)) / 6`` over its triangles."""
    return float(np.einsum("ij,ij->", nodes[tris[:, 0]], triangle_normals(nodes, tris)) / 6.0)


def node_areas(nodes: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Each node's share of the shell's area (m^2): a third of each triangle it is in."""
    area = 0.5 * np.linalg.norm(triangle_normals(nodes, tris), axis=1)
    out = np.zeros(len(nodes))
    for k in range(3):
        np.add.at(out, tris[:, k], area / 3.0)
    return out


def lattice_in_sphere(radius: float, spacing: float, margin: float) -> np.ndarray:
    """A simple cubic lattice of ``spacing`` (m), centred on the origin, of the points at
    least ``margin`` (m) inside the sphere of ``radius``: the 3D cell's fluid as built."""
    reach = radius - margin
    k = int(math.floor(reach / spacing))
    axis = np.arange(-k, k + 1) * spacing
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    return pts[np.linalg.norm(pts, axis=1) <= reach]
