"""Run a scenario into a run folder: the Python API behind ``turgor run``.

A run is a pure function of its resolved scenario (and, with ``turgid``, of the turgid
state it starts from). The scenario composes the protocols: inflate to turgor, then,
for ``compress`` and ``impact``, press between plates. The folder holds (units in
``docs/outputs.md``): ``scenario.toml`` (resolved, rerunnable), ``summary.json`` (written
first with status "running", last with "completed", "not_converged" or "failed"),
``cells.csv``, ``timeseries.csv``, ``turgid_state.npz`` and PNG figures.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from .build import build_cavity, build_single_cell
from .config import ConfigError, Scenario, dump_scenario, scenario_to_dict
from .engine import Engine, SimulationUnstable
from .experiments.cavity_fd import solve_cavity
from .model import FLUID
from .observe import cell_table, leaked_fluid
from .protocols import Inflate, Press
from .protocols.cavity import Cavity
from .trajectory import TrajectoryWriter
from .viz import (
    plot_cavity,
    plot_force_strain,
    plot_inflation,
    plot_snapshot,
    write_movie,
)

UNITS = {
    "time": "s",
    "dt": "s",
    "wall_time_s": "s",
    "particle_steps_per_s": "1/s",
    "mean_turgor": "Pa",
    "target_turgor": "Pa",
    "inflation_time": "s",
    "mean_wall_pressure": "Pa",
    "laplace_relative_error": "",
    "laplace_relative_error_eos_pressure": "",
    "kinetic_energy": "J",
    "max_strain": "",
    "peak_force_top": "N",
    "final_force_top": "N",
    "final_force_bottom": "N",
    "plate_speed": "m/s",
}


class Progress:
    """One status line on stderr, rewritten in place; silent when not on a terminal.

    Shows simulated time, strain (for presses) with an ETA from the strain rate, the
    mean turgor and steps per second. ``target_strain`` enables the ETA."""

    def __init__(
        self,
        label: str,
        enabled: bool | None = None,
        target: float | None = None,
        key: str = "strain",
    ):
        self.label = label
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.target = target
        self.key = key
        self.t0 = time.perf_counter()
        self.step0: int | None = None
        self.last = 0.0

    def __call__(self, rec: dict) -> None:
        now = time.perf_counter()
        if self.step0 is None:
            self.step0 = rec["step"]
        if not self.enabled or now - self.last < 0.5:
            return
        self.last = now
        elapsed = max(now - self.t0, 1e-9)
        rate = (rec["step"] - self.step0) / elapsed
        parts = [f"t = {rec['time'] * 1e6:8.2f} us"]
        if "strain" in rec:
            parts.append(f"strain {rec['strain'] * 100:5.1f} %")
        if "mean_turgor" in rec:
            parts.append(f"turgor {rec['mean_turgor'] / 1e3:6.1f} kPa")
        parts.append(f"{rate:,.0f} steps/s")
        done = rec.get(self.key)
        if self.target and done:
            eta = elapsed * max(self.target - done, 0.0) / done
            parts.append(f"ETA {eta:4.0f} s")
        sys.stderr.write(f"\r{self.label}: " + ", ".join(parts) + "   ")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def _write_json(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=2, default=float) + "\n")
    os.replace(tmp, path)


def _write_csv(path: Path, rows: dict[str, np.ndarray] | list[dict]) -> None:
    if isinstance(rows, dict):
        keys = list(rows)
        rows = [dict(zip(keys, vals, strict=True)) for vals in zip(*rows.values(), strict=True)]
    with path.open("w", newline="") as fh:
        if not rows:
            return
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in r.items()})


def laplace_error(cells: dict[str, np.ndarray], n_wall: int, pressure: str) -> np.ndarray:
    """Relative error of Laplace's law ``T = P R h`` per cell, with ``P`` the column
    ``pressure`` of the cell table and R the circumradius of the wall polygon
    (perimeter / (2 N sin(pi/N))). Meaningful for round cells only."""
    r = cells["perimeter"] / (2 * n_wall * math.sin(math.pi / n_wall))
    expected = cells[pressure] * r * cells["depth"]
    return cells["wall_tension"] / expected - 1.0


def turgid_fingerprint(sc: Scenario) -> str:
    """Hash of everything that shapes the turgid state. Not plates, output, protocol,
    nor the dissipation (fluid viscosity, wall damping): they do not change the static
    equilibrium, so one inflated state serves runs at every viscosity, as in the paper."""
    d = scenario_to_dict(sc)
    keep = {k: d[k] for k in ("cell", "wall", "fluid", "contact", "inflation", "engine")}
    keep["fluid"] = {k: v for k, v in keep["fluid"].items() if k != "viscosity"}
    keep["wall"] = {k: v for k, v in keep["wall"].items() if k not in ("damping", "damping_ratio")}
    return hashlib.sha256(json.dumps(keep, sort_keys=True).encode()).hexdigest()[:16]


def load_turgid(path: Path, sc: Scenario, eng: Engine) -> np.ndarray:
    """Put a saved turgid state into ``eng``; returns the turgid bond lengths. Raises
    ConfigError if the file was made from a scenario with other inflation physics."""
    try:
        data = np.load(path)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"--turgid {str(path)!r}: cannot read ({exc})") from None
    if str(data.get("fingerprint", "")) != turgid_fingerprint(sc):
        raise ConfigError(
            f"--turgid {str(path)!r}: made from a scenario with other cell, wall, fluid, "
            "contact, inflation or engine settings; inflate again or use the matching file"
        )
    s = eng.state
    s.pos[:], s.vel[:], s.rho_star[:] = data["pos"], data["vel"], data["rho_star"]
    s.mass[:], s.bond_alive[:] = data["mass"], data["bond_alive"]
    s.time = float(data["time"])
    eng.model = eng.model.with_params(lp=sc.fluid.conductivity)
    eng.rebuild()
    return data["turgid_lengths"]


def _fail(out: Path, summary: dict, exc: Exception, eng: Engine, t0: float) -> dict:
    summary.update(
        status="failed",
        diagnosis=str(exc),
        n_steps=eng.state.step,
        wall_time_s=time.perf_counter() - t0,
        units=UNITS,
    )
    _write_json(out / "summary.json", summary)
    return summary


def run_scenario(
    sc: Scenario, out: Path, progress: bool | None = None, turgid: Path | None = None
) -> dict[str, Any]:
    """Run ``sc`` and write its folder ``out``; returns the summary. A physical failure
    raises nothing: an unstable run ends with status "failed" and a diagnosis. With
    ``turgid`` (a ``turgid_state.npz`` of an earlier run), inflation is skipped."""
    if sc.protocol == "cavity":
        if turgid is not None:
            raise ConfigError("--turgid: the cavity protocol has no cell to inflate")
        return run_cavity(sc, out, progress)
    model, state = build_single_cell(sc)
    eng = Engine(
        model,
        state,
        dt=model.time_step(safety=sc.engine.dt_safety),
        skin=sc.engine.skin,
        threads=sc.engine.threads,
    )
    turgid_lengths = load_turgid(turgid, sc, eng) if turgid is not None else None

    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.toml").write_text(dump_scenario(sc))
    summary: dict[str, Any] = {"status": "running", "scenario": sc.name, "protocol": sc.protocol}
    _write_json(out / "summary.json", summary)
    summary.update(
        n_particles=model.n_particles,
        n_fluid=int((model.topology.particle_kind == FLUID).sum()),
        n_wall=int((model.topology.particle_kind != FLUID).sum()),
        n_cells=model.n_cells,
        dt=eng.dt,
        dt_limits=model.time_step_limits(),
    )
    t0 = time.perf_counter()
    inflation_status = "reused" if turgid is not None else None
    if turgid is None:
        prog = Progress(f"{sc.name} inflate", progress)
        proto = Inflate(sc.inflation, sc.fluid.conductivity, sc.engine.output_interval)
        try:
            result = proto.run(eng, on_record=prog)
        except SimulationUnstable as exc:
            prog.close()
            return _fail(out, summary, exc, eng, t0)
        prog.close()
        inflation_status = result.status
        turgid_lengths = result.turgid_lengths
        _write_csv(
            out / ("timeseries.csv" if sc.protocol == "inflate" else "inflation.csv"),
            result.records,
        )
        plot_inflation(result.records, sc.inflation.turgor, out / "inflation.png")
        summary["inflation_time"] = result.time
        np.savez_compressed(
            out / "turgid_state.npz",
            pos=eng.state.pos,
            vel=eng.state.vel,
            rho_star=eng.state.rho_star,
            mass=eng.state.mass,
            bond_alive=eng.state.bond_alive,
            turgid_lengths=turgid_lengths,
            time=eng.state.time,
            fingerprint=turgid_fingerprint(sc),
        )
    summary["inflation"] = inflation_status

    if sc.protocol in ("compress", "impact"):
        turgid_cells = cell_table(eng.model, eng.state, eng.work, eng.nl)
        summary.update(
            turgid_mean_turgor=float(turgid_cells["pressure"].mean()),
            turgid_mean_wall_pressure=float(turgid_cells["wall_pressure"].mean()),
            turgid_mean_stretch=float(np.mean(turgid_lengths / eng.model.topology.bond_l0)),
        )
        try:
            press = _press(sc, eng, out, progress)
        except SimulationUnstable as exc:
            return _fail(out, summary, exc, eng, t0)
        summary.update(press)

    wall = time.perf_counter() - t0
    cells = cell_table(eng.model, eng.state, eng.work, eng.nl)
    lap_eos = laplace_error(cells, sc.cell.wall_particles, "pressure")
    lap_wall = laplace_error(cells, sc.cell.wall_particles, "wall_pressure")
    leaked = leaked_fluid(eng.model, eng.state)
    _write_csv(out / "cells.csv", cells)
    plot_snapshot(
        eng.model,
        eng.state,
        eng.work.press,
        out / "cell.png",
        title=f"{sc.name}: t = {eng.state.time * 1e6:.1f} us, "
        f"mean turgor {cells['pressure'].mean() / 1e3:.1f} kPa",
    )
    converged = inflation_status in ("converged", "reused")
    summary.update(
        status="completed" if converged else "not_converged",
        n_steps=eng.state.step,
        time=eng.state.time,
        wall_time_s=wall,
        particle_steps_per_s=eng.particle_steps_per_s,
        neighbour_rebuilds=eng.rebuilds,
        mean_turgor=float(cells["pressure"].mean()),
        mean_wall_pressure=float(cells["wall_pressure"].mean()),
        target_turgor=sc.inflation.turgor,
        mean_stretch=float(np.mean(turgid_lengths / eng.model.topology.bond_l0)),
        max_stretch=float(cells["max_stretch"].max()),
        leaked_fluid_particles=int(len(leaked)),
        units=UNITS,
    )
    if sc.protocol == "inflate":
        summary.update(
            laplace_relative_error=float(lap_wall.mean()),
            laplace_relative_error_eos_pressure=float(lap_eos.mean()),
        )
    _write_json(out / "summary.json", summary)
    return summary


def _press(sc: Scenario, eng: Engine, out: Path, progress: bool | None) -> dict[str, Any]:
    """The plate stage of a compress or impact run: records, figures, trajectory."""
    prog = Progress(f"{sc.name} {sc.protocol}", progress, target=sc.plates.max_strain)
    traj = TrajectoryWriter(out / "trajectory", eng.model) if sc.output.trajectory else None
    frames: list = []

    def on_record(rec: dict) -> None:
        prog(rec)
        if traj is not None:
            traj.write(eng.state, eng.work.press)
        if sc.output.movie:
            frames.append(
                (eng.state.pos.copy(), eng.work.press.copy(), f"strain {rec['strain'] * 100:.1f} %")
            )

    def on_snapshot(strain: float, e: Engine) -> None:
        plot_snapshot(
            e.model,
            e.state,
            e.work.press,
            out / f"snapshot_{strain * 100:05.1f}.png",
            title=f"{sc.name}: strain {strain * 100:.1f} %, plate {sc.plates.speed:g} m/s",
            plate_y=tuple(e.state.plate_y),
            quiver=True,
        )

    result = Press(sc.plates, sc.output.snapshot_strains).run(eng, on_record, on_snapshot)
    prog.close()
    recs = result.records
    _write_csv(out / "timeseries.csv", recs)
    _write_csv(
        out / "texture.csv",
        [{"displacement_mm": r["displacement"] * 1e3, "force_N": r["force_top"]} for r in recs],
    )
    strain = np.array([r["strain"] for r in recs])
    plot_force_strain(
        {
            "top plate": (strain, np.array([r["force_top"] for r in recs])),
            "bottom plate (transmitted)": (strain, np.array([r["force_bottom"] for r in recs])),
        },
        out / "force_strain.png",
        title=f"{sc.name}: plate at {sc.plates.speed:g} m/s",
    )
    plot_snapshot(
        eng.model,
        eng.state,
        eng.work.press,
        out / "snapshot_final.png",
        title=f"{sc.name}: strain {strain[-1] * 100:.1f} %",
        plate_y=tuple(eng.state.plate_y),
        quiver=True,
    )
    if sc.output.movie and frames:
        write_movie(eng.model, frames, out / "movie.gif")
    return {
        "max_strain": float(strain[-1]),
        "plate_speed": sc.plates.speed,
        "initial_gap": result.gap0,
        "initial_width": result.width0,
        "peak_force_top": float(max(r["force_top"] for r in recs)),
        "final_force_top": recs[-1]["force_top"],
        "final_force_bottom": recs[-1]["force_bottom"],
        "final_ke_ratio": recs[-1]["ke_ratio"],
        "notes": result.notes,
    }


def run_cavity(sc: Scenario, out: Path, progress: bool | None = None) -> dict[str, Any]:
    """The shear-driven cavity (paper 2.4) against the project's finite-difference
    solution: centreline profiles, normalised by box size and lid speed."""
    c = sc.cavity
    mu = sc.fluid.density * c.lid_speed * c.size / c.reynolds
    model, state = build_cavity(sc, c.resolution, c.size, c.lid_speed, c.duration * c.size)
    model = model.with_params(mu=mu, p0=c.pressure)
    eng = Engine(model, state, skin=sc.engine.skin, threads=sc.engine.threads)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.toml").write_text(dump_scenario(sc))
    summary: dict[str, Any] = {"status": "running", "scenario": sc.name, "protocol": "cavity"}
    _write_json(out / "summary.json", summary)
    summary.update(
        n_particles=model.n_particles,
        dt=eng.dt,
        dt_limits=model.time_step_limits(),
        viscosity=mu,
        reynolds=c.reynolds,
    )
    prog = Progress(
        f"{sc.name} cavity", progress, target=c.duration * c.size / c.lid_speed, key="time"
    )
    t0 = time.perf_counter()
    try:
        res = Cavity(c).run(eng, on_record=prog)
    except SimulationUnstable as exc:
        prog.close()
        return _fail(out, summary, exc, eng, t0)
    prog.close()
    wall = time.perf_counter() - t0
    x_fd, u_fd, v_fd = solve_cavity(c.reynolds, n=65)
    _write_csv(out / "centerline_u.csv", {"y": res.y, "u": res.u})
    _write_csv(out / "centerline_v.csv", {"x": res.x, "v": res.v})
    _write_csv(out / "centerline_fd.csv", {"s": x_fd, "u_of_y": u_fd, "v_of_x": v_fd})
    # containment: fluid beyond the wall lines (bottom and side walls, lid row)
    walls = eng.model.topology.particle_kind != FLUID
    wp, fp = eng.state.pos[walls], eng.state.pos[~walls]
    lid_y = wp[:, 1].max()
    x_lo, x_hi = wp[wp[:, 1] < lid_y, 0].min(), wp[wp[:, 1] < lid_y, 0].max()
    escaped = (fp[:, 0] < x_lo) | (fp[:, 0] > x_hi) | (fp[:, 1] < wp[:, 1].min())
    escaped |= fp[:, 1] > lid_y
    du = res.u - np.interp(res.y, x_fd, u_fd)
    dv = res.v - np.interp(res.x, x_fd, v_fd)
    plot_cavity(
        res,
        (x_fd, u_fd, v_fd),
        out / "cavity.png",
        title=f"{sc.name}: Re = {c.reynolds:g}, {c.resolution}^2 particles",
    )
    summary.update(
        status="completed",
        n_steps=eng.state.step,
        time=eng.state.time,
        wall_time_s=wall,
        particle_steps_per_s=eng.particle_steps_per_s,
        samples=res.samples,
        rms_error_u=float(np.sqrt(np.nanmean(du**2))),
        rms_error_v=float(np.sqrt(np.nanmean(dv**2))),
        max_error_u=float(np.nanmax(np.abs(du))),
        max_error_v=float(np.nanmax(np.abs(dv))),
        u_min_sph=float(np.nanmin(res.u)),
        u_min_fd=float(u_fd.min()),
        leaked_fluid_particles=int(escaped.sum()),
        units={**UNITS, "rms_error_u": "lid speed", "rms_error_v": "lid speed"},
    )
    _write_json(out / "summary.json", summary)
    return summary
