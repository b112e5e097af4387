"""Bruise measures: what a postharvest engineer reads off an impacted tissue.

A *bruised* cell is one whose wall has failed (a wall bond cracked or separated, the
failure laws of docs/model.md 5); a cell whose middle lamella alone failed is
*debonded*, counted beside the bruise and not in it (lamella bonds start failing near
1 % strain everywhere). Every measure is taken in the turgid layout, the tissue as it
stood when the press began (cells' areas and extents then), so a bruise is where the
cells were, not where the crushed tissue has moved them:

- bruised area (m^2): the sum of the bruised cells' areas; its fraction of all cells';
- bruise depth (m): from the impacted surface (the tissue's top, where the plate met
  it) to the far side of the deepest bruised cell;
- bruise width (m): the bruised cells' extent along the plate;
- absorbed energy (J): what the tissue took from the plate. A plate at constant speed
  gives back nothing, so it is the plate's work so far (an upper bound of what the
  tissue keeps: its elastic part would return on unloading, which this protocol does
  not do);
- bruise susceptibility (m^3/J): bruised volume (area x the slab depth ``z0``) per
  absorbed energy. The forces, hence the work, are those of a slab ``z0`` deep, so
  ``z0`` cancels: the susceptibility is area over work per unit depth.
"""

from __future__ import annotations

import numpy as np

from .model import Model
from .observe import ring_polygons


def cell_extents(model: Model, pos: np.ndarray) -> np.ndarray:
    """(cells, 4): each cell's wall extent ``x_min, x_max, y_min, y_max`` (m)."""
    return np.array(
        [
            (p[:, 0].min(), p[:, 0].max(), p[:, 1].min(), p[:, 1].max())
            for p in ring_polygons(model, pos)
        ]
    )


def bruise(
    bruised: np.ndarray, area: np.ndarray, extent: np.ndarray, surface_y: float
) -> dict[str, float]:
    """The bruise of the cells marked ``bruised`` (bool per cell): ``bruised_cells``,
    ``bruised_area`` (m^2), ``bruised_area_fraction``, ``bruise_depth`` and
    ``bruise_width`` (m; 0 without a bruise). ``area`` (m^2) and ``extent``
    (:func:`cell_extents`) per cell, ``surface_y`` the impacted surface's height (m), in
    the turgid layout."""
    if not bruised.any():
        return {
            "bruised_cells": 0,
            "bruised_area": 0.0,
            "bruised_area_fraction": 0.0,
            "bruise_depth": 0.0,
            "bruise_width": 0.0,
        }
    box = extent[bruised]
    return {
        "bruised_cells": int(bruised.sum()),
        "bruised_area": float(area[bruised].sum()),
        "bruised_area_fraction": float(area[bruised].sum() / area.sum()),
        "bruise_depth": float(surface_y - box[:, 2].min()),
        "bruise_width": float(box[:, 1].max() - box[:, 0].min()),
    }


def susceptibility(bruised_area: float, z0: float, energy: float) -> float:
    """Bruise susceptibility (m^3/J): bruised volume ``bruised_area z0`` per absorbed
    ``energy`` (J, of a slab ``z0`` deep; NaN before any energy is absorbed)."""
    return bruised_area * z0 / energy if energy > 0 else float("nan")


def bruise_series(
    times: np.ndarray,
    strain: np.ndarray,
    work: np.ndarray,
    bruised_at: np.ndarray,
    debonded_at: np.ndarray,
    area: np.ndarray,
    extent: np.ndarray,
    surface_y: float,
    z0: float,
) -> list[dict]:
    """The bruise at each record of a press: its ``times`` (s), ``strain``, the plate's
    ``work`` (J) so far, and each cell's time of its first wall failure (``bruised_at``)
    and of its first lamella failure (``debonded_at``; NaN: none). By time, not strain:
    an impactor's strain falls again as it rebounds. One row per record, for bruise.csv."""
    rows = []
    for t, e, w in zip(times, strain, work, strict=True):
        bruised = bruised_at <= t  # NaN compares False: not bruised
        row = {"strain": float(e), **bruise(bruised, area, extent, surface_y)}
        row["debonded_only_cells"] = int(((debonded_at <= t) & ~bruised).sum())
        row["absorbed_energy"] = float(w)
        row["bruise_susceptibility"] = susceptibility(row["bruised_area"], z0, float(w))
        rows.append(row)
    return rows


def threshold_energy(times: np.ndarray, work: np.ndarray, bruised_at: np.ndarray) -> float:
    """The plate's work (J) when the first cell bruised: linear in time between the
    records around that time (NaN if none bruised)."""
    known = bruised_at[np.isfinite(bruised_at)]
    if not len(known):
        return float("nan")
    return float(np.interp(known.min(), times, work))
