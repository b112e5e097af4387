"""The 3D cell in the engine: a shell of membrane triangles around 3D sap, stepped by the
same passes as the slab (engine/shell_pass.py). The step's wall forces are the membrane
law's; momentum is kept; an inflated cell holds Laplace's law, ``T = P R / 2``, and
keeps its sap. The laws themselves are tested in tests/test_membrane.py, the shell's
geometry in tests/test_shell.py."""

import numpy as np
import pytest
from scipy.optimize import brentq

from turgor.build import build_sphere_cell
from turgor.config import Scenario, scenario_from_dict
from turgor.engine import Engine
from turgor.experiments.sphere import balloon_turgor, ringing_energy
from turgor.physics.contact import face_guard
from turgor.physics.membrane import principal_tensions, sphere_turgor, triangle_forces
from turgor.shell import shell_area, shell_volume

WALL = 1


def test_a_built_sphere_is_a_closed_outward_shell_around_its_fluid():
    """The 100 um cell at 4 um: 2,252 nodes and 4,500 triangles around a 4 um lattice at
    least r0 inside; the step's geometry gives the shell's area and volume; the nodes
    weigh rho_w t0 times their area; at rest no force acts."""
    sc = Scenario()
    model, state = build_sphere_cell(sc, 50e-6)
    t = model.topology
    nodes = t.particle_kind == WALL
    assert nodes.sum() == 2252 and model.n_triangles == 4500
    fluid = state.pos[~nodes]
    assert np.linalg.norm(fluid, axis=1).max() <= 50e-6 - sc.contact.r0_wall_fluid
    eng = Engine(model, state)
    w = eng.work
    assert w.cell_perimeter[0] == pytest.approx(shell_area(state.pos, t.tri_nodes), rel=1e-12)
    assert w.cell_area[0] == pytest.approx(shell_volume(state.pos, t.tri_nodes), rel=1e-12)
    assert w.cell_area[0] > 0.99 * 4 / 3 * np.pi * (50e-6) ** 3  # outward: positive volume
    m_w = state.mass[nodes]
    assert m_w.sum() == pytest.approx(sc.wall.density * sc.wall.thickness * w.cell_perimeter[0])
    assert np.abs(w.force).max() < 1e-15  # N, at rest
    assert np.array_equal(np.diff(t.node_tri_start)[nodes], np.bincount(t.tri_nodes.ravel()))


def test_the_steps_shell_forces_are_the_membrane_law_of_its_triangles():
    """Nodes moved out 5 % and at random (0.2 um): each node's force in the step is the sum of
    ``triangle_forces`` over its triangles (the law, tests/test_membrane.py), uni- and
    bi-phasic; fluid stays out of reach of the wall, so nothing else acts."""
    for b in (0.0, 0.9):
        model, state = build_sphere_cell(scenario_from_dict({"wall": {"B": b}}), 20e-6)
        t, p = model.topology, model.params
        nodes = np.flatnonzero(t.particle_kind == WALL)
        rng = np.random.default_rng(1)
        state.pos[nodes] *= 1.05
        state.pos[nodes] += rng.normal(0.0, 0.2e-6, (len(nodes), 3))
        eng = Engine(model, state)
        want = np.zeros((model.n_particles, 3))
        pos0 = state.pos
        for tri, rest in zip(t.tri_nodes, t.tri_rest, strict=True):
            inv = np.array([[rest[0], rest[1]], [0.0, rest[2]]])
            f = triangle_forces(*pos0[tri], inv, rest[3], p.g, p.t0, p.a, p.b, p.beta)
            want[tri] += f
        got = eng.work.force[nodes]
        assert np.abs(got).max() > 1e-6  # N: stretched
        assert np.allclose(got, want[nodes], rtol=1e-9, atol=1e-12 * np.abs(got).max())


def test_the_face_guard_acts_in_the_step_as_its_law():
    """A fluid particle placed 1 um inside the centroid of a triangle spread past the
    guard's onset: what the guard adds to the force on it in the step (the step with the
    guard less the step without) is the face guard's law (physics/contact.py), and the
    triangle's nodes take the law's reactions."""
    sc = Scenario()
    model, state = build_sphere_cell(sc, 20e-6)
    t, p = model.topology, model.params
    nodes = t.particle_kind == WALL
    state.pos[nodes] *= 1.3  # spread every triangle past the guard's onset
    tri = t.tri_nodes[0]
    x = state.pos[tri]
    normal = np.cross(x[1] - x[0], x[2] - x[0])
    normal /= np.linalg.norm(normal)
    f = int(np.flatnonzero(~nodes)[0])
    state.pos[f] = x.mean(0) - 1e-6 * normal  # inside, below the face
    _, want = face_guard(state.pos[f], *x, p.r0_wf, p.f0_wf)
    assert np.linalg.norm(want[0]) > 0
    on = Engine(model, state.copy()).work.force
    off = Engine(model.with_params(guard=False), state.copy()).work.force
    scale = np.abs(on[[f, *tri]]).max()
    assert np.allclose(on[f] - off[f], want[0], rtol=1e-6, atol=1e-12 * scale)
    assert np.allclose(on[tri] - off[tri], want[1:], rtol=1e-6, atol=1e-12 * scale)


def stirred_sphere(radius=20e-6, b=0.9):
    """A small turgid-ish sphere (its shell stretched 1 %, its sap at 100 kPa) whose
    particles all move at random (0.5 m/s)."""
    sc = scenario_from_dict({"wall": {"B": b}})
    model, state = build_sphere_cell(sc, radius, stretch=1.01, pressure=100e3)
    model = model.with_params(lp=0.0)  # no osmosis
    state.vel[:] = np.random.default_rng(2).normal(0.0, 0.5, state.vel.shape)
    return model, state


def test_a_stirred_sphere_keeps_its_momentum_and_its_sap():
    """Every force of the step is an action-reaction pair or a triangle's, which sum to
    zero: 400 steps of a stirred sphere keep the momentum to round-off, the mass exactly
    (no osmosis), and every fluid particle inside the shell."""
    model, state = stirred_sphere()
    eng = Engine(model, state)
    p0 = (state.mass[:, None] * state.vel).sum(0)
    scale = float(np.abs(state.mass[:, None] * state.vel).sum())
    m0 = state.mass.sum()
    eng.run(400)
    s = eng.state
    assert np.abs((s.mass[:, None] * s.vel).sum(0) - p0).max() < 1e-11 * scale
    assert s.mass.sum() == m0
    nodes = model.topology.particle_kind == WALL
    centre = s.pos[nodes].mean(0)
    r_wall = np.linalg.norm(s.pos[nodes] - centre, axis=1).min()
    assert np.linalg.norm(s.pos[~nodes] - centre, axis=1).max() < r_wall


def inflated_sphere(b: float, turgor: float, radius=25e-6, spacing=3e-6, steps=12_000):
    """A sphere inflated by osmosis (eq 7, ``L_p`` 3e-6 m/(Pa s) as the slab's inflation)
    to ``turgor``, from its shell stretched to the free sphere's stretch at that turgor,
    with a drag settling it. Its nodes weigh 20 times the wall's own mass: the turgid
    equilibrium is a static one, which the masses do not change, and the time step grows
    4.5x."""
    sc = scenario_from_dict({"wall": {"B": b}})
    w = sc.wall
    g = w.youngs_modulus / 3.0
    lam = brentq(
        lambda x: sphere_turgor(x, radius, g, w.thickness, w.A, w.B, w.beta) - turgor, 1.0, 1.38
    )
    model, state = build_sphere_cell(
        sc, radius, node_spacing=spacing, fluid_spacing=spacing, wall_density=20 * sc.wall.density,
        stretch=lam, pressure=turgor,
    )  # fmt: skip
    model = model.with_params(lp=3e-6, osmotic_potential=-turgor, osmosis_cell_mean=True, drag=2e6)
    eng = Engine(model, state)
    eng.run(steps)
    return eng, lam


def wall_tension(eng) -> float:
    """The shell's mean membrane tension (N/m): each triangle's mean principal Cauchy
    tension (physics/membrane.py ``principal_tensions``) weighted by its rest area."""
    p, t, w = eng.model.params, eng.model.topology, eng.work
    tension = np.array([
        0.5 * sum(principal_tensions(a, b, p.g, p.t0, p.a, p.b, p.beta))
        for a, b in w.tri_stretch
    ])  # fmt: skip
    return float(np.average(tension, weights=t.tri_rest[:, 3]))


def test_an_inflated_sphere_holds_laplaces_law_and_keeps_its_sap():
    """A 30 um cell (3 um spacing, 613 particles) inflated by osmosis to 150 kPa,
    bi-phasic, then sampled 16 times 250 steps apart: its wall's mean tension is ``P R /
    2`` within 1 % (averaged over the samples: measured 0.2 %; one sample scatters by
    1.2 %), with ``P``
    its wall load (docs/model.md 6) and ``R`` its nodes' mean radius; the turgor is within
    5 % of the target; the shell's area stretch ``sqrt(A / A0)`` is the free sphere's at
    that turgor (physics/membrane.py ``sphere_turgor``) within 2e-4 (measured 5e-5); no
    fluid has left."""
    eng, _ = inflated_sphere(0.9, 150e3, radius=15e-6, steps=8000)
    s, t, w, p = eng.state, eng.model.topology, eng.work, eng.model.params
    nodes = t.particle_kind == WALL
    tension, laplace, turgor, stretch = [], [], [], []
    for _ in range(16):
        eng.run(250)
        centre = s.pos[nodes].mean(0)
        radius = float(np.linalg.norm(s.pos[nodes] - centre, axis=1).mean())
        turgor.append(float(w.turgor_mean[0]))
        tension.append(wall_tension(eng))
        laplace.append(turgor[-1] * radius / 2)
        stretch.append(float(np.sqrt(w.cell_perimeter[0] / t.cell_perimeter0[0])))
        inside = np.linalg.norm(s.pos[nodes] - centre, axis=1).min()
        assert np.linalg.norm(s.pos[~nodes] - centre, axis=1).max() < inside
    assert np.mean(tension) == pytest.approx(np.mean(laplace), rel=0.01)
    assert np.mean(turgor) == pytest.approx(150e3, rel=0.05)
    r0 = 15e-6
    want = brentq(
        lambda x: sphere_turgor(x, r0, p.g, p.t0, p.a, p.b, p.beta) - np.mean(turgor), 1.0, 1.3
    )
    assert np.mean(stretch) == pytest.approx(want, abs=2e-4)


def test_an_undamped_inviscid_sphere_keeps_its_energy():
    """No damping, no viscosity, no osmosis: a 30 um cell whose sap starts at 400 kPa,
    moved 2.5 % out towards a wall stretched for 130 kPa, rings for 8,000 steps, its sap
    meeting the wall. Kinetic energy plus the shell's (sum A0 W), the contacts' and
    guards' (eq 9) and the sap's (sum m e(rho)) stays within 0.5 % of the peak kinetic
    energy (measured 0.07 %) and does not drift, as the slab's ringing cell does (the
    forces derive from these energies; leapfrog is symplectic)."""
    e = ringing_energy()  # experiments/sphere.py, which validation reports
    assert e["peak_ke_J"] > 0 and e["peak_load_Pa"] > 10e3  # the sap pressed on the wall
    assert e["max_error_over_peak_ke"] < 0.005
    assert e["late_error_over_peak_ke"] < 1.5 * e["early_error_over_peak_ke"] + 1e-3


def test_the_balloon_reference_is_the_uni_phasic_sphere_law():
    """The balloon the validation measures against, ``(2 G t0 / R0)(1/lambda -
    1/lambda^7)`` (experiments/sphere.py), is physics/membrane.py's free sphere at B = 0
    to 1e-12, and peaks at ``7^(1/6)`` with 2.50 MPa for R0 = 50 um and Table 1's wall."""
    sc = scenario_from_dict({})
    w = sc.wall
    g = w.youngs_modulus / 3
    for lam in (1.01, 1.1, 1.2, 1.383, 1.6):
        want = sphere_turgor(lam, 50e-6, g, w.thickness, w.A, 0.0, w.beta)
        assert balloon_turgor(lam, 50e-6, g, w.thickness) == pytest.approx(want, rel=1e-12)
    peak = balloon_turgor(7 ** (1 / 6), 50e-6, g, w.thickness)
    assert peak == pytest.approx(2.50e6, rel=2e-3)
    assert peak > balloon_turgor(1.38, 50e-6, g, w.thickness)
    assert peak > balloon_turgor(1.386, 50e-6, g, w.thickness)
