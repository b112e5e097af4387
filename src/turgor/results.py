"""A finished run folder read back: its summary, its resolved scenario and its tables."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .config import ConfigError, Scenario, load_scenario

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class Run:
    """One run folder (docs/outputs.md): ``summary`` (summary.json), ``scenario`` (the
    resolved scenario.toml) and ``tables``, each CSV file by its stem (``timeseries``,
    ``cells``, ``breaks``, ...) as a pandas DataFrame, in SI units as written."""

    folder: Path
    summary: dict[str, Any] = field(repr=False)
    scenario: Scenario = field(repr=False)
    tables: dict[str, pd.DataFrame] = field(repr=False)

    def __repr__(self) -> str:
        status = self.summary.get("status", "?")
        return f"Run({str(self.folder)!r}, {status}, tables: {', '.join(sorted(self.tables))})"

    def __getitem__(self, name: str) -> pd.DataFrame:
        """``run["timeseries"]``: the table ``name``.csv."""
        try:
            return self.tables[name]
        except KeyError:
            have = ", ".join(sorted(self.tables)) or "none"
            raise KeyError(f"{name!r}: no {name}.csv in {self.folder} (tables: {have})") from None


def load_run(folder: str | Path) -> Run:
    """Read the run folder ``folder`` written by ``turgor run`` (or :func:`run_scenario`).
    Raises ConfigError if it holds no finished run (no ``summary.json`` or
    ``scenario.toml``)."""
    import pandas as pd

    folder = Path(folder)
    missing = [f for f in ("summary.json", "scenario.toml") if not (folder / f).is_file()]
    if missing:
        raise ConfigError(f"{folder}: not a finished run folder (no {' or '.join(missing)})")
    summary = json.loads((folder / "summary.json").read_text())
    tables = {p.stem: pd.read_csv(p) for p in sorted(folder.glob("*.csv"))}
    return Run(folder, summary, load_scenario(str(folder / "scenario.toml")), tables)
