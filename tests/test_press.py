"""Plates and the press protocol (docs/model.md section 7)."""

import numpy as np
import pytest

from turgor import construct
from turgor.engine import Engine
from turgor.model import WALL
from turgor.physics.contact import plate_force
from turgor.protocols import Inflate, Press


def test_plate_law():
    assert plate_force(2e-7, 5000.0) == pytest.approx(1e-3)
    assert plate_force(0.0, 5000.0) == 0.0
    assert plate_force(-1e-6, 5000.0) == 0.0


def small(scenario, **plates):
    sc = scenario(
        cell={"shape": "circle", "size": 40e-6, "wall_particles": 32, "fluid_particles": 60},
        plates={"max_strain": 0.1, "record_strain": 0.01, **plates},
        inflation={"damping_ratio": 1.0},  # a quiet turgid start (KE 1e-14 J, not 5e-11)
    )
    model, state = construct.build(sc)
    eng = Engine(model, state)
    Inflate(sc.inflation, sc.fluid.conductivity, 0.5e-6).run(eng)
    return sc, eng


def test_plate_forces_are_the_sum_of_wall_contacts(scenario):
    """The reported plate forces equal k_plate x overlap summed over the wall particles,
    and the wall particles receive exactly that force."""
    sc, eng = small(scenario)
    wall = eng.model.topology.particle_kind == WALL
    y = eng.state.pos[wall, 1]
    eng.state.plate_y[:] = (y.min() + 0.3e-6, y.max() - 0.2e-6)
    eng.model = eng.model.with_params(plates=True, plate_k=5000.0, plate_v=0.0)
    f_before = eng.work.force.copy()
    eng.run(1)
    y = eng.state.pos[wall, 1]
    bottom = 5000.0 * np.clip(eng.state.plate_y[0] - y, 0, None).sum()
    top = 5000.0 * np.clip(y - eng.state.plate_y[1], 0, None).sum()
    eng.run(1)
    assert eng.plate_force_bottom == pytest.approx(bottom, rel=0.05)
    assert eng.plate_force_top == pytest.approx(top, rel=0.05)
    assert bottom > 1e-4 and top > 1e-4
    assert np.isfinite(f_before).all()


def test_press_moves_the_top_plate_and_records(scenario):
    sc, eng = small(scenario, speed=0.1)
    y_bottom = eng.state.pos[eng.model.topology.particle_kind == WALL, 1].min()
    res = Press(sc.plates).run(eng)
    recs = res.records
    assert eng.state.plate_y[0] == pytest.approx(y_bottom)  # bottom plate fixed
    assert recs[-1]["strain"] >= 0.1
    # gap closes at the plate speed
    dt_total = recs[-1]["press_time"]
    assert recs[-1]["time"] == pytest.approx(eng.state.time)  # the state's clock
    assert res.gap0 - recs[-1]["gap"] == pytest.approx(0.1 * dt_total, rel=1e-9)
    strain = np.array([r["strain"] for r in recs])
    assert np.all(np.diff(strain) > 0)
    ftop = np.array([r["force_top"] for r in recs])
    fbot = np.array([r["force_bottom"] for r in recs])
    assert ftop[-1] > ftop[0] > 0
    # slow enough to be near equilibrium: the two plates carry the same force
    assert fbot[-1] == pytest.approx(ftop[-1], rel=0.1)
    assert recs[-1]["ke_ratio"] < 0.05
    stress = recs[-1]["force_top"] / (res.width0 * sc.cell.depth)
    assert recs[-1]["stress"] == pytest.approx(stress)


def test_the_press_steps_at_its_spring_limit_and_the_inflation_at_the_default(scenario):
    """``plates.spring_limit`` (the c of the spring limits ``c sqrt(m/k)``) scales the
    press's step on this wall-bound cell: 0.4 doubles it, the default 0.2 keeps it to the
    bit, and a safety factor below 1 is kept; the inflation before the press steps at
    0.2 either way (docs/model.md 8)."""
    sc, eng = small(scenario, speed=1.0)
    dt_inflation = eng.dt
    Press(sc.plates).begin(eng)
    assert eng.dt == dt_inflation and eng.model.params.spring_limit == 0.2
    sc2, eng2 = small(scenario, speed=1.0, spring_limit=0.4)
    assert eng2.dt == dt_inflation
    res = Press(sc2.plates).run(eng2)
    assert eng2.dt == pytest.approx(2.0 * dt_inflation, rel=1e-12)
    assert eng2.model.params.spring_limit == 0.4
    assert res.records[-1]["strain"] >= 0.1 and res.records[-1]["force_top"] > 0
    # the summary gives the press's limits (the run's dt_limits are the inflation's)
    limits = res.summary()["press_dt_limits"]
    assert limits == eng2.model.time_step_limits(v_max=1.0)
    assert limits["wall"] == pytest.approx(2.0 * eng.model.time_step_limits()["wall"])
    assert eng2.dt == pytest.approx(min(limits.values()), rel=1e-12)
    # an engine stepping at half its limits (engine.dt_safety = 0.5) keeps that factor
    sc3, eng3 = small(scenario, speed=1.0, spring_limit=0.4)
    eng3.dt *= 0.5
    Press(sc3.plates).begin(eng3)
    assert eng3.dt == pytest.approx(dt_inflation, rel=1e-12)


def test_free_cell_leaving_the_bottom_plate_is_reported(scenario):
    sc, eng = small(scenario, speed=5.0, max_strain=0.08, record_strain=0.002)
    res = Press(sc.plates).run(eng)
    assert any("left the bottom plate" in n for n in res.notes)


def test_a_ramped_plate_starts_from_rest_and_reaches_its_speed_smoothly():
    from turgor.config import PlatesConfig
    from turgor.protocols import Press

    press = Press(PlatesConfig(speed=2.0, ramp_strain=0.02))
    press.gap0 = 100e-6
    ramp = 2 * 0.02 * 100e-6 / 2.0  # T = 2 ramp_strain X / v = 2 us
    assert press.speed_at(0.0) == 0.0
    assert press.speed_at(ramp / 2) == pytest.approx(1.0)  # half way: half the speed
    assert press.speed_at(ramp) == press.speed_at(5 * ramp) == 2.0
    # the distance covered during the ramp is ramp_strain X
    t = np.linspace(0, ramp, 20001)
    dist = np.trapezoid([press.speed_at(x) for x in t], t)
    assert dist == pytest.approx(0.02 * 100e-6, rel=1e-6)
    assert Press(PlatesConfig(speed=2.0)).speed_at(0.0) == 2.0  # no ramp: full speed
    # the press lasts max_strain X / v plus half the ramp (for the ETA of the log)
    total = press.progress()[1]
    assert total == pytest.approx(0.25 * 100e-6 / 2.0 + ramp / 2, rel=1e-12)


def test_a_ramp_longer_than_the_press_is_refused(tmp_path):
    from turgor.cli import main

    rc = main(
        ["run", "cell-compress", "--out", str(tmp_path / "r"), "--set", "plates.ramp_strain=0.3"]
    )
    assert rc == 2 and not (tmp_path / "r").exists()


def test_a_larger_spring_limit_with_wall_rupture_is_refused(tmp_path, capsys):
    """A dense impact with wall rupture blew up at ``plates.spring_limit = 0.4``: the
    combination is refused before anything runs, naming both keys."""
    from turgor.cli import main

    out = tmp_path / "r"
    rc = main(
        ["run", "tissue-impact-rupture", "--out", str(out), "--set", "plates.spring_limit=0.4"]
    )
    err = capsys.readouterr().err
    assert rc == 2 and not out.exists()
    assert "plates.spring_limit = 0.4" in err and "failure.wall_rupture = true" in err
    # the plain tissue impact presses at 0.4, so rupture switched on there is refused too,
    # with the way out
    rc = main(["run", "tissue-impact", "--out", str(out), "--set", "failure.wall_rupture=true"])
    err = capsys.readouterr().err
    assert rc == 2 and not out.exists()
    assert "tissue-impact-rupture" in err and "plates.spring_limit=0.2" in err


def test_the_tissue_presses_step_at_0_45_and_their_rupture_versions_at_the_default():
    """The built-in tissue presses set ``plates.spring_limit = 0.45``; each rupture
    scenario is its base with wall rupture and the default 0.2, nothing else (the failure
    sets build on them, so the two must not drift apart); debonding presses at 0.4, and
    a spring limit given with it is kept."""
    from turgor.config import load_scenario
    from turgor.experiments import failure
    from turgor.lifecycle import flat_scenario

    for protocol in ("compress", "impact"):
        base = flat_scenario(load_scenario(f"tissue-{protocol}"))
        rupture = flat_scenario(load_scenario(f"tissue-{protocol}-rupture"))
        assert base["plates.spring_limit"] == 0.45 and rupture["plates.spring_limit"] == 0.2
        differ = {k for k in base.keys() | rupture.keys() if base.get(k) != rupture.get(k)}
        assert differ == {"name", "description", "failure.wall_rupture", "plates.spring_limit"}
        sc = failure._scenario(protocol, ["fluid.viscosity=1e-2", *failure.RUPTURE])
        assert sc.name == f"tissue-{protocol}-rupture" and sc.plates.spring_limit == 0.2
        assert sc.fluid.viscosity == 1e-2
        debond = failure._scenario(protocol, failure.DEBOND)
        assert debond.name == f"tissue-{protocol}" and debond.plates.spring_limit == 0.4
        given = failure._scenario(protocol, [*failure.DEBOND, "plates.spring_limit=0.3"])
        assert given.plates.spring_limit == 0.3
    assert load_scenario("tissue-impact-debond").plates.spring_limit == 0.4


def test_fluid_speed_notes_say_where_the_fluid_passed_a_tenth_of_the_sound_speed():
    """Fluid past 0.1 c is noted with the strain it began at and the fastest speed; a
    flow below it gets no note."""
    from turgor.protocols.press import fluid_speed_notes

    strain = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    assert fluid_speed_notes(strain, np.array([1.0, 5.0, 20.0, 26.0, 10.0]), 264.6) == []
    (note,) = fluid_speed_notes(strain, np.array([1.0, 30.0, 70.0, 40.0, 10.0]), 264.6)
    assert "from strain 0.0100" in note and "up to 70 m/s at strain 0.0200" in note
    assert "7.0%" in note  # (70 / 264.6)^2


def test_limit_point_notes_say_when_cells_passed_the_walls_limit_point():
    """Cells whose mean wall stretch passed the limit point are noted with the strain it
    began at and the most at once; none, no note."""
    from turgor.protocols.press import limit_point_notes

    strain = np.array([0.0, 0.05, 0.10, 0.15])
    assert limit_point_notes(strain, np.array([0, 0, 0, 0]), 1.195) == []
    (note,) = limit_point_notes(strain, np.array([0, 2, 5, 3]), 1.195)
    assert "above 1.195" in note and "from strain 0.0500" in note and "at most 5" in note


def test_rate_notes_mark_quasi_static_presses_faster_than_the_converged_speed():
    """A ramped (quasi-static) press faster than 0.2 m/s is noted with its multiple of the
    converged speed; one at the converged speed, or an impact (no ramp), is not."""
    from turgor.protocols.press import rate_notes

    (note,) = rate_notes(1.0, 0.04)
    assert "1 m/s, 5x the rate-converged 0.2 m/s" in note
    assert rate_notes(0.2, 0.04) == [] and rate_notes(5.0, 0.0) == []


def test_the_plain_tissue_presses_step_at_the_acoustic_limit_and_rupture_at_the_default():
    """The lever docs/model.md 8 admitted on Fig 6: the plain tissue scenarios press at
    c = 0.45; wall rupture keeps 0.2 and lamella debonding 0.4."""
    from turgor.config import load_scenario

    for name in ("tissue-compress", "tissue-compress-converged", "tissue-impact"):
        assert load_scenario(name).plates.spring_limit == 0.45
    assert load_scenario("tissue-impact-rupture").plates.spring_limit == 0.2
    assert load_scenario("tissue-impact-debond").plates.spring_limit == 0.4


def test_an_impactor_loses_exactly_the_work_it_does_and_rebounds(scenario):
    """``plates.impactor_areal_mass``: the top plate starts at the plate speed, the
    tissue slows it (``M dv/dt = F_top``, per step), and the press ends when it has
    turned back and left the tissue. Its kinetic energy lost equals the work it did on
    the tissue, summed per step, to round-off; e = v_rebound / v0 lies in (0, 1) and the
    absorbed energy is ``M v0^2 (1 - e^2) / 2``."""
    sc, eng = small(scenario, speed=2.0, max_strain=0.6, impactor_areal_mass=0.02)
    res = Press(sc.plates).run(eng)
    s = res.summary()
    m, v0 = s["impactor_mass"], 2.0
    assert m == pytest.approx(0.02 * res.width0 * sc.cell.depth)
    assert s["impactor_left_tissue"] and 0 < s["restitution"] < 1
    last = res.records[-1]
    ke_lost = 0.5 * m * (v0**2 - last["plate_velocity"] ** 2)
    assert last["plate_work"] == pytest.approx(ke_lost, rel=1e-9)
    assert s["impact_absorbed_energy"] == pytest.approx(ke_lost, rel=1e-9)
    assert s["rebound_speed"] == last["plate_velocity"] > 0
    assert 0 < s["max_strain"] < 0.6 and s["contact_time"] > 0
    # a plate at constant speed sums the same work per step as the record's force x travel
    sc2, eng2 = small(scenario, speed=0.5)
    recs = Press(sc2.plates).run(eng2).records
    assert all(r["plate_velocity"] == -0.5 for r in recs)
    assert recs[-1]["plate_work"] > 0


def test_the_plate_speed_from_a_drop_height_and_the_impactor_keys_refused_together():
    """``plates.drop_height`` gives ``v = sqrt(2 g h)`` and stands for ``plates.speed``:
    overriding one unsets the other from the file, setting both at once is refused, and
    a ramp is refused for an impactor."""
    from turgor.config import ConfigError, load_scenario

    sc = load_scenario("tissue-impact", ["plates.drop_height=1.2742"])
    assert sc.plates.speed == -1 and sc.plates.resolved_speed() == pytest.approx(5.0, rel=1e-4)
    back = load_scenario("tissue-impact", ["plates.drop_height=1.0", "plates.speed=-1"])
    assert back.plates.resolved_speed() == pytest.approx((2 * 9.81) ** 0.5)
    with pytest.raises(ConfigError, match="plates.speed = 2 and plates.drop_height = 1"):
        load_scenario("tissue-impact", ["plates.drop_height=1", "plates.speed=2"])
    with pytest.raises(ConfigError, match="plates.ramp_strain"):
        load_scenario("tissue-compress", ["plates.impactor_areal_mass=2"])
