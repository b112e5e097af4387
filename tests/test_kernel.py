"""Cubic spline kernel, eq (2) as corrected: moments and continuity."""

import math

import numpy as np
import pytest
from scipy import integrate

from turgor.physics.kernel import kernel_dwdr, kernel_w

S = 5e-6


def test_normalised_over_the_plane():
    val, _ = integrate.quad(lambda r: 2 * math.pi * r * kernel_w(r, S), 0, 2 * S, points=[S])
    assert val == pytest.approx(1.0, abs=1e-10)


def test_discrete_moments_on_a_lattice():
    """Zeroth moment sum_j V_j W_ij ~ 1 and first moment sum_j V_j (x_j - x_i) W_ij = 0
    for a particle inside a square lattice of spacing dx = s / 1.1."""
    dx = S / 1.1
    g = np.arange(-6, 7) * dx
    xx, yy = np.meshgrid(g, g)
    pts = np.column_stack([xx.ravel(), yy.ravel()])
    r = np.hypot(pts[:, 0], pts[:, 1])
    w = np.array([kernel_w(v, S) for v in r])
    assert np.sum(w) * dx * dx == pytest.approx(1.0, abs=5e-3)
    assert np.abs(pts.T @ w * dx * dx).max() < 1e-20


@pytest.mark.parametrize("q", [1.0, 2.0])
def test_continuous_at_branch_points(q):
    eps = 1e-9
    for f in (kernel_w, kernel_dwdr):
        lo, hi = f((q - eps) * S, S), f((q + eps) * S, S)
        scale = abs(f(0.5 * S, S))
        assert abs(lo - hi) < 1e-6 * scale


def test_inner_branch_value_at_q1():
    # 15/(7 pi s^2) * (2/3 - 1 + 1/2) = 15/(7 pi s^2) / 6: the corrected q^3/2 branch
    assert kernel_w(S, S) == pytest.approx(15 / (7 * math.pi * S * S) / 6, rel=1e-12)


def test_zero_beyond_support():
    assert kernel_w(2.0001 * S, S) == 0.0
    assert kernel_dwdr(2.0001 * S, S) == 0.0


@pytest.mark.parametrize("q", [0.1, 0.5, 0.9, 1.3, 1.7, 1.95])
def test_derivative_matches_finite_difference(q):
    h = 1e-6 * S
    fd = (kernel_w(q * S + h, S) - kernel_w(q * S - h, S)) / (2 * h)
    assert kernel_dwdr(q * S, S) == pytest.approx(fd, rel=1e-6)
    assert kernel_dwdr(q * S, S) < 0
