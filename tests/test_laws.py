"""Each law against its formula, written out independently here."""

import math

import numpy as np
import pytest

from turgor.physics.contact import (
    guard_lj,
    guard_weight,
    lj_force_over_r,
    lj_potential,
    lj_stiffness,
)
from turgor.physics.fluid import osmotic_mass_rate, tait_pressure, tait_specific_energy
from turgor.physics.wall import (
    cell_depth,
    depth_ratio_alpha,
    stiffness_factor,
    wall_tension,
    yield_shear_modulus,
)

E, T0, Z0 = 2400e6, 126e-9, 100e-6
G = E / 3


def eq15(lam, beta, A=15.0, B=0.9):
    alpha2 = (beta + np.sqrt(beta**2 - 4 * (beta - 1) / lam**6)) / 2
    g = G * (1 - 2 * B / np.pi * np.arctan(A * (lam - 1)))
    return g * Z0 * T0 * (lam - 1 / (alpha2 * lam**5))


@pytest.mark.parametrize("beta", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("lam", [0.9, 1.0, 1.02, 1.07, 1.2, 1.5])
@pytest.mark.parametrize("ab", [(15.0, 0.9), (0.0, 0.0), (40.0, 0.5)])
def test_wall_tension_is_eq15(beta, lam, ab):
    a, b = ab
    assert wall_tension(lam, G, Z0, T0, beta, a, b) == pytest.approx(
        eq15(lam, beta, a, b), rel=1e-12, abs=1e-18
    )


@pytest.mark.parametrize("beta,c", [(0.0, 3.0), (0.5, 4.0), (1.0, 6.0)])
def test_small_strain_stiffness_factor(beta, c):
    h = 1e-6
    fd = wall_tension(1 + h, G, Z0, T0, beta, 0, 0) - wall_tension(1 - h, G, Z0, T0, beta, 0, 0)
    fd /= 2 * h * G * Z0 * T0
    assert fd == pytest.approx(c, rel=1e-6)
    assert stiffness_factor(beta) == pytest.approx(c, rel=1e-12)


def test_table1_bond_stiffness_is_about_1e4():
    # docs/model.md section 3: k_w = 4 G z0 t0 / l0 ~ 1.0e4 N/m with l0 = 4 um, beta = 0.5
    k = stiffness_factor(0.5) * G * Z0 * T0 / 4e-6
    assert k == pytest.approx(1.008e4, rel=1e-3)


def test_alpha_is_one_at_rest_and_pure_2d_limit():
    assert depth_ratio_alpha(1.0, 0.5) == pytest.approx(1.0)
    lam = 1.3  # beta = 0: alpha^2 = 1/lambda^3
    assert depth_ratio_alpha(lam, 0.0) ** 2 == pytest.approx(lam**-3, rel=1e-12)
    assert cell_depth(Z0, 1.0, 0.5) == pytest.approx(Z0)


@pytest.mark.parametrize("lam", [1.0, 1.02, 1.1, 3.0])
def test_yield_modulus_is_eq14(lam):
    A, B = 15.0, 0.9
    assert yield_shear_modulus(lam, G, A, B) == pytest.approx(
        G * (1 - 2 * B / math.pi * math.atan(A * (lam - 1))), rel=1e-12
    )


def test_yield_modulus_limits():
    assert yield_shear_modulus(1.0, G, 15, 0.9) == G
    assert yield_shear_modulus(1e6, G, 15, 0.9) == pytest.approx(G * (1 - 0.9), rel=1e-4)
    assert yield_shear_modulus(1.5, G, 15, 0.0) == G


def test_biphasic_force_saturates_as_model_md_states():
    # docs/model.md 3: 1.40 mN at 1.07, 1.86 at 1.2, 2.15 at 1.4 (Table 1, beta 0.5)
    for lam, f in [(1.07, 1.40e-3), (1.2, 1.86e-3), (1.4, 2.15e-3)]:
        assert wall_tension(lam, G, Z0, T0, 0.5, 15, 0.9) == pytest.approx(f, rel=0.01)


@pytest.mark.parametrize("r", [2.0e-6, 2.8e-6, 3.3e-6, 3.49e-6])
def test_lj_force_is_minus_gradient_of_potential(r):
    f0, r0 = 3.06e-8, 3.5e-6
    h = 1e-12
    du = (lj_potential(r + h, f0, r0, r0) - lj_potential(r - h, f0, r0, r0)) / (2 * h)
    assert lj_force_over_r(r, f0, r0) * r == pytest.approx(-du, rel=1e-6)


def test_lj_formula_sign_and_stiffness():
    f0, r0 = 3.06e-8, 3.5e-6
    r = 3.0e-6
    assert lj_force_over_r(r, f0, r0) == pytest.approx(
        f0 * ((r0 / r) ** 8 - (r0 / r) ** 4) / r**2, rel=1e-12
    )
    assert lj_force_over_r(r, f0, r0) > 0  # repulsive inside r0
    assert lj_force_over_r(r0, f0, r0) == pytest.approx(0.0, abs=1e-6)
    assert lj_potential(r0, f0, r0, r0) == 0.0
    h = 1e-12  # stiffness -d(f r)/dr at r0
    k = -(lj_force_over_r(r0 + h, f0, r0) * (r0 + h) - lj_force_over_r(r0 - h, f0, r0) * (r0 - h))
    assert k / (2 * h) == pytest.approx(lj_stiffness(f0, r0), rel=1e-5)
    assert lj_stiffness(f0, r0) == pytest.approx(1e4, rel=0.01)


@pytest.mark.parametrize("l_over_r0", [1.0, 1.5, 1.55, 1.6, 1.65, 1.7, 2.5])
def test_guard_weight_is_the_smoothstep_of_model_md_4(l_over_r0):
    """``w = x^2 (3 - 2x)``, ``x = (l - 1.5 r0) / (0.2 r0)`` clamped to [0, 1], and its
    derivative: 0 up to 1.5 r0, 1/2 at 1.6 r0, 1 from 1.7 r0, continuous with its slope."""
    r0 = 3.5e-6
    x = min(max((l_over_r0 - 1.5) / 0.2, 0.0), 1.0)
    w, dw = guard_weight(l_over_r0 * r0, r0)
    assert w == pytest.approx(x * x * (3 - 2 * x), abs=1e-14)
    h = 1e-13
    num = (guard_weight(l_over_r0 * r0 + h, r0)[0] - guard_weight(l_over_r0 * r0 - h, r0)[0]) / (
        2 * h
    )
    scale = 1.0 / (0.2 * r0)  # 1/m: the slope's size
    assert dw == pytest.approx(num, rel=1e-5, abs=1e-6 * scale)
    if l_over_r0 == 1.6:
        assert w == pytest.approx(0.5, abs=1e-14) and dw == pytest.approx(1.5 * scale)


def test_guard_lj_keeps_the_wall_fluid_contact_stiffness():
    """The guard's LJ reaches half as far, with the wall-fluid contact stiffness."""
    r0g, f0g = guard_lj(3.5e-6, 3.06e-8)
    assert r0g == pytest.approx(1.75e-6)
    assert lj_stiffness(f0g, r0g) == pytest.approx(lj_stiffness(3.06e-8, 3.5e-6), rel=1e-12)


def test_tait_pressure_and_energy():
    rho0, kappa = 1000.0, 10e6
    assert tait_pressure(rho0, rho0, kappa, 0.0) == 0.0
    assert tait_pressure(1001.0, rho0, kappa, 5.0) == pytest.approx(
        5.0 + kappa * (1.001**7 - 1), rel=1e-12
    )
    rho, h = 1002.0, 1e-4
    de = (
        tait_specific_energy(rho + h, rho0, kappa, 0)
        - tait_specific_energy(rho - h, rho0, kappa, 0)
    ) / (2 * h)
    assert de == pytest.approx(tait_pressure(rho, rho0, kappa, 0) / rho**2, rel=1e-5)


def test_osmosis_eq7_sign_and_value():
    # flaccid cell (P = 0) with Pi < 0 takes water in
    dm = osmotic_mass_rate(4e-8, 1e-12, 1000.0, 0.0, -200e3, 500)
    assert dm == pytest.approx(4e-8 * 1e-12 * 1000.0 * 200e3 / 500, rel=1e-12)
    assert osmotic_mass_rate(4e-8, 1e-12, 1000.0, 200e3, -200e3, 500) == 0.0
