"""Name -> experiment, for ``turgor figure``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from . import single_cell, wall_stretch

FIGURES: dict[str, tuple[Callable[[Path], dict], str]] = {
    "fig2a": (wall_stretch.run, "wall strip in uniaxial stretch for several A, B vs eq (15)"),
    "fig2b": (single_cell.fig2b, "single cell compressed to 45 %, uni- vs bi-phasic wall"),
    "fig7": (single_cell.fig7, "fluid velocities in a cell impacted at 5 m/s, at 7 % strain"),
    "rate-check": (single_cell.rate_check, "quasi-static protocol: 0.2 vs 0.05 m/s plates"),
}
