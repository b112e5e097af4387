"""What a run's files, figures and terminal say about what happened (issue 38): the
cells by state, the leaked and the escaped fluid apart, keys that would do nothing,
runs that could not finish, one JSON object from --json, and the terminal's wording."""

import json
import time
import warnings

import numpy as np
import pytest
from conftest import TINY_TISSUE

from turgor import bench
from turgor.cli import _brief, _count, main
from turgor.config import ConfigError, load_scenario
from turgor.observe import (
    CELL_STATES,
    cell_states,
    escaped_fluid,
    leaked_fluid,
    state_counts,
)
from turgor.plausibility import check_keys_used, check_run_length, inert_keys
from turgor.run import build, size_factor


def _tiny():
    return load_scenario("tissue-impact-rupture", TINY_TISSUE)


def test_a_cell_is_intact_cracked_drained_or_opened_in_that_order():
    eng = build(_tiny())
    model, state = eng.model, eng.state
    t = model.topology
    bonds = [np.flatnonzero(t.bond_cell == c)[0] for c in range(4)]
    state.bond_crack[bonds[1]] = 1e-6  # cell 1: a crack, still closed
    state.bond_crack[bonds[2]] = 1e-6  # cell 2: a crack, and most of its sap lost
    state.bond_crack[bonds[3]] = 1e-4  # cell 3: separated
    state.bond_alive[bonds[3]] = False
    drained = np.array([0.9, 0.1, 0.5, 0.0])  # cell 0 drained nothing through no crack
    states = cell_states(model, state, drained)
    assert [CELL_STATES[k] for k in states] == ["intact", "cracked", "drained", "opened"]
    assert state_counts(states) == {
        "intact_cells": 1,
        "cracked_cells": 1,
        "drained_cells": 1,
        "opened_cells": 1,
    }


def test_fluid_out_of_a_closed_cell_is_leaked_and_out_of_an_opened_one_escaped():
    eng = build(_tiny())
    model, state = eng.model, eng.state
    t = model.topology
    fluid = np.flatnonzero(t.particle_kind == 0)
    a = fluid[t.particle_cell[fluid] == 0][0]
    b = fluid[t.particle_cell[fluid] == 3][0]
    far = state.pos.max(axis=0) + 50e-6  # outside every cell
    state.pos[a] = far
    state.pos[b] = far + 10e-6
    state.cell_open_depth[3] = 1e-4  # cell 3 has opened
    assert leaked_fluid(model, state).tolist() == [a]  # a defect: through a closed wall
    assert escaped_fluid(model, state).tolist() == [b]  # a result: sap out of an opened cell


def test_a_key_that_does_nothing_is_refused_naming_it(tmp_path, capsys):
    sc = load_scenario("circle-inflate", ["plates.speed=500"])
    assert [k for k, _ in inert_keys(sc)] == ["plates.speed"]
    out = tmp_path / "run"
    assert main(["run", "circle-inflate", "--out", str(out), "--set", "plates.speed=500"]) == 2
    err = capsys.readouterr().err
    assert "plates.speed = 500.0: does nothing in this scenario" in err and "no plates" in err
    assert not out.exists() or not any(out.iterdir())  # nothing written
    for name, sets, key in (
        ("cell-impact", ["tissue.rows=3"], "tissue.rows"),
        ("tissue-impact", ["failure.toughness=1e6"], "failure.toughness"),
        ("tissue-impact-rupture", ["failure.lamella_force=1e-3"], "failure.lamella_force"),
        ("tissue-inflate", ["tissue.size_cv=0.3"], "tissue.size_cv"),
        ("cavity-re1", ["inflation.turgor=1e5"], "inflation.turgor"),
        ("cell-inflate", ["output.snapshot_strains=[0.1]"], "output.snapshot_strains"),
        ("cell-impact", ["output.movie_every=3", "output.movie=false"], "output.movie_every"),
    ):
        with pytest.raises(ConfigError, match=rf"^{key} = .*does nothing"):
            check_keys_used(load_scenario(name, sets))
    # what a scenario uses passes, and so do keys set to their defaults (turgor show)
    for name, sets in (
        ("cell-impact", ["plates.speed=2"]),
        ("tissue-impact-rupture", ["failure.toughness=1e6"]),
        ("tissue-inflate", ["tissue.layout=voronoi", "tissue.size_cv=0.3"]),
        ("circle-inflate", ["plates.speed=0.2"]),
    ):
        check_keys_used(load_scenario(name, sets))


def test_a_run_that_could_not_finish_is_refused_before_any_step(tmp_path, capsys):
    sc = load_scenario("cell-inflate", ["engine.dt_safety=2e-5"])
    eng = build(sc)
    with pytest.raises(ConfigError, match=r"at least .* h on this machine.*engine.dt_safety"):
        check_run_length(sc, eng.model, eng.state.pos, eng.dt, True, size_factor(sc))
    out = tmp_path / "run"
    assert main(["run", "cell-inflate", "--out", str(out), "--set", "engine.dt_safety=2e-5"]) == 2
    assert "steps" in capsys.readouterr().err and not (out / "summary.json").exists()
    # records so far apart that no progress line would come for minutes
    sc = load_scenario("cell-inflate", ["engine.output_interval=5e-3"])
    eng = build(sc)
    with pytest.raises(ConfigError, match=r"records would come every .*engine.output_interval"):
        check_run_length(sc, eng.model, eng.state.pos, eng.dt, True, 1.0)
    # the wall's modulus has a plausible range, as the other material keys
    with pytest.raises(ConfigError, match=r"wall.youngs_modulus = .*plausible range"):
        load_scenario("cell-inflate", ["wall.youngs_modulus=9223372036854775808"])


def test_the_first_progress_line_comes_within_a_second(tmp_path):
    from turgor.output.writers import RunLog

    with open(tmp_path / "stream", "w") as stream:
        log = RunLog(tmp_path / "run.log", "x", interactive=False, stream=stream)
        assert not log.plain()
        time.sleep(RunLog.FIRST + 0.05)
        assert log.plain() and not log.plain()  # then every 5 s again
        log.close()


def test_bench_json_is_one_object_on_a_cold_cache(monkeypatch, capsys):
    """The impact case inflates its tissue when the (test's own, empty) cache has none;
    what it says of that goes to stderr, so stdout is one JSON object."""
    small = [k for k in TINY_TISSUE if not k.startswith("inflation.max_time")]
    monkeypatch.setattr(bench, "_tissue_overrides", lambda threads, rows, columns: small)
    assert bench.main("impact", steps=2, as_json=True) == 0
    captured = capsys.readouterr()
    report = json.loads(captured.out)
    assert report["impact"]["particle_steps_per_s"] > 0
    assert "inflating it once" in captured.err


def test_the_nrc_fit_warns_of_nothing():
    """A share that jumps at once drove the logistic's exponential past overflow and left
    its covariance unknown: neither is a warning the run's reader should see."""
    from turgor.damage import sigmoid_fit

    strain = np.linspace(0, 0.25, 100)
    share = (strain > 0.01).astype(float)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit = sigmoid_fit(strain, share)
    assert fit["amplitude"] == pytest.approx(1.0, abs=0.01)


def test_terminal_wording(capsys):
    assert _count(1, "folder") == "1 folder" and _count(2, "folder") == "2 folders"
    assert _brief({"a": 0.1234567891, "b": [1.0, 2e-7], "c": True}) == (
        "{a: 0.1235, b: [1, 2e-07], c: True}"
    )
    from turgor.config import builtin_scenarios, read_scenario_file
    from turgor.durations import SCENARIOS

    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = sorted(builtin_scenarios())
    starts = set()
    for name, line in zip(names, lines, strict=False):
        desc = read_scenario_file(name)["description"]
        assert line.startswith(name) and SCENARIOS[name] in line  # with its time
        starts.add(line.index(desc))
    assert len(starts) == 1 and "docs/performance.md" in lines[-1]  # one column


def test_a_pressure_picture_is_scaled_to_the_cells_interiors():
    """The layer of fluid at the wall is over-pressured (docs/model.md 6); the colour
    range comes from the particles beyond the kernel's support from every wall, and the
    layer's particles above it are counted for the colour bar's label."""
    from scipy.spatial import cKDTree

    from turgor.viz import interior_range

    eng = build(_tiny())
    model, state = eng.model, eng.state
    fluid = model.topology.particle_kind == 0
    dist, _ = cKDTree(state.pos[~fluid]).query(state.pos, k=1)
    pressure = np.where(dist > 2 * model.params.s, 150e3, 1.5e6)
    pressure[~fluid] = 0.0
    lo, hi, over = interior_range(model, state, pressure)
    assert lo == pytest.approx(150.0) and hi == pytest.approx(151.0)  # kPa, a flat interior
    assert over == int((fluid & (dist <= 2 * model.params.s)).sum()) > 0


def test_the_terminal_line_names_no_measure_of_a_law_that_is_off():
    from turgor.cli import _headline

    base = {"status": "completed", "wall_time_s": 1.0, "particle_steps_per_s": 1e6}
    base |= {"leaked_fluid_particles": 0, "n_cells": 4}
    off = {**base, "opened_cells": float("nan"), "escaped_fluid_fraction": float("nan")}
    line = _headline("x", off, "out")
    assert "leaked through closed walls 0 particles" in line
    assert "cells intact" not in line and "escaped" not in line and "nan" not in line
    on = {**base, "intact_cells": 1, "cracked_cells": 2, "drained_cells": 0}
    on |= {"opened_cells": 1, "escaped_fluid_fraction": 0.0559}
    line = _headline("x", on, "out")
    assert "cells intact 1, cracked 2, drained 0, opened 1 of 4" in line
    assert "escaped from opened cells 5.59 % of the sap" in line
