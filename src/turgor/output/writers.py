"""Writers: each output of a run is a small object attached to the run (to one stage or
to all), told about every stage start, record and stage end, and acting when its
trigger says so. A new output is a new writer, not a new branch in ``run.py``.

Every writer can be checkpointed (:meth:`Writer.state_dict`), so a resumed run carries
on each file where the checkpoint left it.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..engine import Engine
from ..protocols.base import Record, Stage
from ..protocols.press import Press
from .files import AppendingCSV
from .triggers import AtStrains, Periodic, WallClock


class Writer:
    """Base: every hook does nothing. ``end_stage`` and ``end_run`` may return summary
    entries (a dict merged into ``summary.json``)."""

    def begin_stage(self, stage: Stage, eng: Engine) -> None:
        pass

    def record(self, stage: Stage, rec: Record, eng: Engine) -> None:
        pass

    def end_stage(self, stage: Stage, result: Any, eng: Engine) -> dict | None:
        return None

    def end_run(self, eng: Engine) -> dict | None:
        return None

    def close(self) -> None:
        pass

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, d: dict) -> None:
        pass


class SeriesWriter(Writer):
    """One CSV row per record (optionally mapped by ``columns``), flushed at once."""

    def __init__(self, path: Path, columns=None):
        self.csv = AppendingCSV(path)
        self.columns = columns

    def record(self, stage, rec, eng):
        self.csv.append(self.columns(rec) if self.columns else rec)

    def close(self):
        self.csv.close()

    def state_dict(self):
        return self.csv.state_dict()

    def load_state_dict(self, d):
        self.csv.load_state_dict(d)


class RunLog(Writer):
    """Progress for people: on a terminal a status line rewritten in place (every 0.5 s);
    a plain line every ``every`` seconds of wall time into ``run.log`` and, when stderr
    is not a terminal, onto stderr too; events (stage start and end, checkpoints,
    interrupts) always, on both. The first plain line comes at the first record
    :attr:`FIRST` seconds after the log was opened."""

    FIRST = 1.0  # s

    def __init__(
        self,
        path: Path | None,
        label: str,
        interactive: bool | None = None,
        every: float = 5.0,
        stream=None,
    ):
        self.path = path
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.interactive = self.stream.isatty() if interactive is None else interactive
        self.plain = WallClock(every)
        self.plain.last -= every - min(every, self.FIRST)  # the first line within FIRST s
        self.live = WallClock(0.5)
        self._fh = path.open("a") if path is not None else None
        self._stage_t0 = time.perf_counter()
        self._stage_step0: int | None = None
        self._stage_done0: float | None = None  # the stage's progress when this process began it
        self._dirty = False

    def log(self, message: str) -> None:
        line = f"{time.strftime('%Y-%m-%d %H:%M:%S')} {self.label}: {message}"
        if self._dirty:
            self.stream.write("\n")
            self._dirty = False
        self.stream.write(line + "\n")
        self.stream.flush()
        if self._fh is not None:
            self._fh.write(line + "\n")
            self._fh.flush()

    def begin_stage(self, stage, eng):
        self._stage_t0 = time.perf_counter()
        self._stage_step0 = eng.state.step
        prog = stage.progress()  # a resumed stage has done part of it already
        self._stage_done0 = prog[0] if prog is not None else None
        self.log(
            f"{stage.name}: started at step {eng.state.step} ({eng.model.n_particles} "
            f"particles, {eng.threads} threads)"
        )

    def status_line(self, stage: Stage, rec: Record) -> str:
        now = time.perf_counter()
        if self._stage_step0 is None:
            self._stage_step0 = rec["step"]
        elapsed = max(now - self._stage_t0, 1e-9)
        rate = (rec["step"] - self._stage_step0) / elapsed
        parts = [f"t = {rec['time'] * 1e6:8.2f} us"]
        if "strain" in rec:
            parts.append(f"strain {rec['strain'] * 100:5.1f} %")
        if "mean_turgor" in rec:
            parts.append(f"turgor {rec['mean_turgor'] / 1e3:6.1f} kPa")
        if "min_cell_turgor" in rec and rec["min_cell_turgor"] != rec["max_cell_turgor"]:
            lo, hi = rec["min_cell_turgor"] / 1e3, rec["max_cell_turgor"] / 1e3
            parts.append(f"cells {lo:.0f}-{hi:.0f} kPa")
        parts.append(f"{rate:,.0f} steps/s")
        prog = stage.progress()
        if prog is not None:
            done, target = prog
            if self._stage_done0 is None:
                self._stage_done0 = 0.0
            # at the pace of this process: what it did in ``elapsed``, not what the stage
            # did before a resume
            if done > self._stage_done0:
                eta = elapsed * max(target - done, 0.0) / (done - self._stage_done0)
                parts.append(f"ETA {eta:4.0f} s")
        return f"{stage.name}: " + ", ".join(parts)

    def record(self, stage, rec, eng):
        if self.interactive and self.live():
            self.stream.write(f"\r{self.label} {self.status_line(stage, rec)}   ")
            self.stream.flush()
            self._dirty = True
        if self.plain():
            line = f"{time.strftime('%Y-%m-%d %H:%M:%S')} {self.label}: " + self.status_line(
                stage, rec
            )
            if self._fh is not None:
                self._fh.write(line + "\n")
                self._fh.flush()
            if not self.interactive:
                self.stream.write(line + "\n")
                self.stream.flush()

    def end_stage(self, stage, result, eng):
        self.log(f"{stage.name}: finished at step {eng.state.step}, t = {eng.state.time:.4g} s")
        return None

    def close(self):
        if self._dirty:
            self.stream.write("\n")
            self._dirty = False
        if self._fh is not None:
            self._fh.close()
            self._fh = None


class CellSeriesWriter(Writer):
    """Per-cell records over time (``cells_timeseries.csv``): at every ``period``-th
    record of every stage, one row per cell: ``stage``, ``time`` (s, the state's),
    ``press_time`` (s since the plates started) and ``strain`` (presses; empty
    otherwise), ``cell``, centroid ``x``, ``y`` (m), ``area`` (m^2), ``turgor`` (its
    fluid's load on its wall, Pa), ``eos_pressure`` (mean particle pressure, Pa),
    ``max_stretch`` (largest ``l/l0`` of its intact wall bonds); and, in a press with wall
    rupture on, ``state`` (observe.cell_states), ``ruptured`` and ``opened`` (a wall bond
    cracked or separated; separated, when its geometry is NaN: observe.cell_rows), its sap
    accounting since the press began (``drained_sap_fraction``,
    ``escaped_fluid_fraction``, of its fluid mass then) and its ``cracked_wall_bonds`` and
    ``separated_wall_bonds`` now. Those are empty where no failure law acts (inflation,
    a press with wall rupture off)."""

    COLUMNS = ("x", "y", "area", "turgor", "eos_pressure", "max_stretch")
    SAP = ("drained_sap_fraction", "escaped_fluid_fraction")
    BONDS = ("cracked_wall_bonds", "separated_wall_bonds")

    def __init__(self, path: Path, period: int = 1):
        self.csv = AppendingCSV(path)
        self.trigger = Periodic(period)

    def record(self, stage, rec, eng):
        if not self.trigger(rec):
            return
        from ..observe import CELL_STATES, cell_rows, cell_table

        cells = cell_rows(eng.model, eng.state, cell_table(eng.model, eng.state, eng.work, eng.nl))
        rupture = isinstance(stage, Press) and stage.failure.wall_rupture
        sap = stage.cell_sap(eng) if rupture else None
        if sap is not None:
            states = stage.cell_states(eng, sap)
        for c in range(eng.model.n_cells):
            row = {
                "stage": stage.name,
                "time": eng.state.time,
                "press_time": rec.get("press_time", ""),
                "strain": rec.get("strain", ""),
                "cell": c,
            }
            for k in self.COLUMNS:
                row[k] = float(cells[k][c])
            for k in ("state", "ruptured", "opened", *self.SAP, *self.BONDS):
                row[k] = ""
            if sap is not None:
                m0 = max(float(sap["initial"][c]), 1e-300)
                row["state"] = CELL_STATES[states[c]]
                row["ruptured"] = bool(cells["ruptured"][c])
                row["opened"] = bool(cells["opened"][c])
                row["drained_sap_fraction"] = float(sap["drained"][c]) / m0
                row["escaped_fluid_fraction"] = float(sap["escaped"][c]) / m0
                row["cracked_wall_bonds"] = int(sap["cracked"][c])
                row["separated_wall_bonds"] = int(sap["separated"][c])
            self.csv.append(row)

    def close(self):
        self.csv.close()

    def state_dict(self):
        return {"csv": self.csv.state_dict(), "trigger": self.trigger.state_dict()}

    def load_state_dict(self, d):
        self.csv.load_state_dict(d["csv"])
        self.trigger.load_state_dict(d["trigger"])


class ContainmentWatch(Writer):
    """Containment at every record: the fluid particles found outside their own cell's
    wall polygon. ``leaked_fluid_particles`` in the summary counts every particle found
    outside at any record (a particle that slipped out and back counts),
    ``final_leaked_fluid_particles`` those outside at the end; ``first_leak`` says when
    the first was seen."""

    def __init__(self):
        self.ever = np.zeros(0, dtype=np.int64)
        self.now = 0  # outside at the last record (the run's end state)
        self.first: dict | None = None

    def record(self, stage, rec, eng):
        from ..observe import leaked_fluid

        out = leaked_fluid(eng.model, eng.state)  # fluid of opened cells may leave
        self.now = len(out)
        if len(out):
            if self.first is None:
                self.first = {"stage": stage.name, "time": eng.state.time, "particles": len(out)}
                if "strain" in rec:
                    self.first["strain"] = float(rec["strain"])
            self.ever = np.union1d(self.ever, out)

    def end_run(self, eng):
        return {
            "leaked_fluid_particles": int(len(self.ever)),
            "final_leaked_fluid_particles": self.now,
            "first_leak": self.first,
        }

    def state_dict(self):
        return {"ever": self.ever, "now": self.now, "first": self.first}

    def load_state_dict(self, d):
        self.ever = np.asarray(d["ever"], dtype=np.int64)
        self.now = int(d["now"])
        self.first = d["first"]


class TextureWriter(SeriesWriter):
    """Texture-analyser export of a press: displacement (mm) and top-plate force (N)."""

    def __init__(self, path: Path):
        super().__init__(
            path, lambda r: {"displacement_mm": r["displacement"] * 1e3, "force_N": r["force_top"]}
        )


class SnapshotWriter(Writer):
    """A particle snapshot (PNG, with plates and velocity arrows) at chosen strains; a
    3D cell's section by pressure and by speed and its shell (viz3d.section_figures)."""

    def __init__(self, folder: Path, strains, title: str):
        self.folder = folder
        self.trigger = AtStrains(strains)
        self.title = title

    def record(self, stage, rec, eng):
        from ..viz import plot_snapshot
        from ..viz3d import section_figures

        for s in self.trigger(rec):
            if eng.model.n_triangles:  # a 3D cell: its section and its shell
                title = f"{self.title}: strain {s * 100:.1f} %"
                stem = f"snapshot_{s * 100:05.1f}"
                section_figures(eng.model, eng.state, eng.work.press, self.folder, stem, title)
                continue
            plot_snapshot(
                eng.model,
                eng.state,
                eng.work.press,
                self.folder / f"snapshot_{s * 100:05.1f}.png",
                title=f"{self.title}: strain {s * 100:.1f} %",
                plate_y=tuple(eng.state.plate_y),
                quiver=True,
            )

    def state_dict(self):
        return self.trigger.state_dict()

    def load_state_dict(self, d):
        self.trigger.load_state_dict(d)


class TrajectoryWriter(Writer):
    """VTU frames that ParaView opens as one time series through ``trajectory.pvd``
    (each frame's simulated time in s): particles (point data ``id``, ``kind`` 0 fluid /
    1 wall / 2 plate, ``cell``, ``velocity`` m/s, ``pressure`` Pa), the intact wall
    bonds as lines (ParaView draws the walls), and the two plates as lines while they
    act. A frame at every ``period``-th record, and at the end of every stage."""

    def __init__(self, folder: Path, period: int = 1):
        self.folder = folder
        self.trigger = Periodic(period)
        self.frames: list[list] = []  # [time, file name]
        folder.mkdir(parents=True, exist_ok=True)

    def record(self, stage, rec, eng):
        if self.trigger(rec):
            self._write(eng)

    def end_stage(self, stage, result, eng):
        if not self.frames or self.frames[-1][0] != float(eng.state.time):
            self._write(eng)  # every stage's last state is in the series
        return None

    def _write(self, eng):
        from ..trajectory import write_frame, write_pvd

        name = f"frame_{len(self.frames):05d}.vtu"
        write_frame(self.folder / name, eng.model, eng.state, eng.work.press)
        self.frames.append([float(eng.state.time), name])
        write_pvd(self.folder.with_suffix(".pvd"), self.folder.name, self.frames)

    def state_dict(self):
        return {"frames": self.frames, "trigger": self.trigger.state_dict()}

    def load_state_dict(self, d):
        self.frames = [list(f) for f in d["frames"]]
        self.trigger.load_state_dict(d["trigger"])
        from ..trajectory import write_pvd

        write_pvd(self.folder.with_suffix(".pvd"), self.folder.name, self.frames)


class MovieWriter(Writer):
    """An animated GIF of the run, rendered frame by frame in a separate process while
    the run steps (viz.MovieRenderer), written at the end of the run. A frame at every
    ``period``-th record; the frames are kept (float32) for checkpoints."""

    def __init__(self, path: Path, eng: Engine, turgor: float, period: int = 1):
        from ..movie import BackgroundMovie

        self.path = path
        self.trigger = Periodic(period)
        from ..engine.threads import cores

        self.movie = BackgroundMovie(eng.model, turgor, defer=eng.threads >= cores())
        self.frames: list[tuple] = []  # (pos, pressure, caption, plates, intact bonds)

    def record(self, stage, rec, eng):
        if not self.trigger(rec):
            return
        caption = f"{stage.name}: t = {rec['time'] * 1e6:.2f} us"
        if "strain" in rec:
            caption = f"{stage.name}: strain {rec['strain'] * 100:.1f} %"
        frame = (
            eng.state.pos.astype(np.float32),
            eng.work.press.astype(np.float32),
            caption,
            eng.state.plate_y.copy() if eng.model.params.plates else np.full(2, np.nan),
            eng.state.bond_alive.copy(),
        )
        self.frames.append(frame)
        self.movie.add(*frame)

    def end_run(self, eng):
        try:
            self.movie.save(self.path)
        except (RuntimeError, OSError) as exc:  # a failed movie is no failed run
            return {"movie_frames": 0, "movie_error": str(exc)}
        return {"movie_frames": len(self.frames)}

    def close(self):
        self.movie.close()

    def state_dict(self):
        if not self.frames:
            return {"n": 0, "trigger": self.trigger.state_dict()}
        return {
            "n": len(self.frames),
            "pos": np.stack([f[0] for f in self.frames]),
            "pressure": np.stack([f[1] for f in self.frames]),
            "captions": [f[2] for f in self.frames],
            "plates": np.stack([f[3] for f in self.frames]),
            "alive": np.stack([f[4] for f in self.frames]),
            "trigger": self.trigger.state_dict(),
        }

    def load_state_dict(self, d):
        self.trigger.load_state_dict(d["trigger"])
        self.frames = []
        for k in range(int(d["n"])):
            frame = (d["pos"][k], d["pressure"][k], d["captions"][k], d["plates"][k], d["alive"][k])
            self.frames.append(frame)
            self.movie.add(*frame)
