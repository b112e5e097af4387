"""Name -> experiment, for ``turgor figure``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from . import bruise, cut, failure, single_cell, sphere, tissue, wall_stretch

FIGURES: dict[str, tuple[Callable[[Path], dict], str]] = {
    "fig2a": (wall_stretch.run, "wall strip in uniaxial stretch for several A, B vs eq (15)"),
    "fig2b": (single_cell.fig2b, "single cell compressed to 45 %, uni- vs bi-phasic wall"),
    "fig2b-3d": (
        single_cell.fig2b_3d,
        "a spherical cell (3D, 62 um turgid) compressed to 45 %, uni- vs bi-phasic, beside "
        "the slab's Fig 2b",
    ),
    "sphere-contact": (
        sphere.contact_radius,
        "the pressed spherical cell (3D) against membrane theory at two wall-fluid contact "
        "radii, and at a finer lattice with the radius following it",
    ),
    "sphere-pressure": (
        sphere.pressure_deficit,
        "the pressed spherical cell (3D, uni-phasic; as built, a stiffer sap, a finer mesh): "
        "its wall load, sap pressure by depth, volumes and contact layer against membrane "
        "theory's, and the plates held after the press",
    ),
    "sphere-wall-particles": (
        sphere.wall_particles,
        "the pressed spherical cell of sphere-pressure with its nodes as its sap's boundary "
        "particles: the sap's face on the nodes, 1.5 um off them, a 2.75 um contact radius, "
        "and on a 3 um lattice",
    ),
    "sphere-wall-integral": (
        sphere.wall_integral,
        "the pressed spherical cell of sphere-pressure with its nodes as patches of its sap's "
        "boundary (the wall's kernel integrals): a 1.5 um and a 1.0 um contact as the "
        "backstop, and on a 3 um lattice",
    ),
    "sphere-drain": (
        sphere.hole_drain,
        "a hole cut in the turgid spherical cell (3D, 100 um): the sap's escape through it "
        "against the crack law's outflow at the cell's turgor",
    ),
    "fig7": (single_cell.fig7, "fluid velocities in a cell impacted at 5 m/s, at 7 % strain"),
    "rate-check": (single_cell.rate_check, "quasi-static protocol: 0.2 vs 0.05 m/s plates"),
    "fig3-4": (tissue.fig3_4, "dense and sparse tissue inflated to turgor: void fraction, F_eq"),
    "fig5b": (tissue.fig5b, "tissue compressed quasi-statically, dense vs sparse, uni/bi-phasic"),
    "fig6": (tissue.fig6, "tissue hit at 5 m/s at 1, 10, 100, 1000 mu0, dense and sparse"),
    "tissue-rate-check": (
        tissue.rate_check,
        "dense tissue pressed at the press speed (1 m/s) and --slow-by (5) times slower, at "
        "--viscosities (1,10) x mu0",
    ),
    "fig9": (failure.fig9, "dense tissue hit at 5 m/s with wall rupture, mu0 and 100 mu0"),
    "fig10": (failure.fig10, "sparse tissue hit at 5 m/s with wall rupture, 1-1000 mu0"),
    "fig12": (failure.fig12, "dense tissue hit at 5 m/s with lamella debonding, mu0, 100 mu0"),
    "rupture-sensitivity": (failure.rupture_sensitivity, "dense impact, lambda_c 1.05 vs 1.1"),
    "rupture-causes": (failure.rupture_causes, "3 x 4 cells: impact, slow press, wall, plate"),
    "rupture-chain": (
        failure.rupture_chain,
        "one wall bond ruptured in the turgid tissue, no load",
    ),
    "cut-test": (cut.cut_test, "turgid tissue at rest: a bond cut, a cell drained, a knife"),
    "bruise-susceptibility": (
        bruise.susceptibility_set,
        "bruise against absorbed energy: impactor and constant-speed impacts at 1-5 m/s, "
        "dense and sparse, mu0 and 100 mu0 (on dask)",
    ),
    "bruise-temperature": (
        bruise.temperature_set,
        "dense tissue hit by a 2 m/s impactor with the sap at 1 and 20 deg C, with "
        "perturbed repeats for the spread (on dask)",
    ),
}
TISSUE_FIGURES = {
    "fig3-4",
    "fig5b",
    "fig6",
    "tissue-rate-check",
    "fig9",
    "fig10",
    "fig12",
    "rupture-sensitivity",
    "rupture-causes",
    "rupture-chain",
    "cut-test",
}  # these accept --turgid files
RATE_CHECK = {"tissue-rate-check"}  # these accept --viscosities and --slow-by
SWEEP_FIGURES = {"bruise-susceptibility", "bruise-temperature"}  # on dask; these take --set
# the 3D cell's sets: these take --set, applied to every cell they build
SPHERE_FIGURES = {
    "fig2b-3d",
    "sphere-contact",
    "sphere-pressure",
    "sphere-wall-particles",
    "sphere-wall-integral",
    "sphere-drain",
}
SET_MARKERS = ("results.json", f"{bruise.SWEEP_FOLDER}/runs")
"""What marks a folder as a figure set's (so ``--out`` may be it again): its results, or
the runs of a sweep set that was stopped before writing them. A set's own runs directly
inside are recognised as well (:func:`turgor.output.files.check_out_folder`)."""
PRESS_SPEED_FIGURES = {"fig9", "fig10"}  # these accept --press-speed (their quasi-static run)
