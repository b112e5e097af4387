"""How many threads, and on which threading layer, the compiled loops run.

Measured on the 2-core development machine (``benchmarks/busy_machine.py``, table in
docs/performance.md): with Numba's OpenMP layer (GNU libgomp, which spins while it waits
at a barrier) two threads on a machine whose cores are busy with other work ran 55x
slower than idle for a 600-particle cell and 10x for a 35,000-particle tissue; Intel
TBB's work-stealing layer stayed within 1.5x and 2.0x (2x is the fair share of a machine
whose every core runs one competing process). So turgor asks for the TBB layer when the
``tbb`` package is installed (it is a dependency where wheels exist), else OpenMP with a
passive wait policy, unless the user chose a layer with ``NUMBA_THREADING_LAYER``.

Small systems lose to the per-region overhead of a second thread: below about 300
particles per thread one thread is faster (measured crossover 330-600 particles).
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numba

MIN_PARTICLES_PER_THREAD = 300
_configured = False


def _tbb_library() -> Path | None:
    """The libtbb that the ``tbb`` wheel installs into the environment's lib folder."""
    for folder in (Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib"):
        lib = folder / "libtbb.so.12"
        if lib.exists():
            return lib
    return None


def configure_threading() -> None:
    """Choose the threading layer once, before any parallel loop has run."""
    global _configured
    if _configured:
        return
    _configured = True
    if os.environ.get("NUMBA_THREADING_LAYER"):
        return  # the user's choice
    lib = _tbb_library()
    if lib is not None:
        try:
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            import numba.np.ufunc.tbbpool  # noqa: F401  (fails if the version is unsupported)

            numba.config.THREADING_LAYER = "tbb"
            return
        except (OSError, ImportError):
            pass
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    numba.config.THREADING_LAYER = "omp"


def cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def choose_threads(n_particles: int, requested: int = 0) -> int:
    """``requested`` if > 0 (capped at Numba's pool size), else one thread per
    ``MIN_PARTICLES_PER_THREAD`` particles, at most one per core."""
    pool = numba.config.NUMBA_NUM_THREADS
    if requested > 0:
        return min(requested, pool)
    return max(1, min(pool, cores(), n_particles // MIN_PARTICLES_PER_THREAD))


def threading_layer() -> str:
    """The layer in use (after the first parallel loop), or the one asked for."""
    try:
        return numba.threading_layer()
    except ValueError:
        return str(numba.config.THREADING_LAYER)


@contextmanager
def sigint_deferred() -> Iterator[None]:
    """Hold a Ctrl-C (SIGINT) that arrives inside the compiled, threaded step until the
    block ends, then raise it (``KeyboardInterrupt``). Raised inside the step, it crashed
    the process (exit 139: ``turgor figure fig2b`` interrupted, 2026-12-25), and so a
    figure set, ``turgor validate`` or a sweep could not stop cleanly. Where the caller has
    its own handler (``turgor run``'s lifecycle checkpoints and stops) or this is not the
    main thread, nothing changes."""
    main = threading.current_thread() is threading.main_thread()
    if not main or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield
        return
    caught: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if caught:
        raise KeyboardInterrupt
