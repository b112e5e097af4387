"""Checks across keys, made before anything is allocated: the particle count and the
memory it needs, plate and lid speeds against the sound speed, and the resolutions the
model needs to hold its fluid. Each refusal is a :class:`ConfigError` naming the key,
the value and the limit.
"""

from __future__ import annotations

import functools
import math
import os

from .config import CellConfig, ConfigError, PlatesConfig, Scenario
from .physics.fluid import sound_speed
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
    stretch 3 (a stiffening law)."""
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
    raise ConfigError(
        f"inflation.turgor = {sc.inflation.turgor:g} Pa: more than this cell's wall can "
        f"hold, {p_max:.4g} Pa at wall stretch {lam:.3f} (the limit point of eq 15 for a "
        f"{sc.cell.shape} of cell.size {sc.cell.size:g} m, wall.A {sc.wall.A:g}, wall.B "
        f"{sc.wall.B:g}, wall.beta {sc.wall.beta:g}); ask for less, or a smaller cell "
        "(the limit scales as 1/size), a thicker or stiffer wall (wall.thickness, "
        "wall.youngs_modulus) or less yield (wall.B)"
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
