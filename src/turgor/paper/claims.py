"""The paper's claims, figure by figure: what each figure shows and states (in our
words), which figure sets it needs, the numbers measured on them and one verdict per
claim (:data:`HOLDS`, :data:`FAILS` or :data:`NOT_MEASURABLE`). Data and small functions
of a set's ``results.json``; nothing here runs anything."""

from __future__ import annotations

import numbers
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..config import ConfigError
from ..experiments.failure import DEPTH_TIE, RECORD_STRAIN

HOLDS, FAILS, NOT_MEASURABLE = "holds", "does not hold", "not measurable"


@dataclass(frozen=True)
class Verdict:
    claim: str  # what the paper states, in our words
    verdict: str  # HOLDS, FAILS or NOT_MEASURABLE
    measured: str  # the numbers the verdict rests on, or why it cannot be measured


@dataclass(frozen=True)
class Figure:
    name: str
    title: str
    paper: str  # what the paper shows and states, in our words
    sets: tuple[str, ...]  # the figure sets it needs
    images: tuple[tuple[str, str], ...]  # (set, path inside the set's folder)
    measured: Callable[[dict], list[tuple[str, str]]]  # results by set -> table rows
    verdicts: Callable[[dict], list[Verdict]]


# ---------------------------------------------------------------------------- helpers
def _pct(x: Any) -> str:
    return "n/a" if x is None or x != x else f"{100 * x:.2f} %"  # x != x: NaN


def _num(x: Any, fmt: str = ".3g") -> str:
    """A measured value for the report: counts whole (2708, not 2.71e+03), others in ``fmt``."""
    if x is None:
        return "n/a"
    if isinstance(x, numbers.Integral) and not isinstance(x, bool):
        return str(int(x))
    return format(x, fmt)


def _bool_verdict(claim: str, value: Any, measured: str, reason: str = "") -> Verdict:
    """A claim check of a set (True, False, a list per viscosity, or None)."""
    if value is None:
        return Verdict(claim, NOT_MEASURABLE, reason or "the measure is undefined here")
    if isinstance(value, list):
        if not value or any(v is None for v in value):
            return Verdict(claim, NOT_MEASURABLE, reason or "undefined for some runs")
        if all(value):
            return Verdict(claim, HOLDS, measured)
        return Verdict(
            claim, FAILS, f"{measured}; holds for {sum(map(bool, value))} of {len(value)}"
        )
    return Verdict(claim, HOLDS if value else FAILS, measured)


def _no_data(claim: str, what: str) -> Verdict:
    return Verdict(claim, NOT_MEASURABLE, f"the {what} are not in this repository")


def _claims(r: dict, set_name: str) -> dict:
    return (r.get(set_name) or {}).get("claims", {})


def _impacts(r: dict, set_name: str, st: str) -> dict[str, dict]:
    """The impact runs of a failure set, by label ("1mu0", ...), in viscosity order."""
    rows = (r.get(set_name) or {}).get(st, {})
    return {k: v for k, v in rows.items() if k[0].isdigit() and k.endswith("mu0")}


def _each(rows: dict[str, dict], key: str, fmt=None) -> str:
    """``label value`` of ``key`` in each run, e.g. "1mu0 0.19 %, 100mu0 0.37 %"."""
    fmt = fmt or _pct
    return ", ".join(f"{k} {fmt(v.get(key))}" for k, v in rows.items())


def _um(x: Any) -> str:
    return "n/a" if x is None else f"{x * 1e6:.0f} um"


# -------------------------------------------------------------------- figure by figure
def _fig2a_measured(r):
    res = r["fig2a"]
    return [
        (f"tension at stretch 1.5, {k}", f"{v['force_at_1.5_N'] * 1e3:.3g} mN")
        for k, v in res.items()
    ]


def _fig2a_verdicts(r):
    res = r["fig2a"]
    err = max(v["max_rel_error_vs_eq15"] for v in res.values())
    f = {k: v["force_at_1.5_N"] for k, v in res.items()}
    b_lowers = f["A=15,B=0"] > f["A=15,B=0.5"] > f["A=15,B=0.9"]
    a_sooner = f["A=5,B=0.9"] > f["A=15,B=0.9"] > f["A=40,B=0.9"]
    return [
        Verdict(
            "the simulated strip follows the wall law, eq (15)",
            HOLDS if err < 1e-3 else FAILS,
            f"largest relative deviation {err:.1e}",
        ),
        _bool_verdict(
            "a larger B lowers the stiffness after yield (B = 0: elastic)",
            b_lowers,
            "tension at 1.5 for B = 0, 0.5, 0.9 (A = 15): "
            + ", ".join(f"{f[k] * 1e3:.3g}" for k in ("A=15,B=0", "A=15,B=0.5", "A=15,B=0.9"))
            + " mN",
        ),
        _bool_verdict(
            "a larger A makes the wall yield sooner",
            a_sooner,
            "tension at 1.5 for A = 5, 15, 40 (B = 0.9): "
            + ", ".join(f"{f[k] * 1e3:.3g}" for k in ("A=5,B=0.9", "A=15,B=0.9", "A=40,B=0.9"))
            + " mN",
        ),
    ]


UNI, BI = "uni-phasic (B = 0)", "bi-phasic (A = 15, B = 0.9)"


def _fig2b_measured(r):
    res = r["fig2b"]
    rows = []
    for label in (UNI, BI):
        for k, v in res[label].items():
            if k.startswith("force_at_"):
                rows.append(
                    (
                        f"{label}: {k.removeprefix('force_at_').replace('pct_mN', ' %')}",
                        f"{v:.3g} mN",
                    )
                )
    return rows


def _curvature(res: dict, strains=(20, 30, 40)) -> float | None:
    """|F(e3) - 2 F(e2) + F(e1)| / (F(e3) - F(e1)): 0 for a straight force curve."""
    try:
        f1, f2, f3 = (res[f"force_at_{e}pct_mN"] for e in strains)
    except KeyError:
        return None
    return abs(f3 - 2 * f2 + f1) / (f3 - f1)


def _fig2b_verdicts(r):
    res = r["fig2b"]
    hi = max(
        int(k.split("_")[2].removesuffix("pct")) for k in res[UNI] if k.startswith("force_at_")
    )
    key = f"force_at_{hi}pct_mN"
    cu, cb = _curvature(res[UNI]), _curvature(res[BI])
    return [
        _no_data(
            "the bi-phasic wall matches the compressed tomato cell far better than the uni-phasic",
            "digitised tomato-cell data (paper ref 21)",
        ),
        _bool_verdict(
            (
                "the uni-phasic wall overestimates the force beyond 20-25 % (the bi-phasic one "
                "is softer there)"
            ),
            res[BI][key] < res[UNI][key],
            f"force at {hi} %: uni {res[UNI][key]:.3g} mN, bi {res[BI][key]:.3g} mN",
        ),
        _bool_verdict(
            "the bi-phasic force grows about linearly beyond 20 %",
            None if cu is None or cb is None else cb < cu,
            f"curvature |F40 - 2 F30 + F20| / (F40 - F20): bi {_num(cb)}, uni {_num(cu)}",
            "the press stops before 40 % strain",
        ),
    ]


def _fig34_measured(r):
    res = r["fig3-4"]
    rows = []
    for st in ("dense", "sparse"):
        d = res[st]
        rows += [
            (f"{st}: void fraction (centroid hull)", _pct(d["void_fraction"])),
            (
                f"{st}: turgor (wall load); mean EOS pressure",
                f"{d['turgor_kPa']:.1f} kPa; {d['eos_pressure_kPa']:.0f} kPa",
            ),
            (f"{st}: wall stretch mean / max", f"{d['mean_stretch']:.3f} / {d['max_stretch']:.3f}"),
            (
                f"{st}: lamella bonds; F_eq median (min, max)",
                (
                    f"{d['lamella_bonds']}; {_num(d['f_eq_median_uN'], '.0f')} uN "
                    f"({_num(d['f_eq_min_uN'], '.0f')}, {_num(d['f_eq_max_uN'], '.0f')})"
                ),
            ),
            (
                f"{st}: inflation",
                (
                    f"{d['inflation_steps']:,} steps, {d['inflation_time_us']:.0f} us, "
                    f"{d['wall_time_s']:.0f} s wall"
                ),
            ),
        ]
    return rows


def _fig34_verdicts(r):
    res, c = r["fig3-4"], _claims(r, "fig3-4")
    d, s = res["dense"]["void_fraction"], res["sparse"]["void_fraction"]
    return [
        _bool_verdict(
            "the dense tissue has (almost) no intercellular space (target below 2 %)",
            c.get("dense_void_fraction_below_2pct"),
            f"void {_pct(d)}",
        ),
        _bool_verdict(
            "the sparse tissue keeps voids of about 15 % (target 12-18 %)",
            c.get("sparse_void_fraction_12_to_18pct"),
            f"void {_pct(s)}",
        ),
    ]


def _fig5b_measured(r):
    res = r["fig5b"]
    rows = [
        (
            label.replace("_", ", "),
            ", ".join(f"{v:.0f}" for v in row.values()) + " kPa at 5/10/15/20/25 %",
        )
        for label, row in res.items()
        if isinstance(row, dict)
    ]
    return rows + _rate_rows(r.get("tissue-rate-check") or {})


def _rate_rows(rc: dict) -> list[tuple[str, str]]:
    """How far the presses above are from quasi-static: the dense tissue's stress at
    their plate speed against the rate-converged one (mu0), the largest relative
    difference over the strains from 5 % and from 10 %."""
    if "1mu0_max_relative_stress_difference_from_5pct" not in rc:
        return []
    fast, slow = rc["plate_speed_m_per_s"], rc["slower_speed_m_per_s"]
    return [
        (
            f"{fast:g} m/s against the rate-converged {slow:g} m/s (dense, mu0)",
            f"stress differs by at most {_pct(rc['1mu0_max_relative_stress_difference_from_5pct'])}"
            f" from 5 % strain, {_pct(rc['1mu0_the_same_from_10pct'])} from 10 %",
        )
    ]


def _fig5b_verdicts(r):
    res = r["fig5b"]
    out = []
    for wall in ("bi", "uni"):
        k = f"{wall}_dense_over_sparse_stress_min"
        if k in res:
            out.append(
                _bool_verdict(
                    f"dense tissue is stiffer than sparse ({wall}-phasic wall)",
                    res[k] > 1.0,
                    f"dense / sparse stress at least {res[k]:.2f} over 5-25 %",
                )
            )
    out.append(
        _no_data(
            "the simulated curves lie near the apple-tissue measurements",
            "apple-tissue compression data",
        )
    )
    return out


def _fig6_measured(r):
    res = r["fig6"]
    rows = []
    for st in ("dense", "sparse"):
        for k, v in res.get(st, {}).items():
            if isinstance(v, dict):
                rows.append(
                    (
                        f"{st} {k}: oscillation; mean F_bottom; onset",
                        (
                            f"{v['oscillation']:.2f}; {v['mean_force_bottom_mN']:.3g} mN; "
                            f"{_pct(v['onset_strain'])}"
                        ),
                    )
                )
        if st in res:
            rows.append(
                (
                    f"{st} quasi-static: mean F_bottom",
                    f"{res[st]['quasi-static_mean_force_bottom_mN']:.3g} mN",
                )
            )
    return rows


def _fig6_verdicts(r):
    c = _claims(r, "fig6")
    out = []
    for st in ("dense", "sparse"):
        cs = c.get(st, {})
        osc = ", ".join(f"{x:.2f}" for x in cs.get("oscillation", []))
        force = ", ".join(f"{x:.2f}" for x in cs.get("mean_force_over_lowest_viscosity", []))
        onset = ", ".join(_pct(x) for x in cs.get("onset_strain", []))
        out += [
            _bool_verdict(
                f"{st}: the oscillation about the quasi-static curve fades with viscosity",
                cs.get("oscillation_fades_with_viscosity"),
                f"oscillation at 1, 10, 100, 1000 mu0: {osc}",
            ),
            _bool_verdict(
                f"{st}: more viscosity transmits more force (small to 10 mu0, clear from 100 mu0)",
                cs.get("more_viscosity_more_force"),
                f"mean force / mu0's: {force}",
            ),
            _bool_verdict(
                f"{st}: a higher viscosity shortens the lag between strain and force",
                cs.get("higher_viscosity_shorter_lag"),
                f"onset strains: {onset}",
            ),
        ]
    out += [
        _bool_verdict(
            "the inertial effect is stronger in dense tissue (relative oscillation)",
            c.get("inertial_effect_stronger_in_dense_relative"),
            "oscillation at mu0, dense vs sparse",
        ),
        _bool_verdict(
            "the inertial effect is stronger in dense tissue (absolute RMS deviation)",
            c.get("inertial_effect_stronger_in_dense_absolute"),
            "RMS deviation at mu0, dense vs sparse",
        ),
    ]
    return out


def _fig7_measured(r):
    res = r["fig7"]
    return [(f"{k}: {q}", f"{v:.3g} m/s") for k, row in res.items() for q, v in row.items()]


def _fig7_verdicts(r):
    lo, hi = r["fig7"].get("mu0", {}), r["fig7"].get("100mu0", {})
    a, b = lo.get("v_rms_relative"), hi.get("v_rms_relative")
    return [
        _bool_verdict(
            "at low viscosity the fluid is pushed aside more (more motion relative to the cell)",
            None if a is None or b is None else a > b,
            f"RMS fluid speed about the mean at 7 %: mu0 {_num(a)} m/s, 100 mu0 {_num(b)} m/s",
        )
    ]


def _damage_rows(r, set_name, key):
    res = r.get(set_name, {}).get(key, {})
    rows = []
    for label, d in res.items():
        if isinstance(d, dict):
            rows.append(
                (
                    f"{key} {label}: onset; strain at NRC 50 %; ruptured at the end",
                    (
                        f"{_pct(d.get('damage_onset_strain'))}; "
                        f"{_pct(d.get('strain_at_nrc_50'))}; {_num(d.get('ruptured_cells'))}"
                    ),
                )
            )
    return rows


def _sap_rows(r, set_name, key):
    """What the ruptured walls did with the cells' sap and the walls (docs/outputs.md)."""
    rows = []
    for label, d in _impacts(r, set_name, key).items():
        rows.append(
            (
                f"{key} {label}: sap drained; escaped; wall bonds cracked, separated; mean "
                "transmitted force 10-25 %",
                (
                    f"{_pct(d.get('drained_sap_fraction'))}; "
                    f"{_pct(d.get('escaped_fluid_fraction'))}; "
                    f"{_num(d.get('cracked_wall_bonds'))}, {_num(d.get('separated_wall_bonds'))}; "
                    f"{_num(d.get('mean_force_bottom_10_25pct_mN'))} mN"
                ),
            )
        )
    return rows


def _lambda_verdicts(r):
    c = _claims(r, "rupture-sensitivity")
    rows = (r.get("rupture-sensitivity") or {}).get("dense_1mu0", {})
    return [
        _bool_verdict(
            "dense, lambda_c = 1.1: damage starts at a higher strain than at 1.05",
            c.get("higher_lambda_later_damage"),
            "onset of the mu0 impacts: " + _each(rows, "damage_onset_strain"),
        ),
        _bool_verdict(
            "dense, lambda_c = 1.1: NRC still grows like a sigmoid",
            c.get("higher_lambda_nrc_still_a_sigmoid"),
            "ruptured cells at the end: " + _each(rows, "ruptured_cells", str),
        ),
    ]


def _fig8_measured(r):
    return _damage_rows(r, "fig9", "dense")[:3] + _damage_rows(r, "fig10", "sparse")[:4]


def _fig8_verdicts(r):
    out = []
    for set_name, st in (("fig9", "dense"), ("fig10", "sparse")):
        c = _claims(r, set_name)
        runs = _impacts(r, set_name, st)
        out += [
            _bool_verdict(
                f"{st}: damage starts earlier at low viscosity",
                c.get("low_viscosity_earlier"),
                f"onset strain (earlier by more than a record, {_pct(RECORD_STRAIN)}): "
                + _each(runs, "damage_onset_strain"),
            ),
            _bool_verdict(
                f"{st}: damage starts nearer the plate at low viscosity, deeper at high",
                c.get("low_viscosity_nearer_the_plate"),
                f"mean depth of the first damaged tenth of the cells (nearer by more than "
                f"{_um(DEPTH_TIE)}): " + _each(runs, "mean_depth_of_first_tenth", _um),
            ),
        ]
        top = [
            (r[set_name][st].get(f"{f}mu0") or {}).get("first_wall_breaks_at_top_plate")
            for f in (1, 100)
        ]
        out.append(
            _bool_verdict(
                f"{st}: the first walls break mainly at the impacting (top) plate",
                None if None in top else [t > 0.5 for t in top],
                "share of the first tenth of the wall breaks at the top plate, mu0 and "
                f"100 mu0: {_pct(top[0])}, {_pct(top[1])}",
                "no wall broke in a run",
            )
        )
    return out


def _rupture_verdicts(r, set_name, st, paper_qs):
    c = _claims(r, set_name)
    qs = c.get("quasistatic_onset_strain")
    runs = _impacts(r, set_name, st)
    out = [
        _bool_verdict(
            f"{st}: the number of ruptured cells grows like a sigmoid with strain",
            c.get("nrc_grows_like_a_sigmoid"),
            "a logistic fit better than a line, per viscosity: "
            + ", ".join(
                f"{k} {'yes' if (v.get('nrc_sigmoid') or {}).get('sigmoid') else 'no'}"
                for k, v in runs.items()
            ),
        ),
        _bool_verdict(
            f"{st}: under impact damage starts at a lower strain than quasi-statically",
            c.get("impact_damage_starts_before_quasistatic"),
            f"quasi-static onset {_pct(qs)}; impacts " + _each(runs, "damage_onset_strain"),
        ),
        _bool_verdict(
            f"{st}: fewer than half the cells survive at 25 % strain",
            c.get("fewer_than_half_survive_at_25pct"),
            "ruptured cells at the end: " + _each(runs, "ruptured_cells", str),
        ),
        _bool_verdict(
            f"{st}: quasi-static damage starts near {paper_qs:.0%} strain (within a factor 1.5)",
            None if qs is None else bool(paper_qs / 1.5 <= qs <= paper_qs * 1.5),
            f"quasi-static onset {_pct(qs)}, the paper {paper_qs:.0%}",
        ),
    ]
    if "impact_damage_earlier_in_dense" in c:
        dense = (r.get(set_name) or {}).get(st, {}).get("dense_1mu0", {})
        sparse = runs.get("1mu0", {})
        out.append(
            _bool_verdict(
                "damage starts earlier in dense than in sparse tissue",
                c["impact_damage_earlier_in_dense"],
                f"onset of the mu0 impacts: dense {_pct(dense.get('damage_onset_strain'))}, "
                f"sparse {_pct(sparse.get('damage_onset_strain'))}",
            )
        )
    return out


def _fig11_verdicts(r):
    return [
        _bool_verdict(
            f"{st}: cells rupture first where three cells meet",
            _claims(r, s).get("first_breaks_mainly_at_junctions"),
            (
                "share of the damaged cells whose first break lies near a three-cell "
                "junction (more than half, and more than that share of the wall): "
                + ", ".join(
                    f"{k} {_pct(v.get('first_breaks_at_junction'))} "
                    f"(wall {_pct(v.get('wall_share_near_junction'))})"
                    for k, v in _impacts(r, s, st).items()
                )
            ),
        )
        for s, st in (("fig9", "dense"), ("fig10", "sparse"))
    ]


def _fig12_measured(r):
    res = r["fig12"]["dense"]
    return [
        (
            f"dense {k}: onset; strain at NFB 10 %; failed bonds at the end",
            (
                f"{_pct(d.get('damage_onset_strain'))}; {_pct(d.get('strain_at_nfb_10'))}; "
                f"{_pct(d.get('failed_bond_fraction'))}"
            ),
        )
        for k, d in res.items()
    ]


def _fig12_verdicts(r):
    c = _claims(r, "fig12")
    runs = _impacts(r, "fig12", "dense")
    return [
        _bool_verdict(
            "debonding starts earlier at low viscosity",
            c.get("low_viscosity_earlier"),
            f"onset strain (earlier by more than a record, {_pct(RECORD_STRAIN)}): "
            + _each(runs, "damage_onset_strain"),
        ),
        _bool_verdict(
            "debonding starts nearer the plate at low viscosity",
            c.get("low_viscosity_nearer_the_plate"),
            f"mean depth of the first failed tenth (nearer by more than {_um(DEPTH_TIE)}): "
            + _each(runs, "mean_depth_of_first_tenth", _um),
        ),
    ]


def _fig13_verdicts(r):
    c = _claims(r, "fig12")
    d = r["fig12"]["dense"].get("1mu0", {})
    return [
        _bool_verdict(
            "the lamella fails first where three cells meet",
            c.get("debonding_starts_at_junctions"),
            (
                f"first breaks near a junction {_pct(d.get('first_breaks_at_junction'))} (wall "
                f"share there {_pct(d.get('wall_share_near_junction'))})"
            ),
        ),
        _bool_verdict(
            "then it peels along the shared walls",
            c.get("debonding_peels_along_the_lamella"),
            f"breaks next to an earlier break {_pct(d.get('lamella_breaks_peeling'))}",
        ),
    ]


FIGURES: tuple[Figure, ...] = (
    Figure(
        "fig2a",
        "Fig 2a: a wall strip in uniaxial stretch",
        (
            "Force against stretch of a strip of wall for several A and B of eq (14)-(15): A "
            "sets the stretch at which the wall yields, B how far its stiffness drops after (B = "
            "0: elastic)."
        ),
        ("fig2a",),
        (("fig2a", "fig2a.png"),),
        _fig2a_measured,
        _fig2a_verdicts,
    ),
    Figure(
        "fig2b",
        "Fig 2b: a single cell compressed between plates",
        (
            "A turgid cell (200 kPa) pressed to 45 %, uni-phasic (B = 0) against bi-phasic (A = "
            "15, B = 0.9) wall, beside a compressed tomato cell: the bi-phasic wall agrees much "
            "better and grows about linearly beyond 20 %; the uni-phasic one overestimates the "
            "force beyond 20-25 %."
        ),
        ("fig2b",),
        (("fig2b", "fig2b.png"),),
        _fig2b_measured,
        _fig2b_verdicts,
    ),
    Figure(
        "fig3",
        "Fig 3-4: the tissues made and inflated",
        (
            "Cells in a slightly randomised brick pattern, glued by the middle lamella and "
            "inflated by osmosis: placed close, they make a dense tissue whose walls press "
            "together; placed apart, a sparse one with about 15 % intercellular space."
        ),
        ("fig3-4",),
        (
            ("fig3-4", "inflate_dense/tissue_initial.png"),
            ("fig3-4", "inflate_dense/tissue_turgid.png"),
            ("fig3-4", "inflate_sparse/tissue_turgid.png"),
        ),
        _fig34_measured,
        _fig34_verdicts,
    ),
    Figure(
        "fig5b",
        "Fig 5b: quasi-static compression of the tissue",
        (
            "Stress against strain of the dense and the sparse tissue, uni- and bi-phasic walls, "
            "beside apple tissue: dense is stiffer than sparse."
        ),
        ("fig5b", "tissue-rate-check"),
        (("fig5b", "fig5b.png"),),
        _fig5b_measured,
        _fig5b_verdicts,
    ),
    Figure(
        "fig6",
        "Fig 6: force transmitted under a 5 m/s impact",
        (
            "Bottom-plate force against strain at 1, 10, 100 and 1000 mu0, with the quasi-static "
            "curve: the force oscillates about it, less at higher viscosity; more viscosity "
            "transmits more force (little up to 10 mu0, clearly from 100 mu0) and shortens the "
            "lag; the inertial effect is stronger in dense tissue."
        ),
        ("fig6",),
        (("fig6", "fig6_dense.png"), ("fig6", "fig6_sparse.png")),
        _fig6_measured,
        _fig6_verdicts,
    ),
    Figure(
        "fig7",
        "Fig 7: fluid velocities in an impacted cell",
        (
            "A cell hit at 5 m/s, its fluid's velocities at 7 % strain for mu0 and 100 mu0: at "
            "low viscosity the fluid is pushed aside more, so the cell deforms more locally."
        ),
        ("fig7",),
        (("fig7", "fig7_mu0.png"), ("fig7", "fig7_100mu0.png")),
        _fig7_measured,
        _fig7_verdicts,
    ),
    Figure(
        "fig8",
        "Fig 8: walls rupturing under impact",
        (
            "Snapshots of dense and sparse tissue hit at 5 m/s with wall rupture: damage starts "
            "near the plate at low viscosity, later and deeper at high viscosity."
        ),
        ("fig9", "fig10"),
        (("fig9", "dense_1mu0/damage_quarter.png"), ("fig10", "sparse_1mu0/damage_quarter.png")),
        _fig8_measured,
        _fig8_verdicts,
    ),
    Figure(
        "fig9",
        "Fig 9: dense tissue, rupture under impact",
        (
            "Transmitted force and number of ruptured cells (NRC) against strain: NRC grows like "
            "a sigmoid, damage starts at a lower strain than quasi-statically (10 % there), "
            "fewer than half the cells survive at 25 %. With a higher critical stretch "
            "(lambda_c = 1.1) the picture is the same, the damage at higher strain."
        ),
        ("fig9", "rupture-sensitivity"),
        (("fig9", "fig9.png"), ("rupture-sensitivity", "lambda_1.1/rupture-sensitivity.png")),
        lambda r: _damage_rows(r, "fig9", "dense") + _sap_rows(r, "fig9", "dense"),
        lambda r: _rupture_verdicts(r, "fig9", "dense", 0.10) + _lambda_verdicts(r),
    ),
    Figure(
        "fig10",
        "Fig 10: sparse tissue, rupture under impact",
        (
            "As Fig 9 for the sparse tissue at 1, 100 and 1000 mu0 (quasi-static onset 11 %): "
            "damage starts later than in dense tissue."
        ),
        ("fig10",),
        (("fig10", "fig10.png"),),
        lambda r: _damage_rows(r, "fig10", "sparse") + _sap_rows(r, "fig10", "sparse"),
        lambda r: _rupture_verdicts(r, "fig10", "sparse", 0.11),
    ),
    Figure(
        "fig11",
        "Fig 11: where the first walls break",
        "Detail of rupturing cells: walls break first in the region common to three cells.",
        ("fig9", "fig10"),
        (("fig9", "dense_1mu0/damage_onset.png"), ("fig10", "sparse_1mu0/damage_onset.png")),
        lambda r: [],
        _fig11_verdicts,
    ),
    Figure(
        "fig12",
        "Fig 12: dense tissue, lamella debonding under impact",
        (
            "Transmitted force and number of failed lamella bonds (NFB) against strain for mu0 "
            "and 100 mu0."
        ),
        ("fig12",),
        (("fig12", "fig12.png"),),
        _fig12_measured,
        _fig12_verdicts,
    ),
    Figure(
        "fig13",
        "Fig 13: how the middle lamella fails",
        (
            "Snapshots of failing lamella: it fails first where three cells meet, then peels "
            "along the shared walls."
        ),
        ("fig12",),
        (("fig12", "dense_1mu0/damage_quarter.png"),),
        lambda r: [],
        _fig13_verdicts,
    ),
)
ALIASES = {"fig4": "fig3", "fig3-4": "fig3"}


def figure_names() -> list[str]:
    return [f.name for f in FIGURES]


def select(names: list[str]) -> list[Figure]:
    """The figures named (all when none), in the paper's order; unknown names raise."""
    wanted = {ALIASES.get(n, n) for n in names}
    unknown = sorted(wanted - set(figure_names()))
    if unknown:
        raise ConfigError(
            f"figure {unknown[0]!r}: not a figure of the paper; choose from "
            + ", ".join([*figure_names(), *ALIASES])
        )
    return [f for f in FIGURES if not names or f.name in wanted]
