"""``turgor bench``: particle-steps per second of the full step (binning, every SPH and
DEM term, bonds, integration; no I/O).

Cases:
  fluid  SPH only: a free block of 190 x 190 = 36,100 fluid particles, spacing 4.5 um,
         s = 5 um (comparable with other SPH codes)
  fluid3d the same fluid in 3D: a free cube of 33^3 = 35,937 particles on a 4.5 um
         simple cubic lattice, the 3D kernel, the same step
  sphere the 3D cell: a 100 um sphere (2,252 wall nodes of the wall's own mass at 4 um,
         6,763 fluid particles), built at the free sphere's stretch and the fluid's
         density for 150 kPa (not inflated: the bench measures the step), its top plate
         moving down at 5 m/s
  cells  60 square cells side by side (6 x 10, walls 2 um apart; 35,040 particles),
         inflating (osmosis on), with every term of the engine
  impact the default dense tissue (``tissue-impact``: 60 cells, 35,040 particles, 2,531
         lamella bonds), turgid, its top plate moving down at 5 m/s: every term, the
         lamella, both plates and the neighbour rebuilds that the motion causes. The
         turgid tissue comes from the cache; if it has none it is inflated once
         (``turgor run tissue-inflate``, several minutes, with progress)
  scale  the same dense tissue at 6 x 10, 12 x 20 and 24 x 40 cells (35k to 560k
         particles) under the 5 m/s plate, each size in its own process (peak memory
         never falls within one): particle-steps/s, neighbour-list build time and peak
         memory. It measures the step, not the physics, so it does not inflate (hours at
         24 x 40): each tissue starts as built, its fluid compressed to the Tait density
         of the target turgor (``start_turgid_density``), which its walls hold for the
         bench's few hundred steps

``--json`` prints one JSON object instead of lines: a key per case run (``fluid``,
``cells``, ``impact``: ``particle_steps_per_s``, ``min``, ``max``, ``particles``...;
``scale``: a list of ``{"cells", "particles", "particle_steps_per_s",
"peak_rss_bytes", ...}``).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from .build import build_cell_grid, build_fluid_block
from .config import Scenario, scenario_from_dict
from .construct import build as build_system
from .engine import Engine
from .engine.neighbours import build_neighbour_list
from .engine.passes import (
    cell_geometry,
    cell_means,
    continuity,
    drift,
    equation_of_state,
    reads_cell_means,
)
from .model import FLUID
from .physics.fluid import tait_density

SCALE_SIZES = ((6, 10), (12, 20), (24, 40))  # rows x columns of ``--case scale``


def _tissue_overrides(threads: int, rows: int, columns: int) -> list[str]:
    return [f"engine.threads={threads}", f"tissue.rows={rows}", f"tissue.columns={columns}"]


def turgid_impact(
    threads: int = 0, turgid: Path | None = None, rows: int = 6, columns: int = 10
) -> Engine:
    """The ``tissue-impact`` scenario's engine (``rows`` x ``columns`` cells) at its turgid
    state, plates moving; inflated once (``tissue-inflate`` at that size) if the cache has
    no turgid state for it."""
    from .config import load_scenario
    from .protocols import Press
    from .run import build, run_scenario
    from .turgid import cache_path, load_turgid

    keys = _tissue_overrides(threads, rows, columns)
    sc = load_scenario("tissue-impact", keys)
    path = turgid or cache_path(sc)
    if not path.exists():
        print(
            f"bench impact: no turgid tissue in the cache ({path}); inflating it once",
            file=sys.stderr,
        )
        with tempfile.TemporaryDirectory() as tmp:
            # progress as any run gives it: rewritten in place on a terminal, lines if piped
            run_scenario(load_scenario("tissue-inflate", keys), Path(tmp) / "inflate")
    eng = build(sc)
    load_turgid(path, sc, eng)
    Press(sc.plates, sc.failure).begin(eng)
    return eng


def start_turgid_density(eng: Engine, pressure: float) -> None:
    """Compress every cell's fluid, as built, to the Tait density of ``pressure`` (Pa):
    areal density and mass scaled alike, so the particles keep their volumes."""
    p, s = eng.model.params, eng.state
    fluid = eng.model.topology.particle_kind == FLUID
    ratio = tait_density(pressure, p.rho0, p.kappa, p.p0) / p.rho0
    s.rho_star[fluid] *= ratio
    s.mass[fluid] *= ratio
    eng.refresh()
    eng.estimate_velocity()


def scale_engine(rows: int, columns: int, threads: int = 0) -> Engine:
    """The dense ``tissue-impact`` tissue at ``rows`` x ``columns`` cells for the scale
    bench: as built, fluid at the target turgor's density, the top plate at 5 m/s."""
    from .config import load_scenario
    from .protocols import Press
    from .run import build

    sc = load_scenario("tissue-impact", _tissue_overrides(threads, rows, columns))
    eng = build(sc)
    start_turgid_density(eng, sc.inflation.turgor)
    Press(sc.plates, sc.failure).begin(eng)
    return eng


def build_list(eng: Engine):
    """A neighbour list of the engine's state now, as its rebuilds make it (the engine's
    own list untouched)."""
    t = eng.model.topology
    return build_neighbour_list(
        eng.state.pos, t.particle_kind, t.particle_cell, eng.cut_ff, eng.cut_w,
        eng.cut_wf(), eng.skin, eng.pair_dtype, eng.list_chunks,
    )  # fmt: skip


def neighbour_build_time(eng: Engine, reps: int = 3) -> float:
    """Median seconds of one neighbour-list build at the engine's state."""
    times = []
    for _ in range(reps + 1):
        t0 = time.perf_counter()
        build_list(eng)
        times.append(time.perf_counter() - t0)
    return float(np.median(times[1:]))  # the first may compile


def peak_rss_bytes() -> int:
    """This process's peak resident memory in bytes (Linux reports kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def scale_point(rows: int, columns: int, steps: int) -> dict:
    """One size of the scale bench, measured in this process."""
    t0 = time.perf_counter()
    eng = scale_engine(rows, columns)
    setup = time.perf_counter() - t0
    rate, lo, hi = measure(eng, steps)
    n = eng.model.n_particles
    rss = peak_rss_bytes()
    return {
        "cells": rows * columns,
        "rows": rows,
        "columns": columns,
        "particles": n,
        "particle_steps_per_s": rate,
        "min": lo,
        "max": hi,
        "neighbour_build_s": neighbour_build_time(eng),
        "rebuilds": eng.rebuilds,
        "steps": eng.state.step,
        "setup_s": setup,
        "peak_rss_bytes": rss,
        "peak_rss_bytes_per_particle": rss / n,
        "pid": os.getpid(),
    }


def scale(steps: int, sizes=SCALE_SIZES) -> list[dict]:
    """The scale bench: each size in a fresh interpreter, as peak memory never falls."""
    out = []
    for rows, columns in sizes:
        code = (
            "import json, sys; from turgor.bench import scale_point; "
            f"print(json.dumps(scale_point({rows}, {columns}, {steps})))"
        )
        res = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=False
        )
        if res.returncode != 0:
            raise RuntimeError(
                f"bench scale {rows} x {columns}: exit {res.returncode}\n{res.stderr[-2000:]}"
            )
        out.append(json.loads(res.stdout.strip().splitlines()[-1]))
    return out


def sphere_engine(threads: int = 0, turgor: float = 150e3, speed: float = 5.0) -> Engine:
    """The bench's 3D cell (``--case sphere``): the 100 um sphere at the stretch that
    holds ``turgor`` (Pa; the bi-phasic wall's free sphere, physics/membrane.py), its
    fluid at that turgor's Tait density, between plates touching its poles, the top one
    moving down at ``speed`` (m/s)."""
    from .build import build_sphere_cell
    from .physics.membrane import sphere_stretch

    sc = Scenario()
    w, r0 = sc.wall, 50e-6
    lam = sphere_stretch(turgor, r0, w.youngs_modulus / 3.0, w.thickness, w.A, w.B, w.beta)
    model, state = build_sphere_cell(sc, r0, stretch=lam, pressure=turgor)
    nodes = model.topology.particle_kind != FLUID
    state.plate_y[:] = state.pos[nodes, 1].min(), state.pos[nodes, 1].max()
    model = model.with_params(plates=True, plate_v=-speed, lp=0.0)
    return Engine(model, state, skin=sc.engine.skin, threads=threads)


def make_case(case: str, threads: int = 0, turgid: Path | None = None) -> Engine:
    if case == "impact":
        return turgid_impact(threads, turgid)
    sc = Scenario()
    if case == "cell":
        sc = scenario_from_dict({"cell": {"shape": "circle", "size": 112.8e-6}})
        model, state = build_system(sc)
        model = model.with_params(lp=sc.inflation.conductivity)
    elif case == "fluid":
        model, state = build_fluid_block(sc, 190, 4.5e-6)
    elif case == "fluid3d":
        model, state = build_fluid_block(sc, 33, 4.5e-6, dim=3)
    elif case == "sphere":
        return sphere_engine(threads)
    elif case in ("cells", "tissue"):
        model, state = build_cell_grid(sc, 6, 10, gap=2e-6)
        model = model.with_params(lp=sc.inflation.conductivity)
    else:
        raise ValueError(f"unknown bench case {case!r}")
    return Engine(model, state, skin=sc.engine.skin, threads=threads)


def measure(eng: Engine, steps: int, repeats: int = 5) -> tuple[float, float, float]:
    """(median, min, max) particle-steps per second over ``repeats`` runs of ``steps``
    steps each, after a warm-up. The spread is reported because a shared host makes
    single runs vary by +-15 %."""
    eng.run(20)  # compile (cached) and warm up
    rates = []
    for _ in range(repeats):
        eng.wall_time, eng.steps_run = 0.0, 0
        eng.run(steps)
        rates.append(eng.particle_steps_per_s)
    return float(np.median(rates)), min(rates), max(rates)


def stage_times(eng: Engine, reps: int = 50) -> dict[str, float]:
    """Seconds per step of each stage, each called ``reps`` times from Python."""
    m, s, w = eng.model, eng.state, eng.work
    t, p = m.topology, m.params
    nl = eng.nl
    _, cr = cell_means(t.particle_kind, t.particle_cell, w.press, w.rho, m.n_cells)
    vel_new, pos = w.vel_new.copy(), s.pos.copy()
    force_prev, vel_est = w.force.copy(), w.vel_est.copy()  # drift writes them (one-pass)
    stages = {
        "cell_geometry": lambda: cell_geometry(
            s.pos,
            t,
            p,
            eng.wall_alive,
            s.cell_open_depth,
            w.cell_perimeter,
            w.cell_area,
            w.cell_depth,
            w.cell_surface,
        ),
        "equation_of_state": lambda: equation_of_state(
            s.rho_star,
            t.particle_kind,
            t.particle_cell,
            w.cell_depth,
            s.cell_open_depth,
            p,
            w.rho,
            w.press,
            w.p_over_rho2,
        ),
        "forces_and_kick": eng.refresh,
        "cell_means": lambda: cell_means(
            t.particle_kind, t.particle_cell, w.press, w.rho, m.n_cells
        ),
        "continuity": lambda: continuity(
            nl,
            s.pos,
            w.vel_new,
            s.mass,
            w.rho,
            w.press,
            s.rho_star,
            w.cell_surface,
            w.cell_turgor,
            cr,
            w.cell_drain,
            s.cell_open_depth,
            t,
            p,
            w.drho_pairs,
            w.drho_star,
            w.dmass,
            w.ddrain,
            w.tri_normal,
        ),
        "drift": lambda: drift(
            0.0,
            pos,
            vel_new.copy(),
            vel_new,
            s.rho_star.copy(),
            s.mass.copy(),
            w.drho_star,
            w.dmass,
            w.ddrain,
            s.sap_osmotic.copy(),
            s.sap_drained.copy(),
            w.pos_at_build,
            1e9,
            p,
            w.force,
            force_prev,
            vel_est,
        ),
        "neighbour_list (per build)": lambda: build_list(eng),
    }
    if not reads_cell_means(p):
        del stages["cell_means"]  # the step skips them (engine/core.py)
    out = {}
    for name, fn in stages.items():
        fn()
        t0 = time.perf_counter()
        for _ in range(reps):
            fn()
        out[name] = (time.perf_counter() - t0) / reps
    # forces_and_kick includes geometry and EOS; report the pair pass alone
    out["forces_and_kick"] -= out["cell_geometry"] + out["equation_of_state"]
    return out


def use_integrator(eng: Engine, integrator: str) -> None:
    """Step ``eng`` with ``integrator`` (``engine.integrator``: "two-pass" or "one-pass")
    from its state now (docs/model.md 8): the same start for both, e.g. the cached turgid
    tissue, whichever scheme inflated it."""
    eng.model = eng.model.with_params(one_pass=integrator == "one-pass")
    eng.refresh()
    eng.estimate_velocity()


def _scale_line(r: dict) -> str:
    return (
        f"scale {r['rows']} x {r['columns']}: {r['particle_steps_per_s']:.3g} particle-steps/s "
        f"(median of 5; {r['min']:.3g}-{r['max']:.3g})  (N = {r['particles']}, "
        f"neighbour list {r['neighbour_build_s'] * 1e3:.0f} ms per build, "
        f"{r['rebuilds']} rebuilds in {r['steps']} steps, peak memory "
        f"{r['peak_rss_bytes'] / 2**20:.0f} MiB = {r['peak_rss_bytes_per_particle']:.0f} "
        f"B/particle)"
    )


def main(
    case: str = "all",
    steps: int = 300,
    stages: bool = False,
    turgid: Path | None = None,
    integrator: str = "two-pass",
    as_json: bool = False,
) -> int:
    cases = ["fluid", "cells", "impact"] if case == "all" else [case]
    threads = numba.config.NUMBA_NUM_THREADS
    report: dict = {"threads": threads, "precision": "float64", "integrator": integrator}
    for c in cases:
        if c == "scale":
            report["scale"] = scale(steps)
            if not as_json:
                for r in report["scale"]:
                    print(_scale_line(r))
            continue
        eng = make_case(c, turgid=turgid)
        use_integrator(eng, integrator)
        rate, lo, hi = measure(eng, steps)
        n = eng.model.n_particles
        nbr = len(eng.nl.idx) / n
        report[c] = {
            "particle_steps_per_s": rate,
            "min": lo,
            "max": hi,
            "particles": n,
            "listed_neighbours_per_particle": nbr,
            "rebuilds": eng.rebuilds,
            "steps": eng.state.step,
        }
        if not as_json:
            print(
                f"{c}: {rate:.3g} particle-steps/s (median of 5; {lo:.3g}-{hi:.3g})  "
                f"(N = {n}, float64, {threads} threads, {integrator}, "
                f"{nbr:.1f} listed neighbours/particle, {eng.rebuilds} list rebuilds in "
                f"{eng.state.step} steps)"
            )
        if stages:
            st = stage_times(eng)
            per_step = eng.wall_time / max(eng.steps_run, 1)
            report[c]["stages_s"] = st | {"full_step": per_step}
            if not as_json:
                for name, sec in st.items():
                    print(f"    {name:28s} {sec * 1e3:8.3f} ms")
                print(f"    {'full step (measured)':28s} {per_step * 1e3:8.3f} ms")
    if as_json:
        print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(stages=True))
