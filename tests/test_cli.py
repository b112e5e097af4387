"""The command line: a real run writes its documented outputs; bad input exits 2 and
leaves nothing behind."""

import csv
import json
import subprocess
import sys

import pytest

from turgor.cli import main

BROKEN = [
    'protocol = "inflate"\n[fluid]\nviscosity = -1.0\n',
    "[cell]\nfluid_particles = 0\n",
    '[cell]\nshape = "triangle"\n',
    "[wall]\nB = nan\n",
    "[wal]\nB = 0.5\n",
    "[cell]\nsize = 1e-6\nwall_particles = 100\nfluid_particles = [1]\n",
    "this is = not toml [",
]


@pytest.mark.parametrize("text", BROKEN)
def test_broken_scenario_exits_2_and_writes_nothing(tmp_path, capsys, text):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "run"
    assert main(["run", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("turgor: error: ") and "Traceback" not in err
    assert not out.exists()


def test_bad_override_exits_2(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "cell-inflate", "--out", str(out), "--set", "cell.depth=-3"]) == 2
    assert "cell.depth = -3" in capsys.readouterr().err
    assert not out.exists()


def test_scenarios_lists_builtins(capsys):
    assert main(["scenarios"]) == 0
    assert "cell-inflate" in capsys.readouterr().out


def test_cell_inflate_writes_documented_outputs(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "turgor.cli", "run", "circle-inflate", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    for key in (
        "status",
        "n_particles",
        "n_steps",
        "dt",
        "wall_time_s",
        "particle_steps_per_s",
        "mean_turgor",
        "leaked_fluid_particles",
    ):
        assert key in summary
    assert summary["status"] == "completed"
    assert summary["leaked_fluid_particles"] == 0
    assert summary["n_particles"] == 600
    rows = list(csv.DictReader((out / "cells.csv").open()))
    assert len(rows) == 1
    for col in (
        "cell",
        "x",
        "y",
        "area",
        "perimeter",
        "depth",
        "pressure",
        "wall_tension",
        "max_stretch",
    ):
        assert col in rows[0]
    assert float(rows[0]["pressure"]) == pytest.approx(200e3, rel=0.02)
    assert (out / "cell.png").stat().st_size > 10_000
    assert (out / "scenario.toml").read_text().count("[fluid]") == 1
