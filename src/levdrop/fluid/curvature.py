"""Mean curvature kappa of the drop surface from the surface particles (article section 2.3).

For each surface particle i: a local frame (t1, t2, n) with n the outward normal,
the heights zeta_j = (x_j - x_i) . n of the surface particles within ``radius`` over
their tangent coordinates (xi, eta), and a weighted least-squares fit

    zeta = c0 + c1 xi + c2 eta + (A xi^2 + 2 B xi eta + C eta^2)/2 [+ Q (xi^2 + eta^2)^2]

(the "curvature of a fitted surface" of the article).  The fit is done twice, the
second time in the frame of the first fit's normal, so the slope at i is ~0 and
the principal curvatures k1, k2 are minus the eigenvalues of [[A, B], [B, C]].

Two corrections, both geometric:

* the isotropic quartic term Q (``quartic``) absorbs the rho^4/(8 R^3) term of a
  sphere's height, which otherwise biases a paraboloid fit over a window of
  radius rho_w by ~ +rho_w^2/(4 R^2) (5 % at l0 = a/6 with rho_w = 3 l0);
* particle centres lie a distance h = l0/2 inside the surface of the fluid they
  represent (a particle is a cube of side l0).  The fluid surface is the parallel
  surface at distance h, whose principal curvatures are k/(1 + k h); kappa is
  computed there (for a sphere: 2/(R_c + h) rather than 2/R_c, a 4 % difference at
  l0 = a/12).

Returns kappa (k1 + k2, positive for a convex drop: p_inside - p_outside = sigma
kappa), the fitted outward normals, and the surface points x_i + (c0 + h) n on the
fluid surface.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .neighbours import NeighbourList, neighbour_list
from .operators import REASSOCIATED_SUMS
from .registry import Registry

# the mean-curvature forms by name (scene key numerics.mps.curvature_form):
# (xs, normals, spacing, radius_ratio, neighbours=None) -> (kappa, normals, surface points), as
# ``surface_curvature``
curvature_forms: Registry = Registry("numerics.mps.curvature_form")


@njit(cache=True)
def _frame(n, t1, t2):
    """The tangent frame of the unit normal n, written into t1 and t2: t1 = n x e / |n x e|,
    t2 = n x t1 with e the axis least aligned with n (the products and sums of np.cross and
    np.sum, written out)."""
    if abs(n[0]) < 0.6:
        e0, e1, e2 = 1.0, 0.0, 0.0
    elif abs(n[1]) < 0.6:
        e0, e1, e2 = 0.0, 1.0, 0.0
    else:
        e0, e1, e2 = 0.0, 0.0, 1.0
    t1[0] = n[1] * e2 - n[2] * e1
    t1[1] = n[2] * e0 - n[0] * e2
    t1[2] = n[0] * e1 - n[1] * e0
    t1 /= np.sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2])
    t2[0] = n[1] * t1[2] - n[2] * t1[1]
    t2[1] = n[2] * t1[0] - n[0] * t1[2]
    t2[2] = n[0] * t1[1] - n[1] * t1[0]


@njit(cache=True, fastmath=REASSOCIATED_SUMS)
def _fit(xs, i, rows, n, radius, quartic, scale, t1, t2, weight, basis, height, mat, rhs, out):
    """One weighted least-squares height fit around particle i in the frame (t1, t2, n): the
    coefficients into ``out`` (NaN where the window holds too few points).  Scratch, sized by
    the caller (``_curvature``, once per block of particles): weight, height (>= len(rows) + 1),
    basis (7, >= len(rows) + 1), mat (nb, nb), rhs (nb,).  The points in the window are gathered
    first, each basis function a contiguous row, and each entry of the normal equations is then
    one re-associated sum (``operators.REASSOCIATED_SUMS``) that the compiler vectorises over the
    points: at a/12 (1 660 surface particles; best of 5 x 50 calls, 2026-12-18) ``_curvature``
    took 2.87 -> 2.09 ms on one thread and 1.64 -> 1.27 ms on two against the point-major layout
    summed in window order; kappa moved by 1e-15 relative."""
    _frame(n, t1, t2)
    nb = 7 if quartic else 6
    k = 0
    for q in range(-1, len(rows)):
        j = np.int64(i) if q < 0 else np.int64(rows[q])
        dx = xs[j, 0] - xs[i, 0]
        dy = xs[j, 1] - xs[i, 1]
        dz = xs[j, 2] - xs[i, 2]
        r2 = dx * dx + dy * dy + dz * dz
        s = 1.0 - r2 / (radius * radius)
        if s <= 0.0:
            continue
        weight[k] = s * s
        xi = (dx * t1[0] + dy * t1[1] + dz * t1[2]) / scale
        et = (dx * t2[0] + dy * t2[1] + dz * t2[2]) / scale
        height[k] = (dx * n[0] + dy * n[1] + dz * n[2]) / scale
        basis[0, k] = 1.0
        basis[1, k] = xi
        basis[2, k] = et
        basis[3, k] = 0.5 * xi * xi
        basis[4, k] = xi * et
        basis[5, k] = 0.5 * et * et
        if quartic:
            rr = xi * xi + et * et
            basis[6, k] = rr * rr
        k += 1
    out[:] = np.nan
    if k < nb + 2:
        return
    # normal equations: upper triangle only (the matrix is symmetric), mirrored below
    for a in range(nb):
        r = 0.0
        for q in range(k):
            r += (weight[q] * basis[a, q]) * height[q]
        rhs[a] = r
        for b in range(a, nb):
            s = 0.0
            for q in range(k):
                s += (weight[q] * basis[a, q]) * basis[b, q]
            mat[a, b] = s
    for a in range(nb):
        for b in range(a):
            mat[a, b] = mat[b, a]
    # tiny Tikhonov term on the quartic coefficient: keeps the fit defined on sparse patches
    if quartic:
        mat[6, 6] += 1e-6 * mat[0, 0]
    _solve_small(mat, rhs, out)


@njit(cache=True)
def _solve_small(mat, rhs, out):
    """out = mat^-1 rhs by Gaussian elimination with partial pivoting (LAPACK gesv's
    algorithm, in place; mat and rhs are overwritten).  A 7x7 system: inline, it costs a
    fraction of a LAPACK call's set-up.  A zero pivot leaves NaN (the fit is undefined)."""
    nb = rhs.shape[0]
    for k in range(nb):
        piv = k
        big = abs(mat[k, k])
        for r in range(k + 1, nb):
            if abs(mat[r, k]) > big:
                big = abs(mat[r, k])
                piv = r
        if big == 0.0:
            out[:] = np.nan
            return
        if piv != k:
            for c in range(k, nb):
                tmp = mat[k, c]
                mat[k, c] = mat[piv, c]
                mat[piv, c] = tmp
            tmp = rhs[k]
            rhs[k] = rhs[piv]
            rhs[piv] = tmp
        for r in range(k + 1, nb):
            f = mat[r, k] / mat[k, k]
            for c in range(k + 1, nb):
                mat[r, c] -= f * mat[k, c]
            rhs[r] -= f * rhs[k]
    for k in range(nb - 1, -1, -1):
        s = rhs[k]
        for c in range(k + 1, nb):
            s -= mat[k, c] * out[c]
        out[k] = s / mat[k, k]


@njit(cache=True, fastmath=REASSOCIATED_SUMS)
def _kernel_mean_curvature(xs, i, rows, n, t1, t2, radius, c, scale, fit_mean):
    """Mean curvature k1 + k2 of the centre surface at particle i in Laplacian form.

    kappa = -4 sum_j w_j zeta_j / sum_j w_j rho_j^2 (zeta_j = (x_j - x_i) . n, rho_j the
    tangential distance, w_j the fit weights): for heights on a paraboloid sampled
    isotropically this is -(A + C) exactly.  Its response to a displacement pattern
    h of the surface particles is a graph Laplacian with positive weights,
    4 sum_j w_ij (h_i - h_j) / sum w rho^2 >= 0 at every wavelength, whereas the
    curvature of a least-squares fit over a compact window is a Savitzky-Golay-type
    second-derivative filter whose response turns negative at short wavelengths: a
    surface ripple of that wavelength then LOWERS the Laplace pressure under its
    crests and grows (the capillary instability of a 3 l0 window, and of the
    iso-latitude ring lattice at 2.5 l0).  The smooth parts the kernel form gets
    wrong are taken from the fit: its slope (c1, c2) against the first moments, its
    Hessian anisotropy (A - C, B) against the anisotropy of the sample's second
    moments, and the rho^4 term of a sphere of that curvature.
    """
    m1x = 0.0
    m1y = 0.0
    mxx = 0.0
    myy = 0.0
    mxy = 0.0
    m4 = 0.0
    sz = 0.0
    for q in range(len(rows)):
        j = rows[q]
        dx = xs[j, 0] - xs[i, 0]
        dy = xs[j, 1] - xs[i, 1]
        dz = xs[j, 2] - xs[i, 2]
        r2 = dx * dx + dy * dy + dz * dz
        s = 1.0 - r2 / (radius * radius)
        if s <= 0.0:
            continue
        wgt = s * s
        xi = dx * t1[0] + dy * t1[1] + dz * t1[2]
        et = dx * t2[0] + dy * t2[1] + dz * t2[2]
        ze = dx * n[0] + dy * n[1] + dz * n[2]
        rr = xi * xi + et * et
        m1x += wgt * xi
        m1y += wgt * et
        mxx += wgt * xi * xi
        myy += wgt * et * et
        mxy += wgt * xi * et
        m4 += wgt * rr * rr
        sz += wgt * ze
    m2 = mxx + myy
    if m2 <= 0.0:
        return fit_mean
    a = c[3] / scale
    b = c[4] / scale
    cc = c[5] / scale
    # sum w zeta = c1 m_xi + c2 m_eta + (A+C) m2/4 + [(A-C)(mxx-myy) + 4 B mxy]/4 + Q m4
    base = -4.0 * (sz - c[1] * m1x - c[2] * m1y) / m2 + ((a - cc) * (mxx - myy) + 4.0 * b * mxy) / m2
    # sphere of mean curvature k: zeta = -k rho^2/4 - k^3 rho^4/64 -> base = k + k^3 m4/(16 m2)
    k = fit_mean
    for _ in range(3):
        k = base - k * k * k * m4 / (16.0 * m2)
    return k


# surface particles per parallel block of ``_curvature`` (each block allocates its scratch once)
CURVATURE_BLOCK = 64


@njit(cache=True, parallel=True, fastmath=REASSOCIATED_SUMS)
def _curvature(xs, normals0, ptr, idx, radius, h, quartic, scale, kernel_form):
    ns = xs.shape[0]
    kappa = np.full(ns, np.nan)
    normals = normals0.copy()
    offset = np.zeros(ns)
    nb = 7 if quartic else 6
    longest = 0
    for i in range(ns):
        longest = max(longest, ptr[i + 1] - ptr[i])
    for blk in prange((ns + CURVATURE_BLOCK - 1) // CURVATURE_BLOCK):
        n = np.empty(3)
        t1 = np.empty(3)
        t2 = np.empty(3)
        weight = np.empty(longest + 1)
        height = np.empty(longest + 1)
        basis = np.empty((7, longest + 1))
        mat = np.empty((nb, nb))
        rhs = np.empty(nb)
        c = np.empty(nb)
        for i in range(blk * CURVATURE_BLOCK, min(ns, (blk + 1) * CURVATURE_BLOCK)):
            rows = idx[ptr[i] : ptr[i + 1]]
            n[0] = normals0[i, 0]
            n[1] = normals0[i, 1]
            n[2] = normals0[i, 2]
            ok = True
            for it in range(2):
                _fit(
                    xs,
                    np.int64(i),
                    rows,
                    n,
                    radius,
                    quartic,
                    scale,
                    t1,
                    t2,
                    weight,
                    basis,
                    height,
                    mat,
                    rhs,
                    c,
                )
                if np.isnan(c[0]):
                    ok = False
                    break
                if it == 0:  # the normal tilted by the fitted slope, renormalised
                    m0 = n[0] - c[1] * t1[0] - c[2] * t2[0]
                    m1 = n[1] - c[1] * t1[1] - c[2] * t2[1]
                    m2 = n[2] - c[1] * t1[2] - c[2] * t2[2]
                    norm = np.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
                    n[0] = m0 / norm
                    n[1] = m1 / norm
                    n[2] = m2 / norm
            if not ok:
                continue
            a = c[3] / scale
            b = c[4] / scale
            cc = c[5] / scale
            # (Q only shapes the fit; the curvature at the point is that of the quadratic part)
            # principal curvatures of the particle-centre surface (convex -> positive)
            tr = -(a + cc)
            det = a * cc - b * b
            disc = np.sqrt(max(0.25 * tr * tr - det, 0.0))
            if kernel_form:
                # mean curvature in the (stable) Laplacian form; the split into k1, k2
                # (needed only for the l0/2 offset below) from the fit
                tr = _kernel_mean_curvature(xs, np.int64(i), rows, n, t1, t2, radius, c, scale, tr)
            k1 = 0.5 * tr + disc
            k2 = 0.5 * tr - disc
            kappa[i] = k1 / (1.0 + k1 * h) + k2 / (1.0 + k2 * h)
            normals[i, 0] = n[0]
            normals[i, 1] = n[1]
            normals[i, 2] = n[2]
            offset[i] = c[0] * scale + h
    return kappa, normals, offset


@njit(cache=True)
def _fourth_order_correction(xs, kappa, normals, ptr, idx, radius):
    """(m4 / (16 m2)) L kappa, L kappa_i = 4 sum_j w_ij (kappa_i - kappa_j) / m2 ~ -lap_s kappa.

    The Laplacian form responds to a surface ripple of wavenumber k as
    4/m2 sum w (1 - J0(k rho)) = k^2 (1 - k^2 m4/(16 m2) + ...): short of k^2 by
    0.94 (l0/R)^2 for the l = 2 mode (k^2 = 6/R^2, window 2.5 l0), 3 % at a/6.
    Multiplying by (1 + (m4/(16 m2)) L) restores k^2 to that order; both factors
    are positive Laplacian-type operators, so the product stays positive at every
    wavelength (the stability of the kernel form is kept).  Serial: two threads took longer
    than one (a/12: 0.25 against 0.14 ms; a/19: 0.41 against 0.33 ms, cProfile of the l = 2
    drop, 2026-12-18).
    """
    ns = xs.shape[0]
    out = np.zeros(ns)
    for i in range(ns):
        n = normals[i]
        m2 = 0.0
        m4 = 0.0
        s = 0.0
        for q in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[q])
            dx = xs[j, 0] - xs[i, 0]
            dy = xs[j, 1] - xs[i, 1]
            dz = xs[j, 2] - xs[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            u = 1.0 - r2 / (radius * radius)
            if u <= 0.0:
                continue
            wgt = u * u
            zn = dx * n[0] + dy * n[1] + dz * n[2]
            rr = r2 - zn * zn
            m2 += wgt * rr
            m4 += wgt * rr * rr
            s += wgt * (kappa[i] - kappa[j])
        if m2 > 0.0:
            out[i] = (m4 / (16.0 * m2)) * 4.0 * s / m2
    return out


def surface_curvature(
    xs: np.ndarray,
    normals: np.ndarray,
    spacing: float,
    *,
    radius_ratio: float = 2.5,
    quartic: bool = True,
    offset: float | None = None,
    kernel_form: bool = True,
    neighbours: NeighbourList | None = None,
):
    """kappa (Ns,), refined outward normals (Ns, 3), surface points (Ns, 3) of the surface particles xs.

    ``radius_ratio``: fit window radius over l0.  ``offset``: distance from a particle
    centre to the fluid surface (default l0/2).  Particles whose window holds too
    few surface neighbours for the fit get the median curvature of the others.  ``neighbours``:
    the pairs of xs closer than the window radius if the caller has them (exactly
    ``neighbour_list(xs, radius)``, e.g. from ``neighbours.SurfaceNeighbourSearch``).
    """
    xs = np.ascontiguousarray(xs, dtype=np.float64)
    h = 0.5 * spacing if offset is None else float(offset)
    radius = radius_ratio * spacing
    nb = neighbour_list(xs, radius) if neighbours is None else neighbours
    normals = np.ascontiguousarray(normals, dtype=np.float64)
    kappa, nrm, off = _curvature(xs, normals, nb.ptr, nb.idx, radius, h, quartic, spacing, kernel_form)
    bad = ~np.isfinite(kappa)
    if bad.any():
        kappa[bad] = np.median(kappa[~bad]) if (~bad).any() else 0.0
        off[bad] = h
    if kernel_form:
        kappa = kappa + _fourth_order_correction(xs, kappa, nrm, nb.ptr, nb.idx, radius)
    points = xs + off[:, None] * nrm
    return kappa, nrm, points


@curvature_forms.register("kernel")
def kernel_curvature(xs, normals, spacing: float, radius_ratio: float, neighbours=None):
    """Mean curvature in the Laplacian (kernel) form, kappa = -4 sum w zeta / sum w rho^2 with
    the fit's smooth parts and the fourth-order correction (``_kernel_mean_curvature``,
    ``_fourth_order_correction``): a positive response at every wavelength, so short
    surface ripples decay (paper/mps.md)."""
    return surface_curvature(
        xs, normals, spacing, radius_ratio=radius_ratio, kernel_form=True, neighbours=neighbours
    )


@curvature_forms.register("fit")
def fit_curvature(xs, normals, spacing: float, radius_ratio: float, neighbours=None):
    """The least-squares height fit's own curvature, -(A + C) (the article's "curvature of a
    fitted surface"): a Savitzky-Golay-type filter that amplifies some short ripples."""
    return surface_curvature(
        xs, normals, spacing, radius_ratio=radius_ratio, kernel_form=False, neighbours=neighbours
    )
