"""The validation numbers of a speed lever beside the defaults' and their spread.

    python benchmarks/levers.py default=DIR spread=DIR [spread=DIR ...] LEVER=DIR ...
                                [--out FILE.md] [--docs FILE.md BLOCK]

docs/model.md 8: a scheme, a step or a precision may become the default once the
validation tables move by no more than their run-to-run spread. Each ``DIR`` is a
``turgor validate --out DIR`` folder (its ``results.json``) or a ``turgor figure fig6
--out DIR`` folder (Fig 6's claims); ``default`` is the run at the defaults, each
``spread`` the same run with ``--set engine.perturbation=1e-14 --set seed=K`` (the fluid
moved by up to 1e-14 m), every other label a lever (``one-pass=DIR``). ``DIR`` may be
several folders joined by ``+``, the later ones' numbers replacing the earlier ones'
(a section rerun on its own).

For each number, the spread is the largest distance of a perturbed run from the
default; a lever's value is **out** where it lies farther from the default than every
perturbed run. A run that differed from the default by round-off alone would be out
for a share 1/(k + 1) of the numbers (k perturbed runs: the k + 1 runs are alike), so
the count of a lever's out numbers is read against that share, and, with two or more
perturbed runs, against the count of each perturbed run judged the same way against
the others (share 1/k). Numbers the perturbation does not reach (the cavity, whose
builder it does not touch; spread exactly 0) are shown and not counted.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

Numbers = dict[str, tuple[float, str]]  # name -> (value, unit: "%" for percentages)


def _validate_numbers(r: dict) -> Numbers:
    out: Numbers = {}
    for cell, v in r.get("inflation", {}).items():
        out[f"inflation, {cell}: Laplace error"] = (v["laplace_relative_error"] * 100, "%")
        out[f"inflation, {cell}: mean turgid stretch"] = (v["turgid_mean_stretch"], "")
        out[f"inflation, {cell}: converged after (us)"] = (v["inflation_time"] * 1e6, "")
    for c in r.get("laplace-limit", {}).get("cases", []):
        name = "circle" if c["scenario"] == "circle-inflate" else "square"
        out[f"Laplace at {c['fraction'] * 100:.0f} % of the limit, {name}"] = (
            c["laplace_relative_error"] * 100,
            "%",
        )
    if "resolution" in r:
        cases = r["resolution"]["cases"]
        out["resolution map: cases that run (of 72)"] = (sum(c["runs"] for c in cases), "")
    fig = r.get("single-cell-figures", {})
    for label, v in fig.get("fig2b", {}).items():
        for k, x in v.items():
            if k.startswith("force_at_"):
                out[f"Fig 2b {label.split(' (')[0]}: force at {k[9:11]} % (mN)"] = (x, "")
        out[f"Fig 2b {label.split(' (')[0]}: max stretch"] = (v["max_stretch"], "")
    for label, v in fig.get("fig7", {}).items():
        for k in ("v_mean_y", "v_rms_relative", "v_max"):
            out[f"Fig 7 {label}: {k} (m/s)"] = (v[k], "")
    rc = r.get("rate-check")
    if rc:
        for e, d in zip(rc["strain"], rc["relative_difference"], strict=True):
            if round(e * 1000) % 50 == 0:
                out[f"rate check, 0.2 vs 0.05 m/s at {e * 100:.0f} %"] = (d * 100, "%")
    for name, v in r.get("cavity", {}).items():
        out[f"{name}: RMS error u"] = (v["rms_error_u"], "")
        out[f"{name}: RMS error v"] = (v["rms_error_v"], "")
    return out


def _fig6_numbers(r: dict) -> Numbers:
    out: Numbers = {}
    claims = r["claims"]
    for structure in ("dense", "sparse"):
        c = claims[structure]
        for k, f in enumerate((1, 10, 100, 1000)):
            out[f"Fig 6 {structure} {f} mu0: oscillation"] = (c["oscillation"][k], "")
            out[f"Fig 6 {structure} {f} mu0: mean force / 1 mu0"] = (
                c["mean_force_over_lowest_viscosity"][k],
                "",
            )
            out[f"Fig 6 {structure} {f} mu0: onset strain (%)"] = (c["onset_strain"][k] * 100, "")
        out[f"Fig 6 {structure}: quasi-static mean force (mN)"] = (
            r[structure]["quasi-static_mean_force_bottom_mN"],
            "",
        )
    verdicts = [
        claims[s][k]
        for s in ("dense", "sparse")
        for k in (
            "oscillation_fades_with_viscosity",
            "higher_viscosity_shorter_lag",
            "more_viscosity_more_force",
        )
    ] + [claims[k] for k in claims if k.startswith(("inertial", "dense_"))]
    out["Fig 6 verdicts that hold (of 9)"] = (sum(map(bool, verdicts)), "")
    return out


def numbers(folders: str) -> Numbers:
    """The numbers of one run: ``folders`` is a folder or several joined by ``+`` (the
    later ones' numbers replace the earlier ones', e.g. a section rerun on its own)."""
    out: Numbers = {}
    for folder in folders.split("+"):
        r = json.loads((Path(folder) / "results.json").read_text())
        out |= _fig6_numbers(r) if "claims" in r else _validate_numbers(r)
    return out


def _fmt(x: float | None, unit: str) -> str:
    if x is None:
        return ""
    return f"{x:+.2f} %" if unit == "%" else f"{x:.4g}"


def _outside(x: float, x0: float, members: list[float]) -> bool:
    """Is ``x`` farther from the default ``x0`` than every perturbed run of ``members``?"""
    return abs(x - x0) > max(abs(m - x0) for m in members)


def table(runs: list[tuple[str, str]]) -> str:
    got = [(label, numbers(folder)) for label, folder in runs]
    default = next(n for label, n in got if label == "default")
    spreads = [n for label, n in got if label == "spread"]
    levers = [(label, n) for label, n in got if label not in ("default", "spread")]
    head = ["", "default", f"spread ({len(spreads)} runs)"] + [label for label, _ in levers]
    md = ["| " + " | ".join(head) + " |", "|---|" + "---|" * (len(head) - 1)]
    outside = {label: 0 for label, _ in levers}
    judged = {label: 0 for label, _ in levers}
    null = [0] * len(spreads)  # each perturbed run judged against the others
    compared = 0
    for name, (x0, unit) in default.items():
        members = [n[name][0] for n in spreads if name in n]
        spread = max((abs(m - x0) for m in members), default=0.0)
        perturbed = spread > 0  # 0: the perturbation does not reach it (not counted)
        pts = " pts" if unit == "%" else ""
        row = [
            name,
            _fmt(x0, unit),
            f"{spread:.3g}{pts}" if perturbed else ("not perturbed" if members else ""),
        ]
        if perturbed and len(members) == len(spreads):
            compared += 1
            for j, m in enumerate(members):
                others = members[:j] + members[j + 1 :]
                null[j] += bool(others) and _outside(m, x0, others)
        for label, n in levers:
            if name not in n:
                row.append("")
                continue
            x = n[name][0]
            counted = perturbed and len(members) == len(spreads)
            out = counted and _outside(x, x0, members)
            judged[label] += counted
            outside[label] += out
            cell = f"{_fmt(x, unit)} ({x - x0:+.3g})"
            row.append(f"**{cell} out**" if out else cell)
        md.append("| " + " | ".join(row) + " |")
    k = len(spreads)
    if not k:
        return "\n".join(md + ["", "No perturbed runs given: no spread to judge by."])
    md += ["", f"Of the {compared} numbers the perturbation reaches:"]
    md += [
        f"- {label}: {outside[label]} of {judged[label]} outside the spread (a run that differed "
        f"by round-off alone would be outside the spread of {k} perturbed runs for "
        f"{1 / (k + 1):.0%} of its numbers)"
        for label, _ in levers
    ]
    if k >= 2:
        md.append(
            f"- each perturbed run judged against the other {k - 1}: "
            + ", ".join(map(str, null))
            + f" outside (expected {1 / k:.0%} of {compared})"
        )
    return "\n".join(md)


def replace_block(text: str, name: str, md: str) -> str:
    """``text`` with what lies between ``<!-- levers:NAME -->`` and ``<!-- /levers:NAME
    -->`` replaced by ``md``; ValueError if it has no such block."""
    start, end = f"<!-- levers:{name} -->", f"<!-- /levers:{name} -->"
    if start not in text or end not in text:
        raise ValueError(f"no {start} ... {end} block")
    head, rest = text.split(start, 1)
    return head + start + "\n" + md + "\n" + end + rest.split(end, 1)[1]


def main(argv: list[str] | None = None, say: Callable[[str], None] = print) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+", metavar="LABEL=DIR")
    ap.add_argument("--out", type=Path, help="also write the table to this file")
    ap.add_argument(
        "--docs", nargs=2, metavar=("FILE", "BLOCK"), help="replace the levers:BLOCK block of FILE"
    )
    a = ap.parse_args(argv)
    runs = [(s.split("=", 1)[0], s.split("=", 1)[1]) for s in a.runs]
    md = table(runs)
    if a.out:
        a.out.write_text(md + "\n")
    if a.docs:
        path = Path(a.docs[0])
        path.write_text(replace_block(path.read_text(), a.docs[1], md))
    say(md)


if __name__ == "__main__":
    main()
