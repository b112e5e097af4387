"""Pressing between two plates (paper 3.1-3.2, docs/model.md section 7).

The bottom plate is fixed at the lowest wall particle, the top plate starts at the
highest one and moves down at ``speed`` until the strain ``(X - gap)/X`` reaches
``max_strain`` (``X`` the initial gap). Plates push wall particles, and fluid
particles that have left their cell (the engine's force pass). The same
protocol is the quasi-static compression (a plate speed low enough that the force no
longer depends on it; see docs/validation.md for the rate check) and the impact (5 m/s).

With ``ramp_strain > 0`` the top plate starts from rest and reaches ``speed`` smoothly,
``v(t) = speed (1 - cos(pi t / T)) / 2`` for ``t < T = 2 ramp_strain X / speed`` (it has
then moved ``ramp_strain X``): a quasi-static press started at full speed sets the
tissue ringing (a sudden start is an impact), a smooth start does not. The speed is
held over each record's steps at its value at the middle of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..config import FailureConfig, PlatesConfig
from ..engine import Engine
from ..model import FLUID, WALL
from ..observe import (
    CELL_STATES,
    cell_mean_stretch,
    cell_states,
    escaped_fluid,
    freed_nodes,
    kinetic_energy,
    sap_ledger,
    state_counts,
    wall_bond_states,
    wall_stretch,
)
from ..physics.failure import slit_outflow
from ..physics.fluid import sound_speed
from ..plausibility import MAX_MACH, RATE_CONVERGED_SPEED
from .base import Record, Stage

# strain below which a free cell may still be settling onto the bottom plate
CONTACT_NOTE_FROM_STRAIN = 0.02
# the sap accounting of every record, and of the summary at the press's end
SAP_KEYS = (
    "drained_sap_fraction",
    "osmotic_exchange_fraction",
    "escaped_fluid_fraction",
    "cracked_wall_bonds",
    "separated_wall_bonds",
    "broken_wall_bonds",
)
# the cells by what their walls have become (observe.cell_states), in every record and
# in the summary at the press's end
STATE_KEYS = tuple(f"{name}_cells" for name in CELL_STATES)
# a record's measures that only wall rupture makes (NaN while it is off) ...
# a 3D shell's failure, in its records and summary (with wall rupture on)
SHELL_FAILURE_KEYS = ("removed_triangles", "freed_nodes", "hole_area")
WALL_MEASURES = (
    "drained_sap_fraction",
    "escaped_fluid_fraction",
    "cracked_wall_bonds",
    "separated_wall_bonds",
    "broken_wall_bonds",
    "ruptured_cells",
    *STATE_KEYS,
)
# ... and those only lamella debonding makes
LAMELLA_MEASURES = ("failed_bond_fraction",)


@dataclass
class PressResult:
    records: list[Record]
    gap0: float  # m, initial plate gap X
    width0: float  # m, initial width of the tissue
    time: float = 0.0  # s of simulated pressing
    steps: int = 0
    notes: list[str] = field(default_factory=list)
    fluid_mass_change: float = 0.0  # relative change of the total fluid mass
    dt_limits: dict = field(default_factory=dict)  # s, the press's time-step limits
    impact: dict = field(default_factory=dict)  # an impactor's measures (impact_summary)
    hole: dict = field(default_factory=dict)  # a 3D burst's outflow (hole_outflow)

    def summary(self) -> dict:
        recs = self.records
        return {
            "press_time": self.time,
            "press_steps": self.steps,
            "press_dt": self.time / self.steps if self.steps else 0.0,
            "press_dt_limits": self.dt_limits,
            "max_strain": float(max(r["strain"] for r in recs)),
            "initial_gap": self.gap0,
            "initial_width": self.width0,
            "peak_force_top": float(max(r["force_top"] for r in recs)),
            "peak_force_bottom": float(max(r["force_bottom"] for r in recs)),
            "final_force_top": recs[-1]["force_top"],
            "final_force_bottom": recs[-1]["force_bottom"],
            "final_ke_ratio": recs[-1]["ke_ratio"],
            "final_max_stretch": recs[-1]["max_stretch"],
            "final_max_turgid_stretch": recs[-1]["max_turgid_stretch"],
            "fluid_mass_change": self.fluid_mass_change,
            **{k: recs[-1][k] for k in (*SAP_KEYS, *STATE_KEYS)},
            **{k: recs[-1][k] for k in SHELL_FAILURE_KEYS if k in recs[-1]},
            **self.hole,
            **self.impact,
            "notes": self.notes,
        }


def hole_outflow(recs: list[dict], sap_volume0: float) -> dict[str, float]:
    """A 3D burst's outflow, measured against the crack law's: from the first record
    with a hole to the last, the sap's mean escape rate (m^3/s: the escaped fraction's
    rise times ``sap_volume0``, the sap's volume at ``rho0`` when the press began) and
    the mean of ``hole_outflow_predicted`` over those records; nothing without a hole."""
    holed = [r for r in recs if r.get("hole_area", 0.0) > 0.0]
    if len(holed) < 2:
        return {}
    first, last = holed[0], holed[-1]
    span = last["press_time"] - first["press_time"]
    rise = last["escaped_fluid_fraction"] - first["escaped_fluid_fraction"]
    return {
        "hole_outflow_measured": rise * sap_volume0 / span,
        "hole_outflow_predicted_mean": float(np.mean([r["hole_outflow_predicted"] for r in holed])),
    }


def gap_records(strain: np.ndarray, force: np.ndarray, after: float) -> list[tuple[int, int]]:
    """Record indices ``(lost, regained)`` of the intervals beyond strain ``after`` over
    which ``force`` was zero once it had been positive; ``regained`` is -1 if contact
    never came back."""
    gaps: list[tuple[int, int]] = []
    touched = False
    lost = None
    for k, (e, f) in enumerate(zip(strain, force, strict=True)):
        if f > 0.0:
            if lost is not None:
                gaps.append((lost, k))
                lost = None
            touched = True
        elif touched and lost is None and e > after:
            lost = k
    if lost is not None:
        gaps.append((lost, -1))
    return gaps


def contact_gaps(strain: np.ndarray, force: np.ndarray, after: float) -> list[tuple[float, float]]:
    """Strain intervals ``(lost, regained)`` beyond ``after`` over which ``force`` was zero
    once it had been positive; ``regained`` is NaN if contact never came back."""
    return [
        (float(strain[a]), float(strain[b]) if b >= 0 else float("nan"))
        for a, b in gap_records(strain, force, after)
    ]


def lost_contact(records: list[dict], x: str = "strain") -> dict[str, list[tuple[float, float]]]:
    """The intervals of the records' ``x`` (strain, or press_time) over which each plate
    lost the contact it had made (``{"bottom": [...], "top": [...]}``, NaN for an end
    never regained; :func:`gap_records` from :data:`CONTACT_NOTE_FROM_STRAIN` on): its
    force is 0 there because nothing touches it, which the force plots shade."""
    strain = np.array([r["strain"] for r in records])
    xs = np.array([r[x] for r in records])
    out = {}
    for side in ("bottom", "top"):
        force = np.array([r[f"force_{side}"] for r in records])
        out[side] = [
            (float(xs[a]), float(xs[b]) if b >= 0 else float("nan"))
            for a, b in gap_records(strain, force, CONTACT_NOTE_FROM_STRAIN)
        ]
    return out


def contact_notes(
    strain: np.ndarray, force_bottom: np.ndarray, subject: str = "tissue"
) -> list[str]:
    """What the bottom-plate force series says about contact, in words that match it: one
    note, with every interval over which the ``subject`` ("tissue" or "cell") was off the
    bottom plate."""
    gaps = contact_gaps(strain, force_bottom, CONTACT_NOTE_FROM_STRAIN)
    if not gaps:
        return []
    spans = [
        f"{lost:.4f}-{back:.4f}" if np.isfinite(back) else f"{lost:.4f} to the end"
        for lost, back in gaps
    ]
    times = "once" if len(gaps) == 1 else f"{len(gaps)} times"
    end = (
        "; it did not come back by the end: nothing holds it there"
        if not np.isfinite(gaps[-1][1])
        else ""
    )
    return [
        f"the {subject} left the bottom plate {times}, over strain "
        + ", ".join(spans)
        + f"{end}: force_bottom = 0 there is no material response (shaded in the force plots)"
    ]


def fluid_speed_notes(strain: np.ndarray, v_fluid: np.ndarray, c: float) -> list[str]:
    """A note if a fluid particle went faster than ``MAX_MACH`` of the sound speed ``c``
    (m/s): the weakly compressible fluid's density error grows as (v/c)^2, about 1 % at
    0.1 c, so the flow there is outside the model's validity (walls are not counted)."""
    fast = np.nonzero(v_fluid > MAX_MACH * c)[0]
    if not len(fast):
        return []
    k = int(np.argmax(v_fluid))
    return [
        f"fluid particles faster than {MAX_MACH:g} of the sound speed ({MAX_MACH * c:.3g} m/s) "
        f"from strain {strain[fast[0]]:.4f}, up to {v_fluid[k]:.3g} m/s at strain "
        f"{strain[k]:.4f}: the weakly compressible fluid is outside its validity there "
        f"(density error about (v/c)^2 = {(v_fluid[k] / c) ** 2:.1%})"
    ]


def rate_notes(speed: float, ramp_strain: float) -> list[str]:
    """A note if a quasi-static press (one that ramps its plate up, ``ramp_strain`` > 0)
    runs faster than :data:`RATE_CONVERGED_SPEED` (m/s): its stress is not the
    rate-independent curve; the tissue rate check measures by how much."""
    if ramp_strain <= 0 or speed <= RATE_CONVERGED_SPEED:
        return []
    return [
        f"a quasi-static press at {speed:g} m/s, {speed / RATE_CONVERGED_SPEED:.3g}x the "
        f"rate-converged {RATE_CONVERGED_SPEED:g} m/s: its stress is not the rate-independent "
        "curve (how far it is at 1 m/s: docs/validation.md, the tissue rate check; "
        "tissue-compress-converged presses at the converged speed)"
    ]


def impact_summary(recs: list[dict], mass: float, v0: float, left: bool) -> dict:
    """An impactor's measures (docs/outputs.md): its ``impactor_mass`` (kg),
    ``impact_energy`` ``M v0^2 / 2`` (J), ``contact_time`` (s, from the first record
    with a force on the top plate to the last), ``rebound_speed`` (m/s, upward, when it
    left the tissue; NaN if not), ``restitution`` ``e = v_rebound / v0`` and
    ``impact_absorbed_energy`` ``M v0^2 (1 - e^2) / 2`` (J). ``left``: it left the tissue
    (else the run ended at plates.max_strain and the rebound is not known)."""
    t = np.array([r["press_time"] for r in recs])
    f = np.array([r["force_top"] for r in recs])
    on = np.nonzero(f > 0.0)[0]
    v_end = recs[-1]["plate_velocity"]
    rebound = v_end if left else float("nan")  # it left moving up: v_end > 0
    e = rebound / v0
    return {
        "impactor_mass": mass,
        "impact_energy": 0.5 * mass * v0**2,
        "contact_time": float(t[on[-1]] - t[on[0]]) if len(on) else 0.0,
        "rebound_speed": rebound,
        "restitution": e,
        "impact_absorbed_energy": 0.5 * mass * v0**2 * (1.0 - e**2),
        "impactor_left_tissue": left,
    }


def impactor_note(recs: list[dict], cfg: PlatesConfig) -> str:
    """Why an impact ended inside the tissue: the slab took less than the impactor's
    energy by ``plates.max_strain``."""
    last = recs[-1]
    return (
        f"the impactor was still moving down at {-last['plate_velocity']:.3g} m/s when the "
        f"press reached plates.max_strain = {cfg.max_strain:g}: the slab took "
        f"{last['plate_work'] * 1e6:.3g} uJ by then, less than the impactor brought; the "
        "impact is not over, so the rebound and the restitution are unknown (lower "
        "plates.impactor_areal_mass or the speed, or raise plates.max_strain)"
    )


def limit_point_notes(strain: np.ndarray, past: np.ndarray, limit: float) -> list[str]:
    """A note if any cell's mean wall stretch passed ``limit``, the wall law's limit-point
    stretch: a free cell stretched that far cannot hold its turgor (eq 15's tension rises
    too slowly), so such a cell is held only by the plates (and its neighbours)."""
    hit = np.nonzero(past > 0)[0]
    if not len(hit):
        return []
    return [
        f"cells past their wall's limit point (mean wall stretch above {limit:.3f}, where a "
        f"free cell can no longer hold its turgor) from strain {strain[hit[0]]:.4f}, at "
        f"most {int(past.max())} at once: they are held by the plates and, in a tissue, their "
        "neighbours"
    ]


class Press(Stage):
    """Move the top plate down at its speed to ``cfg.max_strain`` (or, with
    ``cfg.impactor_areal_mass``, let it fly as an impactor until it has left the tissue;
    ``impact_summary``), with the failure
    laws of ``failure`` on (each a switch). The failure events are kept in
    :attr:`breaks`, one tuple each: (time s from the press start, strain, kind 'crack',
    'separation' or 'lamella', bond, midpoint x, y m). Each record carries the sap
    accounting from the press start (docs/outputs.md): the fluid mass drained through
    cracks, gained by osmosis and escaped from every cell, over the fluid mass when the
    press began."""

    name = "press"
    CHECKPOINTED = (
        "gap0",
        "width0",
        "area0",
        "steps",
        "work",
        "t0",
        "step0",
        "notes",
        "lamella0",
        "fluid_mass0",
        "sap_volume0",
        "fluid_mass_end",
        "breaks",
        "ledger0",
        "v_plate",
        "impactor_mass",
        "touched",
        "left_tissue",
    )

    def __init__(
        self,
        cfg: PlatesConfig,
        failure: FailureConfig | None = None,
        limit_stretch: float = math.inf,
    ):
        super().__init__()
        self.cfg = cfg
        self.failure = failure if failure is not None else FailureConfig()
        # the wall law's limit-point stretch (plausibility.wall_limit_point), for the note
        self.limit_stretch = limit_stretch
        self.lamella0 = 0  # intact lamella bonds when the press began
        self.fluid_mass0 = 0.0  # kg, total fluid mass when the press began
        self.sap_volume0 = 0.0  # m^3, its volume at rho0
        self.fluid_mass_end = 0.0
        # per cell, kg, when the press began: fluid mass, osmotic gain and drained mass
        self.ledger0: dict[str, np.ndarray] = {}
        self.breaks: list[tuple] = []
        self.gap0 = self.width0 = self.area0 = 0.0
        self.steps = 1
        self.work = 0.0  # J, done by the top plate so far (summed per step by the engine)
        self.v_plate = 0.0  # m/s, the top plate's velocity (negative: down)
        self.impactor_mass = 0.0  # kg; 0: the plate keeps its speed
        self.touched = False  # an impactor has met the tissue
        self.left_tissue = False  # ... and left it again, moving up
        self.t0 = 0.0
        self.step0 = 0
        self.notes: list[str] = []
        self.dt_limits: dict[str, float] = {}  # s, set by finish (the press's model)

    def begin(self, eng: Engine) -> None:
        cfg = self.cfg
        t = eng.model.topology
        wall = t.particle_kind == WALL
        pos = eng.state.pos
        y_bot, y_top = pos[wall, 1].min(), pos[wall, 1].max()
        self.gap0 = float(y_top - y_bot)
        self.width0 = float(np.ptp(pos[wall, 0]))
        if eng.model.n_triangles:  # a 3D cell: the disc of its width
            self.area0 = math.pi * self.width0**2 / 4.0
        else:  # the slab: its width times its depth
            self.area0 = self.width0 * eng.model.params.z0
        eng.state.plate_y[:] = (y_bot, y_top)
        c_before, dt_before = eng.model.params.spring_limit, eng.model.time_step()
        v0 = cfg.resolved_speed()
        self.v_plate = -v0
        self.impactor_mass = cfg.impactor_areal_mass * self.area0  # kg, over the contact area
        eng.model = eng.model.with_params(
            plates=True,
            plate_k=cfg.stiffness,
            plate_v=-v0,
            impactor_mass=self.impactor_mass,
            rupture=self.failure.wall_rupture,
            debond=self.failure.lamella,
            spring_limit=cfg.spring_limit,
        )
        eng.set_failure_reference()  # the turgid state: l_turgid and F_eq
        self.lamella0 = int(eng.state.lamella_alive.sum())
        self.fluid_mass0 = float(eng.state.mass[t.particle_kind == FLUID].sum())
        self.sap_volume0 = self.fluid_mass0 / eng.model.params.rho0  # m^3, at rho0
        led = sap_ledger(eng.model, eng.state)
        self.ledger0 = {k: led[k] for k in ("fluid", "osmotic", "drained")}
        if cfg.spring_limit == c_before:
            eng.dt = min(eng.dt, eng.model.time_step(v_max=v0))
        else:  # the limits at the press's c, times the safety factor the engine runs at
            safety = min(eng.dt, dt_before) / dt_before
            eng.dt = safety * eng.model.time_step(v_max=v0)
        if eng.model.params.one_pass:
            # the one-pass extrapolation starts afresh at the press's forces and step, the
            # same whether the inflation ran just before or the turgid state was loaded
            eng.refresh()
            eng.estimate_velocity()
        # records every record_strain of travel at the plate's starting speed
        self.steps = max(1, round(cfg.record_strain * self.gap0 / (v0 * eng.dt)))
        self.t0, self.step0 = eng.state.time, eng.state.step

    def speed_at(self, t: float) -> float:
        """Top-plate speed (m/s, >= 0) at ``t`` s after the press began (module)."""
        v, e_r = self.cfg.resolved_speed(), self.cfg.ramp_strain
        if e_r <= 0.0:
            return v
        ramp = 2.0 * e_r * self.gap0 / v
        return v if t >= ramp else 0.5 * v * (1.0 - math.cos(math.pi * t / ramp))

    def advance(self, eng: Engine) -> Record:
        t = eng.model.topology
        fluid = t.particle_kind == FLUID
        if self.cfg.ramp_strain > 0.0:
            mid = eng.state.time - self.t0 + 0.5 * self.steps * eng.dt
            eng.model = eng.model.with_params(plate_v=-self.speed_at(mid))
        eng.work.plate_motion[:] = (self.v_plate, self.work)
        eng.run(self.steps)
        self.v_plate, self.work = (float(x) for x in eng.work.plate_motion)
        if self.impactor_mass == 0.0:
            self.v_plate = eng.model.params.plate_v
        for _step, time, kind, bond, x, y, gap_then, z in eng.take_breaks():
            strain_then = (self.gap0 - gap_then) / self.gap0
            event = (time, strain_then, kind, bond, x, y)  # the state's clock
            self.breaks.append(event + (z,) if kind == "triangle" else event)
        gap = eng.state.plate_y[1] - eng.state.plate_y[0]
        strain = (self.gap0 - gap) / self.gap0
        ws = wall_stretch(eng.model, eng.state)
        intact = ws.intact
        lam_cell = cell_mean_stretch(eng.model, ws)  # each cell's mean intact stretch
        n_b = np.bincount(ws.cell[intact], minlength=eng.model.n_cells)
        if eng.model.n_triangles:  # lambda_1 / lambda_1,turgid
            turgid = ws.peak / eng.failure_ref.tri_stretch
        else:
            turgid = ws.peak * t.bond_l0 / eng.failure_ref.bond_length  # l / l_turgid
        ke = kinetic_energy(eng.state)
        nc = eng.model.n_cells
        cnt = np.bincount(t.particle_cell[fluid], minlength=nc)
        p_cell = np.bincount(
            t.particle_cell[fluid], weights=eng.work.press[fluid], minlength=nc
        ) / np.maximum(cnt, 1)
        rec = {
            "time": eng.state.time,
            "press_time": eng.state.time - self.t0,
            "step": eng.state.step,
            "strain": strain,
            "gap": gap,
            "displacement": self.gap0 - gap,
            "force_top": eng.plate_force_top,
            "force_bottom": eng.plate_force_bottom,
            "stress": eng.plate_force_top / self.area0,
            "stress_bottom": eng.plate_force_bottom / self.area0,
            "mean_turgor": float(eng.work.turgor_mean.mean()),
            "mean_eos_pressure": float(p_cell.mean()),
            "kinetic_energy": ke,
            "plate_work": self.work,
            "plate_velocity": self.v_plate,
            "ke_ratio": ke / self.work if self.work > 0 else float("nan"),
            "max_stretch": float(ws.peak[intact].max()) if intact.any() else float("nan"),
            "max_turgid_stretch": float(turgid[intact].max()) if intact.any() else float("nan"),
            "v_max": float(np.sqrt((eng.state.vel**2).sum(1).max())),
            "v_max_fluid": float(np.sqrt((eng.state.vel[fluid] ** 2).sum(1).max())),
            "cells_past_limit": int(((lam_cell > self.limit_stretch) & (n_b > 0)).sum()),
        }
        if eng.model.n_triangles:  # a 3D cell: the shell's enclosed volume and area
            rec["volume"] = float(eng.work.cell_area.sum())
            rec["shell_area"] = float(eng.work.cell_perimeter.sum())
            # m^3, the sap's own volume, sum m / rho: less than the shell's by the layer
            # the wall contacts hold between them
            rec["sap_volume"] = float((eng.state.mass[fluid] / eng.work.rho[fluid]).sum())
            if self.failure.wall_rupture:
                rec.update(self.hole_measures(eng, rec["mean_turgor"]))
        rec.update(self.damage_measures(eng))
        self.records.append(rec)
        if self.impactor_mass > 0.0:
            self.touched = self.touched or eng.plate_force_top > 0.0
            # it has met the tissue, turned back and lost contact: the impact is over
            self.left_tissue = self.touched and self.v_plate > 0.0 and eng.plate_force_top == 0.0
        if strain >= self.cfg.max_strain or self.left_tissue:
            self.done = True
        return rec

    @staticmethod
    def hole_measures(eng: Engine, turgor: float) -> dict[str, float]:
        """A 3D cell's holes now: ``removed_triangles``, ``freed_nodes``, ``hole_area``
        (m^2, the removed triangles' area at their nodes' positions now) and
        ``hole_outflow_predicted`` (m^3/s: the crack law's outflow, physics/failure.py
        ``slit_outflow``, through one circular hole of that area at the cell's turgor,
        for comparison with the sap the run sees escape)."""
        m, s = eng.model, eng.state
        dead = m.topology.tri_nodes[~s.tri_alive]
        x = s.pos[dead]
        area = 0.5 * float(
            np.linalg.norm(np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), axis=1).sum()
        )
        r = math.sqrt(area / math.pi)
        p = m.params
        return {
            "removed_triangles": len(dead),
            "freed_nodes": freed_nodes(m, s),
            "hole_area": area,
            "hole_outflow_predicted": slit_outflow(turgor, r, r, p.mu, p.rho0),
        }

    def cell_sap(self, eng: Engine) -> dict[str, np.ndarray]:
        """Per cell since the press began (n_cells arrays, kg): ``initial`` fluid mass,
        ``drained`` through its cracks, ``osmotic`` gain, fluid mass ``escaped`` from every
        wall polygon now (docs/outputs.md); and its ``cracked`` and ``separated`` wall
        bonds now."""
        led = sap_ledger(eng.model, eng.state, escaped_fluid(eng.model, eng.state))
        out = {
            "initial": np.asarray(self.ledger0["fluid"]),
            "drained": led["drained"] - np.asarray(self.ledger0["drained"]),
            "osmotic": led["osmotic"] - np.asarray(self.ledger0["osmotic"]),
            "escaped": led["escaped"],
            "fluid": led["fluid"],
        }
        out.update(wall_bond_states(eng.model, eng.state))
        return out

    def damage_measures(self, eng: Engine) -> dict[str, float]:
        """A record's failure measures: :meth:`sap_accounting`, ``ruptured_cells`` (NRC)
        and the cells by state (:func:`~turgor.observe.cell_states`: ``intact_cells``,
        ``cracked_cells``, ``drained_cells``, ``opened_cells``), ``failed_bond_fraction``
        (NFB). The measures of a failure law that is switched off are NaN (null in the
        summary): wall rupture's (:data:`WALL_MEASURES`) and debonding's
        (:data:`LAMELLA_MEASURES`), never 0."""
        sap = self.cell_sap(eng)
        out = self.sap_accounting(sap)
        states = self.cell_states(eng, sap)
        out["ruptured_cells"] = int((states > 0).sum())
        out.update(state_counts(states))
        out["failed_bond_fraction"] = self.failed_bond_fraction(eng)
        off = (() if self.failure.wall_rupture else WALL_MEASURES) + (
            () if self.failure.lamella else LAMELLA_MEASURES
        )
        return {k: (float("nan") if k in off else v) for k, v in out.items()}

    def cell_states(self, eng: Engine, sap: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """Each cell's state now (:func:`~turgor.observe.cell_states`), its drained share
        the sap it lost through its cracks since the press began (``sap``:
        :meth:`cell_sap`, computed if not given)."""
        sap = self.cell_sap(eng) if sap is None else sap
        share = sap["drained"] / np.maximum(sap["initial"], 1e-300)
        return cell_states(eng.model, eng.state, share)

    @staticmethod
    def sap_accounting(sap: dict[str, np.ndarray]) -> dict[str, float]:
        """The tissue's sap since the press began (``sap``: :meth:`cell_sap`), as shares
        of its fluid mass then: ``drained_sap_fraction`` (lost through cracks),
        ``osmotic_exchange_fraction`` (gained by osmosis), ``escaped_fluid_fraction``
        (the fluid of opened cells outside every wall polygon now); and its wall bonds
        ``cracked``, ``separated`` and ``broken`` (their sum) now."""
        m0 = float(sap["initial"].sum()) or 1.0
        cracked, separated = int(sap["cracked"].sum()), int(sap["separated"].sum())
        return {
            "drained_sap_fraction": float(sap["drained"].sum()) / m0,
            "osmotic_exchange_fraction": float(sap["osmotic"].sum()) / m0,
            "escaped_fluid_fraction": float(sap["escaped"].sum()) / m0,
            "cracked_wall_bonds": cracked,
            "separated_wall_bonds": separated,
            "broken_wall_bonds": cracked + separated,
        }

    def failed_bond_fraction(self, eng: Engine) -> float:
        """NFB: lamella bonds broken during the press over those intact when it began."""
        if self.lamella0 == 0:
            return 0.0
        return (self.lamella0 - int(eng.state.lamella_alive.sum())) / self.lamella0

    def progress(self) -> tuple[float, float]:
        """(simulated time pressed, the time the press takes), s: the steps are
        proportional to it, the strain is not while the plate speeds up."""
        v, x = self.cfg.resolved_speed(), self.gap0
        total = self.cfg.max_strain * x / v + self.cfg.ramp_strain * x / v  # ramp: +T/2
        return (self.records[-1]["press_time"] if self.records else 0.0, total)

    def finish(self, eng: Engine) -> PressResult:
        strain = np.array([r["strain"] for r in self.records])
        self.notes = contact_notes(
            strain,
            np.array([r["force_bottom"] for r in self.records]),
            "cell" if eng.model.n_cells == 1 else "tissue",
        )
        c = sound_speed(eng.model.params.kappa, eng.model.params.rho0)
        v_fluid = np.array([r["v_max_fluid"] for r in self.records])
        self.notes += fluid_speed_notes(strain, v_fluid, c)
        past = np.array([r["cells_past_limit"] for r in self.records])
        self.notes += limit_point_notes(strain, past, self.limit_stretch)
        self.notes += rate_notes(self.cfg.resolved_speed(), self.cfg.ramp_strain)
        if self.impactor_mass > 0.0 and not self.left_tissue:
            self.notes.append(impactor_note(self.records, self.cfg))
        self.fluid_mass_end = float(eng.state.mass[eng.model.topology.particle_kind == FLUID].sum())
        self.dt_limits = eng.model.time_step_limits(v_max=self.cfg.resolved_speed())
        return self.result()

    def result(self) -> PressResult:
        last = self.records[-1]
        return PressResult(
            self.records,
            self.gap0,
            self.width0,
            time=last["press_time"],
            steps=int(last["step"] - self.step0),
            notes=self.notes,
            dt_limits=self.dt_limits,
            fluid_mass_change=self.fluid_mass_end / self.fluid_mass0 - 1.0
            if self.fluid_mass0 > 0
            else 0.0,
            impact=impact_summary(
                self.records, self.impactor_mass, self.cfg.resolved_speed(), self.left_tissue
            )
            if self.impactor_mass > 0.0
            else {},
            hole=hole_outflow(self.records, self.sap_volume0),
        )
