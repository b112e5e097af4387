"""Inflation to turgor by osmosis (paper 2.6, docs/model.md section 6).

Start flaccid (``P0`` as configured, normally 0), set the osmotic potential to
``Pi = -turgor`` and an artificially high ``L_p``, and run until, for every cell, the
moving mean of its turgor (the load its fluid puts on its wall per wall area,
docs/model.md 6) over ``window`` is within ``tolerance`` of the target and
its area changed by less than ``settle_tolerance`` between the last two windows (a
relative criterion: the fluid never comes to rest, docs/model.md section 6). With
``damping_ratio >= 0`` the wall bonds are damped at that ratio meanwhile (the static
equilibrium does not depend on damping); with ``drag > 0`` every particle feels the
drag ``a = -drag v`` meanwhile (it damps the slow collective breathing of a tissue, which
the bond damping barely touches; at rest it does nothing). Then restore the physical ``L_p`` and the
wall's damping, and record each wall bond's turgid length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..config import InflationConfig
from ..engine import Engine, SimulationUnstable
from ..model import FLUID
from ..observe import kinetic_energy, volumetric_modulus, wall_stretch
from ..physics.wall import damping_from_ratio
from .base import Record, Stage


@dataclass
class InflationResult:
    status: str  # "converged" or "not_converged"
    time: float  # s of simulated inflation
    steps: int
    turgid_lengths: np.ndarray  # (n_bonds,) m
    records: list[dict] = field(default_factory=list)
    max_time: float = math.inf  # s, the limit it ran under
    # Pa, per cell: V dP/dV through the turgid state (observe.volumetric_modulus)
    volumetric_modulus: np.ndarray = field(default_factory=lambda: np.zeros(0))
    diagnosis: str | None = None  # why it did not converge (not_converged only)

    def summary(self) -> dict:
        out = {
            "inflation": self.status,
            "inflation_time": self.time,
            "inflation_steps": self.steps,
            "inflation_max_time": self.max_time,
            **modulus_summary(self.volumetric_modulus),
        }
        if self.diagnosis is not None:
            out["inflation_diagnosis"] = self.diagnosis
        return out


def free_cells(model) -> np.ndarray:
    """The cells of a tissue that no middle-lamella bond holds (none for a single cell):
    nothing keeps them in place, so they drift and the tissue cannot settle."""
    if model.n_cells < 2:
        return np.zeros(0, dtype=int)
    t = model.topology
    bonded = np.zeros(model.n_cells, dtype=bool)
    bonded[t.particle_cell[t.lamella_a]] = bonded[t.particle_cell[t.lamella_b]] = True
    return np.flatnonzero(~bonded)


def modulus_summary(eps: np.ndarray) -> dict:
    """Summary entries of the cells' volumetric moduli ``eps`` (Pa, NaN where a cell's
    could not be measured): median, least, largest (None if none was) and each cell's."""
    known = eps[np.isfinite(eps)]
    stat = (lambda f: float(f(known))) if len(known) else (lambda f: None)
    return {
        "volumetric_modulus": stat(np.median),
        "volumetric_modulus_min": stat(np.min),
        "volumetric_modulus_max": stat(np.max),
        "cell_volumetric_modulus": [float(e) if np.isfinite(e) else None for e in eps],
    }


class PastLimitPoint(SimulationUnstable):
    """The inflation crept past its walls' limit point: they stretch on while the turgor
    stalls below the target, so it would never converge."""


class Inflate(Stage):
    """Inflate every cell of an engine's model to ``cfg.turgor``."""

    name = "inflate"
    CHECKPOINTED = (
        "status",
        "t_start",
        "step_start",
        "times",
        "cell_pressures",
        "cell_areas",
        "cell_volumes",
        "t_end",
        "step_end",
        "turgid_lengths",
        "gamma_after",
    )

    def __init__(
        self,
        cfg: InflationConfig,
        physical_lp: float,
        output_interval: float,
        limit_stretch: float = math.inf,
        max_time: float | None = None,
    ):
        super().__init__()
        self.cfg = cfg
        self.limit_stretch = limit_stretch
        # s: give up after this (``cfg.max_time`` unless a tissue's size scales it)
        self.max_time = cfg.max_time if max_time is None else max_time
        self.physical_lp = physical_lp
        self.output_interval = output_interval
        self.status = "not_converged"
        self.t_start = self.t_end = 0.0
        self.step_start = self.step_end = 0
        self.times: list[float] = []
        self.cell_pressures: list[np.ndarray] = []
        self.cell_areas: list[np.ndarray] = []
        self.cell_volumes: list[np.ndarray] = []  # m^3, area x depth
        self.turgid_lengths = np.zeros(0)
        self.gamma_after = -1.0  # the wall damping to restore at the end, N s/m
        self.diagnosis: str | None = None  # why not converged (set by finish)

    def _record(self, eng: Engine) -> tuple[Record, np.ndarray, np.ndarray, np.ndarray]:
        t = eng.model.topology
        fluid = t.particle_kind == FLUID
        nc = eng.model.n_cells
        cnt = np.bincount(t.particle_cell[fluid], minlength=nc)
        p_cell = np.bincount(t.particle_cell[fluid], weights=eng.work.press[fluid], minlength=nc)
        p_cell = p_cell / np.maximum(cnt, 1)
        ws = wall_stretch(eng.model, eng.state)
        turgor = eng.work.turgor_mean.copy()  # averaged over the chunk: the load is noisy
        rec = {
            "time": eng.state.time,
            "step": eng.state.step,
            "mean_turgor": float(turgor.mean()),
            "min_cell_turgor": float(turgor.min()),
            "max_cell_turgor": float(turgor.max()),
            "mean_eos_pressure": float(p_cell.mean()),
            "kinetic_energy": kinetic_energy(eng.state),
            "max_stretch": float(ws.peak.max()),
            "mean_stretch": float(ws.stretch.mean()),
            "v_max": float(np.sqrt((eng.state.vel**2).sum(1).max())),
        }
        area = eng.work.cell_area.copy()
        return rec, turgor, area, area * eng.work.cell_depth

    def _windows(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Masks of the records in the last ``window`` and in the one before it, or None
        until the records span two windows."""
        w = self.cfg.window
        t_now = times[-1]
        if t_now - times[0] < 2.0 * w:
            return None
        last = times > t_now - w
        prev = (times > t_now - 2.0 * w) & ~last
        return (last, prev) if prev.any() else None

    def converged(self, times: np.ndarray, p: np.ndarray, area: np.ndarray) -> bool:
        """The criterion of the module docstring, on per-record arrays (times, cells)."""
        windows = self._windows(times)
        if windows is None:
            return False
        last, prev = windows
        p_win = p[last].mean(axis=0)
        a_win, a_prev = area[last].mean(axis=0), area[prev].mean(axis=0)
        target = self.cfg.turgor
        ok_p = np.all(np.abs(p_win - target) <= self.cfg.tolerance * target)
        ok_a = np.all(np.abs(a_win - a_prev) <= self.cfg.settle_tolerance * a_win)
        return bool(ok_p and ok_a)

    def past_limit(
        self, times: np.ndarray, p: np.ndarray, area: np.ndarray, stretch: np.ndarray
    ) -> str | None:
        """Why the inflation has crept past the walls' limit point, or None. On per-record
        arrays (times; per-cell turgor and area, (records, cells); mean wall stretch), over
        the last two windows as :meth:`converged`: the mean stretch past
        ``limit_stretch``, the tissue's mean turgor no higher than a window before and
        short of the target by more than ``tolerance``, and its area still growing by more
        than ``settle_tolerance``."""
        w, target = self.cfg.window, self.cfg.turgor
        windows = self._windows(times)
        if windows is None:
            return None
        last, prev = windows
        t_now = times[-1]
        lam = float(stretch[last].mean())
        p_last, p_prev = float(p[last].mean()), float(p[prev].mean())
        a_last, a_prev = float(area[last].sum(1).mean()), float(area[prev].sum(1).mean())
        growth = (a_last - a_prev) / a_last
        if not (
            lam > self.limit_stretch
            and p_last <= p_prev
            and p_last < (1.0 - self.cfg.tolerance) * target
            and growth > self.cfg.settle_tolerance
        ):
            return None
        held = p.mean(axis=1)
        k = int(np.argmax(held))
        return (
            f"inflation past the walls' limit point at t = {t_now * 1e6:.1f} us: the mean wall "
            f"stretch {lam:.3f} is past {self.limit_stretch:.3f}, where eq 15 holds the most "
            f"turgor, and the cells still grow (area +{growth * 100:.2f} % over the last "
            f"{w * 1e6:g} us) while the turgor stalls at {p_last / 1e3:.1f} kPa "
            f"({p_prev / 1e3:.1f} a window before), short of inflation.turgor = "
            f"{target:g} Pa. These walls cannot hold it: the most they held was "
            f"{held[k] / 1e3:.1f} kPa (mean stretch {stretch[k]:.3f}, t = "
            f"{times[k] * 1e6:.1f} us); ask for less, or stiffer or thicker walls "
            "(wall.youngs_modulus, wall.thickness) or less yield (wall.B)"
        )

    def begin(self, eng: Engine) -> None:
        cfg = self.cfg
        eng.model = eng.model.with_params(
            lp=cfg.conductivity, osmotic_potential=-cfg.turgor, drag=cfg.drag
        )
        self.gamma_after = eng.model.params.gamma
        if cfg.damping_ratio >= 0:
            m = eng.model
            gamma = damping_from_ratio(cfg.damping_ratio, m.wall_stiffness(), m.wall_mass)
            eng.model = m.with_params(gamma=gamma)
        self.t_start, self.step_start = eng.state.time, eng.state.step

    def advance(self, eng: Engine) -> Record:
        eng.run(max(1, round(self.output_interval / eng.dt)))
        rec, p_cell, area, volume = self._record(eng)
        self.records.append(rec)
        self.times.append(rec["time"])
        self.cell_pressures.append(p_cell)
        self.cell_areas.append(area)
        self.cell_volumes.append(volume)
        times, p = np.array(self.times), np.array(self.cell_pressures)
        area = np.array(self.cell_areas)
        if self.converged(times, p, area):
            self.status = "converged"
            self.done = True
        elif eng.state.time - self.t_start >= self.max_time:
            self.done = True
        elif why := self.past_limit(
            times, p, area, np.array([r["mean_stretch"] for r in self.records])
        ):
            raise PastLimitPoint(why)
        return rec

    def finish(self, eng: Engine) -> InflationResult:
        eng.model = eng.model.with_params(lp=self.physical_lp, gamma=self.gamma_after, drag=0.0)
        t = eng.model.topology
        pos = eng.state.pos
        self.turgid_lengths = np.linalg.norm(pos[t.bond_a] - pos[t.bond_b], axis=1)
        self.t_end, self.step_end = eng.state.time, eng.state.step
        self.diagnosis = None if self.status == "converged" else self.why_not(eng.model)
        return self.result()

    def why_not(self, model) -> str:
        """Why the inflation ended unconverged at ``max_time``: which of the two tests of
        :meth:`converged` failed over the last window (the cells' turgor against the
        target, the area still changing), and any cell that no lamella bond holds."""
        target, tol = self.cfg.turgor, self.cfg.tolerance
        p, area = np.array(self.cell_pressures), np.array(self.cell_areas)
        windows = self._windows(np.array(self.times)) if len(self.times) else None
        parts = [f"not converged within {self.max_time * 1e6:.0f} us (inflation.max_time)"]
        if windows is not None:
            last, prev = windows
            p_win = p[last].mean(axis=0)
            off = np.abs(p_win - target) > tol * target
            a_win, a_prev = area[last].mean(axis=0), area[prev].mean(axis=0)
            moving = np.abs(a_win - a_prev) > self.cfg.settle_tolerance * a_win
            parts.append(
                f"over the last window {int(off.sum())} of {len(off)} cells were off the "
                f"target turgor by more than {tol:.0%} (cells {p_win.min() / 1e3:.1f}-"
                f"{p_win.max() / 1e3:.1f} kPa, target {target / 1e3:g}) and "
                f"{int(moving.sum())} still changed their area by more than "
                f"{self.cfg.settle_tolerance:g} a window"
            )
        free = free_cells(model)
        if len(free):
            parts.append(
                f"{len(free)} of {model.n_cells} cells (cells "
                + ", ".join(map(str, free[:10]))
                + (" ..." if len(free) > 10 else "")
                + ") have no middle-lamella bond: they float free and the tissue cannot "
                "settle; check how the tissue was built (cells_built.csv, neighbours 0)"
            )
        return "; ".join(parts)

    def result(self) -> InflationResult:
        return InflationResult(
            status=self.status,
            time=self.t_end - self.t_start,
            steps=self.step_end - self.step_start,
            turgid_lengths=self.turgid_lengths,
            records=self.records,
            max_time=self.max_time,
            volumetric_modulus=volumetric_modulus(
                np.array(self.cell_pressures), np.array(self.cell_volumes), self.cfg.turgor
            ),
            diagnosis=self.diagnosis,
        )

    def state_dict(self) -> dict:
        d = super().state_dict()
        d["cell_pressures"] = np.array(self.cell_pressures)
        d["cell_areas"] = np.array(self.cell_areas)
        d["cell_volumes"] = np.array(self.cell_volumes)
        return d

    def load_state_dict(self, d: dict) -> None:
        super().load_state_dict(d)
        self.cell_pressures = list(np.asarray(d["cell_pressures"]))
        self.cell_areas = list(np.asarray(d["cell_areas"]))
        self.cell_volumes = list(np.asarray(d["cell_volumes"]))
        self.turgid_lengths = np.asarray(d["turgid_lengths"])
