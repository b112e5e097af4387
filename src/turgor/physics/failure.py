"""Failure laws (paper 3.3, docs/model.md section 5): when a wall bond ruptures, how the
crack it then carries grows and drains the cell, and when a middle-lamella bond lets go.
Each mechanism is a switch of the scenario (``failure.*``); a separated bond stays
separated.

The crack law (``failure.rupture_law = "crack"``, docs/model.md 5). A wall bond is a
strip of wall ``l0`` wide and ``z0`` deep. Past the rupture criterion it holds a
through-crack of length ``a`` (m, along the depth, across the hoop tension), born at
the flaw size ``a0``:

* the strip carries the force of its intact part, ``(1 - a/z0) F_e(lambda)`` (net
  section, :func:`crack_ligament`);
* the crack runs, at ``crack_speed``, while its stress intensity (:func:`crack_stress_
  intensity`, a centre crack in a strip ``z0`` wide under the wall's hoop stress)
  reaches the wall's toughness ``K_Ic``; below it the crack holds (leak before break);
* the cell's sap leaves through the crack's opening (:func:`slit_half_width`,
  :func:`slit_outflow`);
* a crack that reaches ``z0`` separates the strip: the bond is gone, as under the
  literal law (``"break"``), where the strip separates at the criterion itself.
"""

from __future__ import annotations

import math

from numba import njit

# Kirchhoff's contraction coefficient of a free jet from a slit in a thin wall,
# pi / (pi + 2): the vena contracta of the inertial (orifice) outflow
SLIT_CONTRACTION = math.pi / (math.pi + 2.0)


@njit(inline="always", cache=True)
def wall_bond_ruptures(length: float, turgid_length: float, critical_stretch: float) -> bool:
    """Wall rupture: ``l / l_turgid > lambda_c``, with ``l`` the bond's length now and
    ``l_turgid`` its length at the end of inflation (both m); ``lambda_c`` is
    dimensionless (1.05 by default, the paper also runs 1.1)."""
    return length > critical_stretch * turgid_length


@njit(inline="always", cache=True)
def lamella_debonds(tension: float, tension_eq: float, critical_force: float) -> bool:
    """Middle-lamella debonding: ``|F| - |F_eq| > F_c`` (N), ``F`` the bond's tension now,
    ``F_eq`` its tension at the end of inflation and ``F_c`` the critical force (1e-4 N):
    the bond breaks when its load exceeds the load it carried at turgor by ``F_c``."""
    return abs(tension) - abs(tension_eq) > critical_force


@njit(inline="always", cache=True)
def open_cell_pressure(pressure: float) -> float:
    """The pressure (Pa) of a fluid particle of an opened cell (one with a separated
    wall bond): the Tait pressure, but never below zero. Escaped fluid is a free surface;
    a negative pressure would pull it together into clumps (the tensile instability of
    SPH) where real sap would simply separate, so an opened cell's fluid carries no
    tension."""
    return pressure if pressure > 0.0 else 0.0


@njit(inline="always", cache=True)
def crack_ligament(crack: float, z0: float) -> float:
    """Share of a cracked strip's depth that still carries load, ``1 - a/z0``
    (dimensionless; ``a`` the crack's length and ``z0`` the strip's depth, m): the net
    section. Its force and damping are the intact strip's times this."""
    return 1.0 - crack / z0


@njit(inline="always", cache=True)
def hoop_stress(force: float, stretch: float, z0: float, t0: float) -> float:
    """The wall's Cauchy hoop stress (Pa) when a strip of depth ``z0`` and thickness
    ``t0`` (m) carries ``force`` (N) at stretch ``lambda``: the current cross-section
    of an incompressible wall is ``h t = z0 t0 / lambda`` (eq 15's derivation), so
    ``sigma = F lambda / (z0 t0)``."""
    return force * stretch / (z0 * t0)


@njit(inline="always", cache=True)
def crack_stress_intensity(stress: float, crack: float, z0: float) -> float:
    """Mode-I stress intensity (Pa m^1/2) of a through-crack of length ``a`` (m) across
    the hoop stress ``sigma`` (Pa), centred in a strip of width ``z0`` (the cell's depth):
    ``K = sigma sqrt(pi c sec(pi c / z0))`` with the half-length ``c = a/2`` (Feddersen's
    finite-width correction of Griffith's ``sigma sqrt(pi c)``, Tada, Paris & Irwin,
    *The Stress Analysis of Cracks Handbook*). Infinite once the crack spans the strip."""
    c = 0.5 * crack
    x = math.pi * c / z0
    if x >= 0.5 * math.pi:
        return math.inf
    return stress * math.sqrt(math.pi * c / math.cos(x))


@njit(inline="always", cache=True)
def crack_runs(intensity: float, toughness: float) -> bool:
    """Griffith's criterion: the crack extends when its stress intensity ``K`` reaches
    the wall's fracture toughness ``K_Ic`` (both Pa m^1/2); ``G = K^2/E`` against the
    fracture energy ``G_c = K_Ic^2/E`` says the same."""
    return intensity >= toughness


@njit(inline="always", cache=True)
def critical_crack_length(stress: float, toughness: float) -> float:
    """Total length (m) of the longest through-crack that holds at the hoop stress
    ``sigma`` (Pa) in a wide sheet of toughness ``K_Ic`` (Pa m^1/2): ``2 K_Ic^2 /
    (pi sigma^2)`` (Griffith, without the finite-width correction)."""
    return 2.0 * toughness * toughness / (math.pi * stress * stress)


@njit(inline="always", cache=True)
def slit_half_width(crack: float, strain: float, scale: float) -> float:
    """Half the opening (m) at the middle of a through-crack of length ``a`` (m) in a wall
    at ``strain`` (``lambda - 1`` of the strip, from its rest length): Griffith's crack
    opens into an ellipse of half-width ``2 sigma c / E`` (``c = a/2``); with the wall's
    secant modulus ``E = sigma / strain`` that is ``strain a``. ``scale`` (1 by default)
    widens it (``failure.crack_opening_scale``). A strip in compression is shut (0)."""
    if strain <= 0.0:
        return 0.0
    return scale * strain * crack


@njit(inline="always", cache=True)
def elliptic_e(m1: float) -> float:
    """Complete elliptic integral of the second kind ``E(m)`` from the complementary
    parameter ``m1 = 1 - m`` in (0, 1]: the polynomial of Abramowitz & Stegun 17.3.36
    (absolute error below 2e-8). ``E = pi/2`` at ``m1 = 1`` (a circle), 1 as
    ``m1 -> 0`` (a slit)."""
    if m1 <= 0.0:
        return 1.0
    a = m1 * (0.44325141463 + m1 * (0.06260601220 + m1 * (0.04757383546 + m1 * 0.01736506451)))
    b = m1 * (0.24998368310 + m1 * (0.09200180037 + m1 * (0.04069697526 + m1 * 0.00526449639)))
    return 1.0 + a - b * math.log(m1)


@njit(inline="always", cache=True)
def slit_outflow(dp: float, half_length: float, half_width: float, mu: float, rho: float):
    """Volume flow (m^3/s) through an elliptical hole of semi-axes ``half_length`` and
    ``half_width`` (m) in a thin wall, driven by the pressure difference ``dp`` (Pa;
    none flows back for ``dp <= 0``), with the viscous and the inertial loss in series:
    ``dp = R Q + K Q^2``.

    * Viscous (creeping flow through a thin aperture): ``R = 6 mu E(m) / (pi a b^2)``,
      ``a >= b`` the semi-axes and ``E`` of :func:`elliptic_e` with ``m1 = (b/a)^2``. For
      a circle it is Sampson's (1891) ``Q = a^3 dp / (3 mu)``; for a slender slit it is
      Hasimoto's (1958) flow through a slit, ``pi b^2 dp / (8 mu)`` per length,
      integrated over the ellipse.
    * Inertial (orifice): ``K = rho / (2 (C A)^2)``, ``A = pi a b`` and ``C`` the slit's
      contraction coefficient :data:`SLIT_CONTRACTION`: ``Q = C A sqrt(2 dp / rho)``.

    Whichever limits dominates; ``Q = 2 dp / (R + sqrt(R^2 + 4 K dp))`` is the positive
    root, exact in both limits (``mu = 0`` or ``rho = 0``)."""
    if dp <= 0.0 or half_length <= 0.0 or half_width <= 0.0:
        return 0.0
    big = max(half_length, half_width)
    small = min(half_length, half_width)
    r_visc = 6.0 * mu * elliptic_e((small / big) ** 2) / (math.pi * big * small * small)
    area = SLIT_CONTRACTION * math.pi * big * small
    k_inert = rho / (2.0 * area * area)
    return 2.0 * dp / (r_visc + math.sqrt(r_visc * r_visc + 4.0 * k_inert * dp))


# Pa: the paper's local rupture stress of the middle lamella, F_c = 1e-4 N over the
# 2.5e-10 m^2 of wall it gives each bond (docs/model.md 5)
LAMELLA_RUPTURE_STRESS = 1e-4 / 2.5e-10


@njit(inline="always", cache=True)
def triangle_ruptures(stretch: float, turgid_stretch: float, critical_stretch: float) -> bool:
    """3D wall rupture (docs/model.md 9): a shell triangle whose larger principal stretch
    now passes ``lambda_c`` times its value at the end of inflation is removed, a hole
    (all dimensionless: the rule :func:`wall_bond_ruptures` applies to a strip's length)."""
    return stretch > critical_stretch * turgid_stretch


@njit(inline="always", cache=True)
def lamella_critical_force(area: float, stress: float = LAMELLA_RUPTURE_STRESS) -> float:
    """``F_c`` (N) of a node-to-node lamella bond of the 3D tissue: the lamella's local
    rupture stress (Pa, 0.4 MPa, the paper's) times the wall area the bond stands for
    (m^2, its node's share of the shell). The slab's ``F_c = 1e-4 N`` is this law at the
    paper's 2.5e-10 m^2."""
    return stress * area
