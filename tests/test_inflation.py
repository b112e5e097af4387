"""Inflation to turgor: Laplace's law on a circular cell, and containment."""

import math

import numpy as np
import pytest

from turgor import construct
from turgor.engine import Engine
from turgor.observe import cell_table, laplace_error, leaked_fluid
from turgor.protocols import Inflate


@pytest.fixture(scope="module")
def inflated_circle():
    from turgor.config import scenario_from_dict

    sc = scenario_from_dict({"cell": {"shape": "circle", "size": 112.8e-6}})
    model, state = construct.build(sc)
    eng = Engine(model, state)
    leaks = []
    proto = Inflate(sc.inflation, sc.fluid.conductivity, sc.engine.output_interval)
    # containment is checked at every record, not only at the end
    result = proto.run(
        eng, on_record=lambda rec: leaks.append(len(leaked_fluid(eng.model, eng.state)))
    )
    cells = cell_table(eng.model, eng.state, eng.work, eng.nl)
    return sc, eng, result, cells, leaks


def test_inflation_reaches_target_and_settles(inflated_circle):
    sc, eng, result, cells, _ = inflated_circle
    assert result.status == "converged"
    assert cells["turgor"][0] == pytest.approx(200e3, rel=0.02)
    assert eng.model.params.lp == sc.fluid.conductivity  # physical L_p restored
    # Laplace with eq (15) and the depth closure: the stretch at which the wall tension
    # balances 200 kPa on the ring, T(lam) = P R0 lam h(lam), solved here independently
    from scipy.optimize import brentq

    from turgor.physics.wall import cell_depth, wall_tension

    p, n = eng.model.params, sc.cell.wall_particles
    r0 = eng.model.topology.cell_perimeter0[0] / (2 * n * math.sin(math.pi / n))

    def balance(lam):
        t = wall_tension(lam, p.g, p.z0, p.t0, p.beta, p.a, p.b)
        return t - sc.inflation.turgor * r0 * lam * cell_depth(p.z0, lam, p.beta)

    stretch = result.turgid_lengths / eng.model.topology.bond_l0
    assert stretch.mean() == pytest.approx(brentq(balance, 1.0001, 1.19), rel=2e-3)


def test_the_volumetric_modulus_is_the_tangent_of_laplace_on_eq_15(inflated_circle):
    """``V dP/dV`` measured on the inflation against the free ring's: ``P(lam)`` from
    Laplace on eq (15) (plausibility.ring_turgor) and ``V = pi R^2 h(lam)``, so
    ``eps = dP/dlam / (2/lam + dln h/dlam)`` at the turgid stretch; within 5 % (the 3 %
    band's curvature bias is +2.6 % here, observe.volumetric_modulus)."""
    from turgor.physics.wall import cell_depth
    from turgor.plausibility import ring_turgor

    sc, eng, result, _, _ = inflated_circle
    lam = float(np.mean(result.turgid_lengths / eng.model.topology.bond_l0))
    w, d = sc.wall, 1e-5

    def ln_h(x):
        return math.log(cell_depth.py_func(sc.cell.depth, x, w.beta))

    dp = (ring_turgor(lam + d, sc) - ring_turgor(lam - d, sc)) / (2 * d)
    eps = dp / (2 / lam + (ln_h(lam + d) - ln_h(lam - d)) / (2 * d))
    assert result.volumetric_modulus[0] == pytest.approx(eps, rel=0.05)
    assert result.summary()["volumetric_modulus"] == result.volumetric_modulus[0]


def test_the_volumetric_modulus_fit_recovers_a_known_slope():
    """On ``P = eps ln(V / V0)`` with noise-free records the fit gives ``eps`` exactly;
    records outside the band do not count; a cell with too few records is NaN."""
    from turgor.observe import volumetric_modulus

    v = np.linspace(1.0, 1.2, 200)[:, None] * np.array([1.0, 2.0])
    p = 2e6 * np.log(v / v[0]) + 180e3
    p[:, 1] = 1e3  # never near the target
    eps = volumetric_modulus(p, v, target=p[-1, 0], band=0.03)
    assert eps[0] == pytest.approx(2e6, rel=1e-9) and np.isnan(eps[1])


def test_laplace_law_against_turgor(inflated_circle):
    """Mean bond tension = P R h within 5 %, with P the turgor (the load the fluid puts
    on the wall, contact force per wall area) and R the ring's circumradius."""
    sc, _, _, cells, _ = inflated_circle
    err = laplace_error(cells, sc.cell.wall_particles, "turgor")[0]
    assert abs(err) < 0.05


def test_engine_turgor_is_the_observed_wall_load(inflated_circle):
    """The turgor the engine computes each step (and drives eq 7 with) equals the
    observer's independent sum of the fluid's contact forces on the wall."""
    _, eng, _, cells, _ = inflated_circle
    assert eng.work.cell_turgor[0] == pytest.approx(cells["turgor_now"][0], rel=1e-9)


def test_wall_load_and_particle_pressure_differ_by_the_documented_boundary_effect(
    inflated_circle,
):
    """The particles' mean EOS pressure is not the load on the wall: the fluid layer
    within 2s of the wall is over-pressured (kernel truncation at the LJ wall; see
    docs/validation.md). Pinned here so that a change to it is seen, not missed."""
    sc, _, _, cells, _ = inflated_circle
    err = laplace_error(cells, sc.cell.wall_particles, "eos_pressure")[0]
    assert 0.10 < err < 0.25


def test_no_fluid_leaves_its_cell(inflated_circle):
    *_, leaks = inflated_circle
    assert len(leaks) > 50 and max(leaks) == 0


def test_hoop_geometry(inflated_circle):
    _, eng, _, cells, _ = inflated_circle
    r_area = math.sqrt(cells["area"][0] / math.pi)
    r_perim = cells["perimeter"][0] / (2 * math.pi)
    assert r_area == pytest.approx(r_perim, rel=2e-3)  # it rounded out
    assert abs(cells["x"][0]) < 1e-6 and abs(cells["y"][0]) < 1e-6
    assert np.isfinite(eng.state.pos).all()


def test_the_wall_limit_point_is_the_peak_of_laplace_on_eq_15():
    """The most a free cell's wall holds: the 112.8 um circle 268 kPa at stretch 1.195,
    the 100 um circle 303 kPa (the limit scales as 1/size), the 100 um square (perimeter
    400 um, inflating round) 238 kPa; the turgor at the peak is Laplace's law on eq
    (15), F / (R h), and no stretch nearby holds more; a polygon ring of 100 bonds
    (experiments/crack.py, written apart) peaks at the same stretch."""
    from turgor.config import load_scenario
    from turgor.experiments.crack import Ring
    from turgor.model import params_from_scenario
    from turgor.physics.wall import cell_depth, wall_tension
    from turgor.plausibility import ring_turgor, wall_limit_point

    circle = load_scenario("circle-inflate")
    p_max, lam = wall_limit_point(circle)
    assert p_max == pytest.approx(268.2e3, rel=1e-3) and lam == pytest.approx(1.195, abs=1e-3)
    w, c = circle.wall, circle.cell
    f = wall_tension.py_func(lam, w.youngs_modulus / 3, c.depth, w.thickness, w.beta, w.A, w.B)
    r, h = lam * c.size / 2, cell_depth.py_func(c.depth, lam, w.beta)
    assert ring_turgor(lam, circle) == pytest.approx(f / (r * h), rel=1e-12)
    assert all(ring_turgor(lam + d, circle) < p_max for d in (-1e-3, 1e-3, -0.05, 0.05))
    small = load_scenario("circle-inflate", ["cell.size=100e-6"])
    assert wall_limit_point(small)[0] == pytest.approx(p_max * 112.8 / 100, rel=1e-9)
    square = load_scenario("cell-inflate")
    assert wall_limit_point(square)[0] == pytest.approx(p_max * math.pi * 112.8 / 400, rel=1e-9)
    ring = Ring(100, math.pi * c.size / 100, 0.0, params_from_scenario(circle, 1e-12, 1e-6))
    grid = [1.19 + 1e-4 * i for i in range(101)]
    peak = max(grid, key=lambda x: ring.geometry(x)["turgor"])
    assert peak == pytest.approx(lam, abs=2e-4)


def test_a_turgor_past_the_wall_limit_point_is_refused_before_any_step(tmp_path, capsys):
    from turgor.cli import main

    out = tmp_path / "r"
    code = main(["run", "cell-inflate", "--out", str(out), "--set", "cell.shape=circle",
                 "--set", "inflation.turgor=3.5e5"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "inflation.turgor = 350000 Pa" in err and "3.026e+05 Pa" in err
    assert "stretch 1.195" in err and not (out / "summary.json").exists()


def _creep_records(peak_time: float, lam_rate: float, target: float):
    """Synthetic records every 0.5 us over 100 us: the turgor rising to 213 kPa at
    ``peak_time`` then easing, the mean stretch growing at ``lam_rate`` per us to a
    plateau of 1.05 + lam_rate * 100 (a creeping or a settling tissue)."""
    times = np.arange(1, 201) * 0.5e-6
    us = times * 1e6
    p = np.where(us < peak_time, 213e3 * us / peak_time, 213e3 - 150.0 * (us - peak_time))
    lam = 1.0 + lam_rate * us
    area = np.tile(lam[:, None] ** 2, (1, 4)) * 1e-8
    return times, np.tile(p[:, None], (1, 4)), area, lam


def _inflate_stage(target: float):
    from turgor.config import load_scenario

    sc = load_scenario("tissue-inflate", [f"inflation.turgor={target}"])
    return Inflate(sc.inflation, sc.fluid.conductivity, 5e-7, limit_stretch=1.195)


def test_creep_past_the_limit_point_is_diagnosed_and_settling_is_not():
    """The stop rule on records: stretch past the limit point, turgor not rising and short
    of the target, area still growing (protocols/inflate.py). A 3 x 4 tissue asked for 250
    kPa peaked at 213 kPa near stretch 1.2 and crept on like this (docs/model.md 6)."""
    stage = _inflate_stage(250e3)
    why = stage.past_limit(*_creep_records(55.0, 0.0035, 250e3))
    assert why is not None and "inflation.turgor = 250000 Pa" in why
    assert "the most they held was 213.0 kPa" in why and "past 1.195" in why
    # the same turgor history below the limit-point stretch: still inflating, not stopped
    assert stage.past_limit(*_creep_records(55.0, 0.0015, 250e3)) is None
    # past the stretch but the turgor still rising: not stopped
    times, p, area, lam = _creep_records(200.0, 0.0035, 250e3)
    assert stage.past_limit(times, p, area, lam) is None
    # at the target (within tolerance): the settling criterion's business, not stopped
    assert _inflate_stage(208e3).past_limit(*_creep_records(55.0, 0.0035, 208e3)) is None
    # area no longer growing: not stopped
    times, p, area, lam = _creep_records(55.0, 0.0035, 250e3)
    area[:] = area[-1]
    assert stage.past_limit(times, p, area, lam) is None


def test_a_tissue_inflated_past_its_walls_limit_point_stops_with_the_diagnosis(tmp_path):
    """A 2 x 2 tissue asked for 300 kPa: its walls' limit point is below that, the
    turgor stalls as they stretch on, and the run stops ("failed", exit 1) with the
    diagnosis instead of running to inflation.max_time."""
    import json

    from turgor.cli import main

    out = tmp_path / "r"
    code = main(["run", "tissue-inflate", "--out", str(out), "--set", "tissue.rows=2",
                 "--set", "tissue.columns=2", "--set", "inflation.turgor=3e5"])  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert code == 1 and summary["status"] == "failed"
    assert "past the walls' limit point" in summary["diagnosis"]
    assert summary["simulated_time"] < 100e-6  # max_time is 600 us


def test_a_fluid_too_coarse_to_run_is_refused_naming_the_count_to_use(tmp_path, capsys):
    """120 fluid particles in the 100 um square (s/dx 0.59) passed the old 0.5-4 check and
    went unstable 74-225 us into every inflation of the resolution map; now refused."""
    from turgor.cli import main

    out = tmp_path / "r"
    code = main(["run", "cell-inflate", "--out", str(out), "--set", "cell.fluid_particles=120"])
    err = capsys.readouterr().err
    assert code == 2 and "cell.fluid_particles = 120" in err and "0.589, below 0.72" in err
    assert "use at least 180 fluid particles" in err and not (out / "summary.json").exists()
    from turgor.config import load_scenario
    from turgor.plausibility import check_plausible

    check_plausible(load_scenario("cell-inflate", ["cell.fluid_particles=180"]))


@pytest.mark.slow
def test_the_resolution_map_edge_unstable_below_runs_above():
    """Two cases of the resolution map (experiments/limits.py) either side of the limit:
    150 fluid particles (s/dx 0.66) at 200 kPa and 100 mPa s go unstable, 180 (0.72) run."""
    from turgor.experiments.limits import case

    below = case(150, 100, 200e3, 0.1)
    assert below["status"] == "unstable" and not below["runs"]
    above = case(180, 100, 200e3, 0.1)
    assert above["runs"] and above["leaked"] == 0


def test_laplace_holds_within_3_percent_at_90_percent_of_the_limit_point():
    """The circle inflated to 90 % of its wall's limit (241 kPa of 268): the wall load
    still satisfies T = P R h within 3 % (0.19 % measured, docs/validation.md)."""
    from turgor.experiments.limits import laplace_case

    r = laplace_case("circle-inflate", 0.9)
    assert r["status"] == "converged" and r["leaked"] == 0
    assert r["turgor"] == pytest.approx(0.9 * 268.2e3, rel=0.015)
    assert abs(r["laplace_relative_error"]) < 0.03
