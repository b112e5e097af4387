"""The 3D cell's wall law (physics/membrane.py) and kernel against their formulas,
written out independently here (docs/model.md 9)."""

import math

import numpy as np
import pytest

from turgor.physics.kernel import kernel_dwdr3, kernel_w3
from turgor.physics.membrane import (
    deformation_gradient,
    membrane_energy,
    membrane_modulus,
    path_invariant,
    path_stretch,
    principal_stretches,
    principal_tensions,
    rest_frame,
    stretch_invariant,
    triangle_forces,
)
from turgor.physics.wall import depth_ratio_alpha, wall_tension

E, T0, Z0 = 2400e6, 126e-9, 100e-6
G = E / 3
WALLS = [(15.0, 0.9), (0.0, 0.0), (40.0, 0.5)]  # (A, B) of eq 14


def rotation(seed=0):
    """A random rotation of 3D space (QR of a Gaussian matrix, det +1)."""
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    return q if np.linalg.det(q) > 0 else -q


def stretched(l1, l2, seed=0, size=4e-6):
    """A rest triangle (in 3D, rotated) and the same triangle stretched by ``l1`` and
    ``l2`` along two perpendicular directions of its plane, then moved and rotated."""
    rng = np.random.default_rng(seed)
    rest = np.array([[0.0, 0.0], [1.0, 0.2], [0.3, 0.9]]) * size
    rest = rest + rng.normal(scale=0.05 * size, size=rest.shape)
    theta = rng.uniform(0, np.pi)
    u = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    stretch = u @ np.diag([l1, l2]) @ u.T  # principal stretches l1, l2 at angle theta
    flat = np.column_stack([rest, np.zeros(3)])
    now = np.column_stack([rest @ stretch.T, np.zeros(3)])
    r1, r2 = rotation(seed), rotation(seed + 1)
    return flat @ r1.T, now @ r2.T + rng.normal(size=3) * 1e-5


def test_the_3d_kernel_is_normalised_over_space_and_its_derivative_is_its_slope():
    s = 5e-6
    r = np.linspace(0, 2 * s, 200_001)
    w = np.array([kernel_w3(x, s) for x in r])
    assert np.trapezoid(w * 4 * np.pi * r**2, r) == pytest.approx(1.0, rel=1e-8)
    for x in (0.3 * s, 0.99 * s, 1.01 * s, 1.7 * s):
        h = 1e-6 * s
        slope = (kernel_w3(x + h, s) - kernel_w3(x - h, s)) / (2 * h)
        assert kernel_dwdr3(x, s) == pytest.approx(slope, rel=1e-6)
    assert kernel_w3(2 * s, s) == 0.0 and kernel_dwdr3(2.5 * s, s) == 0.0


@pytest.mark.parametrize("l1, l2", [(1.0, 1.0), (1.1, 1.0), (1.3, 0.9), (1.05, 1.02)])
def test_principal_stretches_from_the_deformation_gradient(l1, l2):
    rest, now = stretched(l1, l2)
    inv, area = rest_frame(*rest)
    assert area == pytest.approx(
        0.5 * np.linalg.norm(np.cross(rest[1] - rest[0], rest[2] - rest[0]))
    )
    f = deformation_gradient(*now, inv)
    assert principal_stretches(f) == pytest.approx((max(l1, l2), min(l1, l2)), rel=1e-10)
    assert stretch_invariant(l1, l2) == pytest.approx(l1**2 + l2**2 + 1 / (l1 * l2) ** 2 - 3)


@pytest.mark.parametrize("ab", WALLS)
@pytest.mark.parametrize("l1, l2", [(1.02, 1.0), (1.1, 1.04), (1.3, 0.95), (1.0, 1.0)])
def test_the_forces_are_minus_the_gradient_of_the_energy(ab, l1, l2):
    """Central differences of ``A0 W`` against every node coordinate; the forces sum to
    zero and carry no torque (a rigid motion costs nothing)."""
    a, b = ab
    rest, now = stretched(l1, l2, seed=3)
    inv, area = rest_frame(*rest)

    def energy(x):
        l_1, l_2 = principal_stretches(deformation_gradient(*x, inv))
        return area * membrane_energy(stretch_invariant(l_1, l_2), G, T0, a, b, 0.5)

    f = triangle_forces(*now, inv, area, G, T0, a, b, 0.5)
    h = 1e-7 * 4e-6
    scale = max(np.abs(f).max(), 1e-3 * G * T0 * 4e-6)  # N: at rest, a 0.1 % strain's
    for node in range(3):
        for axis in range(3):
            up, down = now.copy(), now.copy()
            up[node, axis] += h
            down[node, axis] -= h
            grad = (energy(up) - energy(down)) / (2 * h)
            assert f[node, axis] == pytest.approx(-grad, abs=2e-6 * scale)
    assert np.abs(f.sum(axis=0)).max() <= 1e-9 * scale
    torque = sum(np.cross(now[k] - now[0], f[k]) for k in range(3))
    assert np.abs(torque).max() <= 1e-9 * scale * 4e-6


@pytest.mark.parametrize("ab", WALLS)
@pytest.mark.parametrize("beta", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("lam", [1.0, 1.01, 1.054, 1.1, 1.2, 1.5])
def test_on_the_slabs_path_the_membrane_carries_eq15s_tension(ab, beta, lam):
    """Stretched along eq 12's path (lambda_2 = alpha lambda_1), the membrane's tension
    per rest length, dW/dlambda_1 of its energy, is eq 15's per unit depth."""
    a, b = ab

    def w(l1):
        return membrane_energy(
            stretch_invariant(l1, depth_ratio_alpha(lam, beta) * lam), G, T0, a, b, beta
        )

    h = 1e-6
    tension = (w(lam + h) - w(lam - h)) / (2 * h)  # lambda_2 held at its path value
    eq15 = wall_tension(lam, G, Z0, T0, beta, a, b) / Z0
    assert tension == pytest.approx(eq15, rel=1e-6, abs=1e-9 * G * T0)


@pytest.mark.parametrize("beta", [0.0, 0.5, 1.0])
def test_the_path_invariant_rises_from_rest_and_is_inverted(beta):
    lams = np.linspace(1.0, 2.0, 501)
    inv = np.array([path_invariant(x, beta) for x in lams])
    assert inv[0] == pytest.approx(0.0, abs=1e-14) and np.all(np.diff(inv) > 0)
    for x in (1.0005, 1.02, 1.3, 1.9):
        assert path_stretch(path_invariant(x, beta), beta) == pytest.approx(x, rel=1e-12)
    assert path_stretch(0.0, beta) == 1.0
    # the modulus: eq 14's at that stretch; G itself for the uni-phasic wall
    assert membrane_modulus(path_invariant(1.1, beta), G, 15.0, 0.9, beta) == pytest.approx(
        G * (1 - 2 * 0.9 / math.pi * math.atan(15.0 * 0.1)), rel=1e-10
    )
    assert membrane_modulus(0.3, G, 15.0, 0.0, beta) == G


@pytest.mark.parametrize("lam", [1.0, 1.007, 1.1, 1.383, 2.0])
def test_an_equibiaxial_membrane_is_the_neo_hookean_balloon(lam):
    """Uni-phasic, equibiaxial: T = G t0 (1 - lambda^-6), so Laplace on a sphere of rest
    radius R0 gives P = (2 G t0 / R0)(1/lambda - 1/lambda^7), the balloon's law."""
    r0 = 50e-6
    t1, t2 = principal_tensions(lam, lam, G, T0, 0.0, 0.0, 0.5)
    assert t1 == pytest.approx(t2) and t1 == pytest.approx(G * T0 * (1 - lam**-6), abs=1e-12)
    p = 2 * t1 / (lam * r0)
    assert p == pytest.approx(2 * G * T0 / r0 * (1 / lam - 1 / lam**7), abs=1e-6)


def test_an_undamped_ringing_shell_keeps_its_energy():
    """An octahedral shell of eight membrane triangles, its nodes pulled out and let go,
    rings under velocity Verlet: kinetic plus strain energy stays within 1e-3 of its
    start over tens of periods, and the error falls as dt^2 (the integrator's, not a
    drift: the forces derive from the energy)."""
    nodes = (
        np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
        * 20e-6
    )
    tris = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    frames = [rest_frame(*nodes[list(t)]) for t in tris]
    a, b, beta = 15.0, 0.9, 0.5
    mass = 1e-13  # kg a node

    def forces(x):
        f = np.zeros_like(x)
        for t, (inv, area) in zip(tris, frames, strict=True):
            f[list(t)] += triangle_forces(*x[list(t)], inv, area, G, T0, a, b, beta)
        return f

    def energy(x, v):
        w = 0.0
        for t, (inv, area) in zip(tris, frames, strict=True):
            l1, l2 = principal_stretches(deformation_gradient(*x[list(t)], inv))
            w += area * membrane_energy(stretch_invariant(l1, l2), G, T0, a, b, beta)
        return w + 0.5 * mass * (v**2).sum()

    def ring(dt, steps):
        x = nodes * 1.08 + np.random.default_rng(0).normal(scale=0.5e-6, size=nodes.shape)
        v = np.zeros_like(x)
        e0, f, worst = energy(x, v), forces(x), 0.0
        for _ in range(steps):
            v += 0.5 * dt * f / mass
            x += dt * v
            f = forces(x)
            v += 0.5 * dt * f / mass
            worst = max(worst, abs(energy(x, v) / e0 - 1))
        return worst, 0.5 * mass * (v**2).sum() / e0

    dt = 0.02 * math.sqrt(mass / (G * T0))  # the membrane's stiffness scale G t0, N/m
    coarse, moving = ring(dt, 1500)
    fine, _ = ring(dt / 2, 3000)
    assert moving > 0.01  # it rings: a share of the energy is kinetic at the end
    assert coarse < 1e-3 and fine < coarse / 3  # second order in dt


def test_a_free_sphere_of_the_table_1_wall_and_its_limit_point():
    """MODEL.md 10's anchors for a free 50 um sphere: uni-phasic, the balloon's limit
    2.50 MPa at 7^(1/6) = 1.383; bi-phasic (A 15, B 0.9), 150 kPa at stretch 1.007. This
    law's limit point, 513 kPa at 1.111, lies below MODEL.md's 698 kPa at 1.10, which
    applies eq 14 at the equibiaxial stretch: here eq 14 acts at the slab-path stretch of
    the same invariant, further along (the price of eq 15 exactly on the slab's path)."""
    from turgor.physics.membrane import sphere_turgor

    lams = np.linspace(1.0, 1.6, 60_001)
    uni = np.array([sphere_turgor(x, 50e-6, G, T0, 0.0, 0.0, 0.5) for x in lams])
    assert uni.max() == pytest.approx(2.50e6, rel=1e-3)
    assert lams[uni.argmax()] == pytest.approx(7 ** (1 / 6), abs=1e-4)
    bi = np.array([sphere_turgor(x, 50e-6, G, T0, 15.0, 0.9, 0.5) for x in lams])
    k = int(bi.argmax())
    assert np.interp(150e3, bi[:k], lams[:k]) == pytest.approx(1.007, abs=5e-4)
    assert bi[k] == pytest.approx(513e3, rel=0.01) and lams[k] == pytest.approx(1.111, abs=2e-3)


def test_the_face_guard_is_the_gradient_of_its_energy_and_closes_a_stretched_face():
    """A triangle stretched until its nodes stand 0.8 r0 from its centre (the guard half
    on): the forces are minus the gradient of its energy, sum to zero and carry no
    torque; an unstretched triangle has none; and along the face's normal through the
    centroid the guard repels fluid where the nodes' own reach no longer does."""
    from turgor.physics.contact import face_guard, face_spread, face_weight, lj_force_over_r

    r0, f0 = 3.5e-6, 3.06e-8
    side = 0.8 * r0 * math.sqrt(3)  # equilateral: nodes at side / sqrt(3) from the centre
    tri = np.array([[0, 0, 0], [side, 0, 0], [side / 2, side * math.sqrt(3) / 2, 0]])
    tri = tri @ rotation(5).T
    c = tri.mean(axis=0)
    assert face_spread(*tri) == pytest.approx(0.8 * r0)
    assert face_weight(0.8 * r0, r0)[0] == pytest.approx(0.5)
    normal = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    normal /= np.linalg.norm(normal)
    xf = c + 0.3 * r0 * normal + np.array([0.05, -0.02, 0.03]) * r0

    def energy(x):
        return face_guard(x[0], x[1], x[2], x[3], r0, f0)[0]

    pts = np.vstack([xf, tri])
    u, f = face_guard(xf, *tri, r0, f0)
    assert u > 0 and np.abs(f.sum(axis=0)).max() <= 1e-12 * np.abs(f).max()
    torque = sum(np.cross(pts[k] - c, f[k]) for k in range(4))
    assert np.abs(torque).max() <= 1e-12 * np.abs(f).max() * r0
    h = 1e-6 * r0
    for k in range(4):
        for axis in range(3):
            up, down = pts.copy(), pts.copy()
            up[k, axis] += h
            down[k, axis] -= h
            grad = (energy(up) - energy(down)) / (2 * h)
            assert f[k, axis] == pytest.approx(-grad, rel=1e-5, abs=1e-9 * np.abs(f).max())
    small = tri * 0.5 + c * 0.5  # nodes 0.4 r0 from the centre: no guard
    assert face_guard(xf, *small, r0, f0)[0] == 0.0
    # nodes 0.95 r0 from the centre hold fluid off the face's normal only to
    # sqrt(r0^2 - rho^2) = 0.31 r0: a particle 0.4 r0 out is out of every node's reach,
    # the (full) guard's 0.5 r0 still pushes it back off the face
    wide = (tri - c) * (0.95 / 0.8) + c
    on_normal = c + 0.4 * r0 * normal
    assert all(np.linalg.norm(on_normal - x) > r0 for x in wide)  # no node repels it
    _, f_wide = face_guard(on_normal, *wide, r0, f0)
    assert f_wide[0] @ normal > 0 and lj_force_over_r(0.4 * r0, f0 / 4, r0 / 2) > 0


def test_the_3d_failure_laws():
    from turgor.physics.failure import lamella_critical_force, triangle_ruptures

    assert triangle_ruptures(1.0501 * 1.007, 1.007, 1.05)
    assert not triangle_ruptures(1.0499 * 1.007, 1.007, 1.05)
    assert lamella_critical_force(2.5e-10) == pytest.approx(1e-4)  # the slab's F_c
    assert lamella_critical_force(13.9e-12) == pytest.approx(5.56e-6, rel=1e-3)  # a 4 um node


def test_the_membrane_press_reference_balances_at_the_equator():
    """The reference of the sphere pressed between plates at constant volume (the sap
    incompressible; experiments/membrane_press.py, Feng & Yang's membrane equations):
    the plate force from the contact, P pi rho_c^2, is the upper half's vertical
    balance across the equator, which the solution does not impose; the force and the
    turgor grow with the strain, the volume holds; the bi-phasic wall gives way sooner."""
    from turgor.experiments.membrane_press import Wall, press_curve

    strains = [0.1, 0.3]
    uni = press_curve(50e-6, Wall(G, T0, 0.0, 0.0), 150e3, strains)
    bi = press_curve(50e-6, Wall(G, T0, 15.0, 0.9), 150e3, strains)
    for s in (*uni, *bi):
        assert s.force == pytest.approx(s.equator_force(), rel=1e-6)
    for curve in (uni, bi):
        a0 = curve[0].h / 0.9  # the turgid radius
        assert all(s.volume == pytest.approx(4 / 3 * math.pi * a0**3, rel=1e-6) for s in curve)
        assert 150e3 < curve[0].pressure < curve[1].pressure
        assert curve[0].force < curve[1].force
    assert bi[-1].force < uni[-1].force


def test_the_membrane_press_reference_with_a_compressible_sap():
    """With the sap's eq 4 (kappa 10 MPa) the pressed cell keeps its sap's mass: its
    volume at each strain is the turgid one times ``sap_volume_ratio`` at its turgor, to
    the collocation's tolerance; it still balances at the equator, and the softer sap
    gives a lower force than the incompressible one (the turgor rises less)."""
    from turgor.experiments.membrane_press import Wall, press_curve, sap_volume_ratio

    assert sap_volume_ratio(150e3, 150e3, 10e6) == 1.0
    assert sap_volume_ratio(0.0, 1e6, 10e6) == pytest.approx(1.1 ** (-1 / 7), rel=1e-14)
    wall = Wall(G, T0, 0.0, 0.0)
    stiff = press_curve(50e-6, wall, 150e3, [0.3])[0]
    soft = press_curve(50e-6, wall, 150e3, [0.3], kappa=10e6)[0]
    a0 = soft.h / 0.7
    v_t = 4 / 3 * math.pi * a0**3
    assert soft.volume == pytest.approx(
        v_t * sap_volume_ratio(150e3, soft.pressure, 10e6), rel=1e-6
    )
    assert soft.volume < 0.995 * v_t
    assert soft.force == pytest.approx(soft.equator_force(), rel=1e-6)
    assert soft.force < stiff.force and soft.pressure < stiff.pressure


def test_the_membrane_press_reference_tries_another_first_contact():
    """A 62 um cell at 200 kPa uni-phasic (stretch 1.003, fig2b-3d's) finds no first
    solution from the sphere flattened by 1 %; the reference then starts its ladder from
    another first strain, and those give the same forces (to 1e-6), balanced at the
    equator."""
    from turgor.experiments.membrane_press import (
        FIRST,
        Wall,
        _ladder,
        press_curve,
        turgid_stretch,
    )

    wall, r0, p = Wall(G, T0, 0.0, 0.0), 30.839e-6, 200e3
    lam0 = turgid_stretch(r0, wall, p)
    v0, p0 = 4 / 3 * math.pi * lam0**3, p * r0 / (G * T0)
    with pytest.raises(RuntimeError, match="did not converge"), np.errstate(all="ignore"):
        _ladder(FIRST, [0.2], lam0, v0, p0, wall, None, r0)
    got = press_curve(r0, wall, p, [0.2])[0]
    other = _ladder(0.03, [0.2], lam0, v0, p0, wall, None, r0)[0]
    assert got.force == pytest.approx(other.force, rel=1e-6)
    assert got.force == pytest.approx(got.equator_force(), rel=1e-6)
