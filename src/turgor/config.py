"""Scenario configuration: a typed schema of every key, validated once at the boundary.

A scenario is a TOML file (or a dict) of sections; every key has a type, a unit, a
default (the paper's Table 1 through docs/model.md) and an allowed range. Numbers are SI;
a string with a unit (``"5 m/s"``, ``"100 um"``, ``"1 mPa s"``) is converted with pint.
``load_scenario`` rejects unknown keys, wrong types, NaN and out-of-range values with a
:class:`ConfigError` that names the key, the value and what is allowed.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import tomli_w


class ConfigError(ValueError):
    """A scenario key has a value that is not allowed; the message says which and why."""


def spec(
    default: Any,
    unit: str,
    doc: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    choices: tuple[str, ...] | None = None,
    plausible: tuple[float, float] | None = None,
    unset: float | None = None,
) -> Any:
    """A dataclass field carrying its unit, meaning and allowed range. ``plausible``
    bounds what a plant-tissue run can mean (and a machine can hold); a value outside
    is refused with its own message. ``unset``: the marker (outside the range) that
    leaves the key unset, for another key or the structure to decide."""
    meta = {
        "unit": unit,
        "doc": doc,
        "gt": gt,
        "ge": ge,
        "lt": lt,
        "le": le,
        "choices": choices,
        "plausible": plausible,
        "unset": unset,
    }
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class CellConfig:
    shape: str = spec(
        "square",
        "",
        "initial cell shape: a square or circle of the slab (2D), or a sphere (3D: a "
        "triangulated shell around 3D sap, docs/model.md 9)",
        choices=("square", "circle", "sphere"),
    )
    size: float = spec(
        100e-6,
        "m",
        "side of the square, or diameter of the circle or of the sphere at rest",
        gt=0,
        plausible=(1e-6, 1e-2),
    )
    depth: float = spec(
        100e-6, "m", "initial cell depth z0 (out of plane)", gt=0, plausible=(1e-6, 1e-2)
    )
    wall_particles: int = spec(
        100, "", "wall particles on the perimeter, N_w", ge=8, plausible=(8, 100_000)
    )
    fluid_particles: int = spec(
        500, "", "target number of fluid particles, N_f", ge=1, plausible=(1, 1_000_000)
    )
    wall_mass_fraction: float = spec(0.1, "", "share of the cell's mass in its wall", gt=0, lt=1)
    node_spacing: float = spec(
        4e-6,
        "m",
        "sphere: the shell's node spacing (the geodesic mesh nearest it)",
        gt=0,
        plausible=(1e-8, 1e-3),
    )
    fluid_spacing: float = spec(
        4e-6, "m", "sphere: the sap's cubic lattice spacing", gt=0, plausible=(1e-8, 1e-3)
    )
    node_mass_factor: float = spec(
        1.0,
        "",
        "sphere: the shell's nodes weigh this times the wall's own mass (wall.density t0 "
        "per area); > 1 lengthens the time step for slow runs (docs/model.md 9)",
        ge=1,
        plausible=(1, 1e4),
    )


@dataclass(frozen=True)
class WallConfig:
    youngs_modulus: float = spec(
        2400e6,
        "Pa",
        "wall Young's modulus E (G = E/3); plant walls measure 0.01-10 GPa, cellulose "
        "itself up to about 150 GPa",
        gt=0,
        plausible=(1e5, 2e11),
    )
    thickness: float = spec(126e-9, "m", "wall thickness t0", gt=0, plausible=(1e-9, 1e-5))
    density: float = spec(
        1500.0,
        "kg/m^3",
        "sphere: the wall's own density (cell-wall substance, Kellogg & Wangaard 1969)",
        gt=0,
        plausible=(100, 1e4),
    )
    beta: float = spec(0.5, "", "stress ratio sigma_z/sigma_theta, eq (12)", ge=0, le=1)
    A: float = spec(15.0, "", "yield onset steepness, eq (14)", ge=0)
    B: float = spec(0.9, "", "stiffness drop after yield, eq (14); 0 = uni-phasic", ge=0, lt=1)
    damping: float = spec(1e-10, "N s/m", "bond damping gamma (Table 1)", ge=0)
    damping_ratio: float = spec(
        -1.0,
        "",
        "if set (>= 0), sets gamma = zeta sqrt(2 k_w m_w) instead of 'damping'; -1: unset",
        ge=0,
        unset=-1.0,
    )


MU0 = 1e-3  # Pa s: the paper's sap viscosity mu0 (water at 20 deg C)
UNSET_TEMPERATURE = -300.0  # deg C, below absolute zero: fluid.temperature unset
UNSET = -1.0  # the unset marker of keys that another key can stand for
G = 9.81  # m/s^2, standard gravity: the speed a drop height gives


@dataclass(frozen=True)
class FluidConfig:
    density: float = spec(1000.0, "kg/m^3", "reference density rho0", gt=0)
    compression_modulus: float = spec(10e6, "Pa", "kappa = rho0 c^2 / 7, eq (4)", gt=0)
    viscosity: float = spec(
        -1.0,
        "Pa s",
        "dynamic viscosity mu; -1: unset, then water's at fluid.temperature times "
        "fluid.viscosity_factor if that is set, else 1e-3 (mu0, water at 20 deg C)",
        ge=0,
        unset=-1.0,
    )
    temperature: float = spec(
        UNSET_TEMPERATURE,
        "deg C",
        "the sap's temperature, 0-100: its viscosity is liquid water's there (Vogel's "
        "equation, docs/model.md 2) times fluid.viscosity_factor; -300: unset. Not with "
        "fluid.viscosity",
        ge=0,
        le=100,
        unset=UNSET_TEMPERATURE,
    )
    viscosity_factor: float = spec(
        1.0,
        "",
        "multiplies water's viscosity at fluid.temperature (a sap more viscous than "
        "water); only with fluid.temperature",
        gt=0,
    )
    smoothing_length: float = spec(
        5e-6, "m", "SPH smoothing length s (support 2s)", gt=0, plausible=(1e-8, 1e-3)
    )
    initial_pressure: float = spec(0.0, "Pa", "P0 of eq (4); 0 = flaccid start")
    conductivity: float = spec(1e-12, "m/(Pa s)", "physical hydraulic conductivity L_p", ge=0)
    osmotic_mass: str = spec(
        "cell",
        "",
        "eq (7) evaluated with the cell's mean (P, rho), keeping masses uniform, "
        "or with each particle's own",
        choices=("cell", "particle"),
    )
    wall_particles: bool = spec(
        False,
        "",
        "sphere: the shell's nodes are also boundary particles of their cell's sap, in its "
        "density (eq 6) and pressure (eq 3) sums, so that the sap feels the wall's "
        "approach (docs/model.md 9); false: the wall acts on the sap by the contacts alone",
    )
    wall_integral: bool = spec(
        False,
        "",
        "sphere: each shell node is a patch of its cell's sap's boundary, whose integrals "
        "in the pressure (eq 3) and density (eq 6) sums stand for the neighbours the sap "
        "lacks beyond its wall (docs/model.md 9), meant with a contact.r0_wall_fluid "
        "under half the fluid spacing; false: the contacts alone (or wall_particles)",
    )
    wall_particle_scale: float = spec(
        1.0,
        "",
        "multiplies the nodes' boundary mass (1: the mass at which a wall moving into the "
        "sap takes the volume it sweeps; other values for a sensitivity study)",
        gt=0,
    )

    def __post_init__(self) -> None:
        if self.wall_integral and self.wall_particles:
            raise ConfigError(
                "fluid.wall_integral = true and fluid.wall_particles = true: the nodes are "
                "the sap's boundary one way or the other; set at most one of them"
            )
        if self.wall_particle_scale != 1.0 and not self.wall_particles:
            raise ConfigError(
                f"fluid.wall_particle_scale = {self.wall_particle_scale:g}: scales the "
                "nodes' boundary mass, which fluid.wall_particles = false does not use; set "
                "fluid.wall_particles = true, or leave the scale at 1"
            )
        t, set_t = self.temperature, self.temperature != UNSET_TEMPERATURE
        if set_t and self.viscosity != UNSET:
            raise ConfigError(
                f"fluid.viscosity = {self.viscosity:g} and fluid.temperature = {t:g}: set one "
                "(the temperature gives the viscosity); leave the other unset"
            )
        if not set_t and self.viscosity_factor != 1.0:
            raise ConfigError(
                f"fluid.viscosity_factor = {self.viscosity_factor:g}: scales the viscosity "
                "of fluid.temperature, which is unset; set fluid.temperature, or "
                "fluid.viscosity itself"
            )

    def resolved_viscosity(self) -> float:
        """mu in Pa s: ``viscosity`` if set, else water's at ``temperature`` times
        ``viscosity_factor`` if that is set, else :data:`MU0`."""
        from .physics.fluid import water_viscosity

        if self.viscosity != UNSET:
            return self.viscosity
        if self.temperature != UNSET_TEMPERATURE:
            return water_viscosity(self.temperature) * self.viscosity_factor
        return MU0


@dataclass(frozen=True)
class ContactConfig:
    r0_wall_fluid: float = spec(3.5e-6, "m", "LJ r0 between wall and fluid, eq (9)", gt=0)
    f0_wall_fluid: float = spec(3.06e-8, "N m", "LJ f0 between wall and fluid", gt=0)
    r0_wall_wall: float = spec(3.5e-6, "m", "LJ r0, non-bonded wall pairs of one cell", gt=0)
    f0_wall_wall: float = spec(3.06e-8, "N m", "LJ f0, non-bonded wall pairs of one cell", gt=0)
    r0_cross_cell: float = spec(1.5e-6, "m", "LJ r0 between walls of different cells", gt=0)
    f0_cross_cell: float = spec(5.6e-9, "N m", "LJ f0 between walls of different cells", gt=0)
    midpoint_guard: bool = spec(
        True,
        "",
        "a wall bond stretched past 1.5 r0_wall_fluid also repels fluid from its midpoint "
        "(full from 1.7 r0, reach r0/2), so fluid cannot slip between its particles "
        "(docs/model.md 4)",
    )


@dataclass(frozen=True)
class TissueConfig:
    rows: int = spec(6, "", "rows of cells in the brick pattern", ge=1, plausible=(1, 200))
    columns: int = spec(10, "", "cells per row", ge=1, plausible=(1, 200))
    layout: str = spec(
        "brick",
        "",
        "brick: square cells in rows, alternate rows shifted by half a cell (the paper's); "
        "voronoi: rows x columns polygonal cells of unequal size filling the region the "
        "brick tissue fills (a Laguerre diagram, docs/model.md 5); image: the cells of "
        "the label image tissue.image",
        choices=("brick", "voronoi", "image"),
    )
    image: str = spec(
        "",
        "",
        "image: a segmented label image (PNG or TIFF; one integer per cell, 0 = space), a "
        "file or one installed with turgor (turgor/images/)",
    )
    pixel_size: float = spec(1e-6, "m", "image: the label image's pixel", gt=0)
    wall_line_width: float = spec(
        0.0,
        "m",
        "image: labels separated by a line of background (0) no wider than this are "
        "neighbours, the line's pixels shared out between them so that they are built and "
        "bonded as if they touched (segmentations with wall lines: a watershed with "
        "lines, walls traced by hand); 0: only labels that touch",
        ge=0,
        plausible=(0.0, 1e-4),
    )
    border_cells: str = spec(
        "drop",
        "",
        "image: cells whose label touches the image's edge (cut by it) are dropped or kept",
        choices=("drop", "keep"),
    )
    size_cv: float = spec(
        0.25,
        "",
        "voronoi: coefficient of variation of the cell areas (an illustrative value; "
        "measure yours on a micrograph)",
        ge=0,
        le=0.6,
    )
    lloyd_steps: int = spec(
        20, "", "voronoi: relaxation steps (seeds to their centroids): rounder cells", ge=0
    )
    structure: str = spec(
        "dense",
        "",
        "dense: a small gap bonded across every shared face; sparse: a wide gap bonded "
        "only over the central part of each face, so voids open as the cells round up",
        choices=("dense", "sparse"),
    )
    gap: float = spec(
        -1.0,
        "m",
        "wall-to-wall gap between neighbours; -1: unset, then 2 um dense, 15 um sparse",
        ge=0,
        unset=-1.0,
    )
    bonded_fraction: float = spec(
        -1.0,
        "",
        "central share of each shared face that is bonded; -1: unset, then 1 dense, 0.3 sparse",
        ge=0,
        le=1,
        unset=-1.0,
    )
    jitter: float = spec(
        0.2e-6, "m", "cell centres moved by up to this in x and y (seeded by seed)", ge=0
    )

    def __post_init__(self) -> None:
        if self.layout == "image" and not self.image:
            raise ConfigError(
                'tissue.layout = "image" needs tissue.image: the label image to build from'
            )
        if self.image and self.layout != "image":
            raise ConfigError(
                f"tissue.image = {self.image!r} with tissue.layout = {self.layout!r}: set "
                'tissue.layout = "image" to build from it, or leave tissue.image empty'
            )

    def resolved_gap(self) -> float:
        if self.gap >= 0:
            return self.gap
        return 2e-6 if self.structure == "dense" else 15e-6

    def resolved_bonded_fraction(self) -> float:
        if self.bonded_fraction >= 0:
            return self.bonded_fraction
        return 1.0 if self.structure == "dense" else 0.3


@dataclass(frozen=True)
class LamellaConfig:
    stiffness: float = spec(500.0, "N/m", "middle-lamella bond stiffness k_pectin", gt=0)


@dataclass(frozen=True)
class InflationConfig:
    turgor: float = spec(200e3, "Pa", "target turgor; osmotic potential Pi = -turgor", gt=0)
    conductivity: float = spec(3e-6, "m/(Pa s)", "artificially high L_p while inflating", gt=0)
    tolerance: float = spec(0.01, "", "relative band around the target turgor", gt=0, lt=1)
    window: float = spec(10e-6, "s", "moving-mean window for pressure and motion", gt=0)
    settle_tolerance: float = spec(
        2e-3, "", "max relative area change between consecutive windows", gt=0, lt=1
    )
    max_time: float = spec(
        600e-6,
        "s",
        "give up (status 'not_converged') after this; a tissue larger than 6 x 10 cells gets "
        "it times the larger of rows/6 and columns/10",
        gt=0,
    )
    damping_ratio: float = spec(
        -1.0,
        "",
        "if set (>= 0), wall-bond damping ratio zeta while inflating (a settling aid; the "
        "turgid equilibrium does not depend on it); then the wall's own damping again; "
        "-1: unset",
        ge=0,
        unset=-1.0,
    )
    drag: float = spec(
        0.0,
        "1/s",
        "velocity drag a = -drag v on every particle while inflating (a settling aid for "
        "the tissue's slow collective modes; the turgid equilibrium, at rest, does not "
        "depend on it); 0 = none",
        ge=0,
    )
    cache: bool = spec(
        True,
        "",
        "keep each turgid state in the cache and start presses from a cached one made by "
        "the same keys and code (see docs/outputs.md)",
    )


@dataclass(frozen=True)
class PlatesConfig:
    speed: float = spec(
        0.2,
        "m/s",
        "top plate speed (impact scenarios set 5; quasi-static: see docs); -1: unset, "
        "then plates.drop_height gives it",
        gt=0,
        unset=UNSET,
    )
    drop_height: float = spec(
        UNSET,
        "m",
        "the height a free fall reaches the plate's speed from, v = sqrt(2 g h) (g 9.81 "
        "m/s^2); -1: unset. Not with plates.speed",
        ge=0,
        unset=UNSET,
    )
    impactor_areal_mass: float = spec(
        0.0,
        "kg/m^2",
        "> 0: the top plate is an impactor of this mass per contact area (the slab's "
        "width x cell.depth), starting at the plate speed, slowed by the tissue, free to "
        "rebound; the run ends when it leaves the tissue (docs/model.md 7). 0: the plate "
        "keeps its speed (the paper's protocol)",
        ge=0,
    )
    max_strain: float = spec(0.25, "", "stop at this plate strain dX/X", gt=0, lt=1)
    stiffness: float = spec(5000.0, "N/m", "plate contact stiffness k_plate", gt=0)
    record_strain: float = spec(0.0025, "", "strain between records", gt=0, lt=1)
    ramp_strain: float = spec(
        0.0,
        "",
        "the top plate reaches its speed smoothly over this strain (0: starts at full "
        "speed, an impact); see docs/model.md 7",
        ge=0,
        lt=1,
    )
    spring_limit: float = spec(
        0.2,
        "",
        "c of the spring time-step limits dt <= c sqrt(m/k) (wall bonds, contacts, plates, "
        "lamella) while pressing; the acoustic and viscous limits stay, and the inflation "
        "before the press keeps 0.2 (docs/model.md section 8)",
        gt=0,
        le=0.5,
    )

    def __post_init__(self) -> None:
        v, h = self.speed, self.drop_height
        if v != UNSET and h != UNSET:
            raise ConfigError(
                f"plates.speed = {v:g} and plates.drop_height = {h:g}: set one (the drop "
                "height gives the speed); leave the other unset"
            )
        if v == UNSET and not h > 0:
            raise ConfigError(
                f"plates.speed is unset and plates.drop_height = {h:g}: set one of them (> 0)"
            )
        if self.impactor_areal_mass > 0 and self.ramp_strain > 0:
            raise ConfigError(
                f"plates.ramp_strain = {self.ramp_strain:g} with plates.impactor_areal_mass = "
                f"{self.impactor_areal_mass:g}: an impactor meets the tissue at its speed; "
                "set plates.ramp_strain = 0"
            )

    def resolved_speed(self) -> float:
        """The top plate's speed (m/s): ``speed``, or ``sqrt(2 g drop_height)``."""
        if self.drop_height != UNSET:
            return math.sqrt(2.0 * G * self.drop_height)
        return self.speed


@dataclass(frozen=True)
class FailureConfig:
    wall_rupture: bool = spec(
        False,
        "",
        "wall bonds break when stretched past critical_stretch of their turgid length "
        "(presses only; docs/model.md 5)",
    )
    critical_stretch: float = spec(
        1.05, "", "lambda_c: a wall bond breaks when l / l_turgid exceeds it", gt=1, lt=3
    )
    lamella: bool = spec(
        False,
        "",
        "middle-lamella bonds break when |F| - |F_eq| exceeds lamella_force (presses only)",
    )
    lamella_force: float = spec(1e-4, "N", "F_c of lamella debonding", gt=0)
    rupture_law: str = spec(
        "crack",
        "",
        "what a wall bond past critical_stretch becomes: crack, a strip with a through-crack "
        "that holds, drains the cell's sap and separates only once it has run through the "
        "depth; break, the literal law, separated at once (docs/model.md 5)",
        choices=("crack", "break"),
    )
    toughness: float = spec(
        0.63e6,
        "Pa m^0.5",
        "fracture toughness K_Ic of the wall: a crack runs while its stress intensity "
        "reaches it (Chara corallina's wall, Toole et al. 2001)",
        gt=0,
        plausible=(1e4, 1e8),
    )
    flaw_size: float = spec(
        4e-6,
        "m",
        "length along the depth of the crack a wall bond gets when it ruptures (default: "
        "the wall spacing, the smallest hole the slab resolves)",
        gt=0,
        plausible=(1e-8, 1e-3),
    )
    crack_speed: float = spec(
        300.0,
        "m/s",
        "speed at which a crack runs while its stress intensity is at the toughness (a few "
        "tenths of the wall's Rayleigh-wave speed)",
        gt=0,
        plausible=(0.01, 3000.0),
    )
    drain_glued_cracks: bool = spec(
        False,
        "",
        "a crack in a wall strip glued to a neighbour (both ends lamella-bonded) drains too; "
        "by default it does not, since it opens onto the middle lamella and the "
        "neighbour's wall, not onto a free space (docs/model.md 5)",
    )
    crack_opening_scale: float = spec(
        1.0,
        "",
        "multiplies the opening of every crack (1: the opening of a slit in the wall at its "
        "strain); a knob for tests and sensitivity",
        gt=0,
        plausible=(1e-3, 1e3),
    )


@dataclass(frozen=True)
class CavityConfig:
    reynolds: float = spec(1.0, "", "Reynolds number U L rho / mu (sets the viscosity)", gt=0)
    resolution: int = spec(22, "", "fluid particles per side of the box", ge=4, plausible=(4, 3000))
    size: float = spec(100e-6, "m", "side L of the box", gt=0, plausible=(1e-6, 1e-2))
    lid_speed: float = spec(5.0, "m/s", "lid speed U (Mach U/c = 0.02 at 5 m/s)", gt=0)
    pressure: float = spec(
        200e3, "Pa", "background pressure P0: presses the fluid on the walls, as turgor", ge=0
    )
    duration: float = spec(20.0, "L/U", "simulated time, in box-traversal times", gt=0)
    average_from: float = spec(
        0.75, "", "average the velocities from this fraction of the run on", ge=0, lt=1
    )


@dataclass(frozen=True)
class OutputConfig:
    snapshot_strains: tuple[float, ...] = spec(
        (), "", "plate strains at which to save a particle snapshot (PNG)", ge=0, lt=1
    )
    trajectory: bool = spec(
        False,
        "",
        "write VTU frames and trajectory.pvd (ParaView) at every trajectory_every-th record",
    )
    trajectory_every: int = spec(1, "", "records between trajectory frames", ge=1)
    movie: bool = spec(False, "", "write an animated GIF of the run (every stage)")
    movie_every: int = spec(1, "", "records between movie frames", ge=1)
    cells_every: int = spec(1, "", "records between rows of cells_timeseries.csv (tissues)", ge=1)
    checkpoint_interval: float = spec(
        300.0,
        "s",
        "wall time between checkpoints (0: at every record); also at an interrupt",
        ge=0,
    )


@dataclass(frozen=True)
class EngineConfig:
    skin: float = spec(1e-6, "m", "Verlet-list skin", gt=0)
    dt_safety: float = spec(1.0, "", "multiplies every time-step limit", gt=0, le=1)
    depth_closure: bool = spec(
        True, "", "cell depth follows the wall stretch (docs/model.md section 3)"
    )
    threads: int = spec(
        0, "", "compute threads; 0 = one per 300 particles, at most one per core", ge=0
    )
    integrator: str = spec(
        "two-pass",
        "",
        "two-pass: the density rate from the new half-step velocity, in a second pass over "
        "the pairs; one-pass: from a velocity extrapolated with the last two steps' forces, "
        "in the force pass (docs/model.md section 8)",
        choices=("two-pass", "one-pass"),
    )
    perturbation: float = spec(
        0.0,
        "m",
        "moves each fluid particle of the built cells (or cavity) by a uniform random "
        "offset of at most this in x and y, drawn from `seed` (0: none); runs that differ "
        "only in `seed` then give the run-to-run spread of the chaotic flow "
        "(docs/validation.md)",
        ge=0,
    )
    output_interval: float = spec(0.5e-6, "s", "simulated time between records", gt=0)


@dataclass(frozen=True)
class Scenario:
    """A fully resolved scenario: every key present, every value checked."""

    name: str = "custom"
    description: str = ""
    protocol: str = "inflate"
    system: str = "cell"
    seed: int = 0
    cell: CellConfig = CellConfig()
    tissue: TissueConfig = TissueConfig()
    wall: WallConfig = WallConfig()
    fluid: FluidConfig = FluidConfig()
    contact: ContactConfig = ContactConfig()
    lamella: LamellaConfig = LamellaConfig()
    inflation: InflationConfig = InflationConfig()
    plates: PlatesConfig = PlatesConfig()
    failure: FailureConfig = FailureConfig()
    cavity: CavityConfig = CavityConfig()
    output: OutputConfig = OutputConfig()
    engine: EngineConfig = EngineConfig()


PROTOCOLS = ("inflate", "compress", "impact", "cavity")
SYSTEMS = ("cell", "tissue")
IMPACT_SPEED = 5.0  # m/s, paper 3.2
_TOP_SCALARS = {"name": str, "description": str, "protocol": str, "system": str, "seed": int}
_SECTION_TYPES = {  # section name -> its dataclass, in the order of Scenario's fields
    f.name: type(f.default) for f in dataclasses.fields(Scenario) if f.name not in _TOP_SCALARS
}


def _allowed(meta: dict) -> str:
    parts = []
    if meta.get("choices"):
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    for op, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if meta.get(op) is not None:
            parts.append(f"{sym} {meta[op]:g}")
    unit = f" ({meta['unit']})" if meta.get("unit") else ""
    out = ("a finite number " + " and ".join(parts) if parts else "a finite number") + unit
    if meta.get("unset") is not None:
        out += f", or {meta['unset']:g} for unset"
    return out


_UNITS = None


def _to_si(key: str, text: str, unit: str) -> float:
    """``"100 um"`` -> 1e-4 for a field in m (pint); ConfigError if it does not parse or
    has the wrong dimension."""
    global _UNITS
    import pint

    if _UNITS is None:
        _UNITS = pint.UnitRegistry()
    if unit == "L/U":
        raise ConfigError(f"{key} = {text!r}: must be a number (in box-traversal times L/U)")
    try:
        q = _UNITS.Quantity(text)
        value = q.to(unit).magnitude if unit else q.to("dimensionless").magnitude
    except (pint.errors.PintError, ValueError, TypeError, AttributeError, AssertionError) as e:
        shown = unit or "dimensionless"
        raise ConfigError(
            f"{key} = {text!r}: must be a number or a quantity in {shown}; not a quantity "
            f"in {shown} ({e})"
        ) from None
    return float(f"{float(value):.15g}")


def _check_value(key: str, value: Any, ftype: type, meta: dict) -> Any:
    """Coerce and check one value; raise ConfigError naming key, value and the rule."""
    shown = None
    if ftype is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key} = {value!r}: must be true or false")
        return value
    if ftype is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key} = {value!r}: must be a string")
        if meta.get("choices") and value not in meta["choices"]:
            raise ConfigError(f"{key} = {value!r}: must be {_allowed(meta)}")
        return value
    if ftype is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                raise ConfigError(f"{key} = {value!r}: must be an integer, {_allowed(meta)}")
    elif ftype is float:
        if isinstance(value, str):
            text = value
            value = _to_si(key, value, meta.get("unit", ""))
            shown = f"{text!r} (= {value:g} {meta.get('unit', '')})".replace(" )", ")")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key} = {value!r}: must be {_allowed(meta)}")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{key} = {value!r}: must be {_allowed(meta)}")
    if meta.get("unset") is not None and value == meta["unset"]:
        return value  # the marker: another key (or the structure) gives the value
    bad = (
        (meta.get("gt") is not None and not value > meta["gt"])
        or (meta.get("ge") is not None and not value >= meta["ge"])
        or (meta.get("lt") is not None and not value < meta["lt"])
        or (meta.get("le") is not None and not value <= meta["le"])
    )
    if bad:
        raise ConfigError(f"{key} = {shown or repr(value)}: must be {_allowed(meta)}")
    if meta.get("plausible") is not None:
        lo, hi = meta["plausible"]
        if not lo <= value <= hi:
            unit = f" {meta['unit']}" if meta.get("unit") else ""
            raise ConfigError(
                f"{key} = {shown or repr(value)}: outside the plausible range {lo:g} to "
                f"{hi:g}{unit} for this model"
            )
    return value


def _build_section(name: str, cls: type, raw: Any) -> Any:
    if not isinstance(raw, dict):
        raise ConfigError(f"[{name}] must be a table of keys, not {raw!r}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(raw) - set(fields))
    if unknown:
        raise ConfigError(
            f"{name}.{unknown[0]}: unknown key; allowed keys in [{name}]: " + ", ".join(fields)
        )
    values = {}
    for k, f in fields.items():
        key, value = f"{name}.{k}", raw.get(k, f.default)
        if f.type == "tuple[float, ...]":
            if not isinstance(value, list | tuple):
                raise ConfigError(f"{key} = {value!r}: must be a list of numbers")
            values[k] = tuple(sorted(_check_value(key, v, float, f.metadata) for v in value))
            continue
        ftype = {"str": str, "int": int, "float": float, "bool": bool}[f.type]
        values[k] = _check_value(key, value, ftype, f.metadata)
    return cls(**values)


def scenario_from_dict(raw: dict[str, Any]) -> Scenario:
    """Validate a nested dict (as read from TOML) into a :class:`Scenario`."""
    unknown = sorted(set(raw) - set(_TOP_SCALARS) - set(_SECTION_TYPES))
    if unknown:
        allowed = ", ".join([*_TOP_SCALARS, *_SECTION_TYPES])
        raise ConfigError(f"{unknown[0]}: unknown key or section; allowed: {allowed}")
    top: dict[str, Any] = {}
    for k, t in _TOP_SCALARS.items():
        if k in raw:
            v = raw[k]
            if t is int and (isinstance(v, bool) or not isinstance(v, int)):
                raise ConfigError(f"{k} = {v!r}: must be an integer")
            if t is str and not isinstance(v, str):
                raise ConfigError(f"{k} = {v!r}: must be a string")
            top[k] = v
    if top.get("protocol", "inflate") not in PROTOCOLS:
        raise ConfigError(
            f"protocol = {top['protocol']!r}: must be one of " + ", ".join(map(repr, PROTOCOLS))
        )
    if top.get("system", "cell") not in SYSTEMS:
        raise ConfigError(
            f"system = {top['system']!r}: must be one of " + ", ".join(map(repr, SYSTEMS))
        )
    raw_plates = raw.get("plates", {})
    if isinstance(raw_plates, dict) and "speed" not in raw_plates:
        # the protocol sets the default plate speed: impact 5 m/s, else the quasi-static;
        # a drop height stands for it
        speed = IMPACT_SPEED if top.get("protocol") == "impact" else PlatesConfig().speed
        if raw_plates.get("drop_height", UNSET) != UNSET:
            speed = UNSET
        raw = {**raw, "plates": {**raw_plates, "speed": speed}}
    sections = {n: _build_section(n, c, raw.get(n, {})) for n, c in _SECTION_TYPES.items()}
    return Scenario(**top, **sections)


def scenario_to_dict(sc: Scenario) -> dict[str, Any]:
    """The resolved scenario as a plain nested dict (every key, defaults included)."""
    return dataclasses.asdict(sc)


def dump_scenario(sc: Scenario) -> str:
    """TOML text of the resolved scenario; loading it gives back an equal scenario."""
    return tomli_w.dumps(scenario_to_dict(sc))


def parse_override(text: str) -> tuple[list[str], Any]:
    """Parse ``section.key=value`` (value in TOML syntax, bare words taken as strings)."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected section.key=value")
    key, _, value = text.partition("=")
    key = key.strip()
    if not key:
        raise ConfigError(f"--set {text!r}: expected section.key=value")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    return key.split("."), parsed


# keys that stand for one another: setting one (an override, a sweep's value) unsets the
# other as the scenario file had it, unless both are set at once (then refused)
STANDS_FOR = {
    "plates.speed": "plates.drop_height",
    "plates.drop_height": "plates.speed",
    "fluid.viscosity": "fluid.temperature",
    "fluid.temperature": "fluid.viscosity",
}
UNSET_VALUE = {"fluid.temperature": UNSET_TEMPERATURE}  # the others' marker is UNSET


def apply_overrides(raw: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Return a copy of ``raw`` with each ``section.key=value`` override set."""
    out = apply_values(raw, {})  # a copy, even with no overrides
    parsed = [(text, *parse_override(text)) for text in overrides]
    given = {".".join(path) for _, path, _ in parsed}
    for text, path, value in parsed:
        out = apply_values(out, {".".join(path): value}, where=f"--set {text!r}", given=given)
    return out


def apply_values(
    raw: dict[str, Any],
    values: dict[str, Any],
    where: str = "key",
    given: set[str] | None = None,
) -> dict[str, Any]:
    """Return a copy of ``raw`` with each ``"section.key": value`` (or top-level
    ``"key": value``) set; ``where`` names the source in errors. A key of
    :data:`STANDS_FOR` unsets its partner unless the partner is among ``values`` or
    ``given`` (the other keys set with it)."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in raw.items()}
    given = set(values) | (given or set())
    for key, value in values.items():
        path = key.split(".")
        if len(path) == 1:
            out[path[0]] = value
        elif len(path) == 2:
            sec = out.setdefault(path[0], {})
            if not isinstance(sec, dict):
                raise ConfigError(f"{where}: {path[0]} is not a section")
            sec[path[1]] = value
            partner = STANDS_FOR.get(key)
            if partner and partner not in given:
                sec[partner.split(".")[1]] = UNSET_VALUE.get(partner, UNSET)
        else:
            raise ConfigError(f"{where}: keys are section.key, not {key!r}")
    return out


def builtin_scenarios() -> dict[str, Path]:
    """Built-in scenario files by name (the file stem)."""
    folder = resources.files("turgor") / "scenarios"
    return {Path(p.name).stem: Path(str(p)) for p in folder.iterdir() if p.name.endswith(".toml")}


def read_scenario_file(name_or_path: str) -> dict[str, Any]:
    """Raw dict of a built-in scenario (by name) or a TOML file (by path)."""
    known = builtin_scenarios()
    path = known.get(name_or_path, Path(name_or_path))
    if not path.is_file():
        raise ConfigError(
            f"scenario {name_or_path!r}: no such built-in scenario or file; built-in: "
            + ", ".join(sorted(known))
        )
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"scenario file {str(path)!r}: not valid TOML ({exc})") from None


def load_scenario(name_or_path: str, overrides: list[str] | None = None) -> Scenario:
    """Read, override and validate a scenario: the one entry point from outside."""
    raw = apply_overrides(read_scenario_file(name_or_path), overrides or [])
    return scenario_from_dict(raw)


def reference_markdown() -> str:
    """A Markdown table of every key: section.key, default, unit, allowed, meaning."""
    lines = [
        "# Scenario keys",
        "",
        "Every key a scenario file or `--set` accepts (SI units). Generated from the schema",
        "in `src/turgor/config.py`: `python -m turgor.config > docs/config.md` (a test",
        "checks that this file is current).",
        "",
        "| key | default | unit | allowed | meaning |",
        "|---|---|---|---|---|",
        "| `name` | `custom` | | string | scenario name |",
        "| `description` | | | string | one line shown by `turgor scenarios` |",
        "| `protocol` | `inflate` | | " + ", ".join(PROTOCOLS) + " | what the run does |",
        "| `system` | `cell` | | " + ", ".join(SYSTEMS) + " | one cell, or a tissue of cells |",
        "| `seed` | `0` | | integer | random seed for randomised layouts and "
        "`engine.perturbation` (otherwise unused) |",
    ]
    for name, cls in _SECTION_TYPES.items():
        for f in dataclasses.fields(cls):
            m = f.metadata
            if f.type in ("float", "int"):
                allowed = _allowed(m).removeprefix("a finite number").split(" (")[0].strip()
                allowed = allowed or "any"
            elif f.type == "bool":
                allowed = "true, false"
            elif f.type == "tuple[float, ...]":
                allowed = "list of numbers " + _allowed(m).removeprefix("a finite number ")
            else:
                allowed = ", ".join(m["choices"] or ())
            if m.get("plausible"):
                lo, hi = m["plausible"]
                allowed += f"; plausible {lo:g} to {hi:g}"
            default = f"{f.default:g}" if isinstance(f.default, float) else str(f.default)
            default = "[]" if f.default == () else default
            lines.append(
                f"| `{name}.{f.name}` | `{default}` | {m['unit']} | {allowed} | {m['doc']} |"
            )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(reference_markdown(), end="")
