"""Run a scenario into a run folder: the Python API behind ``turgor run``.

A run is a pure function of its resolved scenario (and, with ``turgid``, of the turgid
state it starts from). This module only composes: the builder makes the model and the
state, the scenario's protocols become stages (inflate, then press for ``compress`` and
``impact``; or the cavity), writers are attached to them, and :class:`~turgor.lifecycle.Run`
drives it all with checkpoints and clean interrupts. What each file holds is in
``docs/outputs.md``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, TextIO

from .build import build_cavity
from .config import ConfigError, Scenario, dump_scenario
from .construct import build as build_system
from .engine import Engine
from .lifecycle import (
    SIGNAL_EXIT,
    Plan,
    Run,
    StopSignals,
    clear_folder,
    describe_differences,
    finish_summary,
    flat_scenario,
    identity,
    load_checkpoint,
    prepare_folder,
    read_status,
)
from .model import FLUID
from .output.failure import BreakWriter, DamageReport
from .output.files import folder_lock, write_json
from .output.reports import (
    CavityReport,
    CellReport,
    InflationReport,
    PressReport,
    turgid_figures,
)
from .output.units import units_of
from .output.writers import (
    CellSeriesWriter,
    ContainmentWatch,
    MovieWriter,
    RunLog,
    SeriesWriter,
    SnapshotWriter,
    TextureWriter,
    TrajectoryWriter,
)
from .plausibility import (
    check_keys_used,
    check_plausible,
    check_run_length,
    inert_keys,
    limit_stretch,
)
from .protocols import Cavity, Inflate, Press
from .protocols.inflate import modulus_summary
from .provenance import provenance
from .turgid import cache_path, load_turgid, saved_modulus


def build(sc: Scenario) -> Engine:
    """The engine on the scenario's system, at its initial state."""
    if sc.protocol == "cavity":
        c = sc.cavity
        mu = sc.fluid.density * c.lid_speed * c.size / c.reynolds
        model, state = build_cavity(sc, c.resolution, c.size, c.lid_speed, c.duration * c.size)
        model = model.with_params(mu=mu, p0=c.pressure)
        return Engine(model, state, skin=sc.engine.skin, threads=sc.engine.threads)
    model, state = build_system(sc)
    dt = model.time_step(safety=sc.engine.dt_safety)
    return Engine(model, state, dt=dt, skin=sc.engine.skin, threads=sc.engine.threads)


def size_factor(sc: Scenario) -> float:
    """How much longer a tissue may take to inflate than the 6 x 10 one that
    ``inflation.max_time`` was set on: the larger of rows / 6 and columns / 10, at least 1
    (a 12 x 20 tissue took 149 us against 116: docs/model.md 6). 1 for a single cell."""
    if sc.system != "tissue":
        return 1.0
    return max(1.0, sc.tissue.rows / 6, sc.tissue.columns / 10)


def inflation_stage(sc: Scenario) -> Inflate:
    """The scenario's inflation: stopped at its walls' limit point, allowed its size's
    time (:func:`size_factor`)."""
    return Inflate(
        sc.inflation,
        sc.fluid.conductivity,
        sc.engine.output_interval,
        limit_stretch=limit_stretch(sc),
        max_time=sc.inflation.max_time * size_factor(sc),
    )


def plan(sc: Scenario, eng: Engine, out: Path, reuse_turgid: bool) -> Plan:
    """The stages of the scenario with their writers, and the run-wide writers."""
    title = f"{sc.name}: plate at {sc.plates.resolved_speed():g} m/s"
    stages: list = []
    if sc.protocol == "cavity":
        stages.append(
            (Cavity(sc.cavity), [SeriesWriter(out / "timeseries.csv"), CavityReport(out, sc)])
        )
    else:
        if not reuse_turgid:
            series = "timeseries.csv" if sc.protocol == "inflate" else "inflation.csv"
            infl = inflation_stage(sc)
            stages.append((infl, [SeriesWriter(out / series), InflationReport(out, sc)]))
        if sc.protocol in ("compress", "impact"):
            depth = None if sc.cell.shape == "sphere" else sc.cell.depth  # 3D: forces in N
            press_writers = [
                SeriesWriter(out / "timeseries.csv"),
                TextureWriter(out / "texture.csv"),
                SnapshotWriter(out, sc.output.snapshot_strains, title),
                PressReport(out, title, depth, sc.plates.resolved_speed()),
            ]
            if (sc.failure.wall_rupture or sc.failure.lamella) and depth is not None:  # 2D maps
                press_writers.append(
                    DamageReport(
                        out,
                        title,
                        sc.tissue.layout != "brick",
                        wall_rupture=sc.failure.wall_rupture,
                        lamella=sc.failure.lamella,
                        depth=sc.cell.depth,
                    )
                )
            press = Press(sc.plates, sc.failure, limit_stretch=limit_stretch(sc))
            stages.append((press, press_writers))
    writers: list = []
    if sc.system == "tissue":
        writers.append(CellSeriesWriter(out / "cells_timeseries.csv", sc.output.cells_every))
    if sc.output.trajectory:
        writers.append(TrajectoryWriter(out / "trajectory", sc.output.trajectory_every))
    if sc.output.movie:
        writers.append(
            MovieWriter(out / "movie.gif", eng, sc.inflation.turgor, sc.output.movie_every)
        )
    if sc.protocol != "cavity":
        writers += [CellReport(out, sc), ContainmentWatch(), BreakWriter(out / "breaks.csv")]
    return Plan(stages, writers)


def _start_summary(sc: Scenario, eng: Engine, turgid: Path | None) -> dict[str, Any]:
    t = eng.model.topology
    s: dict[str, Any] = {
        "status": "running",
        "scenario": sc.name,
        "protocol": sc.protocol,
        "provenance": provenance(eng.threads),
        "n_particles": eng.model.n_particles,
        "n_fluid": int((t.particle_kind == FLUID).sum()),
        "n_wall": int((t.particle_kind != FLUID).sum()),
        "n_cells": eng.model.n_cells,
        "n_lamella": eng.model.n_lamella,
        "dt": eng.dt,
        "dt_limits": eng.model.time_step_limits(),
    }
    s["viscosity"] = eng.model.params.mu  # as resolved (fluid.viscosity or temperature)
    if sc.protocol == "cavity":
        s["reynolds"] = sc.cavity.reynolds
    else:
        s["target_turgor"] = sc.inflation.turgor
    if sc.protocol in ("compress", "impact"):
        s["plate_speed"] = sc.plates.resolved_speed()
    if turgid is not None:
        s.update(inflation="reused", turgid_source=str(turgid))
    elif sc.system == "tissue":  # the cells as built: their sizes' spread
        area = eng.work.cell_area
        s["cell_area_cv"] = float(area.std() / area.mean())
    s["units"] = units_of(s)
    return s


def run_scenario(
    sc: Scenario,
    out: Path,
    progress: bool | None = None,
    turgid: Path | None = None,
    resume: bool = False,
    overwrite: bool = False,
    log_stream: TextIO | None = None,
    unused_keys: str = "refuse",
) -> dict[str, Any]:
    """Run ``sc`` into the folder ``out``; returns the summary (also ``summary.json``).

    ``turgid``: start from this ``turgid_state.npz`` (inflation skipped). ``resume``:
    continue the run that ``out`` holds from its last checkpoint (or from the start if
    it has none). ``overwrite``: clear the run ``out`` holds first. ``log_stream``: where
    the progress lines go besides ``run.log`` (default stderr). A physical failure
    raises nothing: the run ends with status "failed" and a diagnosis; a signal ends it
    with status "interrupted" and a checkpoint. Bad input raises :class:`ConfigError`
    before anything is written. ``unused_keys``: a key set that does nothing in ``sc``
    (plausibility.inert_keys) is refused (``"refuse"``, as ``turgor run`` does), or
    run with a note in the log and the summary's ``unused_keys`` (``"note"``: a figure
    set's or validation's ``--set`` goes to each of its runs, some of which do not read
    it).
    """
    t0 = time.perf_counter()
    prepare_folder(out, resume, overwrite)  # refused before anything is written
    check_plausible(sc)
    if unused_keys == "refuse":
        check_keys_used(sc)
    with folder_lock(out):
        # asked again under the lock: another process may have written there meanwhile
        mode = prepare_folder(out, resume, overwrite)
        return _run_locked(sc, out, mode, progress, turgid, log_stream, t0)


def run_resolved(
    scenario_toml: str, out: str, turgid: str | None = None, threads: int | None = None
) -> dict[str, Any]:
    """:func:`run_scenario` with ``resume`` for a resolved scenario given as TOML text
    (what a worker process receives), quietly: its progress is in its ``run.log``.
    ``threads`` replaces ``engine.threads`` (which shapes no result). The worker of
    ``turgor sweep`` and ``turgor paper --jobs``."""
    import os
    import tomllib

    from .config import scenario_from_dict

    raw = tomllib.loads(scenario_toml)
    if threads is not None:
        raw.setdefault("engine", {})["threads"] = threads
    with open(os.devnull, "w") as quiet:
        return run_scenario(
            scenario_from_dict(raw),
            Path(out),
            False,
            turgid=Path(turgid) if turgid else None,
            resume=True,
            log_stream=quiet,
            unused_keys="note",  # a sweep refuses them before any runs
        )


def _run_locked(sc, out, mode, progress, turgid, log_stream, t0) -> dict[str, Any]:
    """The body of :func:`run_scenario`, with ``out`` locked and ``mode`` decided."""
    ckpt = None
    if mode == "resume":
        if read_status(out) == "completed":
            import json

            return json.loads((out / "summary.json").read_text())
        _check_same_scenario(out, sc)
        ckpt = load_checkpoint(out)
    if sc.protocol == "cavity" and turgid is not None:
        raise ConfigError("--turgid: the cavity protocol has no cell to inflate")
    eng = build(sc)
    turgid_lengths = load_turgid(turgid, sc, eng) if turgid is not None else None
    cache_note = None
    if ckpt is not None:
        # a resumed run starts from what it started from, whatever the cache holds now
        started_from = ckpt["identity"].get("turgid", "")
        if turgid is None and started_from:
            turgid = Path(started_from)
            turgid_lengths = load_turgid(turgid, sc, eng)
    elif turgid is None and sc.protocol in ("compress", "impact") and sc.inflation.cache:
        turgid, turgid_lengths, cache_note = _from_cache(sc, eng)
    if ckpt is None:  # before any step: a run that cannot finish in reasonable time
        check_run_length(sc, eng.model, eng.state.pos, eng.dt, turgid is None, size_factor(sc))
    if mode == "overwrite":
        clear_folder(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.toml").write_text(dump_scenario(sc))
    summary = _start_summary(sc, eng, turgid)
    if turgid_lengths is not None:
        summary.update(turgid_figures(eng, turgid_lengths))
        summary.update(modulus_summary(saved_modulus(turgid)))  # from its inflation
    write_json(out / "summary.json", summary)
    log = RunLog(out / "run.log", sc.name, interactive=progress, stream=log_stream)
    if cache_note:
        log.log(cache_note)
        summary["turgid_cache"] = cache_note
    unused = dict(inert_keys(sc))
    if unused:
        summary["unused_keys"] = unused
        for key, why in unused.items():
            log.log(f"note: {key} does nothing in this run ({why})")
    the_plan = plan(sc, eng, out, reuse_turgid=turgid is not None)
    the_plan.writers.insert(0, log)
    run = Run(
        eng, the_plan, out, summary, identity(sc, turgid), log, sc.output.checkpoint_interval, t0
    )
    if ckpt is not None:
        run.restore(ckpt)
        summary["resumed_from_step"] = eng.state.step
        log.log(f"resumed from the checkpoint at step {eng.state.step}")
    elif mode == "resume":
        log.log("no checkpoint in the folder: starting from the beginning")
    with StopSignals() as stop:
        status = run.execute(stop)
    if status == "completed" and summary.get("inflation") == "not_converged":
        status = "not_converged"
    if status == "interrupted":
        summary["exit_status"] = SIGNAL_EXIT.get(stop.signum, 1)
    finish_summary(out, summary, status, eng, t0, run.wall_before)
    if status in ("completed", "not_converged"):
        (out / "checkpoint.npz").unlink(missing_ok=True)
        log.log(f"{status} after {eng.state.step} steps")
    log.close()
    return summary


def _from_cache(sc: Scenario, eng: Engine):
    """(path, turgid lengths, note) of a usable cached turgid state put into ``eng``, or
    (None, None, note). A stale, foreign or corrupt file is removed and inflation runs."""
    path = cache_path(sc)
    if not path.exists():
        return None, None, None
    saved = eng.checkpoint()
    try:
        return path, load_turgid(path, sc, eng), f"turgid state reused from the cache: {path}"
    except (ConfigError, KeyError, ValueError, OSError) as exc:
        eng.restore(saved)
        path.unlink(missing_ok=True)
        return None, None, f"cached turgid state {path} refused ({exc}); removed, inflating"


def _check_same_scenario(out: Path, sc: Scenario) -> None:
    """A resumed run must be given the scenario the folder was started with."""
    from .config import read_scenario_file, scenario_from_dict

    path = out / "scenario.toml"
    if not path.exists():
        return
    theirs = flat_scenario(scenario_from_dict(read_scenario_file(str(path))))
    shown = describe_differences(theirs, flat_scenario(sc))
    if shown:
        raise ConfigError(
            f"--resume: {path} is another scenario than the one given ({shown}); "
            "give the same scenario and --set options"
        )
