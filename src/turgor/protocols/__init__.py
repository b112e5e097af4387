"""Protocols: objects that drive an engine (switch parameters, move plates) and decide
when a run is done. A scenario composes them."""

from .inflate import Inflate, InflationResult

__all__ = ["Inflate", "InflationResult"]
