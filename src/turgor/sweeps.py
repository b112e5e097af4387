"""Parameter sweeps: many runs of one base scenario, executed on ``dask.distributed``.

A sweep file (TOML) names a base scenario, fixed overrides and either a grid (every
combination of the listed values) or a list of cases::

    base = "tissue-impact"              # built-in name, or a file (relative to this one)
    [set]
    "plates.max_strain" = 0.15
    [grid]
    "fluid.viscosity" = [1e-3, 1e-2, 1e-1]
    "tissue.structure" = ["dense", "sparse"]

(or ``[[cases]]`` tables, each with its own ``"section.key" = value`` pairs). Every case
is resolved and validated before anything runs. Each case is an ordinary run folder
``runs/<values>-<hash>`` named by its swept values and a hash of its resolved scenario,
so a sweep started again reads finished runs back instead of running them, and resumes
interrupted ones from their checkpoints. The table of results (one row per case: the
swept values, status, error, wall time, the run's summary numbers) is written at the
end, as ``results.csv`` and ``results.parquet``, with ``sweep.png``.

Threads: each run computes on ``threads_per_run`` threads (``engine.threads``) and each
dask worker runs one case at a time (one dask thread); the local cluster has
``cores // threads_per_run`` workers, so runs x threads never exceed the cores. Workers
of an external scheduler (``scheduler=ADDRESS``) should be started the same way:
``dask worker ADDRESS --nthreads 1 --nworkers <cores / threads_per_run>``.
"""

from __future__ import annotations

import itertools
import math
import os
import re
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .config import (
    ConfigError,
    Scenario,
    apply_values,
    builtin_scenarios,
    dump_scenario,
    read_scenario_file,
    scenario_from_dict,
)
from .output.files import folder_lock, write_csv, write_json

if TYPE_CHECKING:
    import pandas as pd

SWEEP_KEYS = ("base", "description", "set", "grid", "cases")
# summary numbers the comparison plot shows, where the runs have them
PLOT_METRICS = {
    "peak_force_bottom": ("peak transmitted force (mN per slab depth)", 1e3),
    "ruptured_cell_fraction": ("ruptured cells at the end (NRC)", 1.0),
    "damage_onset_strain": ("damage onset strain", 1.0),
    "failed_bond_fraction": ("failed lamella bonds (NFB)", 1.0),
    "peak_force_top": ("peak top-plate force (mN per slab depth)", 1e3),
    "final_mean_turgor": ("final mean turgor (kPa)", 1e-3),
}


@dataclass(frozen=True)
class SweepSpec:
    """A sweep as read from its file: the base scenario's raw dict and the cases."""

    base: str  # as given
    base_raw: dict[str, Any]
    fixed: dict[str, Any]  # "section.key" -> value, in every case
    cases: tuple[dict[str, Any], ...]  # the swept "section.key" -> value of each case
    description: str = ""


@dataclass(frozen=True)
class Case:
    """One run of a sweep: its swept values, its resolved scenario (TOML) and folder."""

    index: int
    values: dict[str, Any]
    scenario_toml: str
    folder: str
    tissue_group: str | None = None  # the cached turgid tissue it starts from, if any


def read_sweep(source: str | Path | dict[str, Any]) -> SweepSpec:
    """A sweep from a TOML file, or from a dict of the same shape (the Python API)."""
    where = "sweep"
    folder = Path.cwd()
    if isinstance(source, dict):
        raw = source
    else:
        path = Path(source)
        where, folder = f"sweep file {str(path)!r}", path.parent
        if not path.is_file():
            raise ConfigError(f"{where}: no such file")
        try:
            raw = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{where}: not valid TOML ({exc})") from None
    unknown = sorted(set(raw) - set(SWEEP_KEYS))
    if unknown:
        raise ConfigError(f"{where}: {unknown[0]}: unknown key; allowed: {', '.join(SWEEP_KEYS)}")
    base = raw.get("base")
    if not isinstance(base, str) or not base:
        raise ConfigError(f"{where}: base = {base!r}: must name a built-in scenario or a file")
    if base not in builtin_scenarios() and (folder / base).is_file():
        base_path = str(folder / base)
    else:
        base_path = base
    base_raw = read_scenario_file(base_path)
    fixed = _table(raw.get("set", {}), f"{where}: set")
    has_grid, has_cases = "grid" in raw, "cases" in raw
    if has_grid == has_cases:
        raise ConfigError(f"{where}: give either [grid] or [[cases]] (one of them, not both)")
    if has_grid:
        grid = _table(raw["grid"], f"{where}: grid")
        for key, values in grid.items():
            if not isinstance(values, list) or not values:
                raise ConfigError(
                    f"{where}: grid {key!r} = {values!r}: must be a non-empty list of values"
                )
        keys = list(grid)
        combos = itertools.product(*grid.values())
        cases = tuple(dict(zip(keys, combo, strict=True)) for combo in combos)
    else:
        if not isinstance(raw["cases"], list) or not raw["cases"]:
            raise ConfigError(f"{where}: cases: must be a non-empty list of tables ([[cases]])")
        cases = tuple(_table(c, f"{where}: cases[{i}]") for i, c in enumerate(raw["cases"]))
    return SweepSpec(base, base_raw, fixed, cases, str(raw.get("description", "")))


def _table(value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ConfigError(f'{where} = {value!r}: must be a table of "section.key" = value')
    for key in value:
        if not isinstance(key, str) or key.count(".") > 1:
            raise ConfigError(f'{where}: {key!r}: keys are "section.key" (quoted) or top-level')
    return dict(value)


def resolve_cases(spec: SweepSpec, threads_per_run: int = 1) -> list[Case]:
    """Every case resolved and validated (the first bad one raises :class:`ConfigError`
    naming the case, the key, the value and what is allowed); nothing runs here."""
    from .plausibility import check_keys_used, check_plausible

    cases = []
    seen: dict[str, int] = {}
    for i, values in enumerate(spec.cases):
        label = ", ".join(f"{k}={v!r}" for k, v in values.items())
        try:
            raw = apply_values(spec.base_raw, spec.fixed, where="set")
            raw = apply_values(raw, values, where=f"case {label}")
            raw = apply_values(raw, {"engine.threads": threads_per_run})
            sc = scenario_from_dict(raw)
            check_plausible(sc)
            check_keys_used(sc)
        except ConfigError as exc:
            raise ConfigError(f"sweep case {i} ({label}): {exc}") from None
        toml = dump_scenario(sc)
        folder = case_folder(values, sc)
        if folder in seen:
            raise ConfigError(f"sweep case {i} ({label}) is the same run as case {seen[folder]}")
        seen[folder] = i
        cases.append(Case(i, values, toml, folder, _tissue_group(sc)))
    return cases


def case_folder(values: dict[str, Any], sc: Scenario) -> str:
    """``<key>=<value>_...-<hash>``: readable swept values (the last part of each key)
    and the run's identity (:func:`turgor.lifecycle.run_key`: the resolved scenario
    less threads and checkpoint interval, and the code)."""
    from .lifecycle import run_key

    digest = run_key(sc)
    parts = [f"{k.rsplit('.', 1)[-1]}={v}" for k, v in values.items()]
    slug = re.sub(r"[^A-Za-z0-9=.+-]+", "_", "_".join(parts))[:80]
    return f"{slug}-{digest}" if slug else digest


def run_case(scenario_toml: str, folder: str, values: dict[str, Any], after: Any = None) -> dict:
    """Run (or resume, or read back) one case into ``folder``; its row. Runs on a dask
    worker; never raises: an exception is recorded as status ``error`` with its message.
    ``after`` is ignored (a dask dependency: the case that inflates a shared tissue)."""
    from .run import run_resolved

    t0 = time.perf_counter()
    try:
        summary = run_resolved(scenario_toml, folder)
    except Exception as exc:  # noqa: BLE001 - recorded in the row; the sweep goes on
        return _row(values, folder, {"status": "error"}, f"{type(exc).__name__}: {exc}", t0)
    return _row(values, folder, summary, _error_of(summary), t0)


def _error_of(summary: dict) -> str:
    status = summary.get("status")
    if status == "completed":
        return ""
    if status == "not_converged" or summary.get("inflation") == "not_converged":
        return "inflation did not converge within inflation.max_time"
    return str(summary.get("diagnosis") or f"run ended {status}")


def _row(values: dict, folder: str, summary: dict, error: str, t0: float | None) -> dict:
    row: dict[str, Any] = dict(values)
    row["status"] = summary.get("status", "error")
    row["error"] = error
    row["case_wall_time_s"] = None if t0 is None else time.perf_counter() - t0
    row["folder"] = folder
    for k, v in summary.items():
        if k not in row and (v is None or isinstance(v, bool | int | float | str)):
            row[k] = v
    return row


FINISHED = ("completed", "failed", "not_converged")


def finished_row(folder: Path, values: dict[str, Any]) -> dict | None:
    """The row of a run folder that already holds a finished run, else None."""
    import json

    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if summary.get("status") not in FINISHED:
        return None
    return _row(values, str(folder), summary, _error_of(summary), None)


def local_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def sweep(
    source: str | Path | dict[str, Any],
    out: str | Path,
    scheduler: str | None = None,
    workers: int | None = None,
    threads_per_run: int = 1,
    progress: bool = True,
) -> pd.DataFrame:
    """Run a sweep (file or dict, see the module) into ``out``; the results table.

    ``scheduler``: address of a running dask scheduler (else a ``LocalCluster`` of
    ``workers`` processes, default ``cores // threads_per_run``). Bad input raises
    :class:`ConfigError` before anything runs or is written."""
    if threads_per_run < 1:
        raise ConfigError(f"threads_per_run = {threads_per_run}: must be >= 1")
    cores = local_cores()
    if scheduler is None:
        most = max(1, cores // threads_per_run)
        if workers is not None and not 1 <= workers <= most:
            raise ConfigError(
                f"workers = {workers}: must be 1 to {most} (cores {cores} // threads per "
                f"run {threads_per_run})"
            )
    spec = read_sweep(source)
    cases = resolve_cases(spec, threads_per_run)
    out = Path(out)
    with folder_lock(out, kind="sweep", markers=("sweep.json", "runs")):
        return _sweep(spec, cases, out, scheduler, workers, threads_per_run, cores, progress)


def _sweep(spec, cases, out, scheduler, workers, threads_per_run, cores, progress):
    """The body of :func:`sweep`, with ``out`` locked and every case resolved."""
    import pandas as pd

    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    say = print if progress else (lambda *a, **k: None)
    rows: dict[int, dict] = {}
    todo = []
    for c in cases:
        row = finished_row(runs / c.folder, c.values)
        if row is not None:
            rows[c.index] = row
            say(f"[sweep] {c.folder}: already {row['status']}, read back")
        else:
            todo.append(c)
    if todo:
        rows.update(_execute(todo, runs, scheduler, workers, threads_per_run, cores, say))
    table = pd.DataFrame([rows[c.index] for c in cases])
    table.insert(0, "case", [c.index for c in cases])
    write_results(out, table, spec, cases)
    ok = int((table["status"] == "completed").sum())
    say(f"[sweep] {ok} of {len(cases)} runs completed -> {out / 'results.csv'}")
    return table


def _execute(todo, runs, scheduler, workers, threads_per_run, cores, say) -> dict[int, dict]:
    """Run the cases on dask; {case index: row}. Cases that share a turgid tissue from
    the cache wait for the first of them, so the tissue is inflated once."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        n = min(len(todo), workers or max(1, cores // threads_per_run))
        cluster = LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
        say(f"[sweep] local cluster: {n} workers, 1 run each, {threads_per_run} threads a run")
    else:
        client = Client(scheduler)
        say(f"[sweep] scheduler {scheduler}: {len(client.scheduler_info()['workers'])} workers")
    rows: dict[int, dict] = {}
    try:
        first_of: dict[str, Any] = {}
        futures = {}
        for c in todo:
            group = c.tissue_group
            after = first_of.get(group) if group else None
            fut = client.submit(
                run_case,
                c.scenario_toml,
                str(runs / c.folder),
                c.values,
                after,
                key=f"turgor-case-{c.folder}",
                pure=False,
            )
            if group and group not in first_of:
                first_of[group] = fut
            futures[fut] = c
        t0 = time.perf_counter()
        for done, fut in enumerate(as_completed(list(futures)), 1):
            c = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker: record and go on
                row = _row(c.values, str(runs / c.folder), {"status": "error"}, repr(exc), None)
            rows[c.index] = row
            say(
                f"[sweep] {done}/{len(todo)} {c.folder}: {row['status']}"
                + (f" ({row['error']})" if row["error"] else "")
                + f", {time.perf_counter() - t0:.0f} s into the sweep"
            )
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return rows


def _tissue_group(sc: Scenario) -> str | None:
    """The turgid cache file a case starts from (cases with the same one share it)."""
    from .turgid import cache_path

    if sc.protocol in ("compress", "impact") and sc.inflation.cache:
        return str(cache_path(sc))
    return None


def write_results(out: Path, table: pd.DataFrame, spec: SweepSpec, cases: list[Case]) -> None:
    """``results.csv``, ``results.parquet``, ``sweep.json`` (what was swept) and
    ``sweep.png``, each written whole (to a temporary name, then renamed)."""
    rows = table.to_dict("records")
    tmp_csv = out / "results.csv.tmp"
    write_csv(tmp_csv, [{k: _cell(v) for k, v in r.items()} for r in rows])
    tmp_csv.replace(out / "results.csv")
    tmp = out / "results.parquet.tmp"
    table.to_parquet(tmp, index=False)
    tmp.replace(out / "results.parquet")
    swept = list(dict.fromkeys(k for c in cases for k in c.values))
    write_json(
        out / "sweep.json",
        {"base": spec.base, "set": spec.fixed, "swept": swept, "cases": len(cases)},
    )
    plot_sweep(table, swept, out / "sweep.png", title=spec.description or f"sweep of {spec.base}")


def _cell(v: Any) -> Any:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    return v


def plot_sweep(table: pd.DataFrame, swept: list[str], path: Path, title: str = "") -> bool:
    """Each summary number of PLOT_METRICS the runs have (and that is not 0 in every
    run), against the first swept key that is numeric, one line per combination of the
    other swept keys; False (nothing drawn) when no swept key is numeric or no run has
    such a number."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    numeric = [k for k in swept if pd.api.types.is_numeric_dtype(table[k])]

    def informative(m: str) -> bool:  # present, and not 0 everywhere (a law switched off)
        v = pd.to_numeric(table[m], errors="coerce") if m in table else pd.Series([])
        return bool(v.notna().any() and (v.fillna(0) != 0).any())

    metrics = [m for m in PLOT_METRICS if informative(m)]
    if not numeric or not metrics:
        return False
    x, others = numeric[0], [k for k in swept if k != numeric[0]]
    metrics = metrics[:4]
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 3.4), squeeze=False)
    groups = table.groupby(others, sort=False) if others else [((), table)]
    xs = pd.to_numeric(table[x])
    log_x = bool((xs > 0).all() and xs.max() / xs.min() > 20)
    for ax, m in zip(axes[0], metrics, strict=False):
        label, scale = PLOT_METRICS[m]
        for key, g in groups:
            key = key if isinstance(key, tuple) else (key,)
            g = g.sort_values(x)
            y = pd.to_numeric(g[m], errors="coerce") * scale
            pairs = zip(others, key, strict=True)
            name = ", ".join(f"{k.rsplit('.', 1)[-1]}={v}" for k, v in pairs)
            ax.plot(g[x], y, "o-", label=name or None)
        ax.set_xlabel(x)
        ax.set_ylabel(label)
        if log_x:
            ax.set_xscale("log")
        ax.grid(alpha=0.3)
    if others:
        axes[0][0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)
    return True
