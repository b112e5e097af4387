"""Plain files of a run folder: JSON written atomically, CSV through the csv module,
checkpoints (a nested dict of arrays and JSON values in one ``.npz``), and the lock a
writing process holds on its folder.

The lock is an exclusive advisory ``flock`` on the directory itself: nothing is added
to the folder, and it goes with the process if that dies. A run, a reproduction and a
sweep each hold one on their ``--out``, so a second process given the same folder is
refused at once instead of writing into it beside the first. Where ``fcntl`` is missing
(Windows), or the file system cannot lock a directory (some NFS mounts), there is no
lock.
"""

from __future__ import annotations

import contextlib
import csv
import errno
import json
import math
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ..config import ConfigError


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, Path):
        return str(v)
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` as JSON via a temporary file and a rename: a reader never sees a
    half-written file. Non-finite floats are written as null (JSON has no NaN)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(_finite(data), indent=2, default=_jsonable) + "\n")
    os.replace(tmp, path)


def _finite(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_finite(x) for x in v]
    return v


def format_cell(v: Any) -> Any:
    """CSV cell text: floats with 9 significant digits, everything else as is."""
    if isinstance(v, float | np.floating):
        return f"{float(v):.9g}"
    if isinstance(v, np.integer):
        return int(v)
    return v


def write_csv(path: Path, rows: dict[str, np.ndarray] | list[dict]) -> None:
    """A table (columns as a dict of arrays, or a list of row dicts) as CSV with a
    header; fields that hold a comma or a quote are quoted."""
    if isinstance(rows, dict):
        keys = list(rows)
        rows = [dict(zip(keys, vals, strict=True)) for vals in zip(*rows.values(), strict=True)]
    with path.open("w", newline="") as fh:
        if not rows:
            return
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: format_cell(v) for k, v in r.items()})


class AppendingCSV:
    """A CSV file that grows by one flushed row per record (``tail -f`` works), and
    knows its size after the last whole row so a resumed run can cut it back there."""

    def __init__(self, path: Path):
        self.path = path
        self.fields: list[str] | None = None
        self.size = 0  # bytes after the last complete row
        self._fh = None

    def append(self, row: dict) -> None:
        if self._fh is None:
            self._fh = self.path.open("a" if self.size else "w", newline="")
        if self.fields is None:
            self.fields = list(row)
            csv.writer(self._fh).writerow(self.fields)
        csv.writer(self._fh).writerow([format_cell(row.get(k, "")) for k in self.fields])
        self._fh.flush()
        self.size = self._fh.tell()

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def state_dict(self) -> dict:
        return {"fields": self.fields, "size": self.size}

    def load_state_dict(self, d: dict) -> None:
        """Cut the file back to the checkpointed size; later rows are appended."""
        self.close()
        self.fields, self.size = d["fields"], int(d["size"])
        if self.path.exists():
            with self.path.open("r+b") as fh:
                fh.truncate(self.size)
        elif self.size:
            raise FileNotFoundError(f"{self.path} is missing; the checkpoint expects it")


# -- checkpoints: nested dicts whose array leaves go into the npz, the rest into JSON


def _split(tree: Any, arrays: dict[str, np.ndarray], prefix: str) -> Any:
    if isinstance(tree, np.ndarray):
        key = f"a{len(arrays)}"
        arrays[key] = tree
        return {"__array__": key}
    if isinstance(tree, dict):
        return {k: _split(v, arrays, f"{prefix}/{k}") for k, v in tree.items()}
    if isinstance(tree, list | tuple):
        return [_split(v, arrays, prefix) for v in tree]
    if isinstance(tree, np.generic):
        return tree.item()
    return tree


def _join(tree: Any, arrays) -> Any:
    if isinstance(tree, dict):
        if set(tree) == {"__array__"}:
            return arrays[tree["__array__"]]
        return {k: _join(v, arrays) for k, v in tree.items()}
    if isinstance(tree, list):
        return [_join(v, arrays) for v in tree]
    return tree


def save_tree(path: Path, tree: dict[str, Any]) -> None:
    """Save a nested dict of arrays and JSON values atomically (temp file + rename)."""
    arrays: dict[str, np.ndarray] = {}
    meta = _split(tree, arrays, "")
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("wb") as fh:
        np.savez(fh, __meta__=np.array(json.dumps(meta)), **arrays)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def load_tree(path: Path) -> dict[str, Any]:
    """Inverse of :func:`save_tree`."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != "__meta__"}
        meta = json.loads(str(data["__meta__"]))
    return _join(meta, arrays)


def check_out_folder(
    folder: Path,
    kind: str,
    markers: tuple[str, ...],
    what: str = "--out",
    runs_inside: bool = True,
) -> bool:
    """Whether ``folder`` holds something (False: absent or empty). Refuses
    (ConfigError) a file, or a folder that holds files but none of the ``markers`` of a
    turgor ``kind`` (a run's ``summary.json``, a reproduction's ``paper.json``, ...)
    nor, with ``runs_inside``, a run folder (an interrupted set's): turgor writes into a
    new or empty folder or one it wrote before, never among other files, and never
    clears them."""
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"{what} {str(folder)!r}: is a file, not a folder")
    if not folder.is_dir() or not any(folder.iterdir()):
        return False
    if any((folder / m).exists() for m in markers):
        return True
    if runs_inside and any(c.is_dir() and (c / "summary.json").exists() for c in folder.iterdir()):
        return True
    raise ConfigError(
        f"{what} {str(folder)!r}: holds files that are not a turgor {kind}; choose a new "
        "or empty folder (turgor does not write among other files, nor clear them)"
    )


@contextlib.contextmanager
def folder_lock(
    folder: Path, what: str = "--out", kind: str | None = None, markers: tuple[str, ...] = ()
) -> Iterator[None]:
    """Hold an exclusive lock on ``folder`` (made if absent) while the block runs.

    Raises ConfigError at once if another process holds it, and, given a ``kind``, if
    :func:`check_out_folder` refuses the folder. A folder this call made and the block
    left empty is removed again, so refused input leaves nothing behind.
    """
    if kind is not None:
        check_out_folder(folder, kind, markers, what)
    made = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder, os.O_RDONLY)
    try:
        try:
            import fcntl

            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # no advisory locks here: go on without
            pass
        except OSError as exc:  # held elsewhere; any other errno: a file system that
            # cannot lock a directory (some NFS mounts), so go on without
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise ConfigError(
                    f"{what} {str(folder)!r}: in use by another turgor process (a run, a "
                    "reproduction or a sweep writing into it); wait for it to end or choose "
                    "another folder"
                ) from None
        yield
    finally:
        os.close(fd)  # releases the lock
        if made and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
