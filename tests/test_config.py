"""Scenario validation: every bad value is rejected at the boundary, naming the key."""

import math

import pytest

from turgor.config import (
    ConfigError,
    Scenario,
    apply_overrides,
    dump_scenario,
    load_scenario,
    scenario_from_dict,
)


def test_defaults_are_table1():
    sc = Scenario()
    assert sc.cell.size == 100e-6 and sc.cell.wall_particles == 100
    assert sc.wall.youngs_modulus == 2400e6 and sc.wall.thickness == 126e-9
    assert (sc.wall.A, sc.wall.B, sc.wall.beta) == (15.0, 0.9, 0.5)
    assert sc.fluid.compression_modulus == 10e6 and sc.fluid.resolved_viscosity() == 1e-3
    assert sc.inflation.turgor == 200e3


@pytest.mark.parametrize(
    "raw,key",
    [
        ({"fluid": {"viscosity": -2.0}}, "fluid.viscosity"),
        ({"fluid": {"viscosity": -0.5}}, "fluid.viscosity"),
        ({"cell": {"fluid_particles": 0}}, "cell.fluid_particles"),
        ({"cell": {"wall_particles": 12.5}}, "cell.wall_particles"),
        ({"cell": {"shape": "hexagon"}}, "cell.shape"),
        ({"cell": {"size": math.nan}}, "cell.size"),
        ({"cell": {"size": "big"}}, "cell.size"),
        ({"wall": {"B": 1.0}}, "wall.B"),
        ({"wall": {"beta": 2}}, "wall.beta"),
        ({"wall": {"stiffness": 3}}, "wall.stiffness"),
        ({"fluid": {"density": math.inf}}, "fluid.density"),
        ({"engine": {"depth_closure": "yes"}}, "engine.depth_closure"),
        ({"inflation": {"tolerance": 1.5}}, "inflation.tolerance"),
        ({"plate": {"speed": 5}}, "plate"),
        ({"plates": {"max_strain": 1.0}}, "plates.max_strain"),
        ({"plates": {"speed": 0}}, "plates.speed"),
        ({"protocol": "smash"}, "protocol"),
        ({"seed": "x"}, "seed"),
        ({"cell": 5}, "cell"),
    ],
)
def test_rejected_with_key_value_and_rule(raw, key):
    with pytest.raises(ConfigError) as exc:
        scenario_from_dict(raw)
    msg = str(exc.value)
    assert key in msg
    assert "must" in msg or "unknown" in msg or "table" in msg


def test_message_names_value_and_range():
    with pytest.raises(
        ConfigError,
        match=r"fluid\.viscosity = -0\.5: must be a finite number >= 0 \(Pa s\), or -1 for unset",
    ):
        scenario_from_dict({"fluid": {"viscosity": -0.5}})


@pytest.mark.parametrize(
    "key, value, marker",
    [
        ("fluid.viscosity", -2.0, "-1"),
        ("fluid.temperature", -5.0, "-300"),
        ("plates.speed", -3.0, "-1"),
        ("plates.drop_height", -0.5, "-1"),
        ("tissue.gap", -0.5, "-1"),
        ("tissue.bonded_fraction", -0.2, "-1"),
        ("wall.damping_ratio", -2.0, "-1"),
        ("inflation.damping_ratio", -0.5, "-1"),
    ],
)
def test_a_refused_value_of_a_key_with_an_unset_marker_names_the_marker(key, value, marker):
    """The message says which value leaves the key unset (not a bare ">= -1")."""
    section, name = key.split(".")
    with pytest.raises(ConfigError, match=rf"{key} = {value}: .*, or {marker} for unset$"):
        scenario_from_dict({section: {name: value}})
    partner = {"plates.speed": {"drop_height": 0.1}, "plates.drop_height": {"speed": 1.0}}
    raw = {"plates": partner.get(key, {})}
    raw.setdefault(section, {})[name] = float(marker)
    unset = scenario_from_dict(raw)
    assert getattr(getattr(unset, section), name) == float(marker)


def test_integers_are_accepted_for_floats_and_integral_floats_for_ints():
    sc = scenario_from_dict({"fluid": {"density": 1000}, "cell": {"wall_particles": 80.0}})
    assert isinstance(sc.fluid.density, float) and sc.cell.wall_particles == 80


def test_dump_then_load_round_trips(tmp_path):
    sc = load_scenario("circle-inflate", ["fluid.viscosity=0.1", "seed=3"])
    path = tmp_path / "s.toml"
    path.write_text(dump_scenario(sc))
    assert load_scenario(str(path)) == sc


def test_overrides_parse_toml_values_and_bare_strings():
    raw = apply_overrides(
        {}, ["cell.shape=circle", "cell.size=50e-6", "engine.depth_closure=false"]
    )
    assert raw == {"cell": {"shape": "circle", "size": 50e-6}, "engine": {"depth_closure": False}}
    with pytest.raises(ConfigError, match="section.key=value"):
        apply_overrides({}, ["novalue"])
    with pytest.raises(ConfigError, match="section.key"):
        apply_overrides({}, ["a.b.c=1"])


def test_unknown_scenario_lists_the_builtin_ones():
    with pytest.raises(ConfigError, match="cell-inflate"):
        load_scenario("no-such-scenario")


def test_docs_list_every_key():
    from pathlib import Path

    from turgor.config import reference_markdown

    doc = (Path(__file__).parents[1] / "docs" / "config.md").read_text()
    assert doc == reference_markdown(), "run: python -m turgor.config > docs/config.md"


def test_strings_with_units_are_converted_to_si():
    sc = scenario_from_dict(
        {
            "cell": {"size": "100 um"},
            "plates": {"speed": "5 m/s"},
            "fluid": {"viscosity": "1 mPa s", "density": "1 g/cm^3"},
        }
    )
    assert sc.cell.size == 1e-4 and sc.plates.speed == 5.0
    assert sc.fluid.viscosity == 1e-3 and sc.fluid.density == 1000.0
    with pytest.raises(ConfigError, match=r"cell\.size = '5 m/s': must be a number or a quan"):
        scenario_from_dict({"cell": {"size": "5 m/s"}})
    with pytest.raises(
        ConfigError, match=r"fluid\.viscosity = '-1 mPa s' \(= -0\.001 Pa s\): must be a finite"
    ):
        scenario_from_dict({"fluid": {"viscosity": "-1 mPa s"}})
    with pytest.raises(ConfigError, match="cavity.duration"):
        scenario_from_dict({"cavity": {"duration": "3 s"}})


def test_water_viscosity_follows_the_reference_data_within_the_laws_accuracy():
    """Vogel's equation against liquid water's reference viscosities (IAPWS, 0.1 MPa:
    1.7914, 1.3060, 1.0016, 0.6527, 0.3544 mPa s at 0, 10, 20, 40, 80 deg C), within the
    2.5 % the fit is quoted to; about 1.0 mPa s at 20 deg C and 1.7 at 1 deg C."""
    from turgor.physics.fluid import water_viscosity

    for c, mu in (
        (0, 1.7914e-3),
        (10, 1.3060e-3),
        (20, 1.0016e-3),
        (40, 0.6527e-3),
        (80, 0.3544e-3),
    ):
        assert water_viscosity(c) == pytest.approx(mu, rel=0.025), c
    assert water_viscosity(20.0) == pytest.approx(1.0e-3, rel=0.005)
    assert water_viscosity(1.0) == pytest.approx(1.7e-3, rel=0.005)


def test_the_sap_viscosity_from_its_temperature_and_the_unset_markers():
    """``fluid.temperature`` gives the viscosity (times ``fluid.viscosity_factor``);
    neither set, mu0; both set, or the factor without a temperature, refused naming the
    keys; the written scenario loads back as it is; neither key shapes the turgid state."""
    from turgor.config import dump_scenario, load_scenario
    from turgor.physics.fluid import water_viscosity
    from turgor.turgid import shaping_keys

    cold = load_scenario("tissue-impact", ["fluid.temperature=1", "fluid.viscosity_factor=2"])
    assert cold.fluid.resolved_viscosity() == pytest.approx(2 * water_viscosity(1.0))
    assert load_scenario("tissue-impact").fluid.resolved_viscosity() == 1e-3
    assert load_scenario("tissue-impact", ["fluid.viscosity=0.1"]).fluid.resolved_viscosity() == 0.1
    import tomllib

    assert scenario_from_dict(tomllib.loads(dump_scenario(cold))) == cold
    assert shaping_keys(cold) == shaping_keys(load_scenario("tissue-impact"))
    for sets, names in (
        (["fluid.temperature=1", "fluid.viscosity=1e-3"], ("fluid.viscosity", "fluid.temperature")),
        (["fluid.viscosity_factor=2"], ("fluid.viscosity_factor", "fluid.temperature")),
        (["fluid.temperature=-5"], ("fluid.temperature = -5", "<= 100", "-300 for unset")),
        (["fluid.temperature=120"], ("fluid.temperature",)),
    ):
        with pytest.raises(ConfigError) as exc:
            load_scenario("tissue-impact", sets)
        assert all(n in str(exc.value) for n in names), str(exc.value)
