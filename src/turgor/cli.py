"""Command line: a thin layer over :mod:`turgor.run` and :mod:`turgor.bench`.

Exit status: 0 completed, 1 the run (or a run of a sweep) failed or did not converge, 2
bad input, 130 / 143
interrupted by SIGINT / SIGTERM (a checkpoint was written: continue with --resume).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .config import ConfigError, builtin_scenarios, load_scenario, read_scenario_file
from .output.files import folder_lock


def _headline(sc_name: str, summary: dict, out: str) -> str:
    """One line naming each figure for what it is (times per stage, not summed)."""
    parts = []
    if "inflation_steps" in summary:
        parts.append(
            f"inflation {summary['inflation_steps']:,} steps "
            f"({summary['inflation_time'] * 1e6:.1f} us simulated, {summary['inflation']})"
        )
    elif summary.get("inflation") == "reused":
        parts.append(f"inflation reused from {summary.get('turgid_source')}")
    if "press_steps" in summary:
        per_depth = (  # the slab's; a 3D cell's forces are whole
            f" (per depth {summary['peak_force_top_per_depth']:.3g}, "
            f"{summary['peak_force_bottom_per_depth']:.3g} N/m)"
            if "peak_force_top_per_depth" in summary
            else ""
        )
        parts.append(
            f"press {summary['press_steps']:,} steps ({summary['press_time'] * 1e6:.1f} us "
            f"simulated) to strain {summary['max_strain'] * 100:.1f} %, peak force top "
            f"{summary['peak_force_top'] * 1e3:.3g} mN, bottom "
            f"{summary['peak_force_bottom'] * 1e3:.3g} mN{per_depth}"
        )
    if _known(summary.get("opened_cells")):
        parts.append(
            f"cells intact {summary['intact_cells']}, cracked {summary['cracked_cells']}, "
            f"drained {summary['drained_cells']}, opened {summary['opened_cells']} of "
            f"{summary['n_cells']}"
        )
    if "final_mean_turgor" in summary:
        parts.append(f"final mean turgor {summary['final_mean_turgor'] / 1e3:.1f} kPa")
    if "laplace_relative_error" in summary:
        parts.append(f"Laplace error {summary['laplace_relative_error'] * 100:+.2f} %")
    if "rms_error_u" in summary:
        parts.append(
            f"{summary['steps_run']:,} steps; centreline RMS error vs finite differences: "
            f"u {summary['rms_error_u']:.3f}, v {summary['rms_error_v']:.3f} (lid-speed units)"
        )
    if "leaked_fluid_particles" in summary:
        parts.append(f"leaked through closed walls {summary['leaked_fluid_particles']} particles")
    if _known(summary.get("escaped_fluid_fraction")):
        share = summary["escaped_fluid_fraction"] * 100
        parts.append(f"escaped from opened cells {share:.2f} % of the sap")
    return (
        f"{sc_name}: {summary['status']}: "
        + "; ".join(parts)
        + f"; {summary['wall_time_s']:.1f} s "
        f"wall, {summary['particle_steps_per_s']:.3g} particle-steps/s -> {out}"
    )


def _known(value) -> bool:
    """A measure that exists: not None (null) nor NaN (a law that is off)."""
    return isinstance(value, int | float) and math.isfinite(value)


def _cmd_run(args: argparse.Namespace) -> int:
    from .run import run_scenario

    try:
        sc = load_scenario(args.scenario, args.set)
        summary = run_scenario(
            sc,
            Path(args.out),
            turgid=args.turgid and Path(args.turgid),
            resume=args.resume,
            overwrite=args.overwrite,
        )
    except ConfigError as exc:
        print(f"turgor: error: {exc}", file=sys.stderr)
        return 2
    status = summary["status"]
    if status == "failed":
        print(f"turgor: run failed: {summary['diagnosis']}", file=sys.stderr)
        return 1
    if status == "interrupted":
        print(
            f"turgor: interrupted by {summary['signal']} at step {summary['interrupted_at_step']}; "
            f"checkpoint {summary['checkpoint']}; continue with: turgor run {args.scenario} "
            f"--out {args.out} --resume",
            file=sys.stderr,
        )
        return int(summary.get("exit_status", 1))
    print(_headline(sc.name, summary, args.out))
    if summary.get("inflation_diagnosis"):
        print(f"inflation: {summary['inflation_diagnosis']}")
    for note in summary.get("notes", []):
        print(f"note: {note}")
    return 0 if status == "completed" else 1


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .durations import MACHINE, SCENARIOS

    names = sorted(builtin_scenarios())
    width = max(map(len, names))
    for name in names:
        desc = read_scenario_file(name).get("description", "")
        print(f"{name:{width}s}  {SCENARIOS.get(name) or '?':>7s}  {desc}")
    print(
        f"(times: turgor run on {MACHINE}, presses from the cached turgid state; "
        "docs/performance.md)"
    )
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    from .config import dump_scenario

    try:
        sc = load_scenario(args.scenario, args.set)
    except ConfigError as exc:
        print(f"turgor: error: {exc}", file=sys.stderr)
        return 2
    print(dump_scenario(sc), end="")
    return 0


def _cmd_cache(args: argparse.Namespace) -> int:
    import shutil
    import time

    from .provenance import cache_root, kernel_cache_dir
    from .turgid import cache_entries

    entries = cache_entries()
    kernels = sorted(p for p in (cache_root() / "numba").glob("*") if p.is_dir())
    if args.action == "list":
        print(f"cache: {cache_root()} (set TURGOR_CACHE to move it)")
        print(
            f"turgid tissues ({_count(len(entries), 'file')}; keyed on the keys that shape "
            "them and the code):"
        )
        for e in entries:
            k = e["keys"]
            what = (
                f"tissue {k.get('tissue.rows')} x {k.get('tissue.columns')} "
                f"{k.get('tissue.structure')}"
                if k.get("system") == "tissue"
                else f"cell {k.get('cell.shape')}"
            )
            turgor = k.get("inflation.turgor")
            print(
                f"  {e['path'].name}  {e['bytes'] / 2**20:6.1f} MiB  "
                f"{time.strftime('%Y-%m-%d %H:%M', time.localtime(e['modified']))}  "
                f"{'this code ' if e['current'] else 'other code'}  {what}"
                + (f", {turgor / 1e3:g} kPa" if isinstance(turgor, (int, float)) else "")
            )
        print(
            f"compiled kernels ({_count(len(kernels), 'folder')}; this code's: "
            f"{kernel_cache_dir().name}):"
        )
        for p in kernels:
            size = sum(f.stat().st_size for f in p.rglob("*") if f.is_file())
            print(f"  {p.name}  {size / 2**20:6.1f} MiB")
        return 0
    gone = [e for e in entries if not (args.stale and e["current"])]
    for e in gone:
        e["path"].unlink(missing_ok=True)
    print(
        f"removed {len(gone)} turgid tissue(s)"
        + (" made by other code" if args.stale else "")
        + f" from {cache_root() / 'turgid'}"
    )
    if args.kernels:
        old = [p for p in kernels if not (args.stale and p == kernel_cache_dir())]
        for p in old:
            shutil.rmtree(p, ignore_errors=True)
        print(f"removed {len(old)} compiled-kernel folder(s) (recompiled when next needed)")
    else:
        print("compiled kernels kept (--kernels removes them too)")
    return 0


def _cmd_figure(args: argparse.Namespace) -> int:
    from .experiments.registry import (
        FIGURES,
        PRESS_SPEED_FIGURES,
        RATE_CHECK,
        SET_MARKERS,
        SPHERE_FIGURES,
        SWEEP_FIGURES,
        TISSUE_FIGURES,
    )

    if args.name == "list" or args.name not in FIGURES:
        from .durations import FIGURES as TOOK
        from .durations import MACHINE

        width = max(map(len, FIGURES))
        for name, (_, desc) in FIGURES.items():
            print(f"{name:{width}s}  {TOOK.get(name) or '?':>7s}  {desc}")
        print(f"(times: how long each set took on {MACHINE}; docs/performance.md)")
        if args.name == "list":
            return 0
        print(f"turgor: error: figure {args.name!r}: not one of the above", file=sys.stderr)
        return 2
    fn, _ = FIGURES[args.name]
    kwargs = {}
    options = (  # option, its value, the figures that take it, why others do not
        ("--turgid", args.turgid, TISSUE_FIGURES, "inflates its own cells"),
        ("--set", args.set, TISSUE_FIGURES | SWEEP_FIGURES | SPHERE_FIGURES, "takes no overrides"),
        ("--press-speed", args.press_speed, PRESS_SPEED_FIGURES, "has no quasi-static press"),
        ("--viscosities", args.viscosities, RATE_CHECK, "compares no press speeds"),
        ("--slow-by", args.slow_by, RATE_CHECK, "compares no press speeds"),
    )
    for option, value, allowed, why in options:
        if value not in (None, []) and args.name not in allowed:
            print(
                f"turgor: error: {option}: figure {args.name!r} {why}; only "
                + ", ".join(sorted(allowed))
                + " take it",
                file=sys.stderr,
            )
            return 2
    if args.turgid:
        kwargs["turgid"] = [Path(f) for f in args.turgid]
    if args.set:
        kwargs["sets"] = args.set
    if args.press_speed is not None:
        if not args.press_speed > 0:
            print(
                f"turgor: error: --press-speed {args.press_speed:g}: must be > 0 (m/s)",
                file=sys.stderr,
            )
            return 2
        kwargs["press_speed"] = args.press_speed
    if args.viscosities is not None:
        try:
            factors = tuple(int(f) for f in args.viscosities.split(","))
            assert factors and all(f >= 1 for f in factors)
        except (ValueError, AssertionError):
            print(
                f"turgor: error: --viscosities {args.viscosities!r}: must be whole factors of "
                "mu0 = 1 mPa s, >= 1, comma-separated (e.g. 1,10)",
                file=sys.stderr,
            )
            return 2
        kwargs["factors"] = kwargs["slow_factors"] = factors
    if args.slow_by is not None:
        if not args.slow_by > 1:
            print(f"turgor: error: --slow-by {args.slow_by:g}: must be > 1", file=sys.stderr)
            return 2
        kwargs["slow_by"] = args.slow_by
    try:
        with folder_lock(Path(args.out), kind="figure set", markers=SET_MARKERS):
            results = fn(Path(args.out), **kwargs)
    except ConfigError as exc:  # bad input, or the folder is in use
        print(f"turgor: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # a run of the set failed or did not converge
        print(f"turgor: figure {args.name}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"turgor: figure {args.name} interrupted; run it again to continue", file=sys.stderr)
        return 130
    print(f"{args.name}: written to {args.out} (results.json has every number)")
    for k, v in results.items():
        text = _brief(v)
        print(f"  {k}: {text if len(text) <= 300 else text[:300] + ' ...'}")
    return 0


def _count(n: int, thing: str) -> str:
    """``1 folder``, ``2 folders``."""
    return f"{n} {thing}" + ("" if n == 1 else "s")


def _brief(v, digits: int = 4) -> str:
    """A result for the terminal: numbers to ``digits`` significant digits, in the
    nested dicts and lists of a figure's results (results.json keeps them whole)."""
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_brief(x, digits)}" for k, x in v.items()) + "}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_brief(x, digits) for x in v) + "]"
    return str(v)


def _cmd_validate(args: argparse.Namespace) -> int:
    from .experiments import validate

    only = args.only.split(",") if args.only else None
    unknown = sorted(set(only or []) - set(validate.SECTIONS))
    if unknown:
        print(
            f"turgor: error: --only {unknown[0]!r}: not one of " + ", ".join(validate.SECTIONS),
            file=sys.stderr,
        )
        return 2
    if args.set:
        if args.docs:
            print(
                f"turgor: error: --docs {args.docs!r} with --set {args.set[0]!r}: the docs' "
                "tables are the defaults'; write the others to --out only",
                file=sys.stderr,
            )
            return 2
        try:  # a bad key or value is refused now, not after the first section's runs
            load_scenario("cell-inflate", args.set)
        except ConfigError as exc:
            print(f"turgor: error: {exc}", file=sys.stderr)
            return 2
    store = Path(args.store) if args.store else None
    if store is not None:
        if not set(only or []) & validate.STORED:
            print(
                f"turgor: error: --store {args.store!r}: only the sections "
                + ", ".join(sorted(validate.STORED))
                + " keep runs in a store; name one with --only",
                file=sys.stderr,
            )
            return 2
        if store.exists() and not store.is_dir():
            print(f"turgor: error: --store {args.store!r}: not a folder", file=sys.stderr)
            return 2
    docs = Path(args.docs) if args.docs else None
    if docs is not None:  # checked now, not after hours of runs
        try:
            missing = sorted(
                set(only or validate.default_sections()) - set(validate.blocks(docs.read_text()))
            )
        except OSError as exc:
            print(
                f"turgor: error: --docs {args.docs!r}: cannot read ({exc.strerror})",
                file=sys.stderr,
            )
            return 2
        if missing:
            print(
                f"turgor: error: --docs {args.docs!r}: has no <!-- validate:{missing[0]} --> "
                "block to write the table into",
                file=sys.stderr,
            )
            return 2
    markers = ("validation_tables.md", "results.json", *validate.SECTIONS)
    try:
        with folder_lock(Path(args.out), kind="validation", markers=markers):
            times = validate.run(Path(args.out), only, docs, store, args.set)
    except ConfigError as exc:  # the folder is a file, holds other files, or is in use
        print(f"turgor: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # a run failed, did not converge, or the store cannot link
        print(f"turgor: validate: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("turgor: validate interrupted; run it again to continue", file=sys.stderr)
        return 130
    for name, sec in times.items():
        print(f"{name}: {sec:.0f} s")
    print(f"tables: {Path(args.out) / 'validation_tables.md'}")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import main as bench_main

    try:
        return bench_main(
            args.case,
            args.steps,
            args.stages,
            args.turgid and Path(args.turgid),
            args.integrator,
            args.json,
        )
    except ConfigError as exc:
        print(f"turgor: error: {exc}", file=sys.stderr)
        return 2


def _cmd_paper(args: argparse.Namespace) -> int:
    from .paper import reproduce

    try:
        info = reproduce(
            Path(args.out),
            args.figures,
            quick=args.quick,
            jobs=args.jobs,
            overrides=args.set,
            press_speed=args.press_speed,
        )
    except ConfigError as exc:  # an unknown figure, a bad override, or the folder is in use
        print(f"turgor: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "turgor: paper interrupted; the same command continues it (finished sets and "
            "runs are read back, the interrupted run resumes from its checkpoint)",
            file=sys.stderr,
        )
        return 130
    print(f"report: {Path(args.out) / 'report.html'} and report.md ({info['wall_time_s']:.0f} s)")
    return 1 if any(s["error"] for s in info["sets"].values()) else 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .sweeps import sweep

    try:
        table = sweep(
            args.file,
            Path(args.out),
            scheduler=args.scheduler,
            workers=args.workers,
            threads_per_run=args.threads_per_run,
        )
    except ConfigError as exc:
        print(f"turgor: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "turgor: sweep interrupted; the same command continues it (finished runs are "
            "read back)",
            file=sys.stderr,
        )
        return 130
    return 0 if (table["status"] == "completed").all() else 1


def main(argv: list[str] | None = None) -> int:
    from .provenance import version_string

    ap = argparse.ArgumentParser(
        prog="turgor",
        description="Plant tissue cell by cell: SPH cell interiors in bonded walls, glued by "
        "the middle lamella; inflate, press, impact, rupture. Exit status: 0 completed, 1 a "
        "run failed or did not converge, 2 bad input, 130 / 143 interrupted (continue with "
        "--resume).",
    )
    ap.add_argument("--version", action="version", version=version_string())
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a built-in scenario (by name) or a TOML file")
    r.add_argument("scenario", help="built-in name (see 'turgor scenarios') or path")
    r.add_argument("--out", required=True, help="run folder to write")
    r.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="e.g. fluid.viscosity=0.1"
    )
    r.add_argument(
        "--turgid", metavar="FILE", help="start from this turgid_state.npz (skip inflation)"
    )
    r.add_argument(
        "--resume", action="store_true", help="continue the run in --out from its last checkpoint"
    )
    r.add_argument(
        "--overwrite", action="store_true", help="clear the run that --out holds, then run"
    )
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser("scenarios", help="list the built-in scenarios")
    s.set_defaults(func=_cmd_scenarios)
    sh = sub.add_parser(
        "show", help="print a scenario resolved (every key) as TOML, to copy and edit"
    )
    sh.add_argument("scenario", help="built-in name (see 'turgor scenarios') or path")
    sh.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    sh.set_defaults(func=_cmd_show)
    ca = sub.add_parser(
        "cache", help="list or clear the cache of turgid tissues (and compiled kernels)"
    )
    ca.add_argument("action", choices=["list", "clear"])
    ca.add_argument(
        "--stale", action="store_true", help="clear: only what other code made (not loadable)"
    )
    ca.add_argument("--kernels", action="store_true", help="clear: the compiled kernels too")
    ca.set_defaults(func=_cmd_cache)
    f = sub.add_parser("figure", help="run one of the paper's experiments ('list' lists them)")
    f.add_argument("name")
    f.add_argument("--out", default=None, help="folder to write (default runs/NAME)")
    f.add_argument(
        "--turgid",
        action="append",
        metavar="FILE",
        help="tissue figures: start runs from this turgid_state.npz where its keys match "
        "(repeatable; default: the cache, inflating where it has none)",
    )
    f.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="tissue, sweep and 3D-cell figures: override a key in every run of the set",
    )
    f.add_argument(
        "--press-speed",
        type=float,
        metavar="M/S",
        help="fig9, fig10: the quasi-static press's plate speed (default 1 m/s; 0.2 is "
        "rate-converged, docs/validation.md); the impacts keep 5 m/s",
    )
    f.add_argument(
        "--viscosities",
        metavar="F,F",
        help="tissue-rate-check: the viscosities as factors of mu0 (default 1,10); each is "
        "pressed at the press speed (--set plates.speed=..., default 1 m/s) and --slow-by "
        "times slower, in folders named FACTORmu0_SPEEDms",
    )
    f.add_argument(
        "--slow-by",
        type=float,
        metavar="K",
        help="tissue-rate-check: the slower press's speed is the press speed over K (default 5: "
        "0.2 m/s from 1, the rate-converged speed)",
    )
    f.set_defaults(func=_cmd_figure)
    v = sub.add_parser("validate", help="run what docs/validation.md reports; write its tables")
    v.add_argument("--out", default="runs/validate", help="folder to write")
    v.add_argument(
        "--only",
        help="comma-separated sections (default: all but 'tissue' and 'failure', which take hours)",
    )
    v.add_argument("--docs", help="also replace the generated tables in this Markdown file")
    v.add_argument(
        "--store",
        help="tissue, failure: keep their runs content-addressed in this folder, shared "
        "between the two; a 'turgor paper --out P' folder's P/runs makes the runs they "
        "share with the paper read back",
    )
    v.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key in every run of every section (repeatable), e.g. "
        "engine.integrator=one-pass, or engine.perturbation=1e-14 with seed=1 for the "
        "run-to-run spread; not with --docs",
    )
    v.set_defaults(func=_cmd_validate)
    b = sub.add_parser("bench", help="particle-steps per second of the engine")
    b.add_argument(
        "--case",
        choices=["fluid", "fluid3d", "sphere", "cells", "impact", "scale", "all"],
        default="all",
        help="all: fluid, cells and impact; scale: the dense tissue at 6 x 10, 12 x 20 and "
        "24 x 40 cells, each in its own process",
    )
    b.add_argument("--turgid", help="impact case: the turgid tissue to start from (default: cache)")
    b.add_argument("--steps", type=int, default=200, help="timed steps per repeat")
    b.add_argument("--stages", action="store_true", help="also time each stage")
    b.add_argument(
        "--integrator",
        choices=["two-pass", "one-pass"],
        default="two-pass",
        help="step with this scheme (engine.integrator, docs/model.md 8) from the same start",
    )
    b.add_argument(
        "--json", action="store_true", help="print one JSON object (docs/performance.md)"
    )
    b.set_defaults(func=_cmd_bench)
    pp = sub.add_parser("paper", help="run every figure of the paper (or those named); report")
    pp.add_argument("figures", nargs="*", metavar="FIGURE", help="e.g. fig6 fig9 (default: all)")
    pp.add_argument("--out", default="runs/paper", help="folder for the report, sets and runs")
    pp.add_argument("--quick", action="store_true", help="a reduced problem, in minutes")
    pp.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="tissue runs side by side in this many one-thread processes (default 1: one "
        "run at a time on every core)",
    )
    pp.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key in every run of the tissue sets, e.g. inflation.turgor=1.2e5 "
        "(repeatable; the single-cell sets run as they are)",
    )
    pp.add_argument(
        "--press-speed",
        type=float,
        metavar="M/S",
        help="the quasi-static presses of the rupture sets (Fig 9, 10) at this plate speed "
        "(default 1 m/s; 0.2 is rate-converged); their impacts keep 5 m/s",
    )
    pp.set_defaults(func=_cmd_paper)
    w = sub.add_parser("sweep", help="run a parameter sweep (TOML file) on dask")
    w.add_argument("file", help="sweep file: base scenario, [set], [grid] or [[cases]]")
    w.add_argument("--out", required=True, help="folder for the runs and results.csv")
    w.add_argument("--scheduler", metavar="ADDRESS", help="a running dask scheduler (tcp://...)")
    w.add_argument(
        "--workers", type=int, help="local cluster: worker processes (default cores // threads)"
    )
    w.add_argument(
        "--threads-per-run", type=int, default=1, help="compute threads of each run (default 1)"
    )
    w.set_defaults(func=_cmd_sweep)
    args = ap.parse_args(argv)
    if getattr(args, "command", None) == "figure" and args.out is None:
        args.out = f"runs/{args.name}"
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
