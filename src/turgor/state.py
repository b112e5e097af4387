"""Time-varying state: struct of arrays, SI units. The engine advances it in place."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class State:
    """Everything that changes during a run.

    ``vel`` is the leapfrog half-step velocity ``v_{n-1/2}`` between steps.
    """

    time: float  # s
    step: int
    pos: np.ndarray  # (N, 2) m
    vel: np.ndarray  # (N, 2) m/s
    rho_star: np.ndarray  # (N,) areal density rho* = rho h, kg/m^2 (fluid only)
    mass: np.ndarray  # (N,) 3D particle mass, kg
    bond_alive: np.ndarray  # (n_bonds,) bool
    plate_y: np.ndarray  # (2,) heights of the bottom and top plate, m (used if plates on)
    lamella_alive: np.ndarray = field(  # (n_lamella,) bool: middle-lamella bonds intact
        default_factory=lambda: np.zeros(0, dtype=np.bool_)
    )
    # (n_cells,) m: 0 for an intact cell; a ruptured cell's depth h_c, frozen when its
    # first wall bond broke (the engine sizes it to the cells if a builder left it empty)
    cell_open_depth: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def ruptured_cells(self) -> np.ndarray:
        """Bool per cell: at least one of its wall bonds has broken."""
        return self.cell_open_depth > 0.0

    def copy(self) -> State:
        return State(
            self.time,
            self.step,
            self.pos.copy(),
            self.vel.copy(),
            self.rho_star.copy(),
            self.mass.copy(),
            self.bond_alive.copy(),
            self.plate_y.copy(),
            self.lamella_alive.copy(),
            self.cell_open_depth.copy(),
        )
