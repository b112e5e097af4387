"""The finite-difference cavity reference against Ghia, Ghia & Shin (1982), Re = 100."""

import numpy as np
import pytest

from turgor.experiments.cavity_fd import solve_cavity


def test_re100_matches_ghia_centreline_extrema():
    # Ghia et al. (1982), Table I/II, Re = 100: u_min = -0.21090 at y = 0.4531;
    # v_max = 0.17527 at x = 0.2344, v_min = -0.24533 at x = 0.8047
    x, u, v = solve_cavity(100.0, n=65)
    assert u.min() == pytest.approx(-0.21090, rel=0.03)
    assert x[np.argmin(u)] == pytest.approx(0.4531, abs=0.03)
    assert v.max() == pytest.approx(0.17527, rel=0.03)
    assert v.min() == pytest.approx(-0.24533, rel=0.03)
    assert x[np.argmax(v)] == pytest.approx(0.2344, abs=0.03)


def test_stokes_limit_is_symmetric():
    """At Re = 1 the flow is nearly Stokes: the horizontal-centreline v profile is
    antisymmetric about x = 1/2."""
    x, u, v = solve_cavity(1.0, n=41)
    assert np.abs(v + v[::-1]).max() < 0.02 * np.abs(v).max()
    assert u[-1] == 1.0 and u[0] == 0.0
