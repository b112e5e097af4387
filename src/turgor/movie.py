"""Movies drawn beside the run: frames go through a queue to a separate process that
draws them (matplotlib, Agg) and writes the GIF at the end, so the stepping process
spends only the time to copy a frame. Where a core is free the frames are drawn as they
arrive; where the run's threads take every core, drawing waits for the end (drawing
alongside slowed the stepping of a 2-thread impact on 2 cores by 24-28 %).

The child ignores SIGINT and SIGTERM (the run handles them and closes the movie) and
exits by itself if the run's process disappears (``kill -9``).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import signal
from pathlib import Path

import numpy as np

from .model import FLUID, Model

_POLL_S = 1.0


def _render_loop(frames: mp.Queue, done: mp.Queue, static: dict, parent: int, defer: bool) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    from .viz import MovieRenderer

    renderer = None
    waiting: list = []  # frames kept undrawn until "save" when ``defer``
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
        if kind == "frame" and defer:
            waiting.append(payload)
        elif kind == "frame":
            if renderer is None:
                renderer = MovieRenderer(**static, first_pos=payload[0])
            renderer.add(*payload)
        elif kind == "save":
            try:
                for frame in waiting:
                    if renderer is None:
                        renderer = MovieRenderer(**static, first_pos=frame[0])
                    renderer.add(*frame)
                waiting.clear()
                n = renderer.save(Path(payload)) if renderer is not None else 0
                done.put(n)
            except Exception as exc:  # report, never hang the run
                done.put(f"movie not written: {exc}")


class BackgroundMovie:
    """Send frames to the renderer process; :meth:`save` waits for the GIF. With
    ``defer`` (the run's threads take every core) the frames are drawn only at
    :meth:`save`, after the stepping, so drawing never competes with it."""

    def __init__(self, model: Model, turgor: float, defer: bool = False):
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
            target=_render_loop,
            args=(self._frames, self._done, static, os.getpid(), defer),
            daemon=True,
        )
        self._proc.start()

    def add(
        self,
        pos: np.ndarray,
        pressure: np.ndarray,
        caption: str,
        plates: np.ndarray,
        alive: np.ndarray | None = None,
    ) -> None:
        """Queue one frame; ``alive`` (bool per wall bond) leaves broken bonds undrawn."""
        self._frames.put(("frame", (pos, pressure, caption, plates, alive)))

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
