"""Excluded volume between non-bonded particles: the LJ(8,4) force of paper eq (9).

docs/model.md section 4: ``f_k = f0 ((r0/r)^8 - (r0/r)^4) / r^2``, the force on ``i`` being
``f_k (x_i - x_k)``; cut off at ``d_c`` (``d_c = r0``: repulsion only).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(inline="always", cache=True)
def lj_force_over_r(r: float, f0: float, r0: float) -> float:
    """``f_k`` of eq (9) in N/m: multiply by ``x_i - x_k`` for the force on ``i``.

    ``f0`` in N m, ``r0`` and ``r`` in m; positive (repulsive) for ``r < r0``.
    """
    x2 = (r0 / r) ** 2
    x4 = x2 * x2
    return f0 * (x4 * x4 - x4) / (r * r)


@njit(inline="always", cache=True)
def lj_potential(r: float, f0: float, r0: float, dc: float) -> float:
    """Potential of eq (9) in J, shifted to zero at the cutoff ``d_c`` (0 beyond).

    ``U(r) = f0 ((r0/r)^8 / 8 - (r0/r)^4 / 4) - U(d_c)``, so that ``-dU/dr`` is the
    magnitude ``f_k r`` of eq (9).
    """
    if r >= dc:
        return 0.0
    x4 = (r0 / r) ** 4
    y4 = (r0 / dc) ** 4
    return f0 * ((x4 * x4 / 8.0 - x4 / 4.0) - (y4 * y4 / 8.0 - y4 / 4.0))


@njit(inline="always", cache=True)
def lj_stiffness(f0: float, r0: float) -> float:
    """Contact stiffness ``-d(f_k r)/dr`` at ``r = r0``: ``4 f0 / r0^2`` in N/m."""
    return 4.0 * f0 / (r0 * r0)


@njit(inline="always", cache=True)
def plate_force(overlap: float, k_plate: float) -> float:
    """Plate contact (docs/model.md section 7), N: ``k_plate * overlap`` along the plate normal
    for a wall particle ``overlap`` (m) past the plate, 0 when not touching."""
    return k_plate * overlap if overlap > 0.0 else 0.0


GUARD_ON = 1.5  # the midpoint guard of a wall bond begins at length 1.5 r0 (m/m) ...
GUARD_FULL = 1.7  # ... and is full from 1.7 r0
GUARD_REACH = 0.5  # its reach, of r0: past the fluid's closest approach until 1.73 r0


@njit(inline="always", cache=True)
def guard_weight(l: float, r0: float) -> tuple[float, float]:
    """Strength ``w`` of a wall bond's midpoint guard at bond length ``l`` (m), and
    ``dw/dl`` (1/m) (docs/model.md section 4).

    ``w = x^2 (3 - 2x)``, ``x = (l - 1.5 r0) / (0.2 r0)`` clamped to [0, 1]: 0 while the
    wall-fluid reaches ``r0`` of the bond's two particles overlap widely, 1 from
    ``l = 1.7 r0``.
    """
    return smooth_switch(l, GUARD_ON * r0, (GUARD_FULL - GUARD_ON) * r0)


@njit(inline="always", cache=True)
def smooth_switch(value: float, on: float, width: float) -> tuple[float, float]:
    """``w = x^2 (3 - 2x)`` and ``dw/dvalue``, ``x = (value - on) / width`` clamped to
    [0, 1]: 0 up to ``on``, 1 from ``on + width``, smooth between (the guards' weight)."""
    x = (value - on) / width
    if x <= 0.0:
        return 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / width


@njit(inline="always", cache=True)
def guard_lj(r0: float, f0: float) -> tuple[float, float]:
    """``(r0_g, f0_g)`` of a guard's LJ (eq 9 form), from the wall-fluid ``r0, f0``:
    reach ``r0_g = 0.5 r0`` and ``f0_g = f0 (r0_g / r0)^2``, so that its contact
    stiffness ``4 f0_g / r0_g^2`` is the wall-fluid one (no new time-step limit)."""
    return GUARD_REACH * r0, f0 * GUARD_REACH * GUARD_REACH


FACE_ON = 0.75  # a triangle's face guard begins where its nodes lie 0.75 r0 from its centre
FACE_FULL = 0.85  # ... and is full from 0.85 r0 (the midpoint guard's half-lengths)


@njit(inline="always", cache=True)
def face_spread(x0, x1, x2) -> float:
    """``rho``, the RMS distance (m) of a triangle's nodes from its centroid: for an
    equilateral triangle of side ``l``, ``l / sqrt(3)``, the distance its nodes stand from
    the centre it leaves open."""
    total = 0.0
    for i in range(3):
        c = (x0[i] + x1[i] + x2[i]) / 3.0
        total += (x0[i] - c) ** 2 + (x1[i] - c) ** 2 + (x2[i] - c) ** 2
    return (total / 3.0) ** 0.5


@njit(inline="always", cache=True)
def face_weight(rho: float, r0: float) -> tuple[float, float]:
    """Strength ``w`` of a triangle's face guard at spread ``rho`` (m) and ``dw/drho``
    (1/m): ``w = x^2 (3 - 2x)``, ``x = (rho - 0.75 r0) / (0.1 r0)`` clamped to [0, 1]. On
    the normal through the centroid the nodes hold fluid off to ``sqrt(r0^2 - rho^2)``,
    down to the guard's reach ``r0 / 2`` at ``rho = 0.866 r0``, where ``w`` is already 1:
    the 3D analogue of the midpoint guard (docs/model.md 4)."""
    return smooth_switch(rho, FACE_ON * r0, (FACE_FULL - FACE_ON) * r0)


@njit(inline="always", cache=True)
def face_shape(pos, n0, n1, n2, r0: float):
    """What a triangle ``(n0, n1, n2)`` of ``pos`` (m) brings to its face guard:
    ``(cx, cy, cz, rho, w, dw)``, its centroid (m), its nodes' RMS distance from it (m)
    and the guard's weight and ``dw/drho`` there (:func:`face_weight`)."""
    cx = (pos[n0, 0] + pos[n1, 0] + pos[n2, 0]) / 3.0
    cy = (pos[n0, 1] + pos[n1, 1] + pos[n2, 1]) / 3.0
    cz = (pos[n0, 2] + pos[n1, 2] + pos[n2, 2]) / 3.0
    total = 0.0
    for n in (n0, n1, n2):
        total += (pos[n, 0] - cx) ** 2 + (pos[n, 1] - cy) ** 2 + (pos[n, 2] - cz) ** 2
    rho = (total / 3.0) ** 0.5
    w, dw = face_weight(rho, r0)
    return cx, cy, cz, rho, w, dw


@njit(inline="always", cache=True)
def face_push(xf, yf, zf, cx, cy, cz, rho, w, dw, r0: float, f0: float):
    """The face guard of a triangle of :func:`face_shape` on a fluid particle at ``(xf,
    yf, zf)`` (m): ``(U, px, py, pz, g)``. ``U = w(rho) U_g(|x_f - c|)`` (J; ``U_g`` eq
    9's potential at the guard's ``r0_g, f0_g`` of :func:`guard_lj`, cut off at
    ``r0_g``), ``p = w f_k (x_f - c)`` the force on the fluid (N), and each node ``k``
    takes ``-p / 3 - g (x_k - c)`` (N), with ``g = U_g dw/drho / (3 rho)`` (N/m): the
    nodes share the centroid's reaction and carry ``-U_g dw/drho drho/dx_k``,
    ``drho/dx_k = (x_k - c) / (3 rho)``, so the forces sum to zero and are ``-dU/dx``.
    All zero when the guard is off or out of reach."""
    if w == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    rg, fg = guard_lj(r0, f0)
    dx, dy, dz = xf - cx, yf - cy, zf - cz
    r = (dx * dx + dy * dy + dz * dz) ** 0.5
    if r >= rg or r == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    u = lj_potential(r, fg, rg, rg)
    fk = w * lj_force_over_r(r, fg, rg)
    return w * u, fk * dx, fk * dy, fk * dz, u * dw / (3.0 * rho)


@njit(cache=True)
def face_guard(xf, x0, x1, x2, r0: float, f0: float):
    """The face guard of an intact triangle with nodes at ``x0, x1, x2`` on a fluid
    particle at ``xf`` (m, 3-vectors): its energy ``U`` (J) and the forces ``-dU/dx``
    (N, 4 x 3: on the fluid particle, then on the three nodes), from :func:`face_shape`
    and :func:`face_push`."""
    pos = np.empty((3, 3))
    pos[0] = x0
    pos[1] = x1
    pos[2] = x2
    cx, cy, cz, rho, w, dw = face_shape(pos, 0, 1, 2, r0)
    u, px, py, pz, g = face_push(xf[0], xf[1], xf[2], cx, cy, cz, rho, w, dw, r0, f0)
    out = np.zeros((4, 3))
    push = (px, py, pz)
    c = (cx, cy, cz)
    for i in range(3):
        out[0, i] = push[i]
        for k in range(3):
            out[k + 1, i] = -push[i] / 3.0 - g * (pos[k, i] - c[i])
    return u, out
