"""The cut test's machinery on the tiny tissue (a few us; the full test, 200 us on the 60
dense cells, is a long run reported in docs/validation.md)."""

import json

import numpy as np
import pytest
from conftest import TINY_TISSUE as SMALL

from turgor import damage
from turgor.config import load_scenario
from turgor.experiments import cut
from turgor.run import build, run_scenario
from turgor.turgid import load_turgid


@pytest.fixture(scope="module")
def turgid(tmp_path_factory):
    out = tmp_path_factory.mktemp("turgid") / "inflated"
    run_scenario(load_scenario("tissue-inflate", SMALL), out, progress=False)
    return out / "turgid_state.npz"


def _engine(turgid, law="crack"):
    sc = cut._scenario(law, "bond", None, SMALL)
    eng = build(sc)
    load_turgid(turgid, sc, eng)
    return eng


def test_the_knife_cuts_two_bonds_of_each_cell_of_its_row(turgid):
    eng = _engine(turgid)
    m, pos = eng.model, eng.state.pos
    cells, bonds = cut.knife_bonds(m, pos, row=0)
    t = m.topology
    assert len(cells) == 2
    assert sorted(np.bincount(t.bond_cell[bonds], minlength=m.n_cells)[cells]) == [2, 2]
    line = float(damage.cell_centroids(m, pos)[cells, 1].mean())
    ya, yb = pos[t.bond_a[bonds], 1] - line, pos[t.bond_b[bonds], 1] - line
    assert np.all(ya * yb <= 0)  # each straddles the line through the row's centres


def test_neighbours_and_their_shared_faces(turgid):
    eng = _engine(turgid)
    m = eng.model
    t = m.topology
    c = cut.central_cell(m, eng.state.pos)
    nb = cut.neighbours_of(m, {c})
    assert c not in nb and len(nb) == 3  # in 2 x 2 bricks every cell touches the others
    faces = cut.face_bonds(m, {c}, nb)
    assert len(faces) > 0 and set(t.bond_cell[faces]) <= nb


def test_cut_test_writes_every_case_and_reads_finished_ones_back(tmp_path, turgid):
    """Every case under both laws for a few us: the folders, the series, the pictures, the
    results with their measures; the literal law has no drained case; a second call
    reads every case back (nothing runs again)."""
    out = tmp_path / "cut"
    res = cut.cut_test(out, [turgid], SMALL, dampings=(None,), duration=2e-6, drained_max=3e-6)
    labels = [(c["law"], c["case"]) for c in res["cases"]]
    assert labels == [
        ("crack", "bond"),
        ("crack", "drained"),
        ("crack", "knife"),
        ("crack", "rest"),
        ("break", "bond"),
        ("break", "knife"),
    ]
    keys = {
        "law",
        "case",
        "damping_ratio",
        "ruptured_uncut_cells",
        "ruptured_beyond_neighbours",
        "separated_uncut_bonds",
        "uncut_turgor_min_ratio",
        "neighbour_peak_stretch",
    }
    for c in res["cases"]:
        assert keys <= set(c)
        folder = out / cut._label(c["law"], c["case"], None)
        for f in ("series.csv", "cells_turgor.csv", "damage_0us.png", "damage_end.png"):
            assert (folder / f).exists(), f
    by = {(c["law"], c["case"]): c for c in res["cases"]}
    assert by[("crack", "bond")]["wall_bonds"] == {"cracked": 1, "separated": 0}
    assert by[("break", "bond")]["wall_bonds"]["separated"] >= 1
    assert by[("crack", "knife")]["wall_bonds"]["separated"] == 4  # through the depth
    rest = by[("crack", "rest")]  # the control: nothing cut, the same cells measured
    assert rest["cut_bonds"] == [] and rest["cut_cells"] == by[("crack", "bond")]["cut_cells"]
    assert rest["wall_bonds"]["cracked"] == 0 and rest["wall_bonds"]["separated"] == 0
    assert (
        by[("crack", "drained")]["drained_sap_fraction_of_cut"]
        > 10 * by[("crack", "bond")]["drained_sap_fraction_of_cut"]
    )
    assert "predicted_face_stretch_turgor_held" in by[("crack", "drained")]
    assert set(res["claims"]) >= {"bond_no_uncut_cell_ruptures", "knife_no_uncut_strip_separates"}
    assert (out / "cut_test.png").exists()
    saved = json.loads((out / "results.json").read_text())
    assert saved["claims"] == res["claims"]
    stamp = (out / "crack_bond_table1" / "case.json").stat().st_mtime_ns
    again = cut.cut_test(out, [turgid], SMALL, dampings=(None,), duration=2e-6, drained_max=3e-6)
    assert again["cases"] == res["cases"]
    assert (out / "crack_bond_table1" / "case.json").stat().st_mtime_ns == stamp
    part = cut.cut_test(out, [turgid], SMALL, dampings=(None, 1.0), finished_only=True)
    assert part["cases"] == res["cases"]  # the damping-1 cases were not run, only listed
    assert part["not_run"] == [
        "crack_bond_zeta1", "crack_drained_zeta1", "crack_knife_zeta1",
        "break_bond_zeta1", "break_knife_zeta1",
    ]  # fmt: skip
    assert not (out / "crack_bond_zeta1").exists()


def test_a_case_that_blew_up_at_once_leaves_the_others_drawn(tmp_path, turgid, monkeypatch):
    """A run that went unstable before its first record has an empty series: the set
    still ends with its results and its figure (that case left out of the figure)."""
    calls = []

    def fake(sc, law, case, damping, path, folder, *args):
        folder.mkdir(parents=True, exist_ok=True)
        rows = (
            []
            if case == "knife"
            else [
                {
                    "time_us": 0.5,
                    "ruptured_cells": 1,
                    "cut_cell_turgor": 1e5,
                    "uncut_turgor_min_ratio": 1.0,
                }
            ]
        )
        cut.write_csv(folder / "series.csv", rows)
        calls.append(case)
        return {"law": law, "case": case, "damping_ratio": damping, "ended": "completed",
                "ruptured_uncut_cells": 0, "uncut_turgor_min_ratio": 1.0,
                "ruptured_beyond_neighbours": 0, "separated_uncut_bonds": 0,
                "neighbour_peak_stretch": 1.0}  # fmt: skip

    monkeypatch.setattr(cut, "run_case", fake)
    res = cut.cut_test(tmp_path / "cut", [turgid], SMALL, laws=("crack",), dampings=(None,))
    assert calls == ["bond", "drained", "knife", "rest"] and len(res["cases"]) == 4
    assert (tmp_path / "cut" / "cut_test.png").exists()
