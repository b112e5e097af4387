"""The slab's results stay what they were: two small 2D runs against numbers stored when
they were made (tests/data/golden_2d.json), so that work on the 3D cell (issue 39),
which shares the construction and the engine's laws with the slab, cannot move a 2D
result unseen. A single cell inflated and pressed, and a 2 x 2 tissue hit at 5 m/s with
the crack law and debonding on: their summaries' numbers to 1e-9 (the bits on the
machine that made them; another CPU may round a fused multiply-add otherwise) and
every count exactly.

    TURGOR_WRITE_GOLDEN=1 python -m pytest tests/test_golden.py   # store them anew,
                                                                  # only for a change
                                                                  # meant to move them
"""

import json
import os
from pathlib import Path

import pytest
from conftest import TINY_TISSUE

from turgor.config import load_scenario
from turgor.run import run_scenario

DATA = Path(__file__).parent / "data" / "golden_2d.json"
RUNS = {
    "cell-compress": (
        "cell-compress",
        [
            "cell.size=40e-6",
            "cell.wall_particles=32",
            "cell.fluid_particles=60",
            "plates.max_strain=0.05",
            "plates.speed=0.5",
            "inflation.cache=false",
            "engine.threads=1",
        ],
    ),
    "tissue-impact-failure": (
        "tissue-impact-rupture",
        [
            *TINY_TISSUE,
            "plates.max_strain=0.06",
            "failure.lamella=true",
            "failure.lamella_force=2e-5",
            "failure.critical_stretch=1.02",
            "inflation.cache=false",
            "engine.threads=1",
        ],
    ),
}
KEYS = (  # what the runs measure, where the physics shows
    "n_steps",
    "inflation_steps",
    "turgid_mean_turgor",
    "turgid_mean_stretch",
    "final_mean_turgor",
    "final_mean_eos_pressure",
    "final_mean_stretch",
    "final_max_stretch",
    "peak_force_top",
    "peak_force_bottom",
    "final_force_bottom",
    "absorbed_energy",
    "bruised_cells",
    "opened_cells",
    "ruptured_cells",
    "cracked_wall_bonds",
    "separated_wall_bonds",
    "broken_lamella_bonds",
    "failed_bond_fraction",
    "drained_sap_fraction",
    "escaped_fluid_fraction",
    "damage_onset_strain",
    "leaked_fluid_particles",
)


def measures(summary: dict) -> dict:
    return {k: summary[k] for k in KEYS if k in summary}


@pytest.mark.parametrize("label", list(RUNS))
def test_the_slabs_results_are_those_stored(label, tmp_path):
    name, sets = RUNS[label]
    run_scenario(load_scenario(name, sets), tmp_path / label, progress=False)
    got = measures(json.loads((tmp_path / label / "summary.json").read_text()))
    stored = json.loads(DATA.read_text()) if DATA.exists() else {}
    if os.environ.get("TURGOR_WRITE_GOLDEN"):
        stored[label] = got
        DATA.parent.mkdir(exist_ok=True)
        DATA.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
    want = stored[label]
    assert set(got) == set(want)
    for key, value in want.items():
        if isinstance(value, float):
            assert got[key] == pytest.approx(value, rel=1e-9, abs=1e-300), key
        else:  # counts, and the nulls of a law that is off
            assert got[key] == value, key
