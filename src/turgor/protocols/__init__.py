"""Protocols: objects that drive an engine (switch parameters, move plates) and decide
when a run is done. A scenario composes them: inflate, then (optionally) press."""

from .inflate import Inflate, InflationResult
from .press import Press, PressResult

__all__ = ["Inflate", "InflationResult", "Press", "PressResult"]
