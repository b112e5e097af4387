"""The command line: a real run writes its documented outputs; bad input exits 2 and
leaves nothing behind."""

import csv
import json
import subprocess
import sys

import pytest

from turgor.cli import main

BROKEN = [  # (file text, what the message must name)
    ('protocol = "inflate"\n[fluid]\nviscosity = -2.0\n', "fluid.viscosity"),
    ("[cell]\nfluid_particles = 0\n", "cell.fluid_particles"),
    ('[cell]\nshape = "triangle"\n', "cell.shape"),
    ("[wall]\nB = nan\n", "wall.B"),
    ("[wal]\nB = 0.5\n", "wal"),
    ("[cell]\nsize = 1e-6\nwall_particles = 100\nfluid_particles = [1]\n", "cell.fluid_particles"),
    ("this is = not toml [", "not valid TOML"),
    ("[plates]\nmax_strain = 1.5\n", "plates.max_strain"),
    ('protocol = "impact"\n[plates]\nspeed = -5.0\n', "plates.speed"),
    ('[output]\nsnapshot_strains = "0.1"\n', "output.snapshot_strains"),
    ("[output]\nsnapshot_strains = [0.1, 2.0]\n", "output.snapshot_strains"),
    ('protocol = "cavity"\n[cavity]\nresolution = 2\n', "cavity.resolution"),
    ('protocol = "crush"\n', "protocol"),
    ("seed = 1.5\n", "seed"),
    ('[cell]\nsize = "5 m/s"\n', "cell.size"),
]


@pytest.mark.parametrize("text,key", BROKEN)
def test_broken_scenario_exits_2_and_writes_nothing(tmp_path, capsys, text, key):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "run"
    assert main(["run", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("turgor: error: ") and "Traceback" not in err
    assert key in err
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
        "final_mean_turgor",
        "leaked_fluid_particles",
        "provenance",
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
        "turgor",
        "eos_pressure",
        "wall_tension",
        "max_stretch",
    ):
        assert col in rows[0]
    assert float(rows[0]["turgor"]) == pytest.approx(200e3, rel=0.02)
    assert (out / "cell.png").stat().st_size > 10_000
    assert (out / "scenario.toml").read_text().count("[fluid]") == 1


SMALL = [
    "--set",
    "cell.shape=circle",
    "--set",
    "cell.size=40e-6",
    "--set",
    "cell.wall_particles=32",
    "--set",
    "cell.fluid_particles=60",
]


def test_compress_run_writes_press_outputs_and_reuses_turgid_state(tmp_path, capsys):
    first = tmp_path / "a"
    args = [
        "run",
        "cell-compress",
        *SMALL,
        "--set",
        "plates.max_strain=0.05",
        "--set",
        "plates.speed=1.0",
        "--set",
        "output.snapshot_strains=[0.02]",
        "--set",
        "inflation.cache=false",
    ]
    assert main([*args, "--out", str(first)]) == 0
    rows = list(csv.DictReader((first / "timeseries.csv").open()))
    for col in (
        "time",
        "strain",
        "gap",
        "force_top",
        "force_bottom",
        "stress",
        "mean_turgor",
        "kinetic_energy",
        "ke_ratio",
    ):
        assert col in rows[0]
    assert float(rows[-1]["strain"]) >= 0.05
    tex = list(csv.DictReader((first / "texture.csv").open()))
    assert float(tex[-1]["displacement_mm"]) == pytest.approx(
        float(rows[-1]["strain"])
        * json.loads((first / "summary.json").read_text())["initial_gap"]
        * 1e3,
        rel=1e-6,
    )
    for png in ("force_strain.png", "snapshot_002.0.png", "snapshot_final.png", "inflation.png"):
        assert (first / png).stat().st_size > 10_000
    summary = json.loads((first / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["max_strain"] >= 0.05
    # second run from the first one's turgid state: no inflation
    second = tmp_path / "b"
    turgid = str(first / "turgid_state.npz")
    assert main([*args, "--out", str(second), "--turgid", turgid]) == 0
    s2 = json.loads((second / "summary.json").read_text())
    assert s2["inflation"] == "reused" and not (second / "inflation.csv").exists()
    assert s2["turgid_mean_turgor"] == pytest.approx(summary["turgid_mean_turgor"])
    # a turgid state from other physics is refused with exit 2, before any output
    third = tmp_path / "c"
    bad = [*args, "--set", "wall.B=0", "--out", str(third), "--turgid", turgid]
    capsys.readouterr()
    assert main(bad) == 2
    assert "--turgid" in capsys.readouterr().err and not third.exists()


def test_cavity_run_writes_normalised_centrelines(tmp_path):
    out = tmp_path / "cav"
    code = main(
        [
            "run",
            "cavity-re1",
            "--out",
            str(out),
            "--set",
            "cavity.duration=0.3",
            "--set",
            "cavity.average_from=0.5",
        ]
    )
    assert code == 0
    u = list(csv.DictReader((out / "centerline_u.csv").open()))
    v = list(csv.DictReader((out / "centerline_v.csv").open()))
    assert list(u[0]) == ["y", "u"] and list(v[0]) == ["x", "v"]
    ys = [float(r["y"]) for r in u]
    assert min(ys) > 0 and max(ys) < 1 and len(ys) == 22
    assert float(u[-1]["u"]) > 0.3  # the lid drags the top layer
    summary = json.loads((out / "summary.json").read_text())
    assert summary["leaked_fluid_particles"] == 0 and summary["samples"] > 0
    assert (out / "cavity.png").exists()


def test_eta_after_a_resume_is_at_the_pace_since_the_resume():
    """A resumed press has done part of its time before this process began: the ETA
    extrapolates what this process did in its own wall time, not the whole stage's
    progress over it (which read 94 s for 55 minutes left)."""
    import io
    import time
    from types import SimpleNamespace

    from turgor.config import PlatesConfig
    from turgor.output.writers import RunLog
    from turgor.protocols.press import Press

    stage = Press(PlatesConfig(max_strain=0.25))
    stage.gap0 = 100e-6
    stage.records = [{"strain": 0.1, "time": 40e-6, "press_time": 40e-6}]  # checkpointed
    state, model = SimpleNamespace(step=5000), SimpleNamespace(n_particles=9)
    eng = SimpleNamespace(state=state, model=model, threads=1)
    log = RunLog(None, "x", interactive=False, every=0.0, stream=io.StringIO())
    log.begin_stage(stage, eng)
    stage.records.append({"strain": 0.11, "time": 41e-6, "press_time": 41e-6})  # 1 us in 10 s
    log._stage_t0 = time.perf_counter() - 10.0
    line = log.status_line(stage, {"time": 41e-6, "step": 6000, "strain": 0.11})
    target = stage.progress()[1]
    eta = float(line.split("ETA")[1].split("s")[0])
    assert eta == pytest.approx(10.0 * (target - 41e-6) / 1e-6, rel=1e-3)


def test_run_log_lines_on_a_terminal_and_off_it(tmp_path):
    """On a terminal: a status line rewritten in place; off it: plain lines, in run.log
    too."""
    import io

    from turgor.config import PlatesConfig
    from turgor.output.writers import RunLog
    from turgor.protocols.press import Press

    stage = Press(PlatesConfig(max_strain=0.25))
    stage.gap0 = 100e-6
    stage.records = [{"strain": 0.1, "time": 2e-6, "press_time": 2e-6}]
    rec = {"time": 2e-6, "step": 1000, "strain": 0.1, "mean_turgor": 2e5}
    tty = io.StringIO()
    loud = RunLog(None, "x", interactive=True, every=3600, stream=tty)
    loud.live.seconds = 0.0
    loud.record(stage, {**rec, "step": 0}, None)
    loud.record(stage, rec, None)
    text = tty.getvalue()
    assert "\r" in text and "strain  10.0 %" in text and "ETA" in text and "200.0 kPa" in text
    plain = io.StringIO()
    log = RunLog(tmp_path / "run.log", "x", interactive=False, every=0.0, stream=plain)
    log.record(stage, rec, None)
    log.close()
    assert "\r" not in plain.getvalue() and "strain  10.0 %" in plain.getvalue()
    assert "strain  10.0 %" in (tmp_path / "run.log").read_text()


def test_tissue_rate_check_takes_viscosities_and_slow_by(tmp_path, monkeypatch, capsys):
    """``--viscosities 1,100 --slow-by 5`` reach the rate check (both speeds at each
    viscosity); bad values and other figures are refused with exit 2."""
    from turgor.experiments import registry

    seen = {}

    def fake(out, **kwargs):
        seen.update(kwargs)
        return {}

    desc = registry.FIGURES["tissue-rate-check"][1]
    monkeypatch.setitem(registry.FIGURES, "tissue-rate-check", (fake, desc))
    out = str(tmp_path / "rc")
    args = ["figure", "tissue-rate-check", "--out", out]
    assert main([*args, "--viscosities", "1,100", "--slow-by", "5"]) == 0
    assert seen == {"factors": (1, 100), "slow_factors": (1, 100), "slow_by": 5.0}
    for bad in (["--viscosities", "1,x"], ["--viscosities", "0"], ["--slow-by", "1"]):
        assert main([*args, *bad]) == 2
        assert bad[0] in capsys.readouterr().err
    assert main(["figure", "fig6", "--out", out, "--viscosities", "1"]) == 2
    assert "tissue-rate-check" in capsys.readouterr().err
