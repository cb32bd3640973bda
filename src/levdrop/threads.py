"""How many threads the numerical libraries use, where a block of work needs it otherwise.

OpenBLAS (numpy's and scipy's BLAS and LAPACK) splits even small dense work over its threads,
and its idle threads spin after each call; beside numba's threads (``fluid``, ``acoustics.green``)
that costs more than it saves.  ``serial_blas`` runs a block's BLAS on the calling thread.
(numba's own OpenMP threads are made to sleep rather than spin by ``levdrop/__init__``.)
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np


def _bundled_openblas(package):
    """ctypes handles of the OpenBLAS libraries that the wheel of ``package`` (numpy or scipy)
    bundles in its ``<name>.libs`` folder: already loaded by that package, so each is the handle
    it uses."""
    import ctypes
    import glob
    import os

    libs_dir = os.path.join(os.path.dirname(package.__file__), os.pardir, f"{package.__name__}.libs")
    for path in sorted(glob.glob(os.path.join(libs_dir, "libscipy_openblas*.so*"))):
        try:
            yield ctypes.CDLL(path)
        except OSError:
            continue


def _openblas_local_threads():
    """The ``openblas_set_num_threads_local`` of numpy's and of scipy's bundled OpenBLAS
    (OpenBLAS >= 0.3.27; returns the previous count), those that have it.  Despite its name the
    count is one global in the pthreads build the wheels bundle (``serial_blas``).  The two
    wheels bundle separate libraries: numpy's products and ``numpy.linalg`` use one, scipy's
    LAPACK (``scipy.linalg.lu_factor``) and SuperLU the other."""
    import ctypes

    import scipy.linalg  # loads scipy's library, so the handle below is the one it uses

    found = []
    for package in (np, scipy):
        for lib in _bundled_openblas(package):
            fn = getattr(lib, "openblas_set_num_threads_local", None)
            if fn is not None:
                fn.restype = ctypes.c_int
                fn.argtypes = [ctypes.c_int]
                found.append(fn)
                break
    return found


_SET_LOCAL_THREADS = _openblas_local_threads()


@contextmanager
def serial_blas():
    """Run numpy's and scipy's BLAS and LAPACK on the calling thread only, inside the block.

    The PPE (when it was solved by scipy's CG; now ``fluid.ppe.pcg``, which calls no BLAS):
    scipy's CG calls np.dot and np.linalg.norm on vectors of the PPE size; OpenBLAS
    splits a dot product over its threads above 10 000 elements (interface/dot.c), i.e.
    from N ~ 15 000 particles on.  A dot product of 30 000 numbers takes ~10 us; waking
    threads costs more than that, and on a machine loaded by other jobs a parallel
    call waits for a descheduled thread: measured at N = 28 700 with the machine
    loaded, 655 ms per step with OpenBLAS threads against 125 ms without.  The DPSM re-solve
    of a coupled interval (``acoustics.dpsm``): products and an LU of a few hundred rows,
    measured on the idle machine at a/12 29 ms per drive with one thread against 63 ms with
    two, and the field sums that follow 8-10 ms against 17-20 ms (the BLAS threads spin on
    numba's cores).  Both bundled libraries, numpy's and scipy's: the DPSM re-solve's LU
    (scipy's ``lu_factor``) then has the same bits whatever OPENBLAS_NUM_THREADS says (OpenBLAS's
    LU of a 288-row matrix differs in the last bits between one and two threads, measured).
    The count is the calling thread's only in OpenBLAS's OpenMP build; the pthreads build that
    the wheels bundle keeps it in one global: two threads that run such blocks side by side
    must hold one block around both (``acoustics.drop.DropAcoustics.fields``), or the block that
    ends first gives the other BLAS's threads mid-way.  No effect where the symbol is missing
    (another BLAS): then nothing changes."""
    previous = [fn(1) for fn in _SET_LOCAL_THREADS]
    try:
        yield
    finally:
        for fn, prev in zip(_SET_LOCAL_THREADS, previous):
            fn(prev)


@contextmanager
def one_thread_below(work: int, limit: int):
    """Run the block's numba kernels on the calling thread alone when ``work`` < ``limit``.

    A parallel numba block wakes the sleeping worker (passive wait, ``levdrop/__init__``) and
    waits for it at the end: on this 2-vCPU VM ~90 us a block (2026-12-18, from the PPE's CSR
    product at two sizes: a/12, 194 000 nonzeros, 108 us on one thread and 147 us on two; a/19,
    880 000 nonzeros, 582 and 406 us), more than a small kernel's work.  Every parallel kernel
    writes each row from one thread, so the count changes no number (``AdaptiveThreads``).
    Setting the count costs ~3 us; nothing changes when one thread is already the count."""
    import numba

    prev = numba.get_num_threads()
    if work >= limit or prev == 1:
        yield
        return
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(prev)


def lapack_identity() -> str | None:
    """What decides the bits of scipy's LAPACK results here: its bundled OpenBLAS's build
    (``get_config``), the CPU kernel it chose at load (``get_corename``: another CPU model
    picks another kernel) and its thread count (OpenBLAS's LU differs in the last bits
    between thread counts).  None when that library is not found (another BLAS; then
    ``acoustics.wall_cache`` does not cache).  scipy's LAPACK uses its own OpenBLAS, not
    numpy's (``serial_blas``)."""
    import ctypes

    import scipy.linalg  # loads the library, so the handle below is the same

    for lib in _bundled_openblas(scipy):
        for prefix in ("scipy_openblas", "openblas"):
            names = [f"{prefix}_get_{what}" for what in ("config", "corename", "num_threads")]
            if all(hasattr(lib, n) for n in names):
                config, core, threads = (getattr(lib, n) for n in names)
                config.restype = core.restype = ctypes.c_char_p
                threads.restype = ctypes.c_int
                return f"{config().decode()} | {core().decode()} | {int(threads())} threads"
    return None


class AdaptiveThreads:
    """numba's thread count for a run's coupling intervals, chosen from their measured speed.

    On a machine where other processes compete for the cores, a parallel kernel waits at each
    barrier for a thread the system has descheduled: with two CPU-bound competitors on the two
    cores, an a/12 step on two numba threads ran at 0.77 of its speed on one
    (benchmarks/bench_threads.py, 2026-12-18; issue 16, goal 5).  So the run measures the wall
    time per MPS step of each interval and, every ``probe_every`` intervals, runs
    ``probe_length`` intervals on the other count (one thread, or all of them); it keeps the
    other count when it was faster per step by more than ``margin`` than the intervals just
    before.  The numbers do not depend on the count: every parallel kernel of the step and of
    the DPSM evaluation writes each particle's or point's result from one thread, with no
    reduction across threads (tests/test_run.py runs a scene with the count switched every
    interval and compares the series byte for byte).  With one thread allowed, or with
    ``probe_every=None`` (a fixed count, for benchmarks), it keeps ``most`` and does nothing.
    """

    def __init__(self, most: int, probe_every: int | None = 25, probe_length: int = 2, margin: float = 0.05):
        self.counts = (most, 1) if most > 1 and probe_every is not None else (most,)
        self.current = most
        self.probe_every, self.probe_length, self.margin = probe_every, probe_length, margin
        self.intervals = 0
        self.recent: list[float] = []  # seconds per step of the last intervals on ``current``
        self.probe: list[float] = []  # ... of the probe under way, on the other count
        self.switches = 0

    def _other(self) -> int:
        return self.counts[1] if self.current == self.counts[0] else self.counts[0]

    def count(self) -> int:
        """The thread count for the next interval (and set it for numba)."""
        if len(self.counts) == 1:
            return self.current
        probing = self.intervals >= self.probe_every and self.intervals % self.probe_every < self.probe_length
        n = self._other() if probing else self.current
        import numba

        numba.set_num_threads(n)
        return n

    def record(self, threads: int, seconds_per_step: float) -> None:
        """The measured interval, run on ``threads``."""
        if len(self.counts) == 1:
            return
        self.intervals += 1
        if threads == self.current:
            self.recent = (self.recent + [seconds_per_step])[-self.probe_length :]
            return
        self.probe.append(seconds_per_step)
        if len(self.probe) == self.probe_length:
            before = sum(self.recent) / len(self.recent) if self.recent else float("inf")
            if sum(self.probe) / len(self.probe) < (1.0 - self.margin) * before:
                self.current, self.recent = threads, list(self.probe)
                self.switches += 1
            self.probe = []
