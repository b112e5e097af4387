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

    from turgor.micrograph import image_layout
    from turgor.model import FLUID
    from turgor.tissue import build_tissue, spacings

    sc = scenario(draw(tmp_path / "l.png"))
    img = image_layout(sc, *spacings(sc))
    counts = np.bincount(np.array(Image.open(tmp_path / "l.png")).ravel())[1:]
    assert img.labels == [1, 2, 3, 4, 5, 6]
    assert np.allclose(img.label_areas, counts * 1e-12)
    assert np.all(np.abs(img.outline_areas / img.label_areas - 1) < 0.05)
    assert img.neighbours[0] == {1, 3} and img.neighbours[4] == {1, 3, 5}
    model, state = build_tissue(sc)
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
    from turgor.micrograph import EXAMPLE, example_labels, read_labels
    from turgor.tissue import build_tissue

    assert np.array_equal(read_labels(EXAMPLE), example_labels())
    model, _ = build_tissue(load_scenario("tissue-image-inflate"))
    t = model.topology
    bonded = set(t.particle_cell[t.lamella_a]) | set(t.particle_cell[t.lamella_b])
    assert model.n_cells == 40 and bonded == set(range(40))
