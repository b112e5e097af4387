"""The Verlet list equals a brute-force scan, on random and on lattice configurations;
its fluid half and the reverse of it hold every fluid pair exactly once each way."""

import numpy as np
import pytest

from turgor.engine.neighbours import brute_force_pairs, build_neighbour_list


def entries(nl, kind) -> set[tuple[int, int]]:
    """The list's entries (i, j), each particle's fluid segment first, then its wall
    one, both ascending (checked)."""
    pairs = set()
    for i in range(len(kind)):
        seg = nl.idx[nl.start[i] : nl.start[i + 1]]
        n_fluid = nl.split[i] - nl.start[i]
        assert np.all(kind[seg[:n_fluid]] == 0) and np.all(kind[seg[n_fluid:]] == 1)
        assert np.all(np.diff(seg[:n_fluid]) > 0) and np.all(np.diff(seg[n_fluid:]) > 0)
        pairs |= {(i, int(j)) for j in seg}
    return pairs


def listed_pairs(pos, kind, cell, cut_ff, cut_w, skin, cut_wf=None):
    cut_wf = cut_w if cut_wf is None else cut_wf
    return entries(build_neighbour_list(pos, kind, cell, cut_ff, cut_w, cut_wf, skin), kind)


def mixed(pos, rng, n_cells=3):
    kind = rng.integers(0, 2, len(pos)).astype(np.int8)
    cell = rng.integers(0, n_cells, len(pos)).astype(np.int32)
    return kind, cell


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("skin", [0.0, 1e-6])
def test_random_configuration(seed, skin):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 80e-6, (700, 2))
    kind, cell = mixed(pos, rng)
    got = listed_pairs(pos, kind, cell, 10e-6, 3.5e-6, skin)
    assert got == brute_force_pairs(pos, kind, cell, 10e-6 + skin, 3.5e-6 + skin)


@pytest.mark.parametrize("seed", [0, 1])
def test_wall_fluid_pairs_reach_further_than_wall_pairs_when_asked(seed):
    """With a midpoint guard acting, wall-fluid entries reach ``cut_wf`` (here 7 um)
    while wall-wall entries keep ``cut_w``."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 80e-6, (700, 2))
    kind, cell = mixed(pos, rng)
    got = listed_pairs(pos, kind, cell, 10e-6, 3.5e-6, 0.5e-6, cut_wf=7e-6)
    want = brute_force_pairs(pos, kind, cell, 10.5e-6, 4e-6, 7.5e-6)
    assert got == want
    assert want != brute_force_pairs(pos, kind, cell, 10.5e-6, 4e-6)


def test_lattice_configuration_with_exact_distances():
    """Lattice points sit at exact multiples of the spacing, cutoffs between them."""
    dx = 4.5e-6
    g = np.arange(20) * dx
    xx, yy = np.meshgrid(g, g)
    pos = np.ascontiguousarray(np.column_stack([xx.ravel(), yy.ravel()]))
    rng = np.random.default_rng(5)
    kind, cell = mixed(pos, rng, n_cells=2)
    got = listed_pairs(pos, kind, cell, 10e-6, 3.5e-6, 0.5e-6)
    want = brute_force_pairs(pos, kind, cell, 10.5e-6, 4e-6)
    assert got == want
    # pure fluid of one cell: every interior point has the same count (2s + skin = 10.5 um)
    nl = build_neighbour_list(
        pos, np.zeros(400, np.int8), np.zeros(400, np.int32), 10e-6, 3.5e-6, 3.5e-6, 0.5e-6
    )
    counts = np.diff(nl.start).reshape(20, 20)
    assert np.all(counts[5:15, 5:15] == counts[10, 10])
    # 20 lattice points within 10.5/4.5 = 2.33 spacings, half of them listed (j > i)
    assert counts[10, 10] == 10
    both = counts + np.diff(nl.rev_start).reshape(20, 20)
    assert np.all(both[5:15, 5:15] == 20)


def test_fluid_of_other_cells_is_never_listed():
    pos = np.array([[0.0, 0.0], [1e-6, 0.0]])
    kind = np.zeros(2, np.int8)
    nl = build_neighbour_list(pos, kind, np.array([0, 1], np.int32), 10e-6, 3.5e-6, 3.5e-6, 0)
    assert len(nl.idx) == 0
    nl = build_neighbour_list(pos, kind, np.array([0, 0], np.int32), 10e-6, 3.5e-6, 3.5e-6, 0)
    assert list(nl.idx) == [1] and list(nl.rev_owner) == [0]  # once, by the lower index


@pytest.mark.parametrize("seed", [0, 1])
def test_reverse_list_is_the_fluid_half_seen_from_the_other_side(seed):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 60e-6, (500, 2))
    kind, cell = mixed(pos, rng)
    nl = build_neighbour_list(pos, kind, cell, 10e-6, 3.5e-6, 3.5e-6, 0.5e-6)
    half = {
        (i, int(nl.idx[k]), k)
        for i in range(len(pos))
        if kind[i] == 0
        for k in range(nl.start[i], nl.split[i])
    }
    rev = set()
    for j in range(len(pos)):
        owners = nl.rev_owner[nl.rev_start[j] : nl.rev_start[j + 1]]
        assert np.all(np.diff(owners) > 0)  # ascending: the full list's summation order
        for r in range(nl.rev_start[j], nl.rev_start[j + 1]):
            k = int(nl.rev_entry[r])
            assert nl.idx[k] == j
            rev.add((int(nl.rev_owner[r]), j, k))
    assert rev == half and all(i < j for i, j, _ in half)


def test_a_crowded_particle_overflowing_its_scratch_row_is_listed_in_full():
    from turgor.engine.neighbours import ROW

    rng = np.random.default_rng(3)
    pos = rng.uniform(0, 8e-6, (3 * ROW, 2))  # everyone within everyone's cutoff
    kind = np.zeros(len(pos), np.int8)
    kind[::5] = 1
    cell = np.zeros(len(pos), np.int32)
    nl = build_neighbour_list(pos, kind, cell, 12e-6, 12e-6, 12e-6, 0.0)
    assert np.diff(nl.start).max() > ROW  # the rescan path ran
    got = listed_pairs(pos, kind, cell, 12e-6, 12e-6, 0.0)
    assert got == brute_force_pairs(pos, kind, cell, 12e-6, 12e-6)
