"""The middle lamella: harmonic bonds between facing wall particles of neighbouring
cells (paper 2.5, docs/model.md section 5)."""

from __future__ import annotations

from numba import njit


@njit(inline="always", cache=True)
def lamella_tension(d: float, d0: float, k: float) -> float:
    """Tension of a lamella bond, N (positive pulls the two particles together):
    ``k (|d| - d0)``, with ``d`` the current and ``d0`` the rest distance (m) and ``k``
    the stiffness ``k_pectin`` (N/m). The force on particle i is
    ``-k (|d| - d0) d/|d|`` with ``d = x_i - x_j``."""
    return k * (d - d0)


@njit(inline="always", cache=True)
def lamella_energy(d: float, d0: float, k: float) -> float:
    """Elastic energy of a lamella bond, J: ``k (|d| - d0)^2 / 2``."""
    return 0.5 * k * (d - d0) * (d - d0)
