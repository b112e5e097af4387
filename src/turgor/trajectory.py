"""Trajectory frames for ParaView (and OVITO): one VTU file per frame, written with
meshio, and a ``.pvd`` collection that gives each frame its simulated time.

Points: every particle, then (while plates act) the two ends of each plate. Cells:
one vertex per particle, one line per intact wall bond (so ParaView draws the walls),
one line per plate. Point data: ``id`` (particle index; -1 for plate points), ``kind``
(0 fluid, 1 wall, 2 plate), ``cell`` (-1 for plates), ``velocity`` (m/s, the stored
half-step velocity) and ``pressure`` (Pa, fluid; 0 elsewhere).

A 3D cell's frame (:func:`shell_frame_mesh`) has its particles in 3D, the shell's
triangles as cells with cell data ``stretch`` (the larger principal stretch
``lambda_1``) and ``state`` (1 intact, 0 removed; NaN and -1 on the particles' vertex
cells), and
each plate, while they act, as a square beyond the cell.
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from .model import Model
from .state import State

PLATE_KIND = 2


def shell_frame_mesh(model: Model, state: State, pressure: np.ndarray) -> meshio.Mesh:
    """The mesh of one frame of a 3D cell (see module docstring)."""
    from .observe import triangle_stretch_tension

    t = model.topology
    n = len(state.pos)
    lam, _ = triangle_stretch_tension(state.pos, t, model.params)
    pts, vel = [state.pos], [state.vel]
    ids = [np.arange(n, dtype=np.int32)]
    kind = [t.particle_kind.astype(np.int32)]
    cell = [t.particle_cell.astype(np.int32)]
    press = [np.asarray(pressure, dtype=float)]
    cells = [("vertex", np.arange(n).reshape(-1, 1)), ("triangle", t.tri_nodes.astype(np.int64))]
    stretch = [np.full(n, np.nan), lam[:, 0]]
    tri_state = [np.full(n, -1, dtype=np.int32), state.tri_alive.astype(np.int32)]
    if model.params.plates and np.all(np.isfinite(state.plate_y)):
        lo, hi = state.pos.min(0), state.pos.max(0)
        m = 0.1 * (hi - lo)
        corners = [(lo[0] - m[0], lo[2] - m[2]), (hi[0] + m[0], lo[2] - m[2])]
        corners += [(hi[0] + m[0], hi[2] + m[2]), (lo[0] - m[0], hi[2] + m[2])]
        quads = []
        for k, y in enumerate(state.plate_y):
            pts.append(np.array([[x, y, z] for x, z in corners]))
            vel.append(np.tile([0.0, model.params.plate_v * k, 0.0], (4, 1)))
            quads.append(n + 4 * k + np.arange(4))
        ids.append(np.full(8, -1, dtype=np.int32))
        kind.append(np.full(8, PLATE_KIND, dtype=np.int32))
        cell.append(np.full(8, -1, dtype=np.int32))
        press.append(np.zeros(8))
        cells.append(("quad", np.array(quads)))
        stretch.append(np.full(2, np.nan))
        tri_state.append(np.full(2, -1, dtype=np.int32))
    mesh = _mesh(pts, cells, ids, kind, cell, vel, press)
    mesh.cell_data.update(stretch=stretch, state=tri_state)
    return mesh


def frame_mesh(model: Model, state: State, pressure: np.ndarray) -> meshio.Mesh:
    """The mesh of one frame (see module docstring)."""
    if model.n_triangles:
        return shell_frame_mesh(model, state, pressure)
    t = model.topology
    n = len(state.pos)
    pts = [np.column_stack([state.pos, np.zeros(n)])]
    ids = [np.arange(n, dtype=np.int32)]
    kind = [t.particle_kind.astype(np.int32)]
    cell = [t.particle_cell.astype(np.int32)]
    vel = [np.column_stack([state.vel, np.zeros(n)])]
    press = [np.asarray(pressure, dtype=float)]
    alive = state.bond_alive
    cells = [("vertex", np.arange(n).reshape(-1, 1))]
    if alive.any():
        cells.append(("line", np.column_stack([t.bond_a[alive], t.bond_b[alive]])))
    if model.params.plates and np.all(np.isfinite(state.plate_y)):
        x_lo, x_hi = state.pos[:, 0].min(), state.pos[:, 0].max()
        margin = 0.1 * (x_hi - x_lo)
        ends = np.array(
            [[x_lo - margin, y, 0.0] for y in state.plate_y]
            + [[x_hi + margin, y, 0.0] for y in state.plate_y]
        )
        pts.append(ends)
        ids.append(np.full(4, -1, dtype=np.int32))
        kind.append(np.full(4, PLATE_KIND, dtype=np.int32))
        cell.append(np.full(4, -1, dtype=np.int32))
        vel.append(np.array([[0.0, 0.0, 0.0], [0.0, model.params.plate_v, 0.0]] * 2))
        press.append(np.zeros(4))
        cells.append(("line", np.array([[n, n + 2], [n + 1, n + 3]])))
    return _mesh(pts, cells, ids, kind, cell, vel, press)


def _mesh(pts, cells, ids, kind, cell, vel, press) -> meshio.Mesh:
    """A frame's mesh from its blocks of points and their point data (lists of arrays,
    particles first)."""
    return meshio.Mesh(
        np.vstack(pts),
        cells,
        point_data={
            "id": np.concatenate(ids),
            "kind": np.concatenate(kind),
            "cell": np.concatenate(cell),
            "velocity": np.vstack(vel),
            "pressure": np.concatenate(press),
        },
    )


def write_frame(path: Path, model: Model, state: State, pressure: np.ndarray) -> Path:
    meshio.write(path, frame_mesh(model, state, pressure))
    return path


def write_pvd(path: Path, folder_name: str, frames: list[list]) -> None:
    """The ParaView collection of ``frames`` ([time in s, file name], files inside
    ``folder_name`` beside ``path``), written atomically."""
    rows = "\n".join(
        f'    <DataSet timestep={quoteattr(repr(float(t)))} part="0" '
        f"file={quoteattr(folder_name + '/' + name)}/>"
        for t, name in frames
    )
    text = (
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
        f"{rows}\n  </Collection>\n</VTKFile>\n"
    )
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
