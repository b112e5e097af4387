"""Running the figure sets of a reproduction: each set in its folder keyed by its
options and the code (read back once finished), the tissue sets' runs content-addressed
in a shared store, optionally side by side in one-thread worker processes, stopped
cleanly by a signal and continued by the same command."""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from ..config import ConfigError
from ..experiments.registry import PRESS_SPEED_FIGURES, TISSUE_FIGURES
from ..output.files import folder_lock, write_json
from .claims import Figure, select
from .report import _took, write_report

QUICK_TISSUE = (
    "tissue.rows=2",
    "tissue.columns=3",
    "cell.size=50e-6",
    "cell.wall_particles=50",
    "cell.fluid_particles=125",
)
RATE_CHECK = {"factors": (1,), "slow_factors": (1,), "slow_by": 5}
# per set: keyword arguments of the set function (full paper, --quick)
OPTIONS: dict[str, tuple[dict, dict]] = {
    "fig2a": ({}, {}),
    "fig2b": ({}, {"speed": 1.0, "max_strain": 0.3}),
    "fig7": ({}, {}),
    "fig3-4": ({}, {"sets": QUICK_TISSUE}),
    "fig5b": ({}, {"sets": QUICK_TISSUE}),
    "fig6": ({}, {"sets": QUICK_TISSUE}),
    # the 1 m/s press against the rate-converged 0.2 m/s (dense, mu0): how far the
    # paper sets' quasi-static presses are from quasi-static (Fig 5b's report)
    "tissue-rate-check": (RATE_CHECK, {**RATE_CHECK, "sets": QUICK_TISSUE}),
    "fig9": ({}, {"sets": QUICK_TISSUE}),
    "fig10": ({}, {"sets": QUICK_TISSUE}),
    "fig12": ({}, {"sets": QUICK_TISSUE}),
    "rupture-sensitivity": ({}, {"sets": QUICK_TISSUE}),
}
# start from fig3-4's tissues: the paper's sets that take turgid files
TISSUE_SETS = (TISSUE_FIGURES & OPTIONS.keys()) - {"fig3-4"}
TISSUE_RUN_SETS = TISSUE_SETS | {"fig3-4"}  # sets of tissue runs: stored, and take --set


# ------------------------------------------------------------------------ running sets
def set_key(name: str, options: dict) -> str:
    from ..provenance import code_hash

    text = json.dumps(
        {"set": name, "options": options, "code": code_hash()}, sort_keys=True, default=list
    )
    return hashlib.sha256(text.encode()).hexdigest()[:12]


SET_TIME = "set_time.json"  # in a set's folder: how long the set took when it ran


def set_time(folder: Path) -> tuple[float | None, bool]:
    """(wall seconds set ``folder`` took when it ran, None if unknown; whether it ran
    beside other sets, under ``--jobs``, so that its span is not its own cost)."""
    try:
        d = json.loads((folder / SET_TIME).read_text())
        return float(d["wall_time_s"]), bool(d.get("beside_other_sets", False))
    except (OSError, ValueError, KeyError, TypeError):
        return None, False


def run_set(
    name: str,
    options: dict,
    out: Path,
    turgid: list[Path],
    defer: bool = False,
    started: float | None = None,
) -> tuple[dict, Path, tuple[float | None, bool], bool]:
    """(results, folder, its :func:`set_time` (seconds, whether it ran beside other
    sets), whether it was read back) of one figure set. ``defer``: a run the set needs that is not
    finished raises :class:`turgor.experiments.tissue.Pending` instead of running here;
    ``started``: when the set was first attempted (its wall time counts from there)."""
    from ..experiments.registry import FIGURES as SETS
    from ..experiments.tissue import Store

    folder = out / "sets" / f"{name}-{set_key(name, options)}"
    done = folder / "results.json"
    if done.exists():
        return json.loads(done.read_text()), folder, set_time(folder), True
    fn, _ = SETS[name]
    kwargs = dict(options)
    if name in TISSUE_RUN_SETS:
        kwargs["store"] = Store(out / "runs", defer)
        kwargs["sets"] = list(kwargs.get("sets", ()))
    if name in TISSUE_SETS:
        kwargs["turgid"] = turgid
    t0 = started if started is not None else time.perf_counter()
    fn(folder, **kwargs)
    took = time.perf_counter() - t0
    write_json(folder / SET_TIME, {"wall_time_s": took, "beside_other_sets": defer})
    # read back what the set wrote (NaN as null), as a later report will
    return json.loads(done.read_text()), folder, (took, defer), False


def reproduce(
    out: Path,
    names: list[str] | None = None,
    quick: bool = False,
    say: Callable[[str], None] = print,
    jobs: int = 1,
    overrides: Sequence[str] = (),
    press_speed: float | None = None,
) -> dict:
    """Run what the figures need and write the report; a dict of what was done. ``out``
    is locked while it runs: a second reproduction into it is refused (ConfigError).
    ``jobs`` > 1: the tissue sets' runs go to that many one-thread worker processes
    (:func:`_in_parallel`); the results are those of ``jobs = 1``. ``overrides``
    (``KEY=VALUE``, as ``turgor run --set``) apply to every run of the tissue sets (Fig 3-6,
    8-13), whose folders and runs they key; the single-cell sets run as they are. They
    are checked before anything runs (a bad key or value: ConfigError). ``press_speed``
    (m/s): the quasi-static presses of the rupture sets (Fig 9, 10) at that plate speed
    instead of 1 m/s; their impacts stay at 5 m/s."""
    figures = select(list(names or []))
    if jobs < 1:
        raise ConfigError(f"--jobs {jobs}: must be >= 1")
    check_overrides(overrides, [s for f in figures for s in f.sets])
    if press_speed is not None and not press_speed > 0:
        raise ConfigError(f"--press-speed {press_speed:g}: must be > 0 (m/s)")
    with folder_lock(out, kind="reproduction", markers=("paper.json", "sets", "runs")):
        return _reproduce(out, figures, quick, say, jobs, list(overrides), press_speed)


# the built-in scenarios whose keys each tissue set's runs have (besides inflation,
# compression and impact): an override must be valid for them all
FAILURE_SCENARIOS = {
    "fig9": ("tissue-impact-rupture", "tissue-compress-rupture"),
    "fig10": ("tissue-impact-rupture", "tissue-compress-rupture"),
    "fig12": ("tissue-impact-debond",),
    "rupture-sensitivity": ("tissue-impact-rupture",),
}


def check_overrides(overrides: Sequence[str], sets: Sequence[str]) -> None:
    """Raise ConfigError, naming the key, if an override is not valid for the tissue
    scenarios that the figure sets ``sets`` run."""
    from ..config import load_scenario
    from ..plausibility import check_plausible

    if not overrides:
        return
    names = ["tissue-inflate", "tissue-compress", "tissue-impact"]
    names += [n for s in sets for n in FAILURE_SCENARIOS.get(s, ())]
    for name in dict.fromkeys(names):
        check_plausible(load_scenario(name, list(overrides)))


class _Sets:
    """The figure sets of one reproduction: what each gave so far."""

    def __init__(
        self,
        out: Path,
        quick: bool,
        say: Callable[[str], None],
        overrides: Sequence[str] = (),
        press_speed: float | None = None,
    ):
        self.out, self.quick, self.say = out, quick, say
        self.overrides = list(overrides)  # for every run of the tissue sets
        self.press_speed = press_speed  # of the rupture sets' quasi-static presses
        self.results: dict = {}
        self.folders: dict = {}
        self.errors: dict = {}
        self.times: dict = {}
        self.read_back: dict = {}
        self.beside: dict = {}  # whether the set ran beside others (--jobs)
        self.turgid: list[Path] = []  # fig3-4's turgid tissues, once it is done

    def attempt(self, name: str, defer: bool = False, started: float | None = None):
        """Run or read back set ``name``; with ``defer``, the :class:`Pending` that
        stopped it (every run of the set not finished yet), else None."""
        from ..experiments.tissue import Pending

        options = OPTIONS[name][1 if self.quick else 0]
        if self.overrides and name in TISSUE_RUN_SETS:
            options = {**options, "sets": [*options.get("sets", ()), *self.overrides]}
        if self.press_speed is not None and name in PRESS_SPEED_FIGURES:
            options = {**options, "press_speed": self.press_speed}
        try:
            got = run_set(name, options, self.out, self.turgid, defer, started)
        except Pending as pending:
            return pending
        except RuntimeError as exc:  # a run of the set failed or did not converge
            self.errors[name] = str(exc)
            self.say(f"[paper] set {name}: {exc}")
            return None
        self.results[name], self.folders[name], timing, self.read_back[name] = got
        self.times[name], self.beside[name] = timing
        self.say(f"[paper] set {name}: {_took(self.times[name], self.read_back[name])}")
        if name == "fig3-4":
            self.turgid = [Path(got[0][s]["turgid_state"]) for s in ("dense", "sparse")]
        return None


def _reproduce(
    out: Path,
    figures: list[Figure],
    quick: bool,
    say,
    jobs: int = 1,
    overrides=(),
    press_speed: float | None = None,
) -> dict:
    needed = list(dict.fromkeys(s for f in figures for s in f.sets))
    if any(s in TISSUE_SETS for s in needed) and "fig3-4" not in needed:
        needed.insert(0, "fig3-4")  # the tissue sets start from its turgid tissues
    order = ["fig3-4", *[s for s in needed if s != "fig3-4"]] if "fig3-4" in needed else needed
    out.mkdir(parents=True, exist_ok=True)
    sets = _Sets(out, quick, say, overrides, press_speed)
    t_all = time.perf_counter()
    if jobs > 1:
        _in_parallel(sets, order, jobs)
    else:
        for name in order:
            say(f"[paper] set {name}{' (quick)' if quick else ''}: running or reading back")
            sets.attempt(name)
    wall = time.perf_counter() - t_all
    results, folders, errors = sets.results, sets.folders, sets.errors
    info = {
        "quick": quick,
        "jobs": jobs,
        "overrides": list(overrides),
        "press_speed": press_speed,
        "figures": [f.name for f in figures],
        "sets": {
            n: {
                "folder": str(folders.get(n, "")),
                "wall_time_s": sets.times.get(n),
                "read_back": sets.read_back.get(n, False),
                "beside_other_sets": sets.beside.get(n, False),
                "error": errors.get(n),
            }
            for n in order
        },
        "wall_time_s": wall,
    }
    write_report(out, figures, results, folders, errors, info)
    write_json(out / "paper.json", info)
    return info


def _in_parallel(sets: _Sets, order: list[str], jobs: int) -> None:
    """Every set of ``order``, their runs on ``jobs`` one-thread worker processes.

    Each set is attempted with a deferring store: every run it needs that is not
    finished comes back in one :class:`Pending` and goes to the pool (once, however many
    sets need it); when the first of them is done, the set is attempted again (finished
    runs read back), until it completes. The cell sets run here meanwhile;
    the tissue sets start once fig3-4 has made their tissues. A signal (SIGINT, SIGTERM)
    stops the workers' runs at their next record with a checkpoint, as in a single run,
    and the same command continues."""
    import multiprocessing
    import signal
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    from ..config import dump_scenario
    from ..run import run_resolved

    say = sets.say
    started: dict[str, float] = {}
    waiting: dict[Path, list[str]] = {}  # run folder -> the sets to attempt when it is done
    running: dict = {}  # future -> run folder
    queued: set[Path] = set()  # every run folder handed to the pool
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"))

    def attempt(name: str) -> None:
        pending = sets.attempt(name, True, started.setdefault(name, time.perf_counter()))
        if pending is None:
            return
        folder = pending.runs[0][1]  # the set is attempted again when this one is done
        waiting.setdefault(folder, []).append(name)
        for sc, run_folder, turgid in pending.runs:
            if run_folder in queued:
                continue
            queued.add(run_folder)
            start = str(turgid) if turgid else None
            fut = pool.submit(run_resolved, dump_scenario(sc), str(run_folder), start, 1)
            running[fut] = run_folder
            say(f"[paper] run {run_folder.name} (for {name}): queued; {len(running)} to go")

    def stop(signum, frame):
        raise KeyboardInterrupt(signal.Signals(signum).name)

    old_term = signal.signal(signal.SIGTERM, stop)
    try:
        tissue = [n for n in order if n in TISSUE_SETS]
        if "fig3-4" in order:
            attempt("fig3-4")
        for name in order:
            if name not in TISSUE_RUN_SETS:
                attempt(name)  # the cell sets, here, while the pool works
        while tissue or running:
            if tissue and ("fig3-4" not in order or "fig3-4" in sets.results
                           or "fig3-4" in sets.errors):  # fmt: skip
                for name in tissue:
                    attempt(name)
                tissue = []
            if not running:
                continue
            done, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in done:
                folder = running.pop(fut)
                names = waiting.pop(folder, [])
                try:
                    status = fut.result()["status"]
                except Exception as exc:  # noqa: BLE001 - a worker died: the sets say so
                    for name in names:
                        sets.errors[name] = f"{folder}: {type(exc).__name__}: {exc}"
                    continue
                say(f"[paper] run {folder.name}: {status}")
                if status == "interrupted":
                    raise KeyboardInterrupt(f"{folder}: interrupted (checkpoint written)")
                for name in names:
                    attempt(name)
    except KeyboardInterrupt:
        # the pool's workers are this process's only children: each checkpoints at its
        # next record, as a single run does
        for proc in multiprocessing.active_children():
            os.kill(proc.pid, signal.SIGINT)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        signal.signal(signal.SIGTERM, old_term)
