"""The 3D cell's shell and fluid lattice (shell.py): a closed, outward-facing,
near-equilateral geodesic sphere at the asked node spacing."""

import math

import numpy as np
import pytest

from turgor.shell import (
    edges,
    geodesic_sphere,
    lattice_in_sphere,
    node_areas,
    shell_area,
    shell_volume,
    sphere_for_spacing,
    triangle_normals,
)


@pytest.mark.parametrize("n", [1, 2, 5, 13])
def test_a_geodesic_sphere_is_a_closed_outward_facing_surface(n):
    nodes, tris = geodesic_sphere(n, 50e-6)
    assert len(nodes) == 10 * n * n + 2 and len(tris) == 20 * n * n
    assert np.allclose(np.linalg.norm(nodes, axis=1), 50e-6)
    e = edges(tris)
    assert len(nodes) - len(e) + len(tris) == 2  # Euler: a sphere
    # every edge in two triangles, once each way round (consistently oriented)
    directed = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed) == 2 * len(e)
    centre = nodes[tris].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", triangle_normals(nodes, tris), centre) > 0)


def test_the_shell_is_near_equilateral_at_the_asked_spacing():
    nodes, tris = sphere_for_spacing(50e-6, 4e-6)
    e = edges(tris)
    length = np.linalg.norm(nodes[e[:, 0]] - nodes[e[:, 1]], axis=1)
    assert length.mean() == pytest.approx(4e-6, rel=0.06)
    assert length.max() / length.min() < 1.3 and length.std() / length.mean() < 0.05
    assert 2000 < len(nodes) < 2600  # MODEL.md 10: about 2,300 nodes at 4 um


def test_area_volume_and_node_shares_approach_the_sphere():
    nodes, tris = geodesic_sphere(20, 50e-6)
    r = 50e-6
    assert shell_area(nodes, tris) == pytest.approx(4 * math.pi * r**2, rel=2e-3)
    assert shell_volume(nodes, tris) == pytest.approx(4 / 3 * math.pi * r**3, rel=3e-3)
    assert node_areas(nodes, tris).sum() == pytest.approx(shell_area(nodes, tris))
    # a shell turned inside out encloses minus its volume
    assert shell_volume(nodes, tris[:, ::-1]) == pytest.approx(-shell_volume(nodes, tris))


def test_the_fluid_lattice_fills_the_sphere_inside_its_margin():
    pts = lattice_in_sphere(50e-6, 4e-6, 3.5e-6)
    assert np.linalg.norm(pts, axis=1).max() <= 46.5e-6 + 1e-12
    volume = 4 / 3 * math.pi * 46.5e-6**3
    assert len(pts) * (4e-6) ** 3 == pytest.approx(volume, rel=0.05)
    d = np.linalg.norm(pts[:, None] - pts[None, :200], axis=2)
    assert d[d > 0].min() == pytest.approx(4e-6)
