"""Cell wall: neo-Hookean bonded DEM with bi-phasic yield, paper eqs (12)-(15).

docs/model.md section 3. A bond of rest length ``l0`` at length ``l`` has stretch
``lambda = l / l0`` and carries the tension of eq (15) along its axis.
"""

from __future__ import annotations

import math

from numba import njit


@njit(inline="always", cache=True)
def depth_ratio_alpha(lam: float, beta: float) -> float:
    """``alpha = lambda_z / lambda_theta`` from eq (12) (dimensionless).

    ``alpha^2 = (beta + sqrt(beta^2 - 4 (beta - 1) / lambda^6)) / 2``; ``alpha(1) = 1``.
    ``beta = sigma_z / sigma_theta``: 0 pure 2D, 0.5 cylinder-like, 1 cube.
    """
    lam2 = lam * lam
    lam6 = lam2 * lam2 * lam2
    return math.sqrt(0.5 * (beta + math.sqrt(beta * beta - 4.0 * (beta - 1.0) / lam6)))


@njit(inline="always", cache=True)
def yield_shear_modulus(lam: float, g: float, a: float, b: float) -> float:
    """Bi-phasic shear modulus, eq (14), in Pa.

    ``G(lambda) = G (1 - (2B/pi) atan(A (lambda - 1)))``: ``G`` near ``lambda = 1``,
    ``G (1 - B)`` far beyond yield. ``B = 0`` is the uni-phasic wall.
    """
    return g * (1.0 - (2.0 * b / math.pi) * math.atan(a * (lam - 1.0)))


@njit(inline="always", cache=True)
def wall_tension(
    lam: float, g: float, z0: float, t0: float, beta: float, a: float, b: float
) -> float:
    """Bond tension, eq (15), in N (positive pulls the two particles together).

    ``F_e = G(lambda) z0 t0 (lambda - 1 / (alpha^2 lambda^5))`` with ``alpha`` of eq (12)
    and ``G(lambda)`` of eq (14). The printed eq (11) carries a stray ``1/l0``.
    """
    al = depth_ratio_alpha(lam, beta)
    lam2 = lam * lam
    lam5 = lam2 * lam2 * lam
    return yield_shear_modulus(lam, g, a, b) * z0 * t0 * (lam - 1.0 / (al * al * lam5))


@njit(inline="always", cache=True)
def stiffness_factor(beta: float) -> float:
    """Small-strain factor ``c_beta`` of eq (13): ``d/dlambda (lambda - 1/(alpha^2
    lambda^5))`` at ``lambda = 1``, which works out to ``6 / (2 - beta)`` (3, 4, 6 for
    beta = 0, 0.5, 1)."""
    return 6.0 / (2.0 - beta)


@njit(inline="always", cache=True)
def bond_stiffness(g: float, z0: float, t0: float, l0: float, beta: float) -> float:
    """Small-strain bond stiffness ``k_w = c_beta G z0 t0 / l0`` (eq 13), in N/m."""
    return stiffness_factor(beta) * g * z0 * t0 / l0


@njit(inline="always", cache=True)
def cell_depth(z0: float, lam_c: float, beta: float) -> float:
    """Cell depth ``h_c = z0 alpha(lambda_c) lambda_c`` in m (docs/model.md section 3).

    ``lambda_c`` is the cell's perimeter over its initial perimeter; ``alpha =
    lambda_z / lambda_theta`` so ``lambda_z = alpha lambda_c``.
    """
    return z0 * depth_ratio_alpha(lam_c, beta) * lam_c


def damping_from_ratio(zeta: float, k_w: float, m_w: float) -> float:
    """Bond damping ``gamma = zeta sqrt(2 k_w m_w)`` in N s/m (paper section 2.3)."""
    return zeta * math.sqrt(2.0 * k_w * m_w)
