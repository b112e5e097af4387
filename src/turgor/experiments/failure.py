"""Failure experiments of the paper (section 3.3): impacts with wall rupture (Fig 9 dense,
Fig 10 sparse) and with lamella debonding (Fig 12), the onset of fracture in
quasi-static compression, the sensitivity to the critical stretch, and the paper's
claims measured on them (docs/validation.md words each).

As for the tissue sets (experiments/tissue.py), each run is an ordinary run folder
inside the set's folder, run with resume semantics, so a set continues where it
stopped and finished runs are read back, not run again.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..config import Scenario
from ..observe import cell_states, ruptured_cells, sap_ledger
from ..output.files import write_json
from ..viz import plot_failure_set
from .tissue import MU0, Store, read_curve, run_all, run_one, tissue_scenario

RUPTURE = ("failure.wall_rupture=true",)
DEBOND = ("failure.lamella=true",)
# the press step of lamella debonding: Fig 12 was measured at c = 0.4; the plain presses'
# 0.45 (docs/model.md 8) was set against the run-to-run spread without debonding
DEBOND_SPRING_LIMIT = 0.4
RECORD_STRAIN = 0.0025  # records of the impacts: onsets closer than this are a tie
DEPTH_TIE = 5e-6  # m, 5 % of a cell: depths closer than this are a tie


def _scenario(protocol: str, overrides: Sequence[str]) -> Scenario:
    """The tissue scenario of a failure run. With wall rupture among ``overrides`` it is
    built on ``tissue-<protocol>-rupture``, which presses at the default spring limit
    0.2: at 0.4 the dense tissue hit at 5 m/s blew up as its walls broke open
    (docs/model.md section 8). With lamella debonding alone it presses at
    :data:`DEBOND_SPRING_LIMIT` (as ``tissue-impact-debond``), unless ``overrides`` set
    another. Whether a law is on is read from the resolved scenario, not from how the
    override was spelled."""
    sc = tissue_scenario(protocol, overrides)
    if sc.failure.wall_rupture:
        return tissue_scenario(f"{protocol}-rupture", overrides)
    if sc.failure.lamella:
        return tissue_scenario(protocol, [f"plates.spring_limit={DEBOND_SPRING_LIMIT}", *overrides])
    return sc


def _row(summary: dict, curve: dict) -> dict:
    """What a failure run's claims are measured on (its summary's damage measures)."""
    keys = (
        "damage_onset_strain",
        "strain_at_nrc_10",
        "strain_at_nrc_50",
        "strain_at_nfb_10",
        "ruptured_cells",
        "ruptured_cell_fraction",
        "failed_bond_fraction",
        "mean_depth_of_damaged_cells",
        "mean_depth_of_first_tenth",
        "first_breaks_at_junction",
        "wall_share_near_junction",
        "lamella_breaks_peeling",
        "first_wall_breaks_at_top_plate",
        "nrc_sigmoid",
        "leaked_fluid_particles",
        "fluid_mass_change",
        "cracked_wall_bonds",
        "separated_wall_bonds",
        "separated_share_of_ruptured_walls",
        "drained_sap_fraction",
        "escaped_fluid_fraction",
        "final_mean_turgor",
        "stepping_wall_time_s",
    )
    out = {k: summary.get(k) for k in keys}
    out["peak_force_bottom_mN"] = float(curve["force_bottom"].max()) * 1e3
    out["mean_force_bottom_10_25pct_mN"] = mean_force(curve, 0.10, 0.25) * 1e3
    return out


def mean_force(curve: dict, lo: float, hi: float) -> float:
    """Mean force on the bottom plate (N, the transmitted force) over the records with
    strain in [lo, hi]."""
    sel = (curve["strain"] >= lo) & (curve["strain"] <= hi)
    return float(np.mean(curve["force_bottom"][sel])) if sel.any() else float("nan")


def _set(
    out: Path,
    name: str,
    structure: str,
    law: Sequence[str],
    factors: Sequence[int],
    turgid: Sequence[Path],
    sets: Sequence[str],
    quasi_static: bool = True,
    store: Path | Store | None = None,
    extra: dict[str, Scenario] | None = None,
    press_speed: float | None = None,
) -> tuple[dict, dict]:
    """The impacts of one figure (and its quasi-static compression with the same law, at
    ``press_speed`` m/s if given, else the compression scenario's 1 m/s); ``extra`` runs
    (label: scenario) run beside them and get a row of their own."""
    st = [*sets, f"tissue.structure={structure}", *law]
    runs = {}
    if quasi_static:
        speed = [] if press_speed is None else [f"plates.speed={press_speed}"]
        runs["quasi-static"] = (
            _scenario("compress", [*st, *speed]),
            out / f"{structure}_quasistatic",
        )
    for f in factors:
        sc = _scenario("impact", [*st, f"fluid.viscosity={f * MU0}"])
        runs[f"{f}mu0"] = (sc, out / f"{structure}_{f}mu0")
    for label, sc in (extra or {}).items():
        runs[label] = (sc, out / label)
    summaries = run_all(runs, turgid, store)
    rows, curves = {}, {}
    for label, (_, folder) in runs.items():
        curve = read_curve(folder)
        rows[label] = _row(summaries[label], curve)
        if label not in (extra or {}):  # the figure draws this tissue's own runs
            curves[label.replace("mu0", " mu0")] = curve
    measure = "failed_bond_fraction" if law == DEBOND else "ruptured_cells"
    depth = next(iter(runs.values()))[0].cell.depth
    plot_failure_set(
        curves, out / f"{name}.png", measure, title=_TITLES[name], n_cells=60, depth=depth
    )
    return rows, curves


_TITLES = {
    "fig9": "Fig 9: dense tissue hit at 5 m/s, wall rupture (lambda_c 1.05)",
    "fig10": "Fig 10: sparse tissue hit at 5 m/s, wall rupture (lambda_c 1.05)",
    "fig12": "Fig 12: dense tissue hit at 5 m/s, lamella debonding (F_c 0.1 mN)",
    "rupture-sensitivity": "dense tissue hit at 5 m/s, mu0: lambda_c 1.05 and 1.1",
    "causes": "3 x 4 dense cells, wall rupture (lambda_c 1.05): what moves the onset",
}


def fig9(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    factors=(1, 100),
    press_speed: float | None = None,
):
    """Dense tissue, wall rupture: impacts at mu0 and 100 mu0 and the quasi-static
    compression (paper Fig 8-9; at ``press_speed`` m/s if given)."""
    rows, _ = _set(
        out, "fig9", "dense", RUPTURE, factors, turgid, sets, store=store, press_speed=press_speed
    )
    results = {"dense": rows, "claims": _rupture_claims(rows, factors)}
    write_json(out / "results.json", results)
    return results


def fig10(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    factors=(1, 100, 1000),
    press_speed: float | None = None,
):
    """Sparse tissue, wall rupture: impacts at mu0, 100 and 1000 mu0 and the
    quasi-static compression (paper Fig 10-11; at ``press_speed`` m/s if given)."""
    # with the dense tissue's mu0 impact with rupture, for the comparison of structures
    dense = _scenario("impact", [*sets, "tissue.structure=dense", *RUPTURE])
    rows, _ = _set(
        out, "fig10", "sparse", RUPTURE, factors, turgid, sets, store=store,
        extra={"dense_1mu0": dense}, press_speed=press_speed,
    )  # fmt: skip
    claims = _rupture_claims(rows, factors)
    claims["impact_damage_earlier_in_dense"] = _earlier(rows["dense_1mu0"], rows["1mu0"])
    results = {"sparse": rows, "claims": claims}
    write_json(out / "results.json", results)
    return results


def fig12(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    factors=(1, 100),
):
    """Dense tissue, lamella debonding: impacts at mu0 and 100 mu0 (paper Fig 12-13)."""
    rows, _ = _set(
        out, "fig12", "dense", DEBOND, factors, turgid, sets, quasi_static=False, store=store
    )
    lo, hi = rows[f"{factors[0]}mu0"], rows[f"{factors[-1]}mu0"]
    claims = {
        "debonding_starts_at_junctions": _mainly(lo["first_breaks_at_junction"], lo),
        "debonding_peels_along_the_lamella": bool((lo["lamella_breaks_peeling"] or 0) > 0.5),
        "low_viscosity_earlier": _earlier(lo, hi),
        "low_viscosity_nearer_the_plate": _shallower(lo, hi),
    }
    results = {"dense": rows, "claims": claims}
    write_json(out / "results.json", results)
    return results


def rupture_sensitivity(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
):
    """Dense tissue hit at 5 m/s at mu0 with lambda_c 1.05 and 1.1: the paper finds the
    same picture at higher strain."""
    rows = {}
    for lam in (1.05, 1.1):
        r, _ = _set(
            out / f"lambda_{lam:g}",
            "rupture-sensitivity",
            "dense",
            (*RUPTURE, f"failure.critical_stretch={lam}"),
            (1,),
            turgid,
            sets,
            quasi_static=False,
            store=store,
        )
        rows[f"lambda_{lam:g}"] = r["1mu0"]
    a, b = rows["lambda_1.05"], rows["lambda_1.1"]
    claims = {
        "higher_lambda_later_damage": _earlier(a, b),
        "higher_lambda_nrc_still_a_sigmoid": bool((b["nrc_sigmoid"] or {}).get("sigmoid")),
    }
    results = {"dense_1mu0": rows, "claims": claims}
    write_json(out / "results.json", results)
    return results


def _earlier(a: dict, b: dict) -> bool:
    """Damage starts in ``a`` at a lower strain than in ``b``, by more than a record."""
    ea, eb = a["damage_onset_strain"], b["damage_onset_strain"]
    if ea is None or not np.isfinite(ea):
        return False
    return bool(eb is None or not np.isfinite(eb) or ea < eb - RECORD_STRAIN)


def _shallower(a: dict, b: dict) -> bool:
    """The first tenth of the cells damaged sit nearer the top plate in ``a`` than in
    ``b`` (mean centroid depth), by more than :data:`DEPTH_TIE`."""
    da, db = a["mean_depth_of_first_tenth"], b["mean_depth_of_first_tenth"]
    if da is None or db is None or not np.isfinite(da):
        return False
    return bool(not np.isfinite(db) or da < db - DEPTH_TIE)


def _mainly(share, row: dict) -> bool:
    """More than half of the first breaks at a junction, and more than the share of the
    wall that lies that near one (breaks falling anywhere)."""
    base = row["wall_share_near_junction"]
    return bool(share is not None and np.isfinite(share) and share > 0.5 and share > base)


def _rupture_claims(rows: dict, factors: Sequence[int]) -> dict:
    lo, hi = rows[f"{factors[0]}mu0"], rows[f"{factors[-1]}mu0"]
    qs = rows["quasi-static"]
    impacts = [rows[f"{f}mu0"] for f in factors]
    return {
        "nrc_grows_like_a_sigmoid": [
            bool((r["nrc_sigmoid"] or {}).get("sigmoid")) for r in impacts
        ],
        "impact_damage_starts_before_quasistatic": [_earlier(r, qs) for r in impacts],
        "low_viscosity_earlier": _earlier(lo, hi),
        "low_viscosity_nearer_the_plate": _shallower(lo, hi),
        "fewer_than_half_survive_at_25pct": [
            bool((r["ruptured_cell_fraction"] or 0) > 0.5) for r in impacts
        ],
        "first_breaks_mainly_at_junctions": [
            _mainly(r["first_breaks_at_junction"], r) for r in impacts
        ],
        "quasistatic_onset_strain": qs["damage_onset_strain"],
    }


# Why do the walls rupture so early? Variants of a 3 x 4 dense tissue hit at 5 m/s
# (mu0, lambda_c 1.05), each changing one suspect (issue: plate contact, wall resolution,
# the bi-phasic wall's compliance near turgor, dynamic overshoot)
CAUSES: dict[str, tuple[str, tuple[str, ...]]] = {
    "impact": ("impact", ()),
    "quasi-static 1 m/s": ("compress", ()),
    "quasi-static 0.25 m/s": ("compress", ("plates.speed=0.25", "plates.ramp_strain=0.01")),
    "impact, uni-phasic wall (B = 0)": ("impact", ("wall.B=0",)),
    "impact, turgor 100 kPa": ("impact", ("inflation.turgor=100e3",)),
    # twice the wall particles, with the same-cell wall repulsion scaled to their spacing
    # (r0 1.75 um, 4 f0 / r0^2 kept at 1e4 N/m): at r0 3.5 um the two ends of a broken
    # bond (2.1 um apart) would throw each other off at once
    "impact, 200 wall particles": (
        "impact",
        (
            "cell.wall_particles=200",
            "contact.r0_wall_wall=1.75e-6",
            "contact.f0_wall_wall=7.66e-9",
            "engine.dt_safety=0.8",
        ),
    ),
    "impact, plate 10x softer": ("impact", ("plates.stiffness=500",)),
}
SMALL_TISSUE = ("tissue.rows=3", "tissue.columns=4")


def _folder_name(label: str) -> str:
    """``impact, plate 10x softer`` -> ``impact_plate_10x_softer``; ``1 m/s`` -> ``1_ms``."""
    kept = "".join(ch for ch in label if ch.isalnum() or ch in " .-")
    return "_".join(kept.split())


def rupture_causes(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
) -> dict:
    """The onset and growth of wall rupture in a 3 x 4 dense tissue under each variant of
    :data:`CAUSES` (the uni-phasic and the finer wall inflate tissues of their own)."""
    rows, curves = {}, {}
    for label, (protocol, extra) in CAUSES.items():
        folder = out / _folder_name(label)
        sc = _scenario(protocol, [*SMALL_TISSUE, *sets, *RUPTURE, *extra])
        s = run_one(sc, folder, turgid, store)
        curves[label] = read_curve(folder)
        rows[label] = _row(s, curves[label])
    plot_failure_set(
        curves, out / "rupture_causes.png", "ruptured_cells", title=_TITLES["causes"], n_cells=12
    )
    results = {"variants": rows}
    write_json(out / "results.json", results)
    return results


def at_rest(sc: Scenario, turgid: Path):
    """An engine on ``sc``'s tissue at the turgid state ``turgid``, no plates, with wall
    rupture on and the turgid state as the failure laws' reference: the start of the
    experiments that cut a wall by hand (``failure.wall_rupture`` itself is refused
    outside a press)."""
    from ..run import build
    from ..turgid import load_turgid

    eng = build(sc)
    load_turgid(turgid, sc, eng)
    eng.model = eng.model.with_params(rupture=True, critical_stretch=sc.failure.critical_stretch)
    eng.set_failure_reference()
    return eng


def rupture_chain(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    duration: float = 40e-6,
) -> dict:
    """No load at all: in the turgid dense tissue one wall bond of a central cell
    ruptures (as the scenario's law has it: a crack of the flaw size, or under the
    literal law a separation; wall rupture on, lambda_c 1.05) and the tissue is left
    alone for ``duration`` s. If its neighbours rupture too, rupture spreads by itself:
    under the literal law the opened cell no longer pushes back on its neighbours'
    shared walls, which then bulge into it past lambda_c. NRC against time, the cells in
    the order they broke, the damage map. The cut test (experiments/cut.py) is the
    longer, wider version."""
    from ..viz import plot_curves, plot_damage_map
    from .tissue import matching_turgid

    if (out / "results.json").exists():  # a finished set is read back, as the others
        import json

        return json.loads((out / "results.json").read_text())
    sc: Scenario = _scenario("impact", [*sets, *RUPTURE])
    path = matching_turgid(turgid, sc)
    if path is None:
        raise RuntimeError("rupture-chain needs the turgid dense tissue: give it with --turgid")
    out.mkdir(parents=True, exist_ok=True)
    eng = at_rest(sc, path)
    m, st = eng.model, eng.state
    t = m.topology
    from .. import damage

    cen = damage.cell_centroids(m, st.pos)
    first = int(np.argmin(np.linalg.norm(cen - cen.mean(axis=0), axis=1)))
    bond = int(np.flatnonzero(t.bond_cell == first)[0])
    sap0 = sap_ledger(m, st)
    eng.rupture_wall_bond(bond)
    steps = max(1, round(0.5e-6 / eng.dt))
    times, nrc, order = [0.0], [1], [first]
    while times[-1] < duration:
        eng.run(steps)
        now = np.flatnonzero(ruptured_cells(m, st))
        order += [int(c) for c in now if c not in order]
        times.append(times[-1] + steps * eng.dt)
        nrc.append(len(now))
    neighbours = _neighbours(m, first)
    plot_curves(
        {"ruptured cells": (np.array(times), np.array(nrc))},
        out / "rupture_chain_nrc.png",
        "ruptured cells (NRC)",
        title=f"one wall bond ruptured in the turgid dense tissue, no load "
        f"({sc.failure.rupture_law} law)",
        xlabel="time (us)",
        xscale=1e6,
    )
    drained = (sap_ledger(m, st)["drained"] - sap0["drained"]) / np.maximum(sap0["fluid"], 1e-300)
    plot_damage_map(
        m,
        st,
        out / "rupture_chain_end.png",
        title=f"{duration * 1e6:.0f} us later",
        states=cell_states(m, st, drained),
        debonding=sc.failure.lamella,
    )
    results = {
        "opened_cell": first,
        "its_neighbours": sorted(neighbours),
        "neighbours_ruptured": int(sum(ruptured_cells(m, st)[list(neighbours)])),
        "ruptured_cells_at_end": int(nrc[-1]),
        "time_us": [x * 1e6 for x in times],
        "ruptured_cells": nrc,
        "order": order,
        "rupture_spreads_without_load": bool(nrc[-1] > 1),
    }
    write_json(out / "results.json", results)
    return results


def _neighbours(model, cell: int) -> set[int]:
    """The cells that share a lamella bond with ``cell``."""
    t = model.topology
    ca, cb = t.particle_cell[t.lamella_a], t.particle_cell[t.lamella_b]
    return {int(x) for x in np.concatenate([cb[ca == cell], ca[cb == cell]])}
