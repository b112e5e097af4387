"""Static model: parameters and topology. Nothing here changes during a run.

Arrays are named by the entity they index (``particle_*``, ``bond_*``, ``cell_*``) and
are plain NumPy arrays so that the compiled engine, tests and a later GPU backend all
read the same layout. Time-varying quantities live in :mod:`turgor.state`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .config import Scenario
from .physics.contact import lj_stiffness
from .physics.fluid import sound_speed
from .physics.membrane import node_stiffness
from .physics.wall import bond_stiffness, damping_from_ratio

FLUID = 0
WALL = 1


class Params(NamedTuple):
    """Scalar parameters the compiled kernels read (SI units; see config for meaning)."""

    rho0: float  # kg/m^3
    kappa: float  # Pa
    p0: float  # Pa
    mu: float  # Pa s
    s: float  # m, smoothing length
    lp: float  # m/(Pa s), hydraulic conductivity in force now
    osmotic_potential: float  # Pa (< 0)
    g: float  # Pa, shear modulus E/3
    t0: float  # m
    z0: float  # m
    beta: float
    a: float
    b: float
    gamma: float  # N s/m
    r0_wf: float  # m
    f0_wf: float  # N m
    r0_ww: float
    f0_ww: float
    r0_cc: float
    f0_cc: float
    depth_closure: bool
    osmosis_cell_mean: bool
    plates: bool  # plates act on wall particles
    plate_k: float  # N/m
    plate_v: float  # m/s, velocity of the top plate (negative: moving down)
    k_lamella: float = 500.0  # N/m, middle-lamella bond stiffness
    rupture: bool = False  # wall bonds break past critical_stretch (docs/model.md 5)
    critical_stretch: float = 1.05  # lambda_c, of the bond's turgid length
    debond: bool = False  # lamella bonds break past lamella_force over their F_eq
    lamella_force: float = 1e-4  # N, F_c
    drag: float = 0.0  # 1/s, velocity drag -drag m v (a settling aid of inflation only)
    one_pass: bool = False  # density rate in the force pass, with the extrapolated velocity
    spring_limit: float = 0.2  # c of the spring time-step limits c sqrt(m/k) (Model.time_step)
    impactor_mass: float = 0.0  # kg: > 0, the top plate is a free impactor of that mass
    guard: bool = True  # stretched wall bonds repel fluid from their midpoints (model.md 4)
    crack_law: bool = True  # a ruptured wall bond cracks (True) or separates at once (False)
    toughness: float = 0.63e6  # Pa m^0.5, K_Ic of the wall
    flaw: float = 4e-6  # m, a new crack's length along the depth
    crack_speed: float = 300.0  # m/s, while the crack runs
    opening_scale: float = 1.0  # multiplies every crack's opening
    drain_glued: bool = False  # cracks in strips glued to a neighbour drain too
    # kg: > 0, a 3D cell's nodes are boundary particles of this mass in their own cell's
    # sap sums, eq (3) and (6) (physics/fluid.py wall_sap_mass); 0: contacts only
    wall_sap_mass: float = 0.0
    # a 3D cell's nodes are patches of their own cell's sap's boundary, in its pressure
    # and density sums (physics/fluid.py wall_push_coef, wall_rate_coef)
    wall_integral: bool = False


class Topology(NamedTuple):
    """Particle kinds, cell membership and the wall rings (index arrays, all int32)."""

    particle_kind: np.ndarray  # (N,) int8, FLUID or WALL
    particle_cell: np.ndarray  # (N,) int32
    ring_prev: np.ndarray  # (N,) previous wall particle on the ring, -1 for fluid
    ring_next: np.ndarray  # (N,) next wall particle on the ring, -1 for fluid
    bond_prev: np.ndarray  # (N,) bond to ring_prev, -1 for fluid
    bond_next: np.ndarray  # (N,) bond to ring_next, -1 for fluid
    bond_a: np.ndarray  # (n_bonds,) first particle
    bond_b: np.ndarray  # (n_bonds,) second particle (= ring_next of bond_a)
    bond_l0: np.ndarray  # (n_bonds,) float64 rest length, m
    bond_cell: np.ndarray  # (n_bonds,) cell of the bond
    cell_perimeter0: np.ndarray  # (n_cells,) float64 initial perimeter, m
    cell_n_fluid: np.ndarray  # (n_cells,) float64 fluid particles per cell
    lamella_a: np.ndarray  # (n_lamella,) wall particle on one side of a lamella bond
    lamella_b: np.ndarray  # (n_lamella,) its partner in the neighbouring cell
    lamella_d0: np.ndarray  # (n_lamella,) float64 rest length (distance when built), m
    particle_lamella: np.ndarray  # (N,) the lamella bond of each particle, -1 for none
    # A 3D cell's wall: a closed shell of triangles over wall nodes (none in 2D)
    tri_nodes: np.ndarray = np.zeros((0, 3), dtype=np.int32)  # (n_tri, 3), outward order
    tri_cell: np.ndarray = np.zeros(0, dtype=np.int32)  # (n_tri,)
    # (n_tri, 4) float64: the inverse rest edge matrix E^-1 (i00, i01, i11; i10 = 0,
    # 1/m) and the rest area A0 (m^2) of each triangle (physics/membrane.py rest_frame)
    tri_rest: np.ndarray = np.zeros((0, 4))
    # each node's triangles, CSR: node_tri[node_tri_start[i]:node_tri_start[i+1]] (its
    # place 0-2 in node_tri_slot), ascending; and its edge neighbours, ascending
    node_tri_start: np.ndarray = np.zeros(0, dtype=np.int64)  # (N+1,) in 3D
    node_tri: np.ndarray = np.zeros(0, dtype=np.int32)
    node_tri_slot: np.ndarray = np.zeros(0, dtype=np.int32)
    node_edge_start: np.ndarray = np.zeros(0, dtype=np.int64)  # (N+1,) in 3D
    node_edge: np.ndarray = np.zeros(0, dtype=np.int32)


def no_lamella(n: int) -> dict[str, np.ndarray]:
    """The lamella fields of a :class:`Topology` of ``n`` particles without lamella."""
    empty = np.zeros(0, dtype=np.int32)
    return {
        "lamella_a": empty,
        "lamella_b": empty.copy(),
        "lamella_d0": np.zeros(0),
        "particle_lamella": np.full(n, -1, dtype=np.int32),
    }


@dataclass(frozen=True)
class Model:
    """Parameters + topology of one system (one cell or a tissue)."""

    params: Params
    topology: Topology
    fluid_mass: float  # kg, initial mass of one fluid particle
    wall_mass: float  # kg, mass of one wall particle

    @property
    def n_particles(self) -> int:
        return len(self.topology.particle_kind)

    @property
    def n_cells(self) -> int:
        return len(self.topology.cell_perimeter0)

    @property
    def n_bonds(self) -> int:
        return len(self.topology.bond_a)

    @property
    def n_triangles(self) -> int:
        return len(self.topology.tri_nodes)

    @property
    def n_lamella(self) -> int:
        return len(self.topology.lamella_a)

    def with_params(self, **changes: float) -> Model:
        """A copy with some parameters changed (protocols switch L_p, Pi, ...)."""
        return Model(
            self.params._replace(**changes), self.topology, self.fluid_mass, self.wall_mass
        )

    def wall_stiffness(self) -> float:
        """Small-strain stiffness of the stiffest wall bond, N/m (eq 13)."""
        p = self.params
        return bond_stiffness(p.g, p.z0, p.t0, float(self.topology.bond_l0.min()), p.beta)

    def time_step(self, v_max: float = 0.0, safety: float = 1.0) -> float:
        """Stable explicit time step in s: the least of the acoustic, viscous and spring
        limits of docs/model.md section 8 (each scaled by ``safety``)."""
        return min(self.time_step_limits(v_max).values()) * safety

    def time_step_limits(self, v_max: float = 0.0) -> dict[str, float]:
        """Each time-step limit by name, s (docs/model.md section 8): acoustic
        ``0.25 s/(c + v_max)``, viscous ``0.125 s^2 rho0/mu``, for every spring (wall
        bond, LJ contact, plate, lamella) ``c sqrt(m/k)`` with ``c =
        params.spring_limit`` (0.2 by default), and the wall bonds' damping
        ``0.4 m_w / gamma``: the kick damps a ring's zigzag mode (neighbours moving
        apart) at the rate ``4 gamma / m_w``, which an explicit step keeps stable only
        while ``4 gamma dt / m_w < 2``; 0.4 keeps it at 0.8 of that (``zeta = 2``, the
        paper's most damped wall, needs 1.6 ns, below the wall's spring limit)."""
        p = self.params
        c = sound_speed(p.kappa, p.rho0)
        limits = {"acoustic": 0.25 * p.s / (c + v_max)}
        if p.mu > 0:
            limits["viscous"] = 0.125 * p.s * p.s * p.rho0 / p.mu
        k = p.spring_limit
        m_min = min(self.fluid_mass, self.wall_mass)
        if self.n_bonds:
            limits["wall"] = k * math.sqrt(self.wall_mass / self.wall_stiffness())
        if self.n_triangles:
            limits["wall"] = k * math.sqrt(self.wall_mass / node_stiffness(p.g, p.t0))
        limits["contact_wall_fluid"] = k * math.sqrt(m_min / lj_stiffness(p.f0_wf, p.r0_wf))
        limits["contact_wall_wall"] = k * math.sqrt(self.wall_mass / lj_stiffness(p.f0_ww, p.r0_ww))
        limits["contact_cross_cell"] = k * math.sqrt(
            self.wall_mass / lj_stiffness(p.f0_cc, p.r0_cc)
        )
        limits["plate"] = k * math.sqrt(m_min / p.plate_k)  # plates push fluid too
        if self.n_lamella:
            limits["lamella"] = k * math.sqrt(self.wall_mass / p.k_lamella)
        if self.n_bonds and p.gamma > 0:
            limits["damping"] = 0.4 * self.wall_mass / p.gamma
        if self.n_triangles and p.gamma > 0:  # a node's zigzag mode damps at 2 degree gamma / m
            degree = int(np.diff(self.topology.node_edge_start).max())
            limits["damping"] = 0.8 * self.wall_mass / (2 * degree * p.gamma)
        return limits


def params_from_scenario(sc: Scenario, wall_mass: float, l0: float) -> Params:
    """Resolve a scenario into engine parameters (flaccid start, physical L_p)."""
    g = sc.wall.youngs_modulus / 3.0
    gamma = sc.wall.damping
    if sc.wall.damping_ratio >= 0:
        k_w = bond_stiffness(g, sc.cell.depth, sc.wall.thickness, l0, sc.wall.beta)
        gamma = damping_from_ratio(sc.wall.damping_ratio, k_w, wall_mass)
    return Params(
        rho0=sc.fluid.density,
        kappa=sc.fluid.compression_modulus,
        p0=sc.fluid.initial_pressure,
        mu=sc.fluid.resolved_viscosity(),
        s=sc.fluid.smoothing_length,
        lp=sc.fluid.conductivity,
        osmotic_potential=-sc.inflation.turgor,
        g=g,
        t0=sc.wall.thickness,
        z0=sc.cell.depth,
        beta=sc.wall.beta,
        a=sc.wall.A,
        b=sc.wall.B,
        gamma=gamma,
        r0_wf=sc.contact.r0_wall_fluid,
        f0_wf=sc.contact.f0_wall_fluid,
        r0_ww=sc.contact.r0_wall_wall,
        f0_ww=sc.contact.f0_wall_wall,
        r0_cc=sc.contact.r0_cross_cell,
        f0_cc=sc.contact.f0_cross_cell,
        guard=sc.contact.midpoint_guard,
        depth_closure=sc.engine.depth_closure,
        one_pass=sc.engine.integrator == "one-pass",
        osmosis_cell_mean=sc.fluid.osmotic_mass == "cell",
        plates=False,
        plate_k=sc.plates.stiffness,
        plate_v=0.0,
        k_lamella=sc.lamella.stiffness,
        critical_stretch=sc.failure.critical_stretch,
        lamella_force=sc.failure.lamella_force,
        crack_law=sc.failure.rupture_law == "crack",
        toughness=sc.failure.toughness,
        flaw=sc.failure.flaw_size,
        crack_speed=sc.failure.crack_speed,
        opening_scale=sc.failure.crack_opening_scale,
        drain_glued=sc.failure.drain_glued_cracks,
        wall_integral=sc.fluid.wall_integral,
    )
