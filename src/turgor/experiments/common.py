"""Shared pieces of the single-cell experiments."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..config import Scenario, apply_overrides, scenario_from_dict
from ..construct import build
from ..engine import Engine
from ..model import WALL
from ..output.files import write_csv, write_json
from ..protocols import Inflate, Press

CIRCLE = {"shape": "circle", "size": 112.8e-6}  # same area as the paper's 100 um square


def circle_scenario(sets: Sequence[str] = (), **sections) -> Scenario:
    """The circular single cell with some sections overridden (nested dicts), then the
    ``section.key=value`` overrides ``sets`` (``turgor validate --set``)."""
    raw = {"cell": dict(CIRCLE)}
    for k, v in sections.items():
        raw.setdefault(k, {}).update(v) if isinstance(v, dict) else raw.__setitem__(k, v)
    return scenario_from_dict(apply_overrides(raw, list(sets)))


def inflated(sc: Scenario) -> Engine:
    """A fresh engine on the scenario's cell, inflated to turgor (physical L_p after)."""
    model, state = build(sc)
    eng = Engine(model, state, skin=sc.engine.skin, threads=sc.engine.threads)
    res = Inflate(sc.inflation, sc.fluid.conductivity, sc.engine.output_interval).run(eng)
    if res.status != "converged":
        raise RuntimeError(f"inflation did not converge within {sc.inflation.max_time} s")
    return eng


def fork(eng: Engine, sc: Scenario) -> Engine:
    """A new engine from a copy of ``eng``'s turgid state, with ``sc``'s model: its
    dissipation (viscosity, damping) and its wall's masses (a 3D cell's
    ``cell.node_mass_factor``: the static turgid state does not depend on them), the sap
    keeping the masses osmosis gave it."""
    model, fresh = build(sc)
    model = model.with_params(lp=sc.fluid.conductivity)
    state = eng.state.copy()
    wall = model.topology.particle_kind == WALL
    state.mass[wall] = fresh.mass[wall]
    return Engine(model, state, skin=sc.engine.skin, threads=sc.engine.threads)


def press_curve(eng: Engine, sc: Scenario, on_record=None) -> dict[str, np.ndarray]:
    """Press ``eng`` with ``sc.plates``; arrays of strain, force_top, force_bottom, ...
    ``on_record(rec, eng)`` is called after each record."""
    res = Press(sc.plates, sc.failure).run(eng, on_record and (lambda rec: on_record(rec, eng)))
    keys = res.records[0].keys()
    out = {k: np.array([r[k] for r in res.records]) for k in keys}
    out["gap0"] = np.array(res.gap0)
    return out


def write_results(folder: Path, results: dict) -> None:
    write_json(folder / "results.json", results)


def write_curves(path: Path, curves: dict[str, dict[str, np.ndarray]], keys: list[str]) -> None:
    """Long-format CSV: one row per (curve, record); labels are quoted where needed."""
    rows = [
        {"curve": name, **{k: float(v) for k, v in zip(keys, vals, strict=True)}}
        for name, c in curves.items()
        for vals in zip(*(c[k] for k in keys), strict=True)
    ]
    write_csv(path, rows)
