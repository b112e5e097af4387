"""The C allocator's settings for the engine's large, short-lived arrays.

Every neighbour-list rebuild (every 6-15 steps under a plate) allocates the list and its
per-entry scratch afresh: about 10 MB for 60 cells, 300 MB for 960. glibc maps each
block above its mmap threshold (128 kB, rising with use to at most 32 MB) anew and
returns it at ``free``, so a large tissue's every rebuild faults its pages in again and
the kernel zeroes them: at 24 x 40 cells 6.2 million minor faults and 13 s of system
time in 1,020 steps, 0.81x the 6 x 10 tissue's rate per particle. With the thresholds
raised the freed blocks stay in the heap and are reused (docs/performance.md). Peak
memory grows by what the heap keeps (1.08 to 1.44 GB at 24 x 40).

Only glibc has ``mallopt``; elsewhere this does nothing. ``TURGOR_ALLOCATOR=default``
in the environment leaves glibc's own settings (benchmarks/allocator.py compares them).
"""

from __future__ import annotations

import ctypes
import os

M_TRIM_THRESHOLD = -1
M_TOP_PAD = -2
M_MMAP_THRESHOLD = -3

RAISED = {M_MMAP_THRESHOLD: 1 << 30, M_TRIM_THRESHOLD: 1 << 30, M_TOP_PAD: 256 << 20}


def _libc():
    """The C library this process runs on, if it has ``mallopt`` (glibc), else None."""
    try:
        libc = ctypes.CDLL(None)
    except (OSError, TypeError):  # no process handle to open (Windows)
        return None
    return libc if hasattr(libc, "mallopt") else None


def set_allocator(setting: dict[int, int]) -> bool:
    """Apply ``setting`` (``mallopt`` parameter -> value); False where it cannot."""
    libc = _libc()
    if libc is None:
        return False
    return all(libc.mallopt(k, v) == 1 for k, v in setting.items())


def configure_allocator() -> bool:
    """The engine's setting (:data:`RAISED`), once at import, unless
    ``TURGOR_ALLOCATOR=default``."""
    if os.environ.get("TURGOR_ALLOCATOR", "") == "default":
        return False
    return set_allocator(RAISED)
