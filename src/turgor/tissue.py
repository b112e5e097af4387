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

from .build import build_cells
from .config import Scenario
from .model import WALL, Model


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


def build_tissue(sc: Scenario) -> tuple[Model, object]:
    """The scenario's tissue: cells of ``sc.cell`` (square) in the brick pattern of
    ``sc.tissue``, with lamella bonds. Returns (model, state)."""
    centres = brick_centres(sc)
    model, state = build_cells(sc, centres)
    t = model.topology
    walls = [
        np.flatnonzero((t.particle_cell == c) & (t.particle_kind == WALL))
        for c in range(len(centres))
    ]
    pairs = pair_faces(
        state.pos,
        walls,
        centres,
        sc.cell.size,
        sc.tissue.resolved_gap(),
        sc.tissue.resolved_bonded_fraction(),
    )
    a = np.array([p[0] for p in pairs], dtype=np.int32)
    b = np.array([p[1] for p in pairs], dtype=np.int32)
    d0 = np.linalg.norm(state.pos[a] - state.pos[b], axis=1) if len(pairs) else np.zeros(0)
    partner_bond = np.full(len(state.pos), -1, dtype=np.int32)
    partner_bond[a] = np.arange(len(a), dtype=np.int32)
    partner_bond[b] = np.arange(len(b), dtype=np.int32)
    topo = t._replace(lamella_a=a, lamella_b=b, lamella_d0=d0, particle_lamella=partner_bond)
    model = Model(model.params, topo, model.fluid_mass, model.wall_mass)
    state.lamella_alive = np.ones(len(a), dtype=np.bool_)
    return model, state
