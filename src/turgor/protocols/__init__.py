"""Protocols: stages that drive an engine (switch parameters, move plates) and decide
when they are done. A scenario composes them: inflate, then (optionally) press."""

from .base import Record, Stage
from .cavity import Cavity, CavityResult
from .inflate import Inflate, InflationResult, PastLimitPoint
from .press import Press, PressResult

__all__ = [
    "Cavity",
    "CavityResult",
    "Inflate",
    "InflationResult",
    "PastLimitPoint",
    "Press",
    "PressResult",
    "Record",
    "Stage",
]
