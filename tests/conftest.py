import os
import tempfile
from pathlib import Path

# Tests keep turgid states in a cache of their own (so no test reuses a state that an
# earlier session left), and the compiled kernels where every run keeps them.
_real_root = Path(
    os.environ.get("TURGOR_CACHE")
    or Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "turgor"
)
os.environ.setdefault("NUMBA_CACHE_DIR", str(_real_root / "numba"))
os.environ["TURGOR_CACHE"] = tempfile.mkdtemp(prefix="turgor-test-cache-")

import pytest  # noqa: E402

from turgor.config import scenario_from_dict  # noqa: E402

# 2 x 2 small cells (700 particles), briefly inflated: a tissue impact in seconds
TINY_TISSUE = [
    "tissue.rows=2",
    "tissue.columns=2",
    "cell.size=50e-6",
    "cell.wall_particles=50",
    "cell.fluid_particles=125",
    "inflation.max_time=8e-6",
    "output.movie=false",
]


@pytest.fixture
def scenario():
    """Build a scenario from nested overrides (validated like a TOML file)."""

    def make(**sections):
        return scenario_from_dict(sections)

    return make
