"""Run a scenario into a run folder: the Python API behind ``turgor run``.

A run is a pure function of its resolved scenario. The folder holds (units in
``docs/outputs.md``): ``scenario.toml`` (resolved, rerunnable), ``summary.json`` (written
first with status "running", last with "completed", "not_converged" or "failed"),
``cells.csv``, ``timeseries.csv``, ``turgid_state.npz`` and PNG figures.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from .build import build_single_cell
from .config import Scenario, dump_scenario
from .engine import Engine, SimulationUnstable
from .model import FLUID
from .observe import cell_table, leaked_fluid
from .protocols import Inflate
from .viz import plot_cells, plot_inflation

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
}


class Progress:
    """One status line on stderr, rewritten in place; silent when not on a terminal."""

    def __init__(self, label: str, enabled: bool | None = None):
        self.label = label
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.t0 = time.perf_counter()
        self.last = 0.0

    def __call__(self, rec: dict) -> None:
        now = time.perf_counter()
        if not self.enabled or now - self.last < 0.5:
            return
        self.last = now
        rate = rec["step"] / max(now - self.t0, 1e-9)
        sys.stderr.write(
            f"\r{self.label}: t = {rec['time'] * 1e6:7.2f} us, mean turgor "
            f"{rec['mean_turgor'] / 1e3:6.1f} kPa, max stretch {rec['max_stretch']:.3f}, "
            f"{rate:,.0f} steps/s   "
        )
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


def run_scenario(sc: Scenario, out: Path, progress: bool | None = None) -> dict[str, Any]:
    """Run ``sc`` and write its folder ``out``; returns the summary. Raises nothing for a
    physical failure: an unstable run ends with status "failed" and a diagnosis."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.toml").write_text(dump_scenario(sc))
    summary: dict[str, Any] = {"status": "running", "scenario": sc.name, "protocol": sc.protocol}
    _write_json(out / "summary.json", summary)

    model, state = build_single_cell(sc)
    eng = Engine(
        model,
        state,
        dt=model.time_step(safety=sc.engine.dt_safety),
        skin=sc.engine.skin,
        threads=sc.engine.threads,
    )
    summary.update(
        n_particles=model.n_particles,
        n_fluid=int((model.topology.particle_kind == FLUID).sum()),
        n_wall=int((model.topology.particle_kind != FLUID).sum()),
        n_cells=model.n_cells,
        dt=eng.dt,
        dt_limits=model.time_step_limits(),
    )
    prog = Progress(sc.name, progress)
    proto = Inflate(sc.inflation, sc.fluid.conductivity, sc.engine.output_interval)
    t0 = time.perf_counter()
    try:
        result = proto.run(eng, on_record=prog)
    except SimulationUnstable as exc:
        prog.close()
        summary.update(
            status="failed",
            diagnosis=str(exc),
            n_steps=eng.state.step,
            wall_time_s=time.perf_counter() - t0,
            units=UNITS,
        )
        _write_json(out / "summary.json", summary)
        return summary
    prog.close()
    wall = time.perf_counter() - t0

    cells = cell_table(eng.model, eng.state, eng.work, eng.nl)
    lap_eos = laplace_error(cells, sc.cell.wall_particles, "pressure")
    lap_wall = laplace_error(cells, sc.cell.wall_particles, "wall_pressure")
    leaked = leaked_fluid(eng.model, eng.state)
    _write_csv(out / "cells.csv", cells)
    _write_csv(out / "timeseries.csv", result.records)
    np.savez_compressed(
        out / "turgid_state.npz",
        pos=eng.state.pos,
        vel=eng.state.vel,
        rho_star=eng.state.rho_star,
        mass=eng.state.mass,
        bond_alive=eng.state.bond_alive,
        turgid_lengths=result.turgid_lengths,
        time=eng.state.time,
    )
    plot_cells(
        eng.model,
        eng.state,
        eng.work.press,
        out / "cell.png",
        title=f"{sc.name}: t = {eng.state.time * 1e6:.1f} us, "
        f"mean turgor {cells['pressure'].mean() / 1e3:.1f} kPa",
    )
    plot_inflation(result.records, sc.inflation.turgor, out / "inflation.png")
    summary.update(
        status="completed" if result.status == "converged" else "not_converged",
        inflation=result.status,
        n_steps=eng.state.step,
        time=eng.state.time,
        inflation_time=result.time,
        wall_time_s=wall,
        particle_steps_per_s=eng.particle_steps_per_s,
        neighbour_rebuilds=eng.rebuilds,
        mean_turgor=float(cells["pressure"].mean()),
        target_turgor=sc.inflation.turgor,
        mean_stretch=float(np.mean(result.turgid_lengths / eng.model.topology.bond_l0)),
        max_stretch=float(cells["max_stretch"].max()),
        mean_wall_pressure=float(cells["wall_pressure"].mean()),
        laplace_relative_error=float(lap_wall.mean()),
        laplace_relative_error_eos_pressure=float(lap_eos.mean()),
        leaked_fluid_particles=int(len(leaked)),
        units=UNITS,
    )
    _write_json(out / "summary.json", summary)
    return summary
