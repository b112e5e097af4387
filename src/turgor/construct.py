"""Construction: every scenario's particles by one path, layout then assembly.

    build(sc) = glue(assemble(sc, layout(sc)))

1. :func:`layout` says where each cell's wall and sap stand (m) and how its cells are
   glued, with no particle yet:

   the scenario                     its layout
   -------------------------------  ---------------------------------------------------
   one cell, square or circle (2D)  :func:`cells_at` the origin (build.cell_layout)
   one sphere (3D)                  :func:`turgor.build.sphere_layout`
   brick tissue                     :func:`turgor.tissue.brick_layout`
   irregular tissue (voronoi)       :func:`turgor.tissue.voronoi_layout`
   micrograph (image)               :func:`turgor.micrograph.micrograph_layout`

2. :func:`assemble` makes the particles, their masses and topology and the state at
   rest: wall rings around sap in the slab (:func:`turgor.build.assemble_cells`), a
   triangulated shell around sap in 3D (:func:`turgor.build.assemble_shell`).
3. The layout's ``glue`` pairs wall particles of neighbouring cells across the middle
   lamella, from the assembled positions (:func:`with_lamella`).

The other builders (a fluid block, a wall strip, the cavity) make a model directly;
they have no cells to lay out.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .config import ConfigError, Scenario
from .model import WALL, Model
from .state import State

Glue = Callable[[Model, State], list[tuple[int, int]]]


@dataclass
class Shells:
    """What a 3D layout adds to its walls (the shell's nodes where they start): per cell
    the nodes at rest (m) and the triangles (outward, indices into its nodes), the sap's
    density at the start (kg/m^3) and each fluid particle's lattice volume (m^3), the
    nodes' mass density (kg/m^3, times ``wall.thickness`` and each node's share of the
    rest area) and the node spacing (m)."""

    rest: list[np.ndarray]
    triangles: list[np.ndarray]
    sap_density: float
    sap_volume: float
    wall_density: float
    node_spacing: float


@dataclass
class Layout:
    """Where a system's cells stand before any step: per cell its wall (a ring of
    points, anticlockwise, in the slab; its shell's nodes in 3D, with ``shells``) and its
    sap's points (m), and ``glue``, the lamella pairs of the assembled system (None: no
    lamella)."""

    walls: list[np.ndarray]
    fluids: list[np.ndarray]
    glue: Glue | None = None
    shells: Shells | None = None


def cells_at(sc: Scenario, centres: np.ndarray, glue: Glue | None = None) -> Layout:
    """Identical slab cells of the scenario (build.cell_layout) centred at ``centres``
    (n_cells, 2), m."""
    from .build import cell_layout

    wall0, fluid0, _ = cell_layout(sc)
    centres = np.asarray(centres, dtype=float)
    return Layout([wall0 + c for c in centres], [fluid0 + c for c in centres], glue)


def layout(sc: Scenario) -> Layout:
    """The scenario's layout (the table above)."""
    if sc.system == "tissue":
        if sc.tissue.layout == "image":
            from .micrograph import micrograph_layout

            return micrograph_layout(sc)
        from .tissue import brick_layout, voronoi_layout

        return voronoi_layout(sc) if sc.tissue.layout == "voronoi" else brick_layout(sc)
    if sc.cell.shape == "sphere":
        from .build import sphere_layout

        return sphere_layout(sc)
    return cells_at(sc, np.zeros((1, 2)))


def assemble(sc: Scenario, lay: Layout) -> tuple[Model, State]:
    """The particles of ``lay``: rings in the slab, shells in 3D; no lamella yet."""
    from .build import assemble_cells, assemble_shell

    if lay.shells is not None:
        return assemble_shell(sc, lay)
    if sc.fluid.wall_particles:
        raise ConfigError(
            "fluid.wall_particles = true: only a 3D cell's nodes can be its sap's boundary "
            'particles; allowed with cell.shape = "sphere", false for the slab'
        )
    if sc.fluid.wall_integral:
        raise ConfigError(
            "fluid.wall_integral = true: only a 3D cell's nodes can be patches of its sap's "
            'boundary; allowed with cell.shape = "sphere", false for the slab'
        )
    return assemble_cells(sc, lay.walls, lay.fluids)


def build(sc: Scenario) -> tuple[Model, State]:
    """The scenario's system before any step: its :func:`layout`, assembled, glued."""
    lay = layout(sc)
    model, state = assemble(sc, lay)
    if lay.glue is None:
        return model, state
    return with_lamella(model, state, lay.glue(model, state))


def cell_walls(model: Model) -> list[np.ndarray]:
    """Each cell's wall particles (indices, ascending)."""
    t = model.topology
    return [
        np.flatnonzero((t.particle_cell == c) & (t.particle_kind == WALL))
        for c in range(model.n_cells)
    ]


def with_lamella(model: Model, state: State, pairs: list[tuple[int, int]]) -> tuple[Model, State]:
    """``model`` and ``state`` with the lamella bonds ``pairs`` (rest length as built)."""
    t = model.topology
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
