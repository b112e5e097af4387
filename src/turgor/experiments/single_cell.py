"""Single-cell experiments of the paper: Fig 2b (compression, uni- vs bi-phasic wall),
Fig 7 (fluid velocities in an impacted cell at 7 % strain) and the rate check that
makes the accelerated quasi-static protocol trustworthy."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..output.files import write_csv
from ..output.triggers import AtStrains
from ..viz import plot_force_strain, plot_snapshot
from .common import circle_scenario, fork, inflated, press_curve, write_curves, write_results

KEYS = ["strain", "force_top", "force_bottom", "stress", "mean_turgor", "ke_ratio", "max_stretch"]


def fig2b(
    out: Path, speed: float = 0.2, max_strain: float = 0.45, sets: Sequence[str] = ()
) -> dict:
    """Compress a circular cell (112.8 um, 200 kPa) to 45 % with a uni-phasic (B = 0)
    and a bi-phasic (A = 15, B = 0.9) wall; force against fractional deformation.
    ``sets``: overrides of every run's keys (as for all experiments here)."""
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
    return results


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
