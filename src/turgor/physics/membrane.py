"""The 3D cell's wall: an incompressible neo-Hookean membrane per triangle, with eq (14)'s
softening generalised so that its forces still derive from an energy (docs/model.md 9).

A triangle of the shell has rest edges ``E = [e1 e2]`` (2 x 2, in its own plane) and
current edges ``D = [d1 d2]`` (3 x 2, ``d_k = x_k - x_0``). Its in-plane deformation
gradient is ``F = D E^-1`` (3 x 2), the right Cauchy-Green tensor ``C = F^T F`` (2 x 2)
has the principal stretches squared as eigenvalues, ``lambda_1^2, lambda_2^2``, and the
wall keeps its volume, ``t = t0 / (lambda_1 lambda_2)``.

**Energy.** Per rest area, in J/m^2 (N/m),

    W = (t0 / 2) Phi(I),     I = lambda_1^2 + lambda_2^2 + 1 / (lambda_1 lambda_2)^2 - 3
                               = tr C + 1 / det C - 3   (>= 0, 0 at rest)

with ``Phi' = G`` for the uni-phasic wall (``B = 0``): the neo-Hookean membrane,
``W = (G t0 / 2) I``. The bi-phasic wall takes ``Phi'(I) = G(Lambda(I))``, eq (14)'s
modulus at the stretch ``Lambda`` that reaches the invariant ``I`` on the slab's own
path, ``lambda_2 = alpha(lambda_1) lambda_1`` (eq 12). The tension along ``lambda_1``
per rest length is ``dW/dlambda_1 = Phi'(I) t0 (lambda_1 - 1/(lambda_1^3 lambda_2^2))``,
so on that path it is eq (15)'s ``G(lambda) t0 (lambda - 1/(alpha^2 lambda^5))`` per unit
depth exactly: the strip of the slab is a membrane triangle stretched along that path.
``Phi`` is the integral of ``Phi'``, so the forces ``-dW/dx`` derive from an energy.
Below rest on the path (``lambda < 1``) ``Lambda`` is taken >= 1: a compressed membrane
is at its initial modulus ``G`` (the slab's eq 14 stiffens it there instead).

**Forces.** With ``P = 2 F dW/dC`` and ``dI/dC = 1 - C^-1 / det C``, the nodal forces of
a triangle of rest area ``A0`` are ``f_k = -A0 (P E^-T)[:, k-1]`` for its nodes 1 and 2
and ``f_0 = -(f_1 + f_2)``, in N.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .wall import depth_ratio_alpha, yield_shear_modulus

# 16-point Gauss-Legendre nodes and weights on [-1, 1], for the energy's integral
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


@njit(cache=True)
def rest_frame(p0: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> tuple[np.ndarray, float]:
    """The inverse of a triangle's rest edge matrix ``E^-1`` (2 x 2, 1/m), its edges
    written in an orthonormal frame of its own plane (``e1`` along the first edge), and
    its rest area ``A0`` (m^2), from its three rest positions (m, 3D)."""
    a = p1 - p0
    b = p2 - p0
    la = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    u = a / la
    bu = b[0] * u[0] + b[1] * u[1] + b[2] * u[2]
    w = b - bu * u
    bw = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    det = la * bw  # E = [[la, bu], [0, bw]]
    inv = np.empty((2, 2))
    inv[0, 0] = 1.0 / la
    inv[0, 1] = -bu / det
    inv[1, 0] = 0.0
    inv[1, 1] = 1.0 / bw
    return inv, 0.5 * det


@njit(cache=True)
def deformation_gradient(
    x0: np.ndarray, x1: np.ndarray, x2: np.ndarray, inv: np.ndarray
) -> np.ndarray:
    """``F = D E^-1`` (3 x 2, dimensionless): the current edges ``D = [x1 - x0, x2 - x0]``
    (m) times the inverse rest edge matrix of :func:`rest_frame`."""
    d = np.empty((3, 2))
    for i in range(3):
        d[i, 0] = x1[i] - x0[i]
        d[i, 1] = x2[i] - x0[i]
    return d @ inv


@njit(cache=True)
def principal_stretches(f: np.ndarray) -> tuple[float, float]:
    """The principal in-plane stretches ``lambda_1 >= lambda_2`` of the deformation
    gradient ``f`` (3 x 2): the square roots of the eigenvalues of ``C = F^T F``."""
    c = f.T @ f
    tr = c[0, 0] + c[1, 1]
    det = c[0, 0] * c[1, 1] - c[0, 1] * c[1, 0]
    disc = math.sqrt(max(0.25 * tr * tr - det, 0.0))
    big = 0.5 * tr + disc
    small = max(det / big, 0.0) if big > 0.0 else 0.0  # the stabler of the two roots
    return math.sqrt(big), math.sqrt(small)


@njit(cache=True)
def stretch_invariant(l1: float, l2: float) -> float:
    """``I = lambda_1^2 + lambda_2^2 + 1/(lambda_1 lambda_2)^2 - 3`` (dimensionless, >= 0):
    the neo-Hookean membrane's invariant, 0 at rest."""
    return l1 * l1 + l2 * l2 + 1.0 / (l1 * l1 * l2 * l2) - 3.0


@njit(cache=True)
def path_invariant(lam: float, beta: float) -> float:
    """The invariant ``I`` on the slab's path: ``lambda_1 = lam``, ``lambda_2 = alpha(lam)
    lam`` (eq 12, ``beta = sigma_z / sigma_theta``)."""
    return stretch_invariant(lam, depth_ratio_alpha(lam, beta) * lam)


@njit(cache=True)
def path_slope(lam: float, beta: float) -> float:
    """``dI/dlambda`` along the slab's path (:func:`path_invariant`), analytic:
    ``I = lam^2 + a lam^2 + 1/(a lam^4) - 3`` with ``a = alpha^2 = (beta + s) / 2``,
    ``s = sqrt(beta^2 - 4 (beta - 1) / lam^6)``, so ``da/dlam = 6 (beta - 1) / (s lam^7)``."""
    l2 = lam * lam
    l4 = l2 * l2
    sq = math.sqrt(beta * beta - 4.0 * (beta - 1.0) / (l4 * l2))
    a = 0.5 * (beta + sq)
    da = 6.0 * (beta - 1.0) / (sq * l4 * l2 * lam)
    return 2.0 * lam + da * l2 + 2.0 * a * lam - da / (a * a * l4) - 4.0 / (a * l4 * lam)


@njit(cache=True)
def path_stretch(inv_i: float, beta: float) -> float:
    """``Lambda(I)``: the stretch >= 1 at which the slab's path reaches the invariant
    ``inv_i`` (the inverse of :func:`path_invariant`, which rises from 0 at 1), to
    round-off: Newton's method on ``I_path(lam) = inv_i`` with the analytic slope
    (:func:`path_slope`), kept inside a bracket that bisection narrows whenever a Newton
    step would leave it (six to ten evaluations instead of bisection's sixty); 1 for
    ``I <= 0``."""
    if inv_i <= 0.0:
        return 1.0
    hi = 1.0 + math.sqrt(inv_i)  # small strains: I ~ k (lam - 1)^2 with k >= 1
    while path_invariant(hi, beta) < inv_i:
        hi = 1.0 + 2.0 * (hi - 1.0)
    lo = 1.0
    lam = hi
    for _ in range(100):
        f = path_invariant(lam, beta) - inv_i
        if f > 0.0:
            hi = lam
        else:
            lo = lam
        if f == 0.0 or hi - lo <= 4e-16 * hi:
            break
        step = f / path_slope(lam, beta)
        nxt = lam - step
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
        if nxt == lam:
            break
        lam = nxt
    return lam


@njit(cache=True)
def membrane_modulus(inv_i: float, g: float, a: float, b: float, beta: float) -> float:
    """``Phi'(I) = G(Lambda(I))`` (Pa): eq (14)'s shear modulus at the slab-path stretch of
    the invariant; ``G`` itself for ``B = 0``."""
    if b == 0.0:
        return g
    return yield_shear_modulus(path_stretch(inv_i, beta), g, a, b)


@njit(cache=True)
def membrane_energy(inv_i: float, g: float, t0: float, a: float, b: float, beta: float) -> float:
    """``W = (t0 / 2) Phi(I)`` in J/m^2 per rest area: ``Phi(I) = int_0^I G(Lambda(s)) ds``,
    integrated along the path (``s = I_path(lam)``) by 16-point Gauss-Legendre between
    1 and ``Lambda(I)``; ``(G t0 / 2) I`` for ``B = 0``."""
    if b == 0.0 or inv_i <= 0.0:
        return 0.5 * t0 * g * max(inv_i, 0.0)
    top = path_stretch(inv_i, beta)
    half = 0.5 * (top - 1.0)
    total = 0.0
    for k in range(_GL_X.shape[0]):
        lam = 1.0 + half * (_GL_X[k] + 1.0)
        total += _GL_W[k] * yield_shear_modulus(lam, g, a, b) * path_slope(lam, beta)
    return 0.5 * t0 * half * total


@njit(inline="always", cache=True)
def membrane_forces(pos, n0, n1, n2, i00, i01, i11, area0, g, t0, a, b, beta):
    """The membrane forces ``-A0 dW/dx`` (N) on the nodes ``n1`` and ``n2`` of the
    triangle ``(n0, n1, n2)`` of ``pos`` (m, 3D; ``n0`` takes minus their sum), and its
    principal stretches: ``(f1x, f1y, f1z, f2x, f2y, f2z, lambda_1, lambda_2)``.
    ``i00, i01, i11`` are the inverse rest edge matrix ``E^-1`` of :func:`rest_frame`
    (``i10 = 0``), ``area0`` its rest area (m^2). With ``F = D E^-1``, ``C = F^T F``,
    ``S = dW/dC = (t0 / 2) Phi'(I) (1 - C^-1 / det C)`` and ``P = 2 F S``, the node
    forces are ``-A0 P E^-T``. Scalar arithmetic, no arrays: the engine's shell pass
    calls it for every triangle each step."""
    ax, ay, az, bx, by, bz = _gradient_columns(pos, n0, n1, n2, i00, i01, i11)
    c00 = ax * ax + ay * ay + az * az
    c01 = ax * bx + ay * by + az * bz
    c11 = bx * bx + by * by + bz * bz
    det = c00 * c11 - c01 * c01
    inv_i = c00 + c11 + 1.0 / det - 3.0
    phi1 = membrane_modulus(inv_i, g, a, b, beta)
    k = 1.0 / (det * det)  # C^-1 / det C = adj(C) / det^2
    h = t0 * phi1  # 2 x (t0 / 2) Phi'
    s00 = h * (1.0 - c11 * k)
    s11 = h * (1.0 - c00 * k)
    s01 = h * (c01 * k)
    # P = 2 F S (the 2 is in h); grad = P E^-T: column 0 = P0 i00 + P1 i01, column 1 = P1 i11
    p0x, p0y, p0z = ax * s00 + bx * s01, ay * s00 + by * s01, az * s00 + bz * s01
    p1x, p1y, p1z = ax * s01 + bx * s11, ay * s01 + by * s11, az * s01 + bz * s11
    f1x = -area0 * (p0x * i00 + p1x * i01)
    f1y = -area0 * (p0y * i00 + p1y * i01)
    f1z = -area0 * (p0z * i00 + p1z * i01)
    f2x = -area0 * p1x * i11
    f2y = -area0 * p1y * i11
    f2z = -area0 * p1z * i11
    l1, l2 = _principal(c00, c11, det)
    return f1x, f1y, f1z, f2x, f2y, f2z, l1, l2


@njit(inline="always", cache=True)
def _gradient_columns(pos, n0, n1, n2, i00, i01, i11):
    """The columns of a triangle's in-plane deformation gradient ``F = D E^-1`` (3 x 2):
    ``F0 = d1 i00``, ``F1 = d1 i01 + d2 i11`` with ``d_k = x_k - x_0``."""
    d1x = pos[n1, 0] - pos[n0, 0]
    d1y = pos[n1, 1] - pos[n0, 1]
    d1z = pos[n1, 2] - pos[n0, 2]
    d2x = pos[n2, 0] - pos[n0, 0]
    d2y = pos[n2, 1] - pos[n0, 1]
    d2z = pos[n2, 2] - pos[n0, 2]
    ax, ay, az = d1x * i00, d1y * i00, d1z * i00
    bx, by, bz = d1x * i01 + d2x * i11, d1y * i01 + d2y * i11, d1z * i01 + d2z * i11
    return ax, ay, az, bx, by, bz


@njit(inline="always", cache=True)
def _principal(c00, c11, det):
    """``lambda_1 >= lambda_2``: the square roots of the eigenvalues of ``C`` (its
    diagonal and determinant)."""
    tr = c00 + c11
    disc = math.sqrt(max(0.25 * tr * tr - det, 0.0))
    big = 0.5 * tr + disc
    small = max(det / big, 0.0) if big > 0.0 else 0.0
    return math.sqrt(big), math.sqrt(small)


@njit(inline="always", cache=True)
def triangle_stretches(pos, n0, n1, n2, i00, i01, i11):
    """The principal stretches ``lambda_1 >= lambda_2`` of the triangle ``(n0, n1, n2)``
    of ``pos`` (m, 3D) against its rest frame ``E^-1`` (:func:`rest_frame`): those of
    :func:`membrane_forces`, without its forces (for the failure test)."""
    ax, ay, az, bx, by, bz = _gradient_columns(pos, n0, n1, n2, i00, i01, i11)
    c00 = ax * ax + ay * ay + az * az
    c01 = ax * bx + ay * by + az * bz
    c11 = bx * bx + by * by + bz * bz
    return _principal(c00, c11, c00 * c11 - c01 * c01)


@njit(cache=True)
def triangle_forces(
    x0: np.ndarray,
    x1: np.ndarray,
    x2: np.ndarray,
    inv: np.ndarray,
    area0: float,
    g: float,
    t0: float,
    a: float,
    b: float,
    beta: float,
) -> np.ndarray:
    """The membrane forces on a triangle's three nodes (3 x 3, N, one row per node),
    ``-A0 dW/dx`` (:func:`membrane_forces`, for three positions)."""
    pos = np.empty((3, 3))
    pos[0] = x0
    pos[1] = x1
    pos[2] = x2
    f = membrane_forces(pos, 0, 1, 2, inv[0, 0], inv[0, 1], inv[1, 1], area0, g, t0, a, b, beta)
    out = np.empty((3, 3))
    for i in range(3):
        out[1, i] = f[i]
        out[2, i] = f[3 + i]
        out[0, i] = -(f[i] + f[3 + i])
    return out


NODE_STIFFNESS = 8.0 * math.sqrt(3.0)  # of a node in its six triangles, in units of G t0


def node_stiffness(g: float, t0: float) -> float:
    """The in-plane stiffness of a shell node (N/m), for the time step's spring limit:
    ``8 sqrt(3) G t0``. At small strain the membrane energy is ``2 G t0 (e1^2 + e2^2 +
    e1 e2)``, a sheet of Lame moduli ``mu = G t0``, ``lambda = 2 G t0``; a node moved in
    its six equilateral triangles meets ``(lambda + 2 mu) sum A |grad N|^2 = 4 G t0 x 6 /
    sqrt(3)``. 1,400 N/m for Table 1's wall (``G t0`` = 100.8 N/m)."""
    return NODE_STIFFNESS * g * t0


@njit(cache=True)
def principal_tensions(
    l1: float, l2: float, g: float, t0: float, a: float, b: float, beta: float
) -> tuple[float, float]:
    """The wall's Cauchy tensions along the two principal directions (N/m, force per
    current length): ``T_1 = (1/lambda_2) dW/dlambda_1 = Phi'(I) t0 (lambda_1 -
    1/(lambda_1^3 lambda_2^2)) / lambda_2`` and its mirror. Equibiaxially ``T = Phi' t0
    (1 - lambda^-6)``, so a free sphere of rest radius ``R0`` holds ``P = 2 T / (lambda
    R0)`` (Laplace), the neo-Hookean balloon's ``(2 G t0 / R0)(1/lambda - 1/lambda^7)``."""
    phi1 = membrane_modulus(stretch_invariant(l1, l2), g, a, b, beta)
    t1 = phi1 * t0 * (l1 - 1.0 / (l1 * l1 * l1 * l2 * l2)) / l2
    t2 = phi1 * t0 * (l2 - 1.0 / (l2 * l2 * l2 * l1 * l1)) / l1
    return t1, t2


@njit(cache=True)
def sphere_turgor(
    lam: float, r0: float, g: float, t0: float, a: float, b: float, beta: float
) -> float:
    """The turgor (Pa) a free spherical cell of rest radius ``r0`` (m) holds with its wall
    stretched equibiaxially by ``lam``: Laplace, ``P = 2 T / (lam r0)`` with ``T`` of
    :func:`principal_tensions`. Uni-phasic, the neo-Hookean balloon ``(2 G t0 / r0)
    (1/lam - 1/lam^7)``, whose limit point is at ``lam = 7^(1/6)``."""
    return 2.0 * principal_tensions(lam, lam, g, t0, a, b, beta)[0] / (lam * r0)


def sphere_limit_point(
    r0: float, g: float, t0: float, a: float, b: float, beta: float, top: float = 3.0
) -> tuple[float, float] | None:
    """(turgor in Pa, stretch) at the peak of :func:`sphere_turgor` over stretch 1 to
    ``top``: the most a free spherical cell's wall can hold (past it the shell stretches
    on under a falling pressure, the balloon's limit point; ``7^(1/6)`` = 1.383
    uni-phasic), or None where the turgor still rises at ``top`` (a stiffening law). A
    scan of 2,000 stretches refined by golden-section search."""
    n = 2000
    lams = 1.0 + (top - 1.0) * np.arange(1, n + 1) / n
    p = np.array([sphere_turgor(x, r0, g, t0, a, b, beta) for x in lams])
    k = int(np.argmax(p))
    if k == n - 1:
        return None
    lo, hi = lams[max(k - 1, 0)], lams[k + 1]
    for _ in range(60):
        m1, m2 = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
        if sphere_turgor(m1, r0, g, t0, a, b, beta) < sphere_turgor(m2, r0, g, t0, a, b, beta):
            lo = m1
        else:
            hi = m2
    at = 0.5 * (lo + hi)
    return float(sphere_turgor(at, r0, g, t0, a, b, beta)), float(at)


def sphere_stretch(
    turgor: float, r0: float, g: float, t0: float, a: float, b: float, beta: float
) -> float:
    """The equibiaxial stretch at which a free spherical cell of rest radius ``r0`` (m)
    holds ``turgor`` (Pa): the root of :func:`sphere_turgor` below its limit point.
    ValueError if the wall cannot hold it."""
    from scipy.optimize import brentq

    if turgor <= 0.0:
        return 1.0
    peak = sphere_limit_point(r0, g, t0, a, b, beta)
    top = peak[1] if peak else 3.0
    if peak is not None and turgor > peak[0]:
        raise ValueError(
            f"a {r0 * 2e6:g} um sphere's wall holds at most {peak[0]:.4g} Pa, not {turgor:g}"
        )
    return float(
        brentq(lambda x: sphere_turgor(x, r0, g, t0, a, b, beta) - turgor, 1.0, top, xtol=1e-14)
    )
