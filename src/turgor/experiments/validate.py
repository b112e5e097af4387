"""``turgor validate``: run what docs/validation.md reports and write its tables.

Each section runs its simulations into ``OUT/<section>/`` and returns a Markdown table
(with the measured numbers, rounded as the docs show them) and its raw results. The
tables go to ``OUT/validation_tables.md`` and ``OUT/results.json``; with ``docs=PATH``
the blocks between ``<!-- validate:NAME -->`` and ``<!-- /validate:NAME -->`` in that
file are replaced by the new tables, so the docs are made from this command's output. A
slow test runs it and fails when the docs drift from what the code gives.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..output.files import write_json

Section = Callable[..., tuple[str, dict]]  # (out, **options) -> (table, results)


def _pct(x: float) -> str:
    return f"{x * 100:+.2f} %"


def inflation(out: Path, sets: Sequence[str] = ()) -> tuple[str, dict]:
    from ..config import load_scenario
    from ..run import run_scenario

    res = {}
    for label, name in (
        ("circle, D = 112.8 um", "circle-inflate"),
        ("square, a = 100 um", "cell-inflate"),
    ):
        sc = load_scenario(name, list(sets))
        s = run_scenario(sc, out / name, progress=False, overwrite=True, unused_keys="note")
        res[label] = {
            k: s[k]
            for k in (
                "status",
                "n_wall",
                "n_fluid",
                "inflation_steps",
                "inflation_time",
                "final_mean_turgor",
                "final_mean_eos_pressure",
                "turgid_mean_stretch",
                "laplace_relative_error",
                "laplace_relative_error_eos_pressure",
                "leaked_fluid_particles",
            )
        }
    cols = list(res)
    rows = [
        ("particles", lambda r: f"{r['n_wall']} wall + {r['n_fluid']} fluid"),
        (
            "converged after",
            lambda r: f"{r['inflation_steps']:,} steps, {r['inflation_time'] * 1e6:.1f} us",
        ),
        ("turgor (wall load / wall area)", lambda r: f"{r['final_mean_turgor'] / 1e3:.1f} kPa"),
        (
            "mean particle (EOS) pressure",
            lambda r: f"{r['final_mean_eos_pressure'] / 1e3:.1f} kPa",
        ),
        ("mean turgid stretch", lambda r: f"{r['turgid_mean_stretch']:.4f}"),
        (
            "Laplace `T = P R h`, P = turgor",
            lambda r: f"**{_pct(r['laplace_relative_error'])}**",
        ),
        (
            "Laplace, P = particle pressure",
            lambda r: _pct(r["laplace_relative_error_eos_pressure"]),
        ),
        ("fluid particles leaked", lambda r: str(r["leaked_fluid_particles"])),
    ]
    md = ["| | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    md += [f"| {name} | " + " | ".join(f(res[c]) for c in cols) + " |" for name, f in rows]
    return "\n".join(md), res


def single_cell_figures(out: Path, sets: Sequence[str] = ()) -> tuple[str, dict]:
    """Fig 2a (the wall strip against eq 15: the law alone, so ``sets`` do not reach
    it), Fig 2b and Fig 7."""
    from . import single_cell, wall_stretch

    f2a = wall_stretch.run(out / "fig2a")
    f2b = single_cell.fig2b(out / "fig2b", sets=sets)
    f7 = single_cell.fig7(out / "fig7", sets=sets)
    uni, bi = f2b["uni-phasic (B = 0)"], f2b["bi-phasic (A = 15, B = 0.9)"]
    strains = (10, 20, 30, 40, 45)
    md = [
        "| figure | measured |",
        "|---|---|",
        "| Fig 2a: strip vs eq (15), max relative error | "
        + f"{max(v['max_rel_error_vs_eq15'] for v in f2a.values()):.1e} |",
        "| Fig 2a: tension at stretch 1.5, (A, B) = "
        + ", ".join(k.replace("A=", "(").replace(",B=", ", ") + ")" for k in f2a)
        + " | "
        + " / ".join(f"{v['force_at_1.5_N'] * 1e3:.2f}" for v in f2a.values())
        + " mN |",
        "| Fig 2b: force at "
        + "/".join(map(str, strains))
        + " % strain, uni-phasic | "
        + " / ".join(f"{uni[f'force_at_{p}pct_mN']:.3g}" for p in strains)
        + " mN |",
        "| Fig 2b: the same, bi-phasic | "
        + " / ".join(f"{bi[f'force_at_{p}pct_mN']:.3g}" for p in strains)
        + " mN |",
        f"| Fig 2b: max wall stretch at 45 %, uni / bi | {uni['max_stretch']:.3f} / "
        f"{bi['max_stretch']:.3f} |",
        f"| Fig 7 (7 %): mean fluid v_y, mu0 / 100 mu0 | {f7['mu0']['v_mean_y']:.2f} / "
        f"{f7['100mu0']['v_mean_y']:.2f} m/s |",
        f"| Fig 7: spread about the mean | {f7['mu0']['v_rms_relative']:.2f} / "
        f"{f7['100mu0']['v_rms_relative']:.2f} m/s |",
        f"| Fig 7: peak fluid speed | {f7['mu0']['v_max']:.2f} / {f7['100mu0']['v_max']:.2f} m/s |",
    ]
    return "\n".join(md), {"fig2a": f2a, "fig2b": f2b, "fig7": f7}


def rate_check(out: Path, sets: Sequence[str] = ()) -> tuple[str, dict]:
    from . import single_cell

    r = single_cell.rate_check(out / "rate-check", sets=sets)
    md = ["| strain | 0.2 vs 0.05 m/s (mu0) |", "|---|---|"]
    md += [
        f"| {e * 100:.1f} % | {_pct(d)} |"
        for e, d in zip(r["strain"], r["relative_difference"], strict=True)
        if abs(e * 100 - round(e * 100)) < 1e-6 and round(e * 100) % 5 == 0
    ]
    md.append(f"| max from 10 % on | {r['max_abs_relative_difference_from_10pct'] * 100:.2f} % |")
    return "\n".join(md), r


def cavity(out: Path, sets: Sequence[str] = ()) -> tuple[str, dict]:
    from ..config import load_scenario
    from ..run import run_scenario

    res = {}
    for name in ("cavity-re1", "cavity-re100"):
        sc = load_scenario(name, list(sets))
        res[name] = run_scenario(sc, out / name, progress=False, overwrite=True, unused_keys="note")
    a, b = res["cavity-re1"], res["cavity-re100"]
    md = [
        "| | Re = 1 (4 L/U, averaged over the last 2) | Re = 100 (20 L/U, last 5) |",
        "|---|---|---|",
        f"| u_min on the vertical centreline | {a['u_min_sph']:.3f} (FD {a['u_min_fd']:.3f}) "
        f"| {b['u_min_sph']:.3f} (FD {b['u_min_fd']:.3f}) |",
        f"| RMS error u / v (lid-speed units) | {a['rms_error_u']:.3f} / {a['rms_error_v']:.3f} "
        f"| {b['rms_error_u']:.3f} / {b['rms_error_v']:.3f} |",
        "| fluid particles leaked | "
        f"{a['leaked_fluid_particles']} | {b['leaked_fluid_particles']} |",
    ]
    keep = ("u_min_sph", "u_min_fd", "rms_error_u", "rms_error_v", "leaked_fluid_particles")
    return "\n".join(md), {k: {kk: v[kk] for kk in keep} for k, v in res.items()}


def _table(header: list[str], rows: list[list[str]]) -> str:
    md = ["| " + " | ".join(header) + " |", "|---|" + "---|" * (len(header) - 1)]
    return "\n".join(md + ["| " + " | ".join(r) + " |" for r in rows])


# the slower rate-check run takes half an hour a viscosity; at 10 mu0 it comes from
# ``turgor figure tissue-rate-check``
RATE_SLOW_FACTORS = (1,)
FIG5B_WALLS = ("bi", "uni")  # uni-phasic: two more inflations (about 35 min)


def _void(summary: dict) -> float:
    # run folders written before 2026-12-15 21:00 name it turgid_void_fraction
    return summary.get("void_fraction", summary.get("turgid_void_fraction"))


def _inflated(out: Path, store: Path | None, sets: Sequence[str]) -> tuple[dict, list[Path]]:
    """The dense and the sparse tissue inflated into ``out/inflate-<structure>`` (or
    read back): their summaries by structure, and their turgid files. With a ``store``
    the runs are content-addressed there (:func:`turgor.experiments.tissue.run_one`),
    the same runs as ``turgor paper``'s Fig 3-4."""
    from . import tissue as tx

    runs = {st: (tx.inflate_scenario(st, sets), out / f"inflate-{st}") for st in tx.STRUCTURES}
    summaries = tx.run_all(runs, (), store)
    return summaries, [folder / "turgid_state.npz" for _, folder in runs.values()]


def tissue(out: Path, store: Path | None = None, sets: Sequence[str] = ()) -> tuple[str, dict]:
    """The 60-cell tissue: dense and sparse inflated, then Fig 6, the tissue rate check
    and Fig 5b from those turgid states. Hours on 2 cores; every run resumes, so an
    interrupted section continues where it stopped. ``store``: keep the runs
    content-addressed in this folder (a ``turgor paper`` output's ``runs/`` holds the
    ones they share with the paper, which are then read back). ``sets``: overrides of
    every run (e.g. :data:`turgor.paper.QUICK_TISSUE`, the reduced problem)."""
    from . import tissue as tx

    infl, turgid = _inflated(out, store, sets)
    f6 = tx.fig6(out / "fig6", turgid, sets, store=store)
    rc = tx.rate_check(out / "rate-check", turgid, sets, store, slow_factors=RATE_SLOW_FACTORS)
    f5 = tx.fig5b(out / "fig5b", turgid, sets, store=store, walls=FIG5B_WALLS)
    d, sp = infl["dense"], infl["sparse"]

    def both(fmt) -> list[str]:
        return [fmt(d), fmt(sp)]

    t_infl = _table(
        ["60 cells, inflated", "dense", "sparse"],
        [
            [
                "particles; lamella bonds",
                *both(lambda r: f"{r['n_particles']:,}; {r['n_lamella']:,}"),
            ],
            [
                "converged after",
                *both(
                    lambda r: (
                        f"{r['inflation']}, {r['inflation_steps']:,} steps, "
                        f"{r['inflation_time'] * 1e6:.0f} us, {r['wall_time_s']:.0f} s wall"
                    )
                ),
            ],
            [
                "turgor (wall load), target 150 kPa",
                *both(lambda r: f"{r['final_mean_turgor'] / 1e3:.1f} kPa"),
            ],
            [
                "mean particle (EOS) pressure",
                *both(lambda r: f"{r['final_mean_eos_pressure'] / 1e3:.0f} kPa"),
            ],
            [
                "wall stretch, mean / max",
                *both(lambda r: f"{r['turgid_mean_stretch']:.3f} / {r['final_max_stretch']:.2f}"),
            ],
            [
                "**void fraction** (centroid hull)",
                *both(lambda r: f"**{_void(r) * 100:.1f} %**"),
            ],
            [
                "lamella F_eq: median (min, max)",
                *both(
                    lambda r: (
                        f"{r['f_eq_median'] * 1e6:.0f} uN ({r['f_eq_min'] * 1e6:.0f}, "
                        f"{r['f_eq_max'] * 1e6:.0f})"
                    )
                ),
            ],
            [
                "bonds with F_eq above F_c = 100 uN",
                *both(lambda r: f"{r['f_eq_fraction_above_f_c'] * 100:.1f} %"),
            ],
            ["fluid particles leaked", *both(lambda r: str(r["leaked_fluid_particles"]))],
        ],
    )
    v0, v1 = rc["plate_speed_m_per_s"], rc["slower_speed_m_per_s"]
    rate_rows = [
        [
            f"{f} mu0: {v0:g} vs {v1:g} m/s, max stress difference from 5 % (from 10 %; "
            "curves smoothed over 2.5 % strain)",
            f"{rc[f'{f}mu0_max_relative_stress_difference_from_5pct'] * 100:.1f} % "
            f"({rc[f'{f}mu0_the_same_from_10pct'] * 100:.1f} %; "
            f"{rc[f'{f}mu0_the_same_on_curves_smoothed_over_2.5pct'] * 100:.1f} %)",
        ]
        for f in RATE_SLOW_FACTORS
    ]
    rate_rows += [
        [f"mu0 vs 10 mu0 at {v:g} m/s, max difference from 5 %", f"{rc[key] * 100:.1f} %"]
        for v in (v0, v1)
        if (key := tx.viscosity_key(v)) in rc
    ]
    t_rate = _table(["dense tissue compression", "measured"], rate_rows)
    strains = (5, 10, 15, 20, 25)
    t_5b = _table(
        ["quasi-static stress (kPa) at strain", *(f"{p} %" for p in strains)],
        [
            [
                k.replace("_", ", ") + "-phasic",
                *(f"{v[f'stress_at_{p}pct_kPa']:.1f}" for p in strains),
            ]
            for k, v in f5.items()
            if isinstance(v, dict)
        ],
    )
    rows = []
    for st in tx.STRUCTURES:
        r = f6[st]
        for f in tx.FACTORS:
            x = r[f"{f}mu0"]
            rows.append(
                [
                    f"{st}, {f} mu0",
                    f"{x['oscillation']:.2f} ({x['rms_deviation_mN']:.1f} mN)",
                    f"{x['mean_force_bottom_mN']:.2f} "
                    f"({x['mean_force_over_lowest_viscosity']:.2f})",
                    f"{x['onset_strain'] * 100:.2f} %",
                    f"{x['peak_force_bottom_mN']:.1f}",
                    str(x["leaked_fluid_particles"]),
                    f"{x['stepping_wall_time_s']:.0f} s",
                ]
            )
        rows.append(
            [
                f"{st}, quasi-static",
                "",
                f"{r['quasi-static_mean_force_bottom_mN']:.2f}",
                "",
                "",
                "",
                "",
            ]
        )
    t_6 = _table(
        [
            "impact 5 m/s to 25 %",
            "oscillation (RMS deviation)",
            "mean F_bottom 5-25 % (mN; / mu0)",
            "onset strain",
            "peak F_bottom (mN)",
            "leaked",
            "stepping",
        ],
        rows,
    )
    c = f6["claims"]
    yes = {True: "yes", False: "**no**"}
    t_claims = _table(
        ["the paper's claim", "dense", "sparse"],
        [
            [
                "oscillation fades with viscosity",
                *(yes[c[s]["oscillation_fades_with_viscosity"]] for s in tx.STRUCTURES),
            ],
            [
                "more viscosity transmits more force",
                *(yes[c[s]["more_viscosity_more_force"]] for s in tx.STRUCTURES),
            ],
            [
                "higher viscosity, shorter lag",
                *(yes[c[s]["higher_viscosity_shorter_lag"]] for s in tx.STRUCTURES),
            ],
            [
                "inertial effect stronger in dense: oscillation at mu0 (relative)",
                yes[c["inertial_effect_stronger_in_dense_relative"]],
                "",
            ],
            [
                "the same, RMS deviation in mN (absolute)",
                yes[c["inertial_effect_stronger_in_dense_absolute"]],
                "",
            ],
            [
                "dense stiffer than sparse (smallest stress ratio over 5-25 %, "
                + ", ".join(f"{w}-phasic" for w in FIG5B_WALLS)
                + ")",
                ", ".join(f"{f5[f'{w}_dense_over_sparse_stress_min']:.2f}" for w in FIG5B_WALLS),
                "",
            ],
        ],
    )
    md = "\n\n".join([t_infl, t_rate, t_5b, t_6, t_claims])
    return md, {"inflation": infl, "fig6": f6, "rate_check": rc, "fig5b": f5}


def _strain(x) -> str:
    return "none" if x is None or x != x else f"{x * 100:.2f} %"


def _damage_row(label: str, r: dict, n_cells: int = 60) -> list[str]:
    sig = r.get("nrc_sigmoid") or {}
    e50 = sig.get("e50")
    sig_txt = "yes" if sig.get("sigmoid") else "no"
    if e50 is not None and e50 == e50:
        sig_txt += f" (e50 {e50 * 100:.1f} %)"
    depth = r.get("mean_depth_of_first_tenth")
    return [
        label,
        _strain(r["damage_onset_strain"]),
        _strain(r["strain_at_nrc_10"]),
        _strain(r["strain_at_nrc_50"]),
        f"{r['ruptured_cells']} of {n_cells}",
        _um(depth),
        _share(r.get("first_wall_breaks_at_top_plate")),
        _vs(r.get("first_breaks_at_junction"), r.get("wall_share_near_junction")),
        sig_txt,
        str(r.get("leaked_fluid_particles")),
    ]


def _um(x) -> str:
    return "" if x is None or x != x else f"{x * 1e6:.0f} um"


def _share(x) -> str:
    return "" if x is None or x != x else f"{x * 100:.0f} %"


def _vs(share, base) -> str:
    """A share with the share expected by chance in brackets."""
    return f"{_share(share)} ({_share(base)})"


def _yes(v) -> str:
    if isinstance(v, list):
        return ", ".join(_yes(x) for x in v)
    return "yes" if v else "**no**"


LAWS = {"crack": (), "break": ("failure.rupture_law=break",)}  # docs/model.md 5
CONVERGED_SPEED = 0.2  # m/s: the rate-converged quasi-static press (the tissue section)


def _sap_row(label: str, r: dict) -> list[str]:
    turgor = r.get("final_mean_turgor")
    force = r.get("mean_force_bottom_10_25pct_mN")
    return [
        label,
        str(r.get("cracked_wall_bonds")),
        str(r.get("separated_wall_bonds")),
        _share(r.get("separated_share_of_ruptured_walls")),
        f"{(r.get('drained_sap_fraction') or 0) * 100:.2f} %",
        f"{(r.get('escaped_fluid_fraction') or 0) * 100:.2f} %",
        "" if turgor is None else f"{turgor / 1e3:.0f} kPa",
        "" if force is None or force != force else f"{force:.1f} mN",
    ]


def _law_sets(out: Path, turgid, sets, store, law: str) -> dict:
    """The rupture sets under one law: Fig 9 (with its quasi-static press at 1 m/s and
    at the converged speed), Fig 10, the lambda_c sensitivity, the 3 x 4 causes and the
    rupture chain."""
    from . import failure as fx

    st = [*sets, *LAWS[law]]
    tag = "" if law == "crack" else f"-{law}"
    return {
        "fig9": fx.fig9(out / f"fig9{tag}", turgid, sets=st, store=store),
        "fig9_converged": fx.fig9(
            out / f"fig9{tag}-{CONVERGED_SPEED:g}ms",
            turgid,
            sets=st,
            store=store,
            press_speed=CONVERGED_SPEED,
        ),
        "fig10": fx.fig10(out / f"fig10{tag}", turgid, sets=st, store=store),
        "sensitivity": fx.rupture_sensitivity(out / f"sensitivity{tag}", turgid, st, store),
        "causes": fx.rupture_causes(out / f"causes{tag}", sets=st, store=store),
        "chain": fx.rupture_chain(out / f"chain{tag}", turgid, sets=st, store=store),
    }


def failure(out: Path, store: Path | None = None, sets: Sequence[str] = ()) -> tuple[str, dict]:
    """Wall rupture under each law of docs/model.md 5 (the crack law, the default, and the
    literal one: Fig 9, 10, the quasi-static onset at 1 m/s and at the converged 0.2 m/s,
    the critical-stretch sensitivity, the runs that separate the causes of the early
    rupture, the rupture chain) and lamella debonding (Fig 12, rupture off: the
    control), from the same inflated tissues as the tissue section. Hours on 2 cores;
    every run resumes. ``store``, ``sets``: as for :func:`tissue`."""
    from . import failure as fx

    _, turgid = _inflated(out, store, sets)
    by_law = {law: _law_sets(out, turgid, sets, store, law) for law in LAWS}
    f12 = fx.fig12(out / "fig12", turgid, sets=sets, store=store)
    head = [
        "wall rupture, lambda_c 1.05",
        "onset",
        "NRC 10 % at",
        "NRC 50 % at",
        "NRC at 25 %",
        "depth of the first tenth",
        "first breaks at the top plate",
        "first breaks at a junction (wall near one)",
        "NRC a sigmoid",
        "leaked",
    ]
    rows, sap = [], []
    for law, r in by_law.items():
        d, sp = r["fig9"]["dense"], r["fig10"]["sparse"]
        qs = r["fig9_converged"]["dense"]["quasi-static"]
        runs = [
            ("dense, 5 m/s, 1 mu0", d["1mu0"]),
            ("dense, 5 m/s, 100 mu0", d["100mu0"]),
            ("dense, quasi-static (1 m/s)", d["quasi-static"]),
            (f"dense, quasi-static ({CONVERGED_SPEED:g} m/s)", qs),
            ("sparse, 5 m/s, 1 mu0", sp["1mu0"]),
            ("sparse, 5 m/s, 100 mu0", sp["100mu0"]),
            ("sparse, 5 m/s, 1000 mu0", sp["1000mu0"]),
            ("sparse, quasi-static (1 m/s)", sp["quasi-static"]),
            ("dense, 5 m/s, 1 mu0, lambda_c 1.1", r["sensitivity"]["dense_1mu0"]["lambda_1.1"]),
        ]
        rows += [_damage_row(f"{law}: {label}", x) for label, x in runs]
        sap += [_sap_row(f"{law}: {label}", x) for label, x in runs]
    t_rupture = _table(head, rows)
    t_sap = _table(
        [
            "what the ruptured walls did",
            "cracked wall bonds",
            "separated",
            "separated share of the ruptured cells' walls",
            "sap drained",
            "sap escaped",
            "mean turgor at the end",
            "mean transmitted force, 10-25 %",
        ],
        sap,
    )
    lam = f12["dense"]
    t_debond = _table(
        [
            "lamella debonding, F_c 0.1 mN",
            "onset",
            "NFB 10 % at",
            "NFB at 25 %",
            "depth of the first tenth",
            "first breaks at a junction (wall near one)",
            "breaks next to a broken bond (peeling)",
            "ruptured cells",
            "leaked",
        ],
        [
            [
                f"dense, 5 m/s, {k}",
                _strain(r["damage_onset_strain"]),
                _strain(r["strain_at_nfb_10"]),
                _share(r["failed_bond_fraction"]),
                _um(r["mean_depth_of_first_tenth"]),
                _vs(r["first_breaks_at_junction"], r["wall_share_near_junction"]),
                _share(r["lamella_breaks_peeling"]),
                "off" if r["ruptured_cells"] is None else str(r["ruptured_cells"]),
                str(r["leaked_fluid_particles"]),
            ]
            for k, r in (("1 mu0", lam["1mu0"]), ("100 mu0", lam["100mu0"]))
        ],
    )
    t_causes = _table(
        [
            "3 x 4 dense cells, rupture",
            "onset",
            "NRC 10 % at",
            "NRC 50 % at",
            "NRC at 25 %",
            "first breaks at the top plate",
            "separated",
        ],
        [
            [
                f"{law}: {k}",
                _strain(r["damage_onset_strain"]),
                _strain(r["strain_at_nrc_10"]),
                _strain(r["strain_at_nrc_50"]),
                f"{r['ruptured_cells']} of 12",
                _share(r.get("first_wall_breaks_at_top_plate")),
                str(r.get("separated_wall_bonds")),
            ]
            for law, res in by_law.items()
            for k, r in res["causes"]["variants"].items()
        ],
    )
    chain_rows = []
    for law, res in by_law.items():
        t = dict(zip(res["chain"]["time_us"], res["chain"]["ruptured_cells"], strict=True))
        at = [(us, n) for us, n in t.items() if any(abs(us - x) < 0.26 for x in (1, 2, 4, 10, 40))]
        chain_rows.append([f"{law}: ruptured cells (of 60)", *[str(n) for _, n in at]])
    t_chain = _table(
        [
            "one wall bond ruptured at rest (no load), dense tissue",
            *[f"{us:.0f} us" for us, _ in at],
        ],
        chain_rows,
    )
    claim_rows = _claim_rows(by_law, f12["claims"])
    t_claims = _table(
        [
            "the paper's claim",
            "dense (1, 100 mu0), crack law",
            "dense, literal law",
            "sparse (1, 100, 1000 mu0), crack law",
            "sparse, literal law",
        ],
        claim_rows,
    )
    md = "\n\n".join([t_rupture, t_sap, t_debond, t_causes, t_chain, t_claims])
    return md, {"by_law": by_law, "fig12": f12}


def _claim_rows(by_law: dict, c12: dict) -> list[list[str]]:
    """The paper's rupture claims, per structure and law; the debonding ones (Fig 12)."""
    c9 = {law: r["fig9"]["claims"] for law, r in by_law.items()}
    c10 = {law: r["fig10"]["claims"] for law, r in by_law.items()}
    cs = {law: r["sensitivity"]["claims"] for law, r in by_law.items()}
    laws = list(by_law)

    def both(key: str) -> list[str]:
        return [_yes(c9[law][key]) for law in laws] + [_yes(c10[law][key]) for law in laws]

    qs = {
        law: r["fig9_converged"]["claims"]["quasistatic_onset_strain"] for law, r in by_law.items()
    }
    qs1 = {law: c9[law]["quasistatic_onset_strain"] for law in laws}
    qs10 = {law: c10[law]["quasistatic_onset_strain"] for law in laws}
    empty = ["", ""]
    return [
        ["NRC grows like a sigmoid", *both("nrc_grows_like_a_sigmoid")],
        [
            "impact damage starts at a lower strain than quasi-static",
            *both("impact_damage_starts_before_quasistatic"),
        ],
        [
            "quasi-static onset (paper: 10 % dense, 11 % sparse), 1 m/s",
            *[_strain(qs1[law]) for law in laws],
            *[_strain(qs10[law]) for law in laws],
        ],
        [
            f"quasi-static onset at the converged {CONVERGED_SPEED:g} m/s (dense)",
            *[_strain(qs[law]) for law in laws],
            *empty,
        ],
        [
            "damage starts earlier in dense than in sparse tissue (mu0)",
            *[_yes(c10[law]["impact_damage_earlier_in_dense"]) for law in laws],
            *empty,
        ],
        ["low viscosity: damage earlier", *both("low_viscosity_earlier")],
        [
            "low viscosity: damage nearer the plate (high: deeper)",
            *both("low_viscosity_nearer_the_plate"),
        ],
        ["fewer than half the cells survive at 25 %", *both("fewer_than_half_survive_at_25pct")],
        ["first breaks mainly at three-cell junctions", *both("first_breaks_mainly_at_junctions")],
        [
            "lambda_c 1.1: later damage, still a sigmoid (mu0)",
            *[
                _yes(
                    [
                        cs[law]["higher_lambda_later_damage"],
                        cs[law]["higher_lambda_nrc_still_a_sigmoid"],
                    ]
                )
                for law in laws
            ],
            *empty,
        ],
        [
            "debonding (rupture off): starts at three-cell junctions, peels along the lamella",
            _yes([c12["debonding_starts_at_junctions"], c12["debonding_peels_along_the_lamella"]]),
            "",
            *empty,
        ],
        [
            "debonding: low viscosity earlier, nearer the plate",
            _yes([c12["low_viscosity_earlier"], c12["low_viscosity_nearer_the_plate"]]),
            "",
            *empty,
        ],
    ]


def cut(out: Path, store: Path | None = None, sets: Sequence[str] = ()) -> tuple[str, dict]:
    """The cut test (experiments/cut.py) on the dense tissue of the tissue section: each
    case under both laws and three wall dampings. Hours on 2 cores; finished cases are
    read back from ``out``."""
    from .cut import cut_test

    res = cut_test(out, (), sets, store)  # inflates the dense tissue only, if needed
    return cut_table(res), res


def cut_table(res: dict) -> str:
    """The cut test's table: one row per case of ``res`` (:func:`cut_test`'s result)."""
    rows = []
    for c in res["cases"]:
        zeta = "Table 1" if c["damping_ratio"] is None else f"{c['damping_ratio']:g}"
        pred = c.get("predicted_face_stretch_turgor_held")
        rows.append(
            [
                c["law"],
                c["case"],
                zeta,
                f"{c['duration_us']:.0f} us" + ("" if c["ended"] == "completed" else " (unstable)"),
                str(c["ruptured_uncut_cells"]),
                str(c["ruptured_beyond_neighbours"]),
                str(c["separated_uncut_bonds"]),
                f"{c['uncut_turgor_min_ratio']:.2f}",
                f"{c['neighbour_peak_stretch']:.3f}",
                f"{c['neighbour_face_stretch']:.3f}"
                + ("" if pred is None else f" (predicted {pred:.3f})"),
                f"{c['cut_cell_turgor_end_ratio']:.2f}",
            ]
        )
    return _table(
        [
            "law",
            "case",
            "wall damping ratio",
            "ran",
            "uncut cells ruptured",
            "beyond the neighbours",
            "uncut strips separated",
            "lowest uncut turgor / at 0",
            "neighbours' peak stretch / turgid",
            "freed faces' mean stretch / turgid (peak)",
            "cut cells' turgor / at 0",
        ],
        rows,
    )


def laplace_limit(out: Path, sets: Sequence[str] = ()) -> tuple[str, dict]:
    """Laplace's law on the single cells inflated to 25-90 % of their wall's limit point
    (experiments/limits.py)."""
    from . import limits

    rows = limits.laplace(out, sets=sets)
    return limits.laplace_table(rows), {"cases": rows}


def resolution(out: Path, sets: Sequence[str] = ()) -> tuple[str, dict]:
    """The resolution map (experiments/limits.py): which fluid and wall resolutions,
    turgors and viscosities inflate the square cell without going unstable."""
    from . import limits

    rows = limits.run(out, sets=sets)
    return limits.table(rows), {"cases": rows}


def _mn(x) -> str:
    return f"{x * 1e3:.3f}" if isinstance(x, float) else "not converged"


def sphere(out: Path, sets: Sequence[str] = ()) -> tuple[str, dict]:
    """The 3D cell (experiments/sphere.py): the balloon, Laplace, the ringing cell's
    energy, the pressed cell against membrane theory, rate, resolution, containment."""
    from . import sphere as sx

    res = sx.run(out, sets)
    b, c = res["balloon"], res["compression"]
    md = [
        f"**Balloon** (B = 0, {sx.BALLOON_SIZE * 1e6:g} um across at rest, fluid 3 um): "
        "the sampled turgor "
        "against `(2 G t0 / R0)(1/lambda - 1/lambda^7)` at the shell's area stretch",
        "",
    ]
    md += [_table(
        ["node spacing", "share of the limit", "turgor", "stretch", "balloon", "error", "leaked"],
        [[_um(r["node_spacing"]), f"{r['share']:.0%}", f"{r['turgor'] / 1e6:.3f} MPa",
          f"{r['stretch']:.4f}", f"{r['balloon_turgor'] / 1e6:.3f} MPa",
          f"**{_pct(r['error'])}**", str(r["leaked"])] for r in b],
    ), ""]  # fmt: skip
    md += ["**Laplace** (bi-phasic): the mean membrane tension against `P R / 2`, 8 samples", ""]
    md += [_table(
        ["cell", "particles", "turgor", "mean radius", "tension", "P R / 2", "error", "leaked"],
        [[r["case"], f"{r['particles']:,}", f"{r['turgor'] / 1e3:.1f} kPa",
          f"{r['radius'] * 1e6:.2f} um", f"{r['tension']:.4f} N/m",
          f"{r['turgor'] * r['radius'] / 2:.4f} N/m", f"**{_pct(r['laplace'])}**",
          str(r["leaked"])] for r in res["laplace"]],
    ), ""]  # fmt: skip
    e = res["energy"]
    md += [f"**Energy** (undamped, inviscid, {e['particles']} particles, {e['steps']:,} steps, "
           f"the sap at up to {e['peak_load_Pa'] / 1e3:.0f} kPa on the wall): the total "
           f"energy's largest change **{e['max_error_over_peak_ke'] * 100:.2f} %** of the "
           f"peak kinetic energy; over the last five samples "
           f"{e['late_error_over_peak_ke'] * 100:.2f} %, the first five "
           f"{e['early_error_over_peak_ke'] * 100:.2f} %", ""]  # fmt: skip
    strains = c["strains"]
    rows = []
    for i, s in enumerate(strains):
        row = [f"{s:.0%}"]
        for w in ("uni", "bi"):
            run, th = c[f"{w} 1 m/s"]["force_N"][i], c[f"theory-{w}"]
            inc, com = (
                th[k][i] if len(th[k]) > i else th[k][0] for k in ("incompressible", "compressible")
            )
            ratio = f"{run / com:.3f}" if isinstance(com, float) else "-"
            row += [_mn(run), _mn(inc), _mn(com), f"**{ratio}**"]
        rows.append(row)
    md += [
        f"**Pressed between plates** ({sx.PRESS_DIAMETER * 1e6:g} um across when turgid at "
        f"{sx.PRESS_TURGOR / 1e3:g} kPa, fluid and nodes 4 um, {sx.PRESS_SPEED:g} m/s): the "
        "plates' mean force (mN) against the axisymmetric "
        "membrane's, incompressible and with the sap's eq 4",
        "",
    ]
    md += [_table(
        ["strain", "uni run", "uni theory, incompressible", "compressible", "run / compressible",
         "bi run", "bi theory, incompressible", "compressible", "run / compressible"], rows
    ), ""]  # fmt: skip
    f = {k: np.array(v["force_N"]) for k, v in c.items() if isinstance(v, dict) and "force_N" in v}
    rate = f["bi 1 m/s"] / f["bi 0.5 m/s"] - 1
    fine = f["bi 1 m/s"] / f["bi 1 m/s, 3 um"] - 1
    k20, k40 = strains.index(0.2), strains.index(0.4)
    conv = [
        ["rate: 1 against 0.5 m/s, bi-phasic", _pct(rate[k20]), _pct(rate[k40]),
         f"{np.abs(rate[1:]).max() * 100:.2f} %"],
        ["resolution: fluid 4 against 3 um", _pct(fine[k20]), _pct(fine[k40]),
         f"{np.abs(fine[1:]).max() * 100:.2f} %"],
    ]  # fmt: skip
    md += ["**Convergence** (bi-phasic, relative force difference)", ""]
    md += [_table(["check", "at 20 %", "at 40 %", "largest, 10-40 %"], conv), ""]
    cont = [["inflation, uni / bi / bi at 3 um", "-",
             f"{c['inflate-uni']['leaked']} / {c['inflate-bi']['leaked']} / "
             f"{c['inflate-bi-fine']['leaked']}"]]  # fmt: skip
    for k in ("uni 1 m/s", "bi 1 m/s", "bi 0.5 m/s", "bi 1 m/s, 3 um", "bi 1 m/s, 1000 mu0",
              "bi 5 m/s, mu0", "bi 5 m/s, 1000 mu0"):  # fmt: skip
        cont.append([k, f"{c[k]['max_strain']:.1%}", str(c[k]["leaked"])])
    md += ["**Containment**: fluid particles outside the shell at the end", ""]
    md += [_table(["run", "pressed to", "leaked"], cont)]
    return "\n".join(md), res


SECTIONS: dict[str, Section] = {
    "inflation": inflation,
    "laplace-limit": laplace_limit,
    "resolution": resolution,
    "single-cell-figures": single_cell_figures,
    "rate-check": rate_check,
    "cavity": cavity,
    "tissue": tissue,
    "failure": failure,
    "cut": cut,
    "sphere": sphere,
}
# hours on 2 cores (the sphere: 50 min): run only when named (--only tissue)
LONG = {"tissue", "failure", "cut", "sphere"}
STORED = {"tissue", "failure", "cut"}  # the sections that keep their runs in a store


def replace_blocks(text: str, tables: dict[str, str]) -> str:
    """``text`` with each ``<!-- validate:NAME -->`` block replaced by ``tables[NAME]``."""
    for name, table in tables.items():
        n = re.escape(name)
        pat = re.compile(rf"(<!-- validate:{n} -->\n)(?:.*?\n)?(<!-- /validate:{n} -->)", re.S)
        if not pat.search(text):
            raise ValueError(f"no <!-- validate:{name} --> block in the docs")
        text = pat.sub(lambda m, t=table: m.group(1) + t + "\n" + m.group(2), text)
    return text


def blocks(text: str) -> dict[str, str]:
    """The tables now in a docs file, by block name."""
    found = re.findall(r"<!-- validate:([\w-]+) -->\n(?:(.*?)\n)?<!-- /validate:\1 -->", text, re.S)
    return dict(found)


def default_sections() -> list[str]:
    """The sections ``turgor validate`` runs when none is named: all but the LONG ones."""
    return [k for k in SECTIONS if k not in LONG]


def run(
    out: Path,
    only: list[str] | None = None,
    docs: Path | None = None,
    store: Path | None = None,
    sets: Sequence[str] = (),
) -> dict:
    """Run the sections (all, or ``only``), write the tables; update ``docs`` if given.
    ``store``: the LONG sections keep their runs content-addressed there (and share
    them: the failure section's inflations are the tissue section's). ``sets``:
    ``section.key=value`` overrides of every run's keys (a scheme, a step or a
    perturbation, to set its tables beside the defaults'); the tables say so."""
    out.mkdir(parents=True, exist_ok=True)
    tables, results = {}, {"sets": list(sets)}
    for name in only or default_sections():
        t0 = time.perf_counter()
        kwargs = {"store": store} if name in STORED and store is not None else {}
        tables[name], results[name] = SECTIONS[name](out / name, sets=sets, **kwargs)
        results[name + "_wall_time_s"] = time.perf_counter() - t0
    text = "\n\n".join(
        f"<!-- validate:{k} -->\n{v}\n<!-- /validate:{k} -->" for k, v in tables.items()
    )
    given = " with " + ", ".join(f"`--set {k}`" for k in sets) if sets else ""
    (out / "validation_tables.md").write_text(
        f"Generated by `turgor validate`{given} on {time.strftime('%Y-%m-%d')}.\n\n" + text + "\n"
    )
    write_json(out / "results.json", results)
    if docs is not None:
        docs.write_text(replace_blocks(docs.read_text(), tables))
    return {k: results[k + "_wall_time_s"] for k in tables}
