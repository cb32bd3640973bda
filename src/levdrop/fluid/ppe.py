"""Preconditioner for the pressure Poisson solve (eq. 11): Jacobi plus an aggregation coarse space.

The PPE matrix A (``operators.ppe_matrix``) is minus the MPS Laplacian on the interior
particles: symmetric positive definite, with a condition number growing like
(a/l0)^2.  Jacobi-preconditioned conjugate gradients then needs iterations growing
like N^(1/3) (measured: 16, 46, 73 at N = 900, 7 200, 28 600).  The smooth error
components that cause it are removed by a coarse correction on aggregates: cubes of
side ``aggregate_size`` (4 l0, ~60 particles each) of the interior particles, with
the piecewise-constant prolongation P (one nonzero per row) and the Galerkin coarse
matrix A_c = P^T A P, inverted once (``CoarseSpace``).  The preconditioner

    M^-1 = D^-1 + P A_c^-1 P^T          (additive two-level; Nicolaides 1987,
                                         Toselli & Widlund 2005, ch. 3)

is symmetric positive definite whatever A_c is, as long as A_c is SPD: D^-1 is, and
the second term is positive semi-definite.  So A_c and the aggregates can be kept
for several steps while the particles move (the aggregates are kept by particle, a
particle that has become interior since simply has no coarse part): CG stays
correct, only its iteration count would drift.  Measured: ~35 iterations at every
N from 5 000 to 50 000 (flat; cubic start, Jacobi 46 -> 88), ~19 on the shell lattices
(Jacobi 24 -> 36 from 7 200 to 28 700), within 1-2 iterations of a fresh coarse space
after 10 steps.  The coarse space is rebuilt every ``refresh_steps`` solves, when the
iteration count has grown by ``refresh_growth`` over its value right after the last
build, or when the particle count changes.  Below ``min_rows`` interior particles
(2 000, ~a/8) the coarse correction does not pay and plain Jacobi is used.  Everything
is deterministic (cell numbering, serial assembly, SuperLU with a fixed ordering, the
compiled CG's sums in a fixed order: ``pcg``).

Considered and not used (measured per solve at N = 7 200, 28 600, one core): a pyamg
smoothed-aggregation V-cycle as CG preconditioner takes 7-10 iterations, but one
cycle costs 8-10 matrix-vector products here (30 nonzeros per row), and 11 / 44 ms
in all against 10 / 50 ms for Jacobi; symmetric Gauss-Seidel, alone or around the
coarse correction, halves the iterations but its serial sweeps cost more than they
save.  Jacobi + coarse: ~8 / ~30 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit, prange
from scipy.sparse.linalg import LinearOperator, splu

from ..threads import one_thread_below, serial_blas
from .operators import REASSOCIATED_SUMS
from .registry import Registry

# the largest aggregate count whose coarse inverse is kept dense (``CoarseSpace``; 32 MB)
COARSE_MAX = 2000

# the PPE preconditioners by name (scene key numerics.mps.ppe_preconditioner): a factory
# (particle spacing) -> an object with arrays(A, particles, x) -> M^-1 (``PreconditionerArrays``)
# and record(iterations)
ppe_preconditioners: Registry = Registry("numerics.mps.ppe_preconditioner")


@njit(cache=True)
def cell_aggregates(x, rows, size):
    """Aggregate number of each row (particle ``rows[r]``): the cube of side ``size`` it lies
    in, cubes numbered in lexicographic cell order (deterministic).  Returns (agg, count)."""
    m = rows.shape[0]
    if m == 0:
        return np.zeros(0, np.int64), 0
    lo = np.empty(3)
    hi = np.empty(3)
    for a in range(3):
        lo[a] = x[rows[0], a]
        hi[a] = x[rows[0], a]
    for r in range(m):
        for a in range(3):
            v = x[rows[r], a]
            lo[a] = min(lo[a], v)
            hi[a] = max(hi[a], v)
    dims = np.empty(3, np.int64)
    for a in range(3):
        dims[a] = int((hi[a] - lo[a]) / size) + 1
    key = np.empty(m, np.int64)
    for r in range(m):
        i = rows[r]
        c0 = min(int((x[i, 0] - lo[0]) / size), dims[0] - 1)
        c1 = min(int((x[i, 1] - lo[1]) / size), dims[1] - 1)
        c2 = min(int((x[i, 2] - lo[2]) / size), dims[2] - 1)
        key[r] = (c0 * dims[1] + c1) * dims[2] + c2
    order = np.argsort(key, kind="mergesort")
    agg = np.empty(m, np.int64)
    count = -1
    prev = -1
    for q in range(m):
        r = order[q]
        if key[r] != prev:
            count += 1
            prev = key[r]
        agg[r] = count
    return agg, count + 1


@njit(cache=True)
def galerkin_coarse(indptr, indices, data, agg, mc):
    """A_c = P^T A P as CSR for the piecewise-constant P of ``agg`` (rows with agg < 0 left out)."""
    m = indptr.shape[0] - 1
    start = np.zeros(mc + 1, np.int64)
    for r in range(m):
        if agg[r] >= 0:
            start[agg[r] + 1] += 1
    for c in range(mc):
        start[c + 1] += start[c]
    members = np.empty(start[mc], np.int64)
    fill = start[:-1].copy()
    for r in range(m):
        if agg[r] >= 0:
            members[fill[agg[r]]] = r
            fill[agg[r]] += 1
    mark = np.full(mc, -1, np.int64)
    cptr = np.zeros(mc + 1, np.int64)
    for c in range(mc):
        k = 0
        for q in range(start[c], start[c + 1]):
            r = members[q]
            for e in range(indptr[r], indptr[r + 1]):
                cc = agg[indices[e]]
                if cc >= 0 and mark[cc] != c:
                    mark[cc] = c
                    k += 1
        cptr[c + 1] = cptr[c] + k
    cols = np.empty(cptr[mc], np.int64)
    vals = np.zeros(cptr[mc])
    slot = np.empty(mc, np.int64)
    mark[:] = -1
    for c in range(mc):
        k = cptr[c]
        for q in range(start[c], start[c + 1]):
            r = members[q]
            for e in range(indptr[r], indptr[r + 1]):
                cc = agg[indices[e]]
                if cc < 0:
                    continue
                if mark[cc] != c:
                    mark[cc] = c
                    slot[cc] = k
                    cols[k] = cc
                    k += 1
                vals[slot[cc]] += data[e]
    return cptr, cols, vals


@njit(cache=True, parallel=True, fastmath=REASSOCIATED_SUMS)
def _matvec(indptr, indices, data, v, out):
    """out = A v for CSR A, rows in parallel (each row's sum in its own order: deterministic).
    Unsigned subscripts as in ``operators`` (no wrap-around guard in the inner loop): with the
    PPE matrix of the a/12 drop (5 556 rows, 192 000 nonzeros; best of 5 x 200 products) 110 us
    on one thread against 250 us with signed ones and 135 us for scipy's CSR product.  Two
    threads pay only on larger matrices (``PCG_PARALLEL_NONZEROS``)."""
    for r in prange(indptr.shape[0] - 1):
        s = 0.0
        for e in range(np.uintp(indptr[r]), np.uintp(indptr[r + 1])):
            s += data[e] * v[np.uintp(indices[e])]
        out[r] = s


@njit(cache=True, fastmath=REASSOCIATED_SUMS)
def _dot(a, b):
    """sum a_i b_i in four interleaved partial sums, added in a fixed order: a serial sum is one
    chain of dependent additions; four chains took 2.2 us against 3.5 us for 5 556 entries (the
    a/12 PPE; best of 5 x 20 000 calls from Python, three rounds), before the re-association
    (``operators.REASSOCIATED_SUMS``) let the compiler vectorise the chains as well.  The order
    depends on the length only, not on the thread count."""
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    m = a.shape[0]
    n4 = m - m % 4
    for i in range(0, n4, 4):
        s0 += a[i] * b[i]
        s1 += a[i + 1] * b[i + 1]
        s2 += a[i + 2] * b[i + 2]
        s3 += a[i + 3] * b[i + 3]
    for i in range(n4, m):
        s0 += a[i] * b[i]
    return (s0 + s1) + (s2 + s3)


@njit(cache=True)
def _precondition(r, dinv, agg, cinv, z, rc, yc):
    """z = D^-1 r + P A_c^-1 P^T r (the two-level M^-1; without a coarse part plain Jacobi)."""
    mc = cinv.shape[0]
    m = r.shape[0]
    if mc == 0:
        for i in range(m):
            z[i] = dinv[i] * r[i]
        return
    rc[:] = 0.0
    for i in range(m):
        if agg[i] >= 0:
            rc[agg[i]] += r[i]
    _coarse_solve(cinv, rc, yc)
    for i in range(m):
        z[i] = dinv[i] * r[i] + (yc[agg[i]] if agg[i] >= 0 else 0.0)


@njit(cache=True, parallel=True)
def _coarse_solve(cinv, rc, yc):
    """yc = A_c^-1 rc with the dense inverse, its rows in parallel (each row's sum serial, so the
    numbers do not depend on the thread count; ``conjugate_gradients`` decides that count)."""
    for a in prange(cinv.shape[0]):
        s = 0.0
        for b in range(cinv.shape[1]):
            s += cinv[a, b] * rc[b]
        yc[a] = s


def preconditioner_operator(arrays: "PreconditionerArrays") -> LinearOperator:
    """M^-1 of ``arrays`` as a scipy LinearOperator: what ``pcg`` applies each iteration."""
    m = arrays.inverse_diagonal.shape[0]
    return LinearOperator((m, m), matvec=lambda r: apply_preconditioner(arrays, r), dtype=np.float64)


def apply_preconditioner(arrays: "PreconditionerArrays", r: np.ndarray) -> np.ndarray:
    """M^-1 r (what ``pcg`` applies each iteration), for a test or a scipy LinearOperator."""
    r = np.ascontiguousarray(r, dtype=np.float64).reshape(-1)
    z = np.empty_like(r)
    mc = arrays.coarse_inverse.shape[0]
    _precondition(
        r, arrays.inverse_diagonal, arrays.aggregate, arrays.coarse_inverse, z, np.empty(mc), np.empty(mc)
    )
    return z


@njit(cache=True, fastmath=REASSOCIATED_SUMS)
def pcg(indptr, indices, data, b, x0, dinv, agg, cinv, rtol, maxiter):
    """Preconditioned conjugate gradients (Hestenes & Stiefel 1952; the recurrence of scipy's
    ``cg``) for the SPD CSR matrix A, stopping at |r| <= rtol |b|, compiled: no Python between
    the iterations.  M^-1 = D^-1 (+ P cinv P^T with a dense coarse inverse cinv, empty for plain
    Jacobi).  The matrix-vector product runs its rows in parallel, the dot products serially
    (deterministic whatever the thread count).  Returns (x, iterations or -1 if maxiter was
    reached, |b - A x| / |b|).  It solves the PPE (``step.MPSDrop.solve_ppe_system``) and the
    small surface system of the semi-implicit surface tension (``capillary``).  At a/12 (N =
    7 216, 12.8 iterations a step) the step's PPE stage took 4.6-5.3 ms with scipy's ``cg``
    (serial, Python between the iterations) and 3.4-4.2 ms with this, on two threads (old and
    new code alternating, three rounds; paper/mps.md section 6)."""
    m = b.shape[0]
    x = x0.copy()
    r = np.empty(m)
    q = np.empty(m)
    z = np.empty(m)
    mc = cinv.shape[0]
    rc = np.empty(mc)
    yc = np.empty(mc)
    bnorm = np.sqrt(_dot(b, b))
    if bnorm == 0.0:
        return np.zeros(m), 0, 0.0
    tol = rtol * bnorm
    _matvec(indptr, indices, data, x, q)
    for i in range(m):
        r[i] = b[i] - q[i]
    its = 0
    if np.sqrt(_dot(r, r)) > tol:
        _precondition(r, dinv, agg, cinv, z, rc, yc)
        p = z.copy()
        rz = _dot(r, z)
        its = -1
        for it in range(1, maxiter + 1):
            _matvec(indptr, indices, data, p, q)
            alpha = rz / _dot(p, q)
            for i in range(m):
                x[i] += alpha * p[i]
                r[i] -= alpha * q[i]
            if np.sqrt(_dot(r, r)) <= tol:
                its = it
                break
            _precondition(r, dinv, agg, cinv, z, rc, yc)
            rz_new = _dot(r, z)
            beta = rz_new / rz
            rz = rz_new
            for i in range(m):
                p[i] = z[i] + beta * p[i]
    _matvec(indptr, indices, data, x, q)
    for i in range(m):
        q[i] = b[i] - q[i]
    return x, its, np.sqrt(_dot(q, q)) / bnorm


# below this many nonzeros ``conjugate_gradients`` runs on one numba thread
# (``threads.one_thread_below``: a parallel block's wake-up costs more than it saves there).
# Measured on two idle threads, ms per PPE solve, one thread / two: a/12 (194 000 nonzeros)
# 2.56 / 3.25, a/19 (880 000) 16.6 / 14.5 (cProfile of the l = 2 drop, 2026-12-18): break-even
# near 500 000.  The numbers do not depend on the count.
PCG_PARALLEL_NONZEROS = 500_000


def conjugate_gradients(indptr, indices, data, b, x0, M: "PreconditionerArrays", rtol: float, maxiter: int):
    """``pcg`` for the CSR matrix (indptr, indices, data) with the preconditioner ``M``, on one
    numba thread below PCG_PARALLEL_NONZEROS; returns pcg's (x, iterations or -1, residual)."""
    with one_thread_below(len(data), PCG_PARALLEL_NONZEROS):
        return pcg(
            indptr, indices, data, b, x0, M.inverse_diagonal, M.aggregate, M.coarse_inverse, rtol, maxiter
        )


@dataclass(frozen=True)
class PreconditionerArrays:
    """M^-1 = D^-1 + P A_c^-1 P^T as the arrays ``pcg`` applies: the inverse diagonal of A, the
    aggregate of each row (-1: no coarse part) and the dense inverse of A_c (0 x 0: plain Jacobi)."""

    inverse_diagonal: np.ndarray
    aggregate: np.ndarray
    coarse_inverse: np.ndarray

    @classmethod
    def jacobi(cls, A: sp.csr_matrix) -> "PreconditionerArrays":
        return cls.from_inverse_diagonal(_inverse_diagonal(A))

    @classmethod
    def from_inverse_diagonal(cls, dinv: np.ndarray) -> "PreconditionerArrays":
        """Plain Jacobi from D^-1: no coarse part."""
        return cls(dinv, np.full(dinv.shape[0], -1, np.int64), np.zeros((0, 0)))


def _inverse_diagonal(A: sp.csr_matrix) -> np.ndarray:
    return _inverse_diagonal_rows(A.indptr, A.indices, A.data)


@njit(cache=True)
def _inverse_diagonal_rows(indptr, indices, data):
    """1 / A_rr of a CSR matrix; ``operators.ppe_matrix`` stores each row's diagonal first, so the
    search along the row stops at its first entry there."""
    m = indptr.shape[0] - 1
    out = np.empty(m)
    for r in range(m):
        diagonal = 0.0
        for e in range(indptr[r], indptr[r + 1]):
            if indices[e] == r:
                diagonal = data[e]
                break
        out[r] = 1.0 / diagonal
    return out


class CoarseSpace:
    """Aggregates (by particle) and the inverse of the Galerkin matrix of one build.

    The inverse is dense: ``pcg`` applies it as one matrix-vector product of the aggregate
    count mc (~110 at a/12, ~450 at a/19: 0.01-0.2 M multiply-adds against the PPE matrix's
    0.2-0.8 M nonzeros).  It is A_c^-1 from SuperLU's factors (minimum-degree ordering of
    A^T + A, deterministic), symmetrised so that M^-1 is symmetric to the last bit (CG's
    requirement; the two halves differ by round-off only).  The aggregates grow beyond
    ``size`` when mc would exceed COARSE_MAX, so the dense inverse stays below 32 MB."""

    def __init__(self, A: sp.csr_matrix, particles: np.ndarray, x: np.ndarray, n_particles: int, size: float):
        rows = particles.astype(np.int64)
        agg, mc = cell_aggregates(x, rows, float(size))
        if mc > COARSE_MAX:  # the cube count scales as size^-3
            agg, mc = cell_aggregates(x, rows, float(size) * (mc / COARSE_MAX) ** (1.0 / 3.0) * 1.05)
        cptr, cols, vals = galerkin_coarse(A.indptr, A.indices, A.data, agg, mc)
        ac = sp.csr_matrix((vals, cols, cptr), shape=(mc, mc)).tocsc()
        with serial_blas():  # the same bits whatever OpenBLAS's thread count
            inverse = splu(ac, permc_spec="MMD_AT_PLUS_A").solve(np.eye(mc))
        self.inverse = np.ascontiguousarray(0.5 * (inverse + inverse.T))
        self.count = mc
        self.of_particle = np.full(n_particles, -1, np.int64)
        self.of_particle[particles] = agg


class PPEPreconditioner:
    """``arrays(A, particles, x)`` -> the SPD preconditioner M^-1 = D^-1 + P A_c^-1 P^T as the
    arrays ``pcg`` applies; ``record(iterations)`` after each solve (drives the rebuilds).
    Registered as the ppe_preconditioner ``two_level``."""

    def __init__(
        self,
        aggregate_size: float,
        refresh_steps: int = 20,
        refresh_growth: float = 1.3,
        min_rows: int = 2000,
    ):
        if not aggregate_size > 0:
            raise ValueError(f"aggregate_size must be > 0 (got {aggregate_size!r})")
        self.aggregate_size = float(aggregate_size)
        # below ~2 000 interior particles (a/8) a 4 l0 aggregate is a large part of the
        # drop and the coarse correction no longer pays: measured mean iterations
        # Jacobi / two-level 14.3 / 16.2 at N = 900, 18.6 / 18.0 at 2 100, 22.0 / 19.3 at
        # 4 200 (shell lattice); there plain Jacobi is used
        self.min_rows = int(min_rows)
        self.refresh_steps = int(refresh_steps)
        self.refresh_growth = float(refresh_growth)
        self.coarse: CoarseSpace | None = None
        self.builds = 0
        self._age = 0
        self._its_at_build = None
        self._rebuild = True
        self._used = False

    def arrays(self, A: sp.csr_matrix, particles: np.ndarray, x: np.ndarray) -> PreconditionerArrays:
        """M^-1 for the PPE matrix A as ``pcg``'s arrays; ``particles``: the particle of each row
        of A; ``x`` all positions (N, 3).  Builds the coarse space when it is due."""
        n = x.shape[0]
        self._used = A.shape[0] >= self.min_rows
        if not self._used:
            return PreconditionerArrays.jacobi(A)
        if self._rebuild or self.coarse is None or self.coarse.of_particle.shape[0] != n:
            self.coarse = CoarseSpace(A, particles, x, n, self.aggregate_size)
            self.builds += 1
            self._age = 0
            self._its_at_build = None
            self._rebuild = False
        cs = self.coarse
        return PreconditionerArrays(_inverse_diagonal(A), cs.of_particle[particles], cs.inverse)

    def record(self, iterations: int) -> None:
        if not self._used:  # that solve was plain Jacobi
            return
        self._age += 1
        if self._its_at_build is None:
            self._its_at_build = iterations
        if self._age >= self.refresh_steps or iterations > self.refresh_growth * self._its_at_build + 2:
            self._rebuild = True


class JacobiPreconditioner:
    """Plain Jacobi, M^-1 = D^-1 (the diagonal of A; ``operators.ppe_matrix`` stores it first in
    each row): the reference the two-level preconditioner is measured against."""

    builds = 0  # no coarse space (the benchmark's count)

    def arrays(self, A: sp.csr_matrix, particles: np.ndarray, x: np.ndarray) -> PreconditionerArrays:
        return PreconditionerArrays.jacobi(A)

    def record(self, iterations: int) -> None:
        """Nothing to adapt."""


@ppe_preconditioners.register("two_level")
def two_level(spacing: float) -> PPEPreconditioner:
    """Jacobi plus the coarse correction on aggregates of side 4 l0 (additive two-level,
    Nicolaides 1987; Toselli & Widlund 2005 ch. 3; module docstring), plain Jacobi below
    2 000 interior particles."""
    return PPEPreconditioner(aggregate_size=4.0 * spacing)


@ppe_preconditioners.register("jacobi")
def jacobi(spacing: float) -> JacobiPreconditioner:
    """Plain Jacobi, D^-1: iterations grow like N^(1/3) (module docstring)."""
    return JacobiPreconditioner()
