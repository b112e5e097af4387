"""What every protocol is: a stage of a run that a driver advances record by record.

A stage is begun once (it sets the parameters and plates it needs on the engine),
advanced one chunk of steps at a time (each chunk ends in one record, a flat dict of
numbers), and finished when ``done``. Between records it can be checkpointed: its
:meth:`Stage.state_dict` holds everything it needs to continue exactly where it was
(:attr:`Stage.CHECKPOINTED` names those attributes), the engine's own checkpoint holds
the rest. :meth:`Stage.run` is the plain loop, for scripts and experiments that need no
writers or checkpoints.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

from ..engine import Engine

Record = dict[str, float]


class Stage:
    """Base of the protocols. Subclasses set ``name`` and ``CHECKPOINTED`` and implement
    ``begin``, ``advance`` and ``finish`` (which stores what ``result`` needs, so the
    result is a function of the stage's state alone)."""

    name: ClassVar[str] = "stage"
    CHECKPOINTED: ClassVar[tuple[str, ...]] = ()

    def __init__(self) -> None:
        self.done = False
        self.records: list[Record] = []

    def begin(self, eng: Engine) -> None:
        raise NotImplementedError

    def advance(self, eng: Engine) -> Record:
        raise NotImplementedError

    def finish(self, eng: Engine) -> Any:
        raise NotImplementedError

    def result(self) -> Any:
        raise NotImplementedError

    def progress(self) -> tuple[float, float] | None:
        """(done, target) of the quantity that ends the stage, for an ETA; or None."""
        return None

    def state_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("done", "records", *self.CHECKPOINTED)}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        for k in ("done", "records", *self.CHECKPOINTED):
            setattr(self, k, d[k])

    def run(self, eng: Engine, on_record: Callable[[Record], None] | None = None) -> Any:
        """Begin, advance until done (calling ``on_record`` with each record), finish."""
        self.begin(eng)
        while not self.done:
            rec = self.advance(eng)
            if on_record is not None:
                on_record(rec)
        return self.finish(eng)
