"""The crack law (docs/model.md 5): each part against its formula, the engine's cracked
bond, a cell draining through a crack against the law's own prediction, the sap
ledger, and the crack law against the literal one in a press."""

import csv
import json
import math

import numpy as np
import pytest
from conftest import TINY_TISSUE as SMALL
from scipy.special import ellipe
from test_engine import assert_minus_energy_gradient, small_cell

from turgor import construct
from turgor.config import ConfigError, load_scenario, scenario_from_dict
from turgor.engine import Engine
from turgor.engine.passes import crack_outflow
from turgor.experiments.crack import Ring, drain_prediction, freed_face_stretch, segment_area
from turgor.model import FLUID
from turgor.observe import cell_table, ruptured_cells, sap_ledger
from turgor.physics import failure as law
from turgor.physics.wall import wall_tension
from turgor.protocols import Inflate, Press
from turgor.run import build, run_scenario
from turgor.turgid import load_turgid

K = law.crack_stress_intensity.py_func
Q = law.slit_outflow.py_func
Z0 = 100e-6


def test_stress_intensity_is_griffiths_with_feddersens_width_correction():
    sigma = 100e6
    # a short crack in a wide strip: Griffith's sigma sqrt(pi c), c = a/2
    assert K(sigma, 1e-8, Z0) == pytest.approx(sigma * math.sqrt(math.pi * 0.5e-8), rel=1e-8)
    a = 0.5 * Z0  # half the strip: sec(pi/4) under the root
    assert K(sigma, a, Z0) == pytest.approx(sigma * math.sqrt(math.pi * a / 2 * math.sqrt(2)))
    assert K(sigma, Z0, Z0) == math.inf
    ks = [K(sigma, a, Z0) for a in np.linspace(1e-6, 0.99 * Z0, 50)]
    assert all(np.diff(ks) > 0)  # at a fixed stress a longer crack is always nearer running
    assert K(-sigma, 4e-6, Z0) < 0  # a strip in compression: no crack runs
    assert not law.crack_runs.py_func(K(-sigma, 4e-6, Z0), 0.63e6)


def test_the_critical_length_is_where_the_intensity_meets_the_toughness():
    for sigma in (82e6, 104.5e6, 141e6):
        a_c = law.critical_crack_length.py_func(sigma, 0.63e6)
        assert K(sigma, a_c, 1.0) == pytest.approx(0.63e6, rel=1e-5)  # a wide sheet
        assert law.crack_runs.py_func(K(sigma, 1.01 * a_c, 1.0), 0.63e6)
        assert not law.crack_runs.py_func(K(sigma, 0.99 * a_c, 1.0), 0.63e6)


def test_the_critical_lengths_the_docs_quote():
    """docs/model.md 5: at this wall's hoop stress (eq 15 at the tissue's turgid stretch
    1.054, and 1.05 times that, lambda_c) and Chara's K_Ic, a through-crack holds below
    23 um at turgor and 12.7 um at lambda_c; the 4 um flaw of a ruptured bond runs only
    once its strip is stretched to 1.477 (1.40 times the turgid length)."""
    g, t0 = 2400e6 / 3, 126e-9

    def stress(lam):
        return law.hoop_stress.py_func(
            wall_tension.py_func(lam, g, Z0, t0, 0.5, 15.0, 0.9), lam, Z0, t0
        )

    def a_c(lam):
        return law.critical_crack_length.py_func(stress(lam), 0.63e6)

    assert stress(1.054) == pytest.approx(104.5e6, rel=1e-3)
    assert a_c(1.054) == pytest.approx(23.1e-6, rel=1e-2)
    assert a_c(1.054 * 1.05) == pytest.approx(12.7e-6, rel=1e-2)

    def k_flaw(lam):  # the cracked strip's own stretch, its net section carrying the force
        f = law.crack_ligament.py_func(4e-6, Z0) * stress(lam) / lam * Z0 * t0
        return K(law.hoop_stress.py_func(f, lam, Z0, t0), 4e-6, Z0)

    assert k_flaw(1.476) < 0.63e6 < k_flaw(1.478)


def test_a_slit_opens_as_wide_as_the_wall_is_strained():
    assert law.slit_half_width.py_func(4e-6, 0.05, 1.0) == pytest.approx(2e-7)
    assert law.slit_half_width.py_func(4e-6, 0.05, 10.0) == pytest.approx(2e-6)
    assert law.slit_half_width.py_func(4e-6, -0.01, 1.0) == 0.0  # compressed: shut
    assert law.crack_ligament.py_func(4e-6, Z0) == pytest.approx(0.96)


def test_elliptic_integral_against_scipy():
    for m1 in np.geomspace(1e-9, 1.0, 40):
        assert law.elliptic_e.py_func(m1) == pytest.approx(ellipe(1.0 - m1), abs=3e-8)


def test_outflow_limits_sampson_hasimoto_orifice_and_the_series_sum():
    dp, mu, rho = 1.5e5, 1e-3, 1000.0
    r = 1e-6
    # creeping flow through a circular hole (rho -> 0): Sampson's a^3 dp / (3 mu)
    assert Q(dp, r, r, mu, 1e-20) == pytest.approx(r**3 * dp / (3 * mu), rel=1e-7)
    # a slender slit: Hasimoto's pi b^2 dp / (8 mu) per length, over the ellipse
    a, b = 5e-6, 5e-9
    assert Q(dp, a, b, mu, 1e-20) == pytest.approx(math.pi * a * b * b * dp / (6 * mu), rel=1e-4)
    # inviscid: the orifice with Kirchhoff's contraction
    area = math.pi * a * 1e-7
    expect = law.SLIT_CONTRACTION * area * math.sqrt(2 * dp / rho)
    assert Q(dp, a, 1e-7, 0.0, rho) == pytest.approx(expect, rel=1e-12)
    # both: dp = R Q + K Q^2
    q = Q(dp, a, 2e-7, mu, rho)
    r_v = 6 * mu * law.elliptic_e.py_func((2e-7 / a) ** 2) / (math.pi * a * (2e-7) ** 2)
    k_i = rho / (2 * (law.SLIT_CONTRACTION * math.pi * a * 2e-7) ** 2)
    assert r_v * q + k_i * q * q == pytest.approx(dp, rel=1e-12)
    assert q < min(dp / r_v, math.sqrt(dp / k_i))
    assert Q(0.0, a, b, mu, rho) == 0.0 and Q(-1e4, a, b, mu, rho) == 0.0  # no backflow
    assert Q(dp, a, b, mu, rho) == Q(dp, b, a, mu, rho)  # the semi-axes in either order


def test_a_cracked_bond_carries_its_net_section_and_its_forces_are_minus_the_gradient(scenario):
    """A crack of a quarter of the depth: the bond's pull is 3/4 of the intact one's, and
    every force is still -dE/dx of the wall and contact energy (the wall energy takes the
    same share)."""
    model, state = small_cell(scenario)
    wall = np.flatnonzero(model.topology.particle_kind == 1)
    rng = np.random.default_rng(5)
    state.pos[wall] *= 1.0 + 0.04 * rng.random(len(wall))[:, None]
    eng = Engine(model, state)
    t = model.topology
    b = 3
    i, j = t.bond_a[b], t.bond_b[b]
    intact = eng.work.force[[i, j]].copy()
    eng.rupture_wall_bond(b, crack=0.25 * model.params.z0)
    assert not eng.state.open_cells().any() and ruptured_cells(model, eng.state).all()
    lam = np.linalg.norm(state.pos[j] - state.pos[i]) / t.bond_l0[b]
    p = model.params
    pull = wall_tension.py_func(lam, p.g, p.z0, p.t0, p.beta, p.a, p.b)
    e = (state.pos[j] - state.pos[i]) / np.linalg.norm(state.pos[j] - state.pos[i])
    change = eng.work.force[i] - intact[0]
    assert change == pytest.approx(-0.25 * pull * e, rel=1e-9, abs=1e-15)
    f = eng.work.force.copy()
    assert assert_minus_energy_gradient(model, eng.state, f, [i, j, t.ring_prev[i]]) == 6


def test_rupture_by_hand_follows_the_law_or_cuts_through(scenario):
    model, state = small_cell(scenario)
    eng = Engine(model, state)
    eng.rupture_wall_bond(0)  # the crack law: a crack of the flaw size
    assert eng.state.bond_crack[0] == model.params.flaw and eng.state.bond_alive[0]
    eng.rupture_wall_bond(1, crack=1.0)  # through the depth: separated, the cell opened
    assert not eng.state.bond_alive[1] and eng.state.bond_crack[1] == model.params.z0
    assert eng.state.open_cells()[0]
    literal = Engine(model.with_params(crack_law=False), small_cell(scenario)[1])
    literal.rupture_wall_bond(0)
    assert not literal.state.bond_alive[0]


@pytest.fixture(scope="module")
def turgid_circle():
    """The default circular cell (112.8 um), inflated to 200 kPa, and its scenario."""
    sc = scenario_from_dict(
        {"cell": {"shape": "circle", "size": 112.8e-6}, "inflation": {"damping_ratio": 1.0}}
    )
    model, state = construct.build(sc)
    built = state.mass[model.topology.particle_kind == FLUID].sum()
    eng = Engine(model, state)
    assert Inflate(sc.inflation, sc.fluid.conductivity, 0.5e-6).run(eng).status == "converged"
    cells = cell_table(model, eng.state, eng.work, eng.nl)
    return eng.state.copy(), eng.work.turgor_mean[0], cells, built


def test_a_cracked_cell_drains_as_the_law_predicts(turgid_circle):
    """One bond of a turgid circular cell cracked at the flaw size, its opening widened
    1000 times so that the cell empties in tens of us (the default 4 um slit takes
    milliseconds): its turgor against the quasi-static prediction of the drain law
    (experiments/crack.py: the ring's equilibria of eq 15, the outflow of physics/
    failure.py) within 20 % at every record down to a tenth of its turgor; the engine's
    outflow is the law's at the engine's own state; mass leaves only through the sap
    ledger, and the cell stays closed (its fluid stays in)."""
    state0, p0, cells, built = turgid_circle
    sc = scenario_from_dict(
        {
            "cell": {"shape": "circle", "size": 112.8e-6},
            "failure": {"crack_opening_scale": 1000.0},
        }
    )
    model, _ = construct.build(sc)
    eng = Engine(model, state0.copy())
    eng.work.turgor_mean[:] = p0
    t = model.topology
    fluid = t.particle_kind == FLUID
    m0 = eng.state.mass[fluid].sum()
    eng.rupture_wall_bond(0)
    steps = round(0.5e-6 / eng.dt)
    times, turgor = [], []
    while not turgor or turgor[-1] > 0.1 * p0:
        eng.run(steps)
        times.append((len(times) + 0.5) * steps * eng.dt)
        turgor.append(eng.work.turgor_mean[0])
        assert len(times) < 400
    pred = drain_prediction(
        eng.model.params,
        int((~fluid).sum()),
        float(t.bond_l0[0]),
        m0,
        p0,
        cells["eos_pressure"][0] / p0,
        sc.failure.flaw_size,
        np.array(times),
    )
    ratio = np.array(turgor) / pred["turgor"]
    assert np.abs(ratio - 1).max() < 0.2, ratio
    assert 20e-6 < times[-1] < 150e-6  # it emptied in tens of us
    # the engine's outflow pass is the law at the state: rho0 Q(turgor, the slit's opening)
    s, p = eng.state, eng.model.params
    rate = np.zeros(1)
    crack_outflow(
        s.pos,
        s.bond_alive,
        s.bond_crack,
        s.lamella_alive,
        s.cell_open_depth,
        t,
        p,
        eng.work.cell_turgor,
        rate,
    )
    lam = np.linalg.norm(s.pos[t.bond_b[0]] - s.pos[t.bond_a[0]]) / t.bond_l0[0]
    opening = law.slit_half_width.py_func(p.flaw, lam - 1.0, p.opening_scale)
    expect = p.rho0 * Q(eng.work.cell_turgor[0], 0.5 * p.flaw, opening, p.mu, p.rho0)
    assert rate[0] == pytest.approx(expect, rel=1e-12) and expect > 0
    led = sap_ledger(model, s)
    assert led["drained"][0] > 0.05 * m0
    # the ledger since the cell was built: inflation by osmosis (+30 %), then the drain
    assert led["osmotic"][0] > 0.2 * built
    assert led["fluid"][0] == pytest.approx(
        built + led["osmotic"][0] - led["drained"][0], rel=1e-12
    )
    from turgor.observe import leaked_fluid

    assert len(leaked_fluid(model, s)) == 0 and not s.open_cells().any()


def test_a_crack_made_by_hand_drains_whichever_failure_law_is_on(turgid_circle):
    """The drain needs a crack, not wall rupture: with no failure law on, or only
    debonding, a crack cut by hand in the turgid cell drains all the same."""
    state0 = turgid_circle[0]
    model, _ = construct.build(scenario_from_dict({"cell": {"shape": "circle", "size": 112.8e-6}}))
    for changes in ({}, {"debond": True}):
        eng = Engine(model.with_params(opening_scale=100.0, **changes), state0.copy())
        eng.rupture_wall_bond(0)
        eng.run(50)
        assert eng.state.sap_drained.sum() > 0, changes


def test_the_ring_is_in_laplace_balance_and_its_cracked_bond_carries_the_ring_tension():
    sc = scenario_from_dict({"cell": {"shape": "circle", "size": 112.8e-6}})
    p = construct.build(sc)[0].params
    ring = Ring(100, math.pi * 112.8e-6 / 100, 8e-6, p)
    g = ring.geometry(1.04)
    f = wall_tension.py_func(1.04, p.g, p.z0, p.t0, p.beta, p.a, p.b)
    fb = wall_tension.py_func(g["cracked_stretch"], p.g, p.z0, p.t0, p.beta, p.a, p.b)
    assert (1 - 8e-6 / p.z0) * fb == pytest.approx(f, rel=1e-10)
    assert g["turgor"] * g["radius"] * g["depth"] == pytest.approx(f)


def test_a_freed_face_bulges_by_the_fixed_chord_balance():
    """The face's arc over its chord is in Laplace balance with the neighbour's turgor;
    two walls stretch less than one, a falling turgor less than a held one; small
    pressures give the shallow-arc limit ``lambda/lambda_t - 1 = (L dP h / n F)^2 / 24``."""
    p = construct.build(scenario_from_dict({}))[0].params
    chord, lam_t, h = 105.4e-6, 1.054, 100e-6
    one = freed_face_stretch(p, chord, lam_t, 150e3, h, walls=1)
    two = freed_face_stretch(p, chord, lam_t, 150e3, h, walls=2)
    falling = freed_face_stretch(p, chord, lam_t, 150e3, h, 2, 1.27e6, chord * chord)
    assert one > two > falling > 1.0
    dp = 2e3
    small = freed_face_stretch(p, chord, lam_t, dp, h, walls=1)
    f = wall_tension.py_func(lam_t * small, p.g, p.z0, p.t0, p.beta, p.a, p.b)
    assert small - 1 == pytest.approx((chord * dp * h / f) ** 2 / 24, rel=2e-3)
    assert segment_area(chord / 2, chord) == pytest.approx(math.pi * chord**2 / 8)


@pytest.fixture(scope="module")
def turgid(tmp_path_factory):
    out = tmp_path_factory.mktemp("turgid") / "inflated"
    run_scenario(load_scenario("tissue-inflate", SMALL), out, progress=False)
    return out / "turgid_state.npz"


def _rows(path):
    with path.open() as fh:
        return list(csv.DictReader(fh))


def _impact(tmp, turgid, *sets, name="run"):
    sc = load_scenario("tissue-impact-rupture", [*SMALL, "plates.max_strain=0.2", *sets])
    out = tmp / name
    return out, run_scenario(sc, out, progress=False, turgid=turgid)


def test_under_the_crack_law_ruptured_bonds_crack_then_separate_and_the_sap_is_accounted(
    tmp_path, turgid
):
    """The tiny tissue hit at 5 m/s to 20 %: rupture cracks bonds (kind 'crack'); a
    bond separates only after its crack (kind 'separation', later); NRC counts the
    cells with a crack; the sap balance holds: fluid now = at the press start +
    osmotic gain - drained, to 1e-8 of it; every output carries the accounting."""
    out, s = _impact(tmp_path, turgid)
    assert s["status"] == "completed"
    rows = _rows(out / "breaks.csv")
    kinds = [r["kind"] for r in rows]
    assert "crack" in kinds and set(kinds) <= {"crack", "separation"}
    cracked_at = {}
    for k, r in enumerate(rows):
        if r["kind"] == "crack":
            assert r["bond"] not in cracked_at  # a bond cracks once
            cracked_at[r["bond"]] = k
        else:  # separated only after its crack
            assert cracked_at.get(r["bond"], len(rows)) < k
    assert s["broken_wall_bonds"] == len(cracked_at)
    assert s["separated_wall_bonds"] == kinds.count("separation")
    assert s["cracked_wall_bonds"] == len(cracked_at) - kinds.count("separation")
    ruptured = {int(r["cell_a"]) for r in rows}
    assert s["ruptured_cells"] == len(ruptured)
    series = _rows(out / "timeseries.csv")
    last = series[-1]
    for key in ("drained_sap_fraction", "osmotic_exchange_fraction", "escaped_fluid_fraction"):
        assert float(last[key]) == pytest.approx(s[key])
    # the balance, from the fluid mass change the press reports
    change = s["fluid_mass_change"]
    assert change == pytest.approx(
        s["osmotic_exchange_fraction"] - s["drained_sap_fraction"], abs=1e-8
    )
    assert s["osmotic_exchange_fraction"] != 0.0 and s["drained_sap_fraction"] > 0
    cells = _rows(out / "damage_cells.csv")
    assert sum(int(c["cracked_wall_bonds"]) for c in cells) == s["cracked_wall_bonds"]
    assert all(float(c["drained_sap_fraction"]) >= 0 for c in cells)
    per_cell = _rows(out / "cells_timeseries.csv")
    press_rows = [r for r in per_cell if r["stage"] == "press"]
    assert press_rows and all(r["cracked_wall_bonds"] != "" for r in press_rows)
    assert 0.0 <= s["separated_share_of_ruptured_walls"] <= 1.0


def test_each_crack_runs_only_while_its_intensity_reaches_the_toughness(turgid):
    """Step by step from the press start, with a toughness low enough that cracks run:
    the bonds that crack in a step are those past lambda_c; a crack grows by
    crack_speed dt exactly when its stress intensity at the step's positions reaches
    K_Ic; it separates when it reaches the depth."""
    sc = load_scenario("tissue-impact-rupture", [*SMALL, "failure.toughness=2e5"])
    eng = build(sc)
    load_turgid(turgid, sc, eng)
    Press(sc.plates, sc.failure).begin(eng)
    t, p = eng.model.topology, eng.model.params
    ref = eng.failure_ref.bond_length
    grew = separated = 0
    for _ in range(6000):
        pos, crack = eng.state.pos.copy(), eng.state.bond_crack.copy()
        alive = eng.state.bond_alive.copy()
        eng.run(1)
        length = np.linalg.norm(pos[t.bond_b] - pos[t.bond_a], axis=1)
        new = (crack == 0) & alive & (length > sc.failure.critical_stretch * ref)
        assert np.array_equal(new, (crack == 0) & (eng.state.bond_crack > 0))
        for b in np.flatnonzero((crack > 0) & alive):
            lam = length[b] / t.bond_l0[b]
            f = (1 - crack[b] / p.z0) * wall_tension(lam, p.g, p.z0, p.t0, p.beta, p.a, p.b)
            k = K(law.hoop_stress.py_func(f, lam, p.z0, p.t0), crack[b], p.z0)
            expect = min(crack[b] + p.crack_speed * eng.dt, p.z0) if k >= p.toughness else crack[b]
            assert eng.state.bond_crack[b] == pytest.approx(expect, rel=1e-12)
            assert eng.state.bond_alive[b] == (expect < p.z0)
            grew += expect > crack[b]
            separated += expect >= p.z0
        if separated:
            break
    assert grew > 0 and separated > 0


def test_the_literal_law_separates_at_rupture_and_never_cracks(tmp_path, turgid):
    out, s = _impact(tmp_path, turgid, "failure.rupture_law=break")
    rows = _rows(out / "breaks.csv")
    assert rows and all(r["kind"] == "separation" for r in rows)
    assert s["cracked_wall_bonds"] == 0 and s["drained_sap_fraction"] == 0.0
    assert s["separated_wall_bonds"] == len(rows) == s["broken_wall_bonds"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["separated_share_of_ruptured_walls"] > 0


@pytest.mark.parametrize(
    "sets,words",
    [
        (["failure.rupture_law=snap"], "failure.rupture_law"),
        (["failure.flaw_size=2e-4"], "failure.flaw_size"),
        (["failure.toughness=-1"], "failure.toughness"),
    ],
)
def test_crack_keys_that_make_no_sense_are_refused_by_name(sets, words):
    from turgor.plausibility import check_plausible

    with pytest.raises(ConfigError, match=words):
        check_plausible(load_scenario("tissue-impact-rupture", sets))
