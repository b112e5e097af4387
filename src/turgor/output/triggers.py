"""When a writer acts (after HOOMD-blue's triggers): each trigger answers, for a record,
whether its writer should act now. Record-count and strain triggers depend on the
records alone, so outputs are the same in a resumed run; wall-clock triggers are for
logs and checkpoints, which do not shape the results."""

from __future__ import annotations

import time


class Periodic:
    """Every ``period``-th record (the first one included)."""

    def __init__(self, period: int = 1):
        if period < 1:
            raise ValueError("period must be >= 1")
        self.period = period
        self.count = 0

    def __call__(self, rec: dict) -> bool:
        self.count += 1
        return (self.count - 1) % self.period == 0

    def state_dict(self) -> dict:
        return {"count": self.count}

    def load_state_dict(self, d: dict) -> None:
        self.count = int(d["count"])


class AtStrains:
    """Once at each listed strain: at the first record whose strain reaches it. Returns
    the strains passed by this record (empty if none)."""

    def __init__(self, strains: tuple[float, ...] | list[float]):
        self.pending = sorted(strains)

    def __call__(self, rec: dict) -> list[float]:
        hit = []
        while self.pending and rec.get("strain", -1.0) >= self.pending[0]:
            hit.append(self.pending.pop(0))
        return hit

    def state_dict(self) -> dict:
        return {"pending": list(self.pending)}

    def load_state_dict(self, d: dict) -> None:
        self.pending = list(d["pending"])


class WallClock:
    """At most once every ``seconds`` of wall time (0: every time it is asked)."""

    def __init__(self, seconds: float, clock=time.monotonic):
        self.seconds = seconds
        self.clock = clock
        self.last = clock()

    def __call__(self, rec: dict | None = None) -> bool:
        now = self.clock()
        if now - self.last >= self.seconds:
            self.last = now
            return True
        return False
