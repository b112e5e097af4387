"""Inflation to turgor by osmosis (paper 2.6, MODEL.md section 6).

Start flaccid (``P0`` as configured, normally 0), set the osmotic potential to
``Pi = -turgor`` and an artificially high ``L_p``, and run until, for every cell, the
moving mean of its pressure over ``window`` is within ``tolerance`` of the target and
its area changed by less than ``settle_tolerance`` between the last two windows (a
relative criterion: the fluid never comes to rest, MODEL.md section 6). Then restore
the physical ``L_p`` and record each wall bond's turgid length.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..config import InflationConfig
from ..engine import Engine
from ..model import FLUID
from ..observe import bond_stretch_tension, kinetic_energy


@dataclass
class InflationResult:
    status: str  # "converged" or "not_converged"
    time: float  # s of simulated inflation
    steps: int
    turgid_lengths: np.ndarray  # (n_bonds,) m
    records: list[dict] = field(default_factory=list)


Record = dict[str, float]


class Inflate:
    """Inflate every cell of an engine's model to ``cfg.turgor``."""

    def __init__(self, cfg: InflationConfig, physical_lp: float, output_interval: float):
        self.cfg = cfg
        self.physical_lp = physical_lp
        self.output_interval = output_interval

    def _record(self, eng: Engine) -> tuple[Record, np.ndarray, np.ndarray]:
        t = eng.model.topology
        fluid = t.particle_kind == FLUID
        nc = eng.model.n_cells
        cnt = np.bincount(t.particle_cell[fluid], minlength=nc)
        p_cell = np.bincount(t.particle_cell[fluid], weights=eng.work.press[fluid], minlength=nc)
        p_cell = p_cell / np.maximum(cnt, 1)
        lam, _ = bond_stretch_tension(eng.state.pos, t, eng.model.params)
        rec = {
            "time": eng.state.time,
            "step": eng.state.step,
            "mean_turgor": float(p_cell.mean()),
            "min_cell_pressure": float(p_cell.min()),
            "max_cell_pressure": float(p_cell.max()),
            "kinetic_energy": kinetic_energy(eng.state),
            "max_stretch": float(lam.max()),
            "mean_stretch": float(lam.mean()),
            "v_max": float(np.sqrt((eng.state.vel**2).sum(1).max())),
        }
        return rec, p_cell, eng.work.cell_area.copy()

    def converged(self, times: np.ndarray, p: np.ndarray, area: np.ndarray) -> bool:
        """The criterion of the module docstring, on per-record arrays (times, cells)."""
        w = self.cfg.window
        t_now = times[-1]
        if t_now - times[0] < 2.0 * w:
            return False
        last = times > t_now - w
        prev = (times > t_now - 2.0 * w) & ~last
        if not prev.any():
            return False
        p_win = p[last].mean(axis=0)
        a_win, a_prev = area[last].mean(axis=0), area[prev].mean(axis=0)
        target = self.cfg.turgor
        ok_p = np.all(np.abs(p_win - target) <= self.cfg.tolerance * target)
        ok_a = np.all(np.abs(a_win - a_prev) <= self.cfg.settle_tolerance * a_win)
        return bool(ok_p and ok_a)

    def run(self, eng: Engine, on_record: Callable[[Record], None] | None = None):
        """Inflate in place; returns an :class:`InflationResult`."""
        cfg = self.cfg
        eng.model = eng.model.with_params(lp=cfg.conductivity, osmotic_potential=-cfg.turgor)
        chunk = max(1, round(self.output_interval / eng.dt))
        t_start, step_start = eng.state.time, eng.state.step
        times, ps, areas, records = [], [], [], []
        status = "not_converged"
        while eng.state.time - t_start < cfg.max_time:
            eng.run(chunk)
            rec, p_cell, area = self._record(eng)
            records.append(rec)
            times.append(rec["time"])
            ps.append(p_cell)
            areas.append(area)
            if on_record is not None:
                on_record(rec)
            if self.converged(np.array(times), np.array(ps), np.array(areas)):
                status = "converged"
                break
        eng.model = eng.model.with_params(lp=self.physical_lp)
        t = eng.model.topology
        pos = eng.state.pos
        turgid = np.linalg.norm(pos[t.bond_a] - pos[t.bond_b], axis=1)
        return InflationResult(
            status=status,
            time=eng.state.time - t_start,
            steps=eng.state.step - step_start,
            turgid_lengths=turgid,
            records=records,
        )
