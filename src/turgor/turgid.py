"""Turgid states: the state at the end of inflation, saved so later runs start from it.

A turgid file records the value of every scenario key that shapes the turgid state
(:func:`shaping_keys`); a run may start from it only if its own values of those keys
are the same, and a refusal names the keys that differ. Not shaping it: the plates,
the outputs, the protocol, the dissipation (fluid viscosity, wall damping: they do not
change the static equilibrium, so one inflation serves every viscosity, as in the
paper), the thread count and the Verlet skin (the results are bitwise the same for any
of them).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path

import numpy as np

from .config import ConfigError, Scenario, scenario_to_dict
from .provenance import cache_root, code_hash

SHAPING_SECTIONS = ("cell", "tissue", "wall", "fluid", "contact", "lamella", "inflation", "engine")
NOT_SHAPING = {
    "inflation.cache",
    "fluid.viscosity",
    "fluid.temperature",
    "fluid.viscosity_factor",
    "wall.damping",
    "wall.damping_ratio",
    "engine.threads",
    "engine.skin",
}
FORMAT = 2
# shaping keys added after files of this format were first written, with the value every
# file made before the key existed was made with (so such files stay usable)
ADDED_LATER = {
    "engine.integrator": "two-pass",
    "contact.midpoint_guard": False,
    "engine.perturbation": 0.0,
    "tissue.layout": "brick",
    "tissue.size_cv": 0.25,
    "tissue.lloyd_steps": 20,
    "tissue.image": "",
    "tissue.pixel_size": 1e-6,
    "tissue.border_cells": "drop",
    "cell.node_spacing": 4e-6,
    "cell.fluid_spacing": 4e-6,
    "cell.node_mass_factor": 1.0,
    "wall.density": 1500.0,
}


def shaping_keys(sc: Scenario) -> dict[str, object]:
    """``section.key -> value`` of every key that shapes the turgid state."""
    d = scenario_to_dict(sc)
    out: dict[str, object] = {"seed": sc.seed, "system": sc.system}
    for sec in SHAPING_SECTIONS:
        for k, v in d[sec].items():
            if f"{sec}.{k}" not in NOT_SHAPING:
                out[f"{sec}.{k}"] = list(v) if isinstance(v, tuple) else v
    if sc.tissue.image:  # the image's contents shape the tissue, not where it lies
        from .micrograph import image_digest

        out["tissue.image"] = image_digest(sc.tissue.image)
    return out


def cache_path(sc: Scenario) -> Path:
    """Where the cache keeps the turgid state of ``sc``: named by a hash of the keys that
    shape it and of the code (any change of the code inflates afresh). The folder is
    ``turgid/`` under the cache root (``$TURGOR_CACHE`` or the user cache folder)."""
    key = json.dumps({"keys": shaping_keys(sc), "code": code_hash()}, sort_keys=True)
    return cache_root() / "turgid" / f"{hashlib.sha256(key.encode()).hexdigest()[:20]}.npz"


def cache_entries() -> list[dict]:
    """The turgid tissues in the cache: ``path``, ``bytes``, ``modified`` (POSIX time),
    ``current`` (made by this code, so runs of this code can load it) and ``keys`` (the
    keys that shaped it; {} if the file cannot be read)."""
    folder = cache_root() / "turgid"
    out = []
    for path in sorted(folder.glob("*.npz")) if folder.is_dir() else []:
        try:
            with np.load(path) as f:
                keys = json.loads(str(f["shaped_by"]))
        except (OSError, ValueError, KeyError):
            keys = {}
        name = json.dumps({"keys": keys, "code": code_hash()}, sort_keys=True)
        current = hashlib.sha256(name.encode()).hexdigest()[:20] == path.stem
        st = path.stat()
        out.append(
            {
                "path": path,
                "bytes": st.st_size,
                "modified": st.st_mtime,
                "current": current,
                "keys": keys,
            }
        )
    return out


def store_in_cache(src: Path, sc: Scenario) -> Path | None:
    """Copy a freshly written turgid file into the cache (atomically); None if the cache
    cannot be written."""
    dst = cache_path(sc)
    try:
        dst.parent.mkdir(parents=True, exist_ok=True)
        tmp = dst.with_name(f"{dst.stem}.{os.getpid()}.tmp")
        shutil.copyfile(src, tmp)
        tmp.replace(dst)
    except OSError:
        return None
    return dst


def save_turgid(
    path: Path,
    eng,
    turgid_lengths: np.ndarray,
    sc: Scenario,
    lamella_f_eq=None,
    volumetric_modulus=None,
) -> None:
    """Save the turgid state, each wall bond's turgid length (m), each lamella bond's
    force at turgor ``F_eq`` (N) and each cell's volumetric modulus from the inflation
    (Pa, NaN where unmeasured), with the keys that shaped it."""
    s = eng.state
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez_compressed(
        tmp,
        format=FORMAT,
        pos=s.pos,
        vel=s.vel,
        rho_star=s.rho_star,
        mass=s.mass,
        bond_alive=s.bond_alive,
        lamella_alive=s.lamella_alive,
        sap_osmotic=s.sap_osmotic,
        sap_drained=s.sap_drained,
        tri_alive=s.tri_alive,
        turgid_lengths=turgid_lengths,
        lamella_f_eq=np.zeros(0) if lamella_f_eq is None else lamella_f_eq,
        volumetric_modulus=np.zeros(0) if volumetric_modulus is None else volumetric_modulus,
        cell_turgor=eng.work.turgor_mean,
        time=s.time,
        step=s.step,
        shaped_by=json.dumps(shaping_keys(sc), sort_keys=True),
    )
    tmp.replace(path)


def saved_modulus(path: Path) -> np.ndarray:
    """Each cell's volumetric modulus (Pa) as measured when the turgid file was made;
    empty for files made before it was stored (2026-12-21) or without an inflation."""
    with np.load(path, allow_pickle=False) as data:
        if "volumetric_modulus" not in data:
            return np.zeros(0)
        return np.asarray(data["volumetric_modulus"])


def recorded_keys(shaped_by: dict) -> dict:
    """A turgid file's ``shaped_by`` with the :data:`ADDED_LATER` keys it predates."""
    return {**ADDED_LATER, **shaped_by}


def keys_that_differ(shaped_by: dict, sc: Scenario) -> list[str]:
    """The shaping keys whose values in a turgid file's ``shaped_by`` are not ``sc``'s."""
    ours = json.loads(json.dumps(shaping_keys(sc)))  # tuples as lists, as in the file
    theirs = recorded_keys(shaped_by)
    return sorted(k for k in set(theirs) | set(ours) if theirs.get(k) != ours.get(k))


def load_turgid(path: Path, sc: Scenario, eng) -> np.ndarray:
    """Put a saved turgid state into ``eng``; returns the turgid bond lengths (m).
    ConfigError (naming the keys that differ) if the file was made from a scenario
    with other values of the keys that shape the state, or cannot be read."""
    where = f"--turgid {str(path)!r}"
    try:
        data = dict(np.load(path, allow_pickle=False))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{where}: cannot read ({exc})") from None
    if "shaped_by" not in data:
        raise ConfigError(
            f"{where}: made by an older turgor that did not record its keys; inflate again"
        )
    theirs = recorded_keys(json.loads(str(data["shaped_by"])))
    ours = json.loads(json.dumps(shaping_keys(sc)))
    differ = keys_that_differ(theirs, sc)
    if differ:
        shown = "; ".join(
            f"{k} = {theirs.get(k)!r} there, {ours.get(k)!r} here" for k in differ[:6]
        )
        more = f" (and {len(differ) - 6} more)" if len(differ) > 6 else ""
        raise ConfigError(
            f"{where}: made from a scenario whose keys that shape the turgid state differ: "
            f"{shown}{more}. Inflate again, or use the matching file"
        )
    s = eng.state
    if data["pos"].shape != s.pos.shape:
        raise ConfigError(f"{where}: holds {len(data['pos'])} particles, the model {len(s.pos)}")
    s.pos[:], s.vel[:], s.rho_star[:] = data["pos"], data["vel"], data["rho_star"]
    s.mass[:], s.bond_alive[:] = data["mass"], data["bond_alive"]
    s.lamella_alive[:] = data["lamella_alive"]
    for k in ("sap_osmotic", "sap_drained"):  # the sap ledger since the tissue was built
        getattr(s, k)[:] = data.get(k, 0.0)
    s.tri_alive[:] = data.get("tri_alive", True)  # a 3D shell's triangles
    s.time, s.step = float(data["time"]), int(data["step"])
    eng.model = eng.model.with_params(lp=sc.fluid.conductivity)
    eng.rebuild()
    if "cell_turgor" in data:  # the turgor as measured (averaged) when it was saved
        eng.work.turgor_mean[:] = data["cell_turgor"]
    return data["turgid_lengths"]
