"""The fluid in three dimensions, through the same engine as the slab: the neighbour
list against a brute-force scan, one pair's forces and density rate against eq 3 and
eq 6 with the 3D kernel, and a free block conserving mass, momentum and (inviscid)
energy. The slab's own results are held by tests/test_golden.py."""

import numpy as np
import pytest
from test_neighbours import entries

from turgor.build import build_fluid_block, unbonded_topology
from turgor.config import Scenario, scenario_from_dict
from turgor.engine import Engine
from turgor.engine.core import check_dimension
from turgor.engine.neighbours import brute_force_pairs, build_neighbour_list
from turgor.model import Model
from turgor.observe import fluid_energy
from turgor.physics.fluid import tait_pressure
from turgor.physics.kernel import kernel_dwdr3
from turgor.state import State


@pytest.mark.parametrize("seed", [0, 1])
def test_the_3d_list_is_the_brute_force_scan(seed):
    """Random points in a 60 um cube, fluid and wall of three cells mixed: the list holds
    exactly the pairs a brute-force scan finds (fluid pairs once, pairs with a wall from
    both sides), and its pair buffers have three columns."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 60e-6, (900, 3))
    kind = rng.integers(0, 2, len(pos)).astype(np.int8)
    cell = rng.integers(0, 3, len(pos)).astype(np.int32)
    nl = build_neighbour_list(pos, kind, cell, 10e-6, 3.5e-6, 3.5e-6, 1e-6)
    got = entries(nl, kind)
    assert got == brute_force_pairs(pos, kind, cell, 11e-6, 4.5e-6)
    assert nl.pair_force.shape == (len(nl.idx), 3) and nl.pair_sum.shape == (len(pos), 3)


def test_a_lattice_lists_28_fluid_neighbours_in_its_interior():
    """On the 4.5 um cubic lattice with a 10 um support and a 1 um skin, an interior
    particle's half list holds the lattice points within 11 um above it: the shells at
    4.5, 6.36, 7.79, 9.0 and 10.06 um (6 + 12 + 8 + 6 + 24 = 56 points), half of them
    (LAMMPS lists the same 28 for its 3D block)."""
    model, state = build_fluid_block(Scenario(), 9, 4.5e-6, dim=3)
    t = model.topology
    kind, cell = t.particle_kind, t.particle_cell
    nl = build_neighbour_list(state.pos, kind, cell, 10e-6, 3.5e-6, 3.5e-6, 1e-6)
    centre = int(np.argmin(((state.pos - state.pos.mean(0)) ** 2).sum(1)))
    own = nl.split[centre] - nl.start[centre]
    reverse = nl.rev_start[centre + 1] - nl.rev_start[centre]
    assert (own, reverse) == (28, 28)


def two_particles(sc, gap, vel):
    """Two 3D fluid particles of the block's mass (the second 10 % heavier), ``gap``
    apart along a skew axis, both compressed (P > 0), moving at ``vel`` (m/s, (2, 3))."""
    model, one = build_fluid_block(sc, 1, 4.5e-6, dim=3)
    m = one.mass[0]
    pos = np.array([[0.0, 0.0, 0.0], gap * np.array([1.0, 2.0, 2.0]) / 3.0])
    state = State(
        0.0, 0, pos, np.array(vel, dtype=float), np.array([1003.0, 1001.0]),
        np.array([m, 1.1 * m]), np.zeros(0, dtype=np.bool_), np.array([-np.inf, np.inf]),
    )  # fmt: skip
    topo = unbonded_topology(np.zeros(2, dtype=np.int8))
    return Model(model.params, topo, model.fluid_mass, model.wall_mass), state


def test_one_pair_follows_eq_3_and_eq_6_with_the_3d_kernel():
    """The force on each particle of one 3D pair is eq 3 with ``grad W3`` (pressure and
    Morris viscosity, no depth: h = 1), opposite on the other to the last bit, and the
    density rate of each is ``m_j v_ij . grad W3`` (eq 6)."""
    sc = scenario_from_dict({"fluid": {"viscosity": 2e-3}})
    vel = [[1.0, -0.5, 0.25], [-0.2, 0.3, 0.1]]
    model, state = two_particles(sc, 6e-6, vel)
    eng = Engine(model, state, dt=1e-12)
    p, s, w = model.params, eng.state, eng.work
    dx = s.pos[0] - s.pos[1]
    r = float(np.linalg.norm(dx))
    grad = kernel_dwdr3(r, p.s) / r * dx  # grad_0 W3, 1/m^4
    rho = s.rho_star  # 3D: rho* is the density
    pr = np.array([tait_pressure(x, p.rho0, p.kappa, p.p0) for x in rho])
    m0, m1 = s.mass
    pressure = -m0 * m1 * (pr[0] / rho[0] ** 2 + pr[1] / rho[1] ** 2) * grad
    viscous = (
        m0 * m1 * 2 * p.mu / (rho[0] * rho[1]) * (kernel_dwdr3(r, p.s) / r) * (s.vel[0] - s.vel[1])
    )
    assert np.allclose(w.force[0], pressure + viscous, rtol=1e-12, atol=0)
    assert np.array_equal(w.force[1], -w.force[0])
    assert np.allclose(w.rho, rho) and np.allclose(w.press, pr, rtol=1e-12)
    eng.run(1)
    v_half = eng.state.vel  # the density rate uses the new half-step velocity
    rate = w.drho_star
    vg = float(np.dot(v_half[0] - v_half[1], grad))
    assert rate[0] == pytest.approx(m1 * vg, rel=1e-9)
    assert rate[1] == pytest.approx(m0 * vg, rel=1e-9)


def block(n_side=7, mu=0.0, squeeze=1.003, seed=3):
    """A free 3D block of ``n_side^3`` fluid particles, compressed by ``squeeze`` so that
    it expands, with small random velocities (m/s)."""
    sc = scenario_from_dict({"fluid": {"viscosity": mu if mu > 0 else 1e-30}})
    model, state = build_fluid_block(sc, n_side, 4.5e-6, dim=3)
    if mu == 0.0:
        model = model.with_params(mu=0.0)
    state.rho_star *= squeeze
    state.vel[:] = np.random.default_rng(seed).normal(0.0, 0.05, state.vel.shape)
    return model, state


def test_a_3d_block_conserves_mass_and_momentum():
    """Viscous, expanding and stirred: 300 steps keep the total mass exactly (no osmosis)
    and the momentum to round-off (pair forces antisymmetric to the last bit)."""
    model, state = block(mu=1e-3)
    eng = Engine(model, state)
    m0 = eng.state.mass.sum()
    p0 = (eng.state.mass[:, None] * eng.state.vel).sum(0)
    scale = float(np.abs(eng.state.mass[:, None] * eng.state.vel).sum())
    eng.run(300)
    s = eng.state
    assert s.mass.sum() == m0
    p = (s.mass[:, None] * s.vel).sum(0)
    assert np.abs(p - p0).max() < 1e-12 * scale
    assert np.abs(s.vel).max() > 0.05  # it moved
    assert s.pos.shape == (343, 3) and np.isfinite(s.pos).all()


def test_an_inviscid_3d_block_keeps_its_energy():
    """Inviscid, the compressed block springs apart for 2,000 steps: kinetic plus the
    fluid's internal energy (sum m e(rho), eq 4) stays within 0.5 % of the peak kinetic
    energy, and does not drift (leapfrog is symplectic), as in the slab's ringing cell
    (measured: 0.05 % at most)."""
    model, state = block(mu=0.0, squeeze=1.004)
    eng = Engine(model, state)

    def energy():
        v = eng.synchronized_velocity()
        ke = 0.5 * float(np.sum(eng.state.mass * (v**2).sum(1)))
        return ke, ke + fluid_energy(eng.model, eng.state, eng.work.cell_depth)

    _, e0 = energy()
    ke_max, err = 0.0, []
    for _ in range(20):
        eng.run(100)
        ke, e = energy()
        ke_max = max(ke_max, ke)
        err.append(abs(e - e0))
    assert ke_max > 0
    assert max(err) < 0.005 * ke_max
    assert max(err[-5:]) < 1.5 * max(err[:5]) + 1e-3 * ke_max


def test_a_3d_wall_particle_outside_any_shell_is_refused():
    model, state = build_fluid_block(Scenario(), 3, 4.5e-6, dim=3)
    kind = model.topology.particle_kind.copy()
    kind[0] = 1
    walled = Model(
        model.params, model.topology._replace(particle_kind=kind), model.fluid_mass,
        model.wall_mass,
    )  # fmt: skip
    with pytest.raises(ValueError, match="1 wall particle.s. in no shell triangle"):
        check_dimension(walled, state)
    flat = State(0.0, 0, np.zeros((4, 4)), np.zeros((4, 4)), *[np.zeros(0)] * 4)
    with pytest.raises(ValueError, match=r"\(N, 2\) or \(N, 3\)"):
        check_dimension(model, flat)
    assert check_dimension(model, state) == 3


@pytest.mark.parametrize("integrator", ["two-pass", "one-pass"])
def test_a_3d_block_gives_the_same_bits_in_any_number_of_chunks(integrator):
    """The 3D step scatters its fluid pairs by chunk, as the slab's does: one chunk, two,
    three or five, each particle sums its terms in the order of a full list, so the
    trajectories agree to the last bit."""
    out = []
    for chunks in (1, 2, 3, 5):
        model, state = block(mu=1e-3)
        model = model.with_params(one_pass=integrator == "one-pass")
        eng = Engine(model, state)
        eng.list_chunks = chunks
        eng.rebuild()
        assert eng.nl.boundary.any() == (chunks > 1)
        eng.run(200)
        out.append(eng.state)
    for other in out[1:]:
        for name in ("pos", "vel", "rho_star", "mass"):
            assert np.array_equal(getattr(other, name), getattr(out[0], name))


def test_a_chunk_boundary_particle_is_one_owned_from_a_lower_chunk():
    """``chunk_boundary``: exactly the fluid particles with a fluid owner below their
    chunk's first particle; ``chunk_bounds`` cuts about as many fluid entries per chunk."""
    model, state = build_fluid_block(Scenario(), 9, 4.5e-6, dim=3)
    t = model.topology
    nl = build_neighbour_list(
        state.pos, t.particle_kind, t.particle_cell, 10e-6, 3.5e-6, 3.5e-6, 1e-6, chunks=3
    )
    b = nl.bounds
    assert b[0] == 0 and b[-1] == len(state.pos) and np.all(np.diff(b) > 0)
    owned = [int(nl.split[i] - nl.start[i]) for i in range(len(state.pos))]
    per_chunk = [sum(owned[b[c] : b[c + 1]]) for c in range(3)]
    assert max(per_chunk) - min(per_chunk) <= max(owned)
    chunk_of = np.searchsorted(b, np.arange(len(state.pos)), side="right") - 1
    for j in range(len(state.pos)):
        owners = nl.rev_owner[nl.rev_start[j] : nl.rev_start[j + 1]]
        assert nl.boundary[j] == bool(np.any(owners < b[chunk_of[j]]))
