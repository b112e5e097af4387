"""What glibc's allocator settings cost the step at scale: fresh processes, alternated.

    python benchmarks/allocator.py [--scale 24 40] [--rounds 3] [--steps 100]

Each neighbour-list rebuild allocates the list and its per-entry scratch afresh (about
300 MB at 24 x 40 cells). Above glibc's mmap threshold (128 kB, rising with use to at
most 32 MB) each such block is mapped anew and its pages faulted in and zeroed by the
kernel at first touch. "default" runs with glibc's own settings
(``TURGOR_ALLOCATOR=default``), "raised" with turgor's (``engine/memory.py``: mmap and
trim thresholds 1 GiB, top pad 256 MiB). Each run is the scale bench's point
(``turgor.bench.scale_point``) in a fresh interpreter, the two alternated; printed per
run: particle-steps/s, neighbour-list build, peak memory, minor page faults and system
CPU seconds of the whole process.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

CHILD = """
import json, resource, sys
from turgor.bench import scale_point
r = scale_point(int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]))
ru = resource.getrusage(resource.RUSAGE_SELF)
r |= {"minor_faults": ru.ru_minflt, "system_s": ru.ru_stime, "user_s": ru.ru_utime}
print(json.dumps(r))
"""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scale", nargs=2, type=int, default=(24, 40), metavar=("ROWS", "COLUMNS"))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=100)
    a = ap.parse_args()
    rates: dict[str, list[float]] = {"default": [], "raised": []}
    for k in range(a.rounds):
        for name in rates:
            env = dict(os.environ)
            env.pop("TURGOR_ALLOCATOR", None)
            if name == "default":
                env["TURGOR_ALLOCATOR"] = "default"
            args = [sys.executable, "-c", CHILD, *map(str, a.scale), str(a.steps)]
            out = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            rates[name].append(r["particle_steps_per_s"])
            print(
                f"round {k} {name:8s} {r['particle_steps_per_s']:.3g} particle-steps/s "
                f"({r['min']:.3g}-{r['max']:.3g}), list build {r['neighbour_build_s'] * 1e3:.0f}"
                f" ms, peak {r['peak_rss_bytes'] / 2**20:.0f} MiB, {r['minor_faults']:,} minor "
                f"faults, {r['system_s']:.1f} s system / {r['user_s']:.1f} s user CPU",
                flush=True,
            )
    d, s = np.median(rates["default"]), np.median(rates["raised"])
    print(f"median default {d:.3g}, raised {s:.3g}: {s / d:.3f}x")


if __name__ == "__main__":
    main()
