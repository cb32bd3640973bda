"""MPS particle operators (Koshizuka; article eqs. 8-11) as numba kernels.

Weight w(r) = r_e/r - 1 for r < r_e (article).  Every kernel loops over particles i
in parallel and over the CSR neighbour row of i (``neighbours.NeighbourList``).

Two families, selectable (STUDY section 7):

* ``standard``: the article's operators, gradient eq. (8) with Koshizuka's
  P_hat_i = min(P_i, P_j) stabilisation and the MPS Laplacian
  (2D / lambda d0) sum w (u_j - u_i) for viscosity.  Near a free surface the
  neighbourhood is one-sided, and neither conserves angular momentum: a solid-body
  rotation gets a viscous counter-torque from Omega x sum_j w r_ij != 0.
* ``conservative`` (default): every particle pair exchanges equal and opposite
  forces along the line joining them, so linear AND angular momentum are conserved
  to round-off.  Pressure: the antisymmetric sum form (P_i + P_j - 2 P0) r_ij w/r^2
  with a gauge P0 <= min P (pair forces then always repulsive, no tensile
  instability), the difference form on surface particles, whose missing outer
  neighbours stand for the exterior at the Dirichlet pressure; that surface term
  carries the net force and torque of the boundary pressure and nothing else.
  Viscosity: the MPS analogue of Monaghan's (1997) / Cleary's central form,
  a_i = nu sum_j A_ij w (u_ij . e_ij) e_ij, A = 2 D (D + 2) / sum_j w r^2, which
  approximates nu (lap u + 2 grad div u) (= nu lap u for incompressible flow),
  vanishes identically for solid-body rotation, and dissipates exactly
  2 mu e:e per unit volume for a linear flow.  A is normalised locally (per
  particle, pair value (A_i + A_j)/2) so that a surface particle with half a
  neighbourhood still dissipates 2 mu e:e: the global (per-pair) dissipation of
  the l = 2 oscillation is then right at the surface too.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

DIM = 3


# The pair loops run over unsigned subscripts (``for k in range(np.uintp(ptr[i]), ...)``,
# ``j = np.uintp(idx[k])``): numba guards every subscript of a signed integer against a negative
# (wrap-around) index and none of an unsigned one, and the guard sits in the innermost loop.
# The same arithmetic, so the same numbers bit for bit; measured at a/12 (one thread, the MPS
# step's pair kernels, best of 50 calls each): 20.5 -> 18.6 ms in all.

# The sums over a neighbour row may be re-associated (and a * b + c fused) where that lets LLVM
# vectorise them (AVX-512 gathers over the row): as the acoustic field kernels do
# (``acoustics.green``).  The order is fixed by the compiled code and by the row alone, not by
# the thread count, so runs stay deterministic; the numbers move at round-off (1e-16 relative
# per kernel).  No 'nnan'/'ninf': the finiteness checks still see a NaN.  Used only where it
# was measured to pay (a/12, best of 5 x 100 calls, 2026-12-18, one / two threads, ms):
# viscous_central 0.94 / 1.01 -> 0.67 / 0.58, pressure_gradient_normal_boundary 1.10 / 0.87 ->
# 0.62 / 0.57, the PPE matrix-vector product (``ppe._matvec``) 0.154 -> 0.082 on one thread,
# the curvature fit with its basis stored function-major (``curvature._fit``) 1.64 -> 1.27 on
# two; not where it did not (the filter of the Verlet list and its kernel sums, the PPE
# assembly, the Dirichlet right-hand side), nor where a kernel promises another's numbers bit
# for bit (``ppe_matrix_divergence``), nor in any distance test.
REASSOCIATED_SUMS = {"contract", "reassoc", "nsz"}  # a set: numba takes no frozenset


@njit(cache=True, inline="always")
def weight(r, re):
    return re / r - 1.0 if r < re else 0.0


@njit(cache=True, parallel=True)
def pair_weights(x, ptr, idx, re):
    """The kernel weight w(|r_ij|) of every pair of the list, in its order (the pair kernels
    below that take ``w`` read it instead of a square root and a division per pair; computed
    with the same operations as ``weight(np.sqrt(r2), re)``, so their numbers do not change)."""
    n = x.shape[0]
    w = np.empty(idx.shape[0])
    for i in prange(n):
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            w[k] = weight(np.sqrt(dx * dx + dy * dy + dz * dz), re)
    return w


@njit(cache=True, parallel=True)
def kernel_sums(x, ptr, idx, re):
    """Number density d_i = sum w, deficiency vector sum w r_ij / r^2, second moment sum w r^2."""
    n = x.shape[0]
    d = np.zeros(n)
    dvec = np.zeros((n, 3))
    m2 = np.zeros(n)
    for i in prange(n):
        s = 0.0
        v0 = 0.0
        v1 = 0.0
        v2 = 0.0
        q = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            r = np.sqrt(r2)
            w = weight(r, re)
            s += w
            wr = w / r2  # one division for the three components (as ``neighbours._filter_sums``)
            v0 += wr * dx
            v1 += wr * dy
            v2 += wr * dz
            q += w * r2
        d[i] = s
        dvec[i, 0] = v0
        dvec[i, 1] = v1
        dvec[i, 2] = v2
        m2[i] = q
    return d, dvec, m2


@njit(cache=True, parallel=True)
def divergence(x, u, ptr, idx, pw, coef):
    """div u_i = (D/d0) sum_j (u_j - u_i) . r_ij w / r^2   (coef = D/d0); ``pw`` the pairs'
    weights (``pair_weights``)."""
    n = x.shape[0]
    out = np.zeros(n)
    for i in prange(n):
        s = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            w = pw[k]
            s += ((u[j, 0] - u[i, 0]) * dx + (u[j, 1] - u[i, 1]) * dy + (u[j, 2] - u[i, 2]) * dz) * w / r2
        out[i] = coef * s
    return out


@njit(cache=True, parallel=True, fastmath=REASSOCIATED_SUMS)
def viscous_central(x, u, ptr, idx, pw, a_loc):
    """sum_j (A_i + A_j)/2 w (u_ij . e_ij) e_ij : central pair forces (times nu -> acceleration);
    ``pw`` the pairs' weights (``pair_weights``)."""
    n = x.shape[0]
    out = np.zeros((n, 3))
    for i in prange(n):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            w = pw[k]
            proj = ((u[j, 0] - u[i, 0]) * dx + (u[j, 1] - u[i, 1]) * dy + (u[j, 2] - u[i, 2]) * dz) / r2
            c = 0.5 * (a_loc[i] + a_loc[j]) * w * proj
            a0 += c * dx
            a1 += c * dy
            a2 += c * dz
        out[i, 0] = a0
        out[i, 1] = a1
        out[i, 2] = a2
    return out


@njit(cache=True, parallel=True)
def laplacian_vector(x, u, ptr, idx, re, coef):
    """Standard MPS Laplacian (2D / lambda d0) sum_j w (u_j - u_i) of a vector field."""
    n = x.shape[0]
    out = np.zeros((n, 3))
    for i in prange(n):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            w = weight(np.sqrt(dx * dx + dy * dy + dz * dz), re)
            a0 += w * (u[j, 0] - u[i, 0])
            a1 += w * (u[j, 1] - u[i, 1])
            a2 += w * (u[j, 2] - u[i, 2])
        out[i, 0] = coef * a0
        out[i, 1] = coef * a1
        out[i, 2] = coef * a2
    return out


@njit(cache=True, parallel=True)
def pressure_gradient_conservative(x, p, p0, surface, ptr, idx, re, coef):
    """grad P_i: sum form (P_i + P_j - 2 P0) on interior particles, difference form on surface ones.

    coef = D/d0.  For a pair of interior particles the terms are equal and opposite
    and along r_ij: momentum and angular momentum are exchanged, never created.
    """
    n = x.shape[0]
    out = np.zeros((n, 3))
    for i in prange(n):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            w = weight(np.sqrt(r2), re)
            if surface[i]:
                c = (p[j] - p[i]) * w / r2
            else:
                c = ((p[i] - p0) + (p[j] - p0)) * w / r2
            a0 += c * dx
            a1 += c * dy
            a2 += c * dz
        out[i, 0] = coef * a0
        out[i, 1] = coef * a1
        out[i, 2] = coef * a2
    return out


@njit(cache=True, parallel=True, fastmath=REASSOCIATED_SUMS)
def pressure_gradient_normal_boundary(x, p, p0, surface, normals, beta, p_ref, ptr, idx, pw, coef):
    """grad P_i as ``pressure_gradient_conservative``, with the surface particles'
    boundary term along their fitted outward normal n_i.

    On a surface particle the difference form splits exactly into the pairwise sum form
    and a boundary term:  sum_j (P_j - P_i) r_ij w/r^2 = sum_j (P_i + P_j - 2 P0) r_ij w/r^2
    - 2 (P_i - P0) dvec_i,  dvec_i = sum_j r_ij w/r^2 (the deficiency vector).  The sum
    form is central and antisymmetric (no net force or torque), so the boundary term is
    the whole force of the exterior on the drop; its direction is that of dvec_i, which
    on a chiral or otherwise irregular lattice is tilted from the surface normal (a
    spurious torque and force of the boundary pressure).  Here the boundary term is
    -2 (P_i - P0 + beta_i (P_i - p_ref)) (dvec_i . n_i) n_i: a pressure acts normally to
    the surface whatever the lattice.  ``normals`` (N, 3): the fitted outward normal of
    each surface particle (rows of interior particles unused).  ``beta`` (N,), ``p_ref``:
    the area correction of the surface pressure's departure from its mean p_ref
    (``terms.boundary_area_factor``); beta = 0 gives the plain projection.  ``pw``: the pairs'
    weights (``pair_weights``).
    """
    n = x.shape[0]
    out = np.zeros((n, 3))
    for i in prange(n):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        b0 = 0.0
        b1 = 0.0
        b2 = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            w = pw[k] / r2
            c = ((p[i] - p0) + (p[j] - p0)) * w
            a0 += c * dx
            a1 += c * dy
            a2 += c * dz
            b0 += w * dx
            b1 += w * dy
            b2 += w * dz
        if surface[i]:
            dn = b0 * normals[i, 0] + b1 * normals[i, 1] + b2 * normals[i, 2]
            s = 2.0 * ((p[i] - p0) + beta[i] * (p[i] - p_ref)) * dn
            a0 -= s * normals[i, 0]
            a1 -= s * normals[i, 1]
            a2 -= s * normals[i, 2]
        out[i, 0] = coef * a0
        out[i, 1] = coef * a1
        out[i, 2] = coef * a2
    return out


@njit(cache=True, parallel=True)
def pressure_gradient_standard(x, p, ptr, idx, re, coef, use_min):
    """Article eq. (8); with ``use_min`` P_i is replaced by P_hat_i = min(P_i, min_j P_j)
    (Koshizuka & Oka 1996), which keeps every pair repulsive at the price of an
    outward push on particles with a one-sided neighbourhood."""
    n = x.shape[0]
    out = np.zeros((n, 3))
    for i in prange(n):
        pmin = p[i]
        if use_min:
            for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
                pmin = min(pmin, p[idx[k]])
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            w = weight(np.sqrt(r2), re)
            c = (p[j] - pmin) * w / r2
            a0 += c * dx
            a1 += c * dy
            a2 += c * dz
        out[i, 0] = coef * a0
        out[i, 1] = coef * a1
        out[i, 2] = coef * a2
    return out


@njit(cache=True, parallel=True)
def _ppe_layout(ptr, idx, surface):
    """The PPE matrix's rows: ``row_of`` (N,) each interior particle's row (-1 on surface particles),
    ``rows`` (M,) the particle of each row, and the CSR ``indptr`` of the interior pairs (each row's
    diagonal first, so one entry more than its interior neighbours)."""
    n = surface.shape[0]
    row_of = np.full(n, -1, np.int64)
    m = 0
    for i in range(n):
        if not surface[i]:
            row_of[i] = m
            m += 1
    rows = np.empty(m, np.int64)
    for i in range(n):
        if row_of[i] >= 0:
            rows[row_of[i]] = i
    indptr = np.zeros(m + 1, np.int64)
    for r in prange(m):
        i = rows[r]
        c = 1
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            if not surface[idx[k]]:
                c += 1
        indptr[r + 1] = c
    for r in range(m):
        indptr[r + 1] += indptr[r]
    return row_of, rows, indptr


@njit(cache=True, parallel=True)
def ppe_matrix(x, ptr, idx, re, surface, coef):
    """The pressure Poisson matrix (eq. 11) over interior particles, as CSR.

    Row i (interior):  coef [ d_i P_i - sum_{j interior} w_ij P_j ] = b_i, i.e. minus the
    MPS Laplacian with the surface particles' known (Dirichlet) pressures moved to
    the right-hand side.  Symmetric and diagonally dominant -> SPD: conjugate gradients.
    Each row stores its diagonal first, then its interior neighbours in increasing
    column.  Returns (row_of (N,) with -1 on surface particles, indptr (int64),
    indices (int32: half the memory traffic of the solver's matrix-vector products),
    data).
    """
    row_of, rows, indptr = _ppe_layout(ptr, idx, surface)
    m = rows.shape[0]
    indices = np.empty(indptr[m], np.int32)
    data = np.empty(indptr[m])
    for r in prange(m):
        i = rows[r]
        q = indptr[r] + 1
        diag = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            w = weight(np.sqrt(dx * dx + dy * dy + dz * dz), re)
            diag += w
            if not surface[j]:
                indices[q] = row_of[j]
                data[q] = -coef * w
                q += 1
        indices[indptr[r]] = r
        data[indptr[r]] = coef * diag
    return row_of, indptr, indices, data


@njit(cache=True, parallel=True)
def dirichlet_rhs(ptr, idx, pw, surface, coef, p_surface):
    """sum over surface neighbours j of coef w_ij P_j, for each particle (used on interior rows);
    ``pw`` the pairs' weights (``pair_weights``)."""
    n = ptr.shape[0] - 1
    out = np.zeros(n)
    for i in prange(n):
        if surface[i]:
            continue
        s = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            if surface[j]:
                s += pw[k] * p_surface[j]
        out[i] = coef * s
    return out


def lattice_constants(re: float, spacing: float) -> tuple[float, float]:
    """d0 and lambda0 = sum w r^2 / sum w of a particle deep inside the cubic lattice.

    They normalise every operator (article: 'd0 its value in the initial lattice');
    taken from the ideal lattice so that they do not depend on which lattice was
    used to fill the drop (the spherical-shell lattice has no uniform interior).
    """
    m = int(np.ceil(re / spacing)) + 1
    k = np.arange(-m, m + 1, dtype=float)
    g = np.stack(np.meshgrid(k, k, k, indexing="ij"), axis=-1).reshape(-1, 3) * spacing
    r = np.linalg.norm(g, axis=1)
    r = r[(r > 0) & (r < re)]
    w = re / r - 1.0
    return float(w.sum()), float((w * r * r).sum() / w.sum())


@njit(cache=True, parallel=True)
def near_surface(ptr, idx, surface):
    """True for particles that are on the surface or have a surface particle within r_e."""
    n = surface.shape[0]
    out = np.zeros(n, np.bool_)
    for i in prange(n):
        if surface[i]:
            out[i] = True
            continue
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            if surface[idx[k]]:
                out[i] = True
                break
    return out


@njit(cache=True, parallel=True)
def normal_strain_rate(x, u, sidx, normals, ptr, idx, re):
    """e_nn = n . grad u . n at the particles sidx, from the renormalised (first-order
    consistent, one-sided-safe) gradient G = [sum w r_ij u_ij^T / r^2] [sum w r_ij r_ij^T / r^2]^-1."""
    ns = sidx.shape[0]
    out = np.zeros(ns)
    for q in prange(ns):
        i = sidx[q]
        m = np.zeros((3, 3))
        b = np.zeros((3, 3))
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            r = np.empty(3)
            du = np.empty(3)
            for a in range(3):
                r[a] = x[j, a] - x[i, a]
                du[a] = u[j, a] - u[i, a]
            r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
            w = weight(np.sqrt(r2), re) / r2
            for a in range(3):
                for c in range(3):
                    m[a, c] += w * r[a] * r[c]
                    b[a, c] += w * du[a] * r[c]  # b[a, c] ~ sum du_a r_c
        g = b @ np.linalg.inv(m)  # g[a, c] = du_a / dx_c
        n = normals[q]
        s = 0.0
        for a in range(3):
            for c in range(3):
                s += n[a] * g[a, c] * n[c]
        out[q] = s
    return out


@njit(cache=True, parallel=True)
def normal_pressure_gradient_rows(x, p, p0, rows, normals, beta, p_ref, ptr, idx, re, coef):
    """n_i . grad P_i of ``pressure_gradient_normal_boundary`` at the surface particles ``rows``
    only (normals, beta: theirs, in that order): what the semi-implicit surface tension needs
    of the correction at every update of its fixed point (``capillary``), ~5x cheaper than the
    gradient at every particle.  The same terms, summed along n_i as they come."""
    ns = rows.shape[0]
    out = np.zeros(ns)
    for q in prange(ns):
        i = rows[q]
        n0 = normals[q, 0]
        n1 = normals[q, 1]
        n2 = normals[q, 2]
        a = 0.0
        b = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            w = weight(np.sqrt(r2), re) / r2
            rn = dx * n0 + dy * n1 + dz * n2
            a += ((p[i] - p0) + (p[j] - p0)) * w * rn
            b += w * rn
        a -= 2.0 * ((p[i] - p0) + beta[q] * (p[i] - p_ref)) * b
        out[q] = coef * a
    return out


@njit(cache=True, parallel=True)
def ppe_matrix_divergence(x, u, ptr, idx, pw, surface, coef, div_coef):
    """``ppe_matrix`` and, on its interior rows, ``divergence`` of u (zero on surface particles,
    whose rows the PPE does not have) from one pass over the pairs: the same operations in
    the same order as the two kernels, so bit for bit their numbers, reading each pair once;
    ``pw`` the pairs' weights (``pair_weights``)."""
    n = x.shape[0]
    row_of, rows, indptr = _ppe_layout(ptr, idx, surface)
    m = rows.shape[0]
    indices = np.empty(indptr[m], np.int32)
    data = np.empty(indptr[m])
    div = np.zeros(n)
    for r in prange(m):
        i = rows[r]
        q = indptr[r] + 1
        diag = 0.0
        s = 0.0
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            w = pw[k]
            diag += w
            s += ((u[j, 0] - u[i, 0]) * dx + (u[j, 1] - u[i, 1]) * dy + (u[j, 2] - u[i, 2]) * dz) * w / r2
            if not surface[j]:
                indices[q] = row_of[j]
                data[q] = -coef * w
                q += 1
        indices[indptr[r]] = r
        data[indptr[r]] = coef * diag
        div[i] = div_coef * s
    return row_of, indptr, indices, data, div


@njit(cache=True, parallel=True)
def pressure_gradient_renormalised_rows(x, p, rows, ptr, idx, pw):
    """The renormalised difference gradient M_i^-1 sum_j (P_j - P_i) w r_ij / r^2 with
    M_i = sum_j w r_ij r_ij^T / r^2 (the corrective matrix of Khayyer & Gotoh 2011, J. Comput.
    Phys. 230, 3093; Randles & Libersky 1996 in SPH) at the particles ``rows`` (N_r, 3): exact
    for a linear pressure on any neighbourhood, the one-sided one of a surface particle
    included (its missing neighbours are in effect filled with the linear extrapolation of the
    pressure).  Neither antisymmetric nor central: it conserves momentum and angular momentum
    only up to its discretisation error (``terms.renormalised_free_boundary`` removes the net
    force and torque).  ``pw``: the pairs' weights (``pair_weights``)."""
    nr = rows.shape[0]
    out = np.zeros((nr, 3))
    for q in prange(nr):
        i = rows[q]
        m = np.zeros((3, 3))
        s = np.zeros(3)
        r = np.empty(3)
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            r[0] = x[j, 0] - x[i, 0]
            r[1] = x[j, 1] - x[i, 1]
            r[2] = x[j, 2] - x[i, 2]
            r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
            w = pw[k] / r2
            dp = p[j] - p[i]
            for a in range(3):
                s[a] += w * dp * r[a]
                for c in range(3):
                    m[a, c] += w * r[a] * r[c]
        g = np.linalg.solve(m, s)
        out[q, 0] = g[0]
        out[q, 1] = g[1]
        out[q, 2] = g[2]
    return out
