"""Checks across keys, made before anything is allocated: the particle count and the
memory it needs, plate and lid speeds against the sound speed, and the resolutions the
model needs to hold its fluid. Each refusal is a :class:`ConfigError` naming the key,
the value and the limit.
"""

from __future__ import annotations

import functools
import math
import os

import numpy as np

from .config import CellConfig, ConfigError, PlatesConfig, Scenario
from .physics.fluid import sound_speed
from .physics.membrane import sphere_limit_point
from .physics.wall import cell_depth, wall_tension

MAX_PARTICLES = 20_000_000
BYTES_PER_PARTICLE = (
    2_000  # state, work buffers and a Verlet list of ~40 entries (measured ~1.2 kB)
)
DEFAULT_SPRING_LIMIT = PlatesConfig().spring_limit
# fluid.smoothing_length over the fluid spacing: the lowest ratio at which every case of
# the resolution map ran (experiments/limits.py: 60-200 wall particles, 100 and 200 kPa,
# 1 and 100 mPa s; 0.66 failed 5 of its 12 cases), and the most neighbours
MIN_SMOOTHING_RATIO = 0.72
MAX_SMOOTHING_RATIO = 4.0
MAX_MACH = 0.1  # weakly compressible SPH: density errors grow like Mach^2 (1 % at 0.1)
# m/s: the plate speed at which a press is rate-converged (the single cell: 0.2 against
# 0.05 m/s; the 60-cell dense tissue at mu0: within 2.23 % of 0.05 m/s from 5 % strain;
# docs/validation.md, the rate checks)
RATE_CONVERGED_SPEED = 0.2
MEMORY_SHARE = 0.5  # of the memory available now


def available_memory() -> int:
    """Bytes of memory available now (MemAvailable on Linux; physical memory elsewhere)."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 1 << 34


def particle_estimate(sc: Scenario) -> tuple[int, str]:
    """(particles, the key that sets them) of the scenario's system, before building."""
    if sc.protocol == "cavity":
        n = sc.cavity.resolution
        lid = math.ceil(sc.cavity.duration + 1) * n
        return n * n + 4 * n + lid, "cavity.resolution"
    if sc.cell.shape == "sphere":  # nodes at ~ 0.9 s^2 of shell each, a cubic lattice inside
        c = sc.cell
        r = c.size / 2
        inner = max(r - sc.contact.r0_wall_fluid, 0.0)
        nodes = 4 * math.pi * r * r / (0.9 * c.node_spacing**2)
        fluid = 4 / 3 * math.pi * inner**3 / c.fluid_spacing**3
        return round(nodes + fluid), "cell.fluid_spacing"
    per_cell = sc.cell.wall_particles + sc.cell.fluid_particles
    if sc.system == "tissue":
        return per_cell * sc.tissue.rows * sc.tissue.columns, "tissue.rows"
    return per_cell, "cell.fluid_particles"


def flaccid_perimeter(cell: CellConfig) -> float:
    """The cell's wall length before inflation (m): a square's 4 sides or a circle's."""
    return 4 * cell.size if cell.shape == "square" else math.pi * cell.size


def fluid_area(sc: Scenario) -> float:
    """The area the cell's fluid is built in (m^2): inside the wall by the wall-fluid
    contact radius (build.py's lattices)."""
    c, r0 = sc.cell, sc.contact.r0_wall_fluid
    return (c.size - 2 * r0) ** 2 if c.shape == "square" else math.pi * (c.size / 2 - r0) ** 2


def smoothing_ratio(sc: Scenario) -> float:
    """``fluid.smoothing_length`` over the fluid spacing the cell is built with,
    ``sqrt(fluid area / fluid_particles)`` (the resolution check's number)."""
    return sc.fluid.smoothing_length / math.sqrt(fluid_area(sc) / sc.cell.fluid_particles)


def ring_turgor(lam: float, sc: Scenario) -> float:
    """Turgor (Pa) that a free cell's wall holds at stretch ``lam``: Laplace's law on eq
    (15), ``P = F(lam) / (R h)``, for the round shape any free single cell inflates to,
    ``R = lam L0 / (2 pi)`` from its flaccid perimeter ``L0`` (m) and ``h`` the depth
    closure ``z0 alpha(lam) lam`` (docs/model.md 3; ``z0`` without the closure)."""
    c, w = sc.cell, sc.wall
    radius = lam * flaccid_perimeter(c) / (2 * math.pi)
    depth = cell_depth.py_func(c.depth, lam, w.beta) if sc.engine.depth_closure else c.depth
    g = w.youngs_modulus / 3.0
    return wall_tension.py_func(lam, g, c.depth, w.thickness, w.beta, w.A, w.B) / (radius * depth)


@functools.lru_cache(maxsize=64)  # a pure function of the (frozen) scenario; 50 ms a scan
def wall_limit_point(sc: Scenario) -> tuple[float, float] | None:
    """(turgor in Pa, stretch) at the peak of :func:`ring_turgor` over stretch 1-3: the
    most a free single cell's wall law can hold (past it the wall stretches on under a
    falling pressure, a balloon's limit point), or None where the turgor still rises at
    stretch 3 (a stiffening law). A sphere's is its 3D law's: physics/membrane.py
    ``sphere_limit_point``, at the shell's equibiaxial stretch."""
    if sc.cell.shape == "sphere":
        w = sc.wall
        return sphere_limit_point(
            sc.cell.size / 2, w.youngs_modulus / 3, w.thickness, w.A, w.B, w.beta
        )
    n = 2000
    best, at = -1.0, 1.0
    for i in range(n + 1):
        lam = 1.0 + 2.0 * i / n
        t = ring_turgor(lam, sc)
        if t > best:
            best, at = t, lam
    if at >= 3.0:
        return None
    lo, hi = at - 2.0 / n, at + 2.0 / n  # refine the peak by golden-section search
    for _ in range(60):
        m1, m2 = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
        if ring_turgor(m1, sc) < ring_turgor(m2, sc):
            lo = m1
        else:
            hi = m2
    at = 0.5 * (lo + hi)
    return ring_turgor(at, sc), at


def limit_stretch(sc: Scenario) -> float:
    """The stretch of :func:`wall_limit_point`; infinite where the wall law has none."""
    peak = wall_limit_point(sc)
    return peak[1] if peak else math.inf


def _check_limit_point(sc: Scenario) -> None:
    """A single cell asked for more turgor than its wall law can hold runs until it blows
    up (a 100 um circle at 350 kPa: a fluid particle at 189 m/s after 288 us)."""
    peak = wall_limit_point(sc)
    if peak is None or sc.inflation.turgor <= peak[0]:
        return
    p_max, lam = peak
    law = "the 3D membrane" if sc.cell.shape == "sphere" else "eq 15"
    raise ConfigError(
        f"inflation.turgor = {sc.inflation.turgor:g} Pa: more than this cell's wall can "
        f"hold, {p_max:.4g} Pa at wall stretch {lam:.3f} (the limit point of {law} for a "
        f"{sc.cell.shape} of cell.size {sc.cell.size:g} m, wall.A {sc.wall.A:g}, wall.B "
        f"{sc.wall.B:g}, wall.beta {sc.wall.beta:g}); ask for less, or a smaller cell "
        "(the limit scales as 1/size), a thicker or stiffer wall (wall.thickness, "
        "wall.youngs_modulus) or less yield (wall.B)"
    )


def _check_sphere(sc: Scenario) -> None:
    """A 3D cell's mesh and lattice: nodes close enough that fluid cannot pass between
    them, room for sap inside, and a kernel with neighbours enough."""
    c, r0 = sc.cell, sc.contact.r0_wall_fluid
    if sc.output.movie:
        raise ConfigError(
            "output.movie = true: the movie draws the slab; a sphere's run writes its "
            "sections as PNGs (output.snapshot_strains) and ParaView frames "
            "(output.trajectory)"
        )
    if c.node_spacing >= 2 * r0:
        raise ConfigError(
            f"cell.node_spacing = {c.node_spacing:g} m: not below 2 x contact.r0_wall_fluid "
            f"= {2 * r0:g} m, so fluid would pass between the shell's nodes"
        )
    if c.size / 2 - r0 < 2 * c.fluid_spacing:
        raise ConfigError(
            f"cell.size = {c.size:g} m: no room for a sap lattice of cell.fluid_spacing "
            f"{c.fluid_spacing:g} m inside the wall's contact radius (contact.r0_wall_fluid "
            f"= {r0:g} m)"
        )
    ratio = sc.fluid.smoothing_length / c.fluid_spacing
    if not MIN_SMOOTHING_RATIO <= ratio <= MAX_SMOOTHING_RATIO:
        raise ConfigError(
            f"cell.fluid_spacing = {c.fluid_spacing:g} m: fluid.smoothing_length / spacing "
            f"= {ratio:.3g}, outside {MIN_SMOOTHING_RATIO}-{MAX_SMOOTHING_RATIO:g} (too few "
            "neighbours in the kernel, or thousands); choose a spacing between "
            f"{sc.fluid.smoothing_length / MAX_SMOOTHING_RATIO:.3g} and "
            f"{sc.fluid.smoothing_length / MIN_SMOOTHING_RATIO:.3g} m"
        )


def _check_tissue(sc: Scenario) -> None:
    t = sc.tissue
    if sc.cell.shape != "square":
        raise ConfigError(
            f"cell.shape = {sc.cell.shape!r}: a tissue is built of square cells (brick "
            "pattern); use 'square'"
        )
    gap, r0 = t.resolved_gap(), sc.contact.r0_cross_cell
    if 2 * t.jitter >= gap - r0:
        raise ConfigError(
            f"tissue.jitter = {t.jitter:g} m: two neighbours moved towards each other would "
            f"start closer than contact.r0_cross_cell ({r0:g} m) across the gap {gap:g} m; "
            f"keep it below {(gap - r0) / 2:g} m"
        )
    if gap >= sc.cell.size:
        raise ConfigError(f"tissue.gap = {gap:g} m: must be smaller than cell.size")


def check_plausible(sc: Scenario) -> None:
    """Raise ConfigError if the scenario cannot make sense or cannot fit this machine."""
    n, key = particle_estimate(sc)
    value = {"cavity.resolution": sc.cavity.resolution, "tissue.rows": sc.tissue.rows}.get(
        key, sc.cell.fluid_particles
    )
    if n > MAX_PARTICLES:
        raise ConfigError(
            f"{key} = {value}: {n:,} particles, more than the limit {MAX_PARTICLES:,}"
        )
    need, have = n * BYTES_PER_PARTICLE, available_memory()
    if need > MEMORY_SHARE * have:
        raise ConfigError(
            f"{key} = {value}: {n:,} particles need about {need / 2**30:.1f} GiB, more than "
            f"half of the {have / 2**30:.1f} GiB available"
        )
    c = sound_speed(sc.fluid.compression_modulus, sc.fluid.density)
    speeds = [("cavity.lid_speed", sc.cavity.lid_speed)] if sc.protocol == "cavity" else []
    if sc.protocol in ("compress", "impact"):
        speeds.append(("plates.speed", sc.plates.resolved_speed()))
    for k, v in speeds:
        if v > MAX_MACH * c:
            raise ConfigError(
                f"{k} = {v:g} m/s: must stay below {MAX_MACH:g} of the fluid's sound speed "
                f"({MAX_MACH * c:.3g} m/s, from fluid.compression_modulus and fluid.density): "
                "the weakly compressible fluid is wrong beyond it"
            )
    fail = sc.failure
    for key, on in (("wall_rupture", fail.wall_rupture), ("lamella", fail.lamella)):
        if on and sc.protocol not in ("compress", "impact"):
            raise ConfigError(
                f"failure.{key} = true: the failure laws act during presses only "
                f"(protocol 'compress' or 'impact'), not with protocol {sc.protocol!r}"
            )
    if fail.wall_rupture and sc.plates.spring_limit != DEFAULT_SPRING_LIMIT:
        raise ConfigError(
            f"plates.spring_limit = {sc.plates.spring_limit:g} with failure.wall_rupture = true: "
            f"with wall rupture the press must step at the default {DEFAULT_SPRING_LIMIT:g} (at "
            "0.4 a dense tissue hit at 5 m/s blew up as its walls broke open: a wall particle "
            "at 148 m/s; docs/model.md section 8). The tissue-compress and tissue-impact "
            "scenarios press at 0.4: for rupture use tissue-compress-rupture or "
            f"tissue-impact-rupture, or set plates.spring_limit={DEFAULT_SPRING_LIMIT:g}"
        )
    if fail.wall_rupture and fail.rupture_law == "crack" and fail.flaw_size >= sc.cell.depth:
        raise ConfigError(
            f"failure.flaw_size = {fail.flaw_size:g} m: a crack runs along the wall's depth, "
            f"so it must start shorter than cell.depth ({sc.cell.depth:g} m); for bonds that "
            "separate at once use failure.rupture_law = 'break'"
        )
    if fail.lamella and sc.system != "tissue":
        raise ConfigError(
            "failure.lamella = true: a single cell has no middle lamella; use system = 'tissue'"
        )
    if sc.protocol == "cavity":
        return
    pl = sc.plates
    if sc.protocol in ("compress", "impact") and pl.ramp_strain >= pl.max_strain:
        raise ConfigError(
            f"plates.ramp_strain = {pl.ramp_strain:g}: must be below plates.max_strain "
            f"({pl.max_strain:g}), or the plate never reaches its speed"
        )
    if sc.system == "tissue":
        _check_tissue(sc)
    else:
        _check_limit_point(sc)
    if sc.cell.shape == "sphere":
        _check_sphere(sc)
        return
    cell = sc.cell
    perimeter = flaccid_perimeter(cell)
    spacing = perimeter / cell.wall_particles
    r0 = sc.contact.r0_wall_fluid
    if spacing >= 2 * r0:
        raise ConfigError(
            f"cell.wall_particles = {cell.wall_particles}: wall spacing {spacing:.3g} m is not "
            f"below 2 x contact.r0_wall_fluid = {2 * r0:.3g} m, so fluid would pass between "
            f"wall particles; use at least {math.ceil(perimeter / (2 * r0)) + 1} wall particles"
        )
    inner = fluid_area(sc)
    if cell.size <= 2 * r0 or inner <= 0:
        raise ConfigError(
            f"cell.size = {cell.size:g} m: no room for fluid inside the wall's contact radius "
            f"(contact.r0_wall_fluid = {r0:g} m)"
        )
    ratio = smoothing_ratio(sc)
    dx = sc.fluid.smoothing_length / ratio
    if ratio < MIN_SMOOTHING_RATIO:
        need = math.ceil(inner * (MIN_SMOOTHING_RATIO / sc.fluid.smoothing_length) ** 2)
        raise ConfigError(
            f"cell.fluid_particles = {cell.fluid_particles}: fluid spacing {dx:.3g} m gives "
            f"fluid.smoothing_length / spacing = {ratio:.3f}, below "
            f"{MIN_SMOOTHING_RATIO}: with so few neighbours in the kernel the inflating "
            "fluid goes unstable (the resolution map of docs/validation.md: 0.59 and 0.66 "
            f"failed, 0.72 ran in every case); use at least {need} fluid particles for this "
            "cell, or a larger fluid.smoothing_length"
        )
    if ratio > MAX_SMOOTHING_RATIO:
        raise ConfigError(
            f"cell.fluid_particles = {cell.fluid_particles}: fluid spacing {dx:.3g} m gives "
            f"fluid.smoothing_length / spacing = {ratio:.2g}, above {MAX_SMOOTHING_RATIO:g} "
            "(thousands of neighbours in the kernel); use fewer fluid particles"
        )


CRACK_KEYS = ("toughness", "flaw_size", "crack_speed", "drain_glued_cracks", "crack_opening_scale")
LAYOUT_ONLY = {  # tissue keys that only one layout reads
    "image": ("image", "pixel_size", "border_cells", "wall_line_width"),
    "voronoi": ("size_cv", "lloyd_steps"),
    "brick": ("jitter",),
}


# keys that only the slab's cells read, and only the sphere's
SLAB_ONLY = (
    "cell.depth",
    "cell.wall_particles",
    "cell.fluid_particles",
    "cell.wall_mass_fraction",
    "wall.damping_ratio",
    "engine.depth_closure",
)
SPHERE_ONLY = ("cell.node_spacing", "cell.fluid_spacing", "cell.node_mass_factor", "wall.density")


def inert_keys(sc: Scenario) -> list[tuple[str, str]]:
    """``(key, why)`` of every key set away from its default that does nothing in this
    scenario: a section its protocol or system does not have (plates in an inflation,
    a tissue's keys for a single cell, cells in the cavity), a failure law's details
    while the law is off, another layout's keys, an output's interval while the output
    is off. The default is that of a scenario of the same protocol and system (an
    impact's plate speed is 5 m/s, a compression's 0.2), so a file written by
    ``turgor show`` (every key, at its default) passes."""
    from .config import scenario_from_dict
    from .lifecycle import flat_scenario

    press = sc.protocol in ("compress", "impact")
    off: dict[str, str] = {}  # section or section.key -> why it does nothing
    if sc.protocol == "cavity":
        for sec in ("tissue", "lamella", "inflation", "plates", "failure"):
            off[sec] = "the cavity (protocol 'cavity') has no cells, plates or tissue"
        for k in (
            "shape",
            "size",
            "wall_particles",
            "fluid_particles",
            "wall_mass_fraction",
            "node_spacing",
            "fluid_spacing",
            "node_mass_factor",
        ):
            off[f"cell.{k}"] = "the cavity is sized by cavity.size and cavity.resolution"
    else:
        off["cavity"] = f"protocol {sc.protocol!r} is not the cavity"
    if not press:
        if sc.protocol != "cavity":
            off["plates"] = f"protocol {sc.protocol!r} has no plates (only compress and impact)"
            off["failure"] = "the failure laws act during presses only (compress, impact)"
        off["output.snapshot_strains"] = "snapshots are taken at plate strains, in presses"
    if sc.system != "tissue":
        off["tissue"] = "a single cell (system = 'cell') is no tissue"
        off["lamella"] = "a single cell (system = 'cell') has no middle lamella"
        off["output.cells_every"] = "cells_timeseries.csv is written for tissues"
    else:
        for layout, keys in LAYOUT_ONLY.items():
            if layout != sc.tissue.layout:
                for k in keys:
                    off.setdefault(
                        f"tissue.{k}",
                        f"only tissue.layout = {layout!r} reads it (this is {sc.tissue.layout!r})",
                    )
    if sc.protocol != "cavity":
        if sc.cell.shape == "sphere":
            for k in SLAB_ONLY:
                off.setdefault(k, "a sphere (cell.shape = 'sphere') is 3D: the slab's key")
        else:
            for k in SPHERE_ONLY:
                off.setdefault(k, "only a sphere (cell.shape = 'sphere') reads it")
    f = sc.failure
    if sc.cell.shape == "sphere":  # a shell's triangle is removed: no crack, no drain law
        for k in ("rupture_law", *CRACK_KEYS):
            off.setdefault(
                f"failure.{k}", "a sphere's wall rupture removes triangles: it has no crack"
            )
    if not f.wall_rupture:
        for k in ("critical_stretch", "rupture_law", *CRACK_KEYS):
            off.setdefault(f"failure.{k}", "failure.wall_rupture is off")
    elif f.rupture_law == "break":
        for k in CRACK_KEYS:
            off.setdefault(
                f"failure.{k}", "the literal law (failure.rupture_law = 'break') has no crack"
            )
    if not f.lamella:
        off.setdefault("failure.lamella_force", "failure.lamella is off")
    for out, key in (("trajectory", "trajectory_every"), ("movie", "movie_every")):
        if not getattr(sc.output, out):
            off.setdefault(f"output.{key}", f"output.{out} is off")
    default = flat_scenario(scenario_from_dict({"protocol": sc.protocol, "system": sc.system}))
    found = []
    for key, value in flat_scenario(sc).items():
        why = off.get(key, off.get(key.split(".")[0]))  # the key's own reason, or its section's
        if why is not None and value != default[key]:
            found.append((key, why))
    return found


def check_keys_used(sc: Scenario) -> None:
    """Refuse a scenario with a key set that does nothing in it (:func:`inert_keys`):
    the run would ignore what was asked."""
    from .lifecycle import flat_scenario

    found = inert_keys(sc)
    if found:
        key, why = found[0]
        value = flat_scenario(sc)[key]
        more = f" (and {len(found) - 1} more: " + ", ".join(k for k, _ in found[1:]) + ")"
        raise ConfigError(
            f"{key} = {value!r}: does nothing in this scenario ({why}); leave it at its "
            "default or set what would use it" + (more if len(found) > 1 else "")
        )


# the engine's best speed on the 2-core machine it was measured on (docs/performance.md):
# particle-steps per second of a large system, and steps per second of a small one
PEAK_PARTICLE_STEPS_PER_S = 2e7
PEAK_STEPS_PER_S = 5e4
MAX_RUN_WALL_TIME = 2 * 86400.0  # s: a run estimated to take longer is refused
MAX_RECORD_WALL_TIME = 60.0  # s: records (and the progress lines) at least this often
DT_KEYS = {  # each time-step limit (Model.time_step_limits) and the keys that set it
    "acoustic": "fluid.compression_modulus, fluid.smoothing_length",
    "viscous": "fluid.viscosity",
    "wall": "wall.youngs_modulus, wall.thickness",
    "contact_wall_fluid": "contact.f0_wall_fluid",
    "contact_wall_wall": "contact.f0_wall_wall",
    "contact_cross_cell": "contact.f0_cross_cell",
    "plate": "plates.stiffness",
    "lamella": "lamella.stiffness",
    "damping": "wall.damping, wall.damping_ratio",
}


def run_length(sc: Scenario, model, pos, dt: float, inflating: bool, size_factor: float) -> dict:
    """The most simulated time the scenario's stages can take (s: the inflation's
    ``inflation.max_time`` times ``size_factor``, the press to ``plates.max_strain`` at
    its speed from the gap of the wall particles at ``pos``, the cavity's duration), its
    steps at ``dt`` and the least wall time they take at this machine's best speed (s;
    one step costs at least ``1 / PEAK_STEPS_PER_S`` and each particle
    ``1 / PEAK_PARTICLE_STEPS_PER_S``); the steps between two records and their wall time
    likewise."""
    n = model.n_particles
    per_step = max(1.0 / PEAK_STEPS_PER_S, n / PEAK_PARTICLE_STEPS_PER_S)
    simulated, record = 0.0, 0.0
    if sc.protocol == "cavity":
        c = sc.cavity
        simulated = c.duration * c.size / c.lid_speed
        record = sc.engine.output_interval
    else:
        if inflating:
            simulated += sc.inflation.max_time * size_factor
            record = sc.engine.output_interval
        if sc.protocol in ("compress", "impact"):
            pl = sc.plates
            from .model import FLUID

            wall = model.topology.particle_kind != FLUID
            gap = float(np.ptp(pos[wall, 1])) if wall.any() else 0.0
            v = pl.resolved_speed()
            simulated += (pl.max_strain + pl.ramp_strain) * gap / v
            record = max(record, pl.record_strain * gap / v)
    steps = simulated / dt
    return {
        "simulated_time": simulated,
        "steps": steps,
        "wall_time": steps * per_step,
        "record_steps": record / dt,
        "record_wall_time": record / dt * per_step,
    }


def check_run_length(
    sc: Scenario, model, pos, dt: float, inflating: bool, size_factor: float
) -> None:
    """Refuse, before any step, a run that even at this machine's best speed would take
    longer than :data:`MAX_RUN_WALL_TIME`, or go longer than :data:`MAX_RECORD_WALL_TIME`
    without a record (so without a progress line): the message gives the estimate and
    the keys that set the time step."""
    est = run_length(sc, model, pos, dt, inflating, size_factor)
    limits = model.time_step_limits()
    smallest = min(limits, key=limits.get)
    keys = DT_KEYS.get(smallest, "engine.dt_safety")
    why = (
        f"its time step is {dt:.3g} s, set by the {smallest} limit ({keys}; "
        "docs/model.md 8) times engine.dt_safety"
    )
    if est["wall_time"] > MAX_RUN_WALL_TIME:
        raise ConfigError(
            f"this run needs up to {est['steps']:.3g} steps ({est['simulated_time']:.3g} s "
            f"simulated): at least {est['wall_time'] / 3600:.3g} h on this machine, more "
            f"than the {MAX_RUN_WALL_TIME / 3600:.0f} h a run may take; {why}. Check those "
            "keys (a stiffer wall or fluid takes smaller steps), or shorten the run "
            "(inflation.max_time, plates.max_strain)"
        )
    if est["record_wall_time"] > MAX_RECORD_WALL_TIME:
        raise ConfigError(
            f"records would come every {est['record_steps']:.3g} steps, at least "
            f"{est['record_wall_time']:.3g} s apart on this machine (more than "
            f"{MAX_RECORD_WALL_TIME:g} s without a progress line or a checkpoint); {why}. "
            "Record more often (engine.output_interval, plates.record_strain)"
        )
