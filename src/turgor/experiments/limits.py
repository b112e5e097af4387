"""The limits a run must keep: how near its wall's limit point a cell holds Laplace's
law, and which resolutions run (docs/model.md 3 and 7).

:func:`laplace` inflates the circular and the square single cell to fractions of their
wall's limit point (``plausibility.wall_limit_point``) and measures Laplace's law on the
wall load. :func:`run` maps the resolutions: the single square cell inflated over a grid
of fluid and wall resolution, turgor and viscosity. Each case builds the
``cell-inflate`` cell with its keys changed and inflates it, the engine stepped directly
so that the checks of ``plausibility.check_plausible`` (which the map sets) do not
refuse the cases outside them. A case "runs" when the inflation converges with no fluid
particle outside its wall; otherwise the table gives how it ended and when.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..config import load_scenario
from ..output.files import write_json
from ..plausibility import smoothing_ratio

FLUID = (120, 150, 180, 210, 250, 500)
WALL = (60, 100, 200)
TURGOR = (100e3, 200e3)
VISCOSITY = (1e-3, 0.1)


def case(
    fluid: int, wall: int, turgor: float, viscosity: float, overrides: tuple[str, ...] = ()
) -> dict:
    """Inflate one cell (other keys changed by ``overrides``); how it ended
    (``converged``, ``not_converged`` or ``unstable``), its simulated time (s), leaked
    fluid particles and the diagnosis if any."""
    from ..construct import build
    from ..engine import Engine, SimulationUnstable
    from ..observe import leaked_fluid
    from ..run import inflation_stage

    sc = load_scenario(
        "cell-inflate",
        [
            f"cell.fluid_particles={fluid}",
            f"cell.wall_particles={wall}",
            f"inflation.turgor={turgor}",
            f"fluid.viscosity={viscosity}",
            "engine.threads=1",
            *overrides,
        ],
    )
    model, state = build(sc)
    eng = Engine(model, state, skin=sc.engine.skin, threads=1)
    stage = inflation_stage(sc)
    row = {
        "fluid_particles": fluid,
        "wall_particles": wall,
        "turgor": turgor,
        "viscosity": viscosity,
        "smoothing_over_spacing": smoothing_ratio(sc),
        "n_fluid": int(model.topology.cell_n_fluid[0]),
    }
    try:
        res = stage.run(eng)
        row |= {"status": res.status, "time": res.time, "diagnosis": ""}
    except SimulationUnstable as exc:
        row |= {"status": "unstable", "time": eng.state.time, "diagnosis": str(exc)}
    row["leaked"] = len(leaked_fluid(eng.model, eng.state))
    row["runs"] = row["status"] == "converged" and row["leaked"] == 0
    return row


LIMIT_FRACTIONS = (0.25, 0.5, 0.75, 0.9)


def laplace_case(name: str, fraction: float, overrides: tuple[str, ...] = ()) -> dict:
    """Inflate the scenario ``name``'s cell (keys changed by ``overrides``, e.g.
    ``("engine.integrator=one-pass",)``) to ``fraction`` of its wall's limit-point
    turgor; Laplace's law ``T = P R h`` on the wall load (observe.laplace_error)."""
    from ..construct import build
    from ..engine import Engine
    from ..observe import cell_table, laplace_error, leaked_fluid
    from ..plausibility import wall_limit_point
    from ..run import inflation_stage

    p_max, lam_max = wall_limit_point(load_scenario(name, list(overrides)))
    keys = [f"inflation.turgor={fraction * p_max}", "engine.threads=1", *overrides]
    sc = load_scenario(name, keys)
    model, state = build(sc)
    eng = Engine(model, state, skin=sc.engine.skin, threads=1)
    res = inflation_stage(sc).run(eng)
    cells = cell_table(eng.model, eng.state, eng.work, eng.nl)
    return {
        "scenario": name,
        "fraction": fraction,
        "turgor_target": fraction * p_max,
        "limit_turgor": p_max,
        "limit_stretch": lam_max,
        "status": res.status,
        "time": res.time,
        "turgor": float(cells["turgor"][0]),
        "mean_stretch": float((res.turgid_lengths / eng.model.topology.bond_l0).mean()),
        "laplace_relative_error": float(laplace_error(cells, sc.cell.wall_particles, "turgor")[0]),
        "leaked": len(leaked_fluid(eng.model, eng.state)),
    }


def laplace(out: Path, jobs: int = 2, sets: Sequence[str] = ()) -> list[dict]:
    """:func:`laplace_case` (with ``sets``) for the circle and the square at each of
    ``LIMIT_FRACTIONS``; rows written to ``out/laplace.json``."""
    out.mkdir(parents=True, exist_ok=True)
    cases = [
        (n, f, tuple(sets)) for n in ("circle-inflate", "cell-inflate") for f in LIMIT_FRACTIONS
    ]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        rows = list(pool.map(laplace_case, *zip(*cases, strict=True)))
    write_json(out / "laplace.json", {"cases": rows})
    return rows


def laplace_table(rows: list[dict]) -> str:
    md = [
        "| cell | share of the limit | turgor target / reached | mean stretch | Laplace "
        "`T = P R h` | converged after | leaked |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        cell = "circle, D = 112.8 um" if r["scenario"] == "circle-inflate" else "square, a = 100 um"
        md.append(
            f"| {cell} (limit {r['limit_turgor'] / 1e3:.1f} kPa at {r['limit_stretch']:.3f}) "
            f"| {r['fraction'] * 100:.0f} % | {r['turgor_target'] / 1e3:.1f} / "
            f"{r['turgor'] / 1e3:.1f} kPa | {r['mean_stretch']:.4f} | "
            f"**{r['laplace_relative_error'] * 100:+.2f} %** | "
            + (f"{r['time'] * 1e6:.0f} us" if r["status"] == "converged" else r["status"])
            + f" | {r['leaked']} |"
        )
    return "\n".join(md)


def grid() -> list[tuple]:
    return list(itertools.product(FLUID, WALL, TURGOR, VISCOSITY))


def run(out: Path, jobs: int = 2, sets: Sequence[str] = ()) -> list[dict]:
    """The resolution map: every case of :func:`grid` (other keys changed by ``sets``),
    ``jobs`` at a time (one thread each); rows written to ``out/resolution.json``."""
    out.mkdir(parents=True, exist_ok=True)
    cases = [(*c, tuple(sets)) for c in grid()]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        rows = list(pool.map(case, *zip(*cases, strict=True)))
    write_json(out / "resolution.json", {"cases": rows})
    return rows


def table(rows: list[dict]) -> str:
    """Markdown: one row per fluid resolution, one column per (wall, turgor, viscosity);
    a cell reads ``runs`` (with the converged time) or how and when the case ended."""
    cols = sorted({(r["wall_particles"], r["turgor"], r["viscosity"]) for r in rows})
    by = {(r["fluid_particles"], r["wall_particles"], r["turgor"], r["viscosity"]): r for r in rows}
    head = [f"{w} wall, {p / 1e3:g} kPa, {mu * 1e3:g} mPa s" for w, p, mu in cols]
    md = [
        "| fluid particles (s/dx) | " + " | ".join(head) + " |",
        "|---|" + "---|" * len(cols),
    ]
    for f in sorted({r["fluid_particles"] for r in rows}):
        some = next(r for r in rows if r["fluid_particles"] == f)
        cells = []
        for w, p, mu in cols:
            r = by.get((f, w, p, mu))
            if r is None:
                cells.append("")
                continue
            t = f"{r['time'] * 1e6:.0f} us"
            if r["runs"]:
                cells.append(f"runs ({t})")
            elif r["status"] == "unstable":
                cells.append(f"**unstable at {t}**")
            else:
                cells.append(f"**{r['status']}, {r['leaked']} leaked ({t})**")
        md.append(f"| {f} ({some['smoothing_over_spacing']:.2f}) | " + " | ".join(cells) + " |")
    return "\n".join(md)
