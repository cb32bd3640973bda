"""Preconditioner for the pressure Poisson solve (eq. 11): Jacobi plus an aggregation coarse space.

The PPE matrix A (``operators.ppe_matrix``) is minus the MPS Laplacian on the interior
particles: symmetric positive definite, with a condition number growing like
(a/l0)^2.  Jacobi-preconditioned conjugate gradients then needs iterations growing
like N^(1/3) (measured: 16, 46, 73 at N = 900, 7 200, 28 600).  The smooth error
components that cause it are removed by a coarse correction on aggregates: cubes of
side ``aggregate_size`` (4 l0, ~60 particles each) of the interior particles, with
the piecewise-constant prolongation P (one nonzero per row) and the Galerkin coarse
matrix A_c = P^T A P, factorised once (scipy's SuperLU).  The preconditioner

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
is deterministic (cell numbering, serial assembly, SuperLU with a fixed ordering).

Considered and not used (measured per solve at N = 7 200, 28 600, one core): a pyamg
smoothed-aggregation V-cycle as CG preconditioner takes 7-10 iterations, but one
cycle costs 8-10 matrix-vector products here (30 nonzeros per row), and 11 / 44 ms
in all against 10 / 50 ms for Jacobi; symmetric Gauss-Seidel, alone or around the
coarse correction, halves the iterations but its serial sweeps cost more than they
save.  Jacobi + coarse: ~8 / ~30 ms.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit, prange
from scipy.sparse.linalg import LinearOperator, splu

from .registry import Registry

# the PPE preconditioners by name (scene key numerics.mps.ppe_preconditioner): a factory
# (particle spacing) -> an object with operator(A, particles, x) -> M^-1 and record(iterations)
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


@njit(cache=True)
def _jacobi_and_restrict(r, dinv, agg, mc):
    z = np.empty_like(r)
    rc = np.zeros(mc)
    for i in range(r.shape[0]):
        z[i] = dinv[i] * r[i]
        if agg[i] >= 0:
            rc[agg[i]] += r[i]
    return z, rc


@njit(cache=True)
def _prolong_add(z, yc, agg):
    for i in range(z.shape[0]):
        if agg[i] >= 0:
            z[i] += yc[agg[i]]
    return z


@njit(cache=True, parallel=True)
def _matvec(indptr, indices, data, v, out):
    """out = A v for CSR A, rows in parallel (each row's sum in its own order: deterministic)."""
    for r in prange(indptr.shape[0] - 1):
        s = 0.0
        for e in range(indptr[r], indptr[r + 1]):
            s += data[e] * v[indices[e]]
        out[r] = s


@njit(cache=True)
def _dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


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
    for a in range(mc):
        s = 0.0
        for b in range(mc):
            s += cinv[a, b] * rc[b]
        yc[a] = s
    for i in range(m):
        z[i] = dinv[i] * r[i] + (yc[agg[i]] if agg[i] >= 0 else 0.0)


@njit(cache=True)
def pcg(indptr, indices, data, b, x0, dinv, agg, cinv, rtol, maxiter):
    """Preconditioned conjugate gradients (Hestenes & Stiefel 1952; the recurrence of scipy's
    ``cg``) for the SPD CSR matrix A, stopping at |r| <= rtol |b|, compiled: no Python between
    the iterations.  M^-1 = D^-1 (+ P cinv P^T with a dense coarse inverse cinv, empty for plain
    Jacobi).  The matrix-vector product runs its rows in parallel, the dot products serially
    (deterministic whatever the thread count).  Returns (x, iterations or -1 if maxiter was
    reached, |b - A x| / |b|).  Used for the small surface system of the semi-implicit surface
    tension (``capillary``); the PPE keeps scipy's ``cg``: measured at N = 7 216 (one thread),
    scipy's CSR product is 1.7x faster than this loop (0.58 against 1.0 ms under load), which
    outweighs its Python overhead (a whole solve 7.9 ms against 11.4 ms here)."""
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


class CoarseSpace:
    """Aggregates (by particle) and the factorised Galerkin matrix of one build."""

    def __init__(self, A: sp.csr_matrix, particles: np.ndarray, x: np.ndarray, n_particles: int, size: float):
        agg, mc = cell_aggregates(x, particles.astype(np.int64), float(size))
        cptr, cols, vals = galerkin_coarse(A.indptr, A.indices, A.data, agg, mc)
        ac = sp.csr_matrix((vals, cols, cptr), shape=(mc, mc)).tocsc()
        # SuperLU with the minimum-degree ordering of A^T + A (A_c is symmetric); deterministic
        self.lu = splu(ac, permc_spec="MMD_AT_PLUS_A")
        self.count = mc
        self.of_particle = np.full(n_particles, -1, np.int64)
        self.of_particle[particles] = agg


class PPEPreconditioner:
    """``operator(A, particles, x)`` -> the SPD preconditioner M^-1 = D^-1 + P A_c^-1 P^T as a
    scipy LinearOperator; ``record(iterations)`` after each solve (drives the rebuilds).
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

    def operator(self, A: sp.csr_matrix, particles: np.ndarray, x: np.ndarray) -> LinearOperator:
        """``particles``: the particle of each row of A; ``x`` all positions (N, 3)."""
        n = x.shape[0]
        first = A.indptr[:-1]
        if A.nnz and np.array_equal(A.indices[np.minimum(first, A.nnz - 1)], np.arange(A.shape[0])):
            dinv = 1.0 / A.data[first]  # ppe_matrix's layout: each row's diagonal first
        else:
            dinv = 1.0 / A.diagonal()
        self._used = A.shape[0] >= self.min_rows
        if not self._used:
            return LinearOperator(A.shape, matvec=lambda r: dinv * np.ravel(r), dtype=np.float64)
        if self._rebuild or self.coarse is None or self.coarse.of_particle.shape[0] != n:
            self.coarse = CoarseSpace(A, particles, x, n, self.aggregate_size)
            self.builds += 1
            self._age = 0
            self._its_at_build = None
            self._rebuild = False
        cs = self.coarse
        agg = cs.of_particle[particles]
        mc = cs.count
        lu = cs.lu

        def apply(r):
            z, rc = _jacobi_and_restrict(np.ascontiguousarray(r, dtype=np.float64).reshape(-1), dinv, agg, mc)
            return _prolong_add(z, lu.solve(rc), agg)

        return LinearOperator(A.shape, matvec=apply, dtype=np.float64)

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

    def operator(self, A: sp.csr_matrix, particles: np.ndarray, x: np.ndarray):
        return sp.diags(1.0 / A.data[A.indptr[:-1]])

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
