"""What a parallel region costs the step: an upper bound on fusing the step's loops.

    python benchmarks/regions.py [--particles 35040] [--calls 2000] [--rounds 5]
                                 [--turgid FILE]

A step of the two-pass scheme enters six parallel loops (docs/performance.md, "Parallel
regions per step"); fusing some would save their entry and barrier, nothing of their
work. This times that cost alone: a ``prange`` loop over ``--particles`` items that
does one store per item (the least work a region of the step does per particle),
against the same loop run serially, on the threading layer and thread count turgor
sets (``engine/threads.py``). The difference per call, times the regions a fusion
would remove, bounds what fusing can buy; printed beside the step's own time from
``turgor bench --case impact`` (measured in the same process).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

from turgor.bench import make_case


@njit(parallel=True, cache=True)
def touch_parallel(a):
    for i in prange(a.shape[0]):
        a[i] = i


@njit(cache=True)
def touch_serial(a):
    for i in range(a.shape[0]):
        a[i] = i


def per_call(fn, a: np.ndarray, calls: int) -> float:
    fn(a)
    t0 = time.perf_counter()
    for _ in range(calls):
        fn(a)
    return (time.perf_counter() - t0) / calls


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=35040)
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--turgid", type=Path, help="the impact's turgid tissue (default: the cache)")
    a = ap.parse_args()
    eng = make_case("impact", turgid=a.turgid)  # sets the threading layer turgor uses
    threads = eng.threads
    eng.run(20)
    arr = np.zeros(a.particles)
    par, ser, step = [], [], []
    for _ in range(a.rounds):
        numba.set_num_threads(threads)
        par.append(per_call(touch_parallel, arr, a.calls))
        ser.append(per_call(touch_serial, arr, a.calls))
        eng.wall_time, eng.steps_run = 0.0, 0
        eng.run(200)
        step.append(eng.wall_time / eng.steps_run)
    p, s, st = (float(np.median(x)) for x in (par, ser, step))
    print(
        f"{threads} threads, {a.particles} items: parallel loop {p * 1e6:.1f} us a call, "
        f"serial {s * 1e6:.1f} us; the impact step {st * 1e3:.2f} ms; six regions' entry "
        f"and barrier at most {6 * p / st * 100:.1f} % of the step"
    )


if __name__ == "__main__":
    main()
