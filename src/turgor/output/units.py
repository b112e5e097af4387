"""The unit of every number a run's ``summary.json`` can hold, and the ``units`` map of a
summary: the units of the keys it has, no others.

``""`` marks a dimensionless number (a strain, a stretch, a ratio, a share), ``"count"``
a whole number of things (particles, bonds, cells, steps). A dict-valued key maps to
one unit for all its numbers or to a dict of its own keys' units.
"""

from __future__ import annotations

from typing import Any

S, PA, M, N, COUNT, ONE = "s", "Pa", "m", "N", "count", ""

UNITS: dict[str, str | dict[str, str]] = {
    # the run
    "n_particles": COUNT,
    "n_fluid": COUNT,
    "n_wall": COUNT,
    "n_cells": COUNT,
    "n_lamella": COUNT,
    "dt": S,
    "dt_limits": S,
    "n_steps": COUNT,
    "steps_run": COUNT,
    "resumed_from_step": COUNT,
    "interrupted_at_step": COUNT,
    "exit_status": ONE,
    "simulated_time": S,
    "wall_time_s": S,
    "wall_time_total_s": S,
    "stepping_wall_time_s": S,
    "particle_steps_per_s": "1/s",
    "neighbour_rebuilds": COUNT,
    "movie_frames": COUNT,
    # inflation and the turgid state
    "target_turgor": PA,
    "inflation_time": S,
    "inflation_steps": COUNT,
    "inflation_max_time": S,
    "volumetric_modulus": PA,
    "volumetric_modulus_min": PA,
    "volumetric_modulus_max": PA,
    "cell_volumetric_modulus": PA,
    "turgid_mean_turgor": PA,
    "turgid_mean_eos_pressure": PA,
    "turgid_mean_stretch": ONE,
    "final_mean_turgor": PA,
    "final_mean_eos_pressure": PA,
    "final_mean_stretch": ONE,
    "final_max_stretch": ONE,
    "final_max_turgid_stretch": ONE,
    "laplace_relative_error": ONE,
    "laplace_relative_error_eos_pressure": ONE,
    "void_fraction": ONE,
    "cell_area_cv": ONE,
    "final_void_fraction": ONE,
    "lamella_bonds": COUNT,
    "f_eq_median": N,
    "f_eq_min": N,
    "f_eq_max": N,
    "f_eq_fraction_above_f_c": ONE,
    "leaked_fluid_particles": COUNT,
    "final_leaked_fluid_particles": COUNT,
    "first_leak": {"time": S, "strain": ONE, "particles": COUNT},
    # presses
    "plate_speed": "m/s",
    "strain_rate": "1/s",
    "drop_height_equivalent": M,
    "press_time": S,
    "press_steps": COUNT,
    "press_dt": S,
    "press_dt_limits": S,
    "max_strain": ONE,
    "initial_gap": M,
    "initial_width": M,
    "peak_force_top": N,
    "peak_force_bottom": N,
    "final_force_top": N,
    "final_force_bottom": N,
    "peak_force_top_per_depth": "N/m",
    "peak_force_bottom_per_depth": "N/m",
    "final_ke_ratio": ONE,
    "fluid_mass_change": ONE,
    "drained_sap_fraction": ONE,
    "osmotic_exchange_fraction": ONE,
    "escaped_fluid_fraction": ONE,
    # failure
    "cracked_wall_bonds": COUNT,
    "separated_wall_bonds": COUNT,
    "broken_wall_bonds": COUNT,
    "broken_lamella_bonds": COUNT,
    "ruptured_cells": COUNT,
    "intact_cells": COUNT,
    "cracked_cells": COUNT,
    "drained_cells": COUNT,
    "opened_cells": COUNT,
    "ruptured_cell_fraction": ONE,
    "failed_bond_fraction": ONE,
    "separated_share_of_ruptured_walls": ONE,
    "damage_onset_strain": ONE,
    "strain_at_nrc_10": ONE,
    "strain_at_nrc_50": ONE,
    "strain_at_nfb_10": ONE,
    "damaged_cells": COUNT,
    "impactor_mass": "kg",
    "impact_energy": "J",
    "contact_time": S,
    "rebound_speed": "m/s",
    "restitution": ONE,
    "impact_absorbed_energy": "J",
    "bruised_cells": COUNT,
    "bruised_area": "m^2",
    "bruised_area_fraction": ONE,
    "bruise_depth": M,
    "bruise_width": M,
    "debonded_only_cells": COUNT,
    "absorbed_energy": "J",
    "bruise_susceptibility": "m^3/J",
    "bruise_threshold_energy": "J",
    "mean_depth_of_damaged_cells": M,
    "mean_depth_of_first_tenth": M,
    "first_breaks_at_junction": ONE,
    "lamella_breaks_peeling": ONE,
    "first_wall_breaks_at_top_plate": ONE,
    "wall_share_near_junction": ONE,
    "nrc_sigmoid": {"amplitude": ONE, "e50": ONE, "width": ONE, "rms": ONE, "rms_line": ONE},
    # the cavity
    "viscosity": "Pa s",
    "reynolds": ONE,
    "samples": COUNT,
    "rms_error_u": "lid speed",
    "rms_error_v": "lid speed",
    "max_error_u": "lid speed",
    "max_error_v": "lid speed",
    "u_min_sph": "lid speed",
    "u_min_fd": "lid speed",
}


def _numeric(v: Any) -> bool:
    if isinstance(v, bool):
        return False
    if isinstance(v, int | float):
        return True
    return isinstance(v, dict) and any(_numeric(x) for x in v.values())


def units_of(summary: dict[str, Any]) -> dict[str, str | dict[str, str]]:
    """The ``units`` map of ``summary``: :data:`UNITS` of each key it holds."""
    return {k: UNITS[k] for k in summary if k in UNITS}


def without_unit(summary: dict[str, Any]) -> list[str]:
    """Keys of ``summary`` holding numbers that :data:`UNITS` gives no unit for (the
    provenance, whose numbers are versions and counts of cores, aside)."""
    return [k for k, v in summary.items() if _numeric(v) and k not in UNITS and k != "provenance"]
