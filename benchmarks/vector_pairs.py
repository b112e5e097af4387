"""Can the pair loop vectorise? The SPH pressure-force sum three ways, one thread each.

    python benchmarks/vector_pairs.py [--side 190] [--rounds 7] [--bin 1]

The bench's fluid block (``--side`` squared particles on a 4.5 um lattice, jittered by
0.1 spacing, s = 5 um, support 2 s) and the momentum sum of eq (3)'s pressure term,
``f_i = -sum_j m (P_i/rho_i^2 + P_j/rho_j^2) dW/dr (x_i - x_j)/r``, computed

* ``half list``: the engine's layout, a Verlet list of each pair once (j > i), both
  ends accumulated, the neighbours' data gathered through the index (scalar code);
* ``full list``: each particle's full neighbour list, only its own end accumulated
  (twice the pair work, no scatter);
* ``bins``: the particles sorted by bin of side ``--bin`` times ``s`` (row-major, so
  the bins of a row within the support are one contiguous run of particles), each
  particle's rows scanned as contiguous ranges with a branch-free kernel, compiled with
  ``fastmath`` (the reduction may be reordered) and NumPy's error model (no
  zero-division check, whose branch keeps LLVM from vectorising any loop that divides):
  the lever of docs/performance.md, a loop the compiler can vectorise, no index.

Alternated in one process (``--rounds`` rounds, median), all three agree to round-off
(checked). Prints each variant's pair evaluations and time per particle, whether its
machine code takes packed square roots (vectorised), and the speed against ``half
list``. The kernels are compiled afresh (no cache), so their code can be inspected.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from numba import njit

NORM = 15.0 / (7.0 * math.pi)


@njit(inline="always")
def dwdr(r, s):
    """The cubic spline's dW/dr (eq 2), 1/m^3, branch-free: the inner loop stays straight."""
    q = r / s
    t = max(2.0 - q, 0.0)
    a = max(1.0 - q, 0.0)
    return NORM / (s * s * s) * (-0.5 * t * t + 2.0 * a * a)


@njit
def verlet_half(x, y, s, start_bin, order, nbx, nby, cut):
    """CSR list of the pairs (i, j > i) closer than ``cut`` (m), from the bins."""
    n = x.shape[0]
    cnt = np.zeros(n + 1, np.int64)
    idx = np.empty(n * 40, np.int64)
    k = 0
    c2 = cut * cut
    for i in range(n):
        bx = min(int(x[i] / s), nbx - 1)
        by = min(int(y[i] / s), nby - 1)
        cnt[i] = k
        for yy in range(max(by - 2, 0), min(by + 3, nby)):
            for xx in range(max(bx - 2, 0), min(bx + 3, nbx)):
                b = yy * nbx + xx
                for m in range(start_bin[b], start_bin[b + 1]):
                    j = order[m]
                    if j > i:
                        dx, dy = x[i] - x[j], y[i] - y[j]
                        if dx * dx + dy * dy < c2:
                            idx[k] = j
                            k += 1
    cnt[n] = k
    return cnt, idx[:k].copy()


@njit(inline="always")
def pair_force(x, y, pr, m, s, i, j):
    """The pair (i, j)'s term of the pressure sum on ``i`` (the module's formula)."""
    dx, dy = x[i] - x[j], y[i] - y[j]
    r = math.sqrt(dx * dx + dy * dy)
    c = -m * (pr[i] + pr[j]) * dwdr(r, s) / r
    return c * dx, c * dy


@njit
def force_half(x, y, pr, m, s, cnt, idx, fx, fy):
    fx[:] = 0.0
    fy[:] = 0.0
    for i in range(x.shape[0]):
        ax, ay = 0.0, 0.0
        for k in range(cnt[i], cnt[i + 1]):
            j = idx[k]
            gx, gy = pair_force(x, y, pr, m, s, i, j)
            ax += gx
            ay += gy
            fx[j] -= gx
            fy[j] -= gy
        fx[i] += ax
        fy[i] += ay


@njit
def full_from_half(n, cnt, idx):
    deg = np.zeros(n, np.int64)
    for i in range(n):
        deg[i] += cnt[i + 1] - cnt[i]
        for k in range(cnt[i], cnt[i + 1]):
            deg[idx[k]] += 1
    start = np.zeros(n + 1, np.int64)
    start[1:] = np.cumsum(deg)
    fill = start[:-1].copy()
    out = np.empty(start[n], np.int64)
    for i in range(n):
        for k in range(cnt[i], cnt[i + 1]):
            j = idx[k]
            out[fill[i]] = j
            fill[i] += 1
            out[fill[j]] = i
            fill[j] += 1
    return start, out


@njit
def force_full(x, y, pr, m, s, start, idx, fx, fy):
    for i in range(x.shape[0]):
        ax, ay = 0.0, 0.0
        for k in range(start[i], start[i + 1]):
            gx, gy = pair_force(x, y, pr, m, s, i, idx[k])
            ax += gx
            ay += gy
        fx[i] = ax
        fy[i] = ay


@njit(fastmath=True, error_model="numpy")
def force_bins(x, y, pr, m, s, start_bin, nbx, nby, b, fx, fy):
    """``x, y, pr`` sorted by bin of side ``b`` (row-major), so the bins within the
    support of a row are one run."""
    tiny = 1e-30
    reach = int(math.ceil(2.0 * s / b))
    for i in range(x.shape[0]):
        bx = min(int(x[i] / b), nbx - 1)
        by = min(int(y[i] / b), nby - 1)
        xi, yi, pi = x[i], y[i], pr[i]
        ax, ay = 0.0, 0.0
        lo_x, hi_x = max(bx - reach, 0), min(bx + reach, nbx - 1)
        for yy in range(max(by - reach, 0), min(by + reach + 1, nby)):
            lo = start_bin[yy * nbx + lo_x]
            hi = start_bin[yy * nbx + hi_x + 1]
            for j in range(lo, hi):  # contiguous: no index, no branch
                dx, dy = xi - x[j], yi - y[j]
                r = math.sqrt(dx * dx + dy * dy + tiny)
                c = -m * (pi + pr[j]) * dwdr(r, s) / r
                ax += c * dx
                ay += c * dy
        fx[i] = ax
        fy[i] = ay


def lattice(side: int, spacing: float, dtype):
    rng = np.random.default_rng(1)
    g = (np.arange(side) + 0.5) * spacing
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    x = x + rng.uniform(-0.1, 0.1, x.size) * spacing
    y = y + rng.uniform(-0.1, 0.1, y.size) * spacing
    pr = rng.uniform(0.9, 1.1, x.size) * 1e5 / 1000.0**2  # P / rho^2, m^5/(kg s^2)
    return x.astype(dtype), y.astype(dtype), pr.astype(dtype)


def sort_by_bin(x, y, pr, s):
    nbx = int(x.max() / s) + 1
    nby = int(y.max() / s) + 1
    b = np.minimum((y / s).astype(np.int64), nby - 1) * nbx + np.minimum(
        (x / s).astype(np.int64), nbx - 1
    )
    order = np.argsort(b, kind="stable")
    start = np.zeros(nbx * nby + 1, np.int64)
    np.add.at(start, b + 1, 1)
    return order, np.cumsum(start), nbx, nby


def vectorised(fn) -> bool:
    """Whether the machine code of ``fn`` takes packed square roots (``sqrtpd``/``sqrtps``,
    the inner loop's one root done for several pairs at once): the pair loop vectorised."""
    asm = "".join(fn.inspect_asm().values())
    return "sqrtpd" in asm or "sqrtps" in asm


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--side", type=int, default=190)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--bin", type=float, default=1.0, help="the bins' side, in units of s")
    a = ap.parse_args()
    dt = np.dtype(np.float64)
    spacing, s, mass = 4.5e-6, 5e-6, 1000.0 * 4.5e-6**2
    x, y, pr = lattice(a.side, spacing, dt)
    bin_side = a.bin * s
    order, start_bin, nbx, nby = sort_by_bin(x, y, pr, bin_side)
    x, y, pr = x[order].copy(), y[order].copy(), pr[order].copy()  # everyone sorted alike
    o1, sb1, nbx1, nby1 = sort_by_bin(x, y, pr, s)
    cnt, idx = verlet_half(x, y, s, sb1, o1, nbx1, nby1, 2 * s)
    fstart, fidx = full_from_half(len(x), cnt, idx)
    n = len(x)
    m, sd = dt.type(mass), dt.type(s)
    out = {k: (np.zeros(n, dt), np.zeros(n, dt)) for k in ("half list", "full list", "bins")}
    runs = {
        "half list": lambda f: force_half(x, y, pr, m, sd, cnt, idx, *f),
        "full list": lambda f: force_full(x, y, pr, m, sd, fstart, fidx, *f),
        "bins": lambda f: force_bins(x, y, pr, m, sd, start_bin, nbx, nby, dt.type(bin_side), *f),
    }
    for k, fn in runs.items():
        fn(out[k])
    ref = out["half list"][0]
    scale = np.abs(ref).max()
    for k in ("full list", "bins"):
        err = np.abs(out[k][0] - ref).max() / scale
        assert err < 1e-9, (k, err)
    times: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(a.rounds):
        for k, fn in runs.items():
            t0 = time.perf_counter()
            fn(out[k])
            times[k].append(time.perf_counter() - t0)
    reach = math.ceil(2.0 / a.bin)
    scanned = sum(  # an interior particle's contiguous runs, one per row of bins
        start_bin[yy * nbx + nbx // 2 + reach + 1] - start_bin[yy * nbx + nbx // 2 - reach]
        for yy in range(nby // 2 - reach, nby // 2 + reach + 1)
    )
    evals = {"half list": len(idx) / n, "full list": 2 * len(idx) / n, "bins": scanned}
    base = float(np.median(times["half list"]))
    print(f"{n} particles, float64, bins of {a.bin:g} s, one thread, {a.rounds} rounds (median)")
    for k, fn in zip(runs, (force_half, force_full, force_bins), strict=True):
        t = float(np.median(times[k]))
        print(
            f"{k:10s} {t * 1e3:7.2f} ms  {t / n * 1e9:6.1f} ns/particle  "
            f"{evals[k]:5.1f} pair evaluations/particle  vector IR: {vectorised(fn)}  "
            f"speed {base / t:.2f}x half list  (rounds {min(times[k]) * 1e3:.2f}-"
            f"{max(times[k]) * 1e3:.2f} ms)"
        )


if __name__ == "__main__":
    main()
