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
from turgor.paper import claims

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


def test_a_bad_override_exits_2_and_writes_nothing(tmp_path, capsys):
    args = ["paper", "fig6", "--out", str(tmp_path / "p"), "--set", "plates.spring_limit=0.9"]
    assert main(args) == 2
    assert "plates.spring_limit = 0.9" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()
    # valid for the impacts, not for the wall-rupture runs that Fig 9 needs
    args = ["paper", "fig9", "--out", str(tmp_path / "p"), "--set", "plates.spring_limit=0.4"]
    assert main(args) == 2
    assert "failure.wall_rupture = true" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


def test_an_override_keys_the_tissue_sets_and_reaches_their_runs(tmp_path):
    """``turgor paper --set``: the tissue set runs with the key changed, in a folder of
    its own beside the default one, and the report says so."""
    out = tmp_path / "paper"
    plain = paper.reproduce(out, ["fig3"], quick=True, say=lambda s: None)
    info = paper.reproduce(
        out, ["fig3"], quick=True, say=lambda s: None, overrides=["inflation.turgor=120e3"]
    )
    assert info["overrides"] == ["inflation.turgor=120e3"]
    a, b = (os.path.basename(i["sets"]["fig3-4"]["folder"]) for i in (plain, info))
    assert a != b and (out / "sets" / a / "results.json").exists()

    def target(folder):
        summary = json.loads((out / "sets" / folder / "inflate_dense" / "summary.json").read_text())
        return summary["target_turgor"]

    assert (target(a), target(b)) == (150e3, 120e3)
    md = (out / "report.md").read_text()
    assert "`turgor paper --quick --set inflation.turgor=120e3`" in md
    assert "Every run of the tissue sets (Fig 3-6, 8-13) with `inflation.turgor=120e3`" in md


def test_claim_values_map_to_the_three_verdicts():
    v = claims._bool_verdict
    assert v("c", True, "m").verdict == paper.HOLDS
    assert v("c", False, "m").verdict == paper.FAILS
    assert v("c", [True, True], "m").verdict == paper.HOLDS
    mixed = v("c", [True, False, False], "m")
    assert mixed.verdict == paper.FAILS and "holds for 1 of 3" in mixed.measured
    none = v("c", None, "m", "no wall broke")
    assert none.verdict == paper.NOT_MEASURABLE and none.measured == "no wall broke"
    assert v("c", [True, None], "m").verdict == paper.NOT_MEASURABLE
    assert claims._pct(float("nan")) == "n/a" and claims._pct(0.1234) == "12.34 %"


def test_report_counts_are_printed_whole_and_measures_to_three_digits():
    assert claims._num(2708) == "2708"  # a count of cracked bonds, not 2.71e+03
    assert claims._num(np.int64(43)) == "43"
    assert claims._num(7.582205) == "7.58"
    assert claims._num(None) == "n/a"


def test_curvature_is_zero_for_a_straight_force_curve():
    straight = {"force_at_20pct_mN": 1.0, "force_at_30pct_mN": 2.0, "force_at_40pct_mN": 3.0}
    assert claims._curvature(straight) == pytest.approx(0.0)
    bent = {"force_at_20pct_mN": 1.0, "force_at_30pct_mN": 2.0, "force_at_40pct_mN": 5.0}
    assert claims._curvature(bent) == pytest.approx(0.5)
    assert claims._curvature({"force_at_20pct_mN": 1.0}) is None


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
    # the quasi-static presses say how far they are from the rate-converged curve
    assert "| 1 m/s against the rate-converged 0.2 m/s (dense, mu0) | stress differs by" in md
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
    # side by side in two one-thread processes: the same numbers (the engine's results
    # do not depend on its thread count)
    par = tmp_path / "par"
    info2 = paper.reproduce(par, ["fig12"], quick=True, say=lambda s: None, jobs=2)
    assert info2["jobs"] == 2 and not any(s["error"] for s in info2["sets"].values())
    for name in ("fig3-4", "fig12"):
        assert _numbers(par, name) == _numbers(out, name), name
    # one at a time the sets' times add up; side by side their spans overlap, so the
    # report gives no sum
    assert "; the sets took " in md2
    header = (par / "report.md").read_text()
    assert "; the sets took " not in header and "fig12 " in header and " side by side" in header
    assert all(s["beside_other_sets"] for s in info2["sets"].values())


def _numbers(out, name):
    """A set's results.json less what differs between runs of the same scenario (wall
    times, the paths of the files it made)."""

    def drop(x):
        if isinstance(x, dict):
            keep = {k: v for k, v in x.items() if "wall_time" not in k and k != "turgid_state"}
            return {k: drop(v) for k, v in keep.items()}
        return [drop(v) for v in x] if isinstance(x, list) else x

    (folder,) = (out / "sets").glob(f"{name}-*")
    return drop(json.loads((folder / "results.json").read_text()))


@pytest.mark.slow
def test_a_parallel_reproduction_stopped_by_a_signal_continues_to_the_same_numbers(tmp_path):
    """``--jobs 2`` stopped by SIGINT while its workers run (exit 130, their runs
    checkpointed), then the same command: the numbers of a run without the stop."""
    import signal
    import subprocess
    import sys
    import time

    args = [sys.executable, "-m", "turgor.cli", "paper", "fig12", "--quick", "--jobs", "2"]
    stopped = tmp_path / "stopped"
    proc = subprocess.Popen([*args, "--out", str(stopped)], stderr=subprocess.PIPE, text=True)

    def pressing() -> bool:
        """An impact's press has begun. A quick press lasts a few seconds, and its
        folder appears just before it when the turgid tissues are cached, so a fixed
        wait after the folder appears can miss it."""
        logs = (stopped / "runs").glob("tissue-impact-*/run.log")
        return any("press: started" in log.read_text() for log in logs)

    deadline = time.time() + 300
    while time.time() < deadline and not pressing():
        time.sleep(0.05)
    assert pressing(), "no impact began within 300 s"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err[-2000:]
    statuses = [
        json.loads((d / "summary.json").read_text())["status"]
        for d in (stopped / "runs").glob("tissue-impact-*")
    ]
    assert "interrupted" in statuses, statuses
    assert subprocess.run([*args, "--out", str(stopped)], capture_output=True).returncode == 0
    straight = tmp_path / "straight"
    assert subprocess.run([*args[:-2], "--out", str(straight)], capture_output=True).returncode == 0
    assert _numbers(stopped, "fig12") == _numbers(straight, "fig12")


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


def test_the_help_examples_are_valid_for_every_set(capsys):
    """The ``--set`` example in ``turgor paper --help`` is accepted by every figure set's
    tissue runs, and ``turgor --help`` is plain text (no reST roles)."""
    with pytest.raises(SystemExit):
        main(["paper", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    example = re.search(r"e\.g\. (\S+=\S+)", text).group(1)
    paper.runner.check_overrides([example], [s for f in paper.FIGURES for s in f.sets])
    with pytest.raises(SystemExit):
        main(["--help"])
    assert ":mod:" not in capsys.readouterr().out
