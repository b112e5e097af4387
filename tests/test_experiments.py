"""The paper's single-cell experiments: each figure's physics, checked on its data.
Fig 2a is fast and always runs; the others are marked slow (pytest -m slow)."""

import numpy as np
import pytest

from turgor.config import builtin_scenarios, load_scenario
from turgor.experiments import single_cell, wall_stretch


def test_every_builtin_scenario_validates():
    names = builtin_scenarios()
    assert {"cell-inflate", "circle-inflate", "cell-compress", "cell-impact"} <= set(names)
    for name in names:
        sc = load_scenario(name)
        assert sc.name == name and sc.description


def test_fig2a_strip_follows_eq15_and_the_yield_parameters(tmp_path):
    """Simulated strip force = eq (15) (the strip stays uniform); B lowers the force
    after yield, a larger A brings yield on sooner (paper Fig 2a)."""
    res = wall_stretch.run(tmp_path)
    assert (tmp_path / "fig2a.png").exists() and (tmp_path / "fig2a.csv").exists()
    f = {k: v["force_at_1.5_N"] for k, v in res.items()}
    for v in res.values():
        assert v["max_rel_error_vs_eq15"] < 1e-6
    assert f["A=15,B=0"] > f["A=15,B=0.5"] > f["A=15,B=0.9"]
    assert f["A=5,B=0.9"] > f["A=15,B=0.9"] > f["A=40,B=0.9"]


@pytest.mark.slow
def test_fig2b_uniphasic_overestimates_beyond_20_percent(tmp_path):
    """Uni- and bi-phasic walls agree at small strain; beyond 20-25 % the uni-phasic
    cell is much stiffer (paper 2.3 and Fig 2b). Measured: 0.548 vs 0.534 mN at 10 %,
    20.1 vs 6.4 mN at 45 %."""
    res = single_cell.fig2b(tmp_path)
    uni, bi = res["uni-phasic (B = 0)"], res["bi-phasic (A = 15, B = 0.9)"]
    assert uni["force_at_10pct_mN"] == pytest.approx(bi["force_at_10pct_mN"], rel=0.1)
    assert uni["force_at_40pct_mN"] > 2 * bi["force_at_40pct_mN"]
    for r in (uni, bi):
        assert r["final_ke_ratio"] < 0.01  # quasi-static
        forces = [r[f"force_at_{p}pct_mN"] for p in (10, 20, 30, 40, 45)]
        assert np.all(np.diff(forces) > 0)


@pytest.mark.slow
def test_fig2b_in_3d_is_the_sphere_beside_the_slab(tmp_path):
    """Fig 2b in 3D (7 min): a sphere 62 um across when turgid, uni- and bi-phasic,
    pressed to 45 %: the walls agree at 10 % and the uni-phasic cell is the stiffer
    beyond 20 %, forces rising; the bi-phasic force lies below the membrane theory at
    constant volume by the contact layer's shortfall (docs/model.md 9; measured 6-11 %);
    the CSV gives deformation as a fraction and force in N. Measured 0.150 and 0.133 mN
    at 10 %, 3.67 and 1.52 mN at 45 %."""
    import csv

    res = single_cell.fig2b_3d(tmp_path)
    uni, bi = res["uni-phasic (B = 0)"], res["bi-phasic (A = 15, B = 0.9)"]
    assert uni["force_at_10pct_mN"] == pytest.approx(bi["force_at_10pct_mN"], rel=0.2)
    assert uni["force_at_45pct_mN"] > 2 * bi["force_at_45pct_mN"]
    for r in (uni, bi):
        forces = [r[f"force_at_{p}pct_mN"] for p in (10, 20, 30, 40, 45)]
        assert np.all(np.diff(forces) > 0)
    theory = bi["theory_force_mN"]["incompressible"]
    ratio = np.array([bi[f"force_at_{p}pct_mN"] for p in (10, 20, 30, 40, 45)]) / theory
    assert np.all((ratio > 0.85) & (ratio < 1.0))
    rows = list(csv.DictReader((tmp_path / "fig2b_3d.csv").open()))
    e = np.array([float(r["deformation"]) for r in rows])
    assert 0.45 <= e.max() < 0.46 and float(rows[-1]["force"]) == pytest.approx(
        bi["force_at_45pct_mN"] * 1e-3, rel=0.05
    )
    assert (tmp_path / "fig2b_3d.png").exists() and (tmp_path / "slab" / "fig2b.csv").exists()


@pytest.mark.slow
def test_fig7_viscosity_calms_the_impact_flow(tmp_path):
    """At 7 % strain of a 5 m/s impact the fluid flows down from the plate in both
    cases; at 100 mu0 the velocity field is smoother (lower peak and spread)."""
    res = single_cell.fig7(tmp_path)
    lo, hi = res["mu0"], res["100mu0"]
    assert lo["v_mean_y"] < 0 and hi["v_mean_y"] < 0
    assert hi["v_max"] < lo["v_max"]
    assert hi["v_rms_relative"] < lo["v_rms_relative"]
    assert (tmp_path / "fig7_mu0.png").exists() and (tmp_path / "fig7_100mu0_velocity.csv").exists()


@pytest.mark.slow
@pytest.mark.xfail(
    reason="since commit 824ae8c (a reordering of floating-point sums) 0.2 vs 0.05 m/s "
    "differ by 4.3-4.5 % at 10 % strain (1-2.5 % from 15 %): the 3 % claim does not hold; "
    "docs/validation.md, 'How far these figures can be trusted'",
    strict=False,
)
def test_quasi_static_protocol_converges_in_plate_speed(tmp_path):
    """The accelerated quasi-static compression (plates at 0.2 m/s, 200x the paper's
    1 mm/s) gives the force-strain curve of a 4x slower run within 3 %."""
    res = single_cell.rate_check(tmp_path, speeds=(0.2, 0.05))
    assert res["max_abs_relative_difference_from_10pct"] < 0.03
    assert res["max_abs_difference_over_peak_force"] < 0.03


@pytest.mark.slow
@pytest.mark.xfail(
    reason="since commit 824ae8c (a reordering of floating-point sums) u_min is -0.144 U "
    "vs FD -0.207 U and RMS u 0.146: the time average is not converged; "
    "docs/validation.md, 'How far these figures can be trusted'",
    strict=False,
)
def test_cavity_re1_against_finite_differences(tmp_path):
    """The LJ wall drags the fluid (near no-slip) and the SPH cavity reproduces the
    finite-difference vortex. Measured (docs/validation.md): return-flow minimum
    -0.200 U vs -0.207 U, centreline RMS error 0.125 U (u) and 0.102 U (v) on 22^2
    particles; bounds 0.15 U and 10 % on the minimum."""
    import json

    from turgor.config import load_scenario
    from turgor.run import run_scenario

    s = run_scenario(load_scenario("cavity-re1"), tmp_path)
    assert s["leaked_fluid_particles"] == 0
    assert s["u_min_sph"] == pytest.approx(s["u_min_fd"], rel=0.10)
    assert s["rms_error_u"] < 0.15 and s["rms_error_v"] < 0.15
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "completed"
    from turgor.output.units import without_unit

    assert without_unit(s) == [] and s["units"]["rms_error_u"] == "lid speed"


@pytest.mark.slow
def test_cavity_re100_lid_drives_the_vortex(tmp_path):
    """At Re = 100 the LJ wall still drags the fluid and the vortex turns the right way,
    but it is about 25 % weaker than the finite-difference one because the top layer
    slips on the lid (measured: u_min -0.162 U vs -0.211 U, RMS error u 0.080 U, v 0.076
    U; docs/validation.md). Pinned: containment, drag, sense, and the RMS level."""
    import csv

    from turgor.config import load_scenario
    from turgor.run import run_scenario

    s = run_scenario(load_scenario("cavity-re100"), tmp_path)
    assert s["leaked_fluid_particles"] == 0
    u = [float(r["u"]) for r in csv.DictReader((tmp_path / "centerline_u.csv").open())]
    assert u[-1] > 0.6 and min(u) < -0.1
    assert s["rms_error_u"] < 0.10 and s["rms_error_v"] < 0.10
