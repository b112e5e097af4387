"""Fig 2a: force-extension of a strip of cell wall in uniaxial stretch (beta = 0) for
several yield parameters A, B, simulated with the engine and against eq (15).

The strip is a chain of wall bonds; its two end particles are made 1e9 times heavier
and given opposite velocities, so they pull at a constant rate (their speed changes by
under 0.3 %, far below the chain's wave speed, ~380 m/s); the bond damping is set to a
damping ratio of 1 so the strip stays in equilibrium. The force is the tension of the
end bond, the stretch the strip's length over its rest length."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..build import build_wall_strip
from ..config import scenario_from_dict
from ..engine import Engine
from ..observe import bond_stretch_tension
from ..output.files import write_csv
from ..physics.wall import wall_tension
from ..viz import plt
from .common import write_results

CASES = [(15.0, 0.0), (15.0, 0.5), (15.0, 0.9), (5.0, 0.9), (40.0, 0.9)]


def stretch_curve(
    a: float, b: float, n_bonds: int = 20, lam_max: float = 1.5, speed: float = 2.0
) -> dict[str, np.ndarray]:
    sc = scenario_from_dict({"wall": {"A": a, "B": b, "beta": 0.0, "damping_ratio": 1.0}})
    model, state = build_wall_strip(sc, n_bonds, 4e-6)
    state.mass[[0, -1]] *= 1e9
    x = state.pos[:, 0]
    # homogeneous initial stretching velocity: no wave is launched
    state.vel[:, 0] = speed * (x - x.mean()) / (x[-1] - x[0])
    eng = Engine(model, state)
    length0 = x[-1] - x[0]
    rec = {"stretch": [], "force": [], "mean_bond_stretch": []}
    chunk = max(1, round(0.005 * length0 / (speed * eng.dt)))
    for _ in range(round(2 * (lam_max - 1) / 0.005)):
        eng.run(chunk)
        p = eng.state.pos
        lam = (p[-1, 0] - p[0, 0]) / length0
        lam_b, ten = bond_stretch_tension(p, model.topology, model.params)
        rec["stretch"].append(lam)
        rec["force"].append(ten[0])
        rec["mean_bond_stretch"].append(lam_b[:-1].mean())
        if lam >= lam_max:
            break
    else:
        raise RuntimeError(f"strip did not reach stretch {lam_max} (now {lam:.3f})")
    out = {k: np.array(v) for k, v in rec.items()}
    p = model.params
    out["eq15"] = np.array([wall_tension(v, p.g, p.z0, p.t0, 0.0, a, b) for v in out["stretch"]])
    return out


def run(out: Path) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5.5, 4), dpi=150)
    results = {}
    rows = []
    for a, b in CASES:
        c = stretch_curve(a, b)
        err = np.abs(c["force"] - c["eq15"]).max() / np.abs(c["eq15"]).max()
        results[f"A={a:g},B={b:g}"] = {
            "max_rel_error_vs_eq15": float(err),
            "force_at_1.5_N": float(c["force"][-1]),
        }
        (line,) = ax.plot(c["stretch"], c["force"] * 1e3, label=f"A = {a:g}, B = {b:g}")
        ax.plot(c["stretch"], c["eq15"] * 1e3, "--", color=line.get_color(), lw=0.8)
        rows += [
            {"A": a, "B": b, "stretch": s, "force_N": f, "eq15_N": e}
            for s, f, e in zip(c["stretch"], c["force"], c["eq15"], strict=True)
        ]
    ax.set_xlabel("stretch l/l0")
    ax.set_ylabel("tension (mN)")
    ax.set_title("Fig 2a: wall strip in uniaxial stretch (beta = 0); dashed: eq (15)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig2a.png")
    plt.close(fig)
    write_csv(out / "fig2a.csv", rows)
    write_results(out, results)
    return results
