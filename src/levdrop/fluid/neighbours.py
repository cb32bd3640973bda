"""Cell-list neighbour search (numba): every particle's neighbours within r_e.

The result is a compressed row list (CSR): the neighbours of particle i are
``idx[ptr[i]:ptr[i+1]]`` (j != i, |x_j - x_i| < r), each row in increasing j.  Full
lists (each pair stored twice) let every operator kernel run in parallel over i with
no write conflicts; pair terms are computed from exactly negated differences, so
pairwise-antisymmetric forces stay antisymmetric to round-off.  Sorted rows make
every floating-point sum depend on the particle set only, not on the cell layout or
on the search history: deterministic.

Two entry points giving identical lists:

* ``neighbour_list(x, r)``: a fresh search.  The particles are counting-sorted by
  cell (cells of side r/2, so the 5x5x5 block searched holds ~3.7 times the
  neighbourhood volume instead of 6.4 times for cells of side r; each of its 25
  columns is one contiguous run of the sorted arrays), the pairs are found in that
  spatial order, and the rows are put back in particle order by a transpose
  (counting sort over j: rows come out sorted, no comparison sort).  O(N).
* ``NeighbourSearch``: a Verlet list (Verlet 1967; Allen & Tildesley, "Computer
  simulation of liquids", section 5.3).  It keeps a list at r + skin from the
  last fresh search and returns, each call, the pairs of that list closer than r.
  That is exact as long as no pair has approached by more than the skin, which is
  guaranteed while 2 max_i |dx_i - <dx>| < skin (dx the displacements since the
  fresh search; a common translation <dx> changes no distance); otherwise it
  searches afresh.  A time step moves a particle ~0.003 l0 on the shell lattices, so
  the fresh search (the costly part) runs every ~20 steps there (every 2-3 steps in
  the start-up transient of a cubic lattice) and the others cost one filter pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@dataclass(frozen=True)
class NeighbourList:
    ptr: np.ndarray  # (N+1,) int64
    idx: np.ndarray  # (ptr[-1],) int32
    radius: float

    def count(self) -> np.ndarray:
        return np.diff(self.ptr)


@njit(cache=True)
def _cell_sort(x, lo, h, dims):
    """Counting sort of the particles by cell (z fastest).  Stable, so a cell lists its
    particles in increasing index.  Returns the cell starts, the permutation (sorted
    position -> particle), the sorted coordinates as three contiguous rows (the
    distance loop then reads unit-stride memory) and the sorted cell numbers."""
    n = x.shape[0]
    ncell = dims[0] * dims[1] * dims[2]
    cell = np.empty(n, np.int64)
    inv = 1.0 / h
    for i in range(n):
        cx = min(max(int((x[i, 0] - lo[0]) * inv), 0), dims[0] - 1)
        cy = min(max(int((x[i, 1] - lo[1]) * inv), 0), dims[1] - 1)
        cz = min(max(int((x[i, 2] - lo[2]) * inv), 0), dims[2] - 1)
        cell[i] = (cx * dims[1] + cy) * dims[2] + cz
    start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    order = np.empty(n, np.int32)
    fill = start[:-1].copy()
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    xs = np.empty((3, n))
    cs = np.empty(n, np.int64)
    for s in range(n):
        i = order[s]
        xs[0, s] = x[i, 0]
        xs[1, s] = x[i, 1]
        xs[2, s] = x[i, 2]
        cs[s] = cell[i]
    return start, order, xs, cs


@njit(cache=True, parallel=True)
def _scan(xs, cs, start, dims, reach, r2, sptr, sidx, fill):
    """Pairs closer than sqrt(r2) in the sorted order: counts (fill=False) or the
    sorted-order neighbour rows sidx[sptr[s]:sptr[s] + count] (fill=True; sptr spaced by
    count + 1)."""
    n = cs.shape[0]
    d12 = dims[1] * dims[2]
    cnt = np.zeros(n, np.int64)
    X = xs[0]
    Y = xs[1]
    Z = xs[2]
    for s in prange(n):
        c = cs[s]
        cx = c // d12
        cy = (c // dims[2]) % dims[1]
        cz = c % dims[2]
        z0 = max(cz - reach, 0)
        z1 = min(cz + reach, dims[2] - 1)
        x0 = X[s]
        y0 = Y[s]
        w0 = Z[s]
        k = 0
        q = sptr[s] if fill else 0
        for ax in range(max(cx - reach, 0), min(cx + reach + 1, dims[0])):
            for ay in range(max(cy - reach, 0), min(cy + reach + 1, dims[1])):
                base = (ax * dims[1] + ay) * dims[2]
                if fill:
                    # branch-free: write every candidate, advance past the accepted ones
                    # (each row has one slot of slack for the last write; ~23 % accepted,
                    # so a branch would mispredict often)
                    for t in range(start[base + z0], start[base + z1 + 1]):
                        dx = X[t] - x0
                        dy = Y[t] - y0
                        dz = Z[t] - w0
                        sidx[q] = t
                        q += (dx * dx + dy * dy + dz * dz < r2) & (t != s)
                else:
                    # branch-free count (vectorises); the particle itself is subtracted below
                    for t in range(start[base + z0], start[base + z1 + 1]):
                        dx = X[t] - x0
                        dy = Y[t] - y0
                        dz = Z[t] - w0
                        k += dx * dx + dy * dy + dz * dz < r2
        cnt[s] = k - 1
    return cnt


@njit(cache=True)
def _to_particle_order(order, sptr, cnt, sidx, ptr, idx):
    """Rows in particle numbering, each sorted: visit j = 0, 1, ... and append j to the
    row of each of its neighbours (the relation is symmetric: |x_i - x_j|^2 is the same
    floating-point number both ways)."""
    n = order.shape[0]
    inv = np.empty(n, np.int32)
    for s in range(n):
        inv[order[s]] = s
    fill = ptr[:-1].copy()
    for j in range(n):
        s = inv[j]
        for k in range(sptr[s], sptr[s] + cnt[s]):
            i = order[sidx[k]]
            idx[fill[i]] = j
            fill[i] += 1


def neighbour_list(x: np.ndarray, radius: float) -> NeighbourList:
    """All pairs closer than ``radius`` (a fresh cell-list search; rows sorted)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    n = len(x)
    if n == 0:
        return NeighbourList(np.zeros(1, np.int64), np.zeros(0, np.int32), radius)
    lo = x.min(axis=0) - 1e-12
    span = x.max(axis=0) - lo
    # cells of side radius/2 (searched 2 cells either way); coarser if a stray particle
    # would make the grid much larger than the particle count
    h = max(0.5 * radius, float(np.prod(span + radius) / (8.0 * n + 64.0)) ** (1.0 / 3.0))
    reach = int(np.ceil(radius / h))  # cells searched either way: reach h >= radius
    if reach * h < radius:
        reach += 1
    dims = np.maximum(1, np.floor(span / h).astype(np.int64) + 1)
    start, order, xs, cs = _cell_sort(x, lo, h, dims)
    r2 = radius * radius
    none = np.zeros(1, np.int64)
    cnt = _scan(xs, cs, start, dims, reach, r2, none, np.zeros(1, np.int32), False)
    sptr = np.zeros(n + 1, np.int64)
    np.cumsum(cnt + 1, out=sptr[1:])
    sidx = np.empty(sptr[-1], np.int32)
    _scan(xs, cs, start, dims, reach, r2, sptr, sidx, True)
    ptr = np.zeros(n + 1, np.int64)
    ptr[1:][order] = cnt
    np.cumsum(ptr, out=ptr)
    idx = np.empty(ptr[-1], np.int32)
    _to_particle_order(order, sptr, cnt, sidx, ptr, idx)
    return NeighbourList(ptr, idx, radius)


@njit(cache=True, parallel=True)
def _filter(x, ptr, idx, r2):
    """The pairs of the list (ptr, idx) closer than sqrt(r2), written in place of each row's
    own span of a scratch array (no write conflicts); returns (counts, scratch)."""
    n = x.shape[0]
    cnt = np.empty(n, np.int64)
    tmp = np.empty(idx.shape[0], np.int32)
    for i in prange(n):
        k = ptr[i]
        for q in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[q])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            if dx * dx + dy * dy + dz * dz < r2:
                tmp[k] = j
                k += 1
        cnt[i] = k - ptr[i]
    return cnt, tmp


@njit(cache=True, parallel=True)
def _filter_sums(x, ptr, idx, r2, re):
    """``_filter`` and, over the pairs it keeps, the kernel sums of ``operators.kernel_sums``
    (number density, deficiency vector, second moment) and each kept pair's weight
    (``operators.pair_weights``) in the same pass: the same pairs in the same order and the
    same operations, so the sums and weights are bit for bit those kernels' over the filtered
    list, without reading every pair a second time.

    Without a branch on the distance test: ~27 % of the kept list's pairs lie in the skin, and
    a branch on which side of r_e a pair lies is mispredicted at random.  Every candidate is
    written at the row's next free slot, which advances only for a kept pair, and adds w = 0
    (so exactly nothing: s + 0.0 = s) when it is not kept; the sums stay bit for bit.  At a/12
    (337 776 candidates, 244 992 kept; best of 5 x 100 calls, 2026-12-18) 2.19 -> 1.78 ms on
    one thread, 1.56 -> 1.43 ms on two."""
    n = x.shape[0]
    cnt = np.empty(n, np.int64)
    tmp = np.empty(idx.shape[0], np.int32)
    wtmp = np.empty(idx.shape[0])
    d = np.zeros(n)
    dvec = np.zeros((n, 3))
    m2 = np.zeros(n)
    for i in prange(n):
        k = np.uintp(ptr[i])
        s = 0.0
        v0 = 0.0
        v1 = 0.0
        v2 = 0.0
        q2 = 0.0
        for q in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[q])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            rr = dx * dx + dy * dy + dz * dz
            keep = rr < r2
            r = np.sqrt(rr)
            w = re / r - 1.0 if (keep and r < re) else 0.0
            tmp[k] = j  # overwritten by the next candidate unless this one is kept
            wtmp[k] = w
            k += np.uintp(1) if keep else np.uintp(0)
            s += w
            wr = w / rr  # one division for the three components
            v0 += wr * dx
            v1 += wr * dy
            v2 += wr * dz
            q2 += w * rr
        cnt[i] = k - np.uintp(ptr[i])
        d[i] = s
        dvec[i, 0] = v0
        dvec[i, 1] = v1
        dvec[i, 2] = v2
        m2[i] = q2
    return cnt, tmp, wtmp, d, dvec, m2


@njit(cache=True)
def _compact(ptr, tmp, optr, oidx):
    """Each row's kept entries of ``tmp`` (row i from ptr[i]) into the compact rows of ``optr``:
    the neighbour indices, or a per-pair value (the weights of ``_filter_sums``).  Serial: a
    copy of ~1-2 MB, which the second thread's wake-up does not pay for (a/12, 244 992 pairs,
    best of 5 x 200 calls, 2026-12-18: the indices 113-119 us on two threads, 58-61 us on one;
    the weights 180-201 against 170-174 us)."""
    n = optr.shape[0] - 1
    for i in range(n):
        # unsigned subscripts (``operators``: no wrap-around guard in the loop), 4x faster
        a = np.uintp(ptr[i])
        b = np.uintp(optr[i])
        for k in range(np.uintp(optr[i + 1]) - b):
            oidx[b + k] = tmp[a + k]


@njit(cache=True)
def _largest_relative_displacement(x, x0):
    """max_i |dx_i - <dx>|, dx = x - x0 (``NeighbourSearch``'s test; it decides only when to
    search afresh, never what the list holds)."""
    n = x.shape[0]
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    for i in range(n):
        m0 += x[i, 0] - x0[i, 0]
        m1 += x[i, 1] - x0[i, 1]
        m2 += x[i, 2] - x0[i, 2]
    m0 /= n
    m1 /= n
    m2 /= n
    most = 0.0
    for i in range(n):
        d0 = x[i, 0] - x0[i, 0] - m0
        d1 = x[i, 1] - x0[i, 1] - m1
        d2 = x[i, 2] - x0[i, 2] - m2
        most = max(most, d0 * d0 + d1 * d1 + d2 * d2)
    return np.sqrt(most)


class NeighbourSearch:
    """Verlet-list neighbour search: ``search(x, r)`` returns exactly ``neighbour_list(x, r)``.

    ``skin``: the list is kept at r (1 + skin); a fresh search runs when the particles
    have moved relative to one another by more than that allows (module docstring).
    ``fresh_searches`` / ``calls`` count what happened (the benchmark reports them).
    """

    def __init__(self, skin: float = 0.1):
        if not skin >= 0.0:
            raise ValueError(f"skin must be >= 0 (got {skin!r})")
        self.skin = float(skin)
        self.calls = 0
        self.fresh_searches = 0
        self._x0 = None
        self._list = None

    def _valid_for(self, x: np.ndarray, radius: float) -> bool:
        """True while the kept list holds every pair closer than ``radius`` at ``x``."""
        if self._list is None or self._x0.shape != x.shape:
            return False
        move = 2.0 * _largest_relative_displacement(x, self._x0) if len(x) else 0.0
        # pairs now closer than radius were closer than radius + move at the fresh
        # search; 1e-9 keeps round-off in these distances on the safe side
        return radius + move < self._list.radius * (1.0 - 1e-9)

    def __call__(self, x: np.ndarray, radius: float) -> NeighbourList:
        x = np.ascontiguousarray(x, dtype=np.float64)
        self.calls += 1
        if self._valid_for(x, radius):
            return self._filtered(x, radius)
        self.fresh_searches += 1
        self._x0 = x.copy()
        self._list = neighbour_list(x, radius * (1.0 + self.skin))
        return self._filtered(x, radius)

    @property
    def reference_positions(self) -> np.ndarray | None:
        """The positions of the last fresh search (None before the first).  The list's order
        of neighbours, and so the round-off of every sum over them, follows from these: a
        snapshot stores them so that a resumed run continues bit for bit (``restore``)."""
        return self._x0

    def restore(self, reference_positions: np.ndarray, radius: float) -> None:
        """The state after a fresh search at ``reference_positions`` for ``radius``: the list a
        run had when its snapshot was taken (``reference_positions``), rebuilt exactly."""
        self._x0 = np.ascontiguousarray(reference_positions, dtype=np.float64).copy()
        self._list = neighbour_list(self._x0, radius * (1.0 + self.skin))

    def _filtered(self, x, radius):
        big = self._list
        cnt, tmp = _filter(x, big.ptr, big.idx, radius * radius)
        return self._compacted(big, cnt, tmp, radius)

    def _compacted(self, big, cnt, tmp, radius):
        ptr = np.zeros(len(cnt) + 1, np.int64)
        np.cumsum(cnt, out=ptr[1:])
        idx = np.empty(ptr[-1], np.int32)
        _compact(big.ptr, tmp, ptr, idx)
        return NeighbourList(ptr, idx, radius)

    def with_sums(self, x: np.ndarray, radius: float):
        """(neighbour list, d, deficiency vector, second moment, pair weights) at ``radius`` = r_e:
        the list of ``__call__``, ``operators.kernel_sums`` and ``operators.pair_weights`` over
        it, from one pass over the kept list when it is still valid (``_filter_sums``: bit for
        bit the same numbers)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        if self._valid_for(x, radius):
            self.calls += 1
            big = self._list
            cnt, tmp, wtmp, d, dvec, m2 = _filter_sums(x, big.ptr, big.idx, radius * radius, radius)
            nb = self._compacted(big, cnt, tmp, radius)
            weights = np.empty(len(nb.idx))
            _compact(big.ptr, wtmp, nb.ptr, weights)
            return nb, d, dvec, m2, weights
        nb = self(x, radius)
        from .operators import kernel_sums, pair_weights

        return (nb, *kernel_sums(x, nb.ptr, nb.idx, radius), pair_weights(x, nb.ptr, nb.idx, radius))


@njit(cache=True, parallel=True)
def _surface_rows(x, sidx, row_of, cptr, cidx, cpart, pos, r2, base, tmp):
    """For each surface particle s (particle sidx[s], row row_of[sidx[s]] of the candidate list
    (cptr, cidx), whose entries are candidate numbers, cpart their particles): the surface numbers
    pos[j] of its surface neighbours closer than sqrt(r2), in the row's order, written from
    base[s] on; returns the counts."""
    ns = sidx.shape[0]
    cnt = np.empty(ns, np.int64)
    for s in prange(ns):
        i = np.uintp(sidx[s])
        c = np.uintp(row_of[i])
        k = np.uintp(base[s])
        for q in range(np.uintp(cptr[c]), np.uintp(cptr[c + 1])):
            j = np.uintp(cpart[np.uintp(cidx[q])])
            t = pos[j]
            if t < 0:
                continue
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            if dx * dx + dy * dy + dz * dz < r2:
                tmp[k] = t
                k += np.uintp(1)
        cnt[s] = k - np.uintp(base[s])
    return cnt


class SurfaceNeighbourSearch:
    """The pairs of surface particles closer than r (the curvature's fit window, 2.5 l0), exactly
    ``neighbour_list(x[surface_index], r)``, from a Verlet list kept over candidate particles.

    A fresh cell-list search over the ~1 700 surface particles at a/12 took ~0.8 ms of a 14 ms
    step, every step (the surface set is new each step).  Here a list at r (1 + skin) is kept over
    candidates, the particles that might be surface soon (the caller's mask: the surface and
    those with a number density below SURFACE_CANDIDATE d0, ``step``), and each call keeps the
    pairs of surface particles closer than r: a pass over the surface rows (~0.1 ms).  It is
    valid while every surface particle is a candidate and no pair has approached by more than
    the skin (the bound of ``NeighbourSearch``); otherwise the candidates are taken afresh.  The
    rows come out in increasing surface number, as the fresh search's (the candidates, the
    surface numbers and the particles are in the same order), and the distances are the same
    floating-point differences, so the list, and every sum over it, is the fresh search's bit for
    bit: nothing of it has to be carried by a snapshot.  ``fresh_searches`` counts the builds.
    """

    def __init__(self, skin: float = 0.2):
        if not skin >= 0.0:
            raise ValueError(f"skin must be >= 0 (got {skin!r})")
        self.skin = float(skin)
        self.fresh_searches = 0
        self._candidates = None  # the candidates' particle numbers (C,), sorted
        self._row_of = None  # each particle's row of the kept list, -1 if not a candidate (N,)
        self._x0 = None
        self._list = None

    def _valid_for(self, x, surface_index, radius) -> bool:
        if self._list is None or self._row_of.shape[0] != x.shape[0]:
            return False
        if np.any(self._row_of[surface_index] < 0):
            return False
        move = 2.0 * _largest_relative_displacement(x[self._candidates], self._x0)
        return radius + move < self._list.radius * (1.0 - 1e-9)

    def __call__(self, x, surface_index, candidates, radius: float) -> NeighbourList:
        """``x`` all positions (N, 3); ``surface_index`` the surface particles (sorted);
        ``candidates`` (N,) bool, used only when a fresh list is due (must include the surface)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        sidx = np.ascontiguousarray(surface_index, dtype=np.int64)
        if not self._valid_for(x, sidx, radius):
            self.fresh_searches += 1
            mask = np.asarray(candidates, bool).copy()
            mask[sidx] = True
            self._candidates = np.flatnonzero(mask)
            self._row_of = np.full(x.shape[0], -1, np.int64)
            self._row_of[self._candidates] = np.arange(len(self._candidates))
            self._x0 = x[self._candidates]
            self._list = neighbour_list(self._x0, radius * (1.0 + self.skin))
        big = self._list
        pos = np.full(x.shape[0], -1, np.int64)
        pos[sidx] = np.arange(len(sidx))
        rows = self._row_of[sidx]
        base = np.zeros(len(sidx) + 1, np.int64)
        np.cumsum(big.ptr[rows + 1] - big.ptr[rows], out=base[1:])
        tmp = np.empty(base[-1], np.int32)
        cnt = _surface_rows(
            x, sidx, self._row_of, big.ptr, big.idx, self._candidates, pos, radius * radius, base, tmp
        )
        ptr = np.zeros(len(sidx) + 1, np.int64)
        np.cumsum(cnt, out=ptr[1:])
        idx = np.empty(ptr[-1], np.int32)
        _compact(base, tmp, ptr, idx)
        return NeighbourList(ptr, idx, radius)
