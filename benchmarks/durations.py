"""How long each built-in scenario and the short figure sets take on this machine: the
wall time of each command, one at a time, printed as the Markdown rows of the table in
docs/performance.md ("How long what takes"), whose figures `turgor figure list` and
`turgor scenarios` quote (turgor/durations.py).

    python benchmarks/durations.py [NAME ...]     # default: every built-in scenario but
                                                  # the 16-minute converged press, and
                                                  # fig2a, fig2b, fig7, rate-check

Run it on an idle machine: a second process on the 2 cores slows every run. The tissue
scenarios that press start from the turgid tissue in the cache, as a user's do after
the first run (`tissue-inflate`, run first, inflates it: what a first run costs).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCENARIOS = [
    "cell-inflate",
    "circle-inflate",
    "cell-compress",
    "cell-impact",
    "cavity-re1",
    "cavity-re100",
    "tissue-inflate",
    "tissue-image-inflate",
    "tissue-impact",
    "tissue-impact-rupture",
    "tissue-impact-debond",
    "tissue-compress",
    "tissue-compress-rupture",
]
FIGURES = ["fig2a", "fig2b", "fig7", "rate-check"]


def timed(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(names: list[str]) -> None:
    turgor = str(Path(sys.executable).with_name("turgor"))
    with tempfile.TemporaryDirectory() as tmp:
        for name in names or [*SCENARIOS, *FIGURES]:
            out = str(Path(tmp) / name)
            if name in FIGURES:
                sec = timed([turgor, "figure", name, "--out", out])
                kind = "figure set"
            else:
                sec = timed([turgor, "run", name, "--out", out])
                kind = "scenario"
            print(f"| `{name}` | {kind} | {sec:.0f} s |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
