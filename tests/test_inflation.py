"""Inflation to turgor: Laplace's law on a circular cell, and containment."""

import math

import numpy as np
import pytest

from turgor.build import build_single_cell
from turgor.engine import Engine
from turgor.observe import cell_table, laplace_error, leaked_fluid
from turgor.protocols import Inflate


@pytest.fixture(scope="module")
def inflated_circle():
    from turgor.config import scenario_from_dict

    sc = scenario_from_dict({"cell": {"shape": "circle", "size": 112.8e-6}})
    model, state = build_single_cell(sc)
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
    assert cells["pressure"][0] == pytest.approx(200e3, rel=0.02)
    assert eng.model.params.lp == sc.fluid.conductivity  # physical L_p restored
    # prototype (docs/model.md 6): turgid stretch 1.068 for a circle
    stretch = result.turgid_lengths / eng.model.topology.bond_l0
    assert 1.05 < stretch.mean() < 1.10


def test_laplace_law_against_wall_load(inflated_circle):
    """Mean bond tension = P R h within 5 %, with P the load the fluid puts on the wall
    (contact force per wall area) and R the ring's circumradius."""
    sc, _, _, cells, _ = inflated_circle
    err = laplace_error(cells, sc.cell.wall_particles, "wall_pressure")[0]
    assert abs(err) < 0.05


def test_wall_load_and_particle_pressure_differ_by_the_documented_boundary_effect(
    inflated_circle,
):
    """The particles' mean EOS pressure is not the load on the wall: the fluid layer
    within 2s of the wall is over-pressured (kernel truncation at the LJ wall; see
    docs/validation.md). Pinned here so that a change to it is seen, not missed."""
    sc, _, _, cells, _ = inflated_circle
    err = laplace_error(cells, sc.cell.wall_particles, "pressure")[0]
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
