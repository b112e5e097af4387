"""How long each built-in scenario and figure set takes on the 2-core development machine,
as `turgor scenarios` and `turgor figure list` quote it. docs/performance.md ("How long
what takes") has the same table with how each figure was measured; a test holds the two
together. Measure again with ``python benchmarks/durations.py`` on an idle machine.
"""

from __future__ import annotations

MACHINE = "the 2-core AMD EPYC VM, idle, one command at a time"

# wall time of `turgor run NAME` (2026-12-24): single cells and the presses from a turgid
# state in the cache (the first press of a cell or tissue inflates it first: add
# circle-inflate's or tissue-inflate's time), the inflations from nothing
SCENARIOS: dict[str, str] = {
    "cell-inflate": "3 s",
    "circle-inflate": "3 s",
    "cell-compress": "9 s",
    "cell-impact": "4 s",
    "cavity-re1": "29 s",
    "cavity-re100": "23 s",
    "tissue-inflate": "3.3 min",
    "tissue-image-inflate": "1.7 min",
    "tissue-impact": "38 s",
    "tissue-impact-rupture": "70 s",
    "tissue-impact-debond": "38 s",
    "tissue-compress": "2.3 min",
    "tissue-compress-rupture": "5.3 min",
    "tissue-compress-converged": "16 min",
    "sphere-inflate": "4.6 min",
    "sphere-compress": "28 min",
    "sphere-impact": "33 min",
    "sphere-burst": "25 min",
}

# wall time of `turgor figure NAME` into an empty folder: measured 2026-12-24 for the
# single-cell sets; for the tissue sets the span of the set in `turgor paper --jobs 2` of
# 2026-12-24 (two one-thread runs at a time beside the other sets: docs/paper/README.md),
# and for the bruise sets their sweeps on two workers (docs/validation.md)
FIGURES: dict[str, str] = {
    "fig2a": "2 s",
    "fig2b": "26 s",
    "fig7": "4 s",
    "fig2b-3d": "7 min",
    "sphere-contact": "34 min",
    "sphere-pressure": "13 min",
    "sphere-wall-particles": "48 min",
    "sphere-wall-integral": "57 min",
    "sphere-drain": "10 min",
    "rate-check": "50 s",
    "fig3-4": "5.5 min",
    "fig5b": "16 min",
    "fig6": "19 min",
    "tissue-rate-check": "59 min",
    "fig9": "28 min",
    "fig10": "33 min",
    "fig12": "34 min",
    "rupture-sensitivity": "36 min",
    "rupture-causes": "4.6 min",
    "rupture-chain": "48 s",
    "cut-test": "2 h",
    "bruise-susceptibility": "3.6 h",
    "bruise-temperature": "21-50 min",
}
