"""Reference solution of the lid-driven cavity: stream function - vorticity, finite
differences on a uniform grid (unit box, lid speed 1 at y = 1, no-slip walls).

    d(omega)/dt + u d(omega)/dx + v d(omega)/dy = (1/Re) lap(omega),  lap(psi) = -omega,
    u = d(psi)/dy, v = -d(psi)/dx

Second-order central differences, explicit time marching to steady state, Poisson by
successive over-relaxation, wall vorticity by Thom's formula. Checked against Ghia,
Ghia & Shin (1982) at Re = 100 in the tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _sor(psi, omega, h, omega_sor, tol, max_iter):
    n = psi.shape[0]
    for _ in range(max_iter):
        err = 0.0
        for i in range(1, n - 1):
            for j in range(1, n - 1):
                new = 0.25 * (
                    psi[i + 1, j]
                    + psi[i - 1, j]
                    + psi[i, j + 1]
                    + psi[i, j - 1]
                    + h * h * omega[i, j]
                )
                d = new - psi[i, j]
                psi[i, j] += omega_sor * d
                err = max(err, abs(d))
        if err < tol:
            break


@njit(cache=True)
def _march(n, re, t_end, tol_steady):
    h = 1.0 / (n - 1)
    psi = np.zeros((n, n))  # psi[i, j]: x = i h, y = j h
    om = np.zeros((n, n))
    dt = min(0.2 * h * h * re, 0.5 * h)
    w_opt = 2.0 / (1.0 + np.sin(np.pi * h))  # optimal SOR factor for the square grid
    t = 0.0
    rel = 1.0
    while t < t_end:
        # wall vorticity (Thom): lid at j = n-1 moves with u = 1
        for i in range(n):
            om[i, 0] = -2.0 * psi[i, 1] / (h * h)
            om[i, n - 1] = -2.0 * psi[i, n - 2] / (h * h) - 2.0 / h
        for j in range(n):
            om[0, j] = -2.0 * psi[1, j] / (h * h)
            om[n - 1, j] = -2.0 * psi[n - 2, j] / (h * h)
        new = om.copy()
        for i in range(1, n - 1):
            for j in range(1, n - 1):
                u = (psi[i, j + 1] - psi[i, j - 1]) / (2 * h)
                v = -(psi[i + 1, j] - psi[i - 1, j]) / (2 * h)
                adv = u * (om[i + 1, j] - om[i - 1, j]) / (2 * h) + v * (
                    om[i, j + 1] - om[i, j - 1]
                ) / (2 * h)
                lap = (om[i + 1, j] + om[i - 1, j] + om[i, j + 1] + om[i, j - 1] - 4 * om[i, j]) / (
                    h * h
                )
                new[i, j] = om[i, j] + dt * (lap / re - adv)
        change = np.abs(new - om)[1:-1, 1:-1].max()
        scale = np.abs(new[1:-1, 1:-1]).max() + 1e-30
        om = new
        _sor(psi, om, h, w_opt, 1e-10, 10000)
        t += dt
        rel = change / scale / dt
        if rel < tol_steady:
            break
    return psi, om, t, rel


def solve_cavity(re: float, n: int = 65, t_end: float = 60.0, tol_steady: float = 1e-5):
    """Steady lid-driven cavity at Reynolds number ``re`` on an ``n`` x ``n`` grid.

    Returns ``(x, u_vertical, v_horizontal)``: grid coordinates (box size units), the
    horizontal velocity along the vertical centreline (x = 1/2, as a function of y = x)
    and the vertical velocity along the horizontal centreline (y = 1/2), in lid-speed
    units; ``n`` must be odd so the centrelines lie on grid lines.
    """
    if n % 2 == 0:
        raise ValueError("n must be odd")
    psi, _, _, _ = _march(n, float(re), t_end, tol_steady)
    h = 1.0 / (n - 1)
    c = n // 2
    u = np.empty(n)
    v = np.empty(n)
    u[1:-1] = (psi[c, 2:] - psi[c, :-2]) / (2 * h)
    u[0], u[-1] = 0.0, 1.0
    v[1:-1] = -(psi[2:, c] - psi[:-2, c]) / (2 * h)
    v[0] = v[-1] = 0.0
    return np.linspace(0.0, 1.0, n), u, v
