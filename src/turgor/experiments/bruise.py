"""Bruise against impact energy: the figure sets ``bruise-susceptibility`` and
``bruise-temperature`` (docs/validation.md). Both run on the sweep machinery (dask,
one run per case, the turgid tissues from the cache), from the rupture scenario.

``bruise-susceptibility``: the 60-cell tissues (dense and sparse, mu0 and 100 mu0) hit
by an impactor (``plates.impactor_areal_mass``, docs/model.md 7) at 1, 2, 3.5 and 5 m/s,
and by a plate at the same constant speeds beside it: bruised area and depth against
absorbed energy, and per series (structure, viscosity, protocol) the bruise
susceptibility, whether the bruise grows with the energy and the bruise threshold.

``bruise-temperature``: the dense tissue hit by the same impactor at 2 m/s with the sap
at 1 and 20 deg C (``fluid.temperature``: only the viscosity follows it), each
temperature repeated with the start perturbed by round-off (``engine.perturbation``) to
measure the run-to-run spread first; the difference is resolved only where it exceeds
that spread. A drop, not a plate at constant speed: a constant 5 m/s to 25 % bruises all
60 cells at either temperature (docs/validation.md), so the bruise could not differ;
the 2 m/s drop bruises about half of them. ``--set`` overrides it (for the constant-speed
impact: ``plates.impactor_areal_mass=0``, ``plates.max_strain=0.25``,
``plates.speed=5``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..config import MU0
from ..output.files import write_json

if TYPE_CHECKING:
    import pandas as pd

SPEEDS = (1.0, 2.0, 3.5, 5.0)  # m/s
# kg/m^2: the dense tissue with rupture takes 0.3-0.6 uJ from a 5 m/s plate by 25 %
# strain at mu0 and 2.5 uJ at 100 mu0 (the sparse 1.7-2.2 uJ by 20 %; docs/paper runs of
# 2026-12-20), and this impactor brings M v0^2 / 2 = 0.375 uJ at 5 m/s (W 1 mm, z0
# 100 um), so its impacts end inside the slab
AREAL_MASS = 0.3
IMPACTOR_MAX_STRAIN = 0.5  # an impactor may go deeper than the plate's 25 % before it turns
BASE = "tissue-impact-rupture"
SWEEP_FOLDER = "sweep"  # the set's dask sweep, inside its --out (its runs in sweep/runs)
STRUCTURES = ("dense", "sparse")
FACTORS = (1, 100)
TEMPERATURES = (1.0, 20.0)  # deg C: the paper's section 3.3
TEMPERATURE_SPEED = 2.0  # m/s: the impactor of the temperature set, which bruises half the slab
TEMPERATURE_DROP = (
    f"plates.impactor_areal_mass={AREAL_MASS}",
    f"plates.max_strain={IMPACTOR_MAX_STRAIN}",
    f"plates.speed={TEMPERATURE_SPEED:g}",
)
REPEATS = 3  # perturbed repeats per temperature, for the spread
PERTURBATION = 1e-14  # m


def _sweep(out: Path, cases: list[dict], sets: Sequence[str], workers: int | None):
    """Run ``cases`` (``section.key: value`` each) on the base scenario with ``sets``."""
    from ..config import parse_override
    from ..sweeps import sweep

    fixed = {}
    for text in sets:
        path, value = parse_override(text)
        fixed[".".join(path)] = value
    spec = {"base": BASE, "set": fixed, "cases": cases}
    return sweep(spec, out / SWEEP_FOLDER, workers=workers, progress=True)


def _series_measures(rows: list[dict], z0: float) -> dict:
    """The bruise of one series of runs (by absorbed energy): per run the energy,
    area, depth, susceptibility; the series' susceptibility (least-squares slope of
    bruised volume on absorbed energy, through the origin, m^3/J), whether the bruised
    area grows with the energy at every step, and the bruise threshold (the least
    plate work at which a cell bruised; the least absorbed energy of a bruised run)."""
    rows = sorted(rows, key=lambda r: r["absorbed_energy"])
    e = np.array([r["absorbed_energy"] for r in rows])
    area = np.array([r["bruised_area"] for r in rows])
    slope = float(e @ (area * z0) / (e @ e)) if (e @ e) > 0 else float("nan")
    thresholds = [r["bruise_threshold_energy"] for r in rows]
    known = [t for t in thresholds if t is not None and t == t]
    bruised = [r["absorbed_energy"] for r in rows if r["bruised_cells"] > 0]
    return {
        "runs": rows,
        "susceptibility": slope,
        "bruise_grows_with_energy": bool(np.all(np.diff(area) >= 0)) if len(area) > 1 else None,
        "threshold_energy": min(known) if known else None,
        "least_bruising_energy": min(bruised) if bruised else None,
    }


KEEP = (
    "plates.speed",
    "status",
    "absorbed_energy",
    "impact_energy",
    "impact_absorbed_energy",
    "restitution",
    "contact_time",
    "bruised_cells",
    "bruised_area",
    "bruised_area_fraction",
    "bruise_depth",
    "bruise_width",
    "debonded_only_cells",
    "bruise_susceptibility",
    "bruise_threshold_energy",
    "impactor_left_tissue",
    "max_strain",
    "peak_force_top",
)


def _clean(row: dict) -> dict:
    out = {}
    for k in KEEP:
        v = row.get(k)
        if isinstance(v, np.generic):
            v = v.item()
        out[k] = None if isinstance(v, float) and v != v else v
    return out


def susceptibility_set(
    out: Path,
    sets: Sequence[str] = (),
    speeds: Sequence[float] = SPEEDS,
    factors: Sequence[int] = FACTORS,
    structures: Sequence[str] = STRUCTURES,
    areal_mass: float = AREAL_MASS,
    workers: int | None = None,
) -> dict:
    """The impactor series and the constant-speed impacts beside it (module); writes
    ``results.json`` and ``bruise_susceptibility.png`` into ``out``."""
    from ..config import load_scenario

    cases = []
    for st in structures:
        for f in factors:
            for v in speeds:
                common = {"tissue.structure": st, "fluid.viscosity": f * MU0, "plates.speed": v}
                cases.append(
                    {
                        **common,
                        "plates.impactor_areal_mass": areal_mass,
                        "plates.max_strain": IMPACTOR_MAX_STRAIN,
                    }
                )
                cases.append({**common, "plates.impactor_areal_mass": 0.0})
    table = _sweep(out, cases, sets, workers)
    z0 = load_scenario(BASE, list(sets)).cell.depth
    results = susceptibility_results(table, z0, areal_mass, speeds, structures, factors)
    series = results["series"]
    _plot(series, out / "bruise_susceptibility.png")
    write_json(out / "results.json", results)
    (out / "tables.md").write_text(susceptibility_tables(results))
    return {k: v for k, v in results.items() if k != "series"} | {
        name: s and {"susceptibility": s["susceptibility"], "grows": s["bruise_grows_with_energy"]}
        for name, s in series.items()
    }


def susceptibility_results(
    table: pd.DataFrame,
    z0: float,
    areal_mass: float = AREAL_MASS,
    speeds: Sequence[float] = SPEEDS,
    structures: Sequence[str] = STRUCTURES,
    factors: Sequence[int] = FACTORS,
) -> dict:
    """``results.json`` of ``bruise-susceptibility`` from its sweep's table (one row per
    run, as ``sweep/results.csv`` holds it; ``z0`` the slab's depth, m): per series
    (structure, viscosity, protocol: ``impactor`` where ``plates.impactor_areal_mass``
    > 0, else ``constant_speed``) the measures of its completed runs, None for a series
    with none (a table of a set stopped part way is tabulated as far as it got), and the
    count of runs that did not complete."""
    series = {}
    for st in structures:
        for f in factors:
            for mode, impactor in (("impactor", True), ("constant_speed", False)):
                pick = (
                    (table["tissue.structure"] == st)
                    & np.isclose(table["fluid.viscosity"], f * MU0)
                    & ((table["plates.impactor_areal_mass"] > 0) == impactor)
                    & (table["status"] == "completed")
                )
                rows = [_clean(r) for r in table[pick].to_dict("records")]
                series[f"{st}_{f}mu0_{mode}"] = _series_measures(rows, z0) if rows else None
    return {
        "areal_mass_kg_per_m2": areal_mass,
        "speeds_m_per_s": list(speeds),
        "series": series,
        "failed_runs": int((table["status"] != "completed").sum()),
    }


def _plot(series: dict, path: Path) -> None:
    """Bruised area (mm^2 of the slab's cross-section) and depth (um) against absorbed
    energy (uJ), one line per series."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_a, ax_d) = plt.subplots(1, 2, figsize=(10, 4))
    for name, s in series.items():
        if not s:
            continue
        e = [r["absorbed_energy"] * 1e6 for r in s["runs"]]
        style = "-o" if name.endswith("impactor") else "--s"
        ax_a.plot(e, [r["bruised_area"] * 1e6 for r in s["runs"]], style, label=name)
        ax_d.plot(e, [r["bruise_depth"] * 1e6 for r in s["runs"]], style, label=name)
    ax_a.set(xlabel="absorbed energy (uJ)", ylabel="bruised area (mm^2)")
    ax_d.set(xlabel="absorbed energy (uJ)", ylabel="bruise depth (um)")
    ax_a.legend(fontsize=7)
    fig.suptitle("bruise against absorbed energy (slab 100 um deep)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def temperature_set(
    out: Path,
    sets: Sequence[str] = (),
    temperatures: Sequence[float] = TEMPERATURES,
    repeats: int = REPEATS,
    workers: int | None = None,
) -> dict:
    """The dense tissue hit by the impactor of :data:`TEMPERATURE_DROP` (before ``sets``,
    which override it) with the sap at each of ``temperatures`` (deg C), each run
    ``1 + repeats`` times (the repeats perturbed by round-off, seeds 1..):
    per temperature the bruise's mean and spread (the largest distance of a perturbed
    run from the unperturbed one), and whether the temperatures differ by more than the
    spread (``resolved``). Writes ``results.json``."""
    cases = []
    for t in temperatures:
        for k in range(repeats + 1):
            case = {"fluid.temperature": float(t), "tissue.structure": "dense"}
            if k:
                case |= {"engine.perturbation": PERTURBATION, "seed": k}
            cases.append(case)
    sets = [*TEMPERATURE_DROP, *sets]
    table = _sweep(out, cases, sets, workers)
    results = temperature_results(table, temperatures, repeats, sets)
    write_json(out / "results.json", results)
    (out / "tables.md").write_text(temperature_table(results))
    return {"difference": results.get("difference")}


TEMPERATURE_KEYS = (
    "bruised_cells",
    "bruised_area",
    "bruise_depth",
    "absorbed_energy",
    "restitution",
    "peak_force_bottom",
)


def temperature_results(
    table: pd.DataFrame, temperatures: Sequence[float], repeats: int, sets: Sequence[str]
) -> dict:
    """``results.json`` of ``bruise-temperature`` from its sweep's table (one row per
    run, as ``sweep/results.csv`` holds it): per temperature the plain run's value of
    each of :data:`TEMPERATURE_KEYS` and its ``_spread`` (the largest distance of a
    perturbed run from it), and for two temperatures their ``difference``."""
    per: dict = {}
    for t in temperatures:
        rows = table[np.isclose(table["fluid.temperature"], t)]
        base = rows
        if "engine.perturbation" in rows:  # the unperturbed run of this temperature
            base = rows[rows["engine.perturbation"].fillna(0) == 0]
        entry: dict = {"runs": int(len(rows))}
        if "viscosity" in rows:
            entry["viscosity"] = float(base["viscosity"].iloc[0])
        for k in TEMPERATURE_KEYS:
            if k not in rows or rows[k].isna().all():  # restitution: impactors only
                continue
            v0 = float(base[k].iloc[0])
            entry[k] = v0
            entry[k + "_spread"] = float(np.max(np.abs(rows[k].to_numpy(float) - v0)))
        per[f"{t:g}C"] = entry
    results: dict = {
        "temperatures_C": list(temperatures),
        "sets": list(sets),
        "repeats": repeats,
        "by_temperature": per,
    }
    if len(temperatures) == 2:
        a, b = (per[f"{t:g}C"] for t in temperatures)
        results["difference"] = {
            k: {
                "value": a[k] - b[k],
                "spread": max(a[k + "_spread"], b[k + "_spread"]),
                "resolved": abs(a[k] - b[k]) > a[k + "_spread"] + b[k + "_spread"],
            }
            for k in TEMPERATURE_KEYS
            if k in a and k in b
        }
    return results


def _num(v, scale: float = 1.0, fmt: str = ".3g") -> str:
    """``v * scale`` formatted, or "-" where there is no number; significant digits
    (``g``) without an exponent from 0.001 to a million (2263, not 2.26e+03)."""
    if v is None or v != v:
        return "-"
    x = v * scale
    if fmt.endswith("g") and 1e-3 <= abs(x) < 1e6:
        return format(float(format(x, fmt)), "f").rstrip("0").rstrip(".")
    return format(x, fmt)


def susceptibility_tables(results: dict) -> str:
    """``tables.md`` of ``bruise-susceptibility``: per series (structure, viscosity,
    protocol) its runs by speed, then the series' measures, in the units the docs use
    (nJ, um, m^3/J)."""
    head = (
        "| speed (m/s) | impact energy (nJ) | absorbed (nJ) | e | deepest strain | "
        "bruised cells (share) | depth (um) | width (um) | susceptibility (m^3/J) | "
        "first bruise at (nJ) |\n|---|---|---|---|---|---|---|---|---|---|"
    )
    parts, summary = [], []
    for name, s in results["series"].items():
        if not s:
            continue
        rows = [head]
        for r in sorted(s["runs"], key=lambda r: r["plates.speed"]):
            share = _num(r["bruised_area_fraction"], 100, ".0f")
            rows.append(
                f"| {r['plates.speed']:g} | {_num(r['impact_energy'], 1e9)} | "
                f"{_num(r['absorbed_energy'], 1e9)} | {_num(r['restitution'], 1, '.2f')} | "
                f"{_num(r['max_strain'], 100, '.1f')} % | {r['bruised_cells']} ({share} %) | "
                f"{_num(r['bruise_depth'], 1e6, '.0f')} | {_num(r['bruise_width'], 1e6, '.0f')} | "
                f"{_num(r['bruise_susceptibility'])} | "
                f"{_num(r['bruise_threshold_energy'], 1e9)} |"
            )
        parts.append(f"**{name}**\n\n" + "\n".join(rows))
        grows = {True: "yes", False: "no", None: "-"}[s["bruise_grows_with_energy"]]
        summary.append(
            f"| {name} | {_num(s['susceptibility'])} | {grows} | "
            f"{_num(s['threshold_energy'], 1e9)} | {_num(s['least_bruising_energy'], 1e9)} |"
        )
    table = (
        "| series | susceptibility (m^3/J, slope through 0) | bruise grows with energy | "
        "least plate work at a first bruise (nJ) | least absorbed energy of a bruised run "
        "(nJ) |\n|---|---|---|---|---|\n" + "\n".join(summary)
    )
    failed = results.get("failed_runs", 0)
    return "\n\n".join([table, *parts]) + f"\n\nRuns that did not complete: {failed}.\n"


def temperature_table(results: dict) -> str:
    """``tables.md`` of ``bruise-temperature``: per temperature the unperturbed run's
    numbers and their spread over the perturbed repeats, then the difference and
    whether it is resolved (larger than the two spreads together)."""
    keys = (
        ("bruised_cells", "bruised cells", 1.0),
        ("bruised_area", "bruised area (mm^2)", 1e6),
        ("bruise_depth", "bruise depth (um)", 1e6),
        ("absorbed_energy", "absorbed energy (nJ)", 1e9),
        ("restitution", "restitution e", 1.0),
        ("peak_force_bottom", "peak force, bottom (mN)", 1e3),
    )
    temps = [f"{t:g}C" for t in results["temperatures_C"]]
    per = results["by_temperature"]
    head = "| | " + " | ".join(temps) + " | difference | resolved |"
    rows = [head, "|---" * (len(temps) + 3) + "|"]
    visc = " | ".join(_num(per[t].get("viscosity"), 1e3, ".3f") for t in temps)
    rows.append(f"| sap viscosity (mPa s) | {visc} | | |")
    diff = results.get("difference") or {}
    for k, label, scale in keys:
        if not any(k in per[t] for t in temps):
            continue
        cells = " | ".join(
            f"{_num(per[t].get(k), scale)} +- {_num(per[t].get(k + '_spread'), scale, '.2g')}"
            for t in temps
        )
        d = diff.get(k)
        dv = _num(d["value"], scale) if d else "-"
        res = ("yes" if d["resolved"] else "no") if d else "-"
        rows.append(f"| {label} | {cells} | {dv} | {res} |")
    n = per[temps[0]]["runs"] if temps else 0
    return "\n".join(rows) + (
        f"\n\n+- is the spread: the largest distance of {n - 1} perturbed repeats from the "
        "unperturbed run. Resolved: the difference exceeds the two spreads together.\n"
    )
