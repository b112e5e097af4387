"""Weakly compressible SPH cell fluid: paper eqs (3)-(7), docs/model.md section 2.

Conventions: masses are 3D masses (kg) of a column of depth ``h`` (m); ``rho_star`` is
the areal density (kg/m^2) and ``rho = rho_star / h`` the 3D density (kg/m^3).
``dx_ij = x_i - x_j`` and ``v_ij = v_i - v_j``; ``grad_i W_ij = (dW/dr / r) dx_ij``.
"""

from __future__ import annotations

import math

from numba import njit

from .kernel import kernel_plane_integral3


@njit(inline="always", cache=True)
def tait_pressure(rho: float, rho0: float, kappa: float, p0: float) -> float:
    """Equation of state, eq (4): ``P = P0 + kappa ((rho/rho0)^7 - 1)`` in Pa."""
    x = rho / rho0
    x2 = x * x
    return p0 + kappa * (x2 * x2 * x2 * x - 1.0)


def tait_density(pressure: float, rho0: float, kappa: float, p0: float) -> float:
    """The density (kg/m^3) at which eq (4) reads ``pressure`` (Pa): its inverse,
    ``rho = rho0 ((P - P0)/kappa + 1)^(1/7)``."""
    return rho0 * ((pressure - p0) / kappa + 1.0) ** (1.0 / 7.0)


@njit(inline="always", cache=True)
def tait_specific_energy(rho: float, rho0: float, kappa: float, p0: float) -> float:
    """Specific internal energy ``e(rho)`` in J/kg with ``de/drho = P/rho^2`` (eq 4).

    ``e = kappa rho^6 / (6 rho0^7) + (kappa - P0) / rho``; zero-point arbitrary. Used
    only for energy accounting (the fluid's elastic energy is ``sum m_i e(rho_i)``).
    """
    x = rho / rho0
    x2 = x * x
    return kappa * x2 * x2 * x2 / (6.0 * rho0) + (kappa - p0) / rho


# Vogel's equation for liquid water, mu = A 10^(B / (T - C)): A 2.414e-5 Pa s, B 247.8 K,
# C 140 K, within 2.5 % of the reference data from 0 to 370 deg C (the fit quoted with
# the IAPWS values in engineering tables; 1.002 mPa s at 20 deg C, 1.698 at 1 deg C)
WATER_VOGEL = (2.414e-5, 247.8, 140.0)


def water_viscosity(celsius: float) -> float:
    """Dynamic viscosity of liquid water (Pa s) at ``celsius`` deg C, Vogel's equation
    ``mu = A 10^(B / (T - C))`` with ``T`` in K (:data:`WATER_VOGEL`; docs/model.md 2)."""
    a, b, c = WATER_VOGEL
    return a * 10.0 ** (b / (celsius + 273.15 - c))


@njit(inline="always", cache=True)
def sound_speed(kappa: float, rho0: float) -> float:
    """Speed of sound in m/s from ``kappa = rho0 c^2 / 7`` (eq 4)."""
    return math.sqrt(7.0 * kappa / rho0)


@njit(inline="always", cache=True)
def pressure_pair_coef(
    m_i: float,
    m_j: float,
    p_over_rho2_i: float,
    p_over_rho2_j: float,
    inv_h: float,
    dwdr_over_r: float,
) -> float:
    """Pressure term of eq (3), as the factor ``c`` of ``F_i = c dx_ij`` (N/m).

    ``F_i = -m_i m_j (P_i/rho_i^2 + P_j/rho_j^2) (1/h) grad_i W_ij``, taking each
    particle's ``P/rho^2`` (Pa m^6/kg^2). Symmetric in ``i, j`` so that the pair force is
    antisymmetric to the last bit.
    """
    return -(m_i * m_j) * (p_over_rho2_i + p_over_rho2_j) * inv_h * dwdr_over_r


@njit(inline="always", cache=True)
def viscous_pair_coef(
    m_i: float,
    m_j: float,
    mu_i: float,
    mu_j: float,
    rho_i: float,
    rho_j: float,
    inv_h: float,
    dwdr_over_r: float,
) -> float:
    """Viscous term of eq (3), as the factor ``c`` of ``F_i = c v_ij`` (N s/m).

    ``F_i = m_i m_j ((mu_i + mu_j)/(rho_i rho_j)) (v_ij/h) (1/r) dW/dr``; ``dW/dr < 0`` so
    the force opposes the relative velocity.
    """
    return (m_i * m_j) * (mu_i + mu_j) / (rho_i * rho_j) * inv_h * dwdr_over_r


@njit(inline="always", cache=True)
def continuity_pair(m_j: float, v_dot_grad_w: float) -> float:
    """One neighbour's share of eq (6) in kg/(m^2 s): ``m_j v_ij . grad_i W_ij``, given
    ``v_ij . grad_i W_ij`` in 1/(m^2 s)."""
    return m_j * v_dot_grad_w


@njit(inline="always", cache=True)
def osmotic_mass_rate(
    area_c: float, lp: float, rho: float, p: float, osmotic_potential: float, n_f: float
) -> float:
    """Osmotic mass flux per fluid particle, eq (7), in kg/s.

    ``dm_i/dt = -A_c L_p rho (P + Pi) / N_f`` with ``A_c`` the cell surface (m^2),
    ``L_p`` the hydraulic conductivity (m/(Pa s)) and ``Pi < 0`` the osmotic potential.
    """
    return -area_c * lp * rho * (p + osmotic_potential) / n_f


def wall_sap_mass(sap_density: float, node_area: float, gap: float, s: float) -> float:
    """Mass (kg) a shell node carries as a boundary particle of its cell's sap in eq (3)
    and (6) (docs/model.md 9, ``fluid.wall_particles``): ``M = rho A_n / Sigma(d)``,
    ``rho`` the sap's density (kg/m^3), ``A_n`` the node's share of the shell's area
    (m^2), ``Sigma`` the 3D kernel's integral over a plane ``d`` away (1/m,
    physics/kernel.py ``kernel_plane_integral3``) and ``d`` the gap (m) between the
    nodes and the face of the sap's volume (0 as a shell is built: the sap fills its
    wall). With that mass a flat wall of nodes moving into a uniform sap at speed
    ``u`` raises the continuity density of the particles facing it as the sap's volume
    shrinks by ``A_n u`` per node: the sap feels the wall's approach, which it does not
    with the contacts alone."""
    return sap_density * node_area / kernel_plane_integral3(gap, s)


@njit(inline="always", cache=True)
def wall_push_coef(m_i: float, p_over_rho_i: float, w_is: float) -> float:
    """The shell's push on fluid ``i`` from node ``s`` as a patch of the sap's boundary
    (docs/model.md 9, ``fluid.wall_integral``), as the factor ``c`` of ``F_i = c a_s``
    (N/m^2), ``a_s`` the node's share of the shell's area along its inward normal (m^2):

    ``F_i = 2 m_i (P_i / rho_i) W3(r_is) a_s``  (eq W1)

    with ``m_i`` in kg, ``P_i / rho_i`` in Pa m^3/kg and ``W3`` in 1/m^3. Summed over the
    wall it is the boundary integral ``2 m_i (P_i / rho_i) int W3 n dA`` that cancels the
    push of the neighbours a uniform sap misses beyond its face (eq 3's pressure term
    with each missing ``P_j / rho_j^2`` at ``i``'s own), so that a sap at rest at one
    pressure feels no net force at any distance from its wall; the node takes ``-F_i``.
    """
    return 2.0 * m_i * p_over_rho_i * w_is


@njit(inline="always", cache=True)
def wall_rate_coef(rho_i: float, w_is: float, v_dot_a: float) -> float:
    """Node ``s``'s share of fluid ``i``'s density rate (kg/(m^3 s)) as a patch of the
    sap's boundary (eq W2, docs/model.md 9):

    ``d rho_i/dt += 2 rho_i W3(r_is) (v_s - v_i) . a_s``

    given ``(v_s - v_i) . a_s`` (m^3/s, ``a_s`` the node's inward area vector, m^2): the
    boundary integral of eq (6) for a wall moving into the sap, which raises the sap's
    density by the volume the wall sweeps (a flat wall at speed ``u`` into a sap at rest:
    ``sum_i (m_i / rho_i) d rho_i/dt / rho_i = u A``, since ``sum_i (m_i/rho_i) W3`` at a
    face is 1/2). The factor 2 of eq W1 and W2 together makes the pair's work on the
    sap its internal energy's change: ``F_i . (v_i - v_s) = -(P_i / rho_i^2) m_i d rho_i/dt``.
    """
    return 2.0 * rho_i * w_is * v_dot_a


@njit(inline="always", cache=True)
def wall_pressure(sum_vwp: float, sum_vw: float) -> float:
    """The sap's pressure at a shell node (Pa), kernel-interpolated from its fluid
    neighbours (eq W3, docs/model.md 9; Adami, Hu & Adams 2012 take a wall's pressure so):

    ``P_s = sum_i V_i W3(r_is) P_i / sum_i V_i W3(r_is)``

    given both sums (``V_i = m_i / rho_i`` in m^3, ``W3`` in 1/m^3, ``P_i`` in Pa). The
    node's patch carries ``P_s`` over its area: the load a uniform sap puts on its wall,
    which the reactions of eq W1 give only where the wall is flat (their sum at a node
    is ``2 P gamma_s``, ``gamma_s`` the share of the node's kernel inside the sap: 1/2
    at a flat face, less at a convex one)."""
    return sum_vwp / sum_vw
