"""Builders: the layouts of single cells and their assembly into a static
:class:`Model` and an initial :class:`State` (the path is construct.py's), and the
builders of systems without cells (a fluid block, a wall strip, the cavity).

A cell is a closed ring of wall particles around a lattice of fluid particles that
starts at least the wall-fluid contact radius ``r0`` inside the wall (docs/model.md 1, 4).
Masses follow docs/model.md section 1: the fluid holds the cell's volume at ``rho0`` shared
equally, the wall ``wall_mass_fraction`` of the cell's mass.
"""

from __future__ import annotations

import math

import numpy as np

from .config import Scenario
from .construct import Layout, Shells, cells_at
from .geometry import polygon_area
from .model import FLUID, WALL, Model, Topology, no_lamella, params_from_scenario
from .physics.fluid import tait_density, wall_sap_mass
from .physics.membrane import rest_frame, sphere_stretch
from .shell import edges as shell_edges
from .shell import lattice_in_sphere, node_areas, shell_area, sphere_for_spacing
from .state import State

KINEMATIC_MASS_FACTOR = 1e30  # boundary particles that keep their prescribed velocity


def square_wall(side: float, n_wall: int) -> np.ndarray:
    """``n_wall`` points evenly spaced anticlockwise on a square centred at the origin."""
    s = np.arange(n_wall) * (4.0 * side / n_wall)
    h = side / 2.0
    pts = np.empty((n_wall, 2))
    for k, d in enumerate(s):
        edge, t = divmod(d, side)
        corners = [(-h, -h), (h, -h), (h, h), (-h, h)]
        dirs = [(1, 0), (0, 1), (-1, 0), (0, -1)]
        c, e = corners[int(edge)], dirs[int(edge)]
        pts[k] = (c[0] + e[0] * t, c[1] + e[1] * t)
    return pts


def circle_wall(diameter: float, n_wall: int) -> np.ndarray:
    """``n_wall`` points evenly spaced anticlockwise on a circle centred at the origin."""
    ang = 2.0 * math.pi * np.arange(n_wall) / n_wall
    r = diameter / 2.0
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def square_fluid(side: float, n_fluid: int, margin: float) -> np.ndarray:
    """A square lattice of about ``n_fluid`` points filling the square inset by ``margin``."""
    n = max(1, round(math.sqrt(n_fluid)))
    inner = side - 2.0 * margin
    if inner <= 0:
        raise ValueError("cell too small for its wall-fluid contact radius")
    g = np.zeros(1) if n == 1 else np.linspace(-inner / 2, inner / 2, n)
    xx, yy = np.meshgrid(g, g, indexing="ij")
    return np.column_stack([xx.ravel(), yy.ravel()])


def circle_fluid(diameter: float, n_fluid: int, margin: float) -> np.ndarray:
    """A square lattice of about ``n_fluid`` points inside the disc of radius R - margin."""
    rin = diameter / 2.0 - margin
    if rin <= 0:
        raise ValueError("cell too small for its wall-fluid contact radius")
    dx = math.sqrt(math.pi * rin * rin / n_fluid)
    k = math.ceil(rin / dx) + 1
    g = (np.arange(-k, k + 1) + 0.5) * dx
    xx, yy = np.meshgrid(g, g, indexing="ij")
    pts = np.column_stack([xx.ravel(), yy.ravel()])
    return pts[np.hypot(pts[:, 0], pts[:, 1]) <= rin]


def cell_layout(sc: Scenario) -> tuple[np.ndarray, np.ndarray, float]:
    """(wall points, fluid points, cell area) of one cell of the scenario, at the origin."""
    c = sc.cell
    margin = sc.contact.r0_wall_fluid
    if c.shape == "square":
        wall = square_wall(c.size, c.wall_particles)
        fluid = square_fluid(c.size, c.fluid_particles, margin)
        area = c.size * c.size
    else:
        wall = circle_wall(c.size, c.wall_particles)
        fluid = circle_fluid(c.size, c.fluid_particles, margin)
        area = polygon_area(wall)
    return wall, fluid, area


def particle_masses(sc: Scenario) -> tuple[float, float]:
    """(fluid, wall) particle mass, kg, of the scenario's cell (docs/model.md 1): its
    fluid holds the cell's volume at rho0, its wall ``wall_mass_fraction`` of the
    cell's mass. Irregular tissues keep both (and both spacings), so a cell's mass
    follows its size."""
    wall0, fluid0, area = cell_layout(sc)
    m_f = sc.fluid.density * area * sc.cell.depth / len(fluid0)
    frac = sc.cell.wall_mass_fraction
    return m_f, frac / (1.0 - frac) * len(fluid0) * m_f / len(wall0)


def assemble_cells(
    sc: Scenario, walls: list[np.ndarray], fluids: list[np.ndarray]
) -> tuple[Model, State]:
    """Cells whose wall rings (anticlockwise, m) are ``walls`` and whose fluid particles
    are ``fluids``, one of each per cell, with the masses of :func:`particle_masses`."""
    m_f, m_w = particle_masses(sc)
    pos, kind, cell, prev, nxt, bprev, bnext = [], [], [], [], [], [], []
    bond_a, bond_b, bond_cell, n_fluid = [], [], [], []
    offset = 0
    for c, (wall0, fluid0) in enumerate(zip(walls, fluids, strict=True)):
        n_w, n_f = len(wall0), len(fluid0)
        n_fluid.append(n_f)
        wall_idx = offset + np.arange(n_w)
        pos += [wall0, fluid0]
        kind += [np.full(n_w, WALL), np.full(n_f, FLUID)]
        cell += [np.full(n_w + n_f, c)]
        ring_next = np.roll(wall_idx, -1)
        ring_prev = np.roll(wall_idx, 1)
        first_bond = len(bond_a)
        bond_a += list(wall_idx)
        bond_b += list(ring_next)
        bond_cell += [c] * n_w
        local = np.arange(n_w)
        prev += [ring_prev, np.full(n_f, -1)]
        nxt += [ring_next, np.full(n_f, -1)]
        bnext += [first_bond + local, np.full(n_f, -1)]
        bprev += [first_bond + np.roll(local, 1), np.full(n_f, -1)]
        offset += n_w + n_f

    pos = np.ascontiguousarray(np.concatenate(pos))
    kind_arr = np.concatenate(kind).astype(np.int8)
    perturb_fluid(pos, kind_arr == FLUID, sc.engine.perturbation, sc.seed)
    bond_a = np.asarray(bond_a, dtype=np.int32)
    bond_b = np.asarray(bond_b, dtype=np.int32)
    bond_l0 = np.linalg.norm(pos[bond_a] - pos[bond_b], axis=1)
    n_cells = len(walls)
    perim0 = np.bincount(np.asarray(bond_cell), weights=bond_l0, minlength=n_cells)
    topo = Topology(
        particle_kind=kind_arr,
        particle_cell=np.concatenate(cell).astype(np.int32),
        ring_prev=np.concatenate(prev).astype(np.int32),
        ring_next=np.concatenate(nxt).astype(np.int32),
        bond_prev=np.concatenate(bprev).astype(np.int32),
        bond_next=np.concatenate(bnext).astype(np.int32),
        bond_a=bond_a,
        bond_b=bond_b,
        bond_l0=bond_l0,
        bond_cell=np.asarray(bond_cell, dtype=np.int32),
        cell_perimeter0=perim0,
        cell_n_fluid=np.asarray(n_fluid, dtype=float),
        **no_lamella(len(pos)),
    )
    params = params_from_scenario(sc, m_w, float(bond_l0.min()))
    model = Model(params, topo, fluid_mass=m_f, wall_mass=m_w)
    rho_star = np.where(kind_arr == FLUID, sc.fluid.density * sc.cell.depth, 0.0)
    return model, at_rest(pos, rho_star, np.where(kind_arr == FLUID, m_f, m_w), len(bond_a))


def at_rest(pos: np.ndarray, rho_star: np.ndarray, mass: np.ndarray, n_bonds: int) -> State:
    """A builder's state at time 0: the particles at ``pos`` (m, 2D or 3D), at rest, with
    ``rho_star`` and ``mass``, ``n_bonds`` intact wall bonds and no plates."""
    return State(
        time=0.0,
        step=0,
        pos=pos,
        vel=np.zeros_like(pos),
        rho_star=rho_star,
        mass=mass,
        bond_alive=np.ones(n_bonds, dtype=np.bool_),
        plate_y=np.array([-np.inf, np.inf]),
    )


def perturb_fluid(pos: np.ndarray, fluid: np.ndarray, amplitude: float, seed: int) -> None:
    """Move the ``fluid`` particles of ``pos`` (m, in place) by offsets drawn uniformly
    from [-amplitude, amplitude] m in x and y with ``seed`` (``engine.perturbation``);
    nothing when ``amplitude`` is 0."""
    if amplitude > 0:
        rng = np.random.default_rng(seed)
        pos[fluid] += rng.uniform(-amplitude, amplitude, (int(fluid.sum()), pos.shape[1]))


def sphere_layout(sc: Scenario) -> Layout:
    """The scenario's 3D cell (``cell.shape = "sphere"``): :func:`shell_layout` of rest
    diameter ``cell.size`` at ``cell.node_spacing`` and ``cell.fluid_spacing``, its nodes
    ``cell.node_mass_factor`` times the wall's own mass, started near turgid: its shell
    at the stretch where a free sphere holds ``inflation.turgor`` (physics/membrane.py
    ``sphere_stretch``) and its sap at that turgor's Tait density, so that the inflation
    by osmosis only settles it (docs/model.md 9)."""
    c, w = sc.cell, sc.wall
    r0 = c.size / 2.0
    turgor = sc.inflation.turgor
    lam = sphere_stretch(turgor, r0, w.youngs_modulus / 3.0, w.thickness, w.A, w.B, w.beta)
    return shell_layout(
        sc, r0, c.node_spacing, c.fluid_spacing, w.density * c.node_mass_factor, lam, turgor
    )


def shell_topology(
    kind: np.ndarray, tris: np.ndarray, rest: np.ndarray, n_fluid: int, area0: float
) -> Topology:
    """One 3D cell's topology: the particles' ``kind`` (the shell's nodes first), its
    triangles ``tris`` (outward, indices into the particles) with their ``rest`` frames
    (n_tri, 4), ``n_fluid`` fluid particles and the shell's rest area ``area0`` (m^2; in
    the slot of the slab's rest perimeter)."""
    n = len(kind)
    n_tri = len(tris)
    owner = tris.ravel()
    order = np.argsort(owner, kind="stable")  # each node's triangles, ascending
    node_tri_start = np.zeros(n + 1, dtype=np.int64)
    np.add.at(node_tri_start, owner + 1, 1)
    node_tri_start = np.cumsum(node_tri_start)
    e = shell_edges(tris)
    both = np.concatenate([e, e[:, ::-1]])
    both = both[np.lexsort((both[:, 1], both[:, 0]))]
    node_edge_start = np.zeros(n + 1, dtype=np.int64)
    np.add.at(node_edge_start, both[:, 0] + 1, 1)
    return Topology(
        particle_kind=kind.astype(np.int8),
        particle_cell=np.zeros(n, dtype=np.int32),
        **no_rings(n),
        cell_perimeter0=np.array([area0]),
        cell_n_fluid=np.array([float(n_fluid)]),
        **no_lamella(n),
        tri_nodes=np.ascontiguousarray(tris, dtype=np.int32),
        tri_cell=np.zeros(n_tri, dtype=np.int32),
        tri_rest=np.ascontiguousarray(rest, dtype=float),
        node_tri_start=node_tri_start,
        node_tri=(order // 3).astype(np.int32),
        node_tri_slot=(order % 3).astype(np.int32),
        node_edge_start=np.cumsum(node_edge_start),
        node_edge=np.ascontiguousarray(both[:, 1], dtype=np.int32),
    )


def shell_layout(
    sc: Scenario,
    radius: float,
    node_spacing: float = 4e-6,
    fluid_spacing: float = 4e-6,
    wall_density: float | None = None,
    stretch: float = 1.0,
    pressure: float = 0.0,
) -> Layout:
    """A 3D cell's layout: a geodesic shell of rest ``radius`` (m) at ``node_spacing``
    (shell.py) around a simple cubic lattice of fluid at ``fluid_spacing``, at least
    ``r0_wall_fluid`` inside (docs/model.md 9). Each node weighs ``wall_density t0``
    (kg/m^3; default ``wall.density``) times its share of the shell's rest area. The
    shell stands stretched by ``stretch`` about its centre (its rest shape is the sphere
    of ``radius``), each fluid particle holding its lattice cell ``fluid_spacing^3`` at
    the Tait density of ``pressure`` (Pa, eq 4 inverted): the fluid's volume is its
    lattice's, which stands about ``r0_wall_fluid`` clear of the wall as the contacts
    hold it (the shell's whole volume would hold 9 % more sap in a 100 um cell, and put
    it far past turgor). ``stretch = 1, pressure = 0`` is the flaccid cell at ``rho0``; a
    stretch and a turgor on the wall's curve start it near turgid, so that its inflation
    (by osmosis, eq 7) is short."""
    nodes, tris = sphere_for_spacing(radius, node_spacing)
    fluid = lattice_in_sphere(stretch * radius, fluid_spacing, sc.contact.r0_wall_fluid)
    f = sc.fluid
    rho = tait_density(pressure, f.density, f.compression_modulus, f.initial_pressure)
    rho_w = sc.wall.density if wall_density is None else wall_density
    shells = Shells([nodes], [tris], rho, fluid_spacing**3, rho_w, node_spacing)
    return Layout([stretch * nodes], [fluid], shells=shells)


def assemble_shell(sc: Scenario, lay: Layout) -> tuple[Model, State]:
    """The particles of a 3D layout (one cell: a tissue of shells is not built yet): its
    nodes first, then its sap, at rest. The scenario gives the laws (fluid, wall,
    contact; the edges' damping is ``wall.damping``, N s/m, and ``wall.damping_ratio`` is
    the slab's); its cell keys (shape, size, depth, particle counts) are not read."""
    sh = lay.shells
    if len(lay.walls) != 1:
        raise NotImplementedError(f"{len(lay.walls)} shells: a 3D cell is built alone")
    nodes, tris = sh.rest[0], sh.triangles[0]
    n_w, n_f = len(nodes), len(lay.fluids[0])
    pos = np.ascontiguousarray(np.concatenate([lay.walls[0], lay.fluids[0]]))
    kind = np.concatenate([np.full(n_w, WALL), np.full(n_f, FLUID)]).astype(np.int8)
    perturb_fluid(pos, kind == FLUID, sc.engine.perturbation, sc.seed)
    rest = np.empty((len(tris), 4))
    for t, (a, b, c) in enumerate(tris):
        inv, area = rest_frame(nodes[a], nodes[b], nodes[c])
        rest[t] = inv[0, 0], inv[0, 1], inv[1, 1], area
    area0 = shell_area(nodes, tris)
    topo = shell_topology(kind, tris, rest, n_f, area0)
    m_w = sh.wall_density * sc.wall.thickness * node_areas(nodes, tris)
    m_f = sh.sap_density * sh.sap_volume
    params = params_from_scenario(sc, float(m_w.min()), sh.node_spacing)._replace(
        depth_closure=False, gamma=sc.wall.damping
    )
    if sc.fluid.wall_particles:  # the mean node's area, as built; the sap's face on the nodes
        area = shell_area(lay.walls[0], tris) / n_w
        m_b = wall_sap_mass(sh.sap_density, area, 0.0, sc.fluid.smoothing_length)
        m_b *= sc.fluid.wall_particle_scale
        params = params._replace(wall_sap_mass=m_b)
    model = Model(params, topo, fluid_mass=m_f, wall_mass=float(m_w.min()))
    mass = np.concatenate([m_w, np.full(n_f, m_f)])
    return model, at_rest(pos, np.where(kind == FLUID, sh.sap_density, 0.0), mass, 0)


def build_sphere_cell(sc: Scenario, radius: float, **layout: float) -> tuple[Model, State]:
    """A 3D cell of rest ``radius`` (m) and :func:`shell_layout`'s keywords
    (``node_spacing``, ``fluid_spacing``, ``wall_density``, ``stretch``, ``pressure``),
    assembled (:func:`assemble_shell`): the tests' and benchmarks' sphere of any size,
    apart from a scenario's cell keys."""
    return assemble_shell(sc, shell_layout(sc, radius, **layout))


def build_cell_grid(sc: Scenario, nx: int, ny: int, gap: float) -> tuple[Model, State]:
    """``nx`` x ``ny`` identical cells side by side, walls ``gap`` apart (no lamella)."""
    pitch = sc.cell.size + gap
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    centres = np.column_stack([ii.ravel() * pitch, jj.ravel() * pitch])
    lay = cells_at(sc, centres)
    return assemble_cells(sc, lay.walls, lay.fluids)


def unbonded_topology(kind: np.ndarray) -> Topology:
    """One 'cell' of particles of the given kinds with no wall bonds (a free fluid block,
    or kinematic boundary walls around a fluid)."""
    n = len(kind)
    return Topology(
        particle_kind=kind.astype(np.int8),
        particle_cell=np.zeros(n, dtype=np.int32),
        **no_rings(n),
        cell_perimeter0=np.zeros(1),
        cell_n_fluid=np.array([float(np.sum(kind == FLUID))]),
        **no_lamella(n),
    )


def no_rings(n: int) -> dict[str, np.ndarray]:
    """The ring and bond fields of a :class:`Topology` of ``n`` particles without wall
    rings (a fluid block, or a 3D cell, whose wall is a shell of triangles)."""
    none = np.full(n, -1, dtype=np.int32)
    empty = np.zeros(0, dtype=np.int32)
    return {
        "ring_prev": none,
        "ring_next": none.copy(),
        "bond_prev": none.copy(),
        "bond_next": none.copy(),
        "bond_a": empty,
        "bond_b": empty.copy(),
        "bond_l0": np.zeros(0),
        "bond_cell": empty.copy(),
    }


def build_fluid_block(
    sc: Scenario, n_side: int, spacing: float, dim: int = 2
) -> tuple[Model, State]:
    """A free square (``dim = 2``: ``n_side^2`` particles, each a column of the cell's
    depth) or cubic (``dim = 3``: ``n_side^3``) block of fluid at rest at ``rho0`` on a
    lattice of ``spacing`` (one 'cell', no wall): the SPH-only benchmark cases."""
    g = np.arange(n_side) * spacing
    axes = np.meshgrid(*([g] * dim), indexing="ij")
    pos = np.ascontiguousarray(np.column_stack([a.ravel() for a in axes]))
    n = len(pos)
    if dim == 2:  # a column of the cell's depth: areal density rho* = rho h
        m_f = sc.fluid.density * spacing * spacing * sc.cell.depth
        rho_star = sc.fluid.density * sc.cell.depth
    else:  # 3D: rho* is the density itself
        m_f = sc.fluid.density * spacing**3
        rho_star = sc.fluid.density
    topo = unbonded_topology(np.full(n, FLUID, dtype=np.int8))
    params = params_from_scenario(sc, m_f, spacing)._replace(depth_closure=False, lp=0.0)
    model = Model(params, topo, fluid_mass=m_f, wall_mass=m_f)
    return model, at_rest(pos, np.full(n, rho_star), np.full(n, m_f), 0)


def build_wall_strip(sc: Scenario, n_bonds: int, spacing: float) -> tuple[Model, State]:
    """An open chain of ``n_bonds`` wall bonds along x (a strip of wall of depth z0 and
    thickness t0, no fluid), for uniaxial-stretch tests: a ring of ``n_bonds + 1``
    particles whose closing bond starts broken."""
    n = n_bonds + 1
    pos = np.ascontiguousarray(np.column_stack([np.arange(n) * spacing, np.zeros(n)]))
    idx = np.arange(n, dtype=np.int32)
    bond_a, bond_b = idx, np.roll(idx, -1).astype(np.int32)
    l0 = np.full(n, spacing)
    m_w = sc.fluid.density * spacing * spacing * sc.cell.depth * 0.1
    topo = Topology(
        particle_kind=np.full(n, WALL, dtype=np.int8),
        particle_cell=np.zeros(n, dtype=np.int32),
        ring_prev=np.roll(idx, 1).astype(np.int32),
        ring_next=bond_b.copy(),
        bond_prev=np.roll(idx, 1).astype(np.int32),
        bond_next=idx.copy(),
        bond_a=bond_a,
        bond_b=bond_b,
        bond_l0=l0,
        bond_cell=np.zeros(n, dtype=np.int32),
        cell_perimeter0=np.array([l0.sum()]),
        cell_n_fluid=np.zeros(1),
        **no_lamella(n),
    )
    params = params_from_scenario(sc, m_w, spacing)._replace(lp=0.0, depth_closure=False)
    alive = np.ones(n, dtype=np.bool_)
    alive[-1] = False  # the closing bond: an open strip
    state = State(
        0.0,
        0,
        pos,
        np.zeros((n, 2)),
        np.zeros(n),
        np.full(n, m_w),
        alive,
        np.array([-np.inf, np.inf]),
    )
    return Model(params, topo, fluid_mass=m_w, wall_mass=m_w), state


def build_cavity(
    sc: Scenario, n_side: int, size: float, lid_speed: float, lid_travel: float
) -> tuple[Model, State]:
    """The shear-driven cavity of paper 2.4: ``n_side^2`` fluid particles filling a box
    of side ``size`` (lattice spacing ``dx = size / n_side``), bounded by unbonded wall
    particles at spacing ``dx`` (the paper's "same resolution"). Each boundary fluid
    particle starts seated in the dimple between two wall particles, exactly at the
    contact radius ``r0`` from both (so the wall line lies ``sqrt(r0^2 - dx^2/4)`` from
    the first fluid layer): a fluid held at a background pressure then stays in
    contact. The walls are kinematic (KINEMATIC_MASS_FACTOR times heavier than the
    fluid: no force changes their velocity by more than 1e-20 m/s a step); the lid is a
    row moving at ``lid_speed`` along +x, long enough to cover the box after travelling
    ``lid_travel``. Particles: lid first, then the other walls, then fluid."""
    dx = size / n_side
    r0 = sc.contact.r0_wall_fluid
    if r0 <= dx / 2:
        raise ValueError("contact radius r0 must exceed half the particle spacing")
    g = np.sqrt(r0 * r0 - dx * dx / 4) - dx / 2  # wall line outside the box edge
    xs = (np.arange(n_side) + 0.5) * dx
    ks = np.arange(n_side + 1) * dx  # wall particles between fluid columns
    n_lid = int(np.ceil((lid_travel + size + 4 * dx) / dx)) + 1
    lid = np.column_stack([size + 2 * dx - np.arange(n_lid) * dx, np.full(n_lid, size + g)])
    # side walls from one spacing up to one spacing below the lid, plus a corner seal
    # exactly r0_ww below the lid line: every gap is under 2 r0 (sealed, also where the
    # lid drags fluid into the corner) and no two wall particles are within LJ range
    side = ks[1:-1]
    seal_y = size + g - sc.contact.r0_wall_wall
    walls = np.vstack(
        [
            lid,
            np.column_stack([ks, np.full(len(ks), -g)]),
            np.column_stack([np.full(len(side), -g), side]),
            np.column_stack([np.full(len(side), size + g), side]),
            [[-g, seal_y], [size + g, seal_y]],
        ]
    )
    xx, yy = np.meshgrid(xs, xs, indexing="ij")
    fluid = np.column_stack([xx.ravel(), yy.ravel()])
    pos = np.ascontiguousarray(np.vstack([walls, fluid]))
    n_w, n_f = len(walls), len(fluid)
    n = n_w + n_f
    m_f = sc.fluid.density * dx * dx * sc.cell.depth
    kind = np.concatenate([np.full(n_w, WALL), np.full(n_f, FLUID)]).astype(np.int8)
    perturb_fluid(pos, kind == FLUID, sc.engine.perturbation, sc.seed)
    topo = unbonded_topology(kind)
    params = params_from_scenario(sc, m_f, dx)._replace(lp=0.0, depth_closure=False)
    vel = np.zeros((n, 2))
    vel[:n_lid, 0] = lid_speed
    mass = np.where(kind == FLUID, m_f, KINEMATIC_MASS_FACTOR * m_f)
    state = State(
        0.0,
        0,
        pos,
        vel,
        np.full(n, sc.fluid.density * sc.cell.depth),
        mass,
        np.zeros(0, dtype=np.bool_),
        np.array([-np.inf, np.inf]),
    )
    return Model(params, topo, fluid_mass=m_f, wall_mass=m_f), state
