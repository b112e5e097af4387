"""Time-varying state: struct of arrays, SI units. The engine advances it in place."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np


def _empty() -> np.ndarray:
    return np.zeros(0)


@dataclass
class State:
    """Everything that changes during a run.

    ``vel`` is the leapfrog half-step velocity ``v_{n-1/2}`` between steps. The arrays
    after ``plate_y`` may be left empty by a builder: the engine sizes them (all intact,
    nothing exchanged) to its model.
    """

    time: float  # s
    step: int
    pos: np.ndarray  # (N, 2) m
    vel: np.ndarray  # (N, 2) m/s
    rho_star: np.ndarray  # (N,) areal density rho* = rho h, kg/m^2 (fluid only)
    mass: np.ndarray  # (N,) 3D particle mass, kg
    bond_alive: np.ndarray  # (n_bonds,) bool: False once the strip has separated
    plate_y: np.ndarray  # (2,) heights of the bottom and top plate, m (used if plates on)
    lamella_alive: np.ndarray = field(  # (n_lamella,) bool: middle-lamella bonds intact
        default_factory=lambda: np.zeros(0, dtype=np.bool_)
    )
    # (n_cells,) m: 0 for a closed cell; an opened cell's depth h_c, frozen when its first
    # wall bond separated (its wall no longer closes round its fluid)
    cell_open_depth: np.ndarray = field(default_factory=_empty)
    # (n_bonds,) m: 0 for an intact wall bond; the length along the depth of its crack
    # once it ruptured (docs/model.md 5); the cell's depth z0 once it has separated
    bond_crack: np.ndarray = field(default_factory=_empty)
    # (N,) kg, the sap ledger of each fluid particle since it was built (a turgid state
    # carries its own): the mass it gained by osmosis (eq 7, negative where it lost) and
    # the mass it lost through cracks
    sap_osmotic: np.ndarray = field(default_factory=_empty)
    sap_drained: np.ndarray = field(default_factory=_empty)
    # (n_tri,) bool: a 3D shell's triangles intact (False once removed: a hole)
    tri_alive: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.bool_))

    def open_cells(self) -> np.ndarray:
        """Bool per cell: at least one of its wall bonds has separated (a 3D cell: a
        triangle of its shell has been removed)."""
        return self.cell_open_depth > 0.0

    def copy(self) -> State:
        return State(
            **{
                f.name: (v.copy() if isinstance(v, np.ndarray) else v)
                for f in dataclasses.fields(self)
                for v in [getattr(self, f.name)]
            }
        )
