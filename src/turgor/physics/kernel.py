"""Cubic spline smoothing kernel, paper eq (2) as corrected in docs/model.md section 2.

``W(r, s) = 15 / (7 pi s^2) * w(q)`` with ``q = r / s`` and

* ``w = 2/3 - q^2 + q^3/2`` for ``0 <= q < 1``
* ``w = (2 - q)^3 / 6``      for ``1 <= q < 2``
* ``w = 0``                  for ``q >= 2``

The extracted paper text reads ``q^3/3``; only ``q^3/2`` is continuous at ``q = 1`` and
normalised over the plane. ``W`` has units 1/m^2 (a 2D kernel); support radius ``2 s``.

The 3D cell (docs/model.md 10) uses the same spline normalised over space:
``W3(r, s) = 3 / (2 pi s^3) * w(q)``, in 1/m^3, the same support.
"""

from __future__ import annotations

import math

from numba import njit

NORM_2D = 15.0 / (7.0 * math.pi)
NORM_3D = 3.0 / (2.0 * math.pi)


@njit(inline="always", cache=True)
def kernel_w(r: float, s: float) -> float:
    """Kernel value W(r, s) in 1/m^2 (eq 2)."""
    q = r / s
    sigma = NORM_2D / (s * s)
    if q < 1.0:
        return sigma * (2.0 / 3.0 - q * q + 0.5 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return sigma * t * t * t / 6.0
    return 0.0


@njit(inline="always", cache=True)
def kernel_dwdr(r: float, s: float) -> float:
    """Radial derivative dW/dr in 1/m^3 (eq 2); <= 0 everywhere."""
    q = r / s
    sigma = NORM_2D / (s * s * s)
    if q < 1.0:
        return sigma * (-2.0 * q + 1.5 * q * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.5 * sigma * t * t
    return 0.0


@njit(inline="always", cache=True)
def kernel_w3(r: float, s: float) -> float:
    """The 3D kernel's value ``W3(r, s)`` in 1/m^3 (module docstring)."""
    return kernel_w(r, s) * (NORM_3D / NORM_2D) / s


@njit(inline="always", cache=True)
def kernel_dwdr3(r: float, s: float) -> float:
    """The 3D kernel's radial derivative ``dW3/dr`` in 1/m^4; <= 0 everywhere."""
    return kernel_dwdr(r, s) * (NORM_3D / NORM_2D) / s
