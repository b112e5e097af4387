"""The assembled engine: forces are minus the gradient of the energy, pair forces are
antisymmetric (momentum), the integrator keeps energy, and the run stops on instability."""

import numpy as np
import pytest

from turgor import construct
from turgor.engine import Engine, SimulationUnstable
from turgor.observe import contact_energy, fluid_energy, kinetic_energy, wall_energy

QUIET = {
    "wall": {"damping": 0.0},
    "fluid": {"viscosity": 0.0, "conductivity": 0.0},
    "engine": {"depth_closure": False},
}


def small_cell(scenario, **extra):
    cfg = {k: dict(v) for k, v in QUIET.items()}
    cfg["cell"] = {"shape": "circle", "size": 40e-6, "wall_particles": 32, "fluid_particles": 60}
    for k, v in extra.items():
        cfg.setdefault(k, {}).update(v)
    return construct.build(scenario(**cfg))


def potential(model, state):
    return wall_energy(model, state) + contact_energy(model, state)


def assert_minus_energy_gradient(model, state, f, particles, h=1e-11) -> int:
    """Assert each force component ``f[i, d]`` of ``particles`` equals ``-dE/dx`` of
    :func:`potential` by central differences; returns how many were checked."""
    checked = 0
    for i in particles:
        for d in range(2):
            state.pos[i, d] += h
            ep = potential(model, state)
            state.pos[i, d] -= 2 * h
            em = potential(model, state)
            state.pos[i, d] += h
            assert f[i, d] == pytest.approx(-(ep - em) / (2 * h), rel=2e-4, abs=1e-9)
            checked += 1
    return checked


def test_forces_are_minus_energy_gradient(scenario):
    """At zero fluid pressure and zero velocity the only forces are wall bonds (eq 15)
    and LJ contacts (eq 9): each must equal -dE/dx by central differences."""
    model, state = small_cell(scenario)
    rng = np.random.default_rng(3)
    wall = model.topology.particle_kind == 1
    # stretch the ring unevenly and push fluid into contact range of the wall
    state.pos[wall] *= 1.0 + 0.04 * rng.random(wall.sum())[:, None]
    fluid = ~wall
    r = np.hypot(*state.pos[fluid].T)
    state.pos[fluid] *= np.where(r > 8e-6, (r + 2.0e-6) / r, 1.0)[:, None]
    eng = Engine(model, state)
    f = eng.work.force.copy()
    assert np.abs(eng.work.press).max() == 0.0
    checked = assert_minus_energy_gradient(
        model, state, f, np.flatnonzero(np.abs(f).max(axis=1) > 1e-7)[:25]
    )
    assert checked >= 20


def test_momentum_conserved_to_round_off(scenario):
    """Random velocities, pressurised fluid, viscosity and bond damping on: every pair
    and bond force is antisymmetric, so total momentum stays at round-off."""
    model, state = small_cell(scenario, fluid={"viscosity": 1e-1}, wall={"damping": 1e-5})
    rng = np.random.default_rng(1)
    state.vel[:] = rng.normal(0, 0.5, state.vel.shape)
    state.vel -= (state.mass[:, None] * state.vel).sum(0) / state.mass.sum()
    state.rho_star *= 1.002
    eng = Engine(model, state)
    scale = np.sum(state.mass * np.hypot(*state.vel.T))
    eng.run(2000)
    p = (state.mass[:, None] * state.vel).sum(0)
    assert np.abs(p).max() < 1e-12 * scale
    assert np.abs(state.vel).max() > 0.01  # it moved


def test_the_inflation_drag_decays_momentum_geometrically(scenario):
    """With the settling drag a = -drag v on every particle and only internal forces
    (which sum to zero), the kick gives P_{n+1} = P_n (1 - drag dt): after n steps
    P_0 (1 - drag dt)^n, while the internal motion goes on."""
    model, state = small_cell(scenario, fluid={"viscosity": 1e-1})
    model = model.with_params(drag=2e5)
    rng = np.random.default_rng(2)
    state.vel[:] = rng.normal(0, 0.2, state.vel.shape) + np.array([1.5, -0.5])
    state.rho_star *= 1.002
    eng = Engine(model, state)
    p0 = (state.mass[:, None] * state.vel).sum(0)
    n = 500
    eng.run(n)
    p = (state.mass[:, None] * state.vel).sum(0)
    expected = p0 * (1.0 - 2e5 * eng.dt) ** n
    assert 0.5 < (1.0 - 2e5 * eng.dt) ** n < 0.95  # a real decay, not a vanished one
    assert np.abs(p - expected).max() < 1e-9 * np.abs(p0).max()


def total_energy(eng):
    m, s = eng.model, eng.state
    v = eng.synchronized_velocity()
    ke = 0.5 * float(np.sum(s.mass * (v**2).sum(1)))
    return ke, ke + potential(m, s) + fluid_energy(m, s, eng.work.cell_depth)


def test_energy_bounded_without_dissipation(scenario):
    """Inviscid, undamped, no osmosis, fixed depth: a pre-compressed cell rings for 4000
    steps (5.2 us). Leapfrog is symplectic: its energy error oscillates with amplitude
    ~ (omega dt)^2 / 8 (~0.5 % at omega dt = 0.2) of the energy in the fastest modes and
    does not grow. Measured: 0.16 % of the peak kinetic energy (docs/validation.md);
    the bound is 0.5 %, and the late error must not exceed the early one."""
    err, ke_max = _quiet_ringing(scenario, "two-pass", 1)
    err = np.abs(err)
    assert ke_max > 0
    assert err.max() < 0.005 * ke_max
    assert err[-10:].max() < 1.5 * err[:10].max()  # no secular growth


def _quiet_ringing(scenario, integrator, dt_fraction):
    """The test above's ringing cell over 5.2 us at dt / dt_fraction: (energy error
    E - E0 at each of 40 records in J, peak kinetic energy in J)."""
    model, state = small_cell(scenario, engine={"integrator": integrator})
    state.rho_star *= 1.003  # P = 0.21 MPa at start
    eng = Engine(model, state, dt=model.time_step() / dt_fraction)
    _, e0 = total_energy(eng)
    ke_max, err = 0.0, []
    for _ in range(40):
        eng.run(100 * dt_fraction)
        ke, e = total_energy(eng)
        ke_max = max(ke_max, ke)
        err.append(e - e0)
    return np.array(err), ke_max


def test_one_pass_dissipates_energy_at_third_order(scenario):
    """The one-pass scheme is not symplectic: its density rate takes a velocity that
    leads the true half-step one by O(dt^3), so the pressure leads the compression and
    damps the fast modes, a loss per unit time of order omega^4 dt^3. The quiet ringing
    cell loses energy steadily (never gains more than the two-pass bound), the loss at
    the end falls about 8x when dt halves, and at the default dt it is far above the
    two-pass error (measured: 18.8 %, 2.6 % and 0.34 % of the peak kinetic energy at dt,
    dt/2 and dt/4, against 0.16 % two-pass; docs/performance.md)."""
    err1, ke1 = _quiet_ringing(scenario, "one-pass", 1)
    err2, ke2 = _quiet_ringing(scenario, "one-pass", 2)
    assert err1.max() < 0.005 * ke1 and err2.max() < 0.005 * ke2  # a loss, not a gain
    assert np.all(np.diff(err1) < 0)  # lost steadily, record by record
    assert -err1[-1] > 0.05 * ke1  # a real dissipation at the default dt
    assert 5.0 < err1[-1] / err2[-1] < 11.0  # third order: 8x per halving


def test_unstable_run_stops_with_diagnosis(scenario):
    model, state = small_cell(scenario)
    eng = Engine(model, state, dt=model.time_step() * 40)  # far beyond the spring limit
    state.rho_star *= 1.01
    with pytest.raises(SimulationUnstable, match=r"unstable at step \d+.*particle \d+"):
        eng.run(5000)
    assert eng.state.step < 5000


def test_time_step_limits_are_computed(scenario):
    model, _ = construct.build(scenario())
    lim = model.time_step_limits()
    assert lim["acoustic"] == pytest.approx(0.25 * 5e-6 / 264.575, rel=1e-4)
    k_w = 4 * 800e6 * 100e-6 * 126e-9 / model.topology.bond_l0.min()
    assert lim["wall"] == pytest.approx(0.2 * np.sqrt(model.wall_mass / k_w), rel=1e-9)
    assert model.time_step() == min(lim.values())
    # at 1000 mu0 the viscous limit (3.1 ns) does not bind; at 10 Pa s it does
    assert lim["wall"] < 0.125 * 25e-12 * 1000 / 1.0
    model2, _ = construct.build(scenario(fluid={"viscosity": 10.0}))
    assert model2.time_step_limits()["viscous"] == pytest.approx(0.125 * 25e-12 * 1000 / 10.0)
    assert model2.time_step() == model2.time_step_limits()["viscous"]


def test_spring_limit_scales_the_spring_limits_only(scenario):
    """``spring_limit`` is the c of every ``c sqrt(m/k)`` limit (docs/model.md 8);
    the acoustic and viscous limits do not depend on it."""
    model = construct.build(scenario())[0]
    base = model.time_step_limits()
    lim = model.with_params(spring_limit=0.4).time_step_limits()
    springs = {"wall", "contact_wall_fluid", "contact_wall_wall", "contact_cross_cell", "plate"}
    assert springs <= set(lim)
    for name, value in lim.items():
        factor = 2.0 if name in springs else 1.0
        assert value == pytest.approx(factor * base[name], rel=1e-12), name


def test_the_damping_limit_keeps_a_heavily_damped_wall_stable(scenario):
    """Wall damping ratio 2 (the paper's most damped wall): a ring whose neighbours move
    apart (its zigzag mode) is damped at 4 gamma / m_w a step; at the wall's spring
    limit alone that overshoots (4 gamma dt / m_w > 2) and the run blows up, at the
    damping limit 0.4 m_w / gamma it decays."""
    model, state = small_cell(scenario, wall={"damping_ratio": 2.0})
    lim = model.time_step_limits()
    assert lim["damping"] == pytest.approx(0.4 * model.wall_mass / model.params.gamma)
    assert lim["damping"] < lim["wall"] and model.time_step() == min(lim.values())
    wall = np.flatnonzero(model.topology.particle_kind == 1)
    zigzag = np.where(np.arange(len(wall)) % 2 == 0, 1.0, -1.0)[:, None] * 0.01
    for dt, blows_up in ((0.6 * model.wall_mass / model.params.gamma, True), (None, False)):
        s = state.copy()
        s.vel[wall] = zigzag * s.pos[wall] / np.linalg.norm(s.pos[wall], axis=1)[:, None]
        eng = Engine(model, s, dt=dt)
        if blows_up:
            with pytest.raises(SimulationUnstable):
                eng.run(400)
        else:
            eng.run(400)
            assert np.abs(eng.state.vel[wall]).max() < 0.01


def test_kinetic_energy_observer(scenario):
    model, state = small_cell(scenario)
    state.vel[:, 0] = 2.0
    assert kinetic_energy(state) == pytest.approx(0.5 * state.mass.sum() * 4.0)


def test_runs_are_bitwise_reproducible(scenario):
    """A run is a pure function of its scenario: parallel passes gather per particle and
    every reduction that feeds the physics is serial."""
    finals = []
    for _ in range(2):
        model, state = small_cell(scenario, fluid={"conductivity": 3e-6})
        eng = Engine(model, state)
        eng.run(1500)
        finals.append(state.copy())
    a, b = finals
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.vel, b.vel)
    assert np.array_equal(a.rho_star, b.rho_star) and np.array_equal(a.mass, b.mass)


@pytest.mark.parametrize("integrator", ["two-pass", "one-pass"])
def test_any_number_of_chunks_gives_the_same_bits(scenario, integrator):
    """The fluid pairs are scattered by chunk of particles, one chunk per thread
    (engine/neighbours.py): a particle with an owner in a lower chunk sums its terms
    through the reverse list, every other one as they arrive. Any cut gives the
    trajectory of one chunk to the last bit, rebuilds included, with every term of a
    wall on."""
    finals = []
    for chunks in (1, 2, 3, 7):
        extra = {"engine": {"integrator": integrator}}
        model, state = _moving_cell(scenario, **extra)
        eng = Engine(model, state, threads=1)
        eng.list_chunks = chunks
        eng.rebuild()
        assert eng.nl.bounds.shape == (chunks + 1,)
        assert (chunks == 1) != eng.nl.boundary.any()  # the cuts make boundary particles
        eng.run(600)
        assert eng.rebuilds > 0
        finals.append(state.copy())
    for other in finals[1:]:
        for name in ("pos", "vel", "rho_star", "mass"):
            assert np.array_equal(getattr(other, name), getattr(finals[0], name))


ONE_PASS = {"engine": {"integrator": "one-pass"}}


def _moving_cell(scenario, **extra):
    """A small cell with osmosis, viscosity, random velocities and pressurised fluid."""
    model, state = small_cell(scenario, fluid={"viscosity": 1e-2, "conductivity": 3e-6}, **extra)
    rng = np.random.default_rng(7)
    state.vel[:] = rng.normal(0, 0.2, state.vel.shape)
    state.rho_star *= 1.002
    return model, state


def test_one_pass_density_rate_is_the_two_pass_sum_at_the_extrapolated_velocity(scenario):
    """The one-pass scheme sums eq (6)'s pair terms in the force pass with the
    extrapolated velocity v_est; the two-pass continuity pass given v_est as its
    half-step velocity must give the same d rho*/dt to the bit (same terms, same order)."""
    from turgor.engine.passes import cell_means, continuity

    model, state = _moving_cell(scenario, **ONE_PASS)
    eng = Engine(model, state)
    assert model.params.one_pass
    eng.run(50)  # v_est now extrapolated from the previous step's force
    w, t, s = eng.work, model.topology, eng.state
    p1 = eng.model.params
    _, cell_rho = cell_means(t.particle_kind, t.particle_cell, w.press, w.rho, model.n_cells)
    out = []
    for p, vel in ((p1, w.vel_new), (p1._replace(one_pass=False), w.vel_est.copy())):
        drho, dm, dd = np.zeros(len(s.pos)), np.zeros(len(s.pos)), np.zeros(len(s.pos))
        continuity(
            eng.nl, s.pos, vel, s.mass, w.rho, w.press, s.rho_star, w.cell_surface, w.cell_turgor,
            cell_rho, w.cell_drain, s.cell_open_depth, t, p, w.drho_pairs, drho, dm, dd,
            w.tri_normal,
        )  # fmt: skip
        out.append(drho)
    assert np.abs(out[0]).max() > 0
    assert np.array_equal(out[0], out[1])


def test_one_pass_conserves_momentum_and_continues_across_chunks_and_checkpoints(scenario):
    """One-pass: pair and bond forces stay antisymmetric (momentum at round-off), and its
    extrapolated velocity lives in the engine across run() calls and checkpoints, so 2 x
    300 steps, or 300 steps, a checkpoint and 300 more in a new engine, equal 600 steps
    to the bit."""
    runs = []
    for how in ("whole", "chunks", "restart"):
        model, state = _moving_cell(scenario, **ONE_PASS)
        state.vel -= (state.mass[:, None] * state.vel).sum(0) / state.mass.sum()
        eng = Engine(model.with_params(lp=0.0), state)  # no osmosis: fixed masses
        if how == "whole":
            eng.run(600)
        else:
            eng.run(300)
            if how == "restart":
                ck = eng.checkpoint()
                model2, state2 = _moving_cell(scenario, **ONE_PASS)
                eng = Engine(model2.with_params(lp=0.0), state2)
                eng.restore(ck)
            eng.run(300)
        runs.append(eng.state.copy())
    scale = np.sum(runs[0].mass * np.hypot(*runs[0].vel.T))
    assert np.abs((runs[0].mass[:, None] * runs[0].vel).sum(0)).max() < 1e-12 * scale
    for other in runs[1:]:
        assert np.array_equal(other.pos, runs[0].pos) and np.array_equal(other.vel, runs[0].vel)
        assert np.array_equal(other.rho_star, runs[0].rho_star)


def _ringing(scenario, integrator, dt_fraction, steps):
    """A small cell, pre-compressed (P = 0.21 MPa), ringing for ``steps x dt_fraction``
    steps of dt / dt_fraction (the same physical time); its final state."""
    model, state = small_cell(
        scenario, fluid={"viscosity": 1e-3}, engine={"integrator": integrator}
    )
    state.rho_star *= 1.003
    eng = Engine(model, state, dt=model.time_step() / dt_fraction)
    eng.run(round(steps * dt_fraction))
    return state


def _errors(state, ref):
    """(largest relative rho* error, largest position error in m) against ``ref``."""
    return (
        np.abs(state.rho_star - ref.rho_star).max() / ref.rho_star.max(),
        np.abs(state.pos - ref.pos).max(),
    )


def test_a_doubled_spring_limit_is_stable_and_second_order(scenario):
    """A spring limit of 0.4 (``plates.spring_limit``; dt twice the default on this
    wall-bound cell, with no damping but the wall's 1e-10 N s/m): the
    ringing cell of the test below stays stable over the same 4 us, and its error
    against the dt/8 reference grows like dt^2 (measured 3.3x in density, 3.5x in
    position, against the default's 3.2e-4 and 0.92 nm)."""
    model, _ = small_cell(scenario, fluid={"viscosity": 1e-3})
    model2 = model.with_params(spring_limit=0.4)
    assert model2.time_step() == pytest.approx(2.0 * model.time_step(), rel=1e-12)
    ref = _ringing(scenario, "two-pass", 8, 2000)

    default = _errors(_ringing(scenario, "two-pass", 1, 2000), ref)
    doubled = _errors(_ringing(scenario, "two-pass", 0.5, 2000), ref)
    for e1, e2 in zip(default, doubled, strict=True):
        assert 2.5 < e2 / e1 < 5.5


def test_one_pass_is_second_order_and_near_the_two_pass_accuracy(scenario):
    """Against the same ringing cell at dt/8 (two-pass, the reference), over 2000 steps
    (4 us) of the default dt: the one-pass error falls about 4x when dt halves (its
    extrapolated velocity errs by O(dt^3); measured 3.7x and 5.7x), and at the default
    dt it is within 2x the two-pass error in density and 3x in position (measured 1.3x
    and 2.3x; with a velocity extrapolated from F_{n-1} alone it was 8x and 9x)."""
    ref = _ringing(scenario, "two-pass", 8, 2000)

    two = _errors(_ringing(scenario, "two-pass", 1, 2000), ref)
    one = _errors(_ringing(scenario, "one-pass", 1, 2000), ref)
    one_half = _errors(_ringing(scenario, "one-pass", 2, 2000), ref)
    assert one[0] / one_half[0] > 3.0 and one[1] / one_half[1] > 3.0  # second order
    assert one[0] < 2.0 * two[0]
    assert one[1] < 3.0 * two[1]


def _stretched_cell(scenario, stretch, guard=True):
    """The small cell blown up by ``stretch`` with its bonds' rest lengths scaled alike
    (no tension): its 3.9 um bonds become ``3.9 stretch`` um long."""
    from turgor.model import Model

    model, state = small_cell(scenario, contact={"midpoint_guard": guard})
    state.pos *= stretch
    t = model.topology._replace(
        bond_l0=model.topology.bond_l0 * stretch,
        cell_perimeter0=model.topology.cell_perimeter0 * stretch,
    )
    return Model(model.params, t, model.fluid_mass, model.wall_mass), state


def test_the_midpoint_guard_is_minus_its_energy_gradient_and_conserves_momentum(scenario):
    """Bonds stretched into the guard's ramp (w between 0 and 1) and past it, fluid
    placed near their midpoints: each force is -dE/dx of the wall, contact and guard
    energies (eq 9 and docs/model.md 4: the dw/dl term included), and the forces sum
    to zero and carry no torque."""
    from turgor.observe import guard_energy

    model, state = _stretched_cell(scenario, 1.0)
    rng = np.random.default_rng(4)
    t = model.topology
    wall = t.particle_kind == 1
    # stretch the ring unevenly: bond lengths 5.2-6.8 um against the ramp's 5.25-5.95 um
    state.pos[wall] *= 1.35 + 0.35 * rng.random(wall.sum())[:, None]
    fluid = np.flatnonzero(~wall)
    for n, b in enumerate(range(0, model.n_bonds, 3)):
        a, c = state.pos[t.bond_a[b]], state.pos[t.bond_b[b]]
        mid = 0.5 * (a + c)
        state.pos[fluid[n]] = mid * (1.0 - (1.0 + 0.6 * rng.random()) * 1e-6 / np.hypot(*mid))
    eng = Engine(model, state)
    assert guard_energy(model, state) > 0.0
    f = eng.work.force.copy()
    assert np.abs(eng.work.press).max() == 0.0
    scale = np.abs(f).max()
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * scale * len(f)
    torque = np.sum(state.pos[:, 0] * f[:, 1] - state.pos[:, 1] * f[:, 0])
    assert abs(torque) < 1e-12 * scale * np.abs(state.pos).max() * len(f)
    particles = [t.bond_a[b] for b in range(0, model.n_bonds, 3)] + list(fluid[:10])
    checked = assert_minus_energy_gradient(model, state, f, particles)
    assert checked >= 40


@pytest.mark.parametrize("guard", [False, True])
def test_fluid_shot_at_a_gap_in_a_stretched_wall_is_stopped_by_the_guard(scenario, guard):
    """Bonds of 7.4 um (1.9 x 3.9 um, past 2 r0 = 7 um) leave a gap that the particles'
    own wall-fluid reach (r0 = 3.5 um) does not cover: a fluid particle sent at 5 m/s
    through a bond's midpoint passes out of its cell without the guard; with it, the
    particle stays inside and slows, pushing the (light) wall out before it."""
    from turgor.observe import leaked_fluid

    model, state = _stretched_cell(scenario, 1.9, guard=guard)
    t = model.topology
    a, c = state.pos[t.bond_a[0]], state.pos[t.bond_b[0]]
    assert np.hypot(*(c - a)) > 2 * model.params.r0_wf
    mid = 0.5 * (a + c)
    normal = mid / np.hypot(*mid)
    shot = int(np.flatnonzero(t.particle_kind == 0)[0])
    state.pos[shot] = mid - 1.8e-6 * normal  # out of every reach: the guard's is 1.75 um
    state.vel[shot] = 5.0 * normal
    eng = Engine(model, state)
    eng.run(1500)  # 2 us: 10 um at 5 m/s
    leaked = leaked_fluid(model, eng.state)
    if guard:
        assert len(leaked) == 0
        assert np.dot(eng.state.vel[shot], normal) < 0.5 * 5.0
    else:
        assert list(leaked) == [shot]


def test_the_guard_changes_nothing_while_the_bonds_are_short(scenario):
    """Below 1.5 r0 (5.25 um) a bond's guard weighs 0: an inflating small cell (bonds
    about 4 um) runs to the bit the same with the guard on and off."""
    finals = []
    for guard in (True, False):
        model, state = small_cell(
            scenario, fluid={"conductivity": 3e-6}, contact={"midpoint_guard": guard}
        )
        eng = Engine(model, state)
        eng.run(1500)
        finals.append(state.copy())
    a, b = finals
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.vel, b.vel)
    assert np.array_equal(a.mass, b.mass)


def test_the_list_holds_every_pair_a_guard_reaches_until_the_next_rebuild(scenario):
    """The wall-fluid list reach (engine/passes.py ``wall_fluid_cut``) covers every fluid
    particle a guard can reach while no particle has moved half a skin: forces from the
    list built before a move of 0.49 skin equal, to the bit, those from a list that holds
    every wall-fluid pair within 30 um."""
    from turgor.engine.neighbours import build_neighbour_list
    from turgor.observe import guard_energy

    model, state = _stretched_cell(scenario, 1.0)
    rng = np.random.default_rng(8)
    t = model.topology
    wall = t.particle_kind == 1
    state.pos[wall] *= 2.0 + 0.3 * rng.random(wall.sum())[:, None]  # bonds 7.8-9 um
    fluid = np.flatnonzero(~wall)
    for n, b in enumerate(range(0, model.n_bonds, 2)):
        mid = 0.5 * (state.pos[t.bond_a[b]] + state.pos[t.bond_b[b]])
        d = (1.5 + 0.6 * rng.random()) * 1e-6  # about the guard's reach, 1.75 um
        state.pos[fluid[n]] = mid * (1.0 - d / np.hypot(*mid))
    eng = Engine(model, state)
    assert eng.cut_wf() > eng.cut_w
    step = rng.normal(size=state.pos.shape)
    step *= 0.49 * eng.skin / np.hypot(*step.T).max()
    state.pos += step
    assert guard_energy(model, state) > 0.0  # guards act
    eng.refresh()  # with the list of before the move
    from_list = eng.work.force.copy()
    forces = {}
    for reach in (30e-6, eng.cut_w):
        eng.nl = build_neighbour_list(
            state.pos, t.particle_kind, t.particle_cell, eng.cut_ff, eng.cut_w, reach, eng.skin
        )
        eng.refresh()
        forces[reach] = eng.work.force.copy()
    assert np.array_equal(from_list, forces[30e-6])
    assert not np.array_equal(from_list, forces[eng.cut_w])  # the wider reach is needed
