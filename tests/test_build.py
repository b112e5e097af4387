"""Builders: counts, masses and the initial gap between fluid and wall."""

import numpy as np
import pytest

from turgor import construct
from turgor.build import build_cell_grid, polygon_area
from turgor.config import load_scenario
from turgor.model import FLUID, WALL


@pytest.mark.parametrize("shape,size", [("square", 100e-6), ("circle", 112.8e-6)])
def test_single_cell_layout(scenario, shape, size):
    sc = scenario(cell={"shape": shape, "size": size})
    model, state = construct.build(sc)
    t = model.topology
    wall, fluid = t.particle_kind == WALL, t.particle_kind == FLUID
    assert wall.sum() == 100
    assert abs(fluid.sum() - 500) <= 20
    # wall holds 10 % of the mass (docs/model.md 1)
    assert state.mass[wall].sum() / state.mass.sum() == pytest.approx(0.1, rel=1e-12)
    # fluid holds the cell's volume at rho0
    area = polygon_area(state.pos[wall])
    assert state.mass[fluid].sum() == pytest.approx(1000 * area * 100e-6, rel=0.02)
    # every fluid particle starts at least r0 = 3.5 um from every wall particle
    d = np.hypot(*(state.pos[fluid][:, None] - state.pos[wall][None]).T)
    assert d.min() >= 3.5e-6 * (1 - 1e-9)
    # ring: consecutive, closed
    assert np.all(t.ring_next[t.ring_prev[wall]] == np.flatnonzero(wall))
    assert state.rho_star[fluid] == pytest.approx(1000 * 100e-6)


def test_square_wall_spacing_is_4um(scenario):
    model, _ = construct.build(scenario())
    assert np.allclose(model.topology.bond_l0, 4e-6)
    assert model.wall_mass == pytest.approx(1.1e-12, rel=0.05)  # docs/model.md 1


def test_grid_keeps_cells_apart(scenario):
    model, state = build_cell_grid(scenario(), 3, 2, gap=2e-6)
    assert model.n_cells == 6
    assert model.n_particles == 6 * 584
    cells = model.topology.particle_cell
    assert np.all(np.bincount(cells) == 584)
    assert model.n_bonds == 600


def test_perturbation_moves_only_the_fluid_within_its_amplitude_by_seed():
    """``engine.perturbation``: each fluid coordinate moves by at most the amplitude, the
    walls not at all; the same seed gives the same start, another seed another, and 0
    the unperturbed build."""
    base = construct.build(load_scenario("cell-inflate"))
    fluid = base[0].topology.particle_kind == FLUID

    def pos(*sets):
        return construct.build(load_scenario("cell-inflate", list(sets)))[1].pos

    a = pos("engine.perturbation=1e-9", "seed=1")
    d = np.abs(a - base[1].pos)
    assert d[~fluid].max() == 0.0
    assert 0.9e-9 < d[fluid].max() <= 1e-9
    assert np.array_equal(a, pos("engine.perturbation=1e-9", "seed=1"))
    assert not np.array_equal(a, pos("engine.perturbation=1e-9", "seed=2"))
    assert np.array_equal(base[1].pos, pos("engine.perturbation=0", "seed=3"))


def test_every_scenario_is_built_by_one_path_layout_then_assembly():
    """construct.build is layout, assembly and glue for every built-in scenario with
    cells: one particle block per laid-out cell (its wall, then its sap), the shell's
    triangles only in 3D, lamella bonds only where the layout glues, each bond joining
    wall particles of two different cells."""
    from turgor.config import builtin_scenarios, load_scenario
    from turgor.model import FLUID, WALL

    for name in builtin_scenarios():
        sc = load_scenario(name)
        if sc.protocol == "cavity":
            continue
        lay = construct.layout(sc)
        model, state = construct.build(sc)
        t = model.topology
        assert model.n_cells == len(lay.walls) == len(lay.fluids), name
        for c, (w, f) in enumerate(zip(lay.walls, lay.fluids, strict=True)):
            assert np.sum((t.particle_cell == c) & (t.particle_kind == WALL)) == len(w), name
            assert np.sum((t.particle_cell == c) & (t.particle_kind == FLUID)) == len(f), name
        assert (lay.shells is not None) == (sc.cell.shape == "sphere") == (len(t.tri_nodes) > 0)
        assert (lay.glue is not None) == (sc.system == "tissue") == (len(t.lamella_a) > 0), name
        a, b = t.lamella_a, t.lamella_b
        assert np.all(t.particle_kind[a] == WALL) and np.all(t.particle_kind[b] == WALL)
        assert np.all(t.particle_cell[a] != t.particle_cell[b]), name
        assert state.pos.shape == (len(t.particle_kind), 3 if lay.shells else 2), name
