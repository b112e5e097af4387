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
    """Over strain: a cell counts once its wall failed; a debonded cell whose wall holds
    is counted beside the bruise; the susceptibility is bruised area x z0 over the work;
    the threshold energy is the work at the first bruise's strain."""
    strain = np.array([0.0, 0.01, 0.02, 0.03])
    work = np.array([0.0, 1e-7, 3e-7, 6e-7])  # J
    at = np.full(12, np.nan)
    at[9], at[10] = 0.015, 0.025
    debonded = np.full(12, np.nan)
    debonded[[9, 5]] = 0.005  # cell 9 is bruised later; cell 5 only debonds
    z0 = 100e-6
    rows = bruise.bruise_series(strain, work, at, debonded, AREA, EXTENT, SURFACE, z0)
    assert [r["bruised_cells"] for r in rows] == [0, 0, 1, 2]
    assert [r["debonded_only_cells"] for r in rows] == [0, 2, 1, 1]
    assert np.isnan(rows[0]["bruise_susceptibility"]) and rows[1]["bruise_susceptibility"] == 0
    assert rows[3]["bruise_susceptibility"] == pytest.approx(2 * SIZE**2 * z0 / 6e-7)
    assert rows[3]["bruise_depth"] == pytest.approx(SIZE)
    assert rows[3]["absorbed_energy"] == 6e-7
    assert bruise.threshold_energy(strain, work, at) == pytest.approx(2e-7)
    assert np.isnan(bruise.threshold_energy(strain, work, np.full(12, np.nan)))
