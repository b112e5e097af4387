"""Failure: the rupture and debonding laws against their formulas, the engine breaking
bonds (and only past the laws), what a ruptured cell's fluid does, the break log and the
damage measures."""

import csv
import json

import numpy as np
import pytest
from conftest import TINY_TISSUE as SMALL

from turgor import construct, damage
from turgor.config import load_scenario
from turgor.physics.failure import lamella_debonds, open_cell_pressure, wall_bond_ruptures
from turgor.protocols.press import LAMELLA_MEASURES, WALL_MEASURES
from turgor.run import run_scenario


def test_wall_rupture_law_is_stretch_over_turgid_length_past_lambda_c():
    law = wall_bond_ruptures.py_func
    assert not law(1.05e-6, 1e-6, 1.05)  # at lambda_c exactly: still intact
    assert law(1.0501e-6, 1e-6, 1.05)
    assert not law(1.09e-6, 1e-6, 1.1)
    assert law(1.2e-6, 1.1e-6, 1.05)  # 1.0909 of its turgid length
    assert not law(0.5e-6, 1e-6, 1.05)  # compression never ruptures


def test_debonding_law_is_the_excess_of_load_over_the_turgid_load():
    law = lamella_debonds.py_func
    f_c = 1e-4
    assert not law(1.5e-4, 0.5e-4, f_c)  # |F| - |F_eq| = F_c exactly: intact
    assert law(1.51e-4, 0.5e-4, f_c)
    assert law(-1.51e-4, 0.5e-4, f_c)  # pushed together as hard: the magnitude counts
    assert not law(0.2e-4, -1.1e-4, f_c)  # less load than at turgor
    assert law(-2.5e-4, -1.4e-4, f_c)


def test_a_ruptured_cells_fluid_carries_no_tension():
    assert open_cell_pressure.py_func(-3.0e4) == 0.0
    assert open_cell_pressure.py_func(2.0e5) == 2.0e5


@pytest.fixture(scope="module")
def turgid(tmp_path_factory):
    out = tmp_path_factory.mktemp("turgid") / "inflated"
    run_scenario(load_scenario("tissue-inflate", SMALL), out, progress=False)
    return out / "turgid_state.npz"


def _impact(tmp, turgid, *sets, name="run"):
    # at the default spring limit, which wall rupture needs (tissue-impact presses at 0.4)
    base = [*SMALL, "plates.max_strain=0.2", "plates.spring_limit=0.2"]
    sc = load_scenario("tissue-impact", [*base, *sets])
    out = tmp / name
    summary = run_scenario(sc, out, progress=False, turgid=turgid)
    return out, summary


def _rows(path):
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_failure_laws_change_nothing_until_a_bond_breaks(tmp_path, turgid):
    """Rupture and debonding switched on with thresholds no bond reaches: every output
    byte for byte that of the run without them (the laws only act by breaking)."""
    off, _ = _impact(tmp_path, turgid, name="off")
    on, s_on = _impact(
        tmp_path,
        turgid,
        "failure.wall_rupture=true",
        "failure.critical_stretch=2.9",
        "failure.lamella=true",
        "failure.lamella_force=1.0",
        name="on",
    )
    assert s_on["ruptured_cells"] == 0 and s_on["failed_bond_fraction"] == 0.0
    assert s_on["opened_cells"] == 0 and s_on["intact_cells"] == s_on["n_cells"]
    # the laws' own measures: 0 where they are on, nan (null) where off, never 0
    laws = (*WALL_MEASURES, *LAMELLA_MEASURES)
    ts_off, ts_on = _rows(off / "timeseries.csv"), _rows(on / "timeseries.csv")
    assert all(r[k] == "nan" for r in ts_off for k in laws)
    assert all(float(r[k]) == 0.0 for r in ts_on for k in laws if k != "intact_cells")
    assert [{k: v for k, v in r.items() if k not in laws} for r in ts_off] == [
        {k: v for k, v in r.items() if k not in laws} for r in ts_on
    ]
    cells_off, cells_on = _rows(off / "cells_timeseries.csv"), _rows(on / "cells_timeseries.csv")
    wall = ("state", "ruptured", "opened", "drained_sap_fraction", "escaped_fluid_fraction")
    wall += ("cracked_wall_bonds", "separated_wall_bonds")
    press_off = [r for r in cells_off if r["stage"] == "press"]
    assert press_off and all(r[k] == "" for r in press_off for k in wall)
    assert all(r["state"] == "intact" for r in cells_on if r["stage"] == "press")
    assert [{k: v for k, v in r.items() if k not in wall} for r in cells_off] == [
        {k: v for k, v in r.items() if k not in wall} for r in cells_on
    ]
    off_summary = json.loads((off / "summary.json").read_text())
    assert off_summary["drained_sap_fraction"] is None and off_summary["opened_cells"] is None
    assert _rows(off / "breaks.csv") == [] and _rows(on / "breaks.csv") == []


def test_wall_rupture_breaks_bonds_past_lambda_c_and_logs_each(tmp_path, turgid):
    """The literal law: a ruptured bond separates at once (its cell opens)."""
    out, s = _impact(tmp_path, turgid, "failure.wall_rupture=true", "failure.rupture_law=break")
    assert s["status"] == "completed"
    rows = _rows(out / "breaks.csv")
    assert rows and all(r["kind"] == "separation" for r in rows)
    assert s["broken_wall_bonds"] == len(rows)
    assert len({r["bond"] for r in rows}) == len(rows)  # a bond breaks once
    strain = [float(r["strain"]) for r in rows]
    assert strain == sorted(strain) and s["damage_onset_strain"] == pytest.approx(strain[0])
    cells = {int(r["cell_a"]) for r in rows}
    assert (
        s["ruptured_cells"]
        == len(cells)
        == sum(r["ruptured"] == "True" for r in _rows(out / "damage_cells.csv"))
    )
    series = _rows(out / "timeseries.csv")
    nrc = [int(r["ruptured_cells"]) for r in series]
    assert nrc == sorted(nrc) and nrc[-1] == s["ruptured_cells"]  # broken stays broken
    # the fluid of an opened cell may leave; every other cell's stays in
    assert s["leaked_fluid_particles"] == 0
    assert abs(s["fluid_mass_change"]) < 1e-6
    assert (out / "damage_end.png").exists() and (out / "damage_onset.png").exists()
    assert (out / "force_damage.png").exists() and (out / "force_time.png").exists()
    # the bruise: the ruptured cells, over strain in bruise.csv, at the end in the summary
    bruise_rows = _rows(out / "bruise.csv")
    assert len(bruise_rows) == len(series)
    assert int(bruise_rows[-1]["bruised_cells"]) == s["bruised_cells"] == s["ruptured_cells"]
    assert 0 < s["bruised_area_fraction"] <= 1 and s["bruise_depth"] > 0
    assert s["absorbed_energy"] == pytest.approx(float(series[-1]["plate_work"]))
    z0 = load_scenario("tissue-impact", SMALL).cell.depth
    assert s["bruise_susceptibility"] == pytest.approx(
        s["bruised_area"] * z0 / s["absorbed_energy"]
    )
    assert 0 < s["bruise_threshold_energy"] <= s["absorbed_energy"]
    # the stretch columns read intact bonds only: none is past lambda_c by more than one
    # step's travel (the law acts at each step's start; 5 m/s x 2.1 ns / 4.8 um = 2e-3),
    # while a separated bond's ends part by whole cell sizes
    # one clock: every file's time is the state's since the flaccid start, press_time the
    # press's own; they differ by when the press began, the same in every file
    t0 = s["simulated_time"] - s["press_time"]
    assert t0 > 0  # the turgid state carries its inflation's time
    for row in [*series, *rows]:
        assert float(row["time"]) - float(row["press_time"]) == pytest.approx(t0, rel=1e-9)
    assert float(series[-1]["time"]) == pytest.approx(s["simulated_time"], rel=1e-9)
    for d in _rows(out / "damage_cells.csv"):
        if d["first_break_time"] != "nan":
            t = float(d["first_break_time"]) - float(d["first_break_press_time"])
            assert t == pytest.approx(t0, rel=1e-9)
    lam_c = load_scenario("tissue-impact").failure.critical_stretch
    assert max(float(r["max_turgid_stretch"]) for r in series) <= lam_c + 5e-3
    assert max(float(r["max_stretch"]) for r in series) < 2.0
    assert s["final_max_turgid_stretch"] <= lam_c + 5e-3
    profile = _rows(out / "damage_profile.csv")
    assert sum(int(r["cells"]) for r in profile) == 4


@pytest.mark.parametrize("law", ["crack", "break"])
def test_each_ruptured_wall_bond_was_stretched_past_lambda_c(turgid, law):
    """Step by step from the press start: the bonds that rupture in a step (crack, or
    separate under the literal law) are exactly those the criterion says, at the
    positions the step starts from."""
    from turgor.protocols import Press
    from turgor.run import build
    from turgor.turgid import load_turgid

    sc = load_scenario("tissue-impact-rupture", [*SMALL, f"failure.rupture_law={law}"])
    eng = build(sc)
    load_turgid(turgid, sc, eng)
    Press(sc.plates, sc.failure).begin(eng)
    t = eng.model.topology
    l_turgid = eng.failure_ref.bond_length
    broke_in_steps = 0
    for _ in range(20000):
        pos, intact = eng.state.pos.copy(), eng.state.bond_crack == 0.0
        eng.run(1)
        length = np.linalg.norm(pos[t.bond_b] - pos[t.bond_a], axis=1)
        expected = intact & (length > sc.failure.critical_stretch * l_turgid)
        assert np.array_equal(intact & (eng.state.bond_crack > 0), expected)
        if law == "break":
            assert np.array_equal(~eng.state.bond_alive, eng.state.bond_crack > 0)
        broke_in_steps += int(expected.any())
        if broke_in_steps >= 3:
            break
    assert broke_in_steps >= 3
    assert len(eng.take_breaks()) == int((eng.state.bond_crack > 0).sum())


def test_lamella_debonding_counts_nfb_and_the_fluid_stays_in(tmp_path, turgid):
    out, s = _impact(tmp_path, turgid, "failure.lamella=true", "failure.lamella_force=2e-5")
    rows = _rows(out / "breaks.csv")
    assert rows and all(r["kind"] == "lamella" for r in rows)
    assert all(r["cell_a"] != r["cell_b"] for r in rows)
    n_lam = json.loads((out / "summary.json").read_text())["n_lamella"]
    assert s["failed_bond_fraction"] == pytest.approx(len(rows) / n_lam)
    # wall rupture is off: its measures are null (not 0), and nothing leaked
    written = json.loads((out / "summary.json").read_text())
    assert written["ruptured_cells"] is None and written["opened_cells"] is None
    assert written["bruised_cells"] is None and written["escaped_fluid_fraction"] is None
    assert s["leaked_fluid_particles"] == 0
    nfb = [float(r["failed_bond_fraction"]) for r in _rows(out / "timeseries.csv")]
    assert nfb == sorted(nfb) and nfb[-1] == pytest.approx(s["failed_bond_fraction"])


def test_escaped_fluid_stays_between_the_plates_and_nothing_goes_nan(turgid):
    """A brittle wall (lambda_c = 1.01) under the literal law: every cell opens at once
    (about 120 of the 200 wall bonds separate) and its fluid spills out; the plates hold
    it (no fluid particle more than 0.5 um past a plate), an open cell's fluid mass
    stays (no osmosis), nothing is NaN."""
    from turgor.model import FLUID
    from turgor.protocols import Press
    from turgor.run import build
    from turgor.turgid import load_turgid

    sc = load_scenario(
        "tissue-impact-rupture",
        [*SMALL, "failure.critical_stretch=1.01", "failure.rupture_law=break"],
    )
    eng = build(sc)
    load_turgid(turgid, sc, eng)
    res = Press(sc.plates, sc.failure).run(eng)
    s = eng.state
    assert s.open_cells().all()
    assert abs(res.fluid_mass_change) < 1e-7  # the cells' osmosis before they broke
    fluid = eng.model.topology.particle_kind == FLUID
    mass = s.mass[fluid].copy()
    eng.run(200)
    assert np.array_equal(s.mass[fluid], mass)  # every cell open: no mass moves at all
    y = s.pos[fluid, 1]
    assert y.min() > s.plate_y[0] - 0.5e-6 and y.max() < s.plate_y[1] + 0.5e-6
    assert np.isfinite(s.pos).all() and np.isfinite(eng.work.press).all()
    assert eng.work.press[fluid].min() >= 0.0  # no tension in a ruptured cell
    assert all(np.isfinite(r["force_bottom"]) for r in res.records)


def test_junctions_of_a_brick_tissue_lie_where_three_cells_meet():
    sc = load_scenario(
        "tissue-inflate", [*SMALL, "tissue.rows=2", "tissue.columns=3", "tissue.jitter=0"]
    )
    model, state = construct.build(sc)
    pts = damage.junction_points(model, state.pos)
    assert len(pts) >= 3
    t = model.topology
    wall = t.particle_kind == 1
    for q in pts:  # three cells' walls within a few um of each junction
        d = np.linalg.norm(state.pos[wall] - q, axis=1)
        near = {int(c) for c in t.particle_cell[wall][d < 6e-6]}
        assert len(near) >= 3


def test_cell_rows_count_from_the_top():
    y = np.array([0.0, 1.0, 100.0, 101.0, 200.0])
    assert list(damage.cell_rows(y, 100.0)) == [2, 2, 1, 1, 0]


def test_a_logistic_nrc_is_a_sigmoid_a_straight_one_is_not():
    e = np.linspace(0, 0.25, 101)
    share = 0.8 / (1 + np.exp(-(e - 0.12) / 0.015))
    fit = damage.sigmoid_fit(e, share)
    assert fit["sigmoid"] and fit["e50"] == pytest.approx(0.12, abs=1e-3)
    assert fit["amplitude"] == pytest.approx(0.8, rel=1e-3)
    line = np.clip((e - 0.05) * 3.0, 0, None)
    assert not damage.sigmoid_fit(e, line)["sigmoid"]
    assert not damage.sigmoid_fit(e, np.zeros_like(e))["sigmoid"]


@pytest.mark.parametrize(
    "sets,words",
    [
        (["failure.wall_rupture=true"], "presses only"),
        (["failure.lamella=true", "system=cell", "protocol=impact"], "no middle lamella"),
        (["failure.critical_stretch=0.9"], "failure.critical_stretch = 0.9: must be"),
    ],
)
def test_failure_keys_that_cannot_act_are_refused_by_name(sets, words):
    from turgor.config import ConfigError
    from turgor.plausibility import check_plausible

    with pytest.raises(ConfigError, match=words):
        check_plausible(load_scenario("tissue-inflate", sets))


def test_failure_claims_read_the_measures():
    from turgor.experiments.failure import _earlier, _mainly, _shallower

    a = {"damage_onset_strain": 0.01, "mean_depth_of_first_tenth": 20e-6}
    b = {"damage_onset_strain": 0.05, "mean_depth_of_first_tenth": 150e-6}
    tie = {"damage_onset_strain": 0.011, "mean_depth_of_first_tenth": 20e-6}
    none = {"damage_onset_strain": float("nan"), "mean_depth_of_first_tenth": float("nan")}
    assert _earlier(a, b) and not _earlier(b, a)
    assert not _earlier(a, tie)  # within a record spacing: a tie
    assert _earlier(a, none) and not _earlier(none, a)  # damage against none at all
    assert _shallower(a, b) and not _shallower(b, a) and not _shallower(none, a)
    assert not _shallower(a, {"mean_depth_of_first_tenth": 24e-6})  # 4 um: a tie
    assert _mainly(0.8, {"wall_share_near_junction": 0.35})
    assert not _mainly(0.4, {"wall_share_near_junction": 0.1})  # not most of them
    assert not _mainly(0.6, {"wall_share_near_junction": 0.7})  # no more than by chance


def test_peeling_counts_breaks_next_to_a_broken_lamella_bond():
    from turgor.output.failure import peeling_share

    model, _ = construct.build(load_scenario("tissue-inflate", [*SMALL, "tissue.jitter=0"]))
    t = model.topology
    first = 0
    a = t.lamella_a[first]
    nxt = t.particle_lamella[t.ring_next[a]]  # the bond beside it along the face
    assert nxt >= 0
    far = next(
        lb
        for lb in range(model.n_lamella)
        if lb not in (first, nxt)
        and {t.particle_cell[t.lamella_a[lb]], t.particle_cell[t.lamella_b[lb]]}
        == {t.particle_cell[a], t.particle_cell[t.lamella_b[first]]}
        and abs(int(t.lamella_a[lb]) - int(a)) > 3
    )
    brk = lambda lb: (0.0, 0.0, "lamella", int(lb), 0.0, 0.0)  # noqa: E731
    assert peeling_share(model, [brk(first), brk(nxt)]) == 1.0
    assert peeling_share(model, [brk(first), brk(far)]) == 0.0
    assert np.isnan(peeling_share(model, [brk(first)]))


def test_movie_frames_leave_broken_wall_bonds_out():
    from turgor.viz import MovieRenderer

    model, state = construct.build(load_scenario("tissue-inflate", SMALL))
    t = model.topology
    r = MovieRenderer(t.particle_kind == 0, t.bond_a, t.bond_b, 3e5, state.pos)
    alive = np.ones(model.n_bonds, dtype=bool)
    alive[:7] = False
    r.add(state.pos, np.zeros(len(state.pos)), "x", np.full(2, np.nan), alive)
    assert len(r.walls.get_segments()) == model.n_bonds - 7
    r.add(state.pos, np.zeros(len(state.pos)), "x", np.full(2, np.nan))
    assert len(r.walls.get_segments()) == model.n_bonds


@pytest.mark.parametrize("spelling", ["failure.wall_rupture=true", "failure.wall_rupture = true"])
def test_a_failure_run_with_rupture_builds_on_the_rupture_scenario(spelling):
    """The figure sets take the ``-rupture`` scenario (spring limit 0.2) whenever rupture
    is on in the resolved overrides, however the override is written; without it the
    plain tissue scenario (0.45)."""
    from turgor.experiments.failure import _scenario

    on = _scenario("impact", ["tissue.structure=sparse", spelling])
    assert on.name == "tissue-impact-rupture" and on.failure.wall_rupture
    assert on.plates.spring_limit == 0.2 and on.tissue.structure == "sparse"
    off = _scenario("impact", ["failure.wall_rupture=false"])
    assert off.name == "tissue-impact" and not off.failure.wall_rupture
    assert off.plates.spring_limit == 0.45


def test_units_map_gives_every_number_of_a_failure_run_and_nothing_absent(tmp_path, turgid):
    """summary.json's ``units``: a unit for every numeric key the run wrote (failure
    measures, press, inflation figures), and no key the summary does not hold."""
    from turgor.output.units import without_unit

    _, s = _impact(tmp_path, turgid, "failure.wall_rupture=true", "failure.lamella=true")
    assert without_unit(s) == []
    assert set(s["units"]) <= set(s) and s["units"]["peak_force_top"] == "N"
    assert s["units"]["ruptured_cells"] == "count" and s["units"]["dt_limits"] == "s"


def test_cell_files_mark_ruptured_and_opened_cells(tmp_path, turgid):
    """cells.csv and cells_timeseries.csv say which cells ruptured and which opened (an
    opened cell's polygon is no geometry: nan); damage_cells.csv gives the strain of each
    cell's first wall rupture and first lamella break apart, the former NRC's event."""
    out, s = _impact(tmp_path, turgid, "failure.wall_rupture=true", "failure.rupture_law=break")
    cells = _rows(out / "cells.csv")
    opened = [r for r in cells if r["opened"] == "True"]
    assert opened and all(r["area"] == "nan" and r["x"] == "nan" for r in opened)
    assert sum(r["ruptured"] == "True" for r in cells) == s["ruptured_cells"]
    assert all(r["area"] != "nan" for r in cells if r["opened"] == "False")
    last = [r for r in _rows(out / "cells_timeseries.csv") if r["stage"] == "press"][-len(cells) :]
    assert [r["opened"] for r in last] == [r["opened"] for r in cells]
    dmg = _rows(out / "damage_cells.csv")
    for d in dmg:
        assert (d["ruptured_at_strain"] != "nan") == (d["ruptured"] == "True")
        assert "row_from_impact" in d and d["debonded_at_strain"] == "nan"  # no lamella law
    first = min(float(d["ruptured_at_strain"]) for d in dmg if d["ruptured"] == "True")
    assert first == pytest.approx(s["damage_onset_strain"])
    # cells.csv carries the same first-failure strains, and each cell's state, whose
    # counts are the summary's (and the damage map's title, from the same function)
    for c, d in zip(cells, dmg, strict=True):
        assert c["ruptured_at_strain"] == d["ruptured_at_strain"]
        assert c["debonded_at_strain"] == "nan"  # the lamella law is off: no strain, no 0
    for state in ("intact", "cracked", "drained", "opened"):
        assert sum(c["state"] == state for c in cells) == s[f"{state}_cells"]
    assert s["opened_cells"] == len(opened) and s["opened_cells"] > 0
    assert [r["state"] for r in last] == [c["state"] for c in cells]
    # the per-cell series has the press clock beside the state's
    press = [r for r in _rows(out / "cells_timeseries.csv") if r["stage"] == "press"]
    assert float(press[0]["press_time"]) > 0 and all(
        float(r["time"]) > float(r["press_time"]) for r in press
    )
    series = _rows(out / "timeseries.csv")
    assert int(series[-1]["opened_cells"]) == s["opened_cells"]
    assert series[-1]["failed_bond_fraction"] == "nan"  # debonding off
