"""The documented validation figures are what the code gives: ``turgor validate``
regenerates the tables of docs/validation.md; the slow test fails when they drift."""

from pathlib import Path

import pytest

from turgor.cli import main
from turgor.experiments import failure, validate
from turgor.paper import QUICK_TISSUE, reproduce

DOCS = Path(__file__).parents[1] / "docs" / "validation.md"


def test_every_section_has_a_block_in_the_docs():
    assert set(validate.blocks(DOCS.read_text())) == set(validate.SECTIONS)


def test_replace_blocks_swaps_only_the_marked_tables():
    text = "a\n<!-- validate:x -->\nold\n<!-- /validate:x -->\nb\n"
    assert validate.replace_blocks(text, {"x": "new"}) == (
        "a\n<!-- validate:x -->\nnew\n<!-- /validate:x -->\nb\n"
    )
    with pytest.raises(ValueError):
        validate.replace_blocks(text, {"y": "new"})


@pytest.mark.slow
def test_docs_validation_tables_match_a_fresh_run(tmp_path):
    validate.run(tmp_path)
    fresh = validate.blocks((tmp_path / "validation_tables.md").read_text())
    documented = validate.blocks(DOCS.read_text())
    for name, table in fresh.items():
        assert documented[name] == table, (
            f"docs/validation.md section {name!r} drifted: run "
            "turgor validate --out runs/validate --docs docs/validation.md"
        )


@pytest.mark.slow
def test_long_sections_render_from_what_the_runs_write_and_reuse_the_papers_runs(
    tmp_path, monkeypatch
):
    """The tissue and failure sections on the reduced problem of ``turgor paper --quick``:
    their tables are made from the summaries and results the code writes (a renamed key
    fails here, not after hours of a full run), and with ``store`` = a paper output's
    ``runs/`` the runs the paper made (inflations, Fig 6, Fig 9) are read back from
    there, not run again."""
    # two of the causes' variants: the finer wall's 200 particles are no variant of the
    # reduced problem's 50 um cells (1 um apart: that impact went unstable, a wall
    # particle at 704 m/s)
    keep = ("impact", "quasi-static 1 m/s")
    monkeypatch.setattr(failure, "CAUSES", {k: failure.CAUSES[k] for k in keep})
    paper = tmp_path / "paper"
    reproduce(paper, ["fig3", "fig6", "fig9"], quick=True, say=lambda line: None)
    store = paper / "runs"
    md_t, res_t = validate.tissue(tmp_path / "tissue", store, QUICK_TISSUE)
    md_f, res_f = validate.failure(tmp_path / "failure", store, QUICK_TISSUE)

    def same_runs(ours: Path, sets_glob: str) -> None:
        theirs = next((paper / "sets").glob(sets_glob))
        links = [p for p in theirs.iterdir() if p.is_symlink()]
        assert links
        for link in links:
            assert (ours / link.name).resolve() == link.resolve()

    same_runs(tmp_path / "tissue" / "fig6", "fig6-*")
    same_runs(tmp_path / "failure" / "fig9", "fig9-*")
    fig3 = next((paper / "sets").glob("fig3-4-*"))
    for st in ("dense", "sparse"):
        folder = (fig3 / f"inflate_{st}").resolve()
        assert (tmp_path / "tissue" / f"inflate-{st}").resolve() == folder
        assert (tmp_path / "failure" / f"inflate-{st}").resolve() == folder
        void = res_t["inflation"][st]["void_fraction"]
        assert f"**{void * 100:.1f} %**" in md_t
    assert len(list(store.glob("tissue-inflate-*"))) == 2
    rc = res_t["rate_check"]
    assert f"{rc['1mu0_max_relative_stress_difference_from_5pct'] * 100:.1f} %" in md_t
    onset = res_f["fig9"]["dense"]["1mu0"]["damage_onset_strain"]
    assert f"| {validate._strain(onset)} |" in md_f


def test_store_is_refused_where_no_section_keeps_runs_in_one(tmp_path, capsys):
    """``--store`` names the sections it serves, and must be a folder: exit 2, nothing
    run or written."""
    out = tmp_path / "v"
    assert main(["validate", "--only", "inflation", "--out", str(out), "--store", "s"]) == 2
    assert "--store 's'" in capsys.readouterr().err
    a_file = tmp_path / "f"
    a_file.write_text("")
    assert main(["validate", "--only", "tissue", "--out", str(out), "--store", str(a_file)]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert not out.exists()


def test_sets_reach_every_section_and_name_themselves_in_the_tables(tmp_path, monkeypatch):
    """``validate.run(sets=...)`` hands the overrides to each section it runs, and the
    tables and results say which were given."""
    seen = {}

    def fake(out, sets=()):
        seen[out.name] = list(sets)
        return "| x |", {}

    monkeypatch.setitem(validate.SECTIONS, "inflation", fake)
    monkeypatch.setitem(validate.SECTIONS, "cavity", fake)
    sets = ["engine.integrator=one-pass", "seed=1"]
    validate.run(tmp_path, ["inflation", "cavity"], sets=sets)
    assert seen == {"inflation": sets, "cavity": sets}
    head = (tmp_path / "validation_tables.md").read_text().splitlines()[0]
    assert "`--set engine.integrator=one-pass`, `--set seed=1`" in head
    assert '"sets": [' in (tmp_path / "results.json").read_text()


def test_set_is_checked_before_running_and_never_writes_the_docs(tmp_path, capsys):
    """A bad ``--set`` is refused with exit 2 before any run; ``--set`` with ``--docs``
    too (the docs hold the defaults' tables). Nothing is written."""
    out = tmp_path / "v"
    args = ["validate", "--only", "inflation", "--out", str(out)]
    assert main([*args, "--set", "engine.integrator=three-pass"]) == 2
    err = capsys.readouterr().err
    assert "engine.integrator" in err and "three-pass" in err
    assert main([*args, "--set", "seed=1", "--docs", str(DOCS)]) == 2
    assert "--docs" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.slow
def test_the_sphere_section_renders_from_its_runs(tmp_path, monkeypatch):
    """The 3D cell's section on small cells (a 30 um balloon at half its limit, one
    Laplace turgor, a 36 um pressed cell): every check runs and its table is made from
    what it returns, the balloon and Laplace within their bounds."""
    from turgor.experiments import sphere

    monkeypatch.setattr(sphere, "BALLOON_SHARES", (0.5,))
    monkeypatch.setattr(sphere, "BALLOON_SPACINGS", (4e-6,))
    monkeypatch.setattr(sphere, "BALLOON_SIZE", 30e-6)
    monkeypatch.setattr(sphere, "LAPLACE_TURGORS", (150e3,))
    monkeypatch.setattr(sphere, "FLAGSHIP", False)
    monkeypatch.setattr(sphere, "PRESS_DIAMETER", 36e-6)
    monkeypatch.setattr(sphere, "PRESS_TO", 0.42)
    md, res = validate.sphere(tmp_path, ())
    assert abs(res["balloon"][0]["error"]) < 0.02
    assert abs(res["laplace"][0]["laplace"]) < 0.01
    assert res["energy"]["max_error_over_peak_ke"] < 0.005
    c = res["compression"]
    assert all(c[k]["leaked"] == 0 for k in c if k.startswith("bi "))
    for heading in ("Balloon", "Laplace", "Energy", "Pressed", "Convergence", "Containment"):
        assert f"**{heading}" in md, heading
    assert "nan" not in md
    assert (tmp_path / "compression.csv").exists()


@pytest.mark.slow
def test_the_sphere_figures_of_the_pressed_cells_gap_run_small(tmp_path, monkeypatch):
    """`sphere-contact` (one case, on a 36 um cell) and `sphere-pressure` (its own 62 um
    cell: the reference finds no solution for a 36 um uni-phasic one, and says so before
    any run): each writes its results; the layer positive, the wall load, the sap's
    pressures and the volumes positive and ordered by strain, the sap's skin above its
    interior."""
    from turgor.experiments import sphere

    monkeypatch.setattr(sphere, "PRESS_DIAMETER", 36e-6)
    res = sphere.contact_radius(tmp_path / "contact", (), sphere.CONTACT_CASES[:1])
    case = res[sphere.CONTACT_CASES[0][0]]
    assert case["leaked"] == 0 and case["layer_turgid_m"] > 0
    assert len(case["force_N"]) == len(sphere.PRESS_STRAINS)
    monkeypatch.setattr(sphere, "PRESS_DIAMETER", 62e-6)
    case = sphere.PRESSURE_CASES[0]
    res = sphere.pressure_deficit(tmp_path / "pressure", (), [case])[case[0]]
    rows = res["rows"]
    assert res["leaked"] == 0 and rows[0]["strain"] == 0.0
    assert [r["strain"] for r in rows] == sorted(r["strain"] for r in rows)
    for r in rows:
        assert r["turgor"] > 0 and r["interior_pressure"] > 0 and r["skin_particles"] > 0
        # the first layer the contact holds stands above the interior (docs/model.md 6)
        assert r["skin_pressure"] > r["interior_pressure"]
        assert 0.8 < r["volume_ratio"] <= 1.0 and r["layer_m"] > 0
    for r in rows[1:]:
        assert r["contact_area"] > 0 and 0.8 < r["theory_volume_ratio"] <= 1.0
    assert len(res["hold"]) == sphere.HOLD[0] and all(h["force"] > 0 for h in res["hold"])
    assert (tmp_path / "contact" / "results.json").exists()
    assert (tmp_path / "pressure" / "results.json").exists()


@pytest.mark.slow
def test_the_sphere_drain_runs_small(tmp_path):
    """`sphere-drain` on a 30 um cell at 3 um with a 5 um hole: the sap escapes and the
    turgor falls; the hole keeps its area; the law's outflow through the narrower
    aperture is the smaller; the results are written."""
    from turgor.experiments import sphere

    res = sphere.hole_drain(tmp_path, sphere.SMALL, (5e-6,))["5 um"]
    rows = res["rows"]
    assert res["removed_triangles"] > 0 and len(rows) >= 2
    assert rows[-1]["turgor"] < 0.5 * rows[0]["turgor"]
    assert rows[-1]["escaped_kg"] > 0 and all(r["aperture"] > 0 for r in rows)
    assert 0 < rows[0]["predicted_narrow"] < rows[0]["predicted"]
    assert 0 < res["ratio_to_half"] < res["ratio_to_half_narrow"]
    assert (tmp_path / "results.json").exists()
