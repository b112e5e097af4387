"""The measures behind the tissue figures (Fig 5b, 6, tissue rate check), on curves
whose answer is known, and the figure command's handling of its options."""

import json

import numpy as np
import pytest

from turgor.cli import main
from turgor.experiments import tissue
from turgor.turgid import shaping_keys


def curve(strain, **cols):
    return {
        "strain": np.asarray(strain, float),
        **{k: np.asarray(v, float) for k, v in cols.items()},
    }


E = np.linspace(0.0, 0.25, 201)


def test_oscillation_is_the_rms_deviation_over_the_mean_quasistatic_force():
    qs = curve(E, force_bottom=2.0 + 0 * E)
    amp = 0.3
    imp = curve(E, force_bottom=2.0 + amp * np.sin(2 * np.pi * E / 0.05))
    # a sine over whole periods: RMS = amp / sqrt(2), over the mean 2.0
    assert tissue.oscillation(imp, qs) == pytest.approx(amp / np.sqrt(2) / 2.0, rel=0.03)
    assert tissue.oscillation(qs, qs) == 0.0


def test_rate_difference_is_the_largest_relative_stress_gap_from_5pct():
    slow = curve(E, stress=1e3 * (1 + E))
    fast = curve(E, stress=1e3 * (1 + E) * np.where(E < 0.05, 1.5, 1.02))
    # the 50 % gap below 5 % strain is outside the window
    assert tissue.rate_difference(fast, slow) == pytest.approx(0.02, rel=1e-9)


def test_onset_strain_is_where_the_force_reaches_a_tenth_of_the_quasistatic_final():
    qs = curve(E, force_bottom=E)
    imp = curve(E, force_bottom=np.maximum(0.0, E - 0.05))
    # level 0.1 x 0.25 = 0.025, reached at 0.075
    assert tissue.onset_strain(imp, qs) == pytest.approx(0.075, rel=1e-9)
    assert np.isnan(tissue.onset_strain(curve(E, force_bottom=0 * E), qs))


def test_smoothing_averages_over_the_records_around_each_strain():
    c = curve(E, stress=E + 0.01 * (-1.0) ** np.arange(len(E)))  # a wiggle every record
    sm = tissue.smoothed(c, width=11)
    assert len(sm["strain"]) == len(E) - 10
    assert np.allclose(sm["stress"], sm["strain"], atol=0.01 / 11 + 1e-12)


def test_mean_force_over_the_window():
    assert tissue.mean_force(curve(E, force_bottom=E)) == pytest.approx(0.15)


def test_claims_read_the_measures():
    def rows(force10, force100, onset1000):
        force = {1: 1.0, 10: force10, 100: force100, 1000: 1.5}
        onset = {1: 0.1, 10: 0.1, 100: 0.1, 1000: onset1000}
        return {
            f"{f}mu0": {
                "oscillation": 1.0 / f,
                "mean_force_over_lowest_viscosity": force[f],
                "onset_strain": onset[f],
            }
            for f in tissue.FACTORS
        }

    claims = tissue._claims(
        {"agrees": rows(1.02, 1.2, 0.09), "differs": rows(0.9, 1.03, 0.099)},
        tissue.FACTORS,
        ("agrees", "differs"),
    )
    a, d = claims["agrees"], claims["differs"]
    assert a["oscillation_fades_with_viscosity"] and a["more_viscosity_more_force"]
    assert a["higher_viscosity_shorter_lag"]
    # 10 % less force at 10 mu0 is not "small"; 3 % more at 100 mu0 is not "clear"
    assert not d["more_viscosity_more_force"]
    # an onset earlier by less than one record spacing is a tie, not a shorter lag
    assert not d["higher_viscosity_shorter_lag"]


def test_matching_turgid_picks_the_file_made_from_the_same_keys(tmp_path):
    dense = tissue.tissue_scenario("impact")
    sparse = tissue.tissue_scenario("impact", ["tissue.structure=sparse"])
    files = []
    for name, sc in (("sparse", sparse), ("dense", dense)):
        files.append(tmp_path / f"{name}.npz")
        np.savez(files[-1], shaped_by=json.dumps(shaping_keys(sc), sort_keys=True))
    broken = tmp_path / "broken.npz"
    broken.write_text("not a file of turgid states")
    assert tissue.matching_turgid([broken, *files], dense) == files[1]
    assert tissue.matching_turgid([broken, *files], sparse) == files[0]
    other = tissue.tissue_scenario("impact", ["tissue.rows=3"])
    assert tissue.matching_turgid(files, other) is None


def test_figure_options_are_refused_where_they_do_not_apply(tmp_path, capsys):
    assert main(["figure", "fig2a", "--out", str(tmp_path), "--turgid", "x.npz"]) == 2
    assert "--turgid" in capsys.readouterr().err
    assert main(["figure", "fig2a", "--out", str(tmp_path), "--set", "wall.B=0"]) == 2
    assert "takes no overrides; only bruise-susceptibility, bruise-temperature, cut-test" in (
        capsys.readouterr().err
    )
    assert main(["figure", "fig6", "--out", str(tmp_path), "--set", "tissue.rowz=3"]) == 2
    err = capsys.readouterr().err
    assert "rowz" in err
    # the 3D cell's sets take --set too, and refuse a bad key before any run
    out = tmp_path / "drain"
    assert main(["figure", "sphere-drain", "--out", str(out), "--set", "cell.sizee=1"]) == 2
    assert "cell.sizee: unknown key" in capsys.readouterr().err and not out.exists()
    # the press speed of its own: the rupture sets only, and a speed
    assert main(["figure", "fig6", "--out", str(tmp_path), "--press-speed", "0.2"]) == 2
    assert "fig10, fig9" in capsys.readouterr().err
    assert main(["figure", "fig9", "--out", str(tmp_path), "--press-speed", "-1"]) == 2
    assert "must be > 0" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_the_press_speed_reaches_the_quasi_static_run_only(monkeypatch, tmp_path):
    """fig9's ``press_speed`` sets the plate speed of its quasi-static run; the impacts
    keep 5 m/s."""
    from turgor.experiments import failure

    seen = {}

    def fake_run_all(runs, turgid, store):
        seen.update({k: sc for k, (sc, _) in runs.items()})
        raise RuntimeError("stop here")

    monkeypatch.setattr(failure, "run_all", fake_run_all)
    with pytest.raises(RuntimeError, match="stop here"):
        failure.fig9(tmp_path, press_speed=0.2)
    assert seen["quasi-static"].plates.speed == 0.2
    assert seen["quasi-static"].failure.wall_rupture
    assert {seen[k].plates.speed for k in ("1mu0", "100mu0")} == {5.0}


def test_a_stored_run_that_failed_fails_every_set_that_needs_it_the_same_way(tmp_path):
    """A content-addressed run that ended failed or not converged is read back as that
    failure (RuntimeError, so the set fails and a reproduction goes on), not started again
    nor refused as a folder to overwrite: Fig 10 needs Fig 9's dense mu0 impact."""
    from turgor.config import load_scenario

    sc = load_scenario("circle-inflate", ["inflation.max_time=2e-7", "output.movie=false"])
    store = tissue.Store(tmp_path / "runs")
    with pytest.raises(RuntimeError, match="run ended not_converged") as first:
        tissue.run_one(sc, tmp_path / "set_a" / "run", store=store)
    with pytest.raises(RuntimeError, match="run ended not_converged") as again:
        tissue.run_one(sc, tmp_path / "set_b" / "run", store=store)
    assert str(again.value) == str(first.value)
    assert len(list((tmp_path / "runs").iterdir())) == 1
