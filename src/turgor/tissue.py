"""Tissues: cells in a slightly randomised brick pattern, glued by the middle lamella
(paper 2.5-2.6, docs/model.md sections 5-6).

Square cells of side ``a`` stand in ``rows`` x ``columns``, ``gap`` apart, alternate rows
shifted by half a pitch; every centre is moved by up to ``jitter`` in x and y (seeded by
the scenario's ``seed``: the same seed gives a bitwise identical tissue). Facing wall
particles of neighbouring cells are paired one to one over the central
``bonded_fraction`` of each shared face; each pair is a lamella bond whose rest length is
its length when built. Recipes (measured on a throw-away prototype, docs/model.md 6):
dense, a 2 um gap bonded across every face; sparse, a 15 um gap with the central 30 % of
each face bonded, so the corners round up freely and voids open.
"""

from __future__ import annotations

import numpy as np

from .config import ConfigError, Scenario
from .construct import Layout, cell_walls, cells_at
from .geometry import polygon_area
from .model import Model
from .parenchyma import Diagram, laguerre, lattice_inside, resample, shrink


def brick_centres(sc: Scenario) -> np.ndarray:
    """Cell centres (rows x columns, row-major), m, jittered with ``seed``."""
    t = sc.tissue
    pitch = sc.cell.size + t.resolved_gap()
    rr, cc = np.meshgrid(np.arange(t.rows), np.arange(t.columns), indexing="ij")
    x = cc.ravel() * pitch + (rr.ravel() % 2) * pitch / 2
    y = rr.ravel() * pitch
    centres = np.column_stack([x, y]).astype(float)
    if t.jitter > 0:
        rng = np.random.default_rng(sc.seed)
        centres += rng.uniform(-t.jitter, t.jitter, centres.shape)
    return centres


def _face(pos, idx, centre, axis, sign, half, eps):
    """Wall particles of ``idx`` on the face of a cell towards ``sign`` along ``axis``."""
    off = (pos[idx, axis] - centre[axis]) * sign
    return idx[off > half - eps]


def pair_faces(
    pos: np.ndarray,
    walls: list[np.ndarray],
    centres: np.ndarray,
    side: float,
    gap: float,
    fraction: float,
) -> list[tuple[int, int]]:
    """Lamella pairs ``(i, j)``: for every two neighbouring cells, their facing wall
    particles over the central ``fraction`` of the shared face, matched one to one by
    the coordinate along the face (nearest first, at most half a wall spacing apart).
    Every wall particle is in at most one pair."""
    pitch = side + gap
    spacing = 4 * side / len(walls[0])
    used = np.zeros(len(pos), dtype=bool)
    pairs: list[tuple[int, int]] = []
    n = len(centres)
    for a in range(n):
        for b in range(a + 1, n):
            d = centres[b] - centres[a]
            if np.hypot(*d) > 1.2 * pitch:
                continue
            axis = 0 if abs(d[0]) > abs(d[1]) else 1
            along = 1 - axis
            sign = np.sign(d[axis])
            fa = _face(pos, walls[a], centres[a], axis, sign, side / 2, spacing / 4)
            fb = _face(pos, walls[b], centres[b], axis, -sign, side / 2, spacing / 4)
            lo = max(centres[a][along], centres[b][along]) - side / 2
            hi = min(centres[a][along], centres[b][along]) + side / 2
            mid, half = (lo + hi) / 2, fraction * (hi - lo) / 2
            fa = fa[np.abs(pos[fa, along] - mid) <= half + 1e-12]
            fb = fb[np.abs(pos[fb, along] - mid) <= half + 1e-12]
            cand = sorted(
                (abs(pos[i, along] - pos[j, along]), int(i), int(j))
                for i in fa
                for j in fb
                if abs(pos[i, along] - pos[j, along]) <= spacing / 2 + 1e-12
            )
            for _, i, j in cand:
                if not used[i] and not used[j]:
                    used[i] = used[j] = True
                    pairs.append((i, j))
    return pairs


MIN_FLUID = 20  # fluid particles a cell needs for its SPH sums to mean anything
MIN_WALL = 12  # wall particles a cell's ring needs to be a cell


def spacings(sc: Scenario) -> tuple[float, float]:
    """(wall, fluid) particle spacing of the scenario's default cell, m: its perimeter
    over ``cell.wall_particles``, and its fluid lattice's pitch."""
    from .build import cell_layout

    wall, fluid, _ = cell_layout(sc)
    l_wall = float(np.hypot(*(wall[1] - wall[0])))
    n = max(1, round(np.sqrt(sc.cell.fluid_particles)))
    inner = sc.cell.size - 2.0 * sc.contact.r0_wall_fluid
    return l_wall, inner / (n - 1) if n > 1 else inner


def voronoi_layout(sc: Scenario) -> Layout:
    """The irregular tissue's layout: ``rows x columns`` cells of a Laguerre diagram
    (:func:`turgor.parenchyma.laguerre`) filling the region the brick tissue of that
    size fills (``columns`` x ``rows`` pitches of ``cell.size + gap``), each shrunk by
    half the gap, its wall resampled at the default cell's wall spacing and its fluid on
    the default cell's lattice pitch. A cell too small for that resolution raises
    ConfigError naming it. Glued by :func:`pair_edges` across the diagram's shared
    faces."""
    tc = sc.tissue
    gap = tc.resolved_gap()
    pitch = sc.cell.size + gap
    box = (0.0, tc.columns * pitch, 0.0, tc.rows * pitch)
    diagram = laguerre(tc.rows * tc.columns, box, tc.size_cv, tc.lloyd_steps, sc.seed)
    l_wall, dx = spacings(sc)
    walls, fluids = [], []
    for c, (outline, _) in enumerate(diagram.cells):
        built = shrink(outline, gap / 2) if len(outline) >= 3 else outline
        wall = resample(built, l_wall) if len(built) >= 3 else np.zeros((0, 2))
        fluid = lattice_inside(built, dx, sc.contact.r0_wall_fluid) if len(built) >= 3 else wall
        if len(wall) < MIN_WALL or len(fluid) < MIN_FLUID:
            raise ConfigError(
                f"tissue.size_cv = {tc.size_cv:g}: cell {c} is too small for the wall's "
                f"resolution ({polygon_area(outline) * 1e12 if len(outline) >= 3 else 0:.0f} "
                f"um^2: {len(wall)} wall and {len(fluid)} fluid particles, at least "
                f"{MIN_WALL} and {MIN_FLUID} needed); lower tissue.size_cv, or raise "
                "cell.size or the resolution (cell.wall_particles, cell.fluid_particles)"
            )
        walls.append(wall)
        fluids.append(fluid)
    neighbours = diagram.neighbours(min_length=l_wall)

    def glue(model: Model, state) -> list[tuple[int, int]]:
        return pair_edges(
            state.pos,
            cell_walls(model),
            diagram,
            neighbours,
            gap,
            tc.resolved_bonded_fraction(),
            l_wall,
        )

    return Layout(walls, fluids, glue)


def pair_edges(
    pos: np.ndarray,
    walls: list[np.ndarray],
    diagram: Diagram,
    neighbours: list[set[int]],
    gap: float,
    fraction: float,
    spacing: float,
) -> list[tuple[int, int]]:
    """Lamella pairs ``(i, j)`` of an irregular tissue: for every two cells that share a
    face of the diagram, their wall particles that face it (within half the gap and a
    quarter spacing of its line) over its central ``fraction``, matched one to one by
    the coordinate along the face (nearest first, at most half a spacing apart)."""
    used = np.zeros(len(pos), dtype=bool)
    pairs: list[tuple[int, int]] = []
    for a in range(len(walls)):
        for b in sorted(n for n in neighbours[a] if n > a):
            edge = diagram.shared_edge(a, b)
            if edge is None:
                continue
            p0, p1 = edge
            u = (p1 - p0) / np.hypot(*(p1 - p0))
            normal = np.array([-u[1], u[0]])
            length = float(np.hypot(*(p1 - p0)))
            mid = 0.5 * length

            def facing(idx, p0=p0, u=u, normal=normal, mid=mid, length=length):
                rel = pos[idx] - p0
                along, off = rel @ u, rel @ normal
                keep = (np.abs(off) <= gap / 2 + spacing / 4) & (
                    np.abs(along - mid) <= fraction * length / 2 + 1e-12
                )
                return idx[keep], along[keep]

            fa, sa = facing(walls[a])
            fb, sb = facing(walls[b])
            cand = sorted(
                (abs(x - y), int(i), int(j))
                for i, x in zip(fa, sa, strict=True)
                for j, y in zip(fb, sb, strict=True)
                if abs(x - y) <= spacing / 2 + 1e-12
            )
            for _, i, j in cand:
                if not used[i] and not used[j]:
                    used[i] = used[j] = True
                    pairs.append((i, j))
    return pairs


def brick_layout(sc: Scenario) -> Layout:
    """The brick tissue's layout: cells of ``sc.cell`` (square) at :func:`brick_centres`,
    glued by :func:`pair_faces` across their shared faces."""
    centres = brick_centres(sc)
    t = sc.tissue

    def glue(model: Model, state) -> list[tuple[int, int]]:
        return pair_faces(
            state.pos,
            cell_walls(model),
            centres,
            sc.cell.size,
            t.resolved_gap(),
            t.resolved_bonded_fraction(),
        )

    return cells_at(sc, centres, glue)
