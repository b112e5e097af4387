"""Trajectory frames that ParaView and OVITO open directly: one VTU file per record,
``trajectory/frame_00000.vtu``, ... (a numbered series is read as time steps), written
with meshio. Point data: velocity (m/s), pressure (Pa), kind (0 fluid, 1 wall), cell."""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from .model import Model
from .state import State


class TrajectoryWriter:
    def __init__(self, folder: Path, model: Model):
        self.folder = folder
        self.model = model
        self.n = 0
        folder.mkdir(parents=True, exist_ok=True)

    def write(self, state: State, pressure: np.ndarray) -> Path:
        pts = np.column_stack([state.pos, np.zeros(len(state.pos))])
        vel = np.column_stack([state.vel, np.zeros(len(state.vel))])
        t = self.model.topology
        mesh = meshio.Mesh(
            pts,
            [("vertex", np.arange(len(pts)).reshape(-1, 1))],
            point_data={
                "velocity": vel,
                "pressure": pressure,
                "kind": t.particle_kind.astype(np.int32),
                "cell": t.particle_cell,
            },
        )
        path = self.folder / f"frame_{self.n:05d}.vtu"
        meshio.write(path, mesh)
        self.n += 1
        return path
