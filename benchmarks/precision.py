"""What single-precision pair terms buy: the per-entry scratch in float32, alternated.

    python benchmarks/precision.py [--case fluid|impact] [--turgid FILE] [--rounds 5]
                                   [--steps 200]

The pair pass writes, for every entry of the list, ``grad_i W_ij`` (2 numbers), the
pair force (2) and, one-pass, ``v_ij . grad_i W_ij`` (1); the continuity pass and the
sum over each particle read them back. At 35,000 particles that is about 0.7 million
entries, 22 MB in float64, near this machine's 32 MB of L3. "float32" stores these in
single precision (the pair arithmetic, the positions and every sum stay float64), the
prototype of docs/performance.md's single-precision lever. Three engines from the same
start are stepped in turn, ``--steps`` each, ``--rounds`` times: "float64" (as shipped),
"float32", and "float64, perturbed" (the fluid moved by up to 1e-14 m,
``engine.perturbation``), whose distance from "float64" is the chaotic flow's own
divergence: float32's distance from "float64" is judged against it. Printed: each
engine's particle-steps/s per round, the medians' ratio, and the largest particle
distance from "float64" after every round.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from turgor.bench import make_case
from turgor.build import perturb_fluid
from turgor.engine import Engine
from turgor.model import FLUID


def use_float32_scratch(eng: Engine) -> None:
    """Store ``eng``'s per-entry pair terms in float32 from now on (every rebuild)."""
    eng.pair_dtype = np.float32
    eng.rebuild()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", choices=["fluid", "impact"], default="impact")
    ap.add_argument("--turgid", type=Path, help="the impact's turgid tissue (default: the cache)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=200)
    a = ap.parse_args()
    engines = {
        name: make_case(a.case, turgid=a.turgid) for name in ("float64", "float32", "perturbed")
    }
    use_float32_scratch(engines["float32"])
    p = engines["perturbed"]
    perturb_fluid(p.state.pos, p.model.topology.particle_kind == FLUID, 1e-14, 1)
    p.rebuild()
    rates: dict[str, list[float]] = {k: [] for k in engines}
    n = len(engines["float64"].state.pos)
    for eng in engines.values():
        eng.run(20)  # compile and warm up
    for k in range(a.rounds):
        for name, eng in engines.items():
            eng.wall_time, eng.steps_run = 0.0, 0
            eng.run(a.steps)
            rates[name].append(eng.particle_steps_per_s)
        ref = engines["float64"].state.pos
        dist = {
            name: float(np.hypot(*(engines[name].state.pos - ref).T).max())
            for name in ("float32", "perturbed")
        }
        print(
            f"round {k}: "
            + ", ".join(f"{name} {rates[name][-1]:.3g}" for name in engines)
            + f" particle-steps/s; largest distance from float64: float32 {dist['float32']:.2e}"
            f" m, perturbed {dist['perturbed']:.2e} m",
            flush=True,
        )
    med = {k: float(np.median(v)) for k, v in rates.items()}
    print(
        f"{a.case}, N = {n}: float32 / float64 = {med['float32'] / med['float64']:.3f} "
        f"(medians {med['float32']:.3g} / {med['float64']:.3g}); perturbed / float64 = "
        f"{med['perturbed'] / med['float64']:.3f}"
    )


if __name__ == "__main__":
    main()
