"""A 3D cell's nodes as patches of its sap's boundary (``fluid.wall_integral``,
docs/model.md 9): eq W1-W3 against their formulas, the flat wall's balance and swept
volume that they are built for, the pair in the engine, and the keys' errors."""

import numpy as np
import pytest

from turgor.build import build_sphere_cell
from turgor.config import ConfigError, scenario_from_dict
from turgor.construct import build
from turgor.engine import Engine
from turgor.engine.passes import _integral_pair
from turgor.engine.shell_pass import node_inward_area
from turgor.experiments.sphere import ringing_energy
from turgor.model import WALL
from turgor.physics.fluid import wall_pressure, wall_push_coef, wall_rate_coef
from turgor.physics.kernel import kernel_dwdr3, kernel_w3
from turgor.shell import shell_area

S = 5e-6


def test_eq_w1_w2_w3_are_their_formulas():
    m, p_over_rho, w, rho, va = 6.4e-14, 150.0, 2.1e15, 1003.0, 3e-13
    assert wall_push_coef(m, p_over_rho, w) == pytest.approx(2 * m * p_over_rho * w, rel=1e-15)
    assert wall_rate_coef(rho, w, va) == pytest.approx(2 * rho * w * va, rel=1e-15)
    assert wall_pressure(3.0e5, 1.5) == pytest.approx(2.0e5, rel=1e-15)


def test_the_pair_does_as_much_work_on_the_sap_as_its_internal_energy_gains():
    """``F_i . (v_i - v_s) = -(P_i / rho_i^2) m_i d rho_i/dt`` for eq W1 with eq W2: the
    mechanical power the pair takes out of the particles is what the sap's
    ``m P / rho^2 d rho`` stores."""
    m, p, rho, w = 6.4e-14, 2.0e5, 1001.0, 1.7e15
    a = np.array([1e-12, -4e-12, 9e-12])
    v_rel = np.array([0.2, 0.1, -0.3])  # v_i - v_s
    force = wall_push_coef(m, p / rho, w) * a
    rate = wall_rate_coef(rho, w, float(np.dot(-v_rel, a)))
    assert np.dot(force, v_rel) == pytest.approx(-p / rho**2 * m * rate, rel=1e-12)


def _half_space(dx: float, depth: float):
    """A uniform sap's lattice (spacing ``dx``) filling ``z > 0`` to ``depth``, wide enough
    for any particle within ``2 s`` of the origin's column, and a square grid of nodes on
    ``z = 0`` (spacing ``dx``, area ``dx^2`` each)."""
    ax = np.arange(-4 * S + dx / 2, 4 * S, dx)
    zs = np.arange(dx / 2, depth, dx)
    x, y, z = np.meshgrid(ax, ax, zs, indexing="ij")
    fluid = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    gx, gy = np.meshgrid(ax, ax, indexing="ij")
    nodes = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    return fluid, nodes


@pytest.mark.parametrize("h", [0.25 * S, 0.75 * S, 1.25 * S])
def test_a_flat_wall_pushes_each_layer_of_a_uniform_sap_as_its_missing_neighbours_would(h):
    """A particle ``h`` off a flat face of a uniform sap (fine lattice): the push of the
    wall's nodes by eq W1 is the eq 3 push it misses from the neighbours beyond the
    face (within 1 %), so no layer is pressed against the wall."""
    dx, rho, p = 0.25e-6, 1000.0, 2e5
    fluid, nodes = _half_space(dx, h + 2 * S + dx)
    centre = np.array([0.0, 0.0, h])
    # the neighbours' pressure push, eq 3, P/rho^2 alike at both ends; per unit m_i
    d = centre - fluid
    r = np.linalg.norm(d, axis=1)
    near = (r > 1e-12) & (r < 2 * S)
    grad = np.array([kernel_dwdr3(x, S) / x for x in r[near]])[:, None] * d[near]
    m_j = rho * dx**3
    inner = -(m_j * 2 * p / rho**2 * grad).sum(axis=0)  # towards the wall (-z)
    rn = np.linalg.norm(centre - nodes, axis=1)
    w = np.array([kernel_w3(x, S) for x in rn])
    push = wall_push_coef(1.0, p / rho, 1.0) * (w * dx**2).sum()  # along +z (inward)
    assert inner[2] < 0
    assert push == pytest.approx(-inner[2], rel=0.01)


def test_a_flat_wall_moving_into_a_uniform_sap_shrinks_it_by_the_swept_volume():
    """One node of a flat wall (area ``A``) moving at ``u`` into a sap at rest: eq W2's
    density rates add up to ``sum V_i d rho_i/dt / rho = A u`` (within 0.5 %)."""
    dx, rho, u = 0.25e-6, 1000.0, 0.3
    fluid, _ = _half_space(dx, 2 * S + dx)
    area = 16e-12
    r = np.linalg.norm(fluid, axis=1)
    w = np.array([kernel_w3(x, S) for x in r])
    rate = sum(wall_rate_coef(rho, x, u * area) for x in w)
    assert rate * dx**3 / rho == pytest.approx(area * u, rel=5e-3)


def test_the_engine_pair_is_eq_w1_and_w2_on_the_nodes_inward_patch():
    """On a built sphere: each node's inward patch is a third of its triangles' area
    vectors (their lengths add up to the shell's area less its curvature's 1 % at this
    mesh, they sum to a zero vector over a closed shell, and they point inwards);
    ``_integral_pair`` returns eq W1's push on the fluid and eq W2's rate."""
    sc = scenario_from_dict({"fluid": {"wall_integral": True}})
    model, state = build_sphere_cell(sc, 15e-6, node_spacing=3e-6, fluid_spacing=3e-6)
    assert model.params.wall_integral
    eng = Engine(model, state)
    eng.refresh()
    topo, pos, w = model.topology, eng.state.pos, eng.work
    nodes = np.flatnonzero(topo.particle_kind == WALL)
    a = np.array([node_inward_area(i, topo, w.tri_normal) for i in nodes])
    total, area = np.linalg.norm(a, axis=1).sum(), shell_area(pos, topo.tri_nodes)
    assert 0.99 * area < total <= area  # a curved patch's vector is shorter than its area
    assert np.abs(a.sum(axis=0)).max() < 1e-9 * np.abs(a).sum()
    centre = pos[nodes].mean(axis=0)
    assert np.all(np.einsum("ij,ij->i", a, pos[nodes] - centre) < 0)
    i = int(np.flatnonzero(topo.particle_kind != WALL)[0])
    j = int(nodes[np.argmin(np.linalg.norm(pos[nodes] - pos[i], axis=1))])
    vel = np.zeros_like(pos)
    vel[j] = [0.1, -0.2, 0.3]
    rho = np.full(len(pos), 1000.0)
    pr2 = np.full(len(pos), 0.2)
    fx, fy, fz, rate = _integral_pair(
        i, j, pos, vel, eng.state.mass, rho, pr2, topo, w.tri_normal, model.params
    )
    wv = kernel_w3(float(np.linalg.norm(pos[i] - pos[j])), model.params.s)
    assert wv > 0
    aj = np.array(node_inward_area(j, topo, w.tri_normal))
    want = 2 * eng.state.mass[i] * 0.2 * 1000.0 * wv * aj
    assert np.allclose([fx, fy, fz], want, rtol=1e-12, atol=0)
    assert rate == pytest.approx(2 * 1000.0 * wv * np.dot(vel[j], aj), rel=1e-12)


def test_the_slab_refuses_the_wall_integral_naming_the_key():
    sc = scenario_from_dict({"fluid": {"wall_integral": True}})
    with pytest.raises(ConfigError, match=r"fluid.wall_integral = true.*sphere"):
        build(sc)


def test_wall_particles_and_the_wall_integral_together_are_refused_naming_both_keys():
    with pytest.raises(ConfigError, match=r"fluid.wall_integral = true and fluid.wall_particles"):
        scenario_from_dict({"fluid": {"wall_integral": True, "wall_particles": True}})


def test_the_ringing_sphere_with_the_wall_integral_does_not_drift():
    """The ringing cell of tests/test_sphere.py with the nodes as patches of its
    boundary. Eq W3 loads each node with the sap's pressure at it, not with the
    reactions of eq W1 (2 gamma_s P on a curved wall), so the wall takes work the sap
    does not give: the energy sum swings (by up to about one peak kinetic energy,
    2026-12-25), but it is a swing with the state, not a drift: the last samples'
    departure stays below the first ones'."""
    e = ringing_energy(steps=4000, wall_integral=True)
    assert e["peak_ke_J"] > 0 and e["peak_load_Pa"] > 10e3
    assert e["late_error_over_peak_ke"] < e["early_error_over_peak_ke"]
