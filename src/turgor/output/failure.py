"""Writers of a press with failure: the break log, the per-cell damage table, the
damage-depth profile, the damage measures in ``summary.json`` and the damage maps
(docs/outputs.md). They read what the press stage keeps (``stage.breaks``, its records)
and the state; they compute nothing the protocol does not already know, except where
the damage sits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import bruise, damage
from ..observe import ruptured_cells
from ..protocols.press import Press, lost_contact
from .files import AppendingCSV, write_csv
from .writers import Writer

AT_PLATE = 2e-6  # m: a break this near the top plate is one at the plate contact
# the summary's damage measures that only wall rupture makes (null while it is off) ...
WALL_SUMMARY = (
    "ruptured_cells",
    "ruptured_cell_fraction",
    "separated_share_of_ruptured_walls",
    "strain_at_nrc_10",
    "strain_at_nrc_50",
    "nrc_sigmoid",
    "first_wall_breaks_at_top_plate",
    "bruised_cells",
    "bruised_area",
    "bruised_area_fraction",
    "bruise_depth",
    "bruise_width",
    "bruise_susceptibility",
    "bruise_threshold_energy",
)
# ... and those only lamella debonding makes
LAMELLA_SUMMARY = (
    "failed_bond_fraction",
    "broken_lamella_bonds",
    "strain_at_nfb_10",
    "lamella_breaks_peeling",
    "debonded_only_cells",
)
WALL_KINDS = ("crack", "separation")  # the failure events of a wall bond
BREAK_COLUMNS = (
    "time",
    "press_time",
    "strain",
    "kind",
    "bond",
    "particle_a",
    "particle_b",
    "cell_a",
    "cell_b",
    "x",
    "y",
)
# a 3D shell's: a removed triangle's three nodes and its centroid
TRIANGLE_COLUMNS = (
    *BREAK_COLUMNS[:7],
    "particle_c",
    "cell_a",
    "cell_b",
    "x",
    "y",
    "z",
)


class BreakWriter(Writer):
    """``breaks.csv``: one row per failure event, in the order they happened: time (s,
    the state's clock since the flaccid start), press_time (s since the press began),
    strain, kind (``crack``: a wall bond ruptured and holds a
    crack; ``separation``: a wall bond separated, its crack through the depth or, under
    the literal law, at rupture; ``lamella``: a lamella bond broke), the bond's index
    among the wall or the lamella bonds, its two particles and their cells, and its
    midpoint x, y (m); a 3D shell's removed triangle (``triangle``) gives its index, its
    three nodes, its cell and its centroid x, y, z. Written with every run (only the
    header where nothing broke)."""

    def __init__(self, path: Path):
        self.path = path
        self.csv = AppendingCSV(path)
        self.written = 0  # breaks of the stage already in the file

    def record(self, stage, rec, eng):
        if not isinstance(stage, Press):
            return
        t = eng.model.topology
        for time, strain, kind, bond, x, y, *z in stage.breaks[self.written :]:
            row = {"time": time, "press_time": time - stage.t0, "strain": strain}
            row.update(kind=kind, bond=bond)
            if kind == "triangle":  # a 3D shell's: its nodes and centroid
                a, b, c = (int(n) for n in t.tri_nodes[bond])
                cell = int(t.tri_cell[bond])
                row.update(particle_a=a, particle_b=b, particle_c=c, cell_a=cell, cell_b=cell)
                row.update(x=x, y=y, z=z[0])
                self.csv.append(row)
                continue
            if kind in WALL_KINDS:
                a, b = int(t.bond_a[bond]), int(t.bond_b[bond])
            else:
                a, b = int(t.lamella_a[bond]), int(t.lamella_b[bond])
            row.update(particle_a=a, particle_b=b)
            row.update(cell_a=int(t.particle_cell[a]), cell_b=int(t.particle_cell[b]), x=x, y=y)
            self.csv.append(row)
        self.written = len(stage.breaks)

    def end_run(self, eng):
        if self.csv.fields is None:
            self.csv.close()
            columns = TRIANGLE_COLUMNS if eng.model.n_triangles else BREAK_COLUMNS
            self.path.write_text(",".join(columns) + "\n")
        return None

    def close(self):
        self.csv.close()

    def state_dict(self):
        return {"csv": self.csv.state_dict(), "written": self.written}

    def load_state_dict(self, d):
        self.csv.load_state_dict(d["csv"])
        self.written = int(d["written"])


class DamageReport(Writer):
    """Where and when the tissue broke. At the press start it takes the turgid layout
    (cell centroids and rows, the three-cell junctions); during the press it draws the
    damage map at the onset of damage, when a quarter of the cells have ruptured (or a
    quarter of the lamella bonds failed) and at the end; at the end it writes
    ``damage_cells.csv`` (one row per cell, with its sap accounting), ``damage_profile.csv``
    (damaged cells per row against depth) and the damage measures of ``summary.json``.
    A wall bond's rupture is its first event (its crack, or its separation under the
    literal law); a later separation of a cracked bond is counted apart."""

    MAPS = ("onset", "quarter", "end")

    def __init__(
        self,
        folder: Path,
        title: str,
        irregular: bool = False,
        wall_rupture: bool = True,
        lamella: bool = True,
        depth: float = 100e-6,
    ):
        self.folder = folder
        self.title = title
        self.irregular = irregular  # junctions from the adjacency graph, not the centroids'
        # which failure laws are on: the measures of one that is off are null, not 0
        self.wall_rupture, self.lamella = wall_rupture, lamella
        self.off = (() if wall_rupture else WALL_SUMMARY) + (() if lamella else LAMELLA_SUMMARY)
        self.depth = depth  # m, z0: the plots give forces per this depth
        self.layout: dict | None = None
        self.drawn: list[str] = []

    def begin_stage(self, stage, eng):
        if not isinstance(stage, Press) or self.layout is not None:
            return  # a resumed press keeps the layout taken when it began
        m, pos = eng.model, eng.state.pos
        cen = damage.cell_centroids(m, pos)
        size = damage.mean_cell_size(m, pos)
        junctions = damage.junction_points(m, pos, by_adjacency=self.irregular)
        near = damage.distance_to_nearest(junctions, damage.bond_midpoints(m, pos))
        self.layout = {
            "centroid": cen,
            "size": size,
            "row": damage.cell_rows(cen[:, 1], size),
            "depth": float(eng.state.plate_y[1]) - cen[:, 1],
            "plate_bottom": float(eng.state.plate_y[0]),
            "junctions": junctions,
            "bond_share_at_junction": float(np.mean(near <= damage.JUNCTION_RADIUS * size)),
            # where each bond was in the turgid tissue, where the junctions were found
            "wall_bond_at": damage.bond_midpoints(m, pos),
            "lamella_bond_at": 0.5 * (pos[m.topology.lamella_a] + pos[m.topology.lamella_b]),
            # the bruise is measured where the cells were (bruise.py)
            "cell_area": eng.work.cell_area.copy(),
            "cell_extent": bruise.cell_extents(m, pos),
            "surface_y": float(eng.state.plate_y[1]),
        }

    def record(self, stage, rec, eng):
        if not isinstance(stage, Press) or self.layout is None:
            return
        share = np.nanmax([rec["ruptured_cells"] / eng.model.n_cells, rec["failed_bond_fraction"]])
        if "onset" not in self.drawn and stage.breaks:
            self._draw("onset", stage, rec, eng)
        if "quarter" not in self.drawn and share >= 0.25:
            self._draw("quarter", stage, rec, eng)

    def _draw(self, which: str, stage: Press, rec, eng) -> None:
        from ..viz import plot_damage_map

        plot_damage_map(
            eng.model,
            eng.state,
            self.folder / f"damage_{which}.png",
            title=f"{self.title}: {which}, strain {rec['strain'] * 100:.1f} %",
            plate_y=tuple(eng.state.plate_y),
            states=stage.cell_states(eng) if self.wall_rupture else None,
            debonding=self.lamella,
        )
        self.drawn.append(which)

    def end_stage(self, stage, result, eng):
        if not isinstance(stage, Press) or self.layout is None:
            return None
        if stage.records:
            self._draw("end", stage, stage.records[-1], eng)
            from ..viz import plot_force_damage

            recs = stage.records
            strain = np.array([r["strain"] for r in recs])
            plot_force_damage(
                strain,
                np.array([r["force_top"] for r in recs]) / self.depth,
                np.array([r["force_bottom"] for r in recs]) / self.depth,
                np.array([r["ruptured_cells"] for r in recs]) / eng.model.n_cells
                if self.wall_rupture
                else None,
                np.array([r["failed_bond_fraction"] for r in recs]) if self.lamella else None,
                self.folder / "force_damage.png",
                title=self.title,
                depth=self.depth,
                lost_contact=lost_contact(recs),
            )
        return self.summarise(stage, eng)

    def summarise(self, stage: Press, eng) -> dict:
        m, lay = eng.model, self.layout
        t = m.topology
        n = m.n_cells
        strain = np.array([r["strain"] for r in stage.records])
        nrc = np.array([r["ruptured_cells"] for r in stage.records]) / n
        nfb = np.array([r["failed_bond_fraction"] for r in stage.records])
        radius = damage.JUNCTION_RADIUS * lay["size"]
        first: dict[int, tuple] = {}
        first_wall: dict[int, float] = {}  # cell -> strain of its wall's first rupture
        first_lamella: dict[int, float] = {}  # cell -> strain of its first lamella break
        wall_time: dict[int, float] = {}  # cell -> time (s) of its wall's first rupture
        lamella_time: dict[int, float] = {}  # cell -> time (s) of its first lamella break
        breaks = stage.breaks
        wall_breaks = first_wall_events(breaks)
        lam_breaks = [b for b in breaks if b[2] == "lamella"]
        ruptures = set(map(id, wall_breaks + lam_breaks))
        for time, e, kind, bond, _x, _y in (b for b in breaks if id(b) in ruptures):
            wall = kind in WALL_KINDS
            cells = (
                [int(t.bond_cell[bond])]
                if wall
                else [
                    int(t.particle_cell[t.lamella_a[bond]]),
                    int(t.particle_cell[t.lamella_b[bond]]),
                ]
            )
            # the junction distance is taken in the turgid tissue, where the junctions
            # were found: the broken bond's turgid midpoint (the tissue has moved since)
            x0, y0 = lay["wall_bond_at" if wall else "lamella_bond_at"][bond]
            for c in cells:
                first.setdefault(c, (time, e, kind, x0, y0))
                (first_wall if wall else first_lamella).setdefault(c, e)
                (wall_time if wall else lamella_time).setdefault(c, time)
        ruptured = ruptured_cells(m, eng.state)
        sap = stage.cell_sap(eng)
        initial = np.maximum(sap["initial"], 1e-300)
        rows = []
        for c in range(n):
            f = first.get(c)
            d_j = (
                float(damage.distance_to_nearest(lay["junctions"], np.array([f[3:5]]))[0])
                if f
                else float("nan")
            )
            rows.append(
                {
                    "cell": c,
                    "row_from_impact": int(lay["row"][c]),
                    "depth": float(lay["depth"][c]),
                    "ruptured": bool(ruptured[c]),
                    "ruptured_at_strain": first_wall.get(c, float("nan")),
                    "debonded_at_strain": first_lamella.get(c, float("nan")),
                    "cracked_wall_bonds": int(sap["cracked"][c]),
                    "separated_wall_bonds": int(sap["separated"][c]),
                    "drained_sap_fraction": float(sap["drained"][c] / initial[c]),
                    "escaped_fluid_fraction": float(sap["escaped"][c] / initial[c]),
                    "first_break_time": f[0] if f else float("nan"),
                    "first_break_press_time": f[0] - stage.t0 if f else float("nan"),
                    "first_break_strain": f[1] if f else float("nan"),
                    "first_break_kind": f[2] if f else "",
                    "first_break_junction_distance": d_j,
                    "first_break_at_junction": bool(f) and d_j <= radius,
                }
            )
        write_csv(self.folder / "damage_cells.csv", rows)
        damaged = np.array([c in first for c in range(n)])
        profile = []
        for r in range(int(lay["row"].max()) + 1):
            in_row = lay["row"] == r
            profile.append(
                {
                    "row_from_impact": r,
                    "depth": float(lay["depth"][in_row].mean()),
                    "cells": int(in_row.sum()),
                    "damaged": int((damaged & in_row).sum()),
                    "ruptured": int((ruptured & in_row).sum()),
                }
            )
        write_csv(self.folder / "damage_profile.csv", profile)
        out_bruise = self._bruise(stage, m, wall_time, lamella_time)
        at_j = [r["first_break_at_junction"] for r in rows if r["first_break_kind"]]
        onset = min((b[1] for b in breaks), default=float("nan"))
        n_w = np.bincount(t.bond_cell, minlength=n)
        # the first tenth of the wall breaks: how many lie at the top plate then
        first_wall = wall_breaks[: max(1, len(wall_breaks) // 10)]
        top = [lay["plate_bottom"] + stage.gap0 * (1.0 - b[1]) for b in first_wall]
        at_plate = [top_y - b[5] <= AT_PLATE for b, top_y in zip(first_wall, top, strict=True)]
        depth_damaged = lay["depth"][damaged]
        out = {
            "ruptured_cells": int(ruptured.sum()),
            "ruptured_cell_fraction": float(ruptured.mean()),
            "failed_bond_fraction": float(nfb[-1]) if len(nfb) else 0.0,
            "separated_share_of_ruptured_walls": float(
                sap["separated"][ruptured].sum() / n_w[ruptured].sum()
            )
            if ruptured.any()
            else 0.0,
            "broken_lamella_bonds": len(lam_breaks),
            "damage_onset_strain": onset,
            "strain_at_nrc_10": damage.first_crossing(strain, nrc, 0.10),
            "strain_at_nrc_50": damage.first_crossing(strain, nrc, 0.50),
            "strain_at_nfb_10": damage.first_crossing(strain, nfb, 0.10),
            "damaged_cells": int(damaged.sum()),
            "mean_depth_of_damaged_cells": float(depth_damaged.mean())
            if len(depth_damaged)
            else float("nan"),
            "mean_depth_of_first_tenth": self._depth_of_first(first, lay, max(1, n // 10)),
            "first_breaks_at_junction": float(np.mean(at_j)) if at_j else float("nan"),
            "lamella_breaks_peeling": peeling_share(m, lam_breaks),
            "first_wall_breaks_at_top_plate": float(np.mean(at_plate))
            if at_plate
            else float("nan"),
            "wall_share_near_junction": lay["bond_share_at_junction"],
            "nrc_sigmoid": damage.sigmoid_fit(strain, nrc),
            "damage_maps": [f"damage_{w}.png" for w in self.drawn],
            **out_bruise,
        }
        return {k: (None if k in self.off else v) for k, v in out.items()}

    def _bruise(self, stage: Press, m, wall_time: dict, lamella_time: dict) -> dict:
        """``bruise.csv`` (the bruise at every record) and the bruise at the end, with the
        energy that bruised the first cell, for summary.json (bruise.py). ``wall_time``,
        ``lamella_time``: cell -> the time (s, the state's clock) of its first wall and
        first lamella failure."""
        lay, n = self.layout, m.n_cells
        times = np.array([r["time"] for r in stage.records])
        strain = np.array([r["strain"] for r in stage.records])
        work = np.array([r["plate_work"] for r in stage.records])
        at = np.array([wall_time.get(c, np.nan) for c in range(n)])
        debonded = np.array([lamella_time.get(c, np.nan) for c in range(n)])
        rows = bruise.bruise_series(
            times,
            strain,
            work,
            at,
            debonded,
            lay["cell_area"],
            lay["cell_extent"],
            lay["surface_y"],
            m.params.z0,
        )
        rows = [  # a law switched off: its columns are nan, never 0
            {
                "time": rec["time"],
                "press_time": rec["press_time"],
                **{k: (float("nan") if k in self.off else v) for k, v in row.items()},
            }
            for row, rec in zip(rows, stage.records, strict=True)
        ]
        write_csv(self.folder / "bruise.csv", rows)
        if not rows:
            return {}
        end = {k: v for k, v in rows[-1].items() if k not in ("strain", "time", "press_time")}
        end["bruise_threshold_energy"] = bruise.threshold_energy(times, work, at)
        return end

    @staticmethod
    def _depth_of_first(first: dict, lay: dict, k: int) -> float:
        """Mean depth (m from the top plate) of the first ``k`` cells to be damaged."""
        order = sorted(first, key=lambda c: first[c][0])[:k]
        return float(lay["depth"][order].mean()) if order else float("nan")

    def state_dict(self):
        return {"layout": self.layout, "drawn": self.drawn}

    def load_state_dict(self, d):
        self.layout = d["layout"]
        if self.layout is not None:
            self.layout = {
                k: (np.asarray(v) if isinstance(v, list) else v) for k, v in self.layout.items()
            }
        self.drawn = list(d["drawn"])


def first_failure_strains(model, breaks: list[tuple]) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, the strain of its wall's first rupture (crack or separation: the event
    NRC counts) and of the first break of one of its lamella bonds, NaN where none, from
    a press's ``breaks`` (in the order they happened)."""
    t, n = model.topology, model.n_cells
    wall, lamella = np.full(n, np.nan), np.full(n, np.nan)
    for _time, e, kind, bond, *_ in breaks:
        if kind == "triangle":
            cells, into = (int(t.tri_cell[bond]),), wall
        elif kind in WALL_KINDS:
            cells, into = (int(t.bond_cell[bond]),), wall
        else:
            a, b = t.lamella_a[bond], t.lamella_b[bond]
            cells, into = (int(t.particle_cell[a]), int(t.particle_cell[b])), lamella
        for c in cells:
            if np.isnan(into[c]):
                into[c] = e
    return wall, lamella


def cell_failure_columns(eng, press: Press | None, wall_rupture: bool, lamella: bool) -> dict:
    """The failure columns of cells.csv (docs/outputs.md), each cell at the end: ``state``
    (observe.cell_states' name), ``ruptured``, ``opened``, ``ruptured_at_strain`` and
    ``debonded_at_strain`` (:func:`first_failure_strains`). A law that is off (or a run
    with no press, where no law acts) leaves its columns empty (the booleans and the
    state) or NaN (the strains), never False or 0."""
    from ..observe import CELL_STATES, opened_cells

    model, state = eng.model, eng.state
    n = model.n_cells
    empty = np.full(n, "", dtype=object)
    out = {"state": empty, "ruptured": empty, "opened": empty}
    out["ruptured_at_strain"] = out["debonded_at_strain"] = np.full(n, np.nan)
    if press is None:
        return out
    wall, lam = first_failure_strains(model, press.breaks)
    if wall_rupture:
        out["state"] = np.array([CELL_STATES[k] for k in press.cell_states(eng)])
        out["ruptured"] = ruptured_cells(model, state)
        out["opened"] = opened_cells(model, state)
        out["ruptured_at_strain"] = wall
    if lamella:
        out["debonded_at_strain"] = lam
    return out


def first_wall_events(breaks: list[tuple]) -> list[tuple]:
    """Each wall bond's rupture, in order: its first event among ``breaks`` (its crack, or
    its separation where it separated at rupture)."""
    seen: set[int] = set()
    out = []
    for b in breaks:
        if b[2] in WALL_KINDS and b[3] not in seen:
            seen.add(b[3])
            out.append(b)
    return out


def peeling_share(model, lamella_breaks: list) -> float:
    """Share of the lamella breaks that happen next to a lamella bond already broken
    (one whose wall particle is a ring neighbour of this bond's), among all lamella
    breaks but the first of each pair of cells: near 1 when debonding peels along the
    shared lamella from where it started, low when breaks are scattered. NaN if no
    pair of cells lost more than one bond."""
    t = model.topology
    broken = np.zeros(model.n_lamella, dtype=bool)
    seen_pairs: set = set()
    peel = total = 0
    for _time, _e, _kind, bond, _x, _y in lamella_breaks:
        a, b = int(t.lamella_a[bond]), int(t.lamella_b[bond])
        pair = tuple(sorted((int(t.particle_cell[a]), int(t.particle_cell[b]))))
        if pair in seen_pairs:
            total += 1
            near = [t.particle_lamella[q] for p in (a, b) for q in (t.ring_prev[p], t.ring_next[p])]
            peel += any(lb >= 0 and broken[lb] for lb in near)
        seen_pairs.add(pair)
        broken[bond] = True
    return peel / total if total else float("nan")
