"""The run lifecycle: interrupts, checkpoints and resume, the output folder, bad input
that never reaches a traceback, provenance, and compiled code that is never stale."""

import csv
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import TINY_TISSUE

from turgor.cli import main
from turgor.config import load_scenario
from turgor.run import run_scenario

SMALL = [
    "cell.shape=circle",
    "cell.size=40e-6",
    "cell.wall_particles=32",
    "cell.fluid_particles=60",
]
PRESS = [
    *SMALL,
    "plates.max_strain=0.08",
    "plates.speed=0.5",
    "output.checkpoint_interval=0",
    "inflation.cache=false",
]
# summary entries that differ between an interrupted-and-resumed and a straight run
SESSION_KEYS = {
    "provenance",
    "wall_time_s",
    "wall_time_total_s",
    "stepping_wall_time_s",
    "particle_steps_per_s",
    "steps_run",
    "resumed_from_step",
}


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "turgor.cli", *args]


def _sets(keys: list[str]) -> list[str]:
    return [x for k in keys for x in ("--set", k)]


def _rows(path: Path) -> int:
    try:
        return max(0, len(path.read_text().splitlines()) - 1)
    except OSError:
        return 0


def _same_outputs(a: Path, b: Path) -> None:
    for f in sorted(a.glob("*.csv")):
        assert f.read_bytes() == (b / f.name).read_bytes(), f.name
    if (a / "turgid_state.npz").exists():
        ta, tb = np.load(a / "turgid_state.npz"), np.load(b / "turgid_state.npz")
        for k in ta.files:
            assert np.array_equal(ta[k], tb[k]), k
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    for k in set(sa) | set(sb):
        if k == "units":  # the map of the keys each holds: alike but for the session's
            ua, ub = ({u: x for u, x in d[k].items() if u not in SESSION_KEYS} for d in (sa, sb))
            assert ua == ub
        elif k not in SESSION_KEYS:
            assert sa.get(k) == sb.get(k), k


@pytest.fixture(scope="module")
def straight_run(tmp_path_factory):
    """The uninterrupted reference of the press scenario used below."""
    out = tmp_path_factory.mktemp("straight") / "run"
    summary = run_scenario(load_scenario("cell-compress", PRESS), out, progress=False)
    assert summary["status"] == "completed"
    return out


def test_resume_after_kill_9_at_a_random_step_gives_the_same_outputs(tmp_path, straight_run):
    """kill -9 at a random record (checkpoint at every record), then --resume: every
    CSV is byte for byte the uninterrupted run's, the turgid state and the summary's
    physics too."""
    total = _rows(straight_run / "inflation.csv") + _rows(straight_run / "timeseries.csv")
    k = random.Random(os.urandom(8)).randrange(3, total - 2)
    out = tmp_path / "run"
    proc = subprocess.Popen(
        _cli("run", "cell-compress", "--out", str(out), *_sets(PRESS)),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    t_end = time.monotonic() + 120
    while time.monotonic() < t_end and proc.poll() is None:
        done = _rows(out / "inflation.csv") + _rows(out / "timeseries.csv")
        if done >= k:
            break
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert json.loads((out / "summary.json").read_text())["status"] == "running"
    res = subprocess.run(
        _cli("run", "cell-compress", "--out", str(out), "--resume", *_sets(PRESS)),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    _same_outputs(straight_run, out)
    assert not (out / "checkpoint.npz").exists()


TISSUE = [*TINY_TISSUE, "output.checkpoint_interval=0", "output.cells_every=1"]


@pytest.mark.parametrize("scenario", ["tissue-impact", "tissue-impact-rupture"])
def test_a_tissue_impact_killed_half_way_resumes_to_the_same_outputs(tmp_path, scenario):
    """The tissue's state (lamella bonds, plates, neighbour list; with rupture, the broken
    bonds, the open cells and the turgid reference) survives kill -9 too: every CSV,
    per-cell series, break log and damage tables included, is byte for byte the
    uninterrupted run's."""
    turgid = tmp_path / "inflated"
    run_scenario(load_scenario("tissue-inflate", TISSUE), turgid, progress=False)
    args = [scenario, "--turgid", str(turgid / "turgid_state.npz"), *_sets(TISSUE)]
    straight = tmp_path / "straight"
    assert main(["run", *args, "--out", str(straight)]) == 0
    half = _rows(straight / "timeseries.csv") // 2
    out = tmp_path / "run"
    proc = subprocess.Popen(
        _cli("run", *args, "--out", str(out)), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    t_end = time.monotonic() + 120
    while time.monotonic() < t_end and proc.poll() is None:
        if _rows(out / "timeseries.csv") >= half:
            break
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert json.loads((out / "summary.json").read_text())["status"] == "running"
    assert 0 < _rows(out / "timeseries.csv") < 2 * half
    res = subprocess.run(
        _cli("run", *args, "--out", str(out), "--resume"), capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    assert json.loads((out / "summary.json").read_text())["resumed_from_step"] > 0
    assert (out / "cells_timeseries.csv").exists()
    if scenario.endswith("rupture"):
        assert _rows(straight / "breaks.csv") > 0 and (out / "damage_cells.csv").exists()
    _same_outputs(straight, out)  # every CSV, cells_timeseries.csv among them


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_cleanly_and_the_run_resumes(tmp_path, straight_run, sig, code):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        _cli("run", "cell-compress", "--out", str(out), *_sets(PRESS)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    t_end = time.monotonic() + 120
    while time.monotonic() < t_end and _rows(out / "inflation.csv") < 5:
        time.sleep(0.005)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert "Traceback" not in err and "Segmentation" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["signal"] == sig.name
    assert (out / "checkpoint.npz").exists() and "--resume" in err
    assert "interrupted" in (out / "run.log").read_text()
    assert summary["wall_time_total_s"] == summary["wall_time_s"]
    assert main(["run", "cell-compress", "--out", str(out), "--resume", *_sets(PRESS)]) == 0
    _same_outputs(straight_run, out)
    # the total counts the first process up to its checkpoint, written at the signal a
    # moment before its summary
    after = json.loads((out / "summary.json").read_text())
    earlier = after["wall_time_total_s"] - after["wall_time_s"]
    assert summary["wall_time_s"] - 0.5 < earlier <= summary["wall_time_s"]


def test_a_ctrl_c_inside_the_step_waits_for_it_then_stops():
    """`sigint_deferred`: a SIGINT inside the block is held until the block ends, then
    raised; the default handler is back after it."""
    from turgor.engine.threads import sigint_deferred

    finished = False
    with pytest.raises(KeyboardInterrupt), sigint_deferred():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)  # the handler runs here: held, not raised
        finished = True
    assert finished and signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_figure_set_interrupted_stops_cleanly(tmp_path):
    """Ctrl-C during `turgor figure fig2b`'s presses: the set says it was interrupted and
    exits 130, rather than crashing in the compiled step (it exited 139 before
    engine/threads.py ``sigint_deferred``), and leaves no results."""
    out = tmp_path / "fig2b"
    proc = subprocess.Popen(
        _cli("figure", "fig2b", "--out", str(out)), stderr=subprocess.PIPE, text=True
    )
    time.sleep(10)  # past the imports: compiling or pressing
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted; run it again" in err and "Segmentation" not in err
    assert not (out / "results.json").exists()


def test_out_folder_rules(tmp_path, straight_run, capsys):
    args = ["run", "cell-compress", *_sets(PRESS)]
    a_file = tmp_path / "file"
    a_file.write_text("x")
    assert main([*args, "--out", str(a_file)]) == 2
    assert "is a file" in capsys.readouterr().err
    # a folder that holds a run: refused without a flag, and nothing changes
    done = tmp_path / "done"
    shutil.copytree(straight_run, done)
    before = (done / "summary.json").read_text()
    assert main([*args, "--out", str(done)]) == 2
    err = capsys.readouterr().err
    # a completed run cannot be continued: the hint names what can be done with it
    assert "completed run" in err and "--overwrite" in err and "--resume" not in err
    assert "load_run" in err and "another --out" in err
    assert (done / "summary.json").read_text() == before
    # --resume of a completed run does nothing and succeeds; --overwrite runs afresh
    assert main([*args, "--out", str(done), "--resume"]) == 0
    (done / "stale.txt").write_text("from before")
    assert main([*args, "--out", str(done), "--overwrite"]) == 0
    assert not (done / "stale.txt").exists()
    # a folder of other files is never cleared
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    assert main([*args, "--out", str(other), "--overwrite"]) == 2
    assert "not a turgor run" in capsys.readouterr().err
    assert (other / "notes.txt").read_text() == "mine"


HOLD = """
import sys
from pathlib import Path
from turgor.output.files import folder_lock
with folder_lock(Path(sys.argv[1])):
    print("held", flush=True)
    sys.stdin.readline()
"""


def test_a_folder_another_process_writes_into_is_refused(tmp_path, capsys):
    """A run, a reproduction and a sweep given a folder that another process holds stop
    at once with exit 2 and write nothing; once that process ends, the folder is free."""
    held = tmp_path / "held"
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(held)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        sweep_file = tmp_path / "sweep.toml"
        sweep_file.write_text('base = "circle-inflate"\n[grid]\n"seed" = [1, 2]\n')
        for args in (
            ["run", "cell-compress", *_sets(PRESS)],
            ["paper", "fig2a"],
            ["figure", "fig2a"],
            ["sweep", str(sweep_file)],
            ["validate", "--only", "inflation"],
        ):
            assert main([*args, "--out", str(held)]) == 2, args
            err = capsys.readouterr().err
            assert str(held) in err and "in use by another turgor process" in err, args
            assert list(held.iterdir()) == [], args
    finally:
        holder.communicate("\n", timeout=30)
    assert holder.returncode == 0
    # a folder the lock made and nothing filled is removed with the lock
    assert not held.exists()
    assert main(["paper", "fig2a", "--out", str(held)]) == 0
    assert (held / "report.md").exists()


@pytest.mark.parametrize(
    "command",
    [["paper", "fig2a"], ["figure", "fig2a"], ["sweep"], ["validate", "--only", "inflation"]],
)
def test_a_file_or_a_folder_of_other_files_is_refused(tmp_path, capsys, command):
    """``--out`` a file, or a folder of the user's files: exit 2, nothing written."""
    if command == ["sweep"]:
        sweep_file = tmp_path / "sweep.toml"
        sweep_file.write_text('base = "circle-inflate"\n[grid]\n"seed" = [1, 2]\n')
        command = ["sweep", str(sweep_file)]
    a_file = tmp_path / "file"
    a_file.write_text("x")
    assert main([*command, "--out", str(a_file)]) == 2
    assert "is a file" in capsys.readouterr().err
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    assert main([*command, "--out", str(mine)]) == 2
    assert "not a turgor" in capsys.readouterr().err
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]


def test_a_stopped_sweep_figure_set_may_be_its_out_again(tmp_path, capsys):
    """A sweep figure set killed before its results keeps only sweep/runs/<case>; the
    same ``--out`` is taken again (the sweep reads its finished runs back), not refused
    as a folder of other files. A bad --set then stops it, naming the key."""
    from turgor.experiments.bruise import SWEEP_FOLDER

    out = tmp_path / "set"
    case = out / SWEEP_FOLDER / "runs" / "structure=dense-0123"
    case.mkdir(parents=True)
    (case / "summary.json").write_text('{"status": "running"}')
    code = main(["figure", "bruise-susceptibility", "--out", str(out), "--set", "plates.nope=1"])
    err = capsys.readouterr().err
    assert code == 2
    assert "not a turgor" not in err and "nope" in err
    assert [p.name for p in out.iterdir()] == [SWEEP_FOLDER]


def test_validate_checks_its_docs_file_before_running(tmp_path, capsys):
    """``turgor validate --docs`` with a file that is missing, or lacks the block of a
    section it would run, stops at once (exit 2, the file and the block named), before
    hours of runs whose tables it could not write."""
    out = tmp_path / "out"
    missing = tmp_path / "absent.md"
    assert main(["validate", "--only", "inflation", "--out", str(out), "--docs", str(missing)]) == 2
    assert "absent.md" in capsys.readouterr().err
    docs = tmp_path / "docs.md"
    docs.write_text("<!-- validate:cavity -->\nold\n<!-- /validate:cavity -->\n")
    assert main(["validate", "--only", "inflation", "--out", str(out), "--docs", str(docs)]) == 2
    err = capsys.readouterr().err
    assert "docs.md" in err and "validate:inflation" in err
    assert not out.exists()


def test_a_file_system_that_cannot_lock_a_folder_runs_without_the_lock(tmp_path, monkeypatch):
    """Some NFS mounts refuse flock on a directory (EBADF): the lock is skipped, not an
    error; a lock held elsewhere (EWOULDBLOCK) is refused with the folder named."""
    import errno
    import fcntl

    from turgor.config import ConfigError
    from turgor.output.files import folder_lock

    def refuse(fd, op, code):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(fcntl, "flock", lambda fd, op: refuse(fd, op, errno.EBADF))
    with folder_lock(tmp_path / "nfs"):
        (tmp_path / "nfs" / "x").write_text("written")
    monkeypatch.setattr(fcntl, "flock", lambda fd, op: refuse(fd, op, errno.EWOULDBLOCK))
    with (
        pytest.raises(ConfigError, match="busy.*in use by another turgor process"),
        folder_lock(tmp_path / "busy"),
    ):
        pass
    assert not (tmp_path / "busy").exists()  # made by the refused call, removed again


def test_a_checkpoint_of_another_scenario_or_other_code_is_refused(tmp_path, capsys):
    from turgor.output.files import load_tree, save_tree

    out = tmp_path / "run"
    sc = load_scenario("cell-compress", PRESS)
    run_dir = out
    proc = subprocess.Popen(
        _cli("run", "cell-compress", "--out", str(run_dir), *_sets(PRESS)),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    t_end = time.monotonic() + 120
    while time.monotonic() < t_end and _rows(run_dir / "inflation.csv") < 5:
        time.sleep(0.005)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=120)
    assert (run_dir / "checkpoint.npz").exists()
    # another scenario: named key
    assert main(["run", "cell-compress", "--out", str(out), "--resume", *_sets(PRESS),
                 "--set", "wall.B=0.5"]) == 2  # fmt: skip
    assert "wall.B" in capsys.readouterr().err
    # other code: the checkpoint's code hash differs
    tree = load_tree(run_dir / "checkpoint.npz")
    tree["identity"]["code_hash"] = "0000000000000000"
    save_tree(run_dir / "checkpoint.npz", tree)
    assert main(["run", "cell-compress", "--out", str(out), "--resume", *_sets(PRESS)]) == 2
    assert "other code" in capsys.readouterr().err
    assert sc.name == "cell-compress"


BAD_INPUT = [  # (overrides, key the message must name)
    (["cell.fluid_particles=1e12"], "cell.fluid_particles"),
    (['cell.size="100 furlongs"'], "cell.size"),
    (["cell.wall_particles=5000000"], "cell.wall_particles"),
    (['plates.speed="5 km/s"'], "plates.speed"),
    (["cell.wall_particles=20"], "cell.wall_particles"),
    (["cell.fluid_particles=20000"], "cell.fluid_particles"),
]


@pytest.mark.parametrize("sets,key", BAD_INPUT)
def test_implausible_input_exits_2_naming_the_key(tmp_path, sets, key):
    out = tmp_path / "run"
    res = subprocess.run(
        _cli("run", "cell-impact", "--out", str(out), *_sets(sets)),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2, res.stderr
    assert res.stderr.startswith("turgor: error: ") and key in res.stderr
    assert "Traceback" not in res.stderr and not out.exists()


def test_turgid_reuse_ignores_threads_and_names_the_keys_that_differ(
    tmp_path, straight_run, capsys
):
    turgid = str(straight_run / "turgid_state.npz")
    args = ["run", "cell-compress", *_sets(PRESS), "--turgid", turgid]
    assert main([*args, "--out", str(tmp_path / "a"), "--set", "engine.threads=1"]) == 0
    capsys.readouterr()
    bad = [*args, "--out", str(tmp_path / "b"), "--set", "wall.B=0", "--set", "cell.depth=90e-6"]
    assert main(bad) == 2
    err = capsys.readouterr().err
    assert "wall.B" in err and "cell.depth" in err and not (tmp_path / "b").exists()


def test_a_turgid_file_from_before_the_modulus_was_stored_reports_none(tmp_path):
    """Turgid files written before 2026-12-21 hold no volumetric modulus: a run from one
    reports null moduli and an empty per-cell list, not numbers from elsewhere."""
    from turgor.protocols.inflate import modulus_summary
    from turgor.turgid import saved_modulus

    old, new = tmp_path / "old.npz", tmp_path / "new.npz"
    np.savez(old, shaped_by="{}")
    np.savez(new, shaped_by="{}", volumetric_modulus=np.array([2e5, np.nan, 4e5]))
    assert modulus_summary(saved_modulus(old)) == {
        "volumetric_modulus": None,
        "volumetric_modulus_min": None,
        "volumetric_modulus_max": None,
        "cell_volumetric_modulus": [],
    }
    got = modulus_summary(saved_modulus(new))  # a cell without a measurement is null
    assert got["volumetric_modulus"] == 3e5 and got["volumetric_modulus_max"] == 4e5
    assert got["cell_volumetric_modulus"] == [2e5, None, 4e5]


def test_a_turgid_file_from_before_the_integrator_key_counts_as_two_pass(tmp_path):
    """Files made before ``engine.integrator`` existed were inflated two-pass: they load
    for a two-pass run and are refused for a one-pass one, naming the key and 'two-pass'."""
    from turgor.config import ConfigError
    from turgor.run import build
    from turgor.turgid import keys_that_differ, load_turgid, shaping_keys

    sc = load_scenario("cell-compress")
    old = {k: v for k, v in shaping_keys(sc).items() if k != "engine.integrator"}
    assert keys_that_differ(old, sc) == []
    one = load_scenario("cell-compress", ["engine.integrator=one-pass"])
    assert keys_that_differ(old, one) == ["engine.integrator"]
    f = tmp_path / "old.npz"
    np.savez(f, shaped_by=json.dumps(old, sort_keys=True))
    with pytest.raises(ConfigError, match="engine.integrator = 'two-pass' there, 'one-pass'"):
        load_turgid(f, one, build(one))


def test_every_csv_of_a_run_parses_with_a_standard_reader(straight_run):
    for f in straight_run.glob("*.csv"):
        rows = list(csv.reader(f.open(newline="")))
        assert len(rows) >= (1 if f.name == "breaks.csv" else 2), f.name  # nothing broke
        assert {len(r) for r in rows} == {len(rows[0])}, f.name


def test_labels_with_commas_are_quoted(tmp_path):
    from turgor.experiments.common import write_curves

    curves = {"bi-phasic (A = 15, B = 0.9)": {"strain": np.array([0.1]), "f": np.array([2.0])}}
    write_curves(tmp_path / "c.csv", curves, ["strain", "f"])
    rows = list(csv.DictReader((tmp_path / "c.csv").open(newline="")))
    assert rows == [{"curve": "bi-phasic (A = 15, B = 0.9)", "strain": "0.1", "f": "2"}]


def test_contact_notes_say_when_contact_was_lost_and_regained():
    from turgor.protocols.press import contact_gaps, contact_notes, lost_contact

    strain = np.arange(0, 0.1, 0.01)
    force = np.array([0, 1, 1, 0, 0, 1, 1, 1, 0, 0], dtype=float)
    assert contact_gaps(strain, force, 0.0) == [
        (0.03, 0.05),
        (0.08, pytest.approx(np.nan, nan_ok=True)),
    ]
    notes = contact_notes(strain, force, "cell")
    assert len(notes) == 1  # one note, however often contact was lost
    assert notes[0].startswith("the cell left the bottom plate 2 times, over strain ")
    assert "0.0300-0.0500, 0.0800 to the end" in notes[0] and "did not come back" in notes[0]
    assert contact_notes(strain, np.ones(10)) == []
    recs = [
        {"strain": e, "force_bottom": f, "force_top": 1.0}
        for e, f in zip(strain, force, strict=True)
    ]
    gaps = lost_contact(recs)
    assert gaps["top"] == [] and gaps["bottom"][0] == (0.03, 0.05)


def test_trajectory_is_a_time_series_with_walls_and_plates(tmp_path):
    out = tmp_path / "run"
    sets = [*SMALL, "plates.max_strain=0.02", "plates.speed=1.0", "output.trajectory=true",
            "output.trajectory_every=20", "inflation.cache=false"]  # fmt: skip
    assert main(["run", "cell-compress", "--out", str(out), *_sets(sets)]) == 0
    root = ET.parse(out / "trajectory.pvd").getroot()
    sets_ = root.findall("./Collection/DataSet")
    times = [float(d.get("timestep")) for d in sets_]
    assert len(times) >= 3 and np.all(np.diff(times) > 0)
    import meshio

    last = meshio.read(out / sets_[-1].get("file"))
    kinds = last.point_data["kind"]
    lines = [c.data for c in last.cells if c.type == "line"]
    assert (kinds == 2).sum() == 4  # plate end points: the press frames show the plates
    assert sum(len(x) for x in lines) == 32 + 2  # 32 wall bonds + 2 plates
    assert list(last.point_data["id"][:92]) == list(range(92))
    first = meshio.read(out / sets_[0].get("file"))
    assert (first.point_data["kind"] == 2).sum() == 0  # inflation: no plates yet


def test_summary_records_provenance_and_version(straight_run, capsys):
    s = json.loads((straight_run / "summary.json").read_text())
    p = s["provenance"]
    for k in ("turgor_version", "code_hash", "numpy", "numba", "threads", "threading_layer",
              "cpu", "date"):  # fmt: skip
        assert p[k], k
    assert "git_commit" in p
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.startswith("turgor ")


def test_thread_count_follows_system_size():
    from turgor.engine.threads import MIN_PARTICLES_PER_THREAD, choose_threads, cores

    assert choose_threads(92) == 1
    assert choose_threads(MIN_PARTICLES_PER_THREAD - 1) == 1
    assert choose_threads(10**7) == min(cores(), __import__("numba").config.NUMBA_NUM_THREADS)
    assert choose_threads(92, requested=1) == 1


def test_every_module_that_imports_numba_is_a_kernel_source():
    from turgor.provenance import KERNEL_SOURCES, PACKAGE_DIR, _files

    covered = set(_files(KERNEL_SOURCES))
    for f in PACKAGE_DIR.rglob("*.py"):
        text = f.read_text()
        if ("from numba import njit" in text or "@njit" in text) and f not in covered:
            pytest.fail(f"{f.relative_to(PACKAGE_DIR)} compiles kernels but is not hashed")


FRONT_END_CHECK = """
import sys
from pathlib import Path
from turgor.config import load_scenario
from turgor.experiments import tissue
from turgor.experiments.registry import FIGURES
from turgor.run import run_scenario
out = Path(sys.argv[1])
run_scenario(load_scenario("cell-compress", sys.argv[2].split()), out / "press", progress=False)
FIGURES["fig2a"][0](out / "fig2a")
try:  # the tiny tissue stops at its inflation.max_time: not converged, which is fine here
    tissue.run_one(tissue.tissue_scenario("inflate", sys.argv[3].split()), out / "tissue")
except RuntimeError as exc:
    assert "not_converged" in str(exc), exc
from turgor.provenance import FRONT_ENDS, front_end_module
print(" ".join(m for m in FRONT_ENDS if front_end_module(m) in sys.modules))
"""


def test_the_front_ends_left_out_of_the_code_hash_run_no_code_of_a_run():
    """``code_hash`` leaves out the CLI, the paper report, sweeps and the benchmark, so
    editing them changes no run's identity. That holds only if no run needs their code:
    a press, a figure set and a tissue run in a fresh interpreter import none of them."""
    from turgor.provenance import FRONT_ENDS, PACKAGE_DIR, code_hash, source_hash

    assert all((PACKAGE_DIR / m).exists() for m in FRONT_ENDS)
    assert (PACKAGE_DIR / "paper" / "claims.py").is_file()  # a package's files are left out
    assert code_hash() != source_hash(None)  # they are left out
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "TURGOR_CACHE": str(Path(tmp) / "cache")}
        res = subprocess.run(
            [sys.executable, "-c", FRONT_END_CHECK, tmp, " ".join(PRESS), " ".join(TINY_TISSUE)],
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip().splitlines()[-1:] in ([], [""]), res.stdout


def _copy_package(tmp_path: Path) -> Path:
    import turgor

    dst = tmp_path / "src" / "turgor"
    shutil.copytree(Path(turgor.__file__).parent, dst, ignore=shutil.ignore_patterns("__pycache__"))
    return dst


def _in_copy(tmp_path: Path, code: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "src"), "TURGOR_CACHE": str(tmp_path / "c")}
    env.pop("NUMBA_CACHE_DIR", None)
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    return res.stdout.strip()


def test_an_edited_kernel_source_is_compiled_afresh(tmp_path):
    """The bug class that was seen: a jitted caller (observe.bond_stretch_tension) inlines
    a callee from another file (physics/wall.py); an edit to the callee alone must not
    reuse the caller's compiled code. Edits outside the kernels keep the cache."""
    pkg = _copy_package(tmp_path)
    code = (
        "import numpy as np, turgor, numba\n"
        "from turgor import construct\n"
        "from turgor.config import scenario_from_dict\n"
        "from turgor.observe import bond_stretch_tension\n"
        "sc = scenario_from_dict({'cell': {'shape': 'circle', 'size': 40e-6, "
        "'wall_particles': 32, 'fluid_particles': 60}})\n"
        "m, s = construct.build(sc)\n"
        "lam, ten = bond_stretch_tension(s.pos * 1.1, m.topology, m.params)\n"
        "print(repr(float(ten.sum())), numba.config.CACHE_DIR)\n"
    )
    t1, dir1 = _in_copy(tmp_path, code).split()
    t1b, dir1b = _in_copy(tmp_path, code).split()  # from the cache
    assert (t1b, dir1b) == (t1, dir1)
    (pkg / "run.py").write_text((pkg / "run.py").read_text() + "\n# an edit outside kernels\n")
    assert _in_copy(tmp_path, code).split()[1] == dir1
    wall = pkg / "physics" / "wall.py"
    text = wall.read_text()
    old = "return yield_shear_modulus(lam, g, a, b) * z0 * t0 *"
    assert old in text
    wall.write_text(text.replace(old, "return 2.0 * yield_shear_modulus(lam, g, a, b) * z0 * t0 *"))
    t2, dir2 = _in_copy(tmp_path, code).split()
    assert dir2 != dir1
    assert float(t2) == pytest.approx(2 * float(t1), rel=1e-12)


def test_an_edited_pass_changes_the_engine_cache_folder(tmp_path):
    """engine/passes.py is inlined into engine/core.py's compiled loop: editing the pass
    alone gives the engine a new cache folder (the slow test below runs the engine)."""
    pkg = _copy_package(tmp_path)
    code = "import numba, turgor; print(numba.config.CACHE_DIR)"
    before = _in_copy(tmp_path, code)
    passes = pkg / "engine" / "passes.py"
    passes.write_text(
        passes.read_text().replace("pos[i, 0] += dt * vx", "pos[i, 0] += dt * vx * 1.0")
    )
    assert _in_copy(tmp_path, code) != before


@pytest.mark.slow
def test_an_edited_pass_reaches_the_running_engine(tmp_path):
    """Run the engine from a copy, edit the drift pass (x moves twice as far), run again
    in a new process: the result must follow the edit."""
    pkg = _copy_package(tmp_path)
    code = (
        "import numpy as np, turgor\n"
        "from turgor import construct\n"
        "from turgor.config import scenario_from_dict\n"
        "from turgor.engine import Engine\n"
        "sc = scenario_from_dict({'cell': {'shape': 'circle', 'size': 40e-6, "
        "'wall_particles': 32, 'fluid_particles': 60}})\n"
        "m, s = construct.build(sc)\n"
        "s.vel[:, 0] = 1.0\n"
        "x0 = s.pos[:, 0].mean()\n"
        "e = Engine(m, s)\n"
        "e.run(10)\n"
        "print(repr(float((s.pos[:, 0].mean() - x0) / (10 * e.dt))))\n"
    )
    v1 = float(_in_copy(tmp_path, code))
    assert v1 == pytest.approx(1.0, rel=1e-6)
    passes = pkg / "engine" / "passes.py"
    text = passes.read_text()
    passes.write_text(text.replace("pos[i, 0] += dt * vx", "pos[i, 0] += 2.0 * dt * vx"))
    assert float(_in_copy(tmp_path, code)) == pytest.approx(2.0, rel=1e-6)


def test_movie_is_drawn_beside_the_run(tmp_path):
    from PIL import Image

    out = tmp_path / "run"
    sets = [*SMALL, "plates.max_strain=0.02", "plates.speed=1.0", "output.movie=true",
            "output.movie_every=10"]  # fmt: skip
    assert main(["run", "cell-compress", "--out", str(out), *_sets(sets)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    with Image.open(out / "movie.gif") as im:
        assert im.n_frames == summary["movie_frames"] >= 5


@pytest.mark.parametrize("integrator", ["two-pass", "one-pass"])
def test_a_press_reuses_the_cached_turgid_state_and_refuses_a_corrupt_one(tmp_path, integrator):
    """A press from the cached turgid state is the press that follows its inflation, to
    the bit, under either scheme (the one-pass extrapolation restarts at the press)."""
    from turgor.turgid import cache_path

    sets = [*SMALL, "plates.max_strain=0.02", "plates.speed=1.0", "seed=7"]
    sets.append(f"engine.integrator={integrator}")
    sc = load_scenario("cell-compress", sets)
    first = run_scenario(sc, tmp_path / "a", progress=False)
    assert first["inflation"] == "converged" and cache_path(sc).exists()
    second = run_scenario(sc, tmp_path / "b", progress=False)
    assert second["inflation"] == "reused" and second["turgid_source"] == str(cache_path(sc))
    assert "reused from the cache" in second["turgid_cache"]
    assert not (tmp_path / "b" / "inflation.csv").exists()
    assert first["volumetric_modulus"] > 0  # measured by the inflation, carried by the file
    for k in ("volumetric_modulus", "cell_volumetric_modulus"):
        assert second[k] == first[k]
    a = (tmp_path / "a" / "timeseries.csv").read_bytes()
    assert (tmp_path / "b" / "timeseries.csv").read_bytes() == a  # same press, bitwise
    cache_path(sc).write_bytes(b"not an npz")
    third = run_scenario(sc, tmp_path / "c", progress=False)
    assert third["inflation"] == "converged" and "refused" in third["turgid_cache"]
    assert (tmp_path / "c" / "timeseries.csv").read_bytes() == a


def test_a_resume_accepts_the_same_turgid_state_under_another_name(tmp_path):
    """A checkpoint records the turgid state's content, not only its path: a copy of the
    same file elsewhere resumes (a content-addressed store moved, another --out), a file
    with other bytes is refused, whatever its name."""
    from turgor.config import ConfigError
    from turgor.lifecycle import check_identity, identity

    sc = load_scenario("cell-compress", PRESS)
    first, copy, other = tmp_path / "a.npz", tmp_path / "b" / "a.npz", tmp_path / "c.npz"
    copy.parent.mkdir()
    first.write_bytes(b"turgid state")
    copy.write_bytes(b"turgid state")
    other.write_bytes(b"another state")
    theirs = identity(sc, first)
    check_identity(theirs, identity(sc, copy), tmp_path / "checkpoint.npz")
    for ours in (identity(sc, other), identity(sc, None)):
        with pytest.raises(ConfigError, match="--turgid"):
            check_identity(theirs, ours, tmp_path / "checkpoint.npz")
    old = {k: v for k, v in theirs.items() if k != "turgid_digest"}  # an older checkpoint
    check_identity(old, identity(sc, first), tmp_path / "checkpoint.npz")
    with pytest.raises(ConfigError, match="--turgid"):
        check_identity(old, identity(sc, copy), tmp_path / "checkpoint.npz")


def test_load_run_reads_back_the_summary_scenario_and_every_table(straight_run, tmp_path):
    """``turgor.load_run``: the summary as written, the resolved scenario equal to the
    one run, each CSV a DataFrame with the file's columns and rows; a folder with no
    finished run is a ConfigError naming what is missing."""
    import turgor
    from turgor.config import ConfigError

    run = turgor.load_run(straight_run)
    assert run.summary == json.loads((straight_run / "summary.json").read_text())
    assert run.scenario == load_scenario("cell-compress", PRESS)
    csvs = sorted(p.stem for p in straight_run.glob("*.csv"))
    assert sorted(run.tables) == csvs and "timeseries" in csvs
    ts = run["timeseries"]
    with open(straight_run / "timeseries.csv") as f:
        header = next(csv.reader(f))
    assert list(ts.columns) == header and len(ts) == _rows(straight_run / "timeseries.csv")
    with pytest.raises(KeyError, match="no nothing.csv"):
        run["nothing"]
    with pytest.raises(ConfigError, match="summary.json"):
        turgor.load_run(tmp_path)


def test_show_prints_the_resolved_scenario_that_loads_back(tmp_path, capsys):
    """``turgor show NAME --set ...`` prints every key as TOML; that file loads to the
    same scenario. A bad key exits 2."""
    assert main(["show", "cell-compress", "--set", "fluid.viscosity=0.1"]) == 0
    text = capsys.readouterr().out
    (tmp_path / "s.toml").write_text(text)
    want = load_scenario("cell-compress", ["fluid.viscosity=0.1"])
    assert load_scenario(str(tmp_path / "s.toml")) == want
    assert "[engine]" in text and "perturbation" in text
    assert main(["show", "cell-compress", "--set", "fluid.viscosty=0.1"]) == 2
    assert "viscosty" in capsys.readouterr().err


def test_cache_list_and_clear(tmp_path, monkeypatch, capsys):
    """``turgor cache list`` names each turgid tissue, whether this code made it and what
    it is; ``clear --stale`` removes only other code's, ``clear`` all of them, the
    compiled kernels only with ``--kernels``."""
    monkeypatch.setenv("TURGOR_CACHE", str(tmp_path))
    sc = load_scenario("circle-inflate", SMALL)
    run_scenario(sc, tmp_path / "run", progress=False)  # caches its turgid state
    (tmp_path / "turgid" / "0123456789abcdef0123.npz").write_bytes(b"not a turgid file")
    kernels = tmp_path / "numba" / "0.0-old"
    kernels.mkdir(parents=True)
    assert main(["cache", "list"]) == 0
    out = capsys.readouterr().out
    assert "this code   cell circle, 200 kPa" in out
    assert "0123456789abcdef0123.npz" in out and "other code" in out
    assert main(["cache", "clear", "--stale"]) == 0
    left = sorted(p.name for p in (tmp_path / "turgid").glob("*.npz"))
    assert len(left) == 1 and left[0] != "0123456789abcdef0123.npz"
    assert "kept" in capsys.readouterr().out and kernels.exists()
    assert main(["cache", "clear", "--kernels"]) == 0
    assert not list((tmp_path / "turgid").glob("*.npz")) and not kernels.exists()


def test_press_summary_gives_the_rate_and_forces_per_depth(straight_run):
    """The press's nominal strain rate ``v / X0`` (1/s), the equivalent drop height
    ``v^2 / 2g`` (m) and the peak forces per unit depth ``F / z0`` (N/m), with units."""
    s = json.loads((straight_run / "summary.json").read_text())
    sc = load_scenario("cell-compress", PRESS)
    assert s["strain_rate"] == pytest.approx(sc.plates.speed / s["initial_gap"], rel=1e-12)
    assert s["drop_height_equivalent"] == pytest.approx(0.5**2 / (2 * 9.81), rel=1e-12)
    for side in ("top", "bottom"):
        want = s[f"peak_force_{side}"] / sc.cell.depth
        assert s[f"peak_force_{side}_per_depth"] == pytest.approx(want, rel=1e-12)
        assert s["units"][f"peak_force_{side}_per_depth"] == "N/m"
    assert s["units"]["strain_rate"] == "1/s"


def test_units_map_of_a_press_and_an_inflation(straight_run, tmp_path):
    """Every numeric key of a single-cell press's summary and of an inflation's has its
    unit in ``units``; the map holds only keys the summary has."""
    from turgor.output.units import without_unit

    press = json.loads((straight_run / "summary.json").read_text())
    infl = run_scenario(load_scenario("circle-inflate", SMALL), tmp_path / "i", progress=False)
    for s in (press, infl):
        assert without_unit(s) == [] and set(s["units"]) <= set(s)
    assert "plate_speed" not in infl["units"] and press["units"]["plate_speed"] == "m/s"


def test_a_run_is_keyed_by_its_resolved_viscosity_and_plate_speed():
    """mu0 left unset and written out, or 5 m/s given as a speed and as the drop height
    that gives it, key the same run; another viscosity another run."""
    from turgor.config import load_scenario
    from turgor.lifecycle import run_key

    plain = load_scenario("tissue-impact")
    assert run_key(plain) == run_key(load_scenario("tissue-impact", ["fluid.viscosity=1e-3"]))
    h = 25.0 / (2 * 9.81)
    dropped = load_scenario("tissue-impact", [f"plates.drop_height={h!r}"])
    assert dropped.plates.resolved_speed() == pytest.approx(5.0, rel=1e-12)
    assert run_key(dropped) == run_key(
        load_scenario("tissue-impact", [f"plates.speed={dropped.plates.resolved_speed()!r}"])
    )
    assert run_key(plain) != run_key(load_scenario("tissue-impact", ["fluid.viscosity=1e-2"]))
