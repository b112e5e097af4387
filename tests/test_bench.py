"""The benchmark's plumbing: its JSON, its scale points, its turgid start (not its
speed: speed targets live in the benchmark, never in a timed test)."""

import json

import pytest

from turgor import bench
from turgor.physics.fluid import tait_pressure


def test_tait_density_inverts_eq_4():
    for p in (0.0, 150e3, 2.3e5, 1e6):
        rho = bench.tait_density(p, 1000.0, 3.1e6, 0.0)
        assert tait_pressure.py_func(rho, 1000.0, 3.1e6, 0.0) == pytest.approx(p, abs=1e-6)


def test_the_scale_start_holds_the_fluid_at_the_target_turgor_density():
    eng = bench.scale_engine(2, 2)
    p = eng.model.params
    fluid = eng.model.topology.particle_kind == 0
    rho = eng.work.rho[fluid]
    assert rho == pytest.approx(bench.tait_density(150e3, p.rho0, p.kappa, p.p0), rel=1e-12)
    assert eng.model.params.plates and eng.model.params.plate_v == pytest.approx(-5.0)


def test_a_scale_point_reports_rate_memory_and_the_list_build():
    r = bench.scale_point(2, 3, steps=2)
    assert r["cells"] == 6 and r["particles"] == 6 * 584
    assert r["particle_steps_per_s"] > 0 and r["min"] <= r["particle_steps_per_s"] <= r["max"]
    assert r["peak_rss_bytes"] > 10 * 2**20 and r["neighbour_build_s"] > 0
    assert r["steps"] == 20 + 5 * 2


def test_bench_json_is_one_object_with_each_case(capsys):
    assert bench.main("fluid", steps=2, as_json=True) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["fluid"]["particles"] == 190 * 190
    assert out["fluid"]["particle_steps_per_s"] > 0 and out["threads"] >= 1


def test_each_scale_size_runs_in_its_own_process():
    import os

    (r,) = bench.scale(2, sizes=((2, 2),))
    assert r["cells"] == 4 and r["particles"] == 4 * 584
    assert r["pid"] != os.getpid()


def test_the_allocator_keeps_large_blocks_unless_told_not_to(monkeypatch):
    """engine/memory.py raises glibc's mmap threshold (a 24 x 40 tissue faulted 6.2
    million pages in 1,020 steps without it); TURGOR_ALLOCATOR=default leaves glibc's."""
    from turgor.engine import memory

    if memory._libc() is None:
        pytest.skip("no glibc mallopt here")
    assert memory.configure_allocator() is True
    monkeypatch.setenv("TURGOR_ALLOCATOR", "default")
    assert memory.configure_allocator() is False
    assert memory.set_allocator(memory.RAISED) is True


def test_the_3d_fluid_block_benches_like_the_2d_one(capsys):
    """``--case fluid3d``: the 33^3 block (LAMMPS's in.sph3d), its listed neighbours per
    particle reported (a half list: 28 inside, fewer at the free faces)."""
    assert bench.main("fluid3d", steps=2, as_json=True) == 0
    r = json.loads(capsys.readouterr().out)["fluid3d"]
    assert r["particles"] == 33**3 and r["particle_steps_per_s"] > 0
    assert 20 < r["listed_neighbours_per_particle"] < 28


def test_the_3d_cell_benches_under_its_plate(capsys):
    """``--case sphere``: the 100 um cell of 9,015 particles, its top plate moving down."""
    assert bench.main("sphere", steps=2, as_json=True) == 0
    r = json.loads(capsys.readouterr().out)["sphere"]
    assert r["particles"] == 2252 + 6763 and r["particle_steps_per_s"] > 0
    assert r["listed_neighbours_per_particle"] < 40  # the half list
