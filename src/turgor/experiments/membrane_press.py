"""Reference solution of an inflated membrane sphere pressed between two frictionless
rigid plates: axisymmetric membrane theory (Feng & Yang 1973; Lardner & Pujara 1980;
Smith, Moxham & Middelberg 1998, the model that reads wall properties off compressed
tomato cells), solved here by collocation, as the cavity's reference is by finite
differences. The 3D cell (docs/model.md 9) is to be checked against it.

The wall is physics/membrane.py's law (neo-Hookean, bi-phasic through eq 14); its rest
shape is a sphere of radius ``R0``, its material points labelled by the polar angle
``theta`` from the top pole (0) to the equator (pi/2; the plates are symmetric). A point
sits at radius ``r`` from the axis and height ``z`` over the equator's plane; the
meridian's tangent makes the angle ``phi`` with the plates. The stretches are
``lambda_1 = ds / (R0 dtheta)`` along the meridian and ``lambda_2 = r / (R0 sin
theta)`` round it, the tensions ``T_1, T_2`` (N/m, per current length) those of
``principal_tensions``. Equilibrium of the membrane under the cell's turgor ``P``:

    d(r T_1)/ds = T_2 cos(phi)                      (along the meridian)
    T_1 dphi/ds + T_2 sin(phi) / r = P               (across it; free part)

with ``dr/ds = cos(phi)``, ``dz/ds = -sin(phi)``. Where the wall lies on a plate
(``theta < theta_c``) it is flat (``phi = 0``, ``z = h``) and the plate carries the
turgor (frictionless: the first equation holds there too), so the plate's force is
``F = P pi rho_c^2``, ``rho_c = r(theta_c)`` the contact radius. Lengths are solved in
units of ``R0``, tensions of ``G t0``. The unknowns besides the profile, the pole's
stretch, ``theta_c`` and ``P`` make the meridian meet the equator vertically (``phi = pi/2``)
at ``z = 0`` and enclose the turgid cell's volume (its sap incompressible over a press). The
vertical balance of the upper half, ``F = P pi r_eq^2 - 2 pi r_eq T_1(eq)``, is not
imposed: it checks the solution (tests/test_membrane.py: to 1e-8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics.membrane import principal_tensions, sphere_turgor

POLE = 1e-3  # rad: the contact part starts this near the pole (lambda_1 = lambda_2 there)
FIRST, STEP = 0.01, 0.025  # the continuation's first strain and its largest step
FIRSTS = (FIRST, 0.02, 0.005, 0.03)  # first strains tried in turn (press_curve)


@dataclass(frozen=True)
class Wall:
    """The membrane's law: shear modulus ``g`` (Pa), thickness ``t0`` (m), eq 14's ``a``
    and ``b`` and eq 12's ``beta``."""

    g: float
    t0: float
    a: float = 15.0
    b: float = 0.9
    beta: float = 0.5

    def tensions(self, l1: float, l2: float) -> tuple[float, float]:
        """``T_1, T_2`` in units of ``G t0``."""
        t1, t2 = principal_tensions(l1, l2, self.g, self.t0, self.a, self.b, self.beta)
        return t1 / (self.g * self.t0), t2 / (self.g * self.t0)

    def slopes(self, l1: float, l2: float) -> tuple[float, float]:
        """``dT_1/dlambda_1``, ``dT_1/dlambda_2`` in units of ``G t0``, central differences."""
        h = 1e-7
        d1 = (self.tensions(l1 + h, l2)[0] - self.tensions(l1 - h, l2)[0]) / (2 * h)
        d2 = (self.tensions(l1, l2 + h)[0] - self.tensions(l1, l2 - h)[0]) / (2 * h)
        return d1, d2


@dataclass
class Pressed:
    """One solution (SI): the strain ``1 - h / a0``, half the plate gap ``h`` (m), the
    turgor (Pa), the pole's stretch, the contact edge ``theta_c`` (rad) and radius
    ``contact_radius`` (m), the plate force (N), the enclosed volume (m^3), the
    equator's radius (m) and meridional tension (N/m), and the profile (``theta``,
    ``r``, ``z`` in m, ``lambda_1``, ``lambda_2``)."""

    strain: float
    h: float
    pressure: float
    pole_stretch: float
    theta_c: float
    contact_radius: float
    force: float
    volume: float
    equator_radius: float
    equator_tension: float
    profile: dict

    def equator_force(self) -> float:
        """The plate force the upper half's vertical balance gives (N): the turgor on the
        equator's disc less the membrane's pull across the equator, ``P pi r_eq^2 -
        2 pi r_eq T_1``; equal to :attr:`force` when the solution balances."""
        r = self.equator_radius
        return self.pressure * math.pi * r * r - 2 * math.pi * r * self.equator_tension


def _rates(theta, r, z, phi, l1, wall: Wall, p: float, flat: bool):
    """d/dtheta of ``r``, ``z``, ``phi``, ``lambda_1`` and the half volume at one point of
    the meridian (lengths in ``R0``, ``p`` in ``G t0 / R0``; ``flat``: on the plate)."""
    l2 = r / math.sin(theta)
    t1, t2 = wall.tensions(l1, l2)
    d1, d2 = wall.slopes(l1, l2)
    cos_phi, sin_phi = math.cos(phi), math.sin(phi)
    dl2 = (l1 * cos_phi - l2 * math.cos(theta)) / math.sin(theta)
    dl1 = (l1 * cos_phi * (t2 - t1) / r - d2 * dl2) / d1
    dz = -l1 * sin_phi
    dphi = 0.0 if flat else l1 * (p - t2 * sin_phi / r) / t1
    return l1 * cos_phi, dz, dphi, dl1, -math.pi * r * r * dz


def solve(h: float, wall: Wall, v0: float, guess, volume=None):
    """The pressed cell at half gap ``h`` (in ``R0``), enclosing the volume ``v0`` (in
    ``R0^3``; or ``volume(p)``, the sap's volume at the turgor ``p`` in ``G t0 / R0``,
    when given: a compressible sap), by scipy's ``solve_bvp``: the contact part
    (``theta`` from :data:`POLE` to ``theta_c``) and the free part (to the equator) each
    mapped onto ``t`` in [0, 1],
    states ``r, lambda_1`` and ``r, z, phi, lambda_1, half volume``; parameters the
    pole's stretch, ``theta_c`` and the turgor (in ``G t0 / R0``). ``guess``: ``(t, y,
    parameters)``. Returns the ``solve_bvp`` result."""
    from scipy.integrate import solve_bvp

    def fun(t, y, par):
        theta_c, press = par[1], par[2]
        out = np.empty_like(y)
        span1, span2 = theta_c - POLE, 0.5 * math.pi - theta_c
        for k in range(t.size):
            dr, _, _, dl, _ = _rates(
                POLE + span1 * t[k], y[0, k], h, 0.0, y[1, k], wall, press, True
            )
            out[0, k], out[1, k] = span1 * dr, span1 * dl
            rates = _rates(theta_c + span2 * t[k], *y[2:6, k], wall, press, False)
            out[2:, k] = [span2 * x for x in rates]
        return out

    def bc(ya, yb, par):
        pole = par[0]
        res = [
            ya[0] - pole * math.sin(POLE),  # the pole: an equibiaxial stretch
            ya[1] - pole,
            ya[2] - yb[0],  # the contact edge: r and the tension continuous ...
            ya[5] - yb[1],
            ya[3] - h,  # ... on the plate, the meridian leaving it flat
            ya[4],
            ya[6],
            yb[4] - 0.5 * math.pi,  # the equator: vertical, in the mid-plane
            yb[3],
            yb[6] / (0.5 * (v0 if volume is None else volume(par[2]))) - 1.0,  # the sap's
        ]
        return np.array(res)

    t, y, par = guess
    return solve_bvp(fun, bc, t, y, p=par, tol=1e-6, max_nodes=20000)


def turgid_stretch(r0: float, wall: Wall, turgor: float) -> float:
    """The stretch of a free sphere of rest radius ``r0`` (m) at ``turgor`` (Pa)."""
    from scipy.optimize import brentq

    def excess(x: float) -> float:
        return sphere_turgor(x, r0, wall.g, wall.t0, wall.a, wall.b, wall.beta) - turgor

    return brentq(excess, 1.0 + 1e-12, 1.5)


def sap_volume_ratio(turgor: float, pressure: float, kappa: float, p0: float = 0.0) -> float:
    """``V(P) / V(P_t)`` of a fixed mass of sap that follows eq 4 (Tait): ``((P_t - P0) /
    kappa + 1)^(1/7) / ((P - P0) / kappa + 1)^(1/7)``, from the turgor ``P_t`` to ``P``
    (Pa)."""
    return ((turgor - p0) / kappa + 1.0) ** (1.0 / 7.0) / ((pressure - p0) / kappa + 1.0) ** (
        1.0 / 7.0
    )


def press_curve(
    r0: float, wall: Wall, turgor: float, strains, kappa: float | None = None, p0: float = 0.0
) -> list[Pressed]:
    """The cell inflated to ``turgor`` (Pa; free, a sphere of stretch ``lambda_0``: radius
    ``a0 = lambda_0 r0``) and pressed to each of ``strains`` (``1 - h / a0``) at constant
    volume: its sap incompressible over a press (the turgor rises). With ``kappa`` (Pa)
    the sap follows eq 4 with that modulus (and ``P0`` = ``p0``): its mass is kept and its
    volume falls as the turgor rises (:func:`sap_volume_ratio`), as the model's sap does."""
    gt = wall.g * wall.t0
    lam0 = turgid_stretch(r0, wall, turgor)
    v0 = 4.0 / 3.0 * math.pi * lam0**3
    volume = None
    if kappa is not None:

        def volume(p: float) -> float:
            return v0 * sap_volume_ratio(turgor, p * gt / r0, kappa, p0)

    p0 = turgor * r0 / gt
    asked = sorted(float(e) for e in strains)
    # the continuation's first contact: the sphere flattened by its first strain is only
    # a guess, and at some (a 62 um cell at stretch 1.003: FIRST) the collocation finds
    # no solution from it; the same ladder from another first strain gives the same
    # forces to the digits printed (0.005, 0.02 and 0.03 there)
    failure = None
    for first in FIRSTS:
        try:
            with np.errstate(divide="ignore", invalid="ignore"):  # a failing try's steps
                return _ladder(first, asked, lam0, v0, p0, wall, volume, r0)
        except RuntimeError as exc:
            failure = failure or exc
    raise failure


def _ladder(first, asked, lam0, v0, p0, wall: Wall, volume, r0: float) -> list[Pressed]:
    """:func:`press_curve`'s continuation from the strain ``first`` (its docstring)."""
    # continuation: from a small first contact on, in steps of at most STEP, each
    # solution the next one's start (the asked strains are among them)
    ladder = np.unique(np.concatenate([np.arange(first, asked[-1], STEP), asked]))
    out, guess = [], None
    for e in ladder:
        h = (1.0 - e) * lam0
        if guess is None:  # the turgid sphere, its cap flattened to theta_c ~ sqrt(2 e)
            t = np.linspace(0.0, 1.0, 40)
            theta_c = 0.7 * math.sqrt(2.0 * e)
            th1, th2 = POLE + (theta_c - POLE) * t, theta_c + (0.5 * math.pi - theta_c) * t
            y = np.vstack(
                [
                    lam0 * np.sin(th1),
                    np.full(t.size, lam0),
                    lam0 * np.sin(th2),
                    h * np.cos(0.5 * math.pi * t),
                    0.5 * math.pi * t,
                    np.full(t.size, lam0),
                    0.5 * v0 * t,
                ]
            )
            guess = (t, y, np.array([lam0, theta_c, p0]))
        sol = solve(h, wall, v0, guess, volume)
        if not sol.success:
            raise RuntimeError(f"strain {e:g}: the collocation did not converge ({sol.message})")
        if any(abs(e - x) < 1e-12 for x in asked):
            out.append(_pressed(float(e), h, sol, wall, r0))
        guess = (sol.x, sol.y, sol.p)
    return out


def _pressed(e, h, sol, wall: Wall, r0: float) -> Pressed:
    """A :class:`Pressed` in SI units from a ``solve_bvp`` result."""
    gt = wall.g * wall.t0
    pole, theta_c = sol.p[0], sol.p[1]
    p = sol.p[2] * gt / r0
    y = sol.y
    theta = np.concatenate(
        [POLE + (theta_c - POLE) * sol.x, theta_c + (0.5 * math.pi - theta_c) * sol.x]
    )
    r = np.concatenate([y[0], y[2]])
    t1_eq = wall.tensions(y[5, -1], y[2, -1])[0] * gt
    return Pressed(
        strain=e,
        h=h * r0,
        pressure=p,
        pole_stretch=pole,
        theta_c=theta_c,
        contact_radius=y[0, -1] * r0,
        force=p * math.pi * (y[0, -1] * r0) ** 2,
        volume=2.0 * y[6, -1] * r0**3,
        equator_radius=y[2, -1] * r0,
        equator_tension=t1_eq,
        profile={
            "theta": theta,
            "r": r * r0,
            "z": np.concatenate([np.full(sol.x.size, h), y[3]]) * r0,
            "lambda_1": np.concatenate([y[1], y[5]]),
            "lambda_2": r / np.sin(theta),
        },
    )
