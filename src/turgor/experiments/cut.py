"""The cut test (docs/validation.md, Failure): what one failed wall does to a turgid tissue
at rest, under each rupture law. No plates, no load: the turgid dense tissue with wall
rupture on, and a cut made by hand at time 0:

* ``bond``: one wall bond of a central cell ruptured (a crack of the flaw size under the
  crack law, a separation under the literal law);
* ``drained``: the same crack, its opening widened (``failure.crack_opening_scale``) so
  that the cell drains in a few hundred us, slowly against a face's ringing (about
  10 us), so that its neighbours' response is quasi-static; run until its turgor is
  below 5 % and 100 us more (crack law only: under the literal law the bond separates
  whatever its opening, which is the ``bond`` case again). The cut bond lies on a face
  glued to a neighbour, where a crack does not drain by default (docs/model.md 5), so
  this case drains glued cracks too (``failure.drain_glued_cracks``);
* ``knife``: a horizontal line through the centres of one middle row's cells separates
  every wall bond it crosses (two per cell: a knife cuts through the depth);
* ``rest``: the control, nothing cut (crack law, Table 1's damping only): what the
  measures read from the tissue's own ringing at rest, measured on the central cell
  and its neighbours as in ``bond``.

Each run lives in its own folder (``<law>_<case>_<damping>``) with its series, every
cell's turgor over time and damage maps at 0, 20 us and the end; a finished run is read
back. ``results.json`` holds ``cases``, one object per run, and the acceptance claims.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .. import damage
from ..config import Scenario
from ..engine import SimulationUnstable
from ..observe import cell_states, ruptured_cells, sap_ledger, wall_bond_states
from ..output.files import write_csv, write_json
from .crack import freed_face_stretch, ring_modulus
from .tissue import Store, inflate_scenario, matching_turgid, run_one

CASES = ("bond", "drained", "knife", "rest")
LAWS = ("crack", "break")
DAMPINGS = (None, 1.0, 2.0)  # wall.damping_ratio; None: Table 1's gamma
DURATION = 200e-6  # s, the bond and knife cases
DRAINED_OPENING = 500.0  # failure.crack_opening_scale of the drained case
DRAINED_BELOW = 0.05  # of its turgor at 0: the drained cell is empty
DRAINED_AFTER = 100e-6  # s, run on after that
DRAINED_MAX = 800e-6  # s, stop the drained case here whatever its turgor
CHUNK = 0.5e-6  # s between records
PICTURES = (0.0, 20e-6)  # s, damage maps (and one at the end)


def _scenario(law: str, case: str, damping: float | None, sets: Sequence[str]) -> Scenario:
    from .failure import RUPTURE
    from .failure import _scenario as failure_scenario

    extra = [f"failure.rupture_law={law}"]
    if damping is not None:
        extra.append(f"wall.damping_ratio={damping}")
    if case == "drained":
        extra += [
            f"failure.crack_opening_scale={DRAINED_OPENING}",
            "failure.drain_glued_cracks=true",
        ]
    return failure_scenario("impact", [*sets, "tissue.structure=dense", *RUPTURE, *extra])


def _is_run(law: str, case: str, damping: float | None) -> bool:
    """Whether the set runs this combination: the literal law has no ``drained`` case (it
    separates whatever the opening: the ``bond`` case again) and the control ``rest`` is
    run once, under the crack law at Table 1's damping (nothing is cut)."""
    if case == "drained":
        return law == "crack"
    if case == "rest":
        return law == "crack" and damping is None
    return True


def _label(law: str, case: str, damping: float | None) -> str:
    return f"{law}_{case}_" + ("table1" if damping is None else f"zeta{damping:g}")


def central_cell(model, pos) -> int:
    """The cell whose centroid is nearest the tissue's middle."""
    cen = damage.cell_centroids(model, pos)
    return int(np.argmin(np.linalg.norm(cen - cen.mean(axis=0), axis=1)))


def knife_bonds(model, pos, row: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(cells, bonds) a horizontal knife cuts through the centres of row ``row``'s cells
    (rows counted from the top; default the middle row): the row's cells and every wall
    bond of theirs whose two ends lie on either side of the line (two per cell, its
    left and right walls)."""
    t = model.topology
    cen = damage.cell_centroids(model, pos)
    rows = damage.cell_rows(cen[:, 1], damage.mean_cell_size(model, pos))
    row = int(rows.max()) // 2 if row is None else row
    cells = np.flatnonzero(rows == row)
    y = float(cen[cells, 1].mean())
    ya, yb = pos[t.bond_a, 1] - y, pos[t.bond_b, 1] - y
    crossing = (ya * yb <= 0) & np.isin(t.bond_cell, cells)
    return cells, np.flatnonzero(crossing)


def neighbours_of(model, cells) -> set[int]:
    """The cells that share a lamella bond with any of ``cells`` (themselves left out)."""
    t = model.topology
    ca, cb = t.particle_cell[t.lamella_a], t.particle_cell[t.lamella_b]
    cells = set(int(c) for c in cells)
    out = {int(b) for a, b in zip(ca, cb, strict=True) if a in cells}
    out |= {int(a) for a, b in zip(ca, cb, strict=True) if b in cells}
    return out - cells


def face_bonds(model, cells, neighbours) -> np.ndarray:
    """The neighbours' wall bonds on the faces they share with ``cells``: both ends
    glued by the lamella to a wall particle of one of ``cells``."""
    t = model.topology
    glued = np.zeros(model.n_particles, dtype=bool)
    ca, cb = t.particle_cell[t.lamella_a], t.particle_cell[t.lamella_b]
    for a, b, pa, pb in zip(ca, cb, t.lamella_a, t.lamella_b, strict=True):
        if a in cells and b in neighbours:
            glued[pb] = True
        elif b in cells and a in neighbours:
            glued[pa] = True
    return np.flatnonzero(glued[t.bond_a] & glued[t.bond_b])


def _prediction(eng, cut_cell: int, neighbours: set[int], faces: np.ndarray) -> dict:
    """The fixed-chord estimate of the freed faces' stretch over turgid
    (experiments/crack.py): two glued walls, the neighbour's turgor held (the upper
    bound) or falling with its volume by the circular ring's modulus."""
    m, w = eng.model, eng.work
    t, p = m.topology, m.params
    n_w = int((t.bond_cell == cut_cell).sum())
    l0 = float(t.bond_l0[t.bond_cell == cut_cell].mean())
    nb = sorted(neighbours)
    turgor = float(w.turgor_mean[nb].mean())
    lam_t = float((eng.failure_ref.bond_length[faces] / t.bond_l0[faces]).mean())
    chord = float(w.cell_perimeter[cut_cell]) / 4.0  # a face of the square cell
    depth = float(w.cell_depth[nb].mean())
    area = float(w.cell_area[nb].mean())
    eps = ring_modulus(p, n_w, l0, turgor)
    held = freed_face_stretch(p, chord, lam_t, turgor, depth, walls=2)
    falling = freed_face_stretch(p, chord, lam_t, turgor, depth, 2, eps, area)
    one_wall = freed_face_stretch(p, chord, lam_t, turgor, depth, walls=1)
    return {
        "predicted_face_stretch_turgor_held": held,
        "predicted_face_stretch_turgor_falling": falling,
        "predicted_face_stretch_one_wall": one_wall,
        "prediction_inputs": {
            "chord_m": chord,
            "face_turgid_stretch": lam_t,
            "neighbour_turgor_Pa": turgor,
            "depth_m": depth,
            "neighbour_area_m2": area,
            "ring_modulus_Pa": eps,
        },
    }


def run_case(
    sc: Scenario,
    law: str,
    case: str,
    damping: float | None,
    turgid: Path,
    folder: Path,
    duration: float = DURATION,
    drained_max: float = DRAINED_MAX,
    log=print,
) -> dict:
    """One cut on the turgid tissue ``turgid``, into ``folder``; its measures."""
    from ..config import scenario_to_dict
    from ..viz import plot_damage_map
    from .failure import at_rest

    if (folder / "case.json").exists():
        return json.loads((folder / "case.json").read_text())
    folder.mkdir(parents=True, exist_ok=True)
    t_wall = time.perf_counter()
    eng = at_rest(sc, turgid)
    m, st = eng.model, eng.state
    t = m.topology
    if case == "knife":
        cut_cells, bonds = knife_bonds(m, st.pos)
        for b in bonds:
            eng.rupture_wall_bond(int(b), crack=m.params.z0)
    else:
        first = central_cell(m, st.pos)
        cut_cells, bonds = np.array([first]), np.flatnonzero(t.bond_cell == first)[:1]
        if case == "rest":
            bonds = bonds[:0]  # the control: the same cells measured, nothing cut
        else:
            eng.rupture_wall_bond(int(bonds[0]))
    cut = set(int(c) for c in cut_cells)
    neighbours = neighbours_of(m, cut)
    faces = face_bonds(m, cut, neighbours)
    nb_bonds = np.flatnonzero(np.isin(t.bond_cell, sorted(neighbours)))
    uncut = np.array([c for c in range(m.n_cells) if c not in cut])
    turgor0 = eng.work.turgor_mean.copy()
    m0 = sap_ledger(m, st)["fluid"]
    ref = eng.failure_ref.bond_length
    steps = max(1, round(CHUNK / eng.dt))
    series, turgor_rows = [], []
    peak = {"bond": 0.0, "face": 0.0}  # the largest seen after the cut
    pictures = list(PICTURES)
    empty_at = None
    ended = "completed"

    def picture(name: str, now: float) -> None:
        led = sap_ledger(m, st)
        plot_damage_map(
            m, st, folder / f"damage_{name}.png",
            title=f"cut test, {law} law, {case}, {_label(law, case, damping)}: "
            f"{now * 1e6:.0f} us",
            states=cell_states(m, st, led["drained"] / np.maximum(m0, 1e-300)),
            debonding=sc.failure.lamella,
        )  # fmt: skip

    now = 0.0
    while True:
        if pictures and now >= pictures[0] - 1e-12:
            picture(f"{pictures.pop(0) * 1e6:.0f}us", now)
        stop = now >= duration - 1e-12
        if case == "drained":
            stop = now >= drained_max - 1e-12 or (
                empty_at is not None and now >= empty_at + DRAINED_AFTER - 1e-12
            )
        if stop:
            break
        try:
            eng.run(steps)
        except SimulationUnstable as exc:
            ended = f"unstable at {now * 1e6:.1f} us: {exc}"
            log(f"cut test {_label(law, case, damping)}: {ended}")
            break
        now += steps * eng.dt
        pos = st.pos
        stretch = np.linalg.norm(pos[t.bond_b] - pos[t.bond_a], axis=1) / ref
        alive = st.bond_alive
        if len(nb_bonds):
            peak["bond"] = max(peak["bond"], float(stretch[nb_bonds][alive[nb_bonds]].max()))
        if len(faces):
            peak["face"] = max(peak["face"], float(stretch[faces].mean()))
        rupt = ruptured_cells(m, st)
        tg = eng.work.turgor_mean
        ratio = tg[uncut] / turgor0[uncut]
        cut_turgor = float(tg[sorted(cut)].mean())
        if (
            case == "drained"
            and empty_at is None
            and cut_turgor < DRAINED_BELOW * turgor0[sorted(cut)].mean()
        ):
            empty_at = now
        series.append(
            {
                "time_us": now * 1e6,
                "ruptured_cells": int(rupt.sum()),
                "ruptured_uncut_cells": int(rupt[uncut].sum()),
                "separated_wall_bonds": int((~alive).sum()),
                "cracked_wall_bonds": int((alive & (st.bond_crack > 0)).sum()),
                "cut_cell_turgor": cut_turgor,
                "uncut_turgor_min_ratio": float(ratio.min()),
                "neighbour_peak_stretch": peak["bond"],
                "neighbour_face_stretch": float(stretch[faces].mean()) if len(faces) else 1.0,
            }
        )
        turgor_rows.append(
            {"time_us": now * 1e6, **{f"cell_{c}": float(tg[c]) for c in range(m.n_cells)}}
        )
        if len(series) % 40 == 0:
            log(
                f"cut test {_label(law, case, damping)}: {now * 1e6:.0f} us, ruptured "
                f"{int(rupt.sum())}, cut cell turgor {cut_turgor / 1e3:.1f} kPa"
            )
    picture("end", now)
    rupt = ruptured_cells(m, st)
    adjacent = neighbours | cut
    cut_bonds = set(int(b) for b in bonds)
    separated_uncut = [b for b in np.flatnonzero(~st.bond_alive) if int(b) not in cut_bonds]
    tg = eng.work.turgor_mean
    out = {
        "law": law,
        "case": case,
        "damping_ratio": damping,
        "damping_gamma": m.params.gamma,
        "failure": scenario_to_dict(sc)["failure"],
        "cut_cells": sorted(cut),
        "cut_bonds": sorted(cut_bonds),
        "neighbours": sorted(neighbours),
        "duration_us": now * 1e6,
        "ended": ended,
        "ruptured_cells": int(rupt.sum()),
        "ruptured_uncut_cells": int(rupt[uncut].sum()),
        "ruptured_beyond_neighbours": int(
            sum(1 for c in np.flatnonzero(rupt) if int(c) not in adjacent)
        ),
        "separated_uncut_bonds": len(separated_uncut),
        "uncut_turgor_min_ratio": float((tg[uncut] / turgor0[uncut]).min()),
        "neighbour_peak_stretch": peak["bond"],
        "neighbour_face_stretch": peak["face"],
        "cut_cell_turgor_end_ratio": float(tg[sorted(cut)].mean() / turgor0[sorted(cut)].mean()),
        "drained_sap_fraction_of_cut": float(
            sap_ledger(m, st)["drained"][sorted(cut)].sum() / m0[sorted(cut)].sum()
        ),
        "wall_bonds": {k: int(v.sum()) for k, v in wall_bond_states(m, st).items()},
        "wall_time_s": time.perf_counter() - t_wall,
        "steps": int(eng.steps_run),
    }
    if case == "drained":
        out["time_to_empty_us"] = None if empty_at is None else empty_at * 1e6
        out.update(_prediction(eng, int(cut_cells[0]), neighbours, faces))
    write_csv(folder / "series.csv", series)
    write_csv(folder / "cells_turgor.csv", turgor_rows)
    write_json(folder / "case.json", out)
    return out


def turgid_tissue(out: Path, sets: Sequence[str], turgid: Sequence[Path], store) -> Path:
    """The turgid dense tissue: a given file whose keys match, or the inflation run
    (content-addressed in ``store``, else in ``out/inflation``)."""
    sc = _scenario("crack", "bond", None, sets)
    path = matching_turgid(turgid, sc)
    if path is not None:
        return path
    run_one(inflate_scenario("dense", sets), out / "inflation", (), store)
    return out / "inflation" / "turgid_state.npz"


def cut_test(
    out: Path,
    turgid: Sequence[Path] = (),
    sets: Sequence[str] = (),
    store: Path | Store | None = None,
    laws: Sequence[str] = LAWS,
    cases: Sequence[str] = CASES,
    dampings: Sequence[float | None] = DAMPINGS,
    duration: float = DURATION,
    drained_max: float = DRAINED_MAX,
    finished_only: bool = False,
) -> dict:
    """Every cut of :data:`CASES` under each law and wall damping (module docstring);
    ``results.json`` with ``cases`` and the claims of the default law and damping.
    ``finished_only``: read back the cases already run in ``out`` and leave the others
    out (the report of a set still running elsewhere); ``results.json`` lists them in
    ``not_run``."""
    from ..viz import plot_cut_test

    out.mkdir(parents=True, exist_ok=True)
    path = turgid_tissue(out, sets, turgid, store)
    results, not_run = [], []
    for law in laws:
        for case in cases:
            for damping in dampings:
                if not _is_run(law, case, damping):
                    continue
                label = _label(law, case, damping)
                if finished_only and not (out / label / "case.json").exists():
                    not_run.append(label)
                    continue
                sc = _scenario(law, case, damping, sets)
                results.append(
                    run_case(sc, law, case, damping, path, out / label, duration, drained_max)
                )
    curves = {}
    for r in results:
        label = _label(r["law"], r["case"], r["damping_ratio"])
        series = out / label / "series.csv"
        if series.stat().st_size == 0:  # it went unstable before its first record
            continue
        data = np.genfromtxt(series, delimiter=",", names=True)
        curves[label] = (
            r,
            {k: np.atleast_1d(np.asarray(data[k], dtype=float)) for k in data.dtype.names},
        )
    plot_cut_test(curves, out / "cut_test.png")
    res = {"cases": results, "claims": _claims(results)}
    if not_run:
        res["not_run"] = not_run
    write_json(out / "results.json", res)
    return res


def _claims(cases: list[dict]) -> dict:
    """The acceptance of the crack law at the default damping (docs/validation.md)."""
    default = {c["case"]: c for c in cases if c["law"] == "crack" and c["damping_ratio"] is None}
    claims: dict = {}
    if "bond" in default:
        b = default["bond"]
        claims["bond_no_uncut_cell_ruptures"] = b["ruptured_uncut_cells"] == 0
        claims["bond_uncut_cells_keep_90pct_turgor"] = b["uncut_turgor_min_ratio"] >= 0.9
    if "drained" in default:
        d = default["drained"]
        claims["drained_no_uncut_cell_ruptures"] = d["ruptured_uncut_cells"] == 0
        claims["drained_neighbours_stretch_at_most_1_03"] = d["neighbour_peak_stretch"] <= 1.03
    if "knife" in default:
        k = default["knife"]
        claims["knife_no_rupture_beyond_neighbours"] = k["ruptured_beyond_neighbours"] == 0
        claims["knife_no_uncut_strip_separates"] = k["separated_uncut_bonds"] == 0
    return claims
