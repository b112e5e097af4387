"""Cubic spline smoothing kernel, paper eq (2) as corrected in docs/model.md section 2.

``W(r, s) = 15 / (7 pi s^2) * w(q)`` with ``q = r / s`` and

* ``w = 2/3 - q^2 + q^3/2`` for ``0 <= q < 1``
* ``w = (2 - q)^3 / 6``      for ``1 <= q < 2``
* ``w = 0``                  for ``q >= 2``

The extracted paper text reads ``q^3/3``; only ``q^3/2`` is continuous at ``q = 1`` and
normalised over the plane. ``W`` has units 1/m^2 (a 2D kernel); support radius ``2 s``.

The 3D cell (docs/model.md 9) uses the same spline normalised over space:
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


def kernel_plane_integral3(d: float, s: float) -> float:
    """``Sigma(d) = int W3 dA`` over a plane at distance ``d`` (m) from the kernel's centre,
    in 1/m: ``2 pi int_d^{2s} W3(r) r dr = (3/s) int_{d/s}^2 w(q) q dq``, in closed form
    (``0.7 / s`` at ``d = 0``, 0 from ``d = 2s``). Through the divergence theorem it is
    also ``int dW3/dn dV`` over the half-space beyond that plane: how fast a particle's
    kernel sum over a uniform medium at unit number density changes as the medium's
    face, ``d`` away, moves towards it (physics/fluid.py ``wall_sap_mass``)."""

    def inner(q: float) -> float:  # int w(q) q dq on [0, 1), from 0
        return q * q / 3.0 - q**4 / 4.0 + q**5 / 10.0

    def outer(q: float) -> float:  # int w(q) q dq on [1, 2), up to 2
        u = 2.0 - q
        return (u**4 / 2.0 - u**5 / 5.0) / 6.0

    q = d / s
    if q >= 2.0:
        return 0.0
    if q >= 1.0:
        return 3.0 / s * outer(q)
    return 3.0 / s * (inner(1.0) - inner(q) + outer(1.0))
