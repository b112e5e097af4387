"""Movies rendered while the run steps: frames go through a queue to a separate process
that draws each one as it arrives (matplotlib, Agg) and writes the GIF at the end, so
the stepping process spends only the time to copy a frame.

The child ignores SIGINT and SIGTERM (the run handles them and closes the movie) and
exits by itself if the run's process disappears (``kill -9``)."""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import signal
from pathlib import Path

import numpy as np

from .model import FLUID, Model

_POLL_S = 1.0


def _render_loop(frames: mp.Queue, done: mp.Queue, static: dict, parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    from .viz import MovieRenderer

    renderer = None
    while True:
        try:
            item = frames.get(timeout=_POLL_S)
        except queue.Empty:
            if os.getppid() != parent:
                return  # the run is gone
            continue
        if item is None:
            done.put(0)
            return
        kind, payload = item
        if kind == "frame":
            if renderer is None:
                renderer = MovieRenderer(**static, first_pos=payload[0])
            renderer.add(*payload)
        elif kind == "reset":
            renderer = None
        elif kind == "save":
            try:
                n = renderer.save(Path(payload)) if renderer is not None else 0
                done.put(n)
            except Exception as exc:  # report, never hang the run
                done.put(f"movie not written: {exc}")


class BackgroundMovie:
    """Send frames to the renderer process; :meth:`save` waits for the GIF."""

    def __init__(self, model: Model, turgor: float):
        t = model.topology
        static = {
            "fluid": t.particle_kind == FLUID,
            "bond_a": t.bond_a,
            "bond_b": t.bond_b,
            "p_max": 2.5 * turgor,
        }
        ctx = mp.get_context("spawn")
        self._frames = ctx.Queue()
        self._done = ctx.Queue()
        self._proc = ctx.Process(
            target=_render_loop, args=(self._frames, self._done, static, os.getpid()), daemon=True
        )
        self._proc.start()

    def add(self, pos: np.ndarray, pressure: np.ndarray, caption: str, plates: np.ndarray) -> None:
        self._frames.put(("frame", (pos, pressure, caption, plates)))

    def save(self, path: Path, timeout: float = 600.0) -> int:
        self._frames.put(("save", str(path)))
        out = self._done.get(timeout=timeout)
        if isinstance(out, str):
            raise RuntimeError(out)
        return out

    def close(self) -> None:
        if self._proc.is_alive():
            self._frames.put(None)
            self._proc.join(timeout=30)
        if self._proc.is_alive():
            self._proc.terminate()
