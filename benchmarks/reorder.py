"""What particle order is worth: the whole step on the same system with its particles in
three orders, alternated in one process.

    python benchmarks/reorder.py [--case impact|fluid|cells] [--turgid FILE] [--rounds 6]
    python benchmarks/reorder.py --scale 24 40 --rounds 3 --steps 100

Orders: "built" (as the builders lay them out: cell after cell, each cell's wall ring then
its fluid lattice row by row), "binned" (sorted by the neighbour search's bins, row-major
over bins of side 2s, as an atom sort at each rebuild would keep them), "cell-binned"
(cell after cell, each sorted by bin) and "shuffled" (a random permutation: what order
costs when it is lost). The permutation is applied to
every per-particle array of the state and the model, and the topology's particle
indices are remapped, so the three engines step the same physical system; after the
rounds their trajectories are compared (the same to round-off: only the summation order
differs). Prints particle-steps/s per order and round, medians and the ratios.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from turgor.bench import make_case, scale_engine
from turgor.engine import Engine
from turgor.model import Model


def permute(eng: Engine, perm: np.ndarray) -> Engine:
    """A new engine on ``eng``'s system with particle ``perm[k]`` at index ``k``."""
    inv = np.empty_like(perm)
    inv[perm] = np.arange(len(perm))

    def remap(idx: np.ndarray) -> np.ndarray:
        out = np.where(idx >= 0, inv[np.maximum(idx, 0)], -1)
        return out.astype(idx.dtype)

    t = eng.model.topology
    topo = t._replace(
        particle_kind=t.particle_kind[perm],
        particle_cell=t.particle_cell[perm],
        ring_prev=remap(t.ring_prev[perm]),
        ring_next=remap(t.ring_next[perm]),
        bond_prev=t.bond_prev[perm],
        bond_next=t.bond_next[perm],
        bond_a=remap(t.bond_a),
        bond_b=remap(t.bond_b),
        lamella_a=remap(t.lamella_a),
        lamella_b=remap(t.lamella_b),
        particle_lamella=t.particle_lamella[perm],
    )
    model = Model(eng.model.params, topo, eng.model.fluid_mass, eng.model.wall_mass)
    s = eng.state
    per_particle = {"pos", "vel", "rho_star", "mass", "sap_osmotic", "sap_drained"}
    state = dataclasses.replace(
        s,
        **{
            k: (getattr(s, k)[perm] if k in per_particle else getattr(s, k)).copy()
            for k in Engine.STATE_ARRAYS
        },
    )
    new = Engine(model, state, dt=eng.dt, skin=eng.skin, threads=eng.threads)
    new.failure_ref = eng.failure_ref
    return new


def bin_key(eng: Engine) -> np.ndarray:
    """Each particle's bin (side 2s + skin, row-major over the system)."""
    pos = eng.state.pos
    side = eng.cut_ff + eng.skin
    ij = np.floor((pos - pos.min(axis=0)) / side).astype(np.int64)
    return ij[:, 1] * (ij[:, 0].max() + 1) + ij[:, 0]


def binned_order(eng: Engine) -> np.ndarray:
    """Particle indices sorted by bin, then by index within a bin."""
    return np.argsort(bin_key(eng), kind="stable")


def cell_binned_order(eng: Engine) -> np.ndarray:
    """Cell after cell as built, each cell's particles sorted by bin (a sorter that keeps
    the cells contiguous)."""
    return np.lexsort((bin_key(eng), eng.model.topology.particle_cell))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="impact", choices=["impact", "fluid", "cells"])
    ap.add_argument("--turgid", type=Path)
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument(
        "--scale", nargs=2, type=int, metavar=("ROWS", "COLUMNS"),
        help="instead of --case: the scale bench's tissue of this size (turgor.bench)",
    )  # fmt: skip
    a = ap.parse_args()
    base = scale_engine(*a.scale) if a.scale else make_case(a.case, turgid=a.turgid)
    base.run(20)
    rng = np.random.default_rng(0)
    orders = {
        "built": np.arange(base.model.n_particles),
        "binned": binned_order(base),
        "cell-binned": cell_binned_order(base),
        "shuffled": rng.permutation(base.model.n_particles),
    }
    engines = {k: permute(base, p) for k, p in orders.items()}
    rates: dict[str, list[float]] = {k: [] for k in engines}
    for r in range(a.rounds):
        for k, e in engines.items():
            e.wall_time, e.steps_run = 0.0, 0
            t0 = time.perf_counter()
            e.run(a.steps)
            rates[k].append(e.particle_steps_per_s)
            print(f"round {r} {k:8s} {rates[k][-1]:.3g} ({time.perf_counter() - t0:.2f} s)")
    ref = engines["built"]
    for k, e in engines.items():
        pos = np.empty_like(e.state.pos)
        pos[orders[k]] = e.state.pos  # back to the built order
        dev = np.abs(pos - ref.state.pos).max()
        med = float(np.median(rates[k]))
        ratio = med / float(np.median(rates["built"]))
        print(f"{k:8s} median {med:.3g} particle-steps/s, {ratio:.3f}x built; "
              f"max position difference from built {dev:.2e} m")  # fmt: skip


if __name__ == "__main__":
    main()
