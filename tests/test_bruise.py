"""Bruise measures (bruise.py) on a tissue whose damage is known."""

import numpy as np
import pytest

from turgor import bruise

# a 3 x 4 brick of 100 um square cells, top surface at y = 300 um; cell c in row c // 4
# from the bottom, column c % 4
SIZE = 100e-6
CELLS = [(c % 4, c // 4) for c in range(12)]
AREA = np.full(12, SIZE**2)
EXTENT = np.array([(i * SIZE, (i + 1) * SIZE, j * SIZE, (j + 1) * SIZE) for i, j in CELLS])
SURFACE = 3 * SIZE


def test_the_bruise_of_known_cells():
    """Two top cells and the one below the second: area 3 cells, a quarter of the
    tissue, two rows deep, two columns wide."""
    hit = np.zeros(12, bool)
    hit[[9, 10, 6]] = True  # top row, columns 1 and 2; middle row, column 2
    b = bruise.bruise(hit, AREA, EXTENT, SURFACE)
    assert b["bruised_cells"] == 3
    assert b["bruised_area"] == pytest.approx(3 * SIZE**2)
    assert b["bruised_area_fraction"] == pytest.approx(0.25)
    assert b["bruise_depth"] == pytest.approx(2 * SIZE)
    assert b["bruise_width"] == pytest.approx(2 * SIZE)
    none = bruise.bruise(np.zeros(12, bool), AREA, EXTENT, SURFACE)
    assert none["bruised_cells"] == 0 and none["bruise_depth"] == 0.0


def test_the_series_counts_cells_bruised_by_each_strain_and_debonded_apart():
    """Over the records (by time, as an impactor's strain falls again on its rebound): a
    cell counts once its wall failed; a debonded cell whose wall holds
    is counted beside the bruise; the susceptibility is bruised area x z0 over the work;
    the threshold energy is the work at the first bruise's strain."""
    times = np.array([0.0, 1.0, 2.0, 3.0]) * 1e-6  # s
    strain = np.array([0.0, 0.01, 0.02, 0.01])  # an impactor rebounds: strain falls again
    work = np.array([0.0, 1e-7, 3e-7, 6e-7])  # J
    at = np.full(12, np.nan)
    at[9], at[10] = 1.5e-6, 2.5e-6
    debonded = np.full(12, np.nan)
    debonded[[9, 5]] = 0.5e-6  # cell 9 is bruised later; cell 5 only debonds
    z0 = 100e-6
    rows = bruise.bruise_series(times, strain, work, at, debonded, AREA, EXTENT, SURFACE, z0)
    assert [r["bruised_cells"] for r in rows] == [0, 0, 1, 2]
    assert [r["debonded_only_cells"] for r in rows] == [0, 2, 1, 1]
    assert np.isnan(rows[0]["bruise_susceptibility"]) and rows[1]["bruise_susceptibility"] == 0
    assert rows[3]["bruise_susceptibility"] == pytest.approx(2 * SIZE**2 * z0 / 6e-7)
    assert rows[3]["bruise_depth"] == pytest.approx(SIZE)
    assert rows[3]["absorbed_energy"] == 6e-7
    assert bruise.threshold_energy(times, work, at) == pytest.approx(2e-7)
    assert np.isnan(bruise.threshold_energy(times, work, np.full(12, np.nan)))


def test_the_figure_sets_run_on_the_reduced_tissue(tmp_path):
    """``bruise-susceptibility`` and ``bruise-temperature`` on the 2 x 3 tissue: every
    series with its runs, the impactor's absorbed energy its kinetic energy lost, the
    sap's viscosity from its temperature, and the spread beside each difference."""
    import json

    import pandas as pd

    from turgor.config import load_scenario
    from turgor.experiments import bruise as sets
    from turgor.paper import QUICK_TISSUE
    from turgor.physics.fluid import water_viscosity

    out = tmp_path / "bs"
    sets.susceptibility_set(
        out, QUICK_TISSUE, speeds=(2.0, 5.0), factors=(1,), structures=("dense",), workers=1
    )
    r = json.loads((out / "results.json").read_text())
    assert r["failed_runs"] == 0 and (out / "bruise_susceptibility.png").exists()
    imp, const = r["series"]["dense_1mu0_impactor"], r["series"]["dense_1mu0_constant_speed"]
    assert len(imp["runs"]) == len(const["runs"]) == 2
    for run in imp["runs"]:
        assert run["impactor_left_tissue"] and 0 < run["restitution"] < 1
        assert run["absorbed_energy"] == pytest.approx(run["impact_absorbed_energy"], rel=1e-9)
    assert const["susceptibility"] > 0 and const["bruise_grows_with_energy"] is not None
    md = (out / "tables.md").read_text()  # the docs' tables, from the same numbers
    assert "**dense_1mu0_impactor**" in md and "**dense_1mu0_constant_speed**" in md
    for run in imp["runs"]:
        assert f"| {run['plates.speed']:g} | {sets._num(run['impact_energy'], 1e9)} |" in md
    assert f"| dense_1mu0_constant_speed | {sets._num(const['susceptibility'])} |" in md
    table = pd.read_csv(out / "sweep" / "results.csv")  # read back, as a later session would
    z0 = load_scenario(sets.BASE, list(QUICK_TISSUE)).cell.depth
    again = sets.susceptibility_results(table, z0, speeds=(2.0, 5.0), factors=(1,))
    assert again["failed_runs"] == 0
    for name in ("dense_1mu0_impactor", "dense_1mu0_constant_speed"):
        s, a = r["series"][name], again["series"][name]
        assert a["susceptibility"] == pytest.approx(s["susceptibility"], rel=1e-12)
        assert [x["bruised_cells"] for x in a["runs"]] == [x["bruised_cells"] for x in s["runs"]]
    assert again["series"]["sparse_1mu0_impactor"] is None  # a structure it did not run
    part = sets.susceptibility_results(  # a set stopped before its constant-speed runs
        table[table["plates.impactor_areal_mass"] > 0], z0, speeds=(2.0, 5.0), factors=(1,)
    )
    assert part["series"]["dense_1mu0_constant_speed"] is None
    assert part["series"]["dense_1mu0_impactor"]["susceptibility"] == pytest.approx(
        imp["susceptibility"], rel=1e-12
    )
    out_t = tmp_path / "bt"
    sets.temperature_set(out_t, [*QUICK_TISSUE, "plates.max_strain=0.1"], repeats=1, workers=1)
    t = json.loads((out_t / "results.json").read_text())
    cold = t["by_temperature"]["1C"]
    assert cold["runs"] == 2 and cold["viscosity"] == pytest.approx(water_viscosity(1.0))
    assert set(t["difference"]) >= {"bruised_area", "bruise_depth"}
    for d in t["difference"].values():
        assert d["spread"] >= 0 and isinstance(d["resolved"], bool)
    again = sets.temperature_results(  # the same from the sweep's CSV, as read back later
        pd.read_csv(out_t / "sweep" / "results.csv"), (1.0, 20.0), 1, t["sets"]
    )
    for temp, entry in t["by_temperature"].items():
        assert again["by_temperature"][temp] == pytest.approx(entry)
    md_t = (out_t / "tables.md").read_text()
    area = f"{sets._num(cold['bruised_area'], 1e6)} +- "
    area += sets._num(cold["bruised_area_spread"], 1e6, ".2g")
    assert "| bruised area (mm^2) | " + area in md_t


def test_table_numbers_keep_significant_digits_without_an_exponent_in_range():
    """The docs' tables: three significant digits, written out from 0.001 to a
    million (2263 nJ, not 2.26e+03), as format's "g" writes them outside that (an
    exponent below 1e-4 and from a million), "-" where there is no number."""
    from turgor.experiments.bruise import _num

    assert _num(2263.4) == "2260"
    assert _num(2.2634e-6, 1e9) == "2260"
    assert _num(0.2054, 1, ".2f") == "0.21"
    assert _num(1.0) == "1" and _num(0.00261) == "0.00261"
    assert _num(2.61e-4) == "0.000261"
    assert _num(7.73e-5) == "7.73e-05" and _num(3.1e7) == "3.1e+07"
    assert _num(None) == "-" and _num(float("nan")) == "-"
