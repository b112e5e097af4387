"""The integrator loop and the :class:`Engine` that owns the work buffers.

One step (docs/model.md section 8, kick-drift leapfrog; the density is advanced with the new
half-step velocity, like the position):

    geometry(x_n) -> EOS(rho*_n, h_n) -> F_n, v_{n+1/2} = v_{n-1/2} + dt F_n / m
    -> each cell's turgor (its fluid's load on its wall at x_n)
    -> d rho*/dt (x_n, v_{n+1/2}), dm/dt (eq 7 with that turgor) -> x_{n+1}, rho*_{n+1}, m_{n+1}

One-pass (``engine.integrator``): d rho*/dt's pair sum comes from the force pass, at
``v_est = v_{n-1/2} + dt (2 F_{n-1} - F_{n-2}) / m``, which :func:`drift` extrapolates.

``advance`` runs many steps inside compiled code; Python sees the state only between
chunks, where protocols and observers act.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numba
import numpy as np
from numba import njit

from ..model import FLUID, Model
from ..physics.fluid import sound_speed
from ..state import State
from .neighbours import build_neighbour_list
from .passes import (
    BREAK_CRACK,
    BREAK_LAMELLA,
    BREAK_SEPARATION,
    BREAK_TRIANGLE,
    cell_geometry,
    cell_means,
    cell_turgor,
    continuity,
    crack_outflow,
    drift,
    equation_of_state,
    fail_bonds,
    force_kick,
    plate_totals,
    reads_cell_means,
    wall_fluid_cut,
)
from .shell_pass import shell_forces
from .threads import choose_threads, sigint_deferred

OK = 0
UNSTABLE = 1
# the break log's kinds by name (engine/passes.py)
BREAK_KINDS = {
    BREAK_SEPARATION: "separation",
    BREAK_LAMELLA: "lamella",
    BREAK_CRACK: "crack",
    BREAK_TRIANGLE: "triangle",
}


class SimulationUnstable(RuntimeError):
    """The run went unstable; the message says what, when and where."""


class Work(NamedTuple):
    """Buffers the passes write each step (allocated once, never inside the step)."""

    vel_new: np.ndarray  # (N, dim) m/s
    force: np.ndarray  # (N, dim) N
    rho: np.ndarray  # (N,) kg/m^3
    press: np.ndarray  # (N,) Pa
    p_over_rho2: np.ndarray  # (N,) P / rho^2, Pa m^6/kg^2
    drho_star: np.ndarray  # (N,) kg/(m^2 s)
    dmass: np.ndarray  # (N,) kg/s
    pos_at_build: np.ndarray  # (N, dim) m, positions when the list was built
    cell_perimeter: np.ndarray  # (n_cells,) m
    cell_area: np.ndarray  # (n_cells,) m^2
    cell_depth: np.ndarray  # (n_cells,) m
    cell_surface: np.ndarray  # (n_cells,) m^2
    plate_push: np.ndarray  # (N, 2) N, push of the bottom and the top plate on each particle
    wall_load: np.ndarray  # (N,) N, outward push of its own cell's fluid on a wall particle
    cell_turgor: np.ndarray  # (n_cells,) Pa, the cell's turgor: its wall load per wall area
    turgor_mean: np.ndarray  # (n_cells,) Pa, cell_turgor averaged over the steps of a run()
    vel_est: np.ndarray  # (N, dim) m/s, v_{n+1/2} extrapolated (one-pass only)
    force_prev: np.ndarray  # (N, dim) N, F_{n-1} (one-pass only)
    drho_pairs: np.ndarray  # (N,) kg/(m^2 s), the pair sum of d rho*/dt (one-pass only)
    ddrain: np.ndarray  # (N,) kg/s, the mass each fluid particle loses through its cell's cracks
    cell_drain: np.ndarray  # (n_cells,) kg/s, each cell's sap outflow through its cracks
    # (2,): the top plate's velocity (m/s; an impactor's, which the step updates) and the
    # work it has done on the tissue (J, summed per step; docs/model.md 7)
    plate_motion: np.ndarray
    # the shell's triangles (3D; none in 2D): membrane forces on their nodes (N, 3 per
    # node), area vectors (m^2, outward, twice the area) and principal stretches
    tri_force: np.ndarray  # (n_tri, 9)
    tri_normal: np.ndarray  # (n_tri, 3)
    tri_stretch: np.ndarray  # (n_tri, 2)
    # (n_tri, 6): each triangle's centroid (m), its nodes' RMS spread (m) and its face
    # guard's weight and dw/drho (1/m) (physics/contact.py face_shape)
    tri_face: np.ndarray


class FailureReference(NamedTuple):
    """What the failure laws compare with (docs/model.md 5): every wall bond's length
    and every lamella bond's tension at the end of inflation, set when a press begins
    (:meth:`Engine.set_failure_reference`)."""

    bond_length: np.ndarray  # (n_bonds,) m, l_turgid
    lamella_tension: np.ndarray  # (n_lamella,) N, F_eq
    tri_stretch: np.ndarray  # (n_tri,) a 3D shell's triangles' lambda_1 at turgor


class BreakLog(NamedTuple):
    """The failure events during one :meth:`Engine.run`, in the order they happened (a
    wall bond cracks and separates at most once each, a lamella bond breaks once, so the
    capacity is twice the wall bonds and the lamella bonds)."""

    count: np.ndarray  # (1,) int64
    step: np.ndarray  # (cap,) int64: the step of the run() call, from 0
    kind: np.ndarray  # (cap,) int8: engine/passes.py BREAK_SEPARATION, _LAMELLA, _CRACK
    bond: np.ndarray  # (cap,) int64: the bond's index among its kind
    x: np.ndarray  # (cap,) m: the bond's midpoint (a triangle's centroid)
    y: np.ndarray  # (cap,) m
    gap: np.ndarray  # (cap,) m: plate gap at that step
    z: np.ndarray  # (cap,) m (3D; 0 in the slab)


def make_break_log(capacity: int) -> BreakLog:
    return BreakLog(
        np.zeros(1, dtype=np.int64),
        np.zeros(capacity, dtype=np.int64),
        np.zeros(capacity, dtype=np.int8),
        np.zeros(capacity, dtype=np.int64),
        np.zeros(capacity),
        np.zeros(capacity),
        np.zeros(capacity),
        np.zeros(capacity),
    )


def make_work(n: int, n_cells: int, dim: int = 2, n_tri: int = 0) -> Work:
    """The step's buffers for ``n`` particles in ``dim`` dimensions, ``n_cells`` cells
    and ``n_tri`` shell triangles."""
    zd = lambda: np.zeros((n, dim))  # noqa: E731
    z2 = lambda: np.zeros((n, 2))  # noqa: E731
    z1 = lambda: np.zeros(n)  # noqa: E731
    zc = lambda: np.zeros(n_cells)  # noqa: E731
    return Work(
        zd(),
        zd(),
        z1(),
        z1(),
        z1(),
        z1(),
        z1(),
        zd(),
        zc(),
        zc(),
        zc(),
        zc(),
        z2(),
        z1(),
        zc(),
        zc(),
        zd(),
        zd(),
        z1(),
        z1(),
        zc(),
        np.zeros(2),
        np.zeros((n_tri, 9)),
        np.zeros((n_tri, 3)),
        np.zeros((n_tri, 2)),
        np.zeros((n_tri, 6)),
    )


@njit(cache=True)
def compute_forces(
    dt, pos, vel, rho_star, mass, alive, crack, lam_alive, open_depth, plate_y, topo, p, w, nl
):
    """Stages 1-3: geometry, EOS, forces and kick (``w.force``, ``w.vel_new``).
    Returns the compressive force on the (top, bottom) plate, N."""
    cell_geometry(
        pos,
        topo,
        p,
        alive,
        open_depth,
        w.cell_perimeter,
        w.cell_area,
        w.cell_depth,
        w.cell_surface,
    )
    if topo.tri_nodes.shape[0] > 0:
        shell_forces(pos, topo, p, alive, w.tri_force, w.tri_normal, w.tri_stretch, w.tri_face)
    equation_of_state(
        rho_star,
        topo.particle_kind,
        topo.particle_cell,
        w.cell_depth,
        open_depth,
        p,
        w.rho,
        w.press,
        w.p_over_rho2,
    )
    force_kick(
        dt,
        nl,
        pos,
        vel,
        w.vel_est,
        mass,
        w.rho,
        w.p_over_rho2,
        w.cell_depth,
        alive,
        crack,
        lam_alive,
        topo,
        p,
        plate_y,
        w.force,
        w.vel_new,
        w.plate_push,
        w.wall_load,
        w.drho_pairs,
        (w.tri_force, w.tri_normal, w.tri_face),
    )
    cell_turgor(
        w.wall_load,
        topo.particle_kind,
        topo.particle_cell,
        w.cell_perimeter,
        w.cell_depth,
        w.cell_turgor,
    )
    if p.plates:
        return plate_totals(w.plate_push)
    return 0.0, 0.0


@njit(cache=True)
def advance(
    n_steps,
    dt,
    pos,
    vel,
    rho_star,
    mass,
    alive,
    crack,
    lam_alive,
    open_depth,
    sap_osmotic,
    sap_drained,
    plate_y,
    topo,
    p,
    w,
    nl,
    ref,
    log,
    cut_ff,
    cut_w,
    skin,
    v_limit,
):
    """Run up to ``n_steps`` steps. Returns (status, steps done, neighbour list, list
    rebuilds, mean force on the top plate, on the bottom plate); ``w.turgor_mean`` gets
    each cell's turgor averaged over the steps (like the plate forces). Stops early, with
    status UNSTABLE, at the first step that leaves a non-finite or too-large velocity.
    The top plate moves by ``p.plate_v dt`` per step, or, with ``p.impactor_mass`` > 0,
    as an impactor of that mass (kg) from the velocity ``w.plate_motion[0]``, slowed by
    the tissue's push: ``v += dt F_top / M``, then ``y += dt v``; ``w.plate_motion[1]``
    sums the plate's work ``-dt F_top (v_old + v_new) / 2``, which is the impactor's
    kinetic energy lost to round-off. With a failure law on, each step
    starts with the failure events at its positions (:func:`fail_bonds`, into ``log``);
    while a wall bond is cracked, the cells drain through their cracks
    (:func:`crack_outflow`, after the forces give each cell's turgor)."""
    n_cells = w.cell_area.shape[0]
    half_skin2 = 0.25 * skin * skin
    rebuilds = 0
    sum_top = 0.0
    sum_bottom = 0.0
    w.turgor_mean[:] = 0.0
    failing = p.rupture or p.debond
    no_means = np.zeros(n_cells)
    cracked = 0  # cracked wall bonds: while there are any, the cells drain through them
    for b in range(crack.shape[0]):
        if alive[b] and crack[b] > 0.0:
            cracked += 1
    w.cell_drain[:] = 0.0
    for step in range(n_steps):
        if failing:
            cracked = fail_bonds(
                step,
                dt,
                pos,
                alive,
                crack,
                lam_alive,
                open_depth,
                w.cell_depth,
                plate_y,
                topo,
                p,
                ref,
                log,
            )
        f_top, f_bottom = compute_forces(
            dt,
            pos,
            vel,
            rho_star,
            mass,
            alive,
            crack,
            lam_alive,
            open_depth,
            plate_y,
            topo,
            p,
            w,
            nl,
        )
        if cracked > 0:
            crack_outflow(
                pos, alive, crack, lam_alive, open_depth, topo, p, w.cell_turgor, w.cell_drain
            )
        elif w.cell_drain.any():
            w.cell_drain[:] = 0.0
        sum_top += f_top
        sum_bottom += f_bottom
        v_plate = p.plate_v
        if p.plates:
            v_mid = v_plate
            if p.impactor_mass > 0.0:  # an impactor, slowed by the tissue's push (docs/model.md 7)
                v_old = w.plate_motion[0]
                v_plate = v_old + dt * f_top / p.impactor_mass
                w.plate_motion[0] = v_plate
                v_mid = 0.5 * (v_old + v_plate)
            w.plate_motion[1] -= dt * v_mid * f_top  # its work: exactly its kinetic energy lost
        for c in range(n_cells):
            w.turgor_mean[c] += w.cell_turgor[c]
        cell_rho = no_means  # not read: skip the serial loop
        if reads_cell_means(p):
            _, cell_rho = cell_means(
                topo.particle_kind, topo.particle_cell, w.press, w.rho, n_cells
            )
        continuity(
            nl,
            pos,
            w.vel_new,
            mass,
            w.rho,
            w.press,
            rho_star,
            w.cell_surface,
            w.cell_turgor,
            cell_rho,
            w.cell_drain,
            open_depth,
            topo,
            p,
            w.drho_pairs,
            w.drho_star,
            w.dmass,
            w.ddrain,
            w.tri_normal,
        )
        max_d2, bad = drift(
            dt,
            pos,
            vel,
            w.vel_new,
            rho_star,
            mass,
            w.drho_star,
            w.dmass,
            w.ddrain,
            sap_osmotic,
            sap_drained,
            w.pos_at_build,
            v_limit,
            p,
            w.force,
            w.force_prev,
            w.vel_est,
        )
        if p.plates:
            plate_y[1] += dt * v_plate
        if bad > 0:
            w.turgor_mean[:] = w.turgor_mean / (step + 1)
            return UNSTABLE, step + 1, nl, rebuilds, sum_top / (step + 1), sum_bottom / (step + 1)
        if max_d2 > half_skin2:
            cut_wf = wall_fluid_cut(pos, topo, alive, p, cut_w, skin)
            nl = build_neighbour_list(
                pos,
                topo.particle_kind,
                topo.particle_cell,
                cut_ff,
                cut_w,
                cut_wf,
                skin,
                nl.pair_vg.dtype,
                nl.bounds.shape[0] - 1,
            )
            w.pos_at_build[:] = pos
            rebuilds += 1
    n = max(n_steps, 1)
    w.turgor_mean[:] = w.turgor_mean / n
    return OK, n_steps, nl, rebuilds, sum_top / n, sum_bottom / n


def _point(x: np.ndarray) -> str:
    """A position for a message, ``(x, y)`` or ``(x, y, z)`` in m."""
    return "(" + ", ".join(f"{v:.4g}" for v in x) + ")"


def check_dimension(model: Model, state: State) -> int:
    """The state's dimension (the columns of its positions), checked: 2, or 3 for a 3D
    fluid whose wall particles are the nodes of triangulated shells, without failure
    laws (the shell's are not in the step yet). Raises ValueError otherwise."""
    dim = state.pos.shape[1] if state.pos.ndim == 2 else 0
    if dim not in (2, 3):
        raise ValueError(f"state.pos has shape {state.pos.shape}: positions are (N, 2) or (N, 3)")
    if state.vel.shape != state.pos.shape:
        raise ValueError(f"state.vel has shape {state.vel.shape}, state.pos {state.pos.shape}")
    t, p = model.topology, model.params
    if dim == 3:
        nodes = np.zeros(len(t.particle_kind), dtype=bool)
        nodes[t.tri_nodes.ravel()] = True
        stray = (t.particle_kind != FLUID) & ~nodes
        if stray.any():
            raise ValueError(
                f"a 3D state with {int(stray.sum())} wall particle(s) in no shell triangle "
                f"(first: {int(np.flatnonzero(stray)[0])}): a 3D wall is a triangulated shell"
            )
        if model.n_bonds or p.debond:
            raise ValueError(
                "a 3D state with ring bonds or debonding on: in 3D the wall is a shell of "
                "triangles, and its lamella's debonding is not in the step yet"
            )
    elif model.n_triangles:
        raise ValueError(f"a 2D state with {model.n_triangles} shell triangles")
    return dim


class Engine:
    """Advances a :class:`State` under a :class:`Model`.

    The engine holds no physics of its own and knows nothing of protocols or observers:
    they read ``engine.state`` (and the per-cell buffers in ``engine.work``) between
    calls to :meth:`run`. Changing ``engine.model`` (e.g. a new L_p) takes effect at the
    next call.
    """

    def __init__(
        self,
        model: Model,
        state: State,
        dt: float | None = None,
        skin: float = 1e-6,
        threads: int = 0,
        v_limit: float | None = None,
    ):
        self.model = model
        self.dim = check_dimension(model, state)
        sizes = {
            "cell_open_depth": model.n_cells,
            "bond_crack": model.n_bonds,
            "sap_osmotic": model.n_particles,
            "sap_drained": model.n_particles,
        }
        for name, n in sizes.items():  # a builder's state: all intact, nothing exchanged
            if len(getattr(state, name)) != n:
                setattr(state, name, np.zeros(n))
        if len(state.tri_alive) != model.n_triangles:
            state.tri_alive = np.ones(model.n_triangles, dtype=np.bool_)
        self.state = state
        p = model.params
        self.dt = dt if dt is not None else model.time_step()
        self.skin = skin
        self.pair_dtype = np.float64  # of the per-entry pair terms (benchmarks/precision.py)
        self.cut_ff = 2.0 * p.s
        self.cut_w = max(p.r0_wf, p.r0_ww, p.r0_cc)
        self.v_limit = v_limit if v_limit is not None else 0.5 * sound_speed(p.kappa, p.rho0)
        self.threads = choose_threads(model.n_particles, threads)
        # the chunks the fluid pairs are scattered by, one per thread (engine/neighbours.py;
        # any number gives the same results to the bit)
        self.list_chunks = self.threads
        self.work = make_work(model.n_particles, model.n_cells, self.dim, model.n_triangles)
        t = model.topology
        self.failure_ref = FailureReference(
            t.bond_l0.copy(), np.zeros(model.n_lamella), np.ones(model.n_triangles)
        )
        self.break_log = make_break_log(2 * model.n_bonds + model.n_lamella + model.n_triangles)
        self.breaks: list[tuple] = []  # (step, time, kind, bond, x, y, gap), not yet taken
        lo, hi = state.pos.min(axis=0), state.pos.max(axis=0)
        # a particle this far from the start box has escaped (checked after each run)
        self.escape_box = (lo - 10 * (hi - lo).max(), hi + 10 * (hi - lo).max())
        self.rebuilds = 0
        self.plate_force_top = 0.0  # N, mean over the last run() call
        self.plate_force_bottom = 0.0
        self.wall_time = 0.0
        self.steps_run = 0
        self._build_list()
        self.refresh()
        self.estimate_velocity()
        self.run(0)  # compile (or load from cache) now, so wall_time measures stepping only
        self.wall_time = 0.0

    STATE_ARRAYS = (
        "pos",
        "vel",
        "rho_star",
        "mass",
        "bond_alive",
        "plate_y",
        "lamella_alive",
        "cell_open_depth",
        "bond_crack",
        "sap_osmotic",
        "sap_drained",
        "tri_alive",
    )

    def estimate_velocity(self) -> None:
        """Start the one-pass scheme's extrapolated velocity afresh from the state and the
        forces now: ``v_est = v_{n-1/2} + dt F_n / m`` (m/s), which is then the exact
        half-step velocity. Later steps extrapolate the force from the last two steps,
        ``v_est = v_{n-1/2} + dt (2 F_{n-1} - F_{n-2}) / m`` (:func:`drift`)."""
        s, w, p = self.state, self.work, self.model.params
        w.vel_est[:] = s.vel + self.dt * w.force / s.mass[:, None] - self.dt * p.drag * s.vel
        w.force_prev[:] = w.force

    @property
    def wall_alive(self) -> np.ndarray:
        """The wall elements' intact flags, as the step reads them (its ``alive``): the
        slab's wall bonds', a 3D shell's triangles'."""
        return self.state.tri_alive if self.dim == 3 else self.state.bond_alive

    def set_failure_reference(self) -> None:
        """Take the state now as the turgid reference of the failure laws: each wall
        bond's length (m), each lamella bond's tension (N) and each shell triangle's
        larger principal stretch ``lambda_1``."""
        from ..observe import lamella_forces, triangle_stretch_tension

        s, t = self.state, self.model.topology
        length = np.linalg.norm(s.pos[t.bond_b] - s.pos[t.bond_a], axis=1)
        lam, _ = triangle_stretch_tension(s.pos, t, self.model.params)
        self.failure_ref = FailureReference(
            length, lamella_forces(self.model, s), np.ascontiguousarray(lam[:, 0])
        )

    def rupture_wall_bond(self, bond: int, crack: float | None = None) -> None:
        """Rupture wall bond ``bond`` by hand (a cut), as the failure laws would: a crack
        of length ``crack`` (m; default the flaw size under the crack law), or, under the
        literal law or for ``crack >= z0`` (a cut through the depth), a separation,
        which opens its cell. Takes effect at the next step (forces refreshed now)."""
        s, p = self.state, self.model.params
        a = (p.flaw if p.crack_law else p.z0) if crack is None else crack
        if a >= p.z0:
            s.bond_alive[bond] = False
            s.bond_crack[bond] = p.z0
            c = self.model.topology.bond_cell[bond]
            if s.cell_open_depth[c] == 0.0:
                s.cell_open_depth[c] = self.work.cell_depth[c]
        else:
            s.bond_crack[bond] = a
        self.refresh()

    def remove_triangles(self, triangles: np.ndarray) -> None:
        """Remove a 3D shell's ``triangles`` (indices) by hand, a hole cut as the failure
        pass would leave it: no force, no guard, no area; their cells open, and a node
        left with no triangle is free. Takes effect at the next step (forces refreshed
        now); nothing is logged to breaks.csv."""
        s, t = self.state, self.model.topology
        s.tri_alive[triangles] = False
        for c in np.unique(t.tri_cell[triangles]):
            if s.cell_open_depth[c] == 0.0:
                s.cell_open_depth[c] = 1.0  # a 3D cell's depth (passes._remove_triangle)
        self.refresh()

    def take_breaks(self) -> list[tuple]:
        """The failure events since the last call: (step, time s, kind 'crack' |
        'separation' | 'lamella' | 'triangle', bond (or triangle), midpoint (a
        triangle's centroid) x, y m, plate gap m, z m) each, in the order they
        happened."""
        out, self.breaks = self.breaks, []
        return out

    def checkpoint(self) -> dict:
        """What a bitwise-identical continuation needs: the state, the positions the
        neighbour list was built at (so the same list, and the same later rebuilds,
        come back), the time step and the parameters in force. Arrays and scalars."""
        s = self.state
        out: dict = {f"state.{k}": getattr(s, k).copy() for k in self.STATE_ARRAYS}
        out["engine.pos_at_build"] = self.work.pos_at_build.copy()
        out["engine.vel_est"] = self.work.vel_est.copy()
        out["engine.force_prev"] = self.work.force_prev.copy()
        out["engine.failure_bond_length"] = self.failure_ref.bond_length.copy()
        out["engine.failure_lamella_tension"] = self.failure_ref.lamella_tension.copy()
        out["engine.failure_tri_stretch"] = self.failure_ref.tri_stretch.copy()
        out["scalars"] = {
            "time": s.time,
            "step": s.step,
            "dt": self.dt,
            "rebuilds": self.rebuilds,
            "params": self.model.params._asdict(),
        }
        return out

    def restore(self, data: dict) -> None:
        """Continue from :meth:`checkpoint` output (of an engine on the same model)."""
        s = self.state
        for k in self.STATE_ARRAYS:
            if k == "tri_alive" and f"state.{k}" not in data:  # written before 3D failure
                continue
            a = np.asarray(data[f"state.{k}"])
            if a.shape != getattr(s, k).shape:
                raise ValueError(
                    f"checkpoint {k}: shape {a.shape}, model has {getattr(s, k).shape}"
                )
            getattr(s, k)[...] = a
        if "engine.failure_bond_length" in data:
            self.failure_ref = FailureReference(
                np.array(data["engine.failure_bond_length"], dtype=float),
                np.array(data["engine.failure_lamella_tension"], dtype=float),
                np.array(
                    data.get("engine.failure_tri_stretch", np.ones(self.model.n_triangles)),
                    dtype=float,
                ),
            )
        sc = data["scalars"]
        s.time, s.step = float(sc["time"]), int(sc["step"])
        self.dt, self.rebuilds = float(sc["dt"]), int(sc["rebuilds"])
        self.model = self.model.with_params(**sc["params"])
        built_at = np.ascontiguousarray(data["engine.pos_at_build"])
        self._build_list(built_at)
        self.refresh()
        if "engine.vel_est" in data:
            self.work.vel_est[:] = np.asarray(data["engine.vel_est"])
            self.work.force_prev[:] = np.asarray(data["engine.force_prev"])
        else:
            self.estimate_velocity()
        self.work.turgor_mean[:] = self.work.cell_turgor

    def rebuild(self) -> None:
        """Rebuild the neighbour list and derived buffers after the state was replaced."""
        self._build_list()
        self.refresh()
        self.estimate_velocity()
        self.work.turgor_mean[:] = self.work.cell_turgor

    def _build_list(self, at: np.ndarray | None = None) -> None:
        """The neighbour list of the positions ``at`` (default: the state's now)."""
        t = self.model.topology
        at = self.state.pos if at is None else at
        self.nl = build_neighbour_list(
            at, t.particle_kind, t.particle_cell, self.cut_ff, self.cut_w, self.cut_wf(at),
            self.skin, self.pair_dtype, self.list_chunks,
        )  # fmt: skip
        self.work.pos_at_build[:] = at

    def cut_wf(self, at: np.ndarray | None = None) -> float:
        """The wall-fluid list reach for positions ``at`` (m; engine/passes.py
        ``wall_fluid_cut``)."""
        at = self.state.pos if at is None else at
        m = self.model
        return wall_fluid_cut(at, m.topology, self.wall_alive, m.params, self.cut_w, self.skin)

    def refresh(self) -> None:
        """Bring the derived buffers (geometry, rho, P, forces) up to date with the state:
        one force evaluation at the current state, no step."""
        s = self.state
        numba.set_num_threads(self.threads)
        compute_forces(
            0.0,
            s.pos,
            s.vel,
            s.rho_star,
            s.mass,
            self.wall_alive,
            s.bond_crack,
            s.lamella_alive,
            s.cell_open_depth,
            s.plate_y,
            self.model.topology,
            self.model.params,
            self.work,
            self.nl,
        )

    def run(self, n_steps: int) -> None:
        """Advance ``n_steps`` steps; raise :class:`SimulationUnstable` with a diagnosis. A
        Ctrl-C meanwhile is raised (``KeyboardInterrupt``) once the steps are done and
        counted (:func:`sigint_deferred`)."""
        with sigint_deferred():
            self._run(n_steps)

    def _run(self, n_steps: int) -> None:
        s = self.state
        numba.set_num_threads(self.threads)
        t0 = time.perf_counter()
        status, done, self.nl, reb, self.plate_force_top, self.plate_force_bottom = advance(
            n_steps,
            self.dt,
            s.pos,
            s.vel,
            s.rho_star,
            s.mass,
            self.wall_alive,
            s.bond_crack,
            s.lamella_alive,
            s.cell_open_depth,
            s.sap_osmotic,
            s.sap_drained,
            s.plate_y,
            self.model.topology,
            self.model.params,
            self.work,
            self.nl,
            self.failure_ref,
            self.break_log,
            self.cut_ff,
            self.cut_w,
            self.skin,
            self.v_limit,
        )
        self.wall_time += time.perf_counter() - t0
        if done == 0:
            self.work.turgor_mean[:] = self.work.cell_turgor
        self.rebuilds += reb
        self._collect_breaks(s.step, s.time)
        s.step += done
        self.steps_run += done
        s.time += done * self.dt
        if status != OK:
            raise SimulationUnstable(self.diagnose())
        out = np.any((s.pos < self.escape_box[0]) | (s.pos > self.escape_box[1]), axis=1)
        if out.any():
            i = int(np.flatnonzero(out)[0])
            raise SimulationUnstable(
                f"unstable at step {s.step} (t = {s.time:.4g} s): {int(out.sum())} particle(s) "
                f"escaped far from the system (more than 10 system sizes); first: particle "
                f"{i} ({self._describe(i)}) at {_point(s.pos[i])} m"
            )
        self.refresh()

    def _collect_breaks(self, step0: int, time0: float) -> None:
        log = self.break_log
        for k in range(int(log.count[0])):
            n = int(log.step[k])
            kind = BREAK_KINDS[int(log.kind[k])]
            self.breaks.append(
                (
                    step0 + n,
                    time0 + n * self.dt,
                    kind,
                    int(log.bond[k]),
                    float(log.x[k]),
                    float(log.y[k]),
                    float(log.gap[k]),
                    float(log.z[k]),
                )
            )
        log.count[0] = 0

    def diagnose(self) -> str:
        """Describe the worst particle of an unstable state."""
        s = self.state
        speed = np.sqrt((s.vel * s.vel).sum(axis=1))
        bad = ~np.isfinite(speed) | (speed >= self.v_limit)
        i = int(np.flatnonzero(bad)[0]) if bad.any() else int(np.nanargmax(speed))
        v = float(speed[i]) if np.isfinite(speed[i]) else float("inf")
        acoustic = self.model.time_step_limits(v_max=min(v, 1e30))["acoustic"]
        return (
            f"unstable at step {s.step} (t = {s.time:.4g} s): {int(bad.sum())} particle(s) "
            f"with a non-finite speed or one above the limit {self.v_limit:.3g} m/s; first: "
            f"particle {i} ({self._describe(i)}) at {_point(s.pos[i])} m, "
            f"speed {speed[i]:.4g} m/s, at which the acoustic time-step limit is "
            f"{acoustic:.3g} s. Time step {self.dt:.3g} s; limits at rest: "
            + ", ".join(f"{k} {v:.3g}" for k, v in self.model.time_step_limits().items())
        )

    def _describe(self, i: int) -> str:
        t = self.model.topology
        kind = "fluid" if t.particle_kind[i] == FLUID else "wall"
        return f"{kind}, cell {int(t.particle_cell[i])}"

    def synchronized_velocity(self) -> np.ndarray:
        """``v_n = v_{n-1/2} + (dt/2) F_n / m`` (m/s): the velocity at the same time as the
        positions, for energy accounting (the state holds the half-step velocity)."""
        return self.state.vel + 0.5 * self.dt * self.work.force / self.state.mass[:, None]

    @property
    def particle_steps_per_s(self) -> float:
        return self.steps_run * self.model.n_particles / max(self.wall_time, 1e-12)
