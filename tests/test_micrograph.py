"""Tissue from a segmented label image (micrograph.py, tissue.layout = "image") on label
images the tests draw, and the example installed with the package."""

import numpy as np
import pytest
from PIL import Image

from turgor.config import ConfigError, load_scenario


def draw(path, edge_cell=False, tiny=False, rgb=False):
    """2 x 3 touching 100 px squares (labels 1-6), 10 px from the frame, with a round
    void where four of them meet; optionally a cell cut by the frame (7), a label too
    small for the resolution (8), or an RGB image."""
    lab = np.zeros((220, 340), np.uint16)
    k = 1
    for r in range(2):
        for c in range(3):
            lab[10 + r * 100 : 10 + (r + 1) * 100, 10 + c * 100 : 10 + (c + 1) * 100] = k
            k += 1
    yy, xx = np.mgrid[0:220, 0:340]
    lab[(yy - 110) ** 2 + (xx - 110) ** 2 < 64] = 0
    if edge_cell:
        lab[10:110, 310:340] = 7
    if tiny:
        lab[150:160, 315:325] = 8
    img = np.stack([lab.astype(np.uint8)] * 3, -1) if rgb else lab
    Image.fromarray(img).save(path)
    return path


def scenario(path, *sets):
    return load_scenario("tissue-image-inflate", [f"tissue.image={path}", *sets])


def test_cells_from_labels_keep_their_areas_and_neighbours(tmp_path):
    """Each label's area is its pixels'; its smoothed outline's within 5 % of it; labels
    that touch are neighbours and only they are bonded; walls and fluid at the default
    cell's spacings, the fluid inside its wall."""
    from matplotlib.path import Path

    from turgor import construct
    from turgor.micrograph import image_layout
    from turgor.model import FLUID
    from turgor.tissue import spacings

    sc = scenario(draw(tmp_path / "l.png"))
    img = image_layout(sc, *spacings(sc))
    counts = np.bincount(np.array(Image.open(tmp_path / "l.png")).ravel())[1:]
    assert img.labels == [1, 2, 3, 4, 5, 6]
    assert np.allclose(img.label_areas, counts * 1e-12)
    assert np.all(np.abs(img.outline_areas / img.label_areas - 1) < 0.05)
    assert img.neighbours[0] == {1, 3} and img.neighbours[4] == {1, 3, 5}
    model, state = construct.build(sc)
    t = model.topology
    pairs = {
        tuple(sorted(p))
        for p in zip(t.particle_cell[t.lamella_a], t.particle_cell[t.lamella_b], strict=True)
    }
    assert pairs == {(0, 1), (1, 2), (0, 3), (1, 4), (2, 5), (3, 4), (4, 5)}
    assert t.bond_l0.max() == pytest.approx(spacings(sc)[0], rel=0.05)
    for c in range(model.n_cells):
        ring = state.pos[t.bond_a[t.bond_cell == c]]
        fluid = state.pos[(t.particle_cell == c) & (t.particle_kind == FLUID)]
        assert Path(ring).contains_points(fluid).all()


def test_border_cells_are_dropped_or_kept_and_bad_images_refused(tmp_path):
    """A label cut by the frame is dropped by default and kept on request; a label too
    small for the wall's resolution and an RGB image are refused, naming them."""
    from turgor.micrograph import image_layout
    from turgor.tissue import spacings

    path = draw(tmp_path / "e.png", edge_cell=True)
    sc = scenario(path)
    assert image_layout(sc, *spacings(sc)).labels == [1, 2, 3, 4, 5, 6]
    kept = scenario(path, "tissue.border_cells=keep")
    assert image_layout(kept, *spacings(kept)).labels == [1, 2, 3, 4, 5, 6, 7]
    small = scenario(draw(tmp_path / "t.png", tiny=True))
    with pytest.raises(ConfigError, match="label 8 is too small for the wall's resolution"):
        image_layout(small, *spacings(small))
    rgb = scenario(draw(tmp_path / "c.png", rgb=True))
    with pytest.raises(ConfigError, match="single-channel integer label image"):
        image_layout(rgb, *spacings(rgb))
    with pytest.raises(ConfigError, match="tissue.image = 'nowhere.png': no such file"):
        image_layout(scenario("nowhere.png"), *spacings(sc))
    with pytest.raises(ConfigError, match="needs tissue.image"):
        load_scenario("tissue-inflate", ["tissue.layout=image"])


def test_the_turgid_cache_keys_on_the_images_contents_not_its_path(tmp_path):
    """The same labels under two names shape the same turgid state; other labels under
    the same name another."""
    from turgor.turgid import shaping_keys

    a = draw(tmp_path / "a.png")
    b = tmp_path / "b.png"
    b.write_bytes(a.read_bytes())
    assert shaping_keys(scenario(a)) == shaping_keys(scenario(b))
    draw(b, edge_cell=True)
    assert shaping_keys(scenario(a)) != shaping_keys(scenario(b))


def test_the_installed_example_builds():
    """tissue-image-inflate's label image (python -m turgor.micrograph draws it): 40
    cells, each bonded to a neighbour."""
    from turgor import construct
    from turgor.micrograph import EXAMPLE, example_labels, read_labels

    assert np.array_equal(read_labels(EXAMPLE), example_labels())
    model, _ = construct.build(load_scenario("tissue-image-inflate"))
    t = model.topology
    bonded = set(t.particle_cell[t.lamella_a]) | set(t.particle_cell[t.lamella_b])
    assert model.n_cells == 40 and bonded == set(range(40))


def draw_lines(path, width):
    """The 2 x 3 squares of :func:`draw` with a line of background ``width`` pixels wide
    along every face two of them share, as a segmentation with wall lines draws them."""
    lab = np.array(Image.open(draw(path)))
    for x in (110, 210):  # the vertical faces
        lab[10:210, x - width // 2 : x - width // 2 + width] = 0
    lab[110 - width // 2 : 110 - width // 2 + width, 10:310] = 0  # the horizontal one
    Image.fromarray(lab).save(path)
    return path


def _pairs(model):
    t = model.topology
    return {
        tuple(sorted(p))
        for p in zip(t.particle_cell[t.lamella_a], t.particle_cell[t.lamella_b], strict=True)
    }


@pytest.mark.parametrize("width", [1, 2])
def test_labels_a_wall_line_apart_are_bonded_as_if_they_touched(tmp_path, width):
    """With wall lines of 1 or 2 pixels between the labels, tissue.wall_line_width at
    the line's width gives the neighbours and lamella bonds of the touching labels; left
    at 0 the build is refused, naming the labels and the width that would bond them."""
    from turgor import construct
    from turgor.micrograph import line_width, read_labels

    touching = construct.build(scenario(draw(tmp_path / "t.png")))[0]
    path = draw_lines(tmp_path / f"w{width}.png", width)
    assert line_width(read_labels(str(path))) == width
    with pytest.raises(ConfigError) as exc:
        construct.build(scenario(path))
    msg = str(exc.value)
    assert "6 of 6 cells lie next to others but get no middle-lamella bond" in msg
    assert "labels 1 (next to 2, 4)" in msg
    assert f"tissue.wall_line_width = {width * 1e-6:g}" in msg
    model, _ = construct.build(scenario(path, f"tissue.wall_line_width={width * 1e-6}"))
    assert _pairs(model) == _pairs(touching)
    assert model.n_lamella == pytest.approx(touching.n_lamella, rel=0.1)


def test_an_irregular_segmentation_with_wall_lines_builds_bonded(tmp_path):
    """Irregular cells (a Laguerre diagram, 2 um pixels) with each label's boundary
    pixels cleared, so that a line of background two pixels wide runs between every pair
    of neighbours: refused as they are, every cell bonded once the width is given."""
    from skimage.segmentation import find_boundaries

    from turgor import construct
    from turgor.micrograph import example_labels

    lab = example_labels(seed=3, columns=4, rows=3)[::2, ::2].astype(np.uint16)  # 2 um px
    lab[find_boundaries(lab, mode="inner") & (lab > 0)] = 0
    path = tmp_path / "lines.png"
    Image.fromarray(lab).save(path)
    sets = ["tissue.pixel_size=2e-6", "tissue.border_cells=keep"]
    with pytest.raises(ConfigError, match="tissue.wall_line_width = "):
        construct.build(scenario(path, *sets))
    model, _ = construct.build(scenario(path, *sets, "tissue.wall_line_width=4e-6"))
    t = model.topology
    bonded = set(t.particle_cell[t.lamella_a]) | set(t.particle_cell[t.lamella_b])
    assert model.n_cells == 12 and bonded == set(range(12))


def test_an_inflation_that_cannot_settle_names_the_cells_that_float_free(tmp_path):
    """A label apart from the others gets no lamella bond (nothing lies next to it, so
    the build takes it); the inflation that ends unconverged says so."""
    from turgor.run import run_scenario

    lab = np.zeros((120, 340), np.uint16)
    lab[10:110, 10:110], lab[10:110, 110:210], lab[10:110, 230:330] = 1, 2, 3
    Image.fromarray(lab).save(tmp_path / "apart.png")
    sc = scenario(tmp_path / "apart.png", "inflation.max_time=4e-6", "inflation.cache=false")
    s = run_scenario(sc, tmp_path / "run", progress=False)
    assert s["status"] == "not_converged"
    why = s["inflation_diagnosis"]
    assert why.startswith("not converged within 4 us (inflation.max_time)")
    assert "1 of 3 cells (cells 2) have no middle-lamella bond: they float free" in why
