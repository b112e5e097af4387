"""Single-cell experiments of the paper: Fig 2b (compression, uni- vs bi-phasic wall),
Fig 7 (fluid velocities in an impacted cell at 7 % strain) and the rate check that
makes the accelerated quasi-static protocol trustworthy."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..config import Scenario
from ..output.files import write_csv
from ..output.triggers import AtStrains
from ..viz import plot_force_strain, plot_snapshot
from .common import circle_scenario, fork, inflated, press_curve, write_curves, write_results

KEYS = ["strain", "force_top", "force_bottom", "stress", "mean_turgor", "ke_ratio", "max_stretch"]


FIG2B_SPEED, FIG2B_STRAIN = 0.2, 0.45  # m/s, and the last strain: the slab's Fig 2b


def fig2b(
    out: Path,
    speed: float = FIG2B_SPEED,
    max_strain: float = FIG2B_STRAIN,
    sets: Sequence[str] = (),
) -> dict:
    """Compress a circular cell (112.8 um, 200 kPa) to 45 % with a uni-phasic (B = 0)
    and a bi-phasic (A = 15, B = 0.9) wall; force against fractional deformation.
    ``sets``: overrides of every run's keys (as for all experiments here)."""
    return _fig2b_runs(out, speed, max_strain, sets)[1]


def _fig2b_runs(
    out: Path, speed: float, max_strain: float, sets: Sequence[str]
) -> tuple[dict[str, dict[str, np.ndarray]], dict]:
    """:func:`fig2b`'s runs and files; returns (each curve's records, the results)."""
    out.mkdir(parents=True, exist_ok=True)
    curves, results = {}, {}
    for label, wall in (
        ("uni-phasic (B = 0)", {"B": 0.0}),
        ("bi-phasic (A = 15, B = 0.9)", {"A": 15.0, "B": 0.9}),
    ):
        sc = circle_scenario(sets, wall=wall, plates={"speed": speed, "max_strain": max_strain})
        eng = inflated(sc)
        c = press_curve(eng, sc)
        curves[label] = c
        results[label] = {
            f"force_at_{int(e * 100)}pct_mN": float(np.interp(e, c["strain"], c["force_top"])) * 1e3
            for e in sorted({0.1, 0.2, 0.3, 0.4, max_strain})
            if e <= max_strain + 1e-12  # no force beyond the press's end
        }
        results[label]["max_stretch"] = float(c["max_stretch"][-1])
        results[label]["final_ke_ratio"] = float(c["ke_ratio"][-1])
    plot_force_strain(
        {k: (c["strain"], c["force_top"]) for k, c in curves.items()},
        out / "fig2b.png",
        title=f"Fig 2b: single cell between plates at {speed:g} m/s",
        depth=sc.cell.depth,
        per_depth=False,
    )
    write_curves(out / "fig2b.csv", curves, KEYS)
    write_results(out, results)
    return curves, results


def fig7(out: Path, strain: float = 0.07, speed: float = 5.0, sets: Sequence[str] = ()) -> dict:
    """Impact a circular cell at 5 m/s; fluid velocity field at 7 % strain for mu0 and
    100 mu0 (the same turgid state for both)."""
    out.mkdir(parents=True, exist_ok=True)
    base = circle_scenario(sets)
    turgid = inflated(base)
    results = {}
    for label, mu in (("mu0", 1e-3), ("100mu0", 0.1)):
        sc = circle_scenario(
            sets,
            fluid={"viscosity": mu},
            plates={"speed": speed, "max_strain": strain + 0.005, "record_strain": 0.0025},
            output={"snapshot_strains": [strain]},
        )
        eng = fork(turgid, sc)
        seen = {}
        at = AtStrains([strain])

        def snap(rec, e, label=label, seen=seen, at=at):
            if not at(rec):
                return
            s = strain
            fluid = e.model.topology.particle_kind == 0
            v = e.state.vel[fluid]
            seen["v_mean_y"] = float(v[:, 1].mean())
            seen["v_rms_relative"] = float(np.sqrt(((v - v.mean(0)) ** 2).sum(1).mean()))
            seen["v_max"] = float(np.hypot(*v.T).max())
            plot_snapshot(
                e.model,
                e.state,
                e.work.press,
                out / f"fig7_{label}.png",
                title=f"Fig 7: impact {speed:g} m/s, strain {s * 100:.0f} %, {label}",
                plate_y=tuple(e.state.plate_y),
                quiver=True,
            )
            p = e.state.pos[fluid]
            write_csv(
                out / f"fig7_{label}_velocity.csv",
                {"x": p[:, 0], "y": p[:, 1], "vx": v[:, 0], "vy": v[:, 1]},
            )

        press_curve(eng, sc, on_record=snap)
        results[label] = seen
    write_results(out, results)
    return results


def rate_check(
    out: Path,
    speeds=(0.2, 0.05),
    viscosity: float = 1e-3,
    max_strain: float = 0.3,
    sets: Sequence[str] = (),
) -> dict:
    """Quasi-static compression at two plate speeds from one turgid state; the relative
    force difference at each strain, with the slower run as reference."""
    out.mkdir(parents=True, exist_ok=True)
    eng0 = inflated(circle_scenario(sets, fluid={"viscosity": viscosity}))
    curves = {}
    for v in speeds:
        sc = circle_scenario(
            sets, fluid={"viscosity": viscosity}, plates={"speed": v, "max_strain": max_strain}
        )
        curves[f"{v:g} m/s"] = press_curve(fork(eng0, sc), sc)
    fast, slow = curves[f"{speeds[0]:g} m/s"], curves[f"{speeds[-1]:g} m/s"]
    grid = np.arange(0.05, max_strain + 1e-9, 0.025)
    f_fast = np.interp(grid, fast["strain"], fast["force_top"])
    f_slow = np.interp(grid, slow["strain"], slow["force_top"])
    rel = f_fast / f_slow - 1
    results = {
        "speeds_m_per_s": list(speeds),
        "viscosity_Pa_s": viscosity,
        "strain": grid.tolist(),
        "relative_difference": rel.tolist(),
        "max_abs_relative_difference_from_10pct": float(np.abs(rel[grid >= 0.1 - 1e-9]).max()),
        "max_abs_difference_over_peak_force": float(np.abs(f_fast - f_slow).max() / f_slow.max()),
    }
    plot_force_strain(
        {k: (c["strain"], c["force_top"]) for k, c in curves.items()},
        out / "rate_check.png",
        title=f"rate check, mu = {viscosity:g} Pa s",
        depth=sc.cell.depth,
        per_depth=False,
    )
    write_curves(out / "rate_check.csv", curves, KEYS)
    write_results(out, results)
    return results


def sphere_scenario(
    sets: Sequence[str], turgid_diameter: float, turgor: float, wall: dict, plates: dict
) -> Scenario:
    """The sphere-compress scenario with ``wall`` and ``plates`` overridden, then
    ``sets``, and its rest diameter chosen so that, free and at ``turgor`` (Pa), it is
    ``turgid_diameter`` (m) across (the free sphere's stretch, physics/membrane.py)."""
    from ..config import load_scenario
    from ..physics.membrane import sphere_stretch

    keys = [f"wall.{k}={v}" for k, v in wall.items()]
    keys += [f"plates.{k}={v}" for k, v in plates.items()]
    keys += [f"inflation.turgor={turgor!r}", *sets]
    w = load_scenario("sphere-compress", keys).wall
    size = turgid_diameter
    for _ in range(50):  # the stretch depends on the rest radius, weakly
        lam = sphere_stretch(turgor, size / 2, w.youngs_modulus / 3, w.thickness, w.A, w.B, w.beta)
        if abs(size * lam - turgid_diameter) < 1e-12 * turgid_diameter:
            break
        size = turgid_diameter / lam
    return load_scenario("sphere-compress", [*keys, f"cell.size={size!r}"])


def membrane_theory(sc: Scenario, strains) -> dict[str, list]:
    """The pressed-membrane reference (experiments/membrane_press.py) for a sphere
    scenario at ``strains``: the plate force (N) incompressible and with the sap's eq 4,
    or the reason it did not converge."""
    from .membrane_press import Wall
    from .membrane_press import press_curve as theory

    w, f = sc.wall, sc.fluid
    wall = Wall(w.youngs_modulus / 3, w.thickness, w.A, w.B, w.beta)
    out: dict[str, list] = {}
    for name, kappa in (("incompressible", None), ("compressible", f.compression_modulus)):
        try:
            res = theory(sc.cell.size / 2, wall, sc.inflation.turgor, strains, kappa=kappa)
            out[name] = [r.force for r in res]
        except RuntimeError as exc:
            out[name] = [f"not converged: {exc}"]
    return out


def fig2b_3d(
    out: Path,
    speed: float = 1.0,
    max_strain: float = 0.45,
    turgor: float = 200e3,
    sets: Sequence[str] = (),
) -> dict:
    """Fig 2b in 3D: a spherical cell 62 um across when turgid (the slab's circle has
    the paper's square's area; a sphere of its diameter is not that), with Table 1's
    126 nm wall, inflated to the slab's Fig 2b turgor (200 kPa) and pressed between
    plates at ``speed`` (m/s) to ``max_strain``, uni- (B = 0) and bi-phasic (A 15, B
    0.9); force (N) against deformation (a fraction), beside the slab's Fig 2b (run
    here too) and the membrane theory where it converges. ``fig2b_3d.csv``,
    ``results.json``, ``fig2b_3d.png``."""
    from ..viz3d import plot_beside_slab

    out.mkdir(parents=True, exist_ok=True)
    slab_curves, slab = _fig2b_runs(out / "slab", FIG2B_SPEED, FIG2B_STRAIN, sets)
    slab_rows = {k: (c["strain"], c["force_top"]) for k, c in slab_curves.items()}
    curves, results = {}, {"slab": slab}
    grid = [e for e in (0.1, 0.2, 0.3, 0.4, max_strain) if e <= max_strain + 1e-12]
    for label, wall in (
        ("uni-phasic (B = 0)", {"B": 0.0}),
        ("bi-phasic (A = 15, B = 0.9)", {"A": 15.0, "B": 0.9}),
    ):
        sc = sphere_scenario(sets, 62e-6, turgor, wall, {"speed": speed, "max_strain": max_strain})
        eng = inflated(sc)
        c = press_curve(eng, sc)
        curves[label] = c
        force = 0.5 * (c["force_top"] + c["force_bottom"])
        results[label] = {
            "rest_diameter_um": sc.cell.size * 1e6,
            "particles": int(eng.model.n_particles),
            **{
                f"force_at_{round(e * 100)}pct_mN": float(np.interp(e, c["strain"], force)) * 1e3
                for e in grid
            },
            "turgor_at_end_kPa": float(c["mean_turgor"][-1]) / 1e3,
            "final_ke_ratio": float(c["ke_ratio"][-1]),
            "theory_force_mN": {
                k: [x * 1e3 if isinstance(x, float) else x for x in v]
                for k, v in membrane_theory(sc, grid).items()
            },
        }
    rows = [
        {
            "curve": name,
            "deformation": float(e),
            "force": float(0.5 * (ft + fb)),
            "force_top": float(ft),
            "force_bottom": float(fb),
            "turgor": float(p),
        }
        for name, c in curves.items()
        for e, ft, fb, p in zip(
            c["strain"], c["force_top"], c["force_bottom"], c["mean_turgor"], strict=True
        )
    ]
    write_csv(out / "fig2b_3d.csv", rows)
    plot_beside_slab(
        slab_rows,
        {k: (c["strain"], 0.5 * (c["force_top"] + c["force_bottom"])) for k, c in curves.items()},
        {k: (grid, v["theory_force_mN"]) for k, v in results.items() if k != "slab"},
        out / "fig2b_3d.png",
        speed,
    )
    write_results(out, results)
    return results
