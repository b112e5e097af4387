"""The 3D cell's checks (``turgor validate --only sphere``, docs/validation.md): the
balloon at two node spacings, Laplace's law bi-phasic, the ringing cell's energy, the
pressed cell against membrane theory, its rate and resolution convergence, and
containment in inflation, compression and impact at mu0 and 1000 mu0.

Each check runs the sphere scenarios' cells through the engine (inflated by osmosis as
``turgor run`` does, experiments/common.py) and returns its rows; experiments/validate.py
``sphere`` makes the Markdown. Sizes are chosen for a 2-core machine: the balloon and
Laplace cells are 50 and 30 um across, the pressed cell is Fig 2b-3D's (62 um turgid,
200 kPa)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..config import Scenario, load_scenario
from ..engine import Engine
from ..observe import outside_own_shell, shell_table, wall_distance
from .common import fork, inflated, press_curve, write_results

# a 30 um cell at 3 um, its nodes 20x the wall's mass, settling over 2 us windows
SMALL = (
    "cell.size=30e-6",
    "cell.node_spacing=3e-6",
    "cell.fluid_spacing=3e-6",
    "cell.node_mass_factor=20",
    "inflation.window=2e-6",
)
BALLOON_SHARES = (0.25, 0.5, 0.75, 0.9)  # of the balloon's limit-point turgor
BALLOON_SPACINGS = (4e-6, 3e-6)  # m, node spacing
BALLOON_SIZE = 50e-6  # m, rest diameter: at 30 um the 90 % turgor (7.5 MPa) blows up
LAPLACE_TURGORS = (50e3, 150e3, 300e3)  # Pa
FLAGSHIP = True  # the 100 um sphere-inflate among the Laplace rows (5 minutes)
PRESS_DIAMETER, PRESS_TURGOR = 62e-6, 200e3  # m turgid, Pa: Fig 2b in 3D
PRESS_STRAINS = (0.05, 0.1, 0.2, 0.3, 0.4)
PRESS_SPEED, PRESS_SLOW, PRESS_TO = 1.0, 0.5, 0.5  # m/s, m/s, strain
FINE_FLUID = 3e-6  # m: the resolution check's finer lattice (the default is 4 um)
IMPACT_SPEED, IMPACT_TO = 5.0, 0.25
VISCOUS = 1.0  # Pa s: 1000 mu0


def sampled(eng: Engine, n: int = 8, every: int = 250) -> dict[str, float]:
    """The one cell's means over ``n`` samples ``every`` steps apart (observe.shell_table):
    ``turgor`` (Pa, wall load over area), ``stretch`` (area stretch), ``radius`` (m),
    ``tension`` (N/m), with ``laplace`` the relative error of the mean tension against
    the mean ``P R / 2``, ``scatter`` the turgor's relative spread, and the fluid
    particles outside the shell at the end."""
    rows = []
    for _ in range(n):
        eng.run(every)
        c = shell_table(eng.model, eng.state, eng.work)
        rows.append([c[k][0] for k in ("turgor", "mean_stretch", "mean_radius", "wall_tension")])
    p, lam, r, t = np.array(rows).T
    return {
        "turgor": float(p.mean()),
        "stretch": float(lam.mean()),
        "radius": float(r.mean()),
        "tension": float(t.mean()),
        "laplace": float(t.mean() / (p.mean() * r.mean() / 2) - 1),
        "scatter": float(p.std() / p.mean()),
        "leaked": leaked(eng),
        "particles": int(eng.model.n_particles),
    }


def timed_inflation(sc: Scenario) -> tuple[Engine, dict[str, float]]:
    """``sc``'s cell inflated (experiments/common.py), with its fluid outside the shell,
    its turgor (Pa) and the inflation's wall time (s)."""
    t0 = time.perf_counter()
    eng = inflated(sc)
    return eng, {
        "leaked": leaked(eng),
        "turgor": float(eng.work.turgor_mean[0]),
        "wall_time_s": time.perf_counter() - t0,
    }


def inflated_sampled(sc: Scenario) -> dict[str, float]:
    """:func:`sampled` of ``sc``'s cell inflated, with the wall time (s) of both."""
    t0 = time.perf_counter()
    m = sampled(inflated(sc))
    return {**m, "wall_time_s": time.perf_counter() - t0}


def leaked(eng: Engine) -> int:
    """Fluid particles outside their own shell (observe.outside_own_shell)."""
    return int(len(outside_own_shell(eng.model, eng.state)))


def balloon_turgor(lam: float, r0: float, g: float, t0: float) -> float:
    """The neo-Hookean balloon (Pa): ``P = (2 G t0 / R0)(1/lambda - 1/lambda^7)``, written
    here apart from physics/membrane.py's general law."""
    return 2.0 * g * t0 / r0 * (1.0 / lam - lam**-7)


def balloon(sets: Sequence[str] = ()) -> list[dict]:
    """B = 0: a 50 um cell inflated to 25-90 % of the balloon's limit point at two node
    spacings (fluid 3 um); its sampled turgor against the balloon's at its stretch."""
    rows = []
    for spacing in BALLOON_SPACINGS:
        keys = [*SMALL, f"cell.size={BALLOON_SIZE!r}", "wall.B=0", f"cell.node_spacing={spacing!r}"]
        w = load_scenario("sphere-inflate", [*keys, *sets]).wall
        g, r0 = w.youngs_modulus / 3, BALLOON_SIZE / 2
        p_max = balloon_turgor(7 ** (1 / 6), r0, g, w.thickness)  # its limit point
        for share in BALLOON_SHARES:
            sc = load_scenario(
                "sphere-inflate", [*keys, f"inflation.turgor={share * p_max!r}", *sets]
            )
            m = inflated_sampled(sc)
            want = balloon_turgor(m["stretch"], r0, g, w.thickness)
            rows.append(
                {"node_spacing": spacing, "share": share, "limit_turgor": p_max, **m,
                 "balloon_turgor": want, "error": m["turgor"] / want - 1}
            )  # fmt: skip
    return rows


def laplace(sets: Sequence[str] = ()) -> list[dict]:
    """Bi-phasic: the 30 um cell at 50, 150 and 300 kPa, and (:data:`FLAGSHIP`) the
    100 um sphere-inflate at 150 kPa; the sampled mean tension against ``P R / 2``."""
    cases = [
        (f"30 um, 3 um, {p / 1e3:g} kPa", [*SMALL, f"inflation.turgor={p!r}"])
        for p in LAPLACE_TURGORS
    ]
    if FLAGSHIP:
        cases.append(("100 um, 4 um, 150 kPa (sphere-inflate)", []))
    rows = []
    for label, keys in cases:
        sc = load_scenario("sphere-inflate", [*keys, *sets])
        rows.append({"case": label, "target": sc.inflation.turgor, **inflated_sampled(sc)})
    return rows


def ringing_energy(
    steps: int = 8000, every: int = 400, wall_particles: bool = False, wall_integral: bool = False
) -> dict[str, float]:
    """No damping, viscosity or osmosis: a 30 um cell (3 um) whose sap starts at 400 kPa,
    moved 2.5 % out towards a wall stretched for 130 kPa, rings for ``steps``. Returns the
    largest change of kinetic + shell (sum A0 W) + contact and guard (eq 9) + sap (sum m
    e(rho)) energy over the peak kinetic energy, the same over the last and the first
    five samples, and the peak wall load (Pa). ``wall_particles``: the nodes are also
    the sap's boundary particles (``fluid.wall_particles``), whose pairs store no energy
    of their own (their work is the sap's, through its density); ``wall_integral``: the
    nodes are patches of its boundary (``fluid.wall_integral``), whose loads on the
    nodes (eq W3) are not the pushes' reactions, so that energy is not kept exactly."""
    from ..build import build_sphere_cell
    from ..config import scenario_from_dict
    from ..model import WALL
    from ..observe import contact_energy, fluid_energy, shell_energy

    sc = scenario_from_dict(
        {
            "wall": {"B": 0.9, "damping": 0.0},
            "fluid": {"wall_particles": wall_particles, "wall_integral": wall_integral},
        }
    )
    model, state = build_sphere_cell(
        sc, 15e-6, node_spacing=3e-6, fluid_spacing=3e-6, stretch=1.0018, pressure=400e3
    )
    model = model.with_params(lp=0.0, mu=0.0, gamma=0.0)
    state.pos[model.topology.particle_kind != WALL] *= 1.025
    eng = Engine(model, state)

    def energy() -> tuple[float, float]:
        m, s = eng.model, eng.state
        v = eng.synchronized_velocity()
        ke = 0.5 * float(np.sum(s.mass * (v**2).sum(1)))
        pot = shell_energy(m, s) + contact_energy(m, s)
        return ke, ke + pot + fluid_energy(m, s, eng.work.cell_depth)

    _, e0 = energy()
    ke_max, err, load = 0.0, [], []
    for _ in range(steps // every):
        eng.run(every)
        ke, e = energy()
        ke_max = max(ke_max, ke)
        err.append(abs(e - e0))
        load.append(float(eng.work.turgor_mean[0]))
    return {
        "steps": steps,
        "particles": int(model.n_particles),
        "peak_ke_J": ke_max,
        "max_error_over_peak_ke": max(err) / ke_max,
        "late_error_over_peak_ke": max(err[-5:]) / ke_max,
        "early_error_over_peak_ke": max(err[:5]) / ke_max,
        "peak_load_Pa": max(load),
    }


def press_scenario(wall: dict, plates: dict, sets: Sequence[str] = ()) -> Scenario:
    """Fig 2b-3D's cell (62 um turgid at 200 kPa) with ``wall`` and ``plates`` keys."""
    from .single_cell import sphere_scenario

    return sphere_scenario(sets, PRESS_DIAMETER, PRESS_TURGOR, wall, plates)


def _force(c: dict, strains) -> list[float]:
    """The mean of the two plates' forces (N) at ``strains``."""
    return [
        float(x)
        for x in np.interp(strains, c["strain"], 0.5 * (c["force_top"] + c["force_bottom"]))
    ]


def compression(out: Path, sets: Sequence[str] = ()) -> dict:
    """The pressed cell: uni- and bi-phasic at 1 m/s to 50 % against membrane theory; the
    bi-phasic again at 0.5 m/s (rate), with a 3 um lattice (resolution) and at 1000 mu0;
    the 5 m/s impact to 25 % at mu0 and 1000 mu0 with the wall's own mass; fluid
    particles outside the shell after each. Curves in ``out/compression.csv``."""
    from ..output.files import write_csv
    from .single_cell import membrane_theory

    press = {"speed": PRESS_SPEED, "max_strain": PRESS_TO}
    walls = {"uni": {"B": 0.0}, "bi": {"A": 15.0, "B": 0.9}}
    res: dict = {"strains": list(PRESS_STRAINS)}
    curves = {}

    def record(name: str, eng: Engine, sc: Scenario) -> None:
        t0 = time.perf_counter()
        c = press_curve(eng, sc)
        curves[name] = c
        res[name] = {
            "force_N": _force(c, PRESS_STRAINS),
            "max_strain": float(c["strain"][-1]),
            "leaked": leaked(eng),
            "particles": int(eng.model.n_particles),
            "wall_time_s": time.perf_counter() - t0,
        }

    turgid = {}
    for name, wall in walls.items():
        sc = press_scenario(wall, press, sets)
        turgid[name], res[f"inflate-{name}"] = timed_inflation(sc)
        res[f"theory-{name}"] = membrane_theory(sc, PRESS_STRAINS)
        record(f"{name} 1 m/s", fork(turgid[name], sc), sc)
    bi = walls["bi"]
    sc = press_scenario(bi, {**press, "speed": PRESS_SLOW}, sets)
    record("bi 0.5 m/s", fork(turgid["bi"], sc), sc)
    sc = press_scenario(bi, press, [*sets, f"cell.fluid_spacing={FINE_FLUID!r}"])
    fine, res["inflate-bi-fine"] = timed_inflation(sc)
    record("bi 1 m/s, 3 um", fine, sc)
    sc = press_scenario(bi, press, [*sets, f"fluid.viscosity={VISCOUS!r}"])
    record("bi 1 m/s, 1000 mu0", fork(turgid["bi"], sc), sc)
    hit = {
        "speed": IMPACT_SPEED,
        "max_strain": IMPACT_TO,
        "record_strain": 0.0025,
        "ramp_strain": 0.0,
    }
    for label, mu in (("mu0", 1e-3), ("1000 mu0", VISCOUS)):
        keys = [*sets, "cell.node_mass_factor=1", f"fluid.viscosity={mu!r}"]
        sc = press_scenario(bi, hit, keys)
        record(f"bi 5 m/s, {label}", fork(turgid["bi"], sc), sc)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(
        out / "compression.csv",
        [
            {"curve": k, "strain": float(e), "force_top": float(a), "force_bottom": float(b)}
            for k, c in curves.items()
            for e, a, b in zip(c["strain"], c["force_top"], c["force_bottom"], strict=True)
        ],
    )
    write_results(out, res)
    return res


def sap_volume(eng: Engine) -> float:
    """The sap's own volume (m^3): ``sum m / rho`` over the fluid particles."""
    from ..model import FLUID

    s = eng.state
    fluid = eng.model.topology.particle_kind == FLUID
    return float(np.sum(s.mass[fluid] / s.rho_star[fluid]))


def contact_layer(eng: Engine) -> float:
    """The layer (m) between a 3D cell's sap and its wall, as volume over area: the
    shell's enclosed volume less the sap's own (:func:`sap_volume`), over the shell's
    area."""
    c = shell_table(eng.model, eng.state, eng.work)
    return float((c["volume"][0] - sap_volume(eng)) / c["area"][0])


# (label, wall, fluid spacing, contact.r0_wall_fluid, node spacing; m): the default
# contact, a thinner one on the default mesh (its edges stretch towards 2 r0, the
# containment limit) and on a mesh scaled with it, and the resolution check with the
# contact radius following the lattice
CONTACT_CASES = (
    ("uni, r0 3.5 um", {"B": 0.0}, 4e-6, 3.5e-6, 4e-6),
    ("uni, r0 2.5 um", {"B": 0.0}, 4e-6, 2.5e-6, 4e-6),
    ("uni, r0 2.5 um, nodes 3 um", {"B": 0.0}, 4e-6, 2.5e-6, 3e-6),
    ("bi, r0 3.5 um", {"A": 15.0, "B": 0.9}, 4e-6, 3.5e-6, 4e-6),
    ("bi, fluid 3 um, r0 2.625 um", {"A": 15.0, "B": 0.9}, 3e-6, 2.625e-6, 4e-6),
)


def contact_radius(out: Path, sets: Sequence[str] = (), cases=CONTACT_CASES) -> dict:
    """``turgor figure sphere-contact``: the pressed cell (62 um turgid at 200 kPa, 1 m/s
    to 42 %) for each of ``cases`` (:data:`CONTACT_CASES`): its force against membrane theory
    (incompressible and with the sap's eq 4) at 5-40 %, the contact layer
    (:func:`contact_layer`) when turgid and at the end, the fluid outside its shell.
    ``results.json``."""
    from .single_cell import membrane_theory

    res: dict = {"strains": list(PRESS_STRAINS)}
    for label, wall, dx, r0, nodes in cases:
        keys = [
            *sets,
            f"cell.fluid_spacing={dx!r}",
            f"contact.r0_wall_fluid={r0!r}",
            f"cell.node_spacing={nodes!r}",
        ]
        sc = press_scenario(wall, {"speed": PRESS_SPEED, "max_strain": 0.42}, keys)
        t0 = time.perf_counter()
        eng = inflated(sc)
        layer0 = contact_layer(eng)
        c = press_curve(eng, sc)
        theory = membrane_theory(sc, PRESS_STRAINS)
        force, com = _force(c, PRESS_STRAINS), theory["compressible"]
        converged = len(com) == len(force) and all(isinstance(t, float) for t in com)
        res[label] = {
            "force_N": force,
            "theory_N": theory,
            "ratio_compressible": (
                [f / t for f, t in zip(force, com, strict=True)] if converged else None
            ),
            "layer_turgid_m": layer0,
            "layer_end_m": contact_layer(eng),
            "leaked": leaked(eng),
            "particles": int(eng.model.n_particles),
            "time_step_s": float(eng.dt),
            "wall_time_s": time.perf_counter() - t0,
        }
    out.mkdir(parents=True, exist_ok=True)
    write_results(out, res)
    return res


# (label, keys): the pressed cell as built, its sap four times stiffer (eq 4's kappa;
# the theory's too), its shell on a finer mesh
PRESSURE_CASES = (
    ("as built", ()),
    ("kappa 40 MPa", ("fluid.compression_modulus=40e6",)),
    ("nodes 3 um", ("cell.node_spacing=3e-6",)),
)
HOLD = (10, 2e-6)  # after the press, the plates held for 10 records of 2 us each
_WP = "fluid.wall_particles=true"


def _face_off_nodes(gap: float) -> str:
    """The ``fluid.wall_particle_scale`` key that gives the nodes the boundary mass of a
    sap whose face lies ``gap`` (m) off them (physics/fluid.py ``wall_sap_mass``), at the
    default smoothing length."""
    from ..physics.kernel import kernel_plane_integral3 as plane

    s = Scenario().fluid.smoothing_length
    return f"fluid.wall_particle_scale={plane(0.0, s) / plane(gap, s)!r}"


# the nodes as the sap's boundary particles (docs/model.md 9): the sap's face on the
# nodes; its face 1.5 um off them (r0_wall_fluid - dx/2, the mass of 2026-12-25's first
# runs); a shorter contact radius (does the contact still act?); a 3 um lattice
WALL_PARTICLE_CASES = (
    ("wall particles", (_WP,)),
    ("face 1.5 um off the nodes", (_WP, _face_off_nodes(1.5e-6))),
    ("contact radius 2.75 um", (_WP, "contact.r0_wall_fluid=2.75e-6")),
    ("wall particles, fluid 3 um", (_WP, "cell.fluid_spacing=3e-6")),
)


# the nodes as patches of the sap's boundary (docs/model.md 9), with the contact a short
# backstop (r0 1.5 um, under half the fluid spacing, at the default contact's stiffness
# 4 f0 / r0^2 so that the time step stays); a 1.0 um backstop (does it still act?); a
# 3 um lattice (the resolution check)
_WI = ("fluid.wall_integral=true", "contact.r0_wall_fluid=1.5e-6", "contact.f0_wall_fluid=5.62e-9")
WALL_INTEGRAL_CASES = (
    ("wall integral", _WI),
    ("backstop 1.0 um", (*_WI[:1], "contact.r0_wall_fluid=1.0e-6", "contact.f0_wall_fluid=2.5e-9")),
    ("wall integral, fluid 3 um", (*_WI, "cell.fluid_spacing=3e-6")),
)


def sap_by_depth(eng: Engine, fluid_spacing: float) -> dict[str, float | None]:
    """A 3D cell's sap in two parts: its ``skin``, the particles within ``r0_wall_fluid``
    and a quarter of a fluid spacing of a node (the first layer the contact holds), and
    its ``interior``, those beyond the kernel's support ``2 s`` from every node: each
    part's mean EOS pressure (Pa; None for a part with no particle, as a short backstop
    contact's skin can be) and the skin's particle count."""
    p = eng.model.params
    fluid, depth = wall_distance(eng.model, eng.state)
    press = eng.work.press[fluid]
    skin = depth < p.r0_wf + 0.25 * fluid_spacing
    inner = depth > 2.0 * p.s
    return {
        "skin_pressure": float(press[skin].mean()) if skin.any() else None,
        "interior_pressure": float(press[inner].mean()),
        "skin_particles": int(skin.sum()),
    }


def pressure_deficit(out: Path, sets: Sequence[str] = (), cases=PRESSURE_CASES) -> dict:
    """``turgor figure sphere-pressure``: where the pressed uni-phasic cell (62 um turgid
    at 200 kPa, 1 m/s to 42 %) parts from membrane theory with the sap's eq 4, at 10-40
    %, for each of ``cases`` (:data:`PRESSURE_CASES`): its force over the theory's; its
    wall load (the turgor, Pa) against the theory's turgor; its sap's mean EOS pressure,
    and that of its skin and its interior (:func:`sap_by_depth`); its force over its wall
    load (an effective contact area, m^2) against the theory's contact disc; its shell's
    volume and its sap's own (``sum m / rho``) over the turgid ones, against the
    theory's; the contact layer (:func:`contact_layer`, m). The turgid state as the row
    at strain 0; then the plates held where the press stopped (:data:`HOLD`), the same
    state every record, with the plates' mean force over it: does the layer creep?
    ``results.json``."""
    from ..physics.membrane import sphere_stretch
    from .membrane_press import Wall
    from .membrane_press import press_curve as theory

    strains = PRESS_STRAINS[1:]
    press = {"speed": PRESS_SPEED, "max_strain": 0.42}
    scenarios = {label: press_scenario({"B": 0.0}, press, [*sets, *keys]) for label, keys in cases}
    refs = {}
    for label, sc in scenarios.items():  # the references first: where one fails, before any run
        w = sc.wall
        wall = Wall(w.youngs_modulus / 3, w.thickness, w.A, w.B, w.beta)
        r0 = sc.cell.size / 2
        kappa = sc.fluid.compression_modulus
        lam = sphere_stretch(sc.inflation.turgor, r0, wall.g, wall.t0, w.A, w.B, w.beta)
        refs[label] = (theory(r0, wall, sc.inflation.turgor, strains, kappa=kappa), lam * r0)
    res: dict = {"strains": list(strains)}
    for label, sc in scenarios.items():
        t0 = time.perf_counter()
        eng = inflated(sc)
        turgid = shell_table(eng.model, eng.state, eng.work)
        v0 = float(turgid["volume"][0])
        sap0 = sap_volume(eng)
        dx = sc.cell.fluid_spacing

        def state(e, v0=v0, sap0=sap0, dx=dx) -> dict:
            t = shell_table(e.model, e.state, e.work)
            return {
                "turgor": float(t["turgor"][0]),
                "eos_pressure": float(t["eos_pressure"][0]),
                **sap_by_depth(e, dx),
                "volume_ratio": float(t["volume"][0]) / v0,
                "sap_volume_ratio": sap_volume(e) / sap0,
                "layer_m": contact_layer(e),
                "mean_stretch": float(t["mean_stretch"][0]),
            }

        rows = [{"strain": 0.0, **state(eng)}]
        seen: dict[float, dict] = {}

        def sample(rec, e, seen=seen, state=state) -> None:
            for target in strains:
                if target not in seen and rec["strain"] >= target:
                    force = 0.5 * float(rec["force_top"] + rec["force_bottom"])
                    seen[target] = {"strain": float(rec["strain"]), "force": force, **state(e)}

        press_curve(eng, sc, on_record=sample)
        eng.model = eng.model.with_params(plate_v=0.0)  # the plates held where they stopped
        hold = []
        for k in range(1, HOLD[0] + 1):
            eng.run(max(1, round(HOLD[1] / eng.dt)))
            force = 0.5 * (eng.plate_force_top + eng.plate_force_bottom)
            hold.append({"hold_s": k * HOLD[1], "force": force, **state(eng)})
        ref, r_turgid = refs[label]
        v_turgid = 4 / 3 * np.pi * r_turgid**3
        for target, r in zip(strains, ref, strict=True):
            m = seen[target]
            rows.append(
                {**m, "ratio": m["force"] / r.force, "contact_area": m["force"] / m["turgor"],
                 "theory_turgor": r.pressure, "theory_force": r.force,
                 "theory_contact_area": np.pi * r.contact_radius**2,
                 "theory_volume_ratio": r.volume / v_turgid}
            )  # fmt: skip
        res[label] = {
            "rows": rows,
            "hold": hold,
            "particles": int(eng.model.n_particles),
            "leaked": leaked(eng),
            "wall_time_s": time.perf_counter() - t0,
        }
    out.mkdir(parents=True, exist_ok=True)
    write_results(out, res)
    return res


DRAIN_RADII = (10e-6, 15e-6)  # m: the holes cut, 2.5 and 3.75 of the 4 um lattice across
# s between records, s the longest drain, and the share of its start the turgor stops at
DRAIN = (0.1e-6, 8e-6, 0.05)


def cap_triangles(model, state, radius: float) -> np.ndarray:
    """The triangles of a 3D cell's shell whose centroids lie above its nodes' centroid
    and within ``radius`` (m) of its vertical axis: a circular cap, cut out as a hole."""
    from ..observe import shell_nodes

    t = model.topology
    centre = state.pos[shell_nodes(model, 0)].mean(0)
    c = state.pos[t.tri_nodes].mean(1) - centre
    return np.flatnonzero((c[:, 2] > 0.0) & (np.hypot(c[:, 0], c[:, 1]) < radius))


def aperture(model, state) -> tuple[float, np.ndarray, np.ndarray]:
    """A 3D cell's one hole: its aperture (m^2, the flat area of its rim loop: a closed
    shell's outward area vectors sum to zero, so the intact triangles' sum to minus the
    loop's), the rim's nodes' centroid (m) and the outward unit normal through the hole.
    Unlike ``hole_measures``' ``hole_area`` it does not follow the freed nodes, which the
    sap carries off."""
    t = model.topology
    x = state.pos[t.tri_nodes[state.tri_alive]]
    vec = -0.5 * np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]).sum(0)
    area = float(np.linalg.norm(vec))
    rim = np.intersect1d(t.tri_nodes[state.tri_alive], t.tri_nodes[~state.tri_alive])
    centre = state.pos[rim].mean(0)
    normal = vec / area
    if normal @ (centre - x.reshape(-1, 3).mean(0)) < 0.0:  # the triangles wound inward
        normal = -normal
    return area, centre, normal


def drain_summary(rows: list[dict], dt: float, mu: float, rho0: float) -> dict[str, float]:
    """A drain's records (:func:`hole_drain`, one every ``dt`` s) in a few numbers: the
    time the turgor takes to halve (s) and the sap escaped by then (m^3 at ``rho0``);
    that escape over the crack law's through the rim's aperture (``ratio_to_half``) and
    through one narrower by the contact radius (``..._narrow``); the same over the
    flowing drain alone (``ratio_flowing``), from the first record with sap out to the
    halving, which leaves out the start, while the jet forms and reaches the rim's
    plane; and ``aperture_offset`` (m), the narrowing of the rim's radius at which the
    law gives the flowing drain's escape, NaN where no narrowing does (more sap out than
    the law lets through the whole aperture) (``mu`` Pa s, ``rho0`` kg/m^3)."""
    from ..physics.failure import slit_outflow

    p0 = rows[0]["turgor"]
    half = next((k for k, r in enumerate(rows) if r["turgor"] < 0.5 * p0), len(rows) - 1)
    first = next((k for k, r in enumerate(rows) if r["escaped_kg"] > 0.0), half)
    flowing = rows[first + 1 : half + 1]
    if not flowing:
        raise ValueError(f"no sap escaped before the turgor halved ({len(rows)} records)")
    run = (rows[half]["escaped_kg"] - rows[first]["escaped_kg"]) / rho0

    def law(offset: float, rows=flowing) -> float:  # m^3 through radius r - offset
        q = 0.0
        for r in rows:
            a = max(np.sqrt(r["aperture"] / np.pi) - offset, 0.0)
            q += slit_outflow(r["turgor"], a, a, mu, rho0)
        return dt * q

    lo, hi = 0.0, min(np.sqrt(r["aperture"] / np.pi) for r in flowing)
    offset = float("nan")  # the run outside what the law gives from no to full narrowing
    if law(hi) <= run <= law(lo):
        for _ in range(60):  # the law falls as the aperture narrows: bisect for its offset
            mid = 0.5 * (lo + hi)
            if law(mid) > run:
                lo = mid
            else:
                hi = mid
        offset = 0.5 * (lo + hi)
    escaped = rows[half]["escaped_kg"] / rho0
    return {
        "time_to_half_s": rows[half]["time_s"],
        "escaped_to_half_m3": escaped,
        "ratio_to_half": escaped / (dt * sum(r["predicted"] for r in rows[: half + 1])),
        "ratio_to_half_narrow": escaped
        / (dt * sum(r["predicted_narrow"] for r in rows[: half + 1])),
        "ratio_flowing": run / law(0.0),
        "aperture_offset": float(offset),
    }


def wall_particles(out: Path, sets: Sequence[str] = ()) -> dict:
    """``turgor figure sphere-wall-particles``: the cell of :func:`pressure_deficit` with
    its nodes as its sap's boundary particles (``fluid.wall_particles``), for each of
    :data:`WALL_PARTICLE_CASES`: the sap's face on the nodes (``physics/fluid.py
    wall_sap_mass``), 1.5 um off them and a shorter contact radius (the choice's
    sensitivity), and on a 3 um lattice (resolution). ``results.json``."""
    return pressure_deficit(out, sets, WALL_PARTICLE_CASES)


def wall_integral(out: Path, sets: Sequence[str] = ()) -> dict:
    """``turgor figure sphere-wall-integral``: the cell of :func:`pressure_deficit` with
    its nodes as patches of its sap's boundary (``fluid.wall_integral``, eq W1-W3), for
    each of :data:`WALL_INTEGRAL_CASES`: a 1.5 um contact as a backstop, a 1.0 um one
    (the choice's sensitivity), and on a 3 um lattice (resolution). ``results.json``."""
    return pressure_deficit(out, sets, WALL_INTEGRAL_CASES)


def hole_drain(out: Path, sets: Sequence[str] = (), radii=DRAIN_RADII) -> dict:
    """``turgor figure sphere-drain``: a hole held open at turgor. The turgid
    ``sphere-inflate`` cell (100 um at 150 kPa) has a circular cap of its shell cut out
    (:func:`cap_triangles`, each of ``radii``; the cap's inner nodes freed), with no
    plate and no rupture, and its sap escapes through it while its wall carries the
    turgor around it. Every :data:`DRAIN` interval: the turgor (Pa, the wall load), the
    hole's aperture (m^2, :func:`aperture`), the sap escaped (kg: beyond the plane of the
    hole's rim) and its rate ``Q`` (m^3/s at ``rho0``, over the interval), against the
    crack law's outflow (physics/failure.py ``slit_outflow``) at that turgor through one
    circular hole of the aperture's area, and through one narrower by the wall-fluid
    contact radius (the sap keeps ``r0_wall_fluid`` from the rim's nodes). Ends when the
    turgor falls below :data:`DRAIN`'s share of its start or at its longest drain.
    ``results.json``."""
    from ..model import FLUID
    from ..observe import freed_nodes
    from ..physics.failure import slit_outflow

    sc = load_scenario("sphere-inflate", list(sets))
    t0 = time.perf_counter()
    turgid = inflated(sc)
    res: dict = {"inflation_s": time.perf_counter() - t0, "particles": turgid.model.n_particles}
    for radius in radii:
        t0 = time.perf_counter()
        eng = fork(turgid, sc)
        m, p = eng.model, eng.model.params
        fluid = m.topology.particle_kind == FLUID
        eng.remove_triangles(cap_triangles(m, eng.state, radius))
        n = max(1, round(DRAIN[0] / eng.dt))
        rows: list[dict] = []
        while True:
            eng.run(n)
            turgor = float(shell_table(m, eng.state, eng.work)["turgor"][0])
            gone = rows[-1]["escaped_kg"] if rows else 0.0
            area, centre, normal = aperture(m, eng.state)
            out_side = fluid & ((eng.state.pos - centre) @ normal > 0.0)
            mass = float(eng.state.mass[out_side].sum())
            r = np.sqrt(area / np.pi)
            narrow = max(r - p.r0_wf, 0.0)
            rows.append(
                {"time_s": (len(rows) + 1) * n * eng.dt, "turgor": turgor, "aperture": area,
                 "escaped_kg": mass, "rate": (mass - gone) / (n * eng.dt) / p.rho0,
                 "predicted": slit_outflow(turgor, r, r, p.mu, p.rho0),
                 "predicted_narrow": slit_outflow(turgor, narrow, narrow, p.mu, p.rho0)}
            )  # fmt: skip
            if turgor < DRAIN[2] * rows[0]["turgor"] or rows[-1]["time_s"] >= DRAIN[1]:
                break
        res[f"{radius * 1e6:g} um"] = {
            "rows": rows,
            "removed_triangles": int((~eng.state.tri_alive).sum()),
            "freed_nodes": freed_nodes(m, eng.state),
            **drain_summary(rows, n * eng.dt, p.mu, p.rho0),
            "wall_time_s": time.perf_counter() - t0,
        }
    out.mkdir(parents=True, exist_ok=True)
    write_results(out, res)
    return res


def run(out: Path, sets: Sequence[str] = ()) -> dict:
    """All the checks; their results (also ``out/results.json``)."""
    res = {
        "balloon": balloon(sets),
        "laplace": laplace(sets),
        "energy": ringing_energy(),
        "compression": compression(out, sets),
    }
    write_results(out, res)
    return res
