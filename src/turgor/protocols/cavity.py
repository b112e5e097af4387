"""The shear-driven cavity (paper 2.4): run the lid-driven box and average the fluid
velocity on the two centrelines over the last part of the run."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..config import CavityConfig
from ..engine import Engine
from ..model import FLUID


@dataclass
class CavityResult:
    y: np.ndarray  # bin centres along the vertical centreline, in units of L
    u: np.ndarray  # mean horizontal velocity there, in units of U
    x: np.ndarray  # bin centres along the horizontal centreline, in units of L
    v: np.ndarray  # mean vertical velocity there, in units of U
    samples: int


class Cavity:
    def __init__(self, cfg: CavityConfig):
        self.cfg = cfg

    def run(self, eng: Engine, on_record: Callable[[dict], None] | None = None):
        cfg = self.cfg
        L, U, n = cfg.size, cfg.lid_speed, cfg.resolution
        dx = L / n
        fluid = eng.model.topology.particle_kind == FLUID
        t_end = cfg.duration * L / U
        chunk = max(1, round(0.05 * L / U / eng.dt))  # records every 0.05 L/U
        edges = np.linspace(0.0, L, n + 1)
        su, sv, cu, cv = (np.zeros(n) for _ in range(4))
        samples = 0
        while eng.state.time < t_end:
            eng.run(chunk)
            pos, vel = eng.state.pos[fluid], eng.state.vel[fluid]
            if on_record is not None:
                on_record(
                    {
                        "time": eng.state.time,
                        "step": eng.state.step,
                        "mean_turgor": float(eng.work.press[fluid].mean()),
                        "max_stretch": 1.0,
                    }
                )
            if eng.state.time < cfg.average_from * t_end:
                continue
            samples += 1
            strip = np.abs(pos[:, 0] - L / 2) < dx
            k = np.clip(np.digitize(pos[strip, 1], edges) - 1, 0, n - 1)
            np.add.at(su, k, vel[strip, 0])
            np.add.at(cu, k, 1)
            strip = np.abs(pos[:, 1] - L / 2) < dx
            k = np.clip(np.digitize(pos[strip, 0], edges) - 1, 0, n - 1)
            np.add.at(sv, k, vel[strip, 1])
            np.add.at(cv, k, 1)
        centres = (edges[:-1] + edges[1:]) / 2 / L
        with np.errstate(invalid="ignore"):
            return CavityResult(centres, su / cu / U, centres, sv / cv / U, samples)
