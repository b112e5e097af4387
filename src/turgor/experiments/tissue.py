"""Tissue experiments of the paper (sections 3.1-3.2): quasi-static compression (Fig 5b),
5 m/s impacts at four viscosities (Fig 6), the tissue-scale rate check, and the paper's
claims measured on their curves (docs/validation.md defines each measure).

Every run is an ordinary run folder under the figure's folder (``turgor run`` would
write the same), started with ``--resume`` semantics: a set that was interrupted
continues where it stopped, and a finished run is not run again. The turgid tissues
come from the cache (inflated by the first run that needs one) or from files given.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import MU0, Scenario, apply_overrides, read_scenario_file, scenario_from_dict
from ..output.files import write_json
from ..turgid import keys_that_differ
from ..viz import plot_curves
from .common import write_results

FACTORS = (1, 10, 100, 1000)  # impact viscosities, x mu0 (Fig 6)
STRUCTURES = ("dense", "sparse")
WINDOW = (0.05, 0.25)  # strain range over which the claims are measured
ONSET_FRACTION = 0.1  # lag: strain where F_bottom first reaches this share of F_qs(25 %)


def tissue_scenario(protocol: str, overrides: Sequence[str] = ()) -> Scenario:
    """The built-in ``tissue-<protocol>`` scenario with ``--set``-style overrides."""
    raw = read_scenario_file(f"tissue-{protocol}")
    return scenario_from_dict(apply_overrides(raw, list(overrides)))


def inflate_scenario(structure: str, sets: Sequence[str] = ()) -> Scenario:
    """The inflation of the ``structure`` tissue with ``sets``: one definition, so that
    Fig 3-4 and ``turgor validate`` name the same content-addressed run."""
    return tissue_scenario("inflate", [*sets, f"tissue.structure={structure}"])


def matching_turgid(files: Iterable[Path], sc: Scenario) -> Path | None:
    """The first of ``files`` made from ``sc``'s shaping keys (docs/outputs.md), else None."""
    for f in files:
        try:
            with np.load(f, allow_pickle=False) as d:
                if not keys_that_differ(json.loads(str(d["shaped_by"])), sc):
                    return Path(f)
        except (OSError, KeyError, ValueError):
            continue
    return None


@dataclass(frozen=True)
class Store:
    """A folder of content-addressed runs (see :func:`run_one`). With ``defer`` a run
    that is not finished there is not run but raised as :class:`Pending`, for a caller
    that runs it elsewhere and calls the set again (``turgor paper --jobs``)."""

    path: Path
    defer: bool = False


class Pending(Exception):
    """Runs a set needs that its deferring :class:`Store` does not hold finished:
    ``runs`` is a list of (scenario, run folder, turgid file or None)."""

    def __init__(self, runs: list[tuple[Scenario, Path, Path | None]]):
        super().__init__(", ".join(str(f) for _, f, _ in runs) + ": not run yet")
        self.runs = runs


FINISHED = ("completed", "failed", "not_converged")


def run_one(
    sc: Scenario, out: Path, turgid: Sequence[Path] = (), store: Path | Store | None = None
) -> dict:
    """Run (or resume, or just read back) one scenario into ``out``; its summary. A run
    that failed or did not converge raises RuntimeError; one stopped by a signal
    (checkpointed) raises KeyboardInterrupt, so the whole set stops with it.

    With a ``store`` (a folder, or a :class:`Store`) the run is content-addressed: it
    lives in ``store/<name>-<key>`` (:func:`turgor.lifecycle.run_key`: the resolved
    scenario, the code, the turgid file) and ``out`` is a symbolic link to it, so every
    set that needs the same run finds it finished (``turgor paper``)."""
    from ..lifecycle import read_status, run_key
    from ..run import run_scenario

    start = matching_turgid(turgid, sc)
    if not isinstance(store, Store):
        store = Store(store) if store is not None else None
    if store is not None:
        real = store.path / f"{sc.name}-{run_key(sc, start)}"
        if out.is_symlink() and out.resolve() != real.resolve():
            out.unlink()  # a link left by another code version or scenario
        if not out.is_symlink():
            if out.exists():
                raise RuntimeError(f"{out}: a run folder of its own; the store links here")
            real.mkdir(parents=True, exist_ok=True)
            out.parent.mkdir(parents=True, exist_ok=True)
            out.symlink_to(os.path.relpath(real, out.parent), target_is_directory=True)
        out = real
        if store.defer and read_status(real) not in FINISHED:
            raise Pending([(sc, real, start)])
    if read_status(out) in ("failed", "not_converged"):  # e.g. a run another set needed
        return _ended(out, json.loads((out / "summary.json").read_text()))
    return _ended(out, run_scenario(sc, out, turgid=start, resume=True, unused_keys="note"))


def _ended(out: Path, summary: dict) -> dict:
    """``summary`` if its run completed; else the error :func:`run_one` raises."""
    if summary["status"] != "completed":
        if summary["status"] == "interrupted":
            raise KeyboardInterrupt(f"{out}: interrupted (checkpoint written)")
        raise RuntimeError(f"{out}: run ended {summary['status']}: {summary.get('diagnosis', '')}")
    return summary


def run_all(
    runs: dict[str, tuple[Scenario, Path]],
    turgid: Sequence[Path] = (),
    store: Path | Store | None = None,
) -> dict[str, dict]:
    """:func:`run_one` for each ``label: (scenario, folder)``; the summaries by label.
    With a deferring store, every run not finished is raised at once in one
    :class:`Pending`, so that all of them can run beside each other."""
    summaries, pending = {}, []
    for label, (sc, folder) in runs.items():
        try:
            summaries[label] = run_one(sc, folder, turgid, store)
        except Pending as p:
            pending += p.runs
    if pending:
        raise Pending(pending)
    return summaries


def read_curve(folder: Path) -> dict[str, np.ndarray]:
    """Columns of a press run's ``timeseries.csv`` as float arrays."""
    data = np.genfromtxt(folder / "timeseries.csv", delimiter=",", names=True)
    return {k: np.asarray(data[k], dtype=float) for k in data.dtype.names}


def at(curve: dict[str, np.ndarray], key: str, strain: np.ndarray) -> np.ndarray:
    return np.interp(strain, curve["strain"], curve[key])


def grid() -> np.ndarray:
    return np.linspace(WINDOW[0], WINDOW[1], 81)


def rate_difference(fast: dict, slow: dict, key: str = "stress", start=WINDOW[0]) -> float:
    """max |fast/slow - 1| of ``key`` from ``start`` to the end of the claims window (the
    slower run is the reference)."""
    g = grid()
    g = g[g >= start - 1e-12]
    return float(np.abs(at(fast, key, g) / at(slow, key, g) - 1.0).max())


def rms_deviation(impact: dict, qs: dict, key: str = "force_bottom") -> float:
    """RMS of (F_impact - F_qs) over the window (N)."""
    g = grid()
    return float(np.sqrt(np.mean((at(impact, key, g) - at(qs, key, g)) ** 2)))


def smoothed(curve: dict, key: str = "stress", width: int = 11) -> dict:
    """``curve`` with ``key`` averaged over ``width`` records (11: 2.5 % strain), the
    strain taken at each window's centre."""
    k = np.ones(width) / width
    half = width // 2
    return {"strain": curve["strain"][half:-half], key: np.convolve(curve[key], k, "valid")}


def oscillation(impact: dict, qs: dict, key: str = "force_bottom") -> float:
    """RMS of (F_impact - F_qs) over the window, over the mean of F_qs there."""
    return rms_deviation(impact, qs, key) / float(at(qs, key, grid()).mean())


def mean_force(curve: dict, key: str = "force_bottom") -> float:
    """Mean of ``key`` over the claims window (N)."""
    return float(at(curve, key, grid()).mean())


def onset_strain(impact: dict, qs: dict, key: str = "force_bottom") -> float:
    """First strain where the transmitted force reaches ONSET_FRACTION of the
    quasi-static force at 25 % strain: the lag between strain and force."""
    level = ONSET_FRACTION * float(at(qs, key, np.array([WINDOW[1]]))[0])
    f, e = impact[key], impact["strain"]
    above = np.nonzero(f >= level)[0]
    if not len(above):
        return float("nan")
    k = above[0]
    if k == 0:
        return float(e[0])
    # linear between the last record below the level and the first at or above it
    return float(e[k - 1] + (level - f[k - 1]) / (f[k] - f[k - 1]) * (e[k] - e[k - 1]))


def rate_check(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    factors=(1, 10),
    slow_by=5,
    slow_factors=(1, 10),
) -> dict:
    """Tissue-scale rate check: compression at the scenario's plate speed for each
    viscosity factor, and ``slow_by`` times slower for ``slow_factors``; the stress
    difference from 5 % strain. The runs at different viscosities also test 'quasi-static
    stress does not depend on viscosity'."""
    base = tissue_scenario("compress", sets)
    v = base.plates.resolved_speed()
    results: dict = {"plate_speed_m_per_s": v, "slower_speed_m_per_s": v / slow_by}
    curves = {}
    for f in factors:
        for speed in (v, v / slow_by) if f in slow_factors else (v,):
            sc = tissue_scenario(
                "compress", [*sets, f"fluid.viscosity={f * MU0}", f"plates.speed={speed}"]
            )
            label = rate_label(f, speed)
            run_one(sc, out / label, turgid, store)
            curves[label] = read_curve(out / label)
        if f not in slow_factors:
            continue
        fast, slow = curves[rate_label(f, v)], curves[rate_label(f, v / slow_by)]
        results[f"{f}mu0_max_relative_stress_difference_from_5pct"] = rate_difference(fast, slow)
        results[f"{f}mu0_the_same_on_curves_smoothed_over_2.5pct"] = rate_difference(
            smoothed(fast), smoothed(slow)
        )
        results[f"{f}mu0_the_same_from_10pct"] = rate_difference(fast, slow, start=0.10)
    for speed, fs in ((v, factors), (v / slow_by, slow_factors)):
        if len(fs) > 1:
            ref = curves[rate_label(fs[0], speed)]
            results[viscosity_key(speed)] = max(
                rate_difference(curves[rate_label(f, speed)], ref) for f in fs[1:]
            )
    _stress_figure(curves, out / "tissue_rate_check.png", "tissue rate check (dense)")
    write_results(out, results)
    return results


def rate_label(factor: int, speed: float) -> str:
    """Folder name of the rate-check run at ``factor`` x mu0 and ``speed`` m/s."""
    return f"{factor}mu0_{speed:g}ms"


def viscosity_key(speed: float) -> str:
    """results.json key of the viscosity-independence measure at ``speed`` m/s."""
    return f"viscosity_independence_at_{speed:g}ms"


def _stress_figure(curves: dict, path: Path, title: str) -> None:
    """Stress (kPa) against strain, one line per run of a set."""
    plot_curves(
        {k: (c["strain"], c["stress"] * 1e-3) for k, c in curves.items()},
        path,
        "stress (kPa)",
        title=title,
    )


def fig3_4(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
) -> dict:
    """The dense and the sparse tissue inflated from flaccid to turgor (paper Fig 3-4):
    void fraction, turgor, wall stretch and the lamella forces F_eq of each; the
    tissue drawn before and after (``tissue_initial.png``, ``tissue_turgid.png`` in each
    run folder). ``turgid`` is not used (this set makes the turgid tissues)."""
    results: dict = {}
    runs = {st: (inflate_scenario(st, sets), out / f"inflate_{st}") for st in STRUCTURES}
    summaries = run_all(runs, (), store)
    for structure in STRUCTURES:
        folder = runs[structure][1]
        s = summaries[structure]
        f_eq = np.genfromtxt(folder / "lamella_feq.csv", delimiter=",", names=True)["f_eq"]
        results[structure] = {
            "void_fraction": s.get("void_fraction"),
            "n_cells": s.get("n_cells"),
            "lamella_bonds": s.get("n_lamella"),
            "inflation_time_us": s["inflation_time"] * 1e6,
            "inflation_steps": s["inflation_steps"],
            "wall_time_s": s.get("wall_time_total_s", s["wall_time_s"]),
            "turgor_kPa": s["final_mean_turgor"] * 1e-3,
            "eos_pressure_kPa": s["final_mean_eos_pressure"] * 1e-3,
            "mean_stretch": s["final_mean_stretch"],
            "max_stretch": s["final_max_stretch"],
            "f_eq_median_uN": float(np.median(f_eq)) * 1e6 if len(f_eq) else None,
            "f_eq_min_uN": float(f_eq.min()) * 1e6 if len(f_eq) else None,
            "f_eq_max_uN": float(f_eq.max()) * 1e6 if len(f_eq) else None,
            "leaked_fluid_particles": s.get("leaked_fluid_particles"),
            "turgid_state": str(folder / "turgid_state.npz"),
        }
    d, sp = results["dense"]["void_fraction"], results["sparse"]["void_fraction"]
    results["claims"] = {
        "dense_void_fraction_below_2pct": bool(d is not None and d < 0.02),
        "sparse_void_fraction_12_to_18pct": bool(sp is not None and 0.12 <= sp <= 0.18),
        "sparse_has_more_void_than_dense": bool(d is not None and sp is not None and sp > d),
    }
    write_results(out, results)
    return results


def fig5b(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    walls=("bi", "uni"),
) -> dict:
    """Quasi-static stress-strain of the dense and the sparse tissue, with a bi-phasic
    and a uni-phasic (B = 0) wall; dense is stiffer than sparse (paper Fig 5b)."""
    curves, results = {}, {}
    runs = {
        f"{structure}_{wall}": (
            tissue_scenario(
                "compress",
                [*sets, f"tissue.structure={structure}"] + (["wall.B=0"] if wall == "uni" else []),
            ),
            out / f"{structure}_{wall}",
        )
        for wall in walls
        for structure in STRUCTURES
    }
    run_all(runs, turgid, store)
    for wall in walls:
        for structure in STRUCTURES:
            label = f"{structure}_{wall}"
            curves[label] = c = read_curve(out / label)
            results[label] = {
                f"stress_at_{p}pct_kPa": float(at(c, "stress", np.array([p / 100]))[0]) * 1e-3
                for p in (5, 10, 15, 20, 25)
            }
        d, s = curves[f"dense_{wall}"], curves[f"sparse_{wall}"]
        g = grid()
        results[f"{wall}_dense_over_sparse_stress_min"] = float(
            (at(d, "stress", g) / at(s, "stress", g)).min()
        )
    _stress_figure(curves, out / "fig5b.png", "Fig 5b: quasi-static compression of the tissue")
    write_results(out, results)
    return results


def fig6(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    factors=FACTORS,
    structures=STRUCTURES,
) -> dict:
    """5 m/s impacts to 25 % at each viscosity factor, dense and sparse, with the
    quasi-static curve (paper Fig 6), and the claims measured on them."""
    results: dict = {"measures": _MEASURES, "window_strain": list(WINDOW)}
    runs = {}
    for structure in structures:
        st = [*sets, f"tissue.structure={structure}"]
        qs = f"{structure}_quasistatic"
        runs[qs] = (tissue_scenario("compress", st), out / qs)
        for f in factors:
            label = f"{structure}_{f}mu0"
            impact = tissue_scenario("impact", [*st, f"fluid.viscosity={f * MU0}"])
            runs[label] = (impact, out / label)
    summaries = run_all(runs, turgid, store)
    for structure in structures:
        qs = read_curve(out / f"{structure}_quasistatic")
        curves = {"quasi-static": qs}
        rows = {}
        for f in factors:
            label = f"{structure}_{f}mu0"
            summary = summaries[label]
            c = curves[f"{f} mu0"] = read_curve(out / label)
            rows[f"{f}mu0"] = {
                "oscillation": oscillation(c, qs),
                "rms_deviation_mN": rms_deviation(c, qs) * 1e3,
                "mean_force_bottom_mN": mean_force(c) * 1e3,
                "onset_strain": onset_strain(c, qs),
                "peak_force_bottom_mN": float(c["force_bottom"].max()) * 1e3,
                "leaked_fluid_particles": summary.get("leaked_fluid_particles"),
                "stepping_wall_time_s": summary.get("stepping_wall_time_s"),
            }
        base = rows[f"{factors[0]}mu0"]
        for r in rows.values():
            r["mean_force_over_lowest_viscosity"] = (
                r["mean_force_bottom_mN"] / base["mean_force_bottom_mN"]
            )
        rows["quasi-static_mean_force_bottom_mN"] = mean_force(qs) * 1e3
        results[structure] = rows
        plot_curves(
            {k: (c["strain"], c["force_bottom"] * 1e3) for k, c in curves.items()},
            out / f"fig6_{structure}.png",
            f"transmitted (bottom-plate) force (mN; slab {impact.cell.depth * 1e6:.3g} um deep)",
            title=f"Fig 6: {structure} tissue hit at 5 m/s",
        )
    results["claims"] = _claims(results, factors, structures)
    write_json(out / "results.json", results)
    return results


_MEASURES = {
    "oscillation": "RMS over the window of (F_impact - F_qs), over the mean F_qs there "
    "(F = bottom-plate force, F_qs from the quasi-static run of the same tissue)",
    "rms_deviation_mN": "RMS over the window of (F_impact - F_qs), mN",
    "mean_force_bottom_mN": "mean transmitted force over the window",
    "onset_strain": f"first strain where F_impact reaches {ONSET_FRACTION:g} x F_qs(25 %)",
}
SMALL = 0.05  # "small" / "clear" force changes: within / beyond 5 % of the mu0 impact
RECORD_STRAIN = 0.0025  # the impacts' record spacing: lags closer than this are a tie


def _claims(results: dict, factors, structures) -> dict:
    """Each claim of the paper as numbers and a verdict (True: the model agrees); the
    wording each verdict tests is in docs/validation.md."""
    out = {}
    for s in structures:
        rows = [results[s][f"{f}mu0"] for f in factors]
        osc = [r["oscillation"] for r in rows]
        force = {
            f: r["mean_force_over_lowest_viscosity"] for f, r in zip(factors, rows, strict=True)
        }
        onset = [r["onset_strain"] for r in rows]
        c = {
            "oscillation_fades_with_viscosity": bool(np.all(np.diff(osc) < 0)),
            "higher_viscosity_shorter_lag": bool(onset[-1] < onset[0] - RECORD_STRAIN),
            "oscillation": osc,
            "mean_force_over_lowest_viscosity": list(force.values()),
            "onset_strain": onset,
        }
        if {10, 100, 1000} <= set(factors):
            c["more_viscosity_more_force"] = bool(
                abs(force[10] - 1.0) <= SMALL
                and force[100] > 1.0 + SMALL
                and force[1000] > force[100]
            )
        out[s] = c
    if set(STRUCTURES) <= set(structures):
        d, sp = results["dense"][f"{factors[0]}mu0"], results["sparse"][f"{factors[0]}mu0"]
        out["inertial_effect_stronger_in_dense_relative"] = bool(
            d["oscillation"] > sp["oscillation"]
        )
        out["inertial_effect_stronger_in_dense_absolute"] = bool(
            d["rms_deviation_mN"] > sp["rms_deviation_mN"]
        )
        out["dense_transmits_more_quasistatically"] = bool(
            results["dense"]["quasi-static_mean_force_bottom_mN"]
            > results["sparse"]["quasi-static_mean_force_bottom_mN"]
        )
    return out
