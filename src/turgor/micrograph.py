"""Tissue from a segmented micrograph (``tissue.layout = "image"``, docs/model.md 5).

The image is a label image: one integer per cell, 0 for intercellular space or the
outside, ``tissue.pixel_size`` metres per pixel, row 0 at the top. Each cell's outline
is the contour of its label (scikit-image), smoothed over about a pixel and a half; its
wall is that outline after the label is eroded by half the gap the walls need (labels
touch in a segmentation; the voids are the image's own), resampled at the default
cell's wall spacing, and its fluid the default cell's lattice inside, at least the
wall-fluid contact radius from the wall. Two labels that touch in the image are
neighbours, and the lamella bonds pair their facing wall particles.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .config import ConfigError, Scenario
from .construct import Layout, cell_walls
from .geometry import polygon_area
from .parenchyma import lattice_over, resample

SMOOTHING = 1.5  # pixels: the Gaussian over the contour that removes the pixel staircase
# background lines up to this wide (pixels) between two labels count as wall lines when
# the build checks that cells next to each other are bonded (ImageTissue.adjacent)
MAX_LINE_PIXELS = 3


def wall_lines(labels: np.ndarray, width: float) -> np.ndarray:
    """Which background pixels (label 0) belong to lines no wider than ``width`` pixels:
    those a morphological opening of the background by a disc wider than the line
    removes. Wider spaces (intercellular voids, the outside) stay, but for their
    sharpest corners; the image's frame counts as wide background."""
    from scipy.ndimage import binary_opening

    if width <= 0:
        return np.zeros(labels.shape, dtype=bool)
    r = int(np.floor(width / 2)) + 1  # the disc's diameter 2r + 1 exceeds the width
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    background = np.pad(labels == 0, r + 1, constant_values=True)
    wide = binary_opening(background, xx**2 + yy**2 <= r * r)[r + 1 : -r - 1, r + 1 : -r - 1]
    return (labels == 0) & ~wide


def share_lines(labels: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """``labels`` with each pixel of ``lines`` given to its nearest label: two cells a
    wall line apart then touch where the line ran."""
    from scipy.ndimage import distance_transform_edt

    if not lines.any():
        return labels
    _, (ri, ci) = distance_transform_edt(labels == 0, return_indices=True)
    out = labels.copy()
    out[lines] = labels[ri[lines], ci[lines]]
    return out


def line_width(labels: np.ndarray, most: int = MAX_LINE_PIXELS) -> int:
    """The widest run of background (pixels, along a row or a column) between two
    different labels, among those up to ``most`` wide: the width of the image's wall
    lines, 0 if its labels touch."""
    found = 0
    for grid in (labels, labels.T):
        for row in grid:
            cells = np.flatnonzero(row)
            if len(cells) < 2:
                continue
            gaps = np.diff(cells) - 1
            other = row[cells[1:]] != row[cells[:-1]]
            runs = gaps[(gaps > 0) & (gaps <= most) & other]
            if len(runs):
                found = max(found, int(runs.max()))
    return found


def touching(labels: np.ndarray, index: dict[int, int]) -> list[set[int]]:
    """For each kept label (``index``: label -> cell), the cells whose labels touch it
    across a pixel edge."""
    near: list[set[int]] = [set() for _ in index]
    for a, b in ((labels[:, :-1], labels[:, 1:]), (labels[:-1, :], labels[1:, :])):
        touch = (a != b) & (a > 0) & (b > 0)
        for u, v in set(zip(a[touch].tolist(), b[touch].tolist(), strict=True)):
            if u in index and v in index:
                near[index[u]].add(index[v])
                near[index[v]].add(index[u])
    return near


def image_path(name: str) -> Path:
    """The label image ``tissue.image`` names: a file, or one installed with the package
    (``turgor/images/``). ConfigError if neither exists."""
    p = Path(name).expanduser()
    if p.is_file():
        return p
    packaged = resources.files("turgor") / "images" / name
    if packaged.is_file():
        return Path(str(packaged))
    shipped = ", ".join(sorted(f.name for f in (resources.files("turgor") / "images").iterdir()))
    raise ConfigError(
        f"tissue.image = {name!r}: no such file (nor an image installed with turgor: {shipped})"
    )


def image_digest(name: str) -> str:
    """SHA-256 of the image's bytes: what the turgid cache keys on (not its path)."""
    return "sha256:" + hashlib.sha256(image_path(name).read_bytes()).hexdigest()


def read_labels(name: str) -> np.ndarray:
    """The label image as a 2D integer array (row 0 at the top)."""
    from PIL import Image

    path = image_path(name)
    try:
        with Image.open(path) as im:
            labels = np.array(im)
    except OSError as exc:
        raise ConfigError(f"tissue.image = {name!r}: not a readable image ({exc})") from None
    if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer):
        raise ConfigError(
            f"tissue.image = {name!r}: must be a single-channel integer label image (one "
            f"integer per cell, 0 = space), not an image of shape {labels.shape} and type "
            f"{labels.dtype}"
        )
    return labels.astype(np.int64)


def _contour(mask: np.ndarray, pixel: float, height: int) -> np.ndarray:
    """The smoothed outer contour of ``mask`` (m, anticlockwise, about half a pixel
    apart), in the image's frame turned to y up."""
    from scipy.ndimage import gaussian_filter1d
    from skimage.measure import find_contours

    padded = np.pad(mask.astype(float), 1)
    contours = find_contours(padded, 0.5)
    if not contours:
        return np.zeros((0, 2))
    c = max(contours, key=len)[:-1] - 1.0  # (row, col), closed: drop the repeated point
    xy = np.column_stack([(c[:, 1] + 0.5) * pixel, (height - c[:, 0] - 0.5) * pixel])
    seg = np.hypot(*(np.roll(xy, -1, 0) - xy).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(8, int(s[-1] / (0.5 * pixel)))
    t = np.arange(n) * s[-1] / n
    closed = np.vstack([xy, xy[:1]])
    even = np.column_stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])
    smooth = gaussian_filter1d(even, SMOOTHING * 2.0, axis=0, mode="wrap")
    return smooth if polygon_area(smooth) > 0 else smooth[::-1]


def _inside(points: np.ndarray, ring: np.ndarray, margin: float) -> np.ndarray:
    """Which ``points`` lie inside the closed ``ring`` at least ``margin`` (m) from it."""
    from matplotlib.path import Path as MPath

    inside = MPath(ring).contains_points(points)
    a, b = ring, np.roll(ring, -1, axis=0)
    ab = b - a
    rel = points[:, None, :] - a[None, :, :]
    f = np.clip((rel * ab[None]).sum(-1) / np.maximum((ab**2).sum(-1), 1e-30)[None], 0.0, 1.0)
    d = np.hypot(*(rel - f[..., None] * ab[None]).transpose(2, 0, 1)).min(axis=1)
    return inside & (d >= margin)


@dataclass
class ImageTissue:
    """A tissue from a label image, as built: per kept cell its label, the label's area,
    its smoothed outline's area (before the gap opens), its wall ring and fluid points,
    and the cells its label touches."""

    labels: list[int]
    label_areas: np.ndarray
    outline_areas: np.ndarray
    walls: list[np.ndarray]
    fluids: list[np.ndarray]
    neighbours: list[set[int]]
    # the cells next to each one: touching, or across a line of background up to
    # MAX_LINE_PIXELS wide (what the build checks bonds against), and that width
    adjacent: list[set[int]] = field(default_factory=list)
    line_pixels: int = 0


def image_layout(sc: Scenario, wall_spacing: float, fluid_spacing: float) -> ImageTissue:
    """The cells of ``tissue.image`` (module); a label too small for the wall's
    resolution raises ConfigError naming it. Kept per process for the image's contents
    and the keys, so a run's build and its cells_built.csv trace the labels once (the
    result is shared: read it, do not change it)."""
    return _image_layout(sc, wall_spacing, fluid_spacing, image_digest(sc.tissue.image))


@functools.lru_cache(maxsize=2)
def _image_layout(
    sc: Scenario, wall_spacing: float, fluid_spacing: float, digest: str
) -> ImageTissue:
    """:func:`image_layout`, computed (``digest``: the image's contents, the cache's key)."""
    from scipy.ndimage import distance_transform_edt

    tc = sc.tissue
    drawn = read_labels(tc.image)
    pixel, gap = tc.pixel_size, tc.resolved_gap()
    # wall lines shared out between the labels they separate, so those cells touch
    labels = share_lines(drawn, wall_lines(drawn, tc.wall_line_width / pixel))
    height = labels.shape[0]
    ids = [int(v) for v in np.unique(labels) if v != 0]
    edge = set(np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])))
    if tc.border_cells == "drop":
        ids = [i for i in ids if i not in edge]
    if len(ids) < 1:
        raise ConfigError(f"tissue.image = {tc.image!r}: no cell left (labels > 0)")
    index = {lab: k for k, lab in enumerate(ids)}
    near = touching(labels, index)  # neighbours: labels that touch across a pixel edge
    adjacent = touching(share_lines(labels, wall_lines(labels, MAX_LINE_PIXELS)), index)
    label_areas, outline_areas, walls, fluids = [], [], [], []
    for lab in ids:
        mask = labels == lab
        outline = _contour(mask, pixel, height)
        opened = distance_transform_edt(mask) * pixel > gap / 2  # half the gap opened
        ring_fine = _contour(opened, pixel, height) if opened.any() else np.zeros((0, 2))
        wall = resample(ring_fine, wall_spacing) if len(ring_fine) >= 8 else ring_fine
        fluid = _lattice(wall, fluid_spacing, sc.contact.r0_wall_fluid) if len(wall) >= 3 else wall
        area = float(mask.sum()) * pixel * pixel
        if len(wall) < 12 or len(fluid) < 20:
            raise ConfigError(
                f"tissue.image = {tc.image!r}: label {lab} is too small for the wall's "
                f"resolution ({area * 1e12:.0f} um^2 at tissue.pixel_size = {pixel:g} m: "
                f"{len(wall)} wall and {len(fluid)} fluid particles, at least 12 and 20 "
                "needed); check tissue.pixel_size, merge or drop the label, or raise the "
                "resolution (cell.wall_particles, cell.fluid_particles)"
            )
        label_areas.append(area)
        outline_areas.append(polygon_area(outline))
        walls.append(wall)
        fluids.append(fluid)
    return ImageTissue(
        ids,
        np.array(label_areas),
        np.array(outline_areas),
        walls,
        fluids,
        near,
        adjacent,  # a superset of near: sharing lines out keeps touching labels touching
        line_width(drawn),
    )


def micrograph_layout(sc: Scenario) -> Layout:
    """The image tissue's layout (:func:`image_layout` at the default cell's spacings),
    glued by :func:`pair_touching` where labels touch; a cell left without a bond is
    refused (:func:`check_bonded`)."""
    from .tissue import spacings

    l_wall, dx = spacings(sc)
    img = image_layout(sc, l_wall, dx)
    tc = sc.tissue

    def glue(model, state) -> list[tuple[int, int]]:
        gap, fraction = tc.resolved_gap(), tc.resolved_bonded_fraction()
        pairs = pair_touching(state.pos, cell_walls(model), img.neighbours, gap, fraction, l_wall)
        cell = model.topology.particle_cell
        check_bonded(sc, img, {int(cell[i]) for p in pairs for i in p})
        return pairs

    return Layout(img.walls, img.fluids, glue)


def check_bonded(sc: Scenario, img: ImageTissue, bonded: set[int]) -> None:
    """Refuse an image tissue with a cell next to others (touching, or across a wall
    line) but without a lamella bond (``bonded``: the cells with one): it would float
    free and the inflation could not settle. Names the labels and, where the image has
    wall lines wider than ``tissue.wall_line_width``, the width that would bond them."""
    loose = [c for c, nb in enumerate(img.adjacent) if nb and c not in bonded]
    if not loose:
        return
    tc = sc.tissue

    def named(c: int) -> str:
        near = ", ".join(str(img.labels[n]) for n in sorted(img.adjacent[c]))
        return f"{img.labels[c]} (next to {near})"

    shown = ", ".join(named(c) for c in loose[:5])
    shown += f" and {len(loose) - 5} more" if len(loose) > 5 else ""
    width = img.line_pixels * tc.pixel_size
    if width > tc.wall_line_width:
        hint = (
            f"the image separates its labels by lines of background up to {img.line_pixels} "
            f"pixels ({width:g} m) wide: set tissue.wall_line_width = {width:g} to build and "
            "bond them as if they touched"
        )
    else:
        hint = (
            "they face each other over too short a stretch, or too far apart, for "
            "tissue.gap and tissue.bonded_fraction to pair their walls"
        )
    raise ConfigError(
        f"tissue.image = {tc.image!r}: {len(loose)} of {len(img.labels)} cells lie next to "
        f"others but get no middle-lamella bond, so they would float free: labels {shown}; " + hint
    )


def _lattice(ring: np.ndarray, spacing: float, margin: float) -> np.ndarray:
    """The fluid lattice of ``spacing`` (m) inside ``ring``, ``margin`` from it, centred
    on the ring's centroid."""
    grid = lattice_over(ring, spacing)
    return grid[_inside(grid, ring, margin)]


def pair_touching(
    pos: np.ndarray,
    walls: list[np.ndarray],
    neighbours: list[set[int]],
    gap: float,
    fraction: float,
    spacing: float,
) -> list[tuple[int, int]]:
    """Lamella pairs ``(i, j)`` of an image tissue: for two cells whose labels touch,
    their wall particles within the gap and half a spacing of each other, over the
    central ``fraction`` of the stretch they face each other along, matched one to one
    nearest first."""
    used = np.zeros(len(pos), dtype=bool)
    pairs: list[tuple[int, int]] = []
    reach = gap + spacing / 2
    for a in range(len(walls)):
        for b in sorted(n for n in neighbours[a] if n > a):
            pa, pb = pos[walls[a]], pos[walls[b]]
            d = np.hypot(*(pa[:, None, :] - pb[None, :, :]).transpose(2, 0, 1))
            ia, ib = np.nonzero(d <= reach)
            if not len(ia):
                continue
            if fraction < 1.0:  # the central share of the facing stretch
                mid = np.vstack([pa[ia], pb[ib]]).mean(0)
                pts = 0.5 * (pa[ia] + pb[ib])
                u = np.linalg.svd(pts - mid, full_matrices=False)[2][0]
                s = (pts - mid) @ u
                half = fraction * (s.max() - s.min()) / 2
                keep = np.abs(s - 0.5 * (s.max() + s.min())) <= half + 1e-12
                ia, ib = ia[keep], ib[keep]
            for k in np.argsort(d[ia, ib], kind="stable"):
                i, j = int(walls[a][ia[k]]), int(walls[b][ib[k]])
                if not used[i] and not used[j]:
                    used[i] = used[j] = True
                    pairs.append((i, j))
    return pairs


EXAMPLE = "parenchyma-labels.png"  # the label image installed with turgor


def example_labels(seed: int = 7, columns: int = 8, rows: int = 5) -> np.ndarray:
    """The installed example's labels (uint16, 1 um pixels): a drawn stand-in for a
    segmented parenchyma micrograph, not a measured one. ``rows x columns`` cells of a
    Laguerre diagram (area CV 0.3, 100 um mean size) rasterised, each label opened by a
    25 um disc so that its corners round off and intercellular spaces open where three
    cells meet (a few per cent of the area, as in a dense parenchyma)."""
    from scipy.ndimage import binary_opening
    from skimage.draw import polygon as fill

    from .parenchyma import laguerre

    size, margin = 100, 10  # pixels = um; the piece of tissue lies inside the frame
    h, w = rows * size + 2 * margin, columns * size + 2 * margin
    box = (float(margin), float(w - margin), float(margin), float(h - margin))
    d = laguerre(rows * columns, box, 0.3, 20, seed)
    labels = np.zeros((h, w), dtype=np.uint16)
    yy, xx = np.mgrid[-25:26, -25:26]
    disc = xx**2 + yy**2 <= 625
    for k, (pts, _) in enumerate(d.cells, start=1):
        rr, cc = fill(h - pts[:, 1], pts[:, 0], shape=(h, w))
        mask = np.zeros((h, w), dtype=bool)
        mask[rr, cc] = True
        labels[binary_opening(mask, disc)] = k
    return labels


if __name__ == "__main__":  # python -m turgor.micrograph: write the installed example
    from PIL import Image

    out = Path(__file__).parent / "images" / EXAMPLE
    out.parent.mkdir(exist_ok=True)
    Image.fromarray(example_labels()).save(out, optimize=True)
    print(f"wrote {out}")
