"""The life of a run: its folder, its stages driven record by record, its writers, its
checkpoints, and how it stops (completed, failed, or interrupted by a signal).

* The folder: a new run needs an empty or new ``--out``; one that holds a run is
  refused unless ``overwrite`` (which clears it) or ``resume`` (which continues it);
  a folder of other files is never cleared.
* Checkpoints: ``checkpoint.npz`` every ``checkpoint_interval`` seconds of wall time
  (0: at every record) and at an interrupt, always at a record boundary, written
  atomically. It holds the engine's checkpoint, the stage's and every writer's state,
  and the summary so far, with the identity of the code and of the scenario that made
  it; a resumed run from it ends with the same outputs as an uninterrupted one.
* Signals: SIGINT and SIGTERM ask the run to stop at the next record; it writes a
  checkpoint, sets the status to ``interrupted`` and returns. A second signal of the
  same kind acts as it normally would.
* Lock: the folder is locked while the run writes into it
  (:func:`turgor.output.files.folder_lock`); a second process given it is refused.
"""

from __future__ import annotations

import hashlib
import shutil
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .config import ConfigError, Scenario, scenario_to_dict
from .engine import Engine, SimulationUnstable
from .output.files import check_out_folder, load_tree, save_tree, write_json
from .output.triggers import WallClock
from .output.units import units_of
from .output.writers import RunLog, Writer
from .protocols.base import Stage
from .provenance import code_hash

CHECKPOINT = "checkpoint.npz"
RUN_MARKERS = ("summary.json", "scenario.toml", CHECKPOINT)
# keys that do not change a run's results: a run may be resumed with other values
NOT_RESULT_SHAPING = {"engine.threads", "output.checkpoint_interval"}
SIGNAL_EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143}


def flat_scenario(sc: Scenario) -> dict[str, Any]:
    """``section.key -> value`` of the resolved scenario (lists for tuples)."""
    out: dict[str, Any] = {}
    for k, v in scenario_to_dict(sc).items():
        if isinstance(v, dict):
            for kk, vv in v.items():
                out[f"{k}.{kk}"] = list(vv) if isinstance(vv, tuple) else vv
        else:
            out[k] = v
    return out


def scenario_differences(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """Keys that shape results whose values differ between two flat scenarios."""
    keys = (set(a) | set(b)) - NOT_RESULT_SHAPING
    return sorted(k for k in keys if a.get(k) != b.get(k))


def describe_differences(theirs: dict[str, Any], ours: dict[str, Any]) -> str:
    """The differing result-shaping keys of two flat scenarios, with both values
    (at most six named), or "" if there are none."""
    differ = scenario_differences(theirs, ours)
    return "; ".join(f"{k} = {theirs.get(k)!r} there, {ours.get(k)!r} here" for k in differ[:6])


def read_status(folder: Path) -> str:
    """The status in ``folder/summary.json``; "partial" if it is missing or unreadable."""
    import json

    try:
        return str(json.loads((folder / "summary.json").read_text()).get("status", "unknown"))
    except (OSError, ValueError):
        return "partial"


def prepare_folder(out: Path, resume: bool, overwrite: bool) -> str:
    """Check ``out`` before anything is written: "new" (absent or empty), "resume" (it
    holds a run and ``resume``), "overwrite" (it holds a run, to be cleared). Raises
    ConfigError for a file, a folder of other files, or a run without either flag."""
    if resume and overwrite:
        raise ConfigError("--resume and --overwrite: choose one")
    if not check_out_folder(out, "run", RUN_MARKERS, runs_inside=False):
        return "new"
    status = read_status(out)
    if resume:
        if status == "failed":
            raise ConfigError(
                f"--out {str(out)!r} holds a failed run: resuming would repeat the failure; "
                "use --overwrite to run it again"
            )
        return "resume"
    if overwrite:
        return "overwrite"
    if status == "completed":
        raise ConfigError(
            f"--out {str(out)!r} holds a completed run: read it with turgor.load_run, "
            "write the new run to another --out, or use --overwrite to replace it"
        )
    raise ConfigError(
        f"--out {str(out)!r} holds a {status} run: use --resume to continue it or "
        "--overwrite to replace it"
    )


def clear_folder(out: Path) -> None:
    """Remove what a run folder holds (only called on a folder that holds a run)."""
    for p in out.iterdir():
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


class StopSignals:
    """While active, SIGINT and SIGTERM set :attr:`signum` instead of killing the
    process (only in the main thread, where Python can install handlers)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old: dict[int, Any] = {}

    def _handle(self, signum, frame) -> None:
        self.signum = signum
        signal.signal(signum, self._old.get(signum, signal.SIG_DFL))  # a second one acts

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.getsignal(s)
                signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old.clear()

    @property
    def requested(self) -> bool:
        return self.signum is not None


@dataclass
class Plan:
    """The stages of a run, each with the writers attached to it, and the writers
    attached to every stage (``writers``; they also see the end of the run)."""

    stages: list[tuple[Stage, list[Writer]]]
    writers: list[Writer] = field(default_factory=list)


class Run:
    """Drive a :class:`Plan` on an engine into a run folder (see module docstring)."""

    def __init__(
        self,
        eng: Engine,
        plan: Plan,
        folder: Path,
        summary: dict[str, Any],
        identity: dict[str, Any],
        log: RunLog,
        checkpoint_interval: float,
        t0: float,
    ):
        self.eng, self.plan, self.folder = eng, plan, folder
        self.summary, self.identity, self.log = summary, identity, log
        self.checkpoint_interval = checkpoint_interval
        self.stage_index = 0
        self.stage_begun = False
        # wall clock (s): when this process began (perf_counter), and what the processes
        # before it had spent up to the checkpoint it continues from
        self.t0 = t0
        self.wall_before = 0.0

    # -- checkpoints
    def _writers(self) -> list[tuple[str, Writer]]:
        named = [(f"run.{i}", w) for i, w in enumerate(self.plan.writers)]
        for k, (_, ws) in enumerate(self.plan.stages):
            named += [(f"stage{k}.{i}", w) for i, w in enumerate(ws)]
        return named

    def save_checkpoint(self) -> Path:
        path = self.folder / CHECKPOINT
        tree = {
            "identity": self.identity,
            "stage_index": self.stage_index,
            "stage_begun": self.stage_begun,
            "stages": [s.state_dict() for s, _ in self.plan.stages],
            "writers": {name: w.state_dict() for name, w in self._writers()},
            "engine": self.eng.checkpoint(),
            "summary": self.summary,
            "wall_time_before_s": self.wall_time_total(),
        }
        save_tree(path, tree)
        return path

    def restore(self, tree: dict[str, Any]) -> None:
        check_identity(tree["identity"], self.identity, self.folder / CHECKPOINT)
        self.eng.restore(tree["engine"])
        self.stage_index = int(tree["stage_index"])
        self.stage_begun = bool(tree["stage_begun"])
        self.wall_before = float(tree.get("wall_time_before_s", 0.0))
        for (stage, _), d in zip(self.plan.stages, tree["stages"], strict=True):
            stage.load_state_dict(d)
        saved = tree["writers"]
        for name, w in self._writers():
            w.load_state_dict(saved[name])
        self.summary.update(
            {k: v for k, v in tree["summary"].items() if k not in ("status", "provenance")}
        )

    def wall_time_total(self) -> float:
        """Wall clock of every process that made the run so far (s): this one's and what
        the earlier ones had spent up to the checkpoint it continues from (time after a
        process's last checkpoint, lost with it to ``kill -9``, is not counted)."""
        return self.wall_before + time.perf_counter() - self.t0

    # -- the drive
    def execute(self, stop: StopSignals) -> str:
        """Run to the end; returns the status: "completed" (or the last stage's own
        status), "interrupted" or "failed" (``summary['diagnosis']`` says why)."""
        eng = self.eng
        due = WallClock(self.checkpoint_interval)
        try:
            for k in range(self.stage_index, len(self.plan.stages)):
                stage, ws = self.plan.stages[k]
                active = [*ws, *self.plan.writers]
                self.stage_index = k
                if not self.stage_begun:
                    stage.begin(eng)
                    self.stage_begun = True
                for w in active:
                    w.begin_stage(stage, eng)
                while not stage.done:
                    rec = stage.advance(eng)
                    for w in active:
                        w.record(stage, rec, eng)
                    if stop.requested:
                        return self._interrupt(stop.signum)
                    if due():
                        self.save_checkpoint()
                result = stage.finish(eng)
                self.summary.update(result.summary())
                for w in active:
                    self.summary.update(w.end_stage(stage, result, eng) or {})
                self.stage_index, self.stage_begun = k + 1, False
                if k + 1 < len(self.plan.stages):
                    self.save_checkpoint()
            for w in self.plan.writers:
                self.summary.update(w.end_run(eng) or {})
            return "completed"
        except SimulationUnstable as exc:
            self.summary["diagnosis"] = str(exc)
            self.log.log(f"failed: {exc}")
            return "failed"
        finally:
            for _, w in self._writers():
                w.close()

    def _interrupt(self, signum: int) -> str:
        path = self.save_checkpoint()
        name = signal.Signals(signum).name
        self.summary.update(
            signal=name, checkpoint=str(path), interrupted_at_step=self.eng.state.step
        )
        self.log.log(
            f"interrupted by {name} at step {self.eng.state.step}; checkpoint written to "
            f"{path}; continue with the same command and --resume"
        )
        return "interrupted"


def run_key(sc: Scenario, turgid: Path | None = None) -> str:
    """A run's identity as 16 hex digits: SHA-256 over the resolved scenario (less the
    keys that shape no result, :data:`NOT_RESULT_SHAPING`; the viscosity and the plate
    speed by their resolved values, whichever key gave them), the code hash and the bytes
    of the turgid file it starts from. The folders of ``turgor paper``'s runs and of a
    sweep's cases are named by it: the same run is the same folder, another value or
    other code another one."""
    import json

    flat = {k: v for k, v in flat_scenario(sc).items() if k not in NOT_RESULT_SHAPING}
    # keys that stand for one another count by what they give: the viscosity and the
    # plate speed as resolved (mu0 left unset and mu0 written out are the same run)
    for k in ("fluid.temperature", "fluid.viscosity_factor", "plates.drop_height"):
        flat.pop(k, None)
    flat["fluid.viscosity"] = sc.fluid.resolved_viscosity()
    flat["plates.speed"] = sc.plates.resolved_speed()
    h = hashlib.sha256(json.dumps(flat, sort_keys=True).encode())
    h.update(code_hash().encode())
    if turgid is not None:
        h.update(Path(turgid).read_bytes())
    return h.hexdigest()[:16]


def identity(sc: Scenario, turgid: Path | None) -> dict[str, Any]:
    """What a checkpoint must match to be resumed: the code, the resolved scenario and
    the turgid state it started from (its path, to find it again, and its content)."""
    return {
        "code_hash": code_hash(),
        "scenario": flat_scenario(sc),
        "turgid": str(turgid or ""),
        "turgid_digest": file_digest(turgid) if turgid is not None else "",
    }


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes, 16 hex digits: the same state under any name."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:16]


def check_identity(theirs: dict[str, Any], ours: dict[str, Any], where: Path) -> None:
    if theirs.get("code_hash") != ours["code_hash"]:
        raise ConfigError(
            f"--resume: {where} was written by other code (code hash {theirs.get('code_hash')}, "
            f"this code {ours['code_hash']}); it cannot be continued bitwise. Use --overwrite "
            "to run again"
        )
    if "turgid_digest" in theirs:  # the same state, wherever it lies now
        same = theirs["turgid_digest"] == ours["turgid_digest"]
    else:  # a checkpoint from before the digest: only its path is known
        same = theirs.get("turgid", "") == ours["turgid"]
    if not same:
        raise ConfigError(
            f"--resume: {where} was started with --turgid {theirs.get('turgid') or '(none)'!r}, "
            f"this run with {ours['turgid'] or '(none)'!r}, not the same state: "
            "give the same --turgid"
        )
    shown = describe_differences(theirs.get("scenario", {}), ours["scenario"])
    if shown:
        raise ConfigError(f"--resume: {where} belongs to another scenario: {shown}")


def load_checkpoint(folder: Path) -> dict[str, Any] | None:
    path = folder / CHECKPOINT
    if not path.exists():
        return None
    try:
        return load_tree(path)
    except (OSError, ValueError, KeyError) as exc:
        raise ConfigError(f"--resume: {path} cannot be read ({exc}); use --overwrite") from None


def finish_summary(
    folder: Path,
    summary: dict[str, Any],
    status: str,
    eng: Engine,
    t0: float,
    wall_before: float = 0.0,
) -> None:
    """Write the final summary (status, steps, times, speed) atomically; ``wall_before``
    is what earlier processes of a resumed run spent (s, :meth:`Run.wall_time_total`)."""
    wall = time.perf_counter() - t0
    summary.update(
        status=status,
        n_steps=eng.state.step,
        steps_run=eng.steps_run,
        simulated_time=eng.state.time,
        wall_time_s=wall,
        wall_time_total_s=wall_before + wall,
        stepping_wall_time_s=eng.wall_time,
        particle_steps_per_s=eng.particle_steps_per_s,
        neighbour_rebuilds=eng.rebuilds,
    )
    summary["units"] = units_of(summary)
    write_json(folder / "summary.json", summary)
