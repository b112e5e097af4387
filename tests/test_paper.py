"""turgor paper: the figure-by-figure report, its verdicts, reuse of finished work, and
the quick reproduction that CI runs on every change."""

import json
import os
import re

import numpy as np
import pytest

from turgor import paper
from turgor.cli import main
from turgor.config import ConfigError

VERDICT_LINE = re.compile(r"^- \*\*(holds|does not hold|not measurable)\*\*: .+ \(.+\)$")


def test_figure_names_and_aliases():
    assert paper.figure_names()[:2] == ["fig2a", "fig2b"]
    assert [f.name for f in paper.select(["fig4"])] == ["fig3"]
    assert [f.name for f in paper.select(["fig9", "fig2a"])] == ["fig2a", "fig9"]  # paper order
    assert len(paper.select([])) == len(paper.FIGURES)
    with pytest.raises(ConfigError, match="'fig99'.*fig2a"):
        paper.select(["fig99"])


def test_an_unknown_figure_exits_2_and_writes_nothing(tmp_path, capsys):
    assert main(["paper", "fig99", "--out", str(tmp_path / "p")]) == 2
    assert "fig99" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


def test_claim_values_map_to_the_three_verdicts():
    v = paper._bool_verdict
    assert v("c", True, "m").verdict == paper.HOLDS
    assert v("c", False, "m").verdict == paper.FAILS
    assert v("c", [True, True], "m").verdict == paper.HOLDS
    mixed = v("c", [True, False, False], "m")
    assert mixed.verdict == paper.FAILS and "holds for 1 of 3" in mixed.measured
    none = v("c", None, "m", "no wall broke")
    assert none.verdict == paper.NOT_MEASURABLE and none.measured == "no wall broke"
    assert v("c", [True, None], "m").verdict == paper.NOT_MEASURABLE
    assert paper._pct(float("nan")) == "n/a" and paper._pct(0.1234) == "12.34 %"


def test_curvature_is_zero_for_a_straight_force_curve():
    straight = {"force_at_20pct_mN": 1.0, "force_at_30pct_mN": 2.0, "force_at_40pct_mN": 3.0}
    assert paper._curvature(straight) == pytest.approx(0.0)
    bent = {"force_at_20pct_mN": 1.0, "force_at_30pct_mN": 2.0, "force_at_40pct_mN": 5.0}
    assert paper._curvature(bent) == pytest.approx(0.5)
    assert paper._curvature({"force_at_20pct_mN": 1.0}) is None


def test_a_large_png_is_made_small(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(12, 10), dpi=150)
    ax.imshow(np.random.default_rng(0).random((400, 400)))
    src = tmp_path / "big.png"
    fig.savefig(src)
    plt.close(fig)
    assert src.stat().st_size > paper.MAX_PNG_BYTES
    dst = paper.small_png(src, tmp_path / "small.png")
    assert dst.stat().st_size <= paper.MAX_PNG_BYTES


def test_the_quick_paper_writes_a_whole_report_and_reuses_its_work(tmp_path):
    out = tmp_path / "paper"
    info = paper.reproduce(out, quick=True, say=lambda s: None)
    assert not any(s["error"] for s in info["sets"].values()), info["sets"]
    md = (out / "report.md").read_text()
    for fig in paper.FIGURES:
        assert f"## {fig.title}" in md
    verdicts = [line for line in md.splitlines() if line.startswith("- **")]
    assert verdicts and all(VERDICT_LINE.match(line) for line in verdicts), verdicts
    counts = re.search(r"Verdicts: (\d+) hold, (\d+) do not hold, (\d+) not measurable", md)
    assert sum(map(int, counts.groups())) == len(verdicts)
    # the data the paper compares with are not here: said so, not faked
    assert "not measurable**: the bi-phasic wall matches the compressed tomato cell" in md
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == md.count("![")
    assert "src='http" not in html and 'src="http' not in html  # reads offline
    pngs = list((out / "figures").glob("*.png"))
    assert len(pngs) == md.count("![")
    assert all(p.stat().st_size <= paper.MAX_PNG_BYTES for p in pngs)
    # a run two sets need runs once: fig9 and fig10 share the dense mu0 rupture impact
    sets = {n: out / "sets" / os.path.basename(d["folder"]) for n, d in info["sets"].items()}
    shared = [os.path.realpath(sets[s] / "dense_1mu0") for s in ("fig9", "fig10")]
    assert shared[0] == shared[1] and shared[0].startswith(str((out / "runs").resolve()))
    # made again: every set is read back, the report rewritten from the same results
    again = paper.reproduce(out, quick=True, say=lambda s: None)
    assert all(s["read_back"] for s in again["sets"].values())
    # ... and keeps how long each set took when it ran
    assert [s["wall_time_s"] for s in again["sets"].values()] == [
        s["wall_time_s"] for s in info["sets"].values()
    ]
    assert (
        f"fig9 read back (ran {info['sets']['fig9']['wall_time_s']:.0f} s)"
        in (out / "report.md").read_text()
    )
    md2 = (out / "report.md").read_text()
    assert [line for line in md2.splitlines() if line.startswith("- **")] == verdicts
    assert json.loads((out / "paper.json").read_text())["quick"] is True


def test_an_interrupted_run_stops_the_reproduction_with_exit_130(tmp_path, monkeypatch, capsys):
    import turgor.run
    from turgor.experiments import tissue

    monkeypatch.setattr(turgor.run, "run_scenario", lambda *a, **k: {"status": "interrupted"})
    with pytest.raises(KeyboardInterrupt, match="interrupted"):
        tissue.run_one(tissue.tissue_scenario("impact"), tmp_path / "r")
    monkeypatch.setattr(turgor.run, "run_scenario", lambda *a, **k: {"status": "failed"})
    with pytest.raises(RuntimeError, match="run ended failed"):
        tissue.run_one(tissue.tissue_scenario("impact"), tmp_path / "r")

    def stopped(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(paper, "reproduce", stopped)
    assert main(["paper", "fig9", "--out", str(tmp_path / "p")]) == 130
    assert "the same command continues it" in capsys.readouterr().err
