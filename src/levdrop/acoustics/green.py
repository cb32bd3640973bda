"""Point-source kernels of DPSM (article eqs. 5-6), as numba loops.

Free-space Green's function of the time-harmonic wave equation, convention
e^{j omega t}, outgoing waves (Placko & Kundu 2007, ch. 1):

    G(r) = exp(-j k r) / r,        k complex allowed (Im k < 0 is a lossy medium).

A source of strength A at y gives at x, with d = x - y, r = |d|, d^ = d / r:

    p   = A G(r)                                                     (eq. 5)
    u   = -grad p / (j omega rho0)
        = A (1 + j k r) exp(-j k r) / (j omega rho0 r^3) d           (eq. 6)
    du_a/dx_b = A exp(-j k r) / (j omega rho0 r^3)
                [ (1 + j k r) delta_ab + (k^2 r^2 - 3 - 3 j k r) d^_a d^_b ]

Sign of eq. 6: the article writes u_j = sum A_i (n_j . r_ij)(j k + 1/r_ij)
exp(-j k r_ij) / (j omega rho0 r_ij).  This equals n_j . (-grad p) / (j omega rho0)
exactly when r_ij is the UNIT vector pointing FROM source i TO observation point j;
that is the convention here (the scan's typesetting of that factor is garbled; the
form above is the dimensionally consistent one).  The trace of the velocity gradient
is k^2 p / (j omega rho0) = -lap p / (j omega rho0), as it must be.

Speed.  The cost of every kernel is the complex exponential, evaluated once per
(target, source) pair.  glibc's sin/cos cost ~20 ns each on the study machine and no
SVML is available to numba, so exp(-j k r) = exp(Im(k) r) (cos(Re(k) r) - j sin(Re(k) r))
is computed with the fdlibm minimax polynomials (sin/cos on [-pi/4, pi/4] after a
3-part Cody-Waite reduction by pi/2; exp by a degree-13 Taylor polynomial after
reduction by ln 2 and an exact 2^n table).  These are straight-line arithmetic that
LLVM vectorises; accuracy is 1-2 ulp (tested against numpy in tests/test_green.py),
about 10x faster than libm here.  The reduction is exact while |Re(k) r| < 1e6 and
Im(k) r <= 709; the wrappers check both.

All kernels are complex128.  Matrix kernels return Fortran-ordered arrays, so that
LAPACK (scipy.linalg.lu_factor with overwrite_a) factorises them in place without a
copy; their outer prange loop runs over sources (one contiguous column each).  Field
kernels never form a matrix: prange over targets, inner loop over sources; they allow
re-association of the sum over sources (fastmath 'reassoc') so that it vectorises -
the order is fixed by the compiled code, so results are still deterministic.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

# error_model="numpy": a division by r = 0 gives inf/nan instead of a Python exception
# inside the parallel loop; DPSM never puts a target on a source (every source sits
# r_s behind its boundary) and the callers check finiteness.
_MATRIX = dict(cache=True, parallel=True, error_model="numpy", fastmath={"contract"})
_FIELD = dict(cache=True, parallel=True, error_model="numpy", fastmath={"contract", "reassoc", "nsz"})

# ----------------------------------------------------------------- elementary functions
# fdlibm k_sin.c / k_cos.c minimax coefficients on [-pi/4, pi/4]
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
# pi/2 in three pieces (fdlibm e_rem_pio2.c): n * _PIO2_1 is exact for |n| < 2^20
_PIO2_1, _PIO2_2, _PIO2_3 = 1.57079632673412561417e00, 6.07710050630396597660e-11, 2.02226624871116645580e-21
_TWO_OVER_PI = 6.36619772367581382433e-01
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00
_POW2 = np.array([math.ldexp(1.0, n) for n in range(-1074, 1024)])  # exact 2^n, n in [-1074, 1023]
SINCOS_MAX_ARG = 1.0e6  # |Re(k) r| below which the pi/2 reduction is exact
EXP_MAX_ARG = 709.0  # Im(k) r above which exp overflows


@njit(inline="always", cache=True)
def _sincos(x):
    """(sin x, cos x), 1-2 ulp for |x| < SINCOS_MAX_ARG, branch-free (vectorisable)."""
    n = math.floor(x * _TWO_OVER_PI + 0.5)
    y = ((x - n * _PIO2_1) - n * _PIO2_2) - n * _PIO2_3
    z = y * y
    s = y + y * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    c = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    q = np.int64(n) & 3
    odd = (q & 1) == 1
    sq = c if odd else s
    cq = s if odd else c
    if q == 1 or q == 2:
        cq = -cq
    if q >= 2:
        sq = -sq
    return sq, cq


@njit(inline="always", cache=True)
def _exp(x):
    """exp(x), 1 ulp for x <= EXP_MAX_ARG; 0 below the subnormal range."""
    n = math.floor(x * _INV_LN2 + 0.5)
    n = min(max(n, -1074.0), 1023.0)
    y = (x - n * _LN2_HI) - n * _LN2_LO  # |y| <= ln2/2: Taylor remainder y^14/14! < 5e-18
    p = 1.0 / 479001600  # Horner, 1/13! ... 1/0!
    p = p * y + 1.0 / 39916800
    p = p * y + 1.0 / 3628800
    p = p * y + 1.0 / 362880
    p = p * y + 1.0 / 40320
    p = p * y + 1.0 / 5040
    p = p * y + 1.0 / 720
    p = p * y + 1.0 / 120
    p = p * y + 1.0 / 24
    p = p * y + 1.0 / 6
    p = p * y + 0.5
    p = p * y + 1.0
    p = p * y + 1.0
    e = p * _POW2[np.int64(n) + 1074]
    return 0.0 if x < -745.2 else e


@njit(inline="always", cache=True)
def _expmjkr(kr, ki, r):
    """exp(-j k r) for k = kr + j ki, as (real, imag)."""
    a = _exp(ki * r)
    s, c = _sincos(kr * r)
    return a * c, -a * s


# --------------------------------------------------------------------------- matrices
@njit(inline="always", cache=True)
def _source_columns(sources, strengths):
    """The field kernels' source coordinates and strengths as contiguous real columns (the inner
    loop over sources then reads five unit-stride arrays)."""
    return (
        sources[:, 0].copy(),
        sources[:, 1].copy(),
        sources[:, 2].copy(),
        strengths.real.copy(),
        strengths.imag.copy(),
    )


@njit(**_MATRIX)
def pressure_matrix(targets, sources, k):
    """M_p[i, s] = G(|x_i - y_s|)  (eq. 5). (n_t, n_s) complex128, Fortran order."""
    nt = targets.shape[0]
    ns = sources.shape[0]
    tx = targets[:, 0].copy()
    ty = targets[:, 1].copy()
    tz = targets[:, 2].copy()
    kr = k.real
    ki = k.imag
    out = np.empty((ns, nt), dtype=np.complex128)
    for s in prange(ns):
        y0 = sources[s, 0]
        y1 = sources[s, 1]
        y2 = sources[s, 2]
        for i in range(nt):
            d0 = tx[i] - y0
            d1 = ty[i] - y1
            d2 = tz[i] - y2
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            er, ei = _expmjkr(kr, ki, r)
            inv = 1.0 / r
            out[s, i] = complex(er * inv, ei * inv)
    return out.T


@njit(**_MATRIX)
def normal_velocity_matrix(targets, normals, sources, k, omega, rho0):
    """M_u[i, s] = n_i . u(x_i) of a unit source at y_s  (eq. 6). Fortran order."""
    nt = targets.shape[0]
    ns = sources.shape[0]
    tx = targets[:, 0].copy()
    ty = targets[:, 1].copy()
    tz = targets[:, 2].copy()
    nx = normals[:, 0].copy()
    ny = normals[:, 1].copy()
    nz = normals[:, 2].copy()
    kr = k.real
    ki = k.imag
    w = 1.0 / (omega * rho0)
    out = np.empty((ns, nt), dtype=np.complex128)
    for s in prange(ns):
        y0 = sources[s, 0]
        y1 = sources[s, 1]
        y2 = sources[s, 2]
        for i in range(nt):
            d0 = tx[i] - y0
            d1 = ty[i] - y1
            d2 = tz[i] - y2
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            r = math.sqrt(r2)
            er, ei = _expmjkr(kr, ki, r)
            pr = 1.0 - ki * r  # 1 + j k r = pr + j pi
            pi = kr * r
            wr = pr * er - pi * ei
            wi = pr * ei + pi * er
            a = w * (nx[i] * d0 + ny[i] * d1 + nz[i] * d2) / (r2 * r)
            # times 1/(j omega rho0) = -j w
            out[s, i] = complex(a * wi, -a * wr)
    return out.T


@njit(**_MATRIX)
def cell_averaged_normal_velocity_matrix(targets, normals, tangent_u, tangent_v, q, sources, k, omega, rho0):
    """Mean of n_i . u over the q x q midpoint sub-points x_i + a t_u + b t_v,
    a, b in {(m + 1/2)/q - 1/2}, of the cell of each target (eq. 6 averaged). Fortran order.

    ``tangent_u``/``tangent_v`` are the cell's full edge vectors.  Why: with one source per
    cell of a lattice, the source sheet's evanescent ripple (spatial harmonics of the
    lattice) integrates to zero over a cell under the q-point midpoint rule for all
    harmonics not divisible by q, so the condition holds for the mean flux through each
    cell, not just at its centre (see paper/dpsm.md).  q = 1 is point collocation.
    """
    nt = targets.shape[0]
    ns = sources.shape[0]
    nsub = q * q
    px = np.empty((nsub, nt))
    py = np.empty((nsub, nt))
    pz = np.empty((nsub, nt))
    for a in range(q):
        fa = (a + 0.5) / q - 0.5
        for b in range(q):
            fb = (b + 0.5) / q - 0.5
            m = a * q + b
            for i in range(nt):
                px[m, i] = targets[i, 0] + fa * tangent_u[i, 0] + fb * tangent_v[i, 0]
                py[m, i] = targets[i, 1] + fa * tangent_u[i, 1] + fb * tangent_v[i, 1]
                pz[m, i] = targets[i, 2] + fa * tangent_u[i, 2] + fb * tangent_v[i, 2]
    nx = normals[:, 0].copy()
    ny = normals[:, 1].copy()
    nz = normals[:, 2].copy()
    kr = k.real
    ki = k.imag
    w = 1.0 / (omega * rho0 * nsub)
    out = np.empty((ns, nt), dtype=np.complex128)
    for s in prange(ns):
        y0 = sources[s, 0]
        y1 = sources[s, 1]
        y2 = sources[s, 2]
        accr = np.zeros(nt)
        acci = np.zeros(nt)
        for m in range(nsub):
            for i in range(nt):
                d0 = px[m, i] - y0
                d1 = py[m, i] - y1
                d2 = pz[m, i] - y2
                r2 = d0 * d0 + d1 * d1 + d2 * d2
                r = math.sqrt(r2)
                er, ei = _expmjkr(kr, ki, r)
                pr = 1.0 - ki * r
                pi = kr * r
                a = (nx[i] * d0 + ny[i] * d1 + nz[i] * d2) / (r2 * r)
                accr[i] += a * (pr * er - pi * ei)
                acci[i] += a * (pr * ei + pi * er)
        for i in range(nt):
            out[s, i] = complex(w * acci[i], -w * accr[i])  # times 1/(j omega rho0)
    return out.T


# ----------------------------------------------------------------------------- fields
@njit(**_FIELD)
def field_pressure(targets, sources, strengths, k):
    """p(x_i) = sum_s A_s G(|x_i - y_s|)  (eq. 5), (n_t,)."""
    nt = targets.shape[0]
    ns = sources.shape[0]
    sx, sy, sz, ar, ai = _source_columns(sources, strengths)
    kr = k.real
    ki = k.imag
    out = np.empty(nt, dtype=np.complex128)
    for i in prange(nt):
        x0 = targets[i, 0]
        x1 = targets[i, 1]
        x2 = targets[i, 2]
        pr = 0.0
        pim = 0.0
        for s in range(ns):
            d0 = x0 - sx[s]
            d1 = x1 - sy[s]
            d2 = x2 - sz[s]
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            er, ei = _expmjkr(kr, ki, r)
            inv = 1.0 / r
            gr = er * inv
            gi = ei * inv
            pr += ar[s] * gr - ai[s] * gi
            pim += ar[s] * gi + ai[s] * gr
        out[i] = complex(pr, pim)
    return out


@njit(**_FIELD)
def field_pressure_velocity(targets, sources, strengths, k, omega, rho0):
    """p (n_t,) and u (n_t, 3) together: one complex exponential per pair serves both (the
    radiation pressure of eq. 2 needs both at the same points)."""
    nt = targets.shape[0]
    ns = sources.shape[0]
    sx, sy, sz, ar, ai = _source_columns(sources, strengths)
    kr = k.real
    ki = k.imag
    w = 1.0 / (omega * rho0)
    p_out = np.empty(nt, dtype=np.complex128)
    u_out = np.empty((nt, 3), dtype=np.complex128)
    for i in prange(nt):
        x0 = targets[i, 0]
        x1 = targets[i, 1]
        x2 = targets[i, 2]
        sr = 0.0
        si = 0.0
        u0r = 0.0
        u0i = 0.0
        u1r = 0.0
        u1i = 0.0
        u2r = 0.0
        u2i = 0.0
        for s in range(ns):
            d0 = x0 - sx[s]
            d1 = x1 - sy[s]
            d2 = x2 - sz[s]
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            r = math.sqrt(r2)
            er, ei = _expmjkr(kr, ki, r)
            inv = 1.0 / r
            cr = (ar[s] * er - ai[s] * ei) * inv  # A e^{-jkr} / r: the pressure
            ci = (ar[s] * ei + ai[s] * er) * inv
            sr += cr
            si += ci
            pr = 1.0 - ki * r
            pi = kr * r
            inv2 = 1.0 / r2
            fr = (cr * pr - ci * pi) * inv2  # A (1 + jkr) e^{-jkr} / r^3
            fi = (cr * pi + ci * pr) * inv2
            u0r += fr * d0
            u0i += fi * d0
            u1r += fr * d1
            u1i += fi * d1
            u2r += fr * d2
            u2i += fi * d2
        p_out[i] = complex(sr, si)
        u_out[i, 0] = complex(w * u0i, -w * u0r)
        u_out[i, 1] = complex(w * u1i, -w * u1r)
        u_out[i, 2] = complex(w * u2i, -w * u2r)
    return p_out, u_out


@njit(**_FIELD)
def field_velocity_and_gradient(targets, sources, strengths, k, omega, rho0):
    """u (n_t, 3) and G = du_a/dx_b (n_t, 3, 3) together (the Reynolds shear of eqs. 3-4 needs
    both): u's factor (1 + jkr) is the gradient's isotropic one, so a pair costs one exponential."""
    nt = targets.shape[0]
    ns = sources.shape[0]
    sx, sy, sz, ar, ai = _source_columns(sources, strengths)
    kr = k.real
    ki = k.imag
    k2r = kr * kr - ki * ki
    k2i = 2.0 * kr * ki
    w = 1.0 / (omega * rho0)
    u_out = np.empty((nt, 3), dtype=np.complex128)
    g_out = np.empty((nt, 3, 3), dtype=np.complex128)
    for i in prange(nt):
        x0 = targets[i, 0]
        x1 = targets[i, 1]
        x2 = targets[i, 2]
        sar = 0.0
        sai = 0.0
        u0r = 0.0
        u0i = 0.0
        u1r = 0.0
        u1i = 0.0
        u2r = 0.0
        u2i = 0.0
        b00r = 0.0
        b00i = 0.0
        b11r = 0.0
        b11i = 0.0
        b22r = 0.0
        b22i = 0.0
        b01r = 0.0
        b01i = 0.0
        b02r = 0.0
        b02i = 0.0
        b12r = 0.0
        b12i = 0.0
        for s in range(ns):
            d0 = x0 - sx[s]
            d1 = x1 - sy[s]
            d2 = x2 - sz[s]
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            r = math.sqrt(r2)
            er, ei = _expmjkr(kr, ki, r)
            inv = 1.0 / (r2 * r)
            cr = (ar[s] * er - ai[s] * ei) * inv  # A e^{-jkr} / r^3
            ci = (ar[s] * ei + ai[s] * er) * inv
            pr = 1.0 - ki * r
            pi = kr * r
            fr = cr * pr - ci * pi  # A (1 + jkr) e^{-jkr} / r^3
            fi = cr * pi + ci * pr
            sar += fr
            sai += fi
            u0r += fr * d0
            u0i += fi * d0
            u1r += fr * d1
            u1i += fi * d1
            u2r += fr * d2
            u2i += fi * d2
            qr = (k2r * r2 - 3.0 + 3.0 * ki * r) / r2
            qi = (k2i * r2 - 3.0 * kr * r) / r2
            br = cr * qr - ci * qi
            bi = cr * qi + ci * qr
            b00r += br * d0 * d0
            b00i += bi * d0 * d0
            b11r += br * d1 * d1
            b11i += bi * d1 * d1
            b22r += br * d2 * d2
            b22i += bi * d2 * d2
            b01r += br * d0 * d1
            b01i += bi * d0 * d1
            b02r += br * d0 * d2
            b02i += bi * d0 * d2
            b12r += br * d1 * d2
            b12i += bi * d1 * d2
        u_out[i, 0] = complex(w * u0i, -w * u0r)
        u_out[i, 1] = complex(w * u1i, -w * u1r)
        u_out[i, 2] = complex(w * u2i, -w * u2r)
        g_out[i, 0, 0] = complex(w * (sai + b00i), -w * (sar + b00r))
        g_out[i, 1, 1] = complex(w * (sai + b11i), -w * (sar + b11r))
        g_out[i, 2, 2] = complex(w * (sai + b22i), -w * (sar + b22r))
        g01 = complex(w * b01i, -w * b01r)
        g02 = complex(w * b02i, -w * b02r)
        g12 = complex(w * b12i, -w * b12r)
        g_out[i, 0, 1] = g01
        g_out[i, 1, 0] = g01
        g_out[i, 0, 2] = g02
        g_out[i, 2, 0] = g02
        g_out[i, 1, 2] = g12
        g_out[i, 2, 1] = g12
    return u_out, g_out


@njit(cache=True)
def sincos_array(x):
    """(sin, cos) of an array with the kernels' polynomial (for the accuracy test)."""
    s = np.empty_like(x)
    c = np.empty_like(x)
    for i in range(x.size):
        s[i], c[i] = _sincos(x[i])
    return s, c


@njit(cache=True)
def exp_array(x):
    """exp of an array with the kernels' polynomial (for the accuracy test)."""
    out = np.empty_like(x)
    for i in range(x.size):
        out[i] = _exp(x[i])
    return out


# --------------------------------------------------------------------------- wrappers
def _points(a, name: str = "points") -> np.ndarray:
    a = np.ascontiguousarray(np.atleast_2d(np.asarray(a, dtype=np.float64)))
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {a.shape}")
    return a


def _strengths(a, n: int) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(a, dtype=np.complex128).ravel())
    if a.shape[0] != n:
        raise ValueError(f"strengths must have one entry per source ({n}), got {a.shape[0]}")
    return a


def _check_range(targets: np.ndarray, sources: np.ndarray, k: complex) -> complex:
    """The polynomial elementary functions are exact only within their ranges."""
    k = complex(k)
    if len(targets) == 0 or len(sources) == 0:
        return k
    lo = np.minimum(targets.min(axis=0), sources.min(axis=0))
    hi = np.maximum(targets.max(axis=0), sources.max(axis=0))
    rmax = float(np.linalg.norm(hi - lo))
    if abs(k.real) * rmax >= SINCOS_MAX_ARG or k.imag * rmax > EXP_MAX_ARG:
        raise ValueError(
            f"wavenumber {k} over distances up to {rmax:g} m is outside the kernels' range "
            f"(|Re k| r < {SINCOS_MAX_ARG:g}, Im k r <= {EXP_MAX_ARG:g})"
        )
    return k


def pressure(targets, sources, strengths, k: complex) -> np.ndarray:
    """p at ``targets`` (N,) from point sources (eq. 5), without forming a matrix."""
    t, s = _points(targets, "targets"), _points(sources, "sources")
    return field_pressure(t, s, _strengths(strengths, len(s)), _check_range(t, s, k))


def velocity(targets, sources, strengths, k: complex, omega: float, rho0: float) -> np.ndarray:
    """u at ``targets`` (N, 3) from point sources (eq. 6).  The pass that gives p with it: the
    pressure's two extra sums cost next to nothing beside the exponential."""
    return pressure_and_velocity(targets, sources, strengths, k, omega, rho0)[1]


def velocity_gradient(targets, sources, strengths, k: complex, omega: float, rho0: float) -> np.ndarray:
    """du_a/dx_b at ``targets`` (N, 3, 3) from point sources (the pass that gives u with it)."""
    return velocity_and_gradient(targets, sources, strengths, k, omega, rho0)[1]


def pressure_and_velocity(targets, sources, strengths, k: complex, omega: float, rho0: float):
    """(p (N,), u (N, 3)) at ``targets`` in one pass (``field_pressure_velocity``)."""
    t, s = _points(targets, "targets"), _points(sources, "sources")
    return field_pressure_velocity(
        t, s, _strengths(strengths, len(s)), _check_range(t, s, k), float(omega), float(rho0)
    )


def velocity_and_gradient(targets, sources, strengths, k: complex, omega: float, rho0: float):
    """(u (N, 3), du_a/dx_b (N, 3, 3)) at ``targets`` in one pass (``field_velocity_and_gradient``)."""
    t, s = _points(targets, "targets"), _points(sources, "sources")
    return field_velocity_and_gradient(
        t, s, _strengths(strengths, len(s)), _check_range(t, s, k), float(omega), float(rho0)
    )


def pressure_matrix_of(targets, sources, k: complex) -> np.ndarray:
    """(n_t, n_s) matrix of eq. 5, Fortran order."""
    t, s = _points(targets, "targets"), _points(sources, "sources")
    return pressure_matrix(t, s, _check_range(t, s, k))


def normal_velocity_matrix_of(targets, normals, sources, k: complex, omega: float, rho0: float) -> np.ndarray:
    """(n_t, n_s) matrix of eq. 6 (normal velocity at targets along normals), Fortran order."""
    t, s = _points(targets, "targets"), _points(sources, "sources")
    n = _points(normals, "normals")
    if n.shape != t.shape:
        raise ValueError(f"normals {n.shape} must match targets {t.shape}")
    return normal_velocity_matrix(t, n, s, _check_range(t, s, k), float(omega), float(rho0))
