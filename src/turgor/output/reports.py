"""Writers that act at the end of a stage or of the run: figures, the turgid state, the
per-cell table, the cavity's comparison. Each returns the summary entries it measured."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..config import Scenario
from ..damage import cell_neighbours
from ..geometry import polygon_area
from ..model import FLUID
from ..observe import (
    cell_rows,
    cell_table,
    intact_bonds,
    lamella_forces,
    laplace_error,
    ring_polygons,
    shell_laplace_error,
    shell_table,
    tissue_void_fraction,
)
from ..protocols.press import Press
from ..turgid import save_turgid, store_in_cache
from .files import write_csv
from .writers import Writer


def turgid_figures(eng, turgid_lengths: np.ndarray) -> dict:
    """Summary entries of a turgid state: mean EOS and wall-load pressure, mean stretch
    (a 3D cell's: its shell's area stretch, observe.shell_table)."""
    if eng.model.n_triangles:
        cells = shell_table(eng.model, eng.state, eng.work)
        return {
            "turgid_mean_turgor": float(cells["turgor"].mean()),
            "turgid_mean_eos_pressure": float(cells["eos_pressure"].mean()),
            "turgid_mean_stretch": float(cells["mean_stretch"].mean()),
        }
    cells = cell_table(eng.model, eng.state, eng.work, eng.nl)
    return {
        "turgid_mean_turgor": float(cells["turgor"].mean()),
        "turgid_mean_eos_pressure": float(cells["eos_pressure"].mean()),
        "turgid_mean_stretch": float(np.mean(turgid_lengths / eng.model.topology.bond_l0)),
    }


F_C = 1e-4  # N, the lamella debonding threshold of the paper (docs/model.md 5)


def tissue_figures(eng, f_eq: np.ndarray, folder: Path, sc: Scenario) -> dict:
    """A turgid tissue: void fraction, lamella forces F_eq (histogram ``lamella_feq.png``,
    CSV ``lamella_feq.csv``) and the tissue drawn (``tissue_turgid.png``)."""
    from ..viz import plot_histogram, plot_snapshot

    t = eng.model.topology
    write_csv(
        folder / "lamella_feq.csv",
        {
            "bond": np.arange(len(f_eq)),
            "particle_a": t.lamella_a,
            "particle_b": t.lamella_b,
            "cell_a": t.particle_cell[t.lamella_a],
            "cell_b": t.particle_cell[t.lamella_b],
            "f_eq": f_eq,
        },
    )
    if len(f_eq):
        plot_histogram(
            f_eq * 1e3,
            folder / "lamella_feq.png",
            "lamella bond tension at turgor, F_eq (mN; > 0 pulls the cells together)",
            title=f"{sc.name}: {len(f_eq)} lamella bonds",
            marks=[("F_c = 0.1 mN", F_C * 1e3)],
        )
    plot_snapshot(
        eng.model,
        eng.state,
        eng.work.press,
        folder / "tissue_turgid.png",
        title=f"{sc.name}: turgid tissue, t = {eng.state.time * 1e6:.1f} us",
    )
    return {
        "void_fraction": tissue_void_fraction(eng.model, eng.state, sc.tissue.layout, sc.cell.size),
        "lamella_bonds": len(f_eq),
        "f_eq_median": float(np.median(f_eq)) if len(f_eq) else float("nan"),
        "f_eq_min": float(f_eq.min()) if len(f_eq) else float("nan"),
        "f_eq_max": float(f_eq.max()) if len(f_eq) else float("nan"),
        "f_eq_fraction_above_f_c": float(np.mean(f_eq > F_C)) if len(f_eq) else float("nan"),
    }


def built_cells(model, state, sc: Scenario) -> dict[str, np.ndarray]:
    """cells_built.csv, one row per cell of a tissue as built: ``cell``, for an image
    tissue its ``label``, ``label_area`` (m^2, the label's pixels) and ``outline_area``
    (m^2, its smoothed outline's, before the gap opens); ``area`` (m^2, its wall
    polygon's), ``perimeter`` (m, its wall bonds' rest lengths), ``wall_particles``,
    ``fluid_particles``, ``neighbours`` (cells it shares a lamella bond with)."""
    t, n = model.topology, model.n_cells
    area = np.array([polygon_area(p) for p in ring_polygons(model, state.pos)])
    near = cell_neighbours(model)
    image = {}
    if sc.tissue.layout == "image":
        from ..micrograph import image_layout
        from ..tissue import spacings

        img = image_layout(sc, *spacings(sc))
        image = {
            "label": np.array(img.labels),
            "label_area": img.label_areas,
            "outline_area": img.outline_areas,
        }
    return {
        "cell": np.arange(n),
        **image,
        "area": area,
        "perimeter": np.bincount(t.bond_cell, weights=t.bond_l0, minlength=n),
        "wall_particles": np.bincount(t.bond_cell, minlength=n),
        "fluid_particles": t.cell_n_fluid.astype(int),
        "neighbours": np.array([len(s) for s in near]),
    }


class InflationReport(Writer):
    """Start of inflation, tissues: ``tissue_initial.png`` (the flaccid tissue and its
    lamella bonds). End: ``inflation.png`` and ``turgid_state.npz`` (for reuse)."""

    def __init__(self, folder: Path, sc: Scenario):
        self.folder, self.sc = folder, sc

    def begin_stage(self, stage, eng):
        from ..viz import plot_snapshot

        # only as built: a resumed inflation begins the stage again, further on
        if eng.model.n_cells > 1 and eng.state.step == stage.step_start:
            write_csv(self.folder / "cells_built.csv", built_cells(eng.model, eng.state, self.sc))
            plot_snapshot(
                eng.model,
                eng.state,
                eng.work.press,
                self.folder / "tissue_initial.png",
                title=f"{self.sc.name}: the tissue as built (flaccid), "
                f"{eng.model.n_lamella} lamella bonds",
            )

    def end_stage(self, stage, result, eng):
        from ..viz import plot_inflation

        plot_inflation(result.records, self.sc.inflation.turgor, self.folder / "inflation.png")
        f_eq = lamella_forces(eng.model, eng.state)
        path = self.folder / "turgid_state.npz"
        save_turgid(path, eng, result.turgid_lengths, self.sc, f_eq, result.volumetric_modulus)
        out = turgid_figures(eng, result.turgid_lengths)
        if self.sc.inflation.cache and result.status == "converged":
            cached = store_in_cache(path, self.sc)
            out["turgid_cached_as"] = str(cached) if cached else None
        if eng.model.n_cells > 1:
            out.update(tissue_figures(eng, f_eq, self.folder, self.sc))
        return out


G = 9.81  # m/s^2, for the drop height that gives the plate's speed


class PressReport(Writer):
    """End of a press: ``force_strain.png`` and ``snapshot_final.png``; in the summary the
    press's rate as users quote it (nominal strain rate ``v / gap0``, 1/s; the height
    ``v^2 / (2 g)`` a free fall reaches the plate speed from, m) and the peak forces per
    unit depth of the slab (``F / z0``, N/m), or a 3D cell's (``depth`` None) in N."""

    def __init__(self, folder: Path, title: str, depth: float | None, speed: float):
        self.folder, self.title = folder, title
        self.depth, self.speed = depth, speed

    def end_stage(self, stage, result, eng):
        from ..protocols.press import lost_contact
        from ..viz import plot_force_strain, plot_snapshot

        recs = result.records
        strain = np.array([r["strain"] for r in recs])
        f_top = np.array([r["force_top"] for r in recs])
        f_bottom = np.array([r["force_bottom"] for r in recs])
        t = np.array([r["press_time"] for r in recs])
        plot_force_strain(
            {"top plate": (t, f_top), "bottom plate (transmitted)": (t, f_bottom)},
            self.folder / "force_time.png",
            title=self.title,
            depth=self.depth,
            lost_contact=lost_contact(recs, "press_time"),
            xlabel="time since the press began (us)",
            xscale=1e6,
        )
        plot_force_strain(
            {"top plate": (strain, f_top), "bottom plate (transmitted)": (strain, f_bottom)},
            self.folder / "force_strain.png",
            title=self.title,
            depth=self.depth,
            lost_contact=lost_contact(recs),
        )
        rates = {
            "strain_rate": self.speed / result.gap0,
            "drop_height_equivalent": self.speed**2 / (2 * G),
        }
        final = f"{self.title}: strain {strain[-1] * 100:.1f} %"
        if self.depth is None:  # a 3D cell
            from ..viz3d import section_figures

            section_figures(
                eng.model, eng.state, eng.work.press, self.folder, "snapshot_final", final
            )
            return rates  # its peak forces, in N, are the press's own entries
        plot_snapshot(
            eng.model,
            eng.state,
            eng.work.press,
            self.folder / "snapshot_final.png",
            title=final,
            plate_y=tuple(eng.state.plate_y),
            quiver=True,
        )
        return rates | {
            "peak_force_top_per_depth": float(f_top.max()) / self.depth,
            "peak_force_bottom_per_depth": float(f_bottom.max()) / self.depth,
        }


class CellReport(Writer):
    """End of a cell run: ``cells.csv`` (with each cell's failure columns from the press,
    output/failure.cell_failure_columns) and ``cell.png``, and the final per-cell figures
    (turgor, stretch, Laplace's law for round cells, containment)."""

    def __init__(self, folder: Path, sc: Scenario):
        self.folder, self.sc = folder, sc
        self.press: Press | None = None  # the press stage, once it has ended

    def end_stage(self, stage, result, eng):
        if isinstance(stage, Press):
            self.press = stage
        return None

    def end_run(self, eng):
        from ..viz import plot_snapshot
        from .failure import cell_failure_columns

        if eng.model.n_triangles:
            return self.end_shell_run(eng)
        cells = cell_table(eng.model, eng.state, eng.work, eng.nl)
        rows = cell_rows(eng.model, eng.state, cells)
        f = self.sc.failure
        rows.update(cell_failure_columns(eng, self.press, f.wall_rupture, f.lamella))
        write_csv(self.folder / "cells.csv", rows)
        plot_snapshot(
            eng.model,
            eng.state,
            eng.work.press,
            self.folder / "cell.png",
            title=f"{self.sc.name}: t = {eng.state.time * 1e6:.1f} us, "
            f"mean turgor {cells['turgor'].mean() / 1e3:.1f} kPa",
            plate_y=tuple(eng.state.plate_y) if eng.model.params.plates else None,
        )
        n_w = self.sc.cell.wall_particles
        lam = cells["max_stretch"]
        t = eng.model.topology
        l_now = np.linalg.norm(eng.state.pos[t.bond_a] - eng.state.pos[t.bond_b], axis=1)
        intact = intact_bonds(eng.state)  # a broken bond's length is not a stretch
        out = {
            "final_mean_turgor": float(cells["turgor"].mean()),
            "final_mean_eos_pressure": float(cells["eos_pressure"].mean()),
            "final_mean_stretch": float(np.mean(l_now[intact] / t.bond_l0[intact]))
            if intact.any()
            else float("nan"),
            "final_max_stretch": float(np.nanmax(lam)) if np.isfinite(lam).any() else float("nan"),
        }
        if eng.model.n_cells > 1:
            out["final_void_fraction"] = tissue_void_fraction(
                eng.model, eng.state, self.sc.tissue.layout, self.sc.cell.size
            )
        if self.sc.protocol == "inflate" and eng.model.n_cells == 1:
            out["laplace_relative_error"] = float(laplace_error(cells, n_w, "turgor").mean())
            out["laplace_relative_error_eos_pressure"] = float(
                laplace_error(cells, n_w, "eos_pressure").mean()
            )
        return out

    def end_shell_run(self, eng) -> dict:
        """A 3D cell's end: cells.csv (observe.shell_table and the failure columns),
        ``cell_pressure.png``, ``cell_speed.png`` (the section through its centre) and
        ``cell_shell.png`` (the shell by stretch); in the summary the 3D cell's
        ``turgor`` (Pa, the wall load), ``mean_radius`` (m), ``mean_stretch``,
        ``wall_tension`` (N/m), ``volume`` (m^3) and Laplace's ``T = P R / 2`` after an
        inflation, with the slab's ``final_*`` entries beside them."""
        from ..viz3d import section_figures
        from .failure import cell_failure_columns

        cells = shell_table(eng.model, eng.state, eng.work)
        rows = dict(cells)
        f = self.sc.failure
        rows.update(cell_failure_columns(eng, self.press, f.wall_rupture, f.lamella))
        write_csv(self.folder / "cells.csv", rows)
        title = (
            f"{self.sc.name}: t = {eng.state.time * 1e6:.1f} us, turgor "
            f"{cells['turgor'].mean() / 1e3:.1f} kPa"
        )
        section_figures(eng.model, eng.state, eng.work.press, self.folder, "cell", title)
        out = {k: float(cells[k].mean()) for k in SHELL_KEYS}
        out |= {
            "final_mean_turgor": out["turgor"],
            "final_mean_eos_pressure": float(cells["eos_pressure"].mean()),
            "final_mean_stretch": out["mean_stretch"],
            "final_max_stretch": float(cells["max_stretch"].max()),
        }
        if self.press is None:  # no press, so no failure law acted: none escaped (null)
            out["escaped_fluid_fraction"] = None
        if self.sc.protocol == "inflate":
            out["laplace_relative_error"] = float(shell_laplace_error(cells, "turgor").mean())
            out["laplace_relative_error_eos_pressure"] = float(
                shell_laplace_error(cells, "eos_pressure").mean()
            )
        return out


# a 3D cell's summary entries at the end of its run (CellReport.end_shell_run)
SHELL_KEYS = ("turgor", "mean_radius", "mean_stretch", "wall_tension", "volume")


class CavityReport(Writer):
    """End of the cavity: centreline profiles against the finite-difference solution."""

    def __init__(self, folder: Path, sc: Scenario):
        self.folder, self.sc = folder, sc

    def end_stage(self, stage, res, eng):
        from ..experiments.cavity_fd import solve_cavity
        from ..viz import plot_cavity

        c = self.sc.cavity
        x_fd, u_fd, v_fd = solve_cavity(c.reynolds, n=65)
        write_csv(self.folder / "centerline_u.csv", {"y": res.y, "u": res.u})
        write_csv(self.folder / "centerline_v.csv", {"x": res.x, "v": res.v})
        write_csv(self.folder / "centerline_fd.csv", {"s": x_fd, "u_of_y": u_fd, "v_of_x": v_fd})
        # containment: fluid beyond the wall lines (bottom and side walls, lid row)
        walls = eng.model.topology.particle_kind != FLUID
        wp, fp = eng.state.pos[walls], eng.state.pos[~walls]
        lid_y = wp[:, 1].max()
        x_lo, x_hi = wp[wp[:, 1] < lid_y, 0].min(), wp[wp[:, 1] < lid_y, 0].max()
        escaped = (fp[:, 0] < x_lo) | (fp[:, 0] > x_hi) | (fp[:, 1] < wp[:, 1].min())
        escaped |= fp[:, 1] > lid_y
        du = res.u - np.interp(res.y, x_fd, u_fd)
        dv = res.v - np.interp(res.x, x_fd, v_fd)
        plot_cavity(
            res,
            (x_fd, u_fd, v_fd),
            self.folder / "cavity.png",
            title=f"{self.sc.name}: Re = {c.reynolds:g}, {c.resolution}^2 particles",
        )
        return {
            "rms_error_u": float(np.sqrt(np.nanmean(du**2))),
            "rms_error_v": float(np.sqrt(np.nanmean(dv**2))),
            "max_error_u": float(np.nanmax(np.abs(du))),
            "max_error_v": float(np.nanmax(np.abs(dv))),
            "u_min_sph": float(np.nanmin(res.u)),
            "u_min_fd": float(u_fd.min()),
            "leaked_fluid_particles": int(escaped.sum()),
        }
