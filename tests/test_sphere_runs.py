"""The 3D cell through the scenario lifecycle: ``cell.shape = "sphere"`` inflated and
pressed by ``turgor run`` as the slab's cells are, with its summary keys, its files
(cells.csv, sections and shell as PNG, ParaView triangles) and its refusals. The step
itself is tested in tests/test_sphere.py."""

import json
import math

import meshio
import numpy as np
import pytest

from turgor import construct
from turgor.cli import main
from turgor.config import ConfigError, load_scenario
from turgor.experiments import sphere
from turgor.observe import outside_own_cell, shell_table, winding_numbers
from turgor.physics.membrane import sphere_limit_point, sphere_stretch, sphere_turgor
from turgor.plausibility import check_keys_used, check_plausible, wall_limit_point

# a 30 um sphere at 3 um (613 particles), its nodes 20x heavier, settling over 2 us windows
SMALL = list(sphere.SMALL)


def test_the_free_spheres_limit_point_is_the_balloons():
    """Uni-phasic, the 3D law's limit point is the neo-Hookean balloon's: stretch
    ``7^(1/6)`` = 1.383 and ``P = (2 G t0 / R0)(1/lambda - 1/lambda^7)`` = 2.50 MPa for
    ``R0`` = 50 um with Table 1's wall (``G t0`` = 100.8 N/m); ``sphere_stretch``
    inverts ``sphere_turgor`` below it."""
    g, t0 = 2.4e9 / 3, 126e-9
    p_max, lam = sphere_limit_point(50e-6, g, t0, 15.0, 0.0, 0.5)
    assert lam == pytest.approx(7 ** (1 / 6), rel=1e-6)
    assert p_max == pytest.approx(2 * g * t0 / 50e-6 * (1 / lam - lam**-7), rel=1e-9)
    assert p_max == pytest.approx(2.50e6, rel=2e-3)
    for b in (0.0, 0.9):
        x = sphere_stretch(150e3, 50e-6, g, t0, 15.0, b, 0.5)
        assert sphere_turgor(x, 50e-6, g, t0, 15.0, b, 0.5) == pytest.approx(150e3, rel=1e-10)
    with pytest.raises(ValueError, match="holds at most"):
        sphere_stretch(3e6, 50e-6, g, t0, 15.0, 0.0, 0.5)


def test_a_sphere_past_its_limit_point_and_bad_sphere_keys_are_refused():
    """Before any step: a turgor past the 3D law's limit point (not the slab's eq 15:
    the shell holds twice the ring's at one stretch), a mesh coarser than the contact,
    a lattice too coarse for the kernel, the movie, and keys only the other dimension
    reads (or the slab's crack law)."""
    sc = load_scenario("sphere-inflate", ["wall.B=0"])
    p_max, lam = wall_limit_point(sc)
    assert lam == pytest.approx(7 ** (1 / 6), rel=1e-6)  # R0 = 50 um: 2.50 MPa
    refused = {
        "inflation.turgor=3e6": "limit point of the 3D membrane",
        "cell.node_spacing=8e-6": "fluid would pass between the shell's nodes",
        "cell.fluid_spacing=9e-6": "fluid.smoothing_length / spacing",
        "output.movie=true": "output.movie",
    }
    for key, why in refused.items():
        with pytest.raises(ConfigError, match=why):
            check_plausible(load_scenario("sphere-inflate", ["wall.B=0", key]))
    for name, key in (
        ("sphere-inflate", "cell.wall_particles=200"),
        ("sphere-inflate", "engine.depth_closure=false"),
        ("cell-inflate", "cell.node_spacing=3e-6"),
        ("cell-inflate", "wall.density=1000"),
        ("sphere-burst", "failure.flaw_size=1e-6"),  # a shell's rupture has no crack
    ):
        with pytest.raises(ConfigError, match="does nothing in this scenario"):
            check_keys_used(load_scenario(name, [key]))


def test_the_winding_number_finds_the_fluid_outside_a_shell():
    """A built sphere's fluid is all inside its shell (winding number 1); a particle put
    2 um beyond the shell is found outside (0), and only it."""
    model, state = construct.build(load_scenario("sphere-inflate", SMALL))
    t = model.topology
    fluid = np.flatnonzero(t.particle_kind == 0)
    w = winding_numbers(state.pos[fluid], state.pos, t.tri_nodes)
    assert np.allclose(w, 1.0, atol=1e-9)
    assert len(outside_own_cell(model, state)) == 0
    r = np.linalg.norm(state.pos[t.particle_kind == 1], axis=1).max()
    state.pos[fluid[5]] = [0.0, 0.0, r + 2e-6]
    assert winding_numbers(state.pos[fluid[5:6]], state.pos, t.tri_nodes)[0] == pytest.approx(
        0.0, abs=1e-9
    )
    assert outside_own_cell(model, state).tolist() == [fluid[5]]


def test_a_sphere_is_built_near_turgid_from_its_scenario():
    """``cell.shape = "sphere"``: the shell at the free sphere's stretch for the target
    turgor (its area stretch), the nodes ``node_mass_factor`` times ``wall.density t0``
    per area."""
    sc = load_scenario("sphere-inflate", SMALL)
    model, state = construct.build(sc)
    from turgor.engine import Engine

    eng = Engine(model, state)
    cells = shell_table(model, state, eng.work)
    w = sc.wall
    lam = sphere_stretch(150e3, 15e-6, w.youngs_modulus / 3, w.thickness, w.A, w.B, w.beta)
    assert cells["mean_stretch"][0] == pytest.approx(lam, rel=1e-12)
    nodes = model.topology.particle_kind == 1
    area0 = model.topology.cell_perimeter0[0]
    assert state.mass[nodes].sum() == pytest.approx(20 * w.density * w.thickness * area0)


@pytest.fixture(scope="module")
def inflated(tmp_path_factory):
    """The small sphere inflated by ``turgor run`` (about 10 s)."""
    out = tmp_path_factory.mktemp("runs") / "inflate"
    assert main(["run", "sphere-inflate", "--out", str(out)] + [
        a for k in SMALL for a in ("--set", k)
    ]) == 0  # fmt: skip
    return out


def test_an_inflated_sphere_run_reports_its_3d_cell(inflated):
    """The run converges; its summary has the 3D cell's keys, Laplace's ``T = P R / 2``
    within 3 % at the end (one sample: the mean of many is within 1 %,
    tests/test_sphere.py), the turgor within 5 % of the target, no leak, the volume
    the shell's; cells.csv, the sections, the shell and the turgid state are written."""
    s = json.loads((inflated / "summary.json").read_text())
    assert s["status"] == "completed" and s["inflation"] == "converged"
    for k in ("turgor", "mean_radius", "mean_stretch", "wall_tension", "volume"):
        assert math.isfinite(s[k]), k
    assert s["leaked_fluid_particles"] == 0 and s["escaped_fluid_fraction"] is None
    assert abs(s["laplace_relative_error"]) < 0.03
    assert s["turgor"] == pytest.approx(150e3, rel=0.05)
    assert s["wall_tension"] == pytest.approx(s["turgor"] * s["mean_radius"] / 2, rel=0.03)
    assert 0.9 < s["volume"] / (4 / 3 * math.pi * s["mean_radius"] ** 3) < 1.01
    for f in ("cells.csv", "cell_pressure.png", "cell_speed.png", "cell_shell.png"):
        assert (inflated / f).stat().st_size > 0, f
    assert (inflated / "turgid_state.npz").exists() and (inflated / "inflation.png").exists()


def test_a_sphere_pressed_from_its_turgid_state(inflated, tmp_path):
    """From the inflated sphere's turgid state, the top plate at 5 m/s to 20 %: the
    timeseries has strain and both plates' forces (N), which rise with the strain; no
    fluid leaks; the snapshot's section and shell and the ParaView frames (the shell's
    triangles with their stretch) are written."""
    out = tmp_path / "press"
    args = ["run", "sphere-inflate", "--out", str(out)]
    args += ["--turgid", str(inflated / "turgid_state.npz")]
    sets = SMALL + [
        "protocol=impact",
        "plates.speed=5",
        "plates.max_strain=0.2",
        "output.snapshot_strains=[0.1]",
        "output.trajectory=true",
        "output.trajectory_every=20",
    ]
    assert main(args + [a for k in sets for a in ("--set", k)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed" and s["leaked_fluid_particles"] == 0
    import csv

    rows = list(csv.DictReader((out / "timeseries.csv").open()))
    strain = np.array([float(r["strain"]) for r in rows])
    top = np.array([float(r["force_top"]) for r in rows])
    bottom = np.array([float(r["force_bottom"]) for r in rows])
    assert strain[-1] >= 0.2
    late = strain > 0.1
    assert top[late].min() > 0 and bottom[late].min() > 0
    assert top[strain > 0.15].mean() > top[(strain > 0.05) & (strain < 0.1)].mean()
    assert s["peak_force_top"] == pytest.approx(top.max())
    for f in (
        "snapshot_010.0_pressure.png",
        "snapshot_010.0_shell.png",
        "snapshot_final_speed.png",
    ):
        assert (out / f).exists(), f
    frames = sorted((out / "trajectory").glob("*.vtu"))
    mesh = meshio.read(frames[-1])
    tris = mesh.cells_dict["triangle"]
    model, _ = construct.build(load_scenario("sphere-inflate", SMALL))
    assert np.array_equal(tris, model.topology.tri_nodes)
    stretch = mesh.cell_data_dict["stretch"]["triangle"]
    assert len(stretch) == len(tris) and np.all(stretch > 0.9)
    assert "quad" in mesh.cells_dict  # the plates
