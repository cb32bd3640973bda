"""An on-disk cache of the DPSM wall factorisation, shared by the runs of one box.

Every coupled run, static equilibrium and levitation height of a box assembles and
LU-factorises the same wall system per drive (``dpsm.DPSMSolver``): 3 072 sources of the
article's box, ~1 s of assembly and ~2.3 s of LU each on one core.  Inside one process
``dpsm.solver_for`` already shares it; across the pipeline's jobs it was built again in
each one (~20 jobs, two drives). With ``LEVDROP_CACHE=DIR`` in the environment the
scene's solvers (``dpsm.solver_for``) keep the factors in DIR and later processes load
them (~0.1 s) instead. The pipeline sets it to ``results/cache`` (``Snakefile``). Without
the variable nothing is cached, as before.

Exactness: an entry is found by the SHA-256 of everything the factors depend on, namely
the matrix's inputs (wall points, normals, cell tangents, sources, k, omega, rho0,
points per cell), the source text of the modules that assemble and factorise it
(``green``, ``dpsm``), the numpy, scipy and numba versions, and scipy's LAPACK as it
runs in this process: its OpenBLAS build, the CPU kernel it chose and its thread count
(``threads.lapack_identity``).  So an edit of the assembly misses the cache and never
reuses stale factors.  The LAPACK is in the key because OpenBLAS's LU with two threads
differs from one in the last bits (measured on the article's walls), and another CPU
model (a cluster's nodes sharing one cache) picks another kernel: without it a cache
filled by one job would give another other numbers than it computes itself.  With it, a
loaded entry is the same bits the process would have computed, so a run's numbers do not
depend on the cache (``tests/test_wall_cache.py``).  When that LAPACK cannot be read
(another BLAS) nothing is cached.

Safety: an entry is written atomically (``io.atomic_path``), so a reader sees a whole
file or none, and two jobs writing the same entry write the same bytes. A damaged or
foreign entry (truncated, another key, other shapes) is a miss. It is then computed and
written again. A write that the file system refuses (full, read-only) is reported once on
stderr and the run goes on without the cache: the cache is never why a run fails. The
directory holds at most ``MAX_BYTES``; beyond that the least recently used entries are
removed (an entry's mtime is refreshed on every load).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import atomic_path

ENV = "LEVDROP_CACHE"
MAX_BYTES = 2 * 2**30  # 2 GiB: ~13 wall factorisations of the article's box (151 MB each)
_SUFFIX = ".walls.npz"
_FORMAT = 1  # bump when the entry's layout changes

_warned = False


@functools.lru_cache(maxsize=1)
def _code_fingerprint() -> str:
    """SHA-256 of the modules that assemble and factorise the wall matrix, and the library versions."""
    import numba
    import scipy

    from . import dpsm, green

    h = hashlib.sha256()
    for mod in (green, dpsm):
        h.update(Path(mod.__file__).read_bytes())
    h.update(f"numpy {np.__version__} scipy {scipy.__version__} numba {numba.__version__}".encode())
    return h.hexdigest()


def wall_key(arrays: dict[str, np.ndarray], scalars: dict[str, complex | float | int], lapack: str) -> str:
    """The entry's name: SHA-256 of the matrix's inputs (arrays by their bytes, scalars by repr),
    the LAPACK that factorises it (``threads.lapack_identity``) and the code."""
    h = hashlib.sha256()
    h.update(f"levdrop wall factorisation v{_FORMAT}\nLAPACK {lapack}\n".encode())
    h.update(_code_fingerprint().encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name} {a.dtype.str} {a.shape}\n".encode())
        h.update(a.tobytes())
    h.update(json.dumps({k: repr(v) for k, v in sorted(scalars.items())}).encode())
    return h.hexdigest()


@dataclass(frozen=True)
class WallCache:
    """The cache directory; ``load`` / ``store`` the factors (lu, piv, d, cond) of ``_equilibrated_lu``."""

    directory: Path

    def path(self, key: str) -> Path:
        return self.directory / f"{key[:32]}{_SUFFIX}"

    def load(self, key: str, n: int):
        """The stored factors of ``key`` for an n x n system, or None (absent, damaged or foreign)."""
        p = self.path(key)
        try:
            with np.load(p, allow_pickle=False) as z:
                if str(z["key"]) != key:
                    return None
                lu, piv, d, cond = z["lu"], z["piv"], z["d"], float(z["cond"])
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            return None
        if lu.shape != (n, n) or lu.dtype != np.complex128 or piv.shape != (n,) or d.shape != (n,):
            return None
        try:
            os.utime(p)  # least recently used goes first (``_evict``)
        except OSError:
            pass
        return np.asfortranarray(lu), piv, d, cond

    def store(self, key: str, fact) -> None:
        """Write the factors under ``key`` (atomically); a refused write warns once and is skipped."""
        lu, piv, d, cond = fact
        try:
            with atomic_path(self.path(key)) as tmp:
                with open(tmp, "wb") as fh:
                    np.savez(fh, key=np.array(key), lu=lu, piv=piv, d=d, cond=np.array(cond))
            self._evict(keep=self.path(key))
        except OSError as err:
            _warn_once(
                f"could not write the DPSM wall cache in {self.directory} ({err.strerror or err}); "
                "going on without it"
            )

    def _evict(self, keep: Path) -> None:
        """Remove the least recently used entries beyond MAX_BYTES (never ``keep``)."""
        entries = []
        for p in self.directory.glob(f"*{_SUFFIX}"):
            try:
                st = p.stat()
            except OSError:  # removed by another process meanwhile
                continue
            entries.append((st.st_mtime, st.st_size, p))
        total = sum(size for _, size, _ in entries)
        for _, size, p in sorted(entries):
            if total <= MAX_BYTES:
                break
            if p != keep:
                p.unlink(missing_ok=True)
                total -= size


def _warn_once(msg: str) -> None:
    global _warned
    if not _warned:
        print(f"levdrop: warning: {msg}", file=sys.stderr)
        _warned = True


def from_environment() -> WallCache | None:
    """The cache named by ``LEVDROP_CACHE``, or None when it is unset or empty."""
    value = os.environ.get(ENV, "").strip()
    return WallCache(Path(value).expanduser()) if value else None
