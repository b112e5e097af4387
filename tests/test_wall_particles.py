"""A 3D cell's nodes as its sap's boundary particles (``fluid.wall_particles``,
docs/model.md 9): the kernel's plane integral, the boundary mass it sets, the pair's
force and density rate, and energy."""

import numpy as np
import pytest
from scipy import integrate

from turgor.build import build_sphere_cell
from turgor.config import ConfigError, scenario_from_dict
from turgor.construct import build
from turgor.engine.passes import _boundary_pair
from turgor.experiments.sphere import ringing_energy
from turgor.model import WALL
from turgor.physics.fluid import wall_sap_mass
from turgor.physics.kernel import kernel_dwdr3, kernel_plane_integral3, kernel_w3
from turgor.shell import shell_area

S = 5e-6


@pytest.mark.parametrize("d", [0.0, 0.3 * S, 0.9 * S, 1.0 * S, 1.4 * S, 1.99 * S, 2.5 * S])
def test_the_plane_integral_is_the_3d_kernel_summed_over_a_plane(d):
    """``Sigma(d)`` is ``int W3 dA`` over a plane ``d`` from the centre (quadrature to
    1e-9), ``0.7 / s`` through the centre and 0 beyond the support."""
    rim = max(4 * S * S - d * d, 0.0) ** 0.5
    want = integrate.quad(lambda r: kernel_w3(np.hypot(d, r), S) * 2 * np.pi * r, 0, rim)[0]
    assert kernel_plane_integral3(d, S) == pytest.approx(want, rel=1e-9, abs=1e-6)
    if d == 0.0:
        assert kernel_plane_integral3(d, S) == pytest.approx(0.7 / S, rel=1e-12)


def test_a_plane_of_nodes_moving_into_a_uniform_sap_shrinks_it_by_the_swept_volume():
    """One node of a plane of nodes (area ``A_n`` each) moving at ``u`` into a uniform sap
    whose face lies ``d`` away: with the mass of ``wall_sap_mass``, the sap particles'
    density rates (``_boundary_pair``, eq 6) add up to a volume loss ``sum V_i
    drho_i/rho = A_n u`` (a fine lattice: the midpoint rule's error, under 0.1 %)."""
    rho, area, d, dx, u = 1000.0, 14e-12, 1.5e-6, 0.25e-6, 0.3
    sc = scenario_from_dict({})
    model, _ = build(sc)
    p = model.params._replace(s=S, wall_sap_mass=wall_sap_mass(rho, area, d, S))
    ax = np.arange(-2 * S + dx / 2, 2 * S, dx)
    zs = np.arange(d + dx / 2, 2 * S, dx)
    x, y, z = np.meshgrid(ax, ax, zs, indexing="ij")
    fluid = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    pos = np.vstack([fluid, np.zeros((1, 3))])
    vel = np.zeros_like(pos)
    vel[-1, 2] = u  # the node moves into the sap (+z)
    mass = np.full(len(pos), rho * dx**3)
    pr2 = np.zeros(len(pos))
    node = len(pos) - 1
    rate = sum(_boundary_pair(i, node, pos, vel, mass, pr2, p)[3] for i in range(node))
    assert rate * dx**3 / rho == pytest.approx(area * u, rel=1e-3)


def test_the_boundary_pair_is_eq_3_with_the_node_at_no_pressure_and_opposite_on_it():
    """The force on the fluid is ``-m_i M (P_i / rho_i^2) grad_i W3`` (repulsive), its
    rate ``M v_ij . grad_i W3``; the node's reaction is its opposite to the last bit."""
    sc = scenario_from_dict({})
    model, _ = build(sc)
    p = model.params._replace(s=S, wall_sap_mass=2e-13)
    pos = np.array([[1e-6, 2e-6, 3e-6], [0.0, 0.5e-6, -0.2e-6]])
    vel = np.array([[0.1, -0.2, 0.3], [-0.05, 0.0, 0.4]])
    mass = np.array([6.4e-14, 1e-12])
    pr2 = np.array([0.15, 0.0])  # Pa m^6 / kg^2
    fx, fy, fz, rate = _boundary_pair(0, 1, pos, vel, mass, pr2, p)
    dx = pos[0] - pos[1]
    r = float(np.linalg.norm(dx))
    grad = kernel_dwdr3(r, S) / r * dx
    assert np.allclose([fx, fy, fz], -mass[0] * 2e-13 * 0.15 * grad, rtol=1e-12, atol=0)
    assert np.dot([fx, fy, fz], dx) > 0  # pushes the fluid off the node
    assert rate == pytest.approx(2e-13 * np.dot(vel[0] - vel[1], grad), rel=1e-12)


def test_a_sphere_built_with_wall_particles_carries_the_boundary_mass_of_its_mean_node():
    """``wall_sap_mass`` of the sap's density, the mean node's area as built and the sap's
    face on the nodes (no gap, whatever the contact radius); 0 (contacts only) by default,
    so that nothing else moves."""
    for on in (False, True):
        sc = scenario_from_dict({"fluid": {"wall_particles": on}})
        model, state = build_sphere_cell(sc, 15e-6, node_spacing=3e-6, fluid_spacing=3e-6)
        n_nodes = int(np.sum(model.topology.particle_kind == WALL))
        area = shell_area(state.pos, model.topology.tri_nodes) / n_nodes
        want = wall_sap_mass(model.fluid_mass / 27e-18, area, 0.0, sc.fluid.smoothing_length)
        assert model.params.wall_sap_mass == (pytest.approx(want, rel=1e-12) if on else 0.0)


def test_the_slab_refuses_wall_particles_naming_the_key():
    sc = scenario_from_dict({"fluid": {"wall_particles": True}})
    with pytest.raises(ConfigError, match=r"fluid.wall_particles = true.*sphere"):
        build(sc)


def test_an_undamped_inviscid_sphere_with_wall_particles_keeps_its_energy():
    """The ringing cell of tests/test_sphere.py with the nodes as boundary particles: the
    pair's work goes into the sap's internal energy through its density, so kinetic plus
    shell, contact and sap energy stays within 0.5 % of the peak kinetic energy, without
    drift."""
    e = ringing_energy(steps=4000, wall_particles=True)
    assert e["peak_ke_J"] > 0 and e["peak_load_Pa"] > 10e3
    assert e["max_error_over_peak_ke"] < 0.005
    assert e["late_error_over_peak_ke"] < 1.5 * e["early_error_over_peak_ke"] + 1e-3


def test_a_boundary_mass_scale_without_wall_particles_is_refused_naming_the_key():
    with pytest.raises(ConfigError, match=r"fluid.wall_particle_scale = 2.*wall_particles"):
        scenario_from_dict({"fluid": {"wall_particle_scale": 2.0}})
