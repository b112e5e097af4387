"""A 3D cell's wall rupture (docs/model.md 9): a triangle whose larger principal stretch
passes ``lambda_c`` times its turgid value is removed, a hole; a node left with no
triangle is freed; the step's wall is what the intact triangles make it; the events go
to breaks.csv; the sap leaves through the hole."""

import csv
import json

import numpy as np
import pytest

from turgor.build import build_sphere_cell
from turgor.config import scenario_from_dict
from turgor.engine import Engine
from turgor.observe import freed_nodes, opened_cells, triangle_stretch_tension
from turgor.physics.membrane import triangle_forces

WALL = 1


def stretched_sphere(radius=20e-6, wall_density=None):
    """A small sphere with its nodes moved out 5 % and at random (0.2 um), rupture on,
    no osmosis."""
    sc = scenario_from_dict({"wall": {"B": 0.9}})
    model, state = build_sphere_cell(sc, radius, wall_density=wall_density)
    nodes = np.flatnonzero(model.topology.particle_kind == WALL)
    rng = np.random.default_rng(3)
    state.pos[nodes] *= 1.05
    state.pos[nodes] += rng.normal(0.0, 0.2e-6, (len(nodes), 3))
    return model.with_params(rupture=True, lp=0.0), state


def test_the_steps_wall_is_its_intact_triangles():
    """Ten triangles removed by hand: each node's force in the step is the membrane law
    summed over its intact triangles only, and the shell's area in the step is theirs."""
    model, state = stretched_sphere()
    t, p = model.topology, model.params
    eng = Engine(model, state)
    dead = np.arange(0, 100, 10)
    eng.state.tri_alive[dead] = False
    eng.refresh()
    nodes = np.flatnonzero(t.particle_kind == WALL)
    want = np.zeros((model.n_particles, 3))
    area = 0.0
    pos = eng.state.pos
    for k, (tri, rest) in enumerate(zip(t.tri_nodes, t.tri_rest, strict=True)):
        if k in dead:
            continue
        inv = np.array([[rest[0], rest[1]], [0.0, rest[2]]])
        want[tri] += triangle_forces(*pos[tri], inv, rest[3], p.g, p.t0, p.a, p.b, p.beta)
        area += 0.5 * np.linalg.norm(np.cross(pos[tri[1]] - pos[tri[0]], pos[tri[2]] - pos[tri[0]]))
    got = eng.work.force[nodes]
    assert np.allclose(got, want[nodes], rtol=1e-9, atol=1e-12 * np.abs(got).max())
    assert eng.work.cell_perimeter[0] == pytest.approx(area, rel=1e-12)


def test_a_triangle_past_lambda_c_of_its_turgid_stretch_is_removed():
    """The turgid reference taken, the nodes moved on: one step removes exactly the
    triangles whose ``lambda_1`` at the step's start passes ``lambda_c`` times its turgid
    value (1.05), logs each (kind ``triangle``, its centroid) and opens the cell. (The
    nodes weigh 1,000 times the wall's mass: the cap moved at once would otherwise fly
    off in the one step.)"""
    model, state = stretched_sphere(wall_density=1.5e6)
    eng = Engine(model, state)
    eng.set_failure_reference()
    ref = eng.failure_ref.tri_stretch.copy()
    t = model.topology
    nodes = np.flatnonzero(t.particle_kind == WALL)
    top = nodes[eng.state.pos[nodes, 2] > 15e-6]  # a cap of the shell stretched on
    eng.state.pos[top, :2] *= 1.08
    eng.refresh()
    lam, _ = triangle_stretch_tension(eng.state.pos, t, model.params)
    want = np.flatnonzero(lam[:, 0] > 1.05 * ref)
    assert 0 < len(want) < model.n_triangles // 4
    pos0 = eng.state.pos.copy()
    eng.run(1)
    assert np.array_equal(np.flatnonzero(~eng.state.tri_alive), want)
    events = eng.take_breaks()
    assert [e[2] for e in events] == ["triangle"] * len(want)
    assert [e[3] for e in events] == want.tolist()
    centroid = pos0[t.tri_nodes[want[0]]].mean(0)
    assert np.allclose([events[0][4], events[0][5], events[0][7]], centroid, atol=1e-15)
    assert opened_cells(model, eng.state).tolist() == [True]


def test_a_node_left_with_no_triangle_is_freed():
    """A node whose triangles are all removed is freed: no membrane force, no edge
    damping; it still meets no old mesh neighbour by contact (engine/shell_pass.py)."""
    model, state = stretched_sphere()
    model = model.with_params(gamma=1e-9)
    t = model.topology
    eng = Engine(model, state)
    node = int(t.tri_nodes[0, 0])
    mine = t.node_tri[t.node_tri_start[node] : t.node_tri_start[node + 1]]
    eng.state.tri_alive[mine] = False
    assert freed_nodes(model, eng.state) == 1
    eng.state.vel[node] = [1.0, 0.0, 0.0]  # its old edges would damp this
    eng.refresh()
    fluid = t.particle_kind != WALL
    d = np.linalg.norm(eng.state.pos[fluid] - eng.state.pos[node], axis=1)
    assert d.min() > model.params.r0_wf  # no fluid within contact reach
    assert np.abs(eng.work.force[node]).max() == 0.0


def test_a_cap_cut_by_hand_is_a_hole_that_opens_the_cell():
    """``Engine.remove_triangles`` with a circular cap (experiments/sphere.py
    ``cap_triangles``, 6 um about the top of a 20 um sphere): exactly those triangles go,
    all with centroids above the centre and within 6 um of the axis, the cell opens, the
    nodes all of whose triangles were in the cap are freed, nothing is logged, and the
    shell's area in the step is the intact triangles'."""
    from turgor.experiments.sphere import cap_triangles

    model, state = stretched_sphere()
    t = model.topology
    eng = Engine(model, state)
    cap = cap_triangles(model, eng.state, 6e-6)
    assert 0 < len(cap) < model.n_triangles // 10
    centroid = eng.state.pos[t.tri_nodes[cap]].mean(1)
    centre = eng.state.pos[np.unique(t.tri_nodes)].mean(0)
    assert np.all(centroid[:, 2] > centre[2])
    assert np.hypot(*(centroid[:, :2] - centre[:2]).T).max() < 6e-6
    area0 = eng.work.cell_perimeter[0]
    eng.remove_triangles(cap)
    assert np.array_equal(np.flatnonzero(~eng.state.tri_alive), cap)
    assert opened_cells(model, eng.state)[0] and eng.take_breaks() == []
    inside = np.isin(np.arange(model.n_triangles), cap)
    node_tris = [
        t.node_tri[t.node_tri_start[k] : t.node_tri_start[k + 1]] for k in np.unique(t.tri_nodes)
    ]
    assert freed_nodes(model, eng.state) == sum(bool(inside[k].all()) for k in node_tris)
    x = eng.state.pos[t.tri_nodes[cap]]
    cut = 0.5 * np.linalg.norm(np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), axis=1).sum()
    assert eng.work.cell_perimeter[0] == pytest.approx(area0 - cut, rel=1e-9)


@pytest.fixture(scope="module")
def burst(tmp_path_factory):
    """The small turgid sphere of tests/test_sphere_runs.py pressed at 5 m/s with
    rupture on at ``lambda_c`` 1.02 until 30 % (about 20 s)."""
    from tests.test_sphere_runs import SMALL
    from turgor.cli import main

    out = tmp_path_factory.mktemp("burst") / "run"
    sets = SMALL + [
        "protocol=impact",
        "plates.speed=5",
        "plates.max_strain=0.3",
        "failure.wall_rupture=true",
        "failure.critical_stretch=1.02",
    ]
    assert main(["run", "sphere-inflate", "--out", str(out)] + [
        a for k in sets for a in ("--set", k)
    ]) == 0  # fmt: skip
    return out


def test_a_burst_sphere_logs_its_holes_and_loses_sap(burst):
    """Pressed past its critical stretch, the cell loses triangles: breaks.csv has one
    ``triangle`` row per removed triangle (its three nodes, its cell, its centroid), the
    summary counts them and the freed nodes, the cell is opened, the sap that left its
    shell is escaped, not leaked, and the measured outflow stands beside the crack law's
    for a hole of the removed triangles' area."""
    s = json.loads((burst / "summary.json").read_text())
    assert s["status"] == "completed"
    rows = list(csv.DictReader((burst / "breaks.csv").open()))
    assert rows and all(r["kind"] == "triangle" for r in rows)
    assert len(rows) == s["removed_triangles"] > 0
    assert {"particle_c", "z"} <= set(rows[0])
    assert s["opened_cells"] == 1 and s["intact_cells"] == 0
    assert s["leaked_fluid_particles"] == 0
    assert s["escaped_fluid_fraction"] >= 0.0
    assert s["freed_nodes"] >= 0
    # the hole's area and the crack law's outflow through it, beside the measured one
    assert s["hole_area"] > 0
    assert s["hole_outflow_measured"] >= 0 and s["hole_outflow_predicted_mean"] > 0
    cells = list(csv.DictReader((burst / "cells.csv").open()))
    assert cells[0]["state"] == "opened" and int(cells[0]["removed_triangles"]) == len(rows)


def test_a_drains_summary_finds_the_aperture_its_escape_went_through():
    """`drain_summary` on records made by the crack law itself through an aperture 2 um
    narrower than the rim's (10 um), under a turgor falling 10 % a record, with nothing out
    in the first record: the offset found is 2 um, and the ratios are the escape over the
    law's sums through the rim's aperture, over the flowing drain (after the first record
    with sap out) and the whole."""
    from turgor.experiments.sphere import drain_summary
    from turgor.physics.failure import slit_outflow

    dt, mu, rho0, r, off = 1e-7, 1e-3, 1000.0, 10e-6, 2e-6
    rows, escaped = [], 0.0
    for k in range(12):
        p = 150e3 * 0.9**k
        q = slit_outflow(p, r - off, r - off, mu, rho0) if k else 0.0
        escaped += rho0 * q * dt
        narrow = slit_outflow(p, r - 3.5e-6, r - 3.5e-6, mu, rho0)
        rows.append({"time_s": (k + 1) * dt, "turgor": p, "aperture": np.pi * r * r,
                     "escaped_kg": escaped, "predicted": slit_outflow(p, r, r, mu, rho0),
                     "predicted_narrow": narrow})  # fmt: skip
    got = drain_summary(rows, dt, mu, rho0)
    half = 7  # 0.9^7 = 0.478, the first record below half the start
    assert got["time_to_half_s"] == pytest.approx((half + 1) * dt)
    assert got["aperture_offset"] == pytest.approx(off, rel=1e-9)
    assert got["escaped_to_half_m3"] == pytest.approx(rows[half]["escaped_kg"] / rho0)
    # the flowing drain: after the first record with sap out (record 1), to the halving
    law = dt * sum(rw["predicted"] for rw in rows[2 : half + 1])
    run = (rows[half]["escaped_kg"] - rows[1]["escaped_kg"]) / rho0
    assert got["ratio_flowing"] == pytest.approx(run / law)
    whole = dt * sum(rw["predicted"] for rw in rows[: half + 1])
    assert got["ratio_to_half"] == pytest.approx(rows[half]["escaped_kg"] / rho0 / whole)
    assert 0.0 < got["ratio_to_half"] < got["ratio_flowing"] < 1.0 < got["ratio_to_half_narrow"]
    # more sap out than the law lets through the whole aperture: no offset fits
    over = [{**rw, "escaped_kg": 3.0 * rw["escaped_kg"]} for rw in rows]
    assert np.isnan(drain_summary(over, dt, mu, rho0)["aperture_offset"])
