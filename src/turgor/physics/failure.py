"""Failure laws (paper 3.3, docs/model.md section 5): when a wall bond ruptures and when a
middle-lamella bond lets go. Each is a switch of the scenario (``failure.*``); a broken
bond stays broken.
"""

from __future__ import annotations

from numba import njit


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
    """The pressure (Pa) of a fluid particle of a ruptured cell: the Tait pressure, but
    never below zero. Escaped fluid is a free surface; a negative pressure would pull it
    together into clumps (the tensile instability of SPH) where real sap would simply
    separate, so a ruptured cell's fluid carries no tension."""
    return pressure if pressure > 0.0 else 0.0
