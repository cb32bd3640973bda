"""The particle drop's surface mesh: triangulation, area elements, enclosed volume, force spreading.

(The boundary point sets of the box and the DPSM sphere are ``levdrop.geometry``.)

The drop is star-shaped about its centroid (a near-spheroid), so the directions of
its surface points from the centroid triangulate it: the convex hull of those unit
vectors (qhull) gives triangles whose vertices are the surface points.  Each
triangle's area goes one third to each vertex (so the areas sum exactly to the
area of the polyhedron), and the signed tetrahedra against the centroid sum to the
enclosed volume.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from scipy.spatial import ConvexHull


def star_triangulation(points: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """(M, 3) vertex indices of triangles covering a surface that is star-shaped about ``centre``."""
    v = points - centre
    u = v / np.linalg.norm(v, axis=1, keepdims=True)
    return ConvexHull(u).simplices


def vertex_areas_and_volume(points: np.ndarray, centre: np.ndarray, tri: np.ndarray | None = None):
    """Area element of every surface point (m^2) and the enclosed volume (m^3)."""
    if tri is None:
        tri = star_triangulation(points, centre)
    areas, vol = _areas_and_tetrahedra(
        np.ascontiguousarray(points, dtype=np.float64),
        np.asarray(centre, dtype=np.float64),
        np.ascontiguousarray(tri, dtype=np.int64),
    )
    # qhull orients simplices arbitrarily: the volume of each tetrahedron counts positive
    return areas, float(np.abs(vol).sum())


@njit(cache=True)
def _areas_and_tetrahedra(points, centre, tri):
    """Each point's third of its triangles' areas, and each triangle's signed tetrahedron volume
    against the centre.  The arithmetic of the numpy statements it replaced, bit for bit
    (``np.cross``'s products, ``np.linalg.norm``'s ((x^2 + y^2) + z^2), the triangle-order sums
    of ``np.bincount`` for each vertex slot, added slot after slot), in one pass: 0.26 -> 0.03 ms
    a step at a/12."""
    ns = points.shape[0]
    m = tri.shape[0]
    slot = np.zeros((3, ns))
    vol = np.empty(m)
    for t in range(m):
        i0, i1, i2 = tri[t, 0], tri[t, 1], tri[t, 2]
        a0 = points[i0, 0] - centre[0]
        a1 = points[i0, 1] - centre[1]
        a2 = points[i0, 2] - centre[2]
        b0 = points[i1, 0] - centre[0]
        b1 = points[i1, 1] - centre[1]
        b2 = points[i1, 2] - centre[2]
        c0 = points[i2, 0] - centre[0]
        c1 = points[i2, 1] - centre[1]
        c2 = points[i2, 2] - centre[2]
        u0, u1, u2 = b0 - a0, b1 - a1, b2 - a2
        v0, v1, v2 = c0 - a0, c1 - a1, c2 - a2
        x = u1 * v2 - u2 * v1
        y = u2 * v0 - u0 * v2
        z = u0 * v1 - u1 * v0
        third = 0.5 * np.sqrt(x * x + y * y + z * z) / 3.0
        slot[0, i0] += third
        slot[1, i1] += third
        slot[2, i2] += third
        x = b1 * c2 - b2 * c1
        y = b2 * c0 - b0 * c2
        z = b0 * c1 - b1 * c0
        vol[t] = (a0 * x + a1 * y + a2 * z) / 6.0
    areas = np.empty(ns)
    for i in range(ns):
        areas[i] = (slot[0, i] + slot[1, i]) + slot[2, i]
    return areas, vol


@njit(cache=True)
def spread_surface_forces(x, surf_idx, points, forces, ptr, idx, re):
    """Forces (N, 3) on particles from point forces F_k acting at surface points s_k.

    Each F_k goes to its surface particle i and i's neighbours with weights phi_j
    (sum phi_j = 1, sum phi_j x_j = s_k): the total force AND its moment about any
    point are those of F_k at s_k.  Applying F_k at the particle centre instead
    would shorten every lever arm by the half spacing between centre and surface
    and lose ~ 3 l0/(2a) of a surface torque (12 % at l0 = a/12).  phi_j =
    omega_j (alpha + beta . (x_j - s_k)) is the minimum-norm solution, omega_j =
    w(r_ij) and omega_i = w(l0/2) so the weight stays mostly on i itself: (alpha, beta)
    solves M c = e_1 with the weighted moment matrix M = sum_j omega_j v_j v_j^T,
    v_j = (1, x_j - s_k), symmetric positive definite for >= 4 neighbours not in a plane
    (a Cholesky solve).  The shares phi of every surface point are computed in parallel
    (``_spread_shares``); they are added here serially, since a particle receives forces from
    several surface points (a fixed order of sums).
    """
    n = x.shape[0]
    out = np.zeros((n, 3))
    ns = surf_idx.shape[0]
    # each surface point's shares, one per particle of its neighbourhood (i itself first)
    start = np.empty(ns + 1, np.int64)
    start[0] = 0
    for k in range(ns):
        start[k + 1] = start[k] + ptr[surf_idx[k] + 1] - ptr[surf_idx[k]] + 1
    shares, singular = _spread_shares(x, surf_idx, points, ptr, idx, re, start)
    if singular:
        raise np.linalg.LinAlgError("spread_surface_forces: a surface particle's moment matrix is singular")
    for k in range(ns):
        i = surf_idx[k]
        for q in range(start[k + 1] - start[k]):
            j = i if q == 0 else idx[ptr[i] + q - 1]
            phi = shares[start[k] + q]
            for a in range(3):
                out[j, a] += phi * forces[k, a]
    return out


# surface points per parallel block of ``_spread_shares`` (each block allocates its scratch once)
SPREAD_BLOCK = 64


@njit(cache=True, parallel=True)
def _spread_shares(x, surf_idx, points, ptr, idx, re, start):
    """The shares phi_j of every surface point k (``spread_surface_forces``), from start[k] on,
    in parallel over blocks of surface points: each is its own 4 x 4 solve, the costly part of
    the spreading (a spreading at a/12 took ~1.0 ms serial, ~0.7 ms with the solves on two
    threads; its sums agree with the serial loop's to round-off, 1e-15 relative, not bit for
    bit).  Returns (shares, whether a moment matrix was singular)."""
    ns = surf_idx.shape[0]
    shares = np.empty(start[ns])
    bad = np.zeros(ns, np.bool_)
    for blk in prange((ns + SPREAD_BLOCK - 1) // SPREAD_BLOCK):
        m = np.empty((4, 4))
        v = np.empty(4)
        c = np.empty(4)
        for k in range(blk * SPREAD_BLOCK, min(ns, (blk + 1) * SPREAD_BLOCK)):
            m[:, :] = 0.0
            i = surf_idx[k]
            o = start[k]
            cnt = start[k + 1] - o
            for q in range(cnt):
                j = i if q == 0 else idx[ptr[i] + q - 1]
                om = _spread_weight(x, i, j, re, q)
                shares[o + q] = om
                v[0] = 1.0
                v[1] = x[j, 0] - points[k, 0]
                v[2] = x[j, 1] - points[k, 1]
                v[3] = x[j, 2] - points[k, 2]
                for a in range(4):
                    for b in range(a + 1):
                        m[a, b] += om * v[a] * v[b]
            if not _cholesky_solve_e1(m, c):
                bad[k] = True
                continue
            for q in range(cnt):
                j = i if q == 0 else idx[ptr[i] + q - 1]
                shares[o + q] = shares[o + q] * (
                    c[0]
                    + c[1] * (x[j, 0] - points[k, 0])
                    + c[2] * (x[j, 1] - points[k, 1])
                    + c[3] * (x[j, 2] - points[k, 2])
                )
    return shares, bad.any()


@njit(inline="always", cache=True)
def _spread_weight(x, i, j, re, q):
    """omega_j of ``spread_surface_forces``: w(r_e / 4) = 3 (~ w(l0/2)) on the particle, else w(r_ij)."""
    if q == 0:
        return re / (0.25 * re) - 1.0
    r = np.sqrt((x[j, 0] - x[i, 0]) ** 2 + (x[j, 1] - x[i, 1]) ** 2 + (x[j, 2] - x[i, 2]) ** 2)
    return max(re / r - 1.0, 0.0)


@njit(inline="always", cache=True)
def _cholesky_solve_e1(m, c):
    """c = M^-1 e_1 for the SPD 4 x 4 matrix whose lower triangle is ``m`` (overwritten by L);
    False for a matrix that is not positive definite (a surface particle with fewer than four
    neighbours off a plane: a drop tearing apart), on which ``spread_surface_forces`` raises
    numpy's LinAlgError, as numpy's solve of a singular matrix does, so that a run stops with
    its last good state."""
    for a in range(4):
        d = m[a, a]
        for b in range(a):
            d -= m[a, b] * m[a, b]
        # a pivot lost to round-off against its own diagonal (also NaN): the directions of the
        # neighbours span less than the four unknowns (a drop's surface keeps >= 0.2: measured on
        # the a/6 and a/12 ring-shell lattices flattened to eps = -0.2)
        if not d > 1e-10 * m[a, a]:
            return False
        m[a, a] = np.sqrt(d)
        for r in range(a + 1, 4):
            t = m[r, a]
            for b in range(a):
                t -= m[r, b] * m[a, b]
            m[r, a] = t / m[a, a]
    # L y = e_1, then L^T c = y
    for a in range(4):
        t = 1.0 if a == 0 else 0.0
        for b in range(a):
            t -= m[a, b] * c[b]
        c[a] = t / m[a, a]
    for a in range(3, -1, -1):
        t = c[a]
        for b in range(a + 1, 4):
            t -= m[b, a] * c[b]
        c[a] = t / m[a, a]
    return True
