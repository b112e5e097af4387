"""Irregular parenchyma (parenchyma.py, tissue.layout = "voronoi") and the void fraction
inside an irregular tissue's outline."""

import numpy as np
import pytest

from turgor import parenchyma as pc
from turgor.config import ConfigError, load_scenario
from turgor.geometry import polygon_area

BOX = (0.0, 1.02e-3, 0.0, 0.612e-3)


def test_a_power_diagram_partitions_its_box_and_knows_its_neighbours():
    """Random seeds and weights: the cells tile the box (areas sum to it), each edge
    labelled with the cell across it names a cell whose own edge faces back."""
    rng = np.random.default_rng(3)
    seeds = np.column_stack([rng.uniform(0, BOX[1], 30), rng.uniform(0, BOX[3], 30)])
    weights = rng.uniform(-1e-9, 1e-9, 30)
    cells = pc.power_cells(seeds, weights, BOX)
    total = sum(polygon_area(p) for p, _ in cells if len(p) >= 3)
    assert total == pytest.approx(BOX[1] * BOX[3], rel=1e-9)
    d = pc.Diagram(cells, seeds, weights)
    for i, near in enumerate(d.neighbours()):
        for j in near:
            a, b = d.shared_edge(i, j), d.shared_edge(j, i)
            assert b is not None and np.allclose(sorted(map(tuple, a)), sorted(map(tuple, b)))


@pytest.mark.parametrize("cv", [0.0, 0.25, 0.5])
def test_the_laguerre_tissue_reaches_the_asked_area_cv_from_its_seed(cv):
    """The areas' CV within 0.05 of the asked one; the same seed gives bitwise the same
    cells, another seed other cells."""
    d = pc.laguerre(60, BOX, cv, 20, seed=1)
    a = d.areas()
    assert a.std() / a.mean() == pytest.approx(cv, abs=0.05)
    again = pc.laguerre(60, BOX, cv, 20, seed=1)
    assert all(np.array_equal(x, y) for (x, _), (y, _) in zip(d.cells, again.cells, strict=True))
    other = pc.laguerre(60, BOX, cv, 20, seed=2)
    assert not np.array_equal(d.seeds, other.seeds)


def test_shrink_resample_and_lattice_on_a_square():
    """A 100 um square shrunk by 1 um is 98 um across; its ring resampled at 4 um has 98
    points 4 um apart; its lattice keeps 3.5 um inside every edge."""
    sq = np.array([(0, 0), (100e-6, 0), (100e-6, 100e-6), (0, 100e-6)], dtype=float)
    assert polygon_area(pc.shrink(sq, 1e-6)) == pytest.approx((98e-6) ** 2, rel=1e-9)
    ring = pc.resample(pc.shrink(sq, 1e-6), 4e-6)
    assert len(ring) == 98
    gaps = np.hypot(*(np.roll(ring, -1, 0) - ring).T)
    assert gaps.max() == pytest.approx(4e-6, rel=1e-9)
    pts = pc.lattice_inside(sq, 3.8e-6, 3.5e-6)
    assert pts.min() >= 3.5e-6 - 1e-12 and pts.max() <= 96.5e-6 + 1e-12


def test_the_voronoi_tissue_as_built():
    """60 cells with the asked area spread, the brick tissue's particle masses and wall
    spacing, every lamella bond between two cells that share a face and about a gap long;
    reproducible from the seed."""
    from turgor import construct
    from turgor.build import particle_masses
    from turgor.tissue import spacings

    sc = load_scenario("tissue-inflate", ["tissue.layout=voronoi"])
    model, state = construct.build(sc)
    t = model.topology
    area = np.array([polygon_area(state.pos[t.bond_a[t.bond_cell == c]]) for c in range(60)])
    assert model.n_cells == 60 and area.std() / area.mean() == pytest.approx(0.25, abs=0.05)
    assert (model.fluid_mass, model.wall_mass) == particle_masses(sc)
    assert t.bond_l0.max() == pytest.approx(spacings(sc)[0], rel=0.05)
    d = np.hypot(*(state.pos[t.lamella_a] - state.pos[t.lamella_b]).T)
    assert model.n_lamella > 1000 and d.max() < 2e-6 + spacings(sc)[0]
    assert np.all(t.particle_cell[t.lamella_a] != t.particle_cell[t.lamella_b])
    _, again = construct.build(sc)
    assert np.array_equal(state.pos, again.pos)
    brick, _ = construct.build(load_scenario("tissue-inflate"))
    assert brick.n_cells == 60 and brick.n_lamella == 2531  # the brick tissue unchanged


def test_a_cell_too_small_for_the_resolution_is_named():
    """A wide spread at a coarse resolution leaves a cell too small: refused, naming it
    and what to change."""
    from turgor import construct

    sc = load_scenario(
        "tissue-inflate",
        ["tissue.layout=voronoi", "tissue.size_cv=0.6", "cell.fluid_particles=49", "seed=4"],
    )
    with pytest.raises(ConfigError, match=r"cell \d+ is too small for the wall's resolution"):
        construct.build(sc)


def test_the_void_fraction_inside_the_outline_of_four_squares():
    """A 2 x 2 grid of 100 um squares 10 um apart: the outline closes the gaps, so the
    void is the gaps' share of the 210 um square, 1 - 4 (100/210)^2 = 0.0930."""
    from turgor.build import build_cell_grid
    from turgor.config import scenario_from_dict
    from turgor.observe import outline_void_fraction

    sc = scenario_from_dict({"cell": {"wall_particles": 100, "fluid_particles": 100}})
    model, state = build_cell_grid(sc, 2, 2, 10e-6)
    v = outline_void_fraction(model, state, 50e-6)
    assert v == pytest.approx(1 - 4 * (100 / 210) ** 2, abs=0.003)


def test_a_small_voronoi_tissue_inflates_to_turgor(tmp_path):
    """The reduced 2 x 3 problem as a voronoi tissue: inflated without a leak, with
    cells_built.csv written before the first step and the built cells' area CV and the
    outline's void fraction in the summary."""
    import csv
    import json

    from turgor.paper import QUICK_TISSUE
    from turgor.run import run_scenario

    sc = load_scenario("tissue-inflate", [*QUICK_TISSUE, "tissue.layout=voronoi"])
    s = run_scenario(sc, tmp_path / "v", progress=False)
    assert s["status"] == "completed" and s["leaked_fluid_particles"] == 0
    assert s["cell_area_cv"] == pytest.approx(0.25, abs=0.08)  # 6 cells: within its spread
    assert 0 <= s["void_fraction"] < 0.05
    rows = list(csv.DictReader((tmp_path / "v" / "cells_built.csv").open()))
    assert len(rows) == 6 and all(int(r["neighbours"]) >= 1 for r in rows)
    assert json.loads((tmp_path / "v" / "summary.json").read_text())["units"]["cell_area_cv"] == ""


def test_junctions_from_the_adjacency_graph_are_the_brick_tissues_own():
    """On the brick tissues the adjacency graph's triangles give the same 90 junctions
    as the centroids' Delaunay triangles (so brick results do not change); on an
    irregular one they are what the damage measures use."""
    from turgor import construct
    from turgor.damage import adjacent_triples, junction_points

    for structure in ("dense", "sparse"):
        model, state = construct.build(
            load_scenario("tissue-inflate", [f"tissue.structure={structure}"])
        )
        a = junction_points(model, state.pos)
        b = junction_points(model, state.pos, by_adjacency=True)
        assert len(a) == len(b) == 90
        assert np.allclose(np.sort(a, axis=0), np.sort(b, axis=0))
    model, _ = construct.build(load_scenario("tissue-inflate", ["tissue.layout=voronoi"]))
    assert len(adjacent_triples(model)) > 60
