"""Tissues: the brick pattern, the lamella pairing, the lamella law in the engine, and
the void-fraction measure."""

import numpy as np
import pytest

from turgor import construct
from turgor.config import ConfigError, scenario_from_dict
from turgor.engine import Engine
from turgor.geometry import clip_to_convex, convex_hull, polygon_area
from turgor.observe import lamella_forces, void_fraction
from turgor.physics.lamella import lamella_energy, lamella_tension
from turgor.plausibility import check_plausible
from turgor.tissue import brick_centres

SMALL_CELLS = {"size": 40e-6, "wall_particles": 40, "fluid_particles": 49}


def tissue(structure="dense", rows=2, columns=3, seed=0, **extra):
    raw = {
        "system": "tissue",
        "seed": seed,
        "cell": dict(SMALL_CELLS),
        "tissue": {"rows": rows, "columns": columns, "structure": structure},
    }
    for k, v in extra.items():
        raw.setdefault(k, {}).update(v)
    return scenario_from_dict(raw)


def test_same_seed_same_tissue_other_seed_other_tissue():
    a1, s1 = construct.build(tissue(seed=4))
    a2, s2 = construct.build(tissue(seed=4))
    b, sb = construct.build(tissue(seed=5))
    assert np.array_equal(s1.pos, s2.pos)
    assert np.array_equal(a1.topology.lamella_a, a2.topology.lamella_a)
    assert not np.array_equal(s1.pos, sb.pos)
    jitter = np.abs(
        brick_centres(tissue(seed=4)) - brick_centres(tissue(seed=4, tissue={"jitter": 0.0}))
    )
    assert 0 < jitter.max() <= 0.2e-6


def test_brick_pattern_rows_are_offset_by_half_a_pitch():
    sc = tissue(tissue={"jitter": 0.0})
    c = brick_centres(sc).reshape(2, 3, 2)
    pitch = 40e-6 + 2e-6
    assert np.allclose(np.diff(c[0, :, 0]), pitch)
    assert np.allclose(c[1, :, 0] - c[0, :, 0], pitch / 2)
    assert np.allclose(c[1, :, 1] - c[0, :, 1], pitch)


def test_lamella_pairs_are_one_to_one_between_neighbouring_cells():
    model, state = construct.build(tissue())
    t = model.topology
    ends = np.concatenate([t.lamella_a, t.lamella_b])
    assert len(np.unique(ends)) == len(ends)  # one bond per wall particle at most
    assert np.all(t.particle_kind[ends] == 1)
    assert np.all(t.particle_cell[t.lamella_a] != t.particle_cell[t.lamella_b])
    assert np.all(t.particle_lamella[t.lamella_a] == np.arange(model.n_lamella))
    assert np.all(t.particle_lamella[t.lamella_b] == np.arange(model.n_lamella))
    assert np.allclose(lamella_forces(model, state), 0.0)  # rest length = built length
    # dense: 2 um gap, every facing particle of a shared face bonded
    assert t.lamella_d0.min() >= 2e-6 - 2 * 0.2e-6 - 1e-12
    assert t.lamella_d0.max() <= np.hypot(2e-6, 2e-6) + 1e-6
    # within a row, a shared face holds 11 wall particles (40 um at 4 um, both corners);
    # the 9 between the corners are always bonded (a corner may fall outside the
    # jittered overlap of the two faces)
    cells = np.sort(
        np.column_stack([t.particle_cell[t.lamella_a], t.particle_cell[t.lamella_b]]), 1
    )
    assert 9 <= np.sum((cells[:, 0] == 0) & (cells[:, 1] == 1)) <= 11


def test_sparse_tissue_bonds_only_the_central_part_of_each_face():
    dense, _ = construct.build(tissue("dense"))
    sparse, state = construct.build(tissue("sparse"))
    t = sparse.topology
    assert 0 < sparse.n_lamella < 0.4 * dense.n_lamella
    assert t.lamella_d0.min() >= 15e-6 - 0.4e-6 - 1e-12
    # bonded particles sit in the middle 30 % of their face: within 6 um of its centre
    centres = brick_centres(tissue("sparse"))
    for i in t.lamella_a:
        c = centres[t.particle_cell[i]]
        off = state.pos[i] - c
        along = off[1] if abs(off[0]) > abs(off[1]) else off[0]
        assert abs(along) <= 0.15 * 40e-6 + 1e-9


def test_lamella_law_and_energy():
    assert lamella_tension(3e-6, 2e-6, 500.0) == pytest.approx(500.0 * 1e-6)
    assert lamella_tension(1e-6, 2e-6, 500.0) < 0  # compressed pushes apart
    h = 1e-12
    for d in (1.5e-6, 2e-6, 2.7e-6):
        de = (lamella_energy(d + h, 2e-6, 500.0) - lamella_energy(d - h, 2e-6, 500.0)) / (2 * h)
        assert lamella_tension(d, 2e-6, 500.0) == pytest.approx(de, rel=1e-6, abs=1e-12)


def test_engine_lamella_force_is_the_law_and_excludes_the_pair_from_repulsion():
    """Two walls 2 um apart, glued: pulling one cell away by 0.5 um makes every lamella
    bond pull with k x 0.5 um along the bond; the glued pairs get no LJ push even when
    pressed inside the cross-cell contact radius."""
    sc = tissue(rows=1, columns=2, tissue={"jitter": 0.0}, fluid={"conductivity": 0.0})
    model, state = construct.build(sc)
    t = model.topology
    right = t.particle_cell == 1
    eng = Engine(model, state)
    f0 = eng.work.force.copy()
    state.pos[right, 0] += 0.5e-6
    eng.rebuild()
    df = eng.work.force - f0
    a = t.lamella_a
    d = state.pos[a] - state.pos[t.lamella_b]
    u = d / np.linalg.norm(d, axis=1)[:, None]
    expect = -500.0 * (np.linalg.norm(d, axis=1) - t.lamella_d0)[:, None] * u
    # the ring bonds of the moved cell did not change (rigid shift), so the change of
    # force on a glued particle is its lamella force
    assert np.allclose(df[a], expect, rtol=1e-6, atol=1e-12)
    # press the glued walls to 0.5 um apart (inside r0_cross_cell = 1.5 um)
    state.pos[right, 0] -= 2.0e-6
    eng.rebuild()
    d = np.linalg.norm(state.pos[a] - state.pos[t.lamella_b], axis=1)
    on_a = eng.work.force[a] - f0[a]
    push = 500.0 * (t.lamella_d0 - d)  # lamella alone: compression pushes apart
    assert np.allclose(np.abs(on_a[:, 0])[d < 1.4e-6], push[d < 1.4e-6], rtol=1e-6)


def test_void_fraction_of_a_known_layout():
    """Squares of side a on a grid of pitch p: the hull of the centroids is the grid of
    centres, covered by the cells except the gaps: void = 1 - (a/p)^2 in the interior."""
    hull = convex_hull(np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1], [1, 0.5]]))
    assert polygon_area(hull) == pytest.approx(4.0)
    sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
    assert polygon_area(clip_to_convex(sq, hull)) == pytest.approx(1.0)
    sc = tissue(rows=3, columns=3, tissue={"jitter": 0.0})
    model, state = construct.build(sc)
    vf = void_fraction(model, state)
    assert 0.0 < vf < 0.2
    # the same cells with no gap at all leave (almost) nothing void
    sc0 = tissue(rows=3, columns=3, tissue={"jitter": 0.0, "gap": 0.0, "bonded_fraction": 0.0})
    m0, s0 = construct.build(sc0)
    assert void_fraction(m0, s0) < vf
    assert void_fraction(m0, s0) == pytest.approx(0.0, abs=0.01)


def test_tissue_plausibility():
    with pytest.raises(ConfigError, match="cell.shape"):
        check_plausible(tissue(cell={"shape": "circle"}))
    with pytest.raises(ConfigError, match="tissue.jitter"):
        check_plausible(tissue(tissue={"jitter": 0.5e-6}))
    check_plausible(tissue())


def test_small_tissue_inflates_and_records_lamella_forces(tmp_path):
    import json

    from turgor.run import run_scenario

    sc = tissue(rows=2, columns=2)
    flaccid = void_fraction(*construct.build(sc))
    s = run_scenario(sc, tmp_path / "run", progress=False)
    assert s["status"] == "completed" and s["leaked_fluid_particles"] == 0
    assert s["n_cells"] == 4 and s["lamella_bonds"] == s["n_lamella"] > 0
    assert 0 <= s["void_fraction"] < flaccid  # the cells round up into the gaps
    data = np.load(tmp_path / "run" / "turgid_state.npz")
    assert data["lamella_f_eq"].shape == (s["n_lamella"],)
    for fig in ("lamella_feq.png", "tissue_initial.png", "tissue_turgid.png"):
        assert (tmp_path / "run" / fig).exists(), fig
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["n_lamella"] > 0


def test_structure_and_size_shape_the_turgid_state_and_its_cache_name():
    from turgor.turgid import cache_path, shaping_keys

    base = {"system": "tissue", "tissue": {"rows": 2, "columns": 2}}
    dense = scenario_from_dict(base)
    sparse = scenario_from_dict(
        {**base, "tissue": {"rows": 2, "columns": 2, "structure": "sparse"}}
    )
    cell = scenario_from_dict({})
    assert shaping_keys(dense)["tissue.structure"] == "dense"
    assert shaping_keys(sparse)["tissue.structure"] == "sparse"
    assert shaping_keys(cell)["system"] == "cell"
    assert len({cache_path(dense), cache_path(sparse), cache_path(cell)}) == 3


@pytest.mark.slow
def test_a_tissue_at_200_kpa_wall_load_sits_near_the_walls_limit_point(tmp_path):
    """Why the tissue scenarios inflate to 150 kPa, not MODEL.md's 200 (docs/model.md 6):
    on 3 x 4 cells both settle, but the walls stretch 4x faster per kPa between 150 and
    200 kPa than up to 150 (the bi-phasic wall's limit point is near); 60 cells at
    200 kPa never settled."""
    from turgor.config import load_scenario
    from turgor.run import run_scenario

    stretch = {}
    for p in (150e3, 200e3):
        sc = load_scenario(
            "tissue-inflate",
            [
                "tissue.rows=3",
                "tissue.columns=4",
                f"inflation.turgor={p}",
                "inflation.window=10e-6",
                "inflation.max_time=300e-6",
                "inflation.cache=false",
            ],
        )
        s = run_scenario(sc, tmp_path / f"p{p:.0f}", progress=False)
        assert s["inflation"] == "converged" and s["leaked_fluid_particles"] == 0
        stretch[p] = s["turgid_mean_stretch"]
    low = (stretch[150e3] - 1.0) / 150e3
    high = (stretch[200e3] - stretch[150e3]) / 50e3
    assert high > 3.0 * low, stretch


def test_a_larger_tissue_may_take_longer_to_inflate():
    """inflation.max_time was set on 6 x 10 cells; 12 x 20 took 149 us against 116, so a
    tissue gets it times the larger of rows/6 and columns/10 (never less)."""
    from turgor.config import load_scenario
    from turgor.run import size_factor

    assert size_factor(load_scenario("tissue-inflate")) == 1.0
    big = load_scenario("tissue-inflate", ["tissue.rows=12", "tissue.columns=20"])
    assert size_factor(big) == 2.0
    assert size_factor(load_scenario("tissue-inflate", ["tissue.rows=3", "tissue.columns=4"])) == 1
    assert (
        size_factor(load_scenario("tissue-inflate", ["tissue.rows=6", "tissue.columns=25"])) == 2.5
    )
    assert size_factor(load_scenario("cell-inflate")) == 1.0
