"""Pressing between two plates (paper 3.1-3.2, MODEL.md section 7).

The bottom plate is fixed at the lowest wall particle, the top plate starts at the
highest one and moves down at ``speed`` until the strain ``(X - gap)/X`` reaches
``max_strain`` (``X`` the initial gap). Plates push wall particles only. The same
protocol is the quasi-static compression (a plate speed low enough that the force no
longer depends on it; see docs/validation.md for the rate check) and the impact (5 m/s).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..config import PlatesConfig
from ..engine import Engine
from ..model import FLUID, WALL
from ..observe import bond_stretch_tension, kinetic_energy

Record = dict[str, float]


@dataclass
class PressResult:
    records: list[Record]
    gap0: float  # m, initial plate gap X
    width0: float  # m, initial width of the tissue
    notes: list[str] = field(default_factory=list)


class Press:
    """Move the top plate down at ``cfg.speed`` to ``cfg.max_strain``."""

    def __init__(self, cfg: PlatesConfig, snapshot_strains: tuple[float, ...] = ()):
        self.cfg = cfg
        self.snapshot_strains = sorted(snapshot_strains)

    def run(
        self,
        eng: Engine,
        on_record: Callable[[Record], None] | None = None,
        on_snapshot: Callable[[float, Engine], None] | None = None,
    ) -> PressResult:
        cfg = self.cfg
        t = eng.model.topology
        wall = t.particle_kind == WALL
        pos = eng.state.pos
        y_bot, y_top = pos[wall, 1].min(), pos[wall, 1].max()
        gap0 = y_top - y_bot
        width0 = float(np.ptp(pos[wall, 0]))
        area0 = width0 * eng.model.params.z0
        eng.state.plate_y[:] = (y_bot, y_top)
        eng.model = eng.model.with_params(plates=True, plate_k=cfg.stiffness, plate_v=-cfg.speed)
        eng.dt = min(eng.dt, eng.model.time_step(v_max=cfg.speed))
        steps = max(1, round(cfg.record_strain * gap0 / (cfg.speed * eng.dt)))
        fluid = t.particle_kind == FLUID
        records: list[Record] = []
        notes: list[str] = []
        pending = list(self.snapshot_strains)
        work = 0.0
        t0 = eng.state.time
        lost_bottom = False
        while True:
            gap_before = eng.state.plate_y[1] - eng.state.plate_y[0]
            eng.run(steps)
            gap = eng.state.plate_y[1] - eng.state.plate_y[0]
            work += eng.plate_force_top * (gap_before - gap)
            strain = (gap0 - gap) / gap0
            lam, _ = bond_stretch_tension(eng.state.pos, t, eng.model.params)
            ke = kinetic_energy(eng.state)
            cnt = np.bincount(t.particle_cell[fluid], minlength=eng.model.n_cells)
            p_cell = np.bincount(
                t.particle_cell[fluid], weights=eng.work.press[fluid], minlength=eng.model.n_cells
            ) / np.maximum(cnt, 1)
            rec = {
                "time": eng.state.time - t0,
                "step": eng.state.step,
                "strain": strain,
                "gap": gap,
                "displacement": gap0 - gap,
                "force_top": eng.plate_force_top,
                "force_bottom": eng.plate_force_bottom,
                "stress": eng.plate_force_top / area0,
                "stress_bottom": eng.plate_force_bottom / area0,
                "mean_turgor": float(p_cell.mean()),
                "kinetic_energy": ke,
                "plate_work": work,
                "ke_ratio": ke / work if work > 0 else float("nan"),
                "max_stretch": float(lam.max()),
                "v_max": float(np.sqrt((eng.state.vel**2).sum(1).max())),
            }
            records.append(rec)
            if on_record is not None:
                on_record(rec)
            while pending and strain >= pending[0]:
                s = pending.pop(0)
                if on_snapshot is not None:
                    on_snapshot(s, eng)
            if strain > 0.02 and eng.plate_force_bottom == 0.0 and not lost_bottom:
                lost_bottom = True
                notes.append(
                    f"the tissue left the bottom plate at strain {strain:.3f}: nothing holds "
                    "it there, so force_bottom = 0 from then on is not a material response"
                )
            if strain >= cfg.max_strain:
                break
        return PressResult(records, gap0, width0, notes)
