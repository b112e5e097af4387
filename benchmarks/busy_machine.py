"""Threads on a busy machine: wall time of the same work for each threading layer, thread
count and competing load (busy-loop processes, one per core), each in a fresh process.

    python benchmarks/busy_machine.py [--cases cell,tissue] [--loads 0,2]

Prints a Markdown table: case, N, layer, threads, load, seconds, slowdown against the
same case's best idle time. Layer "default" and threads 0 are what turgor chooses by
itself (engine/threads.py). The busy loops are started by this script, bounded in time,
and stopped before it exits.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import subprocess
import sys
import time

CHILD = r"""
import json, sys, time
case, threads, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
import ctypes, os
if os.environ.get("NUMBA_THREADING_LAYER") == "tbb":
    ctypes.CDLL(os.path.join(sys.prefix, "lib", "libtbb.so.12"), mode=ctypes.RTLD_GLOBAL)
import numba
from turgor.bench import make_case
eng = make_case(case, threads=threads)
eng.run(20)
t0 = time.perf_counter()
eng.run(steps)
dt = time.perf_counter() - t0
print(json.dumps({"seconds": dt, "n": eng.model.n_particles, "layer": numba.threading_layer(),
                  "threads": eng.threads}))
"""

STEPS = {"cell": 4000, "tissue": 150}


def _busy(until: float) -> None:
    x = 0
    while time.time() < until:
        x += 1


def run_one(case: str, layer: str, threads: int, load: int, env_extra: dict) -> dict:
    env = {**os.environ, **env_extra}
    env.pop("NUMBA_THREADING_LAYER", None)
    if layer != "default":  # default: the package's own choice (engine/threads.py)
        env["NUMBA_THREADING_LAYER"] = layer
    procs = [mp.Process(target=_busy, args=(time.time() + 300,)) for _ in range(load)]
    for p in procs:
        p.start()
    try:
        out = subprocess.run(
            [sys.executable, "-c", CHILD, case, str(threads), str(STEPS[case])],
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
    finally:
        for p in procs:
            p.terminate()
            p.join()
    if out.returncode != 0:
        return {"error": out.stderr.strip().splitlines()[-1]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="cell,tissue")
    ap.add_argument("--loads", default="0,2")
    ap.add_argument("--layers", default="default,omp,omp-passive,workqueue,tbb")
    ap.add_argument("--threads", default="0,1,2", help="0: the package's choice by size")
    args = ap.parse_args()
    rows = []
    for case in args.cases.split(","):
        for load in map(int, args.loads.split(",")):
            for layer in args.layers.split(","):
                for th in map(int, args.threads.split(",")):
                    extra = {"OMP_WAIT_POLICY": "PASSIVE"} if layer == "omp-passive" else {}
                    r = run_one(case, layer.split("-")[0], th, load, extra)
                    r.update(case=case, config=layer, threads_asked=th, load=load)
                    rows.append(r)
                    print(json.dumps(r), file=sys.stderr, flush=True)
    print(
        "| case | N | layer asked (used) | threads asked = used | competing busy loops | s "
        "| vs best idle |"
    )
    print("|---|---|---|---|---|---|---|")
    for case in args.cases.split(","):
        idle = [
            r["seconds"] for r in rows if r["case"] == case and r["load"] == 0 and "seconds" in r
        ]
        best = min(idle) if idle else float("nan")
        for r in rows:
            if r["case"] != case:
                continue
            s = r.get("seconds", float("nan"))
            print(
                f"| {case} | {r.get('n', '')} | {r['config']} ({r.get('layer', '?')}) | "
                f"{r['threads_asked'] or 'auto'} = {r.get('threads', '?')} | "
                f"{r['load']} | {s:.3f} | {s / best:.2f}x |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
