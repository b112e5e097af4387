"""The paper by one command: ``turgor paper [FIGURE ...] --out DIR [--quick]``.

Runs the figure sets behind every figure of the paper (or the ones named) and writes a
report, ``report.md`` and ``report.html`` (the same content; the HTML embeds its
figures, so it reads offline). Each figure sits beside what the paper states for it
(in our words), the numbers measured, and one verdict line per claim: ``holds``,
``does not hold`` or ``not measurable`` with the reason.

Reuse: each set lives in ``sets/<set>-<key>``, the key a hash of the set, its options
and the code; a set whose ``results.json`` is there is read back, not run. The tissue
sets' runs are content-addressed on their own (``runs/<scenario>-<key>``, see
:func:`turgor.lifecycle.run_key`): a run that two sets share runs once, and an
interrupted reproduction resumes each unfinished run from its checkpoint.

``--quick``: the same sets on a reduced problem (2 x 3 tissue of 50 um cells with 175
particles each, the single cell pressed faster and less far) that runs in minutes;
its verdicts describe that reduced problem, not the paper's.

``--set KEY=VALUE`` (repeatable): every run of the tissue sets with that key changed
(an engine setting, a turgor, a wall stiffness); the sets' folders and runs are keyed by
it, so such a report sits beside the default one in the same ``--out``. The single-cell
sets run as they are.
"""

from __future__ import annotations

import base64
import hashlib
import html
import json
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .config import ConfigError
from .experiments.failure import DEPTH_TIE, RECORD_STRAIN
from .output.files import folder_lock, write_json

HOLDS, FAILS, NOT_MEASURABLE = "holds", "does not hold", "not measurable"
MAX_PNG_BYTES = 200_000

QUICK_TISSUE = (
    "tissue.rows=2",
    "tissue.columns=3",
    "cell.size=50e-6",
    "cell.wall_particles=50",
    "cell.fluid_particles=125",
)
# per set: keyword arguments of the set function (full paper, --quick)
OPTIONS: dict[str, tuple[dict, dict]] = {
    "fig2a": ({}, {}),
    "fig2b": ({}, {"speed": 1.0, "max_strain": 0.3}),
    "fig7": ({}, {}),
    "fig3-4": ({}, {"sets": QUICK_TISSUE}),
    "fig5b": ({}, {"sets": QUICK_TISSUE}),
    "fig6": ({}, {"sets": QUICK_TISSUE}),
    "fig9": ({}, {"sets": QUICK_TISSUE}),
    "fig10": ({}, {"sets": QUICK_TISSUE}),
    "fig12": ({}, {"sets": QUICK_TISSUE}),
}
TISSUE_SETS = {"fig5b", "fig6", "fig9", "fig10", "fig12"}  # start from fig3-4's tissues
TISSUE_RUN_SETS = TISSUE_SETS | {"fig3-4"}  # sets of tissue runs: stored, and take --set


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
    return "n/a" if x is None else format(x, fmt)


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
    return [
        (
            label.replace("_", ", "),
            ", ".join(f"{v:.0f}" for v in row.values()) + " kPa at 5/10/15/20/25 %",
        )
        for label, row in res.items()
        if isinstance(row, dict)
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
        ("fig5b",),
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
            "fewer than half the cells survive at 25 %."
        ),
        ("fig9",),
        (("fig9", "fig9.png"),),
        lambda r: _damage_rows(r, "fig9", "dense"),
        lambda r: _rupture_verdicts(r, "fig9", "dense", 0.10),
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
        lambda r: _damage_rows(r, "fig10", "sparse"),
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


# ------------------------------------------------------------------------ running sets
def set_key(name: str, options: dict) -> str:
    from .provenance import code_hash

    text = json.dumps(
        {"set": name, "options": options, "code": code_hash()}, sort_keys=True, default=list
    )
    return hashlib.sha256(text.encode()).hexdigest()[:12]


SET_TIME = "set_time.json"  # in a set's folder: how long the set took when it ran


def set_time(folder: Path) -> tuple[float | None, bool]:
    """(wall seconds set ``folder`` took when it ran, None if unknown; whether it ran
    beside other sets, under ``--jobs``, so that its span is not its own cost)."""
    try:
        d = json.loads((folder / SET_TIME).read_text())
        return float(d["wall_time_s"]), bool(d.get("beside_other_sets", False))
    except (OSError, ValueError, KeyError, TypeError):
        return None, False


def run_set(
    name: str,
    options: dict,
    out: Path,
    turgid: list[Path],
    defer: bool = False,
    started: float | None = None,
) -> tuple[dict, Path, tuple[float | None, bool], bool]:
    """(results, folder, its :func:`set_time` (seconds, whether it ran beside other
    sets), whether it was read back) of one figure set. ``defer``: a run the set needs that is not
    finished raises :class:`turgor.experiments.tissue.Pending` instead of running here;
    ``started``: when the set was first attempted (its wall time counts from there)."""
    from .experiments.registry import FIGURES as SETS
    from .experiments.tissue import Store

    folder = out / "sets" / f"{name}-{set_key(name, options)}"
    done = folder / "results.json"
    if done.exists():
        return json.loads(done.read_text()), folder, set_time(folder), True
    fn, _ = SETS[name]
    kwargs = dict(options)
    if name in TISSUE_RUN_SETS:
        kwargs["store"] = Store(out / "runs", defer)
        kwargs["sets"] = list(kwargs.get("sets", ()))
    if name in TISSUE_SETS:
        kwargs["turgid"] = turgid
    t0 = started if started is not None else time.perf_counter()
    fn(folder, **kwargs)
    took = time.perf_counter() - t0
    write_json(folder / SET_TIME, {"wall_time_s": took, "beside_other_sets": defer})
    # read back what the set wrote (NaN as null), as a later report will
    return json.loads(done.read_text()), folder, (took, defer), False


def reproduce(
    out: Path,
    names: list[str] | None = None,
    quick: bool = False,
    say: Callable[[str], None] = print,
    jobs: int = 1,
    overrides: Sequence[str] = (),
) -> dict:
    """Run what the figures need and write the report; a dict of what was done. ``out``
    is locked while it runs: a second reproduction into it is refused (ConfigError).
    ``jobs`` > 1: the tissue sets' runs go to that many one-thread worker processes
    (:func:`_in_parallel`); the results are those of ``jobs = 1``. ``overrides``
    (``KEY=VALUE``, as ``turgor run --set``) apply to every run of the tissue sets (Fig 3-6,
    8-13), whose folders and runs they key; the single-cell sets run as they are. They
    are checked before anything runs (a bad key or value: ConfigError)."""
    figures = select(list(names or []))
    if jobs < 1:
        raise ConfigError(f"--jobs {jobs}: must be >= 1")
    check_overrides(overrides, [s for f in figures for s in f.sets])
    with folder_lock(out, kind="reproduction", markers=("paper.json", "sets", "runs")):
        return _reproduce(out, figures, quick, say, jobs, list(overrides))


# the built-in scenarios whose keys each tissue set's runs have (besides inflation,
# compression and impact): an override must be valid for them all
FAILURE_SCENARIOS = {
    "fig9": ("tissue-impact-rupture", "tissue-compress-rupture"),
    "fig10": ("tissue-impact-rupture", "tissue-compress-rupture"),
    "fig12": ("tissue-impact-debond",),
}


def check_overrides(overrides: Sequence[str], sets: Sequence[str]) -> None:
    """Raise ConfigError, naming the key, if an override is not valid for the tissue
    scenarios that the figure sets ``sets`` run."""
    from .config import load_scenario
    from .plausibility import check_plausible

    if not overrides:
        return
    names = ["tissue-inflate", "tissue-compress", "tissue-impact"]
    names += [n for s in sets for n in FAILURE_SCENARIOS.get(s, ())]
    for name in dict.fromkeys(names):
        check_plausible(load_scenario(name, list(overrides)))


class _Sets:
    """The figure sets of one reproduction: what each gave so far."""

    def __init__(
        self, out: Path, quick: bool, say: Callable[[str], None], overrides: Sequence[str] = ()
    ):
        self.out, self.quick, self.say = out, quick, say
        self.overrides = list(overrides)  # for every run of the tissue sets
        self.results: dict = {}
        self.folders: dict = {}
        self.errors: dict = {}
        self.times: dict = {}
        self.read_back: dict = {}
        self.beside: dict = {}  # whether the set ran beside others (--jobs)
        self.turgid: list[Path] = []  # fig3-4's turgid tissues, once it is done

    def attempt(self, name: str, defer: bool = False, started: float | None = None):
        """Run or read back set ``name``; with ``defer``, the :class:`Pending` that
        stopped it (every run of the set not finished yet), else None."""
        from .experiments.tissue import Pending

        options = OPTIONS[name][1 if self.quick else 0]
        if self.overrides and name in TISSUE_RUN_SETS:
            options = {**options, "sets": [*options.get("sets", ()), *self.overrides]}
        try:
            got = run_set(name, options, self.out, self.turgid, defer, started)
        except Pending as pending:
            return pending
        except RuntimeError as exc:  # a run of the set failed or did not converge
            self.errors[name] = str(exc)
            self.say(f"[paper] set {name}: {exc}")
            return None
        self.results[name], self.folders[name], timing, self.read_back[name] = got
        self.times[name], self.beside[name] = timing
        self.say(f"[paper] set {name}: {_took(self.times[name], self.read_back[name])}")
        if name == "fig3-4":
            self.turgid = [Path(got[0][s]["turgid_state"]) for s in ("dense", "sparse")]
        return None


def _reproduce(
    out: Path, figures: list[Figure], quick: bool, say, jobs: int = 1, overrides=()
) -> dict:
    needed = list(dict.fromkeys(s for f in figures for s in f.sets))
    if any(s in TISSUE_SETS for s in needed) and "fig3-4" not in needed:
        needed.insert(0, "fig3-4")  # the tissue sets start from its turgid tissues
    order = ["fig3-4", *[s for s in needed if s != "fig3-4"]] if "fig3-4" in needed else needed
    out.mkdir(parents=True, exist_ok=True)
    sets = _Sets(out, quick, say, overrides)
    t_all = time.perf_counter()
    if jobs > 1:
        _in_parallel(sets, order, jobs)
    else:
        for name in order:
            say(f"[paper] set {name}{' (quick)' if quick else ''}: running or reading back")
            sets.attempt(name)
    wall = time.perf_counter() - t_all
    results, folders, errors = sets.results, sets.folders, sets.errors
    info = {
        "quick": quick,
        "jobs": jobs,
        "overrides": list(overrides),
        "figures": [f.name for f in figures],
        "sets": {
            n: {
                "folder": str(folders.get(n, "")),
                "wall_time_s": sets.times.get(n),
                "read_back": sets.read_back.get(n, False),
                "beside_other_sets": sets.beside.get(n, False),
                "error": errors.get(n),
            }
            for n in order
        },
        "wall_time_s": wall,
    }
    write_report(out, figures, results, folders, errors, info)
    write_json(out / "paper.json", info)
    return info


def _in_parallel(sets: _Sets, order: list[str], jobs: int) -> None:
    """Every set of ``order``, their runs on ``jobs`` one-thread worker processes.

    Each set is attempted with a deferring store: every run it needs that is not
    finished comes back in one :class:`Pending` and goes to the pool (once, however many
    sets need it); when the first of them is done, the set is attempted again (finished
    runs read back), until it completes. The cell sets run here meanwhile;
    the tissue sets start once fig3-4 has made their tissues. A signal (SIGINT, SIGTERM)
    stops the workers' runs at their next record with a checkpoint, as in a single run,
    and the same command continues."""
    import multiprocessing
    import signal
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    from .config import dump_scenario
    from .run import run_resolved

    say = sets.say
    started: dict[str, float] = {}
    waiting: dict[Path, list[str]] = {}  # run folder -> the sets to attempt when it is done
    running: dict = {}  # future -> run folder
    queued: set[Path] = set()  # every run folder handed to the pool
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"))

    def attempt(name: str) -> None:
        pending = sets.attempt(name, True, started.setdefault(name, time.perf_counter()))
        if pending is None:
            return
        folder = pending.runs[0][1]  # the set is attempted again when this one is done
        waiting.setdefault(folder, []).append(name)
        for sc, run_folder, turgid in pending.runs:
            if run_folder in queued:
                continue
            queued.add(run_folder)
            start = str(turgid) if turgid else None
            fut = pool.submit(run_resolved, dump_scenario(sc), str(run_folder), start, 1)
            running[fut] = run_folder
            say(f"[paper] run {run_folder.name} (for {name}): queued; {len(running)} to go")

    def stop(signum, frame):
        raise KeyboardInterrupt(signal.Signals(signum).name)

    old_term = signal.signal(signal.SIGTERM, stop)
    try:
        tissue = [n for n in order if n in TISSUE_SETS]
        if "fig3-4" in order:
            attempt("fig3-4")
        for name in order:
            if name not in TISSUE_RUN_SETS:
                attempt(name)  # the cell sets, here, while the pool works
        while tissue or running:
            if tissue and ("fig3-4" not in order or "fig3-4" in sets.results
                           or "fig3-4" in sets.errors):  # fmt: skip
                for name in tissue:
                    attempt(name)
                tissue = []
            if not running:
                continue
            done, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in done:
                folder = running.pop(fut)
                names = waiting.pop(folder, [])
                try:
                    status = fut.result()["status"]
                except Exception as exc:  # noqa: BLE001 - a worker died: the sets say so
                    for name in names:
                        sets.errors[name] = f"{folder}: {type(exc).__name__}: {exc}"
                    continue
                say(f"[paper] run {folder.name}: {status}")
                if status == "interrupted":
                    raise KeyboardInterrupt(f"{folder}: interrupted (checkpoint written)")
                for name in names:
                    attempt(name)
    except KeyboardInterrupt:
        # the pool's workers are this process's only children: each checkpoints at its
        # next record, as a single run does
        for proc in multiprocessing.active_children():
            os.kill(proc.pid, signal.SIGINT)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        signal.signal(signal.SIGTERM, old_term)


# ---------------------------------------------------------------------------- the report
def small_png(src: Path, dst: Path, limit: int = MAX_PNG_BYTES) -> Path:
    """Copy ``src`` to ``dst``, scaled down (and then palette-quantised) until it is
    under ``limit`` bytes."""
    from PIL import Image

    img = Image.open(src).convert("RGB")
    width = min(img.width, 1100)
    for attempt in range(6):
        im = (
            img
            if width == img.width
            else img.resize((width, round(img.height * width / img.width)), Image.LANCZOS)
        )
        if attempt:
            im = im.quantize(colors=128)
        im.save(dst, optimize=True)
        if dst.stat().st_size <= limit:
            break
        width = int(width * 0.8)
    return dst


def verdicts_for(fig: Figure, results: dict, errors: dict) -> list[Verdict]:
    missing = [s for s in fig.sets if s not in results]
    if missing:
        why = "; ".join(f"set {s}: {errors.get(s, 'not run')}" for s in missing)
        return [Verdict(fig.title, NOT_MEASURABLE, f"a run failed ({why})")]
    return fig.verdicts(results)


def write_report(out: Path, figures, results, folders, errors, info) -> None:
    """report.md and report.html, the same blocks rendered twice; written whole."""
    figdir = out / "figures"
    figdir.mkdir(exist_ok=True)
    blocks: list[tuple] = [
        (
            "h1",
            "turgor: the paper reproduced" + (" (quick, reduced problem)" if info["quick"] else ""),
        )
    ]
    counts = {HOLDS: 0, FAILS: 0, NOT_MEASURABLE: 0}
    body: list[tuple] = []
    for fig in figures:
        body.append(("h2", fig.title))
        body.append(("p", "**The paper:** " + fig.paper))
        for set_name, rel in fig.images:
            src = folders.get(set_name, Path("-")) / rel
            if src.exists():
                dst = figdir / f"{fig.name}_{rel.replace('/', '_')}"
                body.append(("img", small_png(src, dst), f"{set_name}: {rel}"))
        if all(s in results for s in fig.sets):
            rows = fig.measured(results)
            if rows:
                body.append(("table", ["measured", "value"], [list(r) for r in rows]))
        vs = verdicts_for(fig, results, errors)
        for v in vs:
            counts[v.verdict] += 1
        body.append(("verdicts", vs))
    sets = "; ".join(
        f"{n} "
        + ("failed" if d["error"] else _took(d["wall_time_s"], d["read_back"]))
        + (" side by side" if d.get("beside_other_sets") else "")
        for n, d in info["sets"].items()
    )
    done = [d for d in info["sets"].values() if not d["error"]]
    ran = [d["wall_time_s"] for d in done]
    total = ""
    if any(d.get("beside_other_sets") for d in done):  # spans overlap: a sum means nothing
        total = "; sets that ran side by side (--jobs) give their span, not their cost"
    elif ran and None not in ran:
        total = f"; the sets took {sum(ran):.0f} s when they ran"
    blocks.append(
        (
            "p",
            (
                f"Made {time.strftime('%Y-%m-%d %H:%M')} by `turgor "
                f"paper{' --quick' if info['quick'] else ''}"
                + "".join(f" --set {o}" for o in info.get("overrides", ()))
                + f"` ({_version()}); "
                f"this command {info['wall_time_s']:.0f} s wall{total}; sets: {sets}."
            ),
        )
    )
    blocks.append(
        (
            "p",
            (
                f"Verdicts: {counts[HOLDS]} hold, {counts[FAILS]} do not hold, "
                f"{counts[NOT_MEASURABLE]} not measurable."
            ),
        )
    )
    if info.get("overrides"):
        blocks.append(
            (
                "p",
                "Every run of the tissue sets (Fig 3-6, 8-13) with "
                + ", ".join(f"`{o}`" for o in info["overrides"])
                + "; the single-cell sets (Fig 2a, 2b, 7) as they are.",
            )
        )
    if info["quick"]:
        blocks.append(
            (
                "p",
                (
                    "A quick report runs each set on a reduced problem (a 2 x 3 tissue of small "
                    "cells, a faster and shorter single-cell press): it shows the pipeline "
                    "works; its verdicts describe that problem, not the paper's."
                ),
            )
        )
    blocks += body
    _write_whole(out / "report.md", render_markdown(blocks, out))
    _write_whole(out / "report.html", render_html(blocks))


def _took(seconds: float | None, read_back: bool) -> str:
    ran = "time unknown" if seconds is None else f"{seconds:.0f} s"
    return f"read back (ran {ran})" if read_back else ran


def _version() -> str:
    from .provenance import version_string

    return version_string()


def _write_whole(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def _verdict_line(v: Verdict) -> str:
    return f"**{v.verdict}**: {v.claim} ({v.measured})"


def render_markdown(blocks: list[tuple], out: Path) -> str:
    lines = []
    for b in blocks:
        kind = b[0]
        if kind == "h1":
            lines += [f"# {b[1]}", ""]
        elif kind == "h2":
            lines += [f"## {b[1]}", ""]
        elif kind == "p":
            lines += [b[1], ""]
        elif kind == "img":
            lines += [f"![{b[2]}]({b[1].relative_to(out).as_posix()})", ""]
        elif kind == "table":
            head, rows = b[1], b[2]
            lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            lines += ["| " + " | ".join(r) + " |" for r in rows]
            lines.append("")
        elif kind == "verdicts":
            lines += [f"- {_verdict_line(v)}" for v in b[1]]
            lines.append("")
    return "\n".join(lines)


def _inline(text: str) -> str:
    """Markdown's **bold** and `code` of our own texts, as HTML (everything else escaped)."""
    import re

    t = html.escape(text)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", t)


COLOURS = {HOLDS: "#1a7f37", FAILS: "#b42318", NOT_MEASURABLE: "#6b6b6b"}


def render_html(blocks: list[tuple]) -> str:
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>turgor: the paper</title>",
        "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;"
        "text-align:left}"
        "img{max-width:100%}li{margin:.2em 0}</style></head><body>",
    ]
    for b in blocks:
        kind = b[0]
        if kind in ("h1", "h2"):
            parts.append(f"<{kind}>{_inline(b[1])}</{kind}>")
        elif kind == "p":
            parts.append(f"<p>{_inline(b[1])}</p>")
        elif kind == "img":
            data = base64.b64encode(b[1].read_bytes()).decode()
            parts.append(
                f"<figure><img alt='{html.escape(b[2])}' "
                f"src='data:image/png;base64,{data}'><figcaption>{html.escape(b[2])}</figcaption></figure>"
            )
        elif kind == "table":
            head = "".join(f"<th>{_inline(h)}</th>" for h in b[1])
            rows = "".join(
                "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in b[2]
            )
            parts.append(f"<table><tr>{head}</tr>{rows}</table>")
        elif kind == "verdicts":
            items = "".join(
                (
                    f"<li><b style='color:{COLOURS[v.verdict]}'>{v.verdict}</b>: "
                    f"{_inline(v.claim)} ({_inline(v.measured)})</li>"
                )
                for v in b[1]
            )
            parts.append(f"<ul>{items}</ul>")
    parts.append("</body></html>")
    return "\n".join(parts)
