"""Parameter sweeps (turgor sweep): validation before anything runs, the results table,
a real dask scheduler with two worker processes, a failing case, restarts."""

import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import turgor
from turgor.cli import main
from turgor.config import ConfigError
from turgor.sweeps import read_sweep, resolve_cases, run_case

SMALL_CELL = """base = "circle-inflate"
[set]
"cell.size" = 40e-6
"cell.wall_particles" = 32
"cell.fluid_particles" = 60
"""


def _write(tmp_path: Path, text: str) -> Path:
    f = tmp_path / "sweep.toml"
    f.write_text(text)
    return f


def test_a_grid_is_every_combination_in_file_order(tmp_path):
    spec = read_sweep(
        _write(
            tmp_path,
            SMALL_CELL + '[grid]\n"inflation.turgor" = [1e5, 2e5]\n"wall.B" = [0.0, 0.5, 0.9]\n',
        )
    )
    assert len(spec.cases) == 6
    assert spec.cases[0] == {"inflation.turgor": 1e5, "wall.B": 0.0}
    assert spec.cases[-1] == {"inflation.turgor": 2e5, "wall.B": 0.9}
    cases = resolve_cases(spec, threads_per_run=1)
    assert len({c.folder for c in cases}) == 6
    assert all("engine" in c.scenario_toml and "threads = 1" in c.scenario_toml for c in cases)
    # the folder is named by the values and the resolved scenario: another value, another run
    assert cases[0].folder.startswith("turgor=100000.0_B=0.0-")
    # ... less what shapes no result: other threads a run are the same run
    two = resolve_cases(spec, threads_per_run=2)
    assert [c.folder for c in two] == [c.folder for c in cases]


@pytest.mark.parametrize(
    ("body", "named"),
    [
        (
            '[[cases]]\n"fluid.viscosity" = 1e-3\n[[cases]]\n"fluid.viscosity" = -2.0\n',
            "case 1 (fluid.viscosity=-2.0): fluid.viscosity = -2.0",
        ),
        ('[grid]\n"fluid.nonsense" = [1, 2]\n', "fluid.nonsense"),
        ('[grid]\n"fluid.viscosity" = []\n', "non-empty list"),
        ('[grid]\n"fluid.viscosity" = [1e-3]\n[[cases]]\n"wall.B" = 0.0\n', "not both"),
        ('colour = "red"\n[grid]\n"fluid.viscosity" = [1e-3]\n', "colour: unknown key"),
    ],
)
def test_a_bad_case_exits_2_before_anything_runs(tmp_path, capsys, body, named):
    f = _write(tmp_path, SMALL_CELL + body)
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out)]) == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


def test_an_unknown_base_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="no-such-scenario"):
        read_sweep({"base": "no-such-scenario", "grid": {"wall.B": [0.0]}})


def test_a_case_that_raises_is_recorded_not_raised(tmp_path):
    row = run_case("not = [valid toml", str(tmp_path / "x"), {"wall.B": 0.0})
    assert row["status"] == "error" and "TOMLDecodeError" in row["error"]
    assert row["wall.B"] == 0.0


@pytest.fixture
def dask_cluster(tmp_path):
    """A dask scheduler and two worker processes started as a user would, on loopback."""
    sched_file = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "dask",
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--scheduler-file",
                str(sched_file),
                *common,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists():
            assert time.monotonic() < deadline, "the dask scheduler did not start"
            time.sleep(0.2)
        time.sleep(0.5)  # the file is written whole, but give it a moment
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "dask",
                        "worker",
                        "--scheduler-file",
                        str(sched_file),
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        *common,
                    ],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        address = json.loads(sched_file.read_text())["address"]
        from dask.distributed import Client

        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_a_sweep_runs_on_a_separate_scheduler_with_a_failing_case(tmp_path, dask_cluster, capsys):
    f = _write(
        tmp_path,
        SMALL_CELL
        + '[[cases]]\n"inflation.turgor" = 1e5\n'
        + '[[cases]]\n"inflation.turgor" = 2e5\n'
        + '[[cases]]\n"inflation.turgor" = 2e5\n"inflation.max_time" = 1e-7\n',  # cannot converge
    )
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--scheduler", dask_cluster]) == 1
    table = pd.read_csv(out / "results.csv")
    assert list(table["case"]) == [0, 1, 2]
    assert list(table["status"]) == ["completed", "completed", "not_converged"]
    assert "did not converge" in table["error"][2]
    assert table["final_mean_turgor"][0] == pytest.approx(1e5, rel=0.02)
    assert table["final_mean_turgor"][1] == pytest.approx(2e5, rel=0.02)
    assert (table["case_wall_time_s"] > 0).all()
    pq = pd.read_parquet(out / "results.parquet")
    assert list(pq["status"]) == list(table["status"])
    assert pq["inflation.turgor"].tolist() == [1e5, 2e5, 2e5]
    for folder in table["folder"]:
        assert (Path(folder) / "summary.json").exists()
    assert (out / "sweep.png").stat().st_size > 10_000
    # started again: every run is read back, none is run again
    stamps = [(Path(d) / "summary.json").stat().st_mtime_ns for d in table["folder"]]
    capsys.readouterr()
    again = turgor.sweep(f, out, scheduler=dask_cluster, progress=True)
    assert "read back" in capsys.readouterr().out
    assert [(Path(d) / "summary.json").stat().st_mtime_ns for d in again["folder"]] == stamps
    assert list(again["status"]) == list(table["status"])


def test_the_python_api_takes_a_dict_and_a_local_cluster(tmp_path):
    spec = {
        "base": "circle-inflate",
        "set": {"cell.size": 40e-6, "cell.wall_particles": 32, "cell.fluid_particles": 60},
        "grid": {"inflation.turgor": [1.5e5]},
    }
    table = turgor.sweep(spec, tmp_path / "out", workers=1, progress=False)
    assert isinstance(table, pd.DataFrame) and table["status"].tolist() == ["completed"]
    with pytest.raises(ConfigError, match="workers = 9"):
        turgor.sweep(spec, tmp_path / "o2", workers=9, progress=False)
