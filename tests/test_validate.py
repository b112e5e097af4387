"""The documented validation figures are what the code gives: ``turgor validate``
regenerates the tables of docs/validation.md; the slow test fails when they drift."""

from pathlib import Path

import pytest

from turgor.experiments import validate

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
