"""The shear-driven cavity (paper 2.4): run the lid-driven box and average the fluid
velocity on the two centrelines over the last part of the run."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import CavityConfig
from ..engine import Engine
from ..model import FLUID
from ..observe import kinetic_energy
from .base import Record, Stage


@dataclass
class CavityResult:
    y: np.ndarray  # bin centres along the vertical centreline, in units of L
    u: np.ndarray  # mean horizontal velocity there, in units of U
    x: np.ndarray  # bin centres along the horizontal centreline, in units of L
    v: np.ndarray  # mean vertical velocity there, in units of U
    samples: int

    def summary(self) -> dict:
        return {"samples": self.samples}


class Cavity(Stage):
    """Drive the lid for ``cfg.duration`` box traversals; records every 0.05 L/U."""

    name = "cavity"
    CHECKPOINTED = ("sum_u", "sum_v", "count_u", "count_v", "samples")

    def __init__(self, cfg: CavityConfig):
        super().__init__()
        self.cfg = cfg
        n = cfg.resolution
        self.sum_u, self.sum_v, self.count_u, self.count_v = (np.zeros(n) for _ in range(4))
        self.samples = 0

    @property
    def t_end(self) -> float:
        return self.cfg.duration * self.cfg.size / self.cfg.lid_speed

    def begin(self, eng: Engine) -> None:
        pass

    def advance(self, eng: Engine) -> Record:
        cfg = self.cfg
        L, U, n = cfg.size, cfg.lid_speed, cfg.resolution
        dx = L / n
        fluid = eng.model.topology.particle_kind == FLUID
        eng.run(max(1, round(0.05 * L / U / eng.dt)))
        pos, vel = eng.state.pos[fluid], eng.state.vel[fluid]
        rec = {
            "time": eng.state.time,
            "step": eng.state.step,
            "mean_pressure": float(eng.work.press[fluid].mean()),
            "kinetic_energy": kinetic_energy(eng.state),
            "v_max": float(np.sqrt((vel**2).sum(1).max())),
        }
        self.records.append(rec)
        if eng.state.time >= cfg.average_from * self.t_end:
            edges = np.linspace(0.0, L, n + 1)
            self.samples += 1
            strip = np.abs(pos[:, 0] - L / 2) < dx
            k = np.clip(np.digitize(pos[strip, 1], edges) - 1, 0, n - 1)
            np.add.at(self.sum_u, k, vel[strip, 0])
            np.add.at(self.count_u, k, 1)
            strip = np.abs(pos[:, 1] - L / 2) < dx
            k = np.clip(np.digitize(pos[strip, 0], edges) - 1, 0, n - 1)
            np.add.at(self.sum_v, k, vel[strip, 1])
            np.add.at(self.count_v, k, 1)
        self.done = eng.state.time >= self.t_end
        return rec

    def progress(self) -> tuple[float, float]:
        return (self.records[-1]["time"] if self.records else 0.0, self.t_end)

    def finish(self, eng: Engine) -> CavityResult:
        return self.result()

    def result(self) -> CavityResult:
        n, L, U = self.cfg.resolution, self.cfg.size, self.cfg.lid_speed
        edges = np.linspace(0.0, L, n + 1)
        centres = (edges[:-1] + edges[1:]) / 2 / L
        with np.errstate(invalid="ignore"):
            u = self.sum_u / self.count_u / U
            v = self.sum_v / self.count_v / U
        return CavityResult(centres, u, centres, v, self.samples)
