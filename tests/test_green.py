"""Point-source kernels (acoustics/green.py) against independent references.

References: numpy's libm for the polynomial elementary functions; a direct numpy
evaluation of eqs. 5-6 with complex exp; central finite differences for every
derivative (acceptance 6); the Helmholtz identity div u = k^2 p / (j omega rho0).
"""

import math

import numpy as np
import pytest

from levdrop.acoustics import green

EPS = np.finfo(float).eps
OMEGA = 2 * math.pi * 18000.0
RHO0 = 1.29
K_LOSSY = OMEGA / 340.0 * (1 - 1e-3j)  # the article's f1 in the stated lossy air
K_LOSSLESS = OMEGA / 340.0 + 0j


def _sources(n=60, seed=0):
    rng = np.random.default_rng(seed)
    y = rng.uniform(-0.03, 0.03, (n, 3))
    a = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    return y, a


def _targets(sources, n=40, r_min=5e-3, seed=1):
    """Points at least r_min from every source (the finite-difference stencils stay far from r = 0)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        x = rng.uniform(-0.04, 0.04, 3)
        if np.min(np.linalg.norm(sources - x, axis=1)) >= r_min:
            out.append(x)
    return np.array(out)


def _reference(targets, normals, sources, a, k):
    """eqs. 5-6 and the velocity gradient written out with numpy's complex exp."""
    d = targets[:, None, :] - sources[None, :, :]
    r = np.linalg.norm(d, axis=2)
    e = np.exp(-1j * k * r)
    c = 1.0 / (1j * OMEGA * RHO0)
    Mp = e / r
    f = c * (1 + 1j * k * r) * e / r**3
    Mu = np.einsum("ta,tsa->ts", normals, d) * f
    u = np.einsum("ts,tsa,s->ta", f, d, a)
    dh = d / r[..., None]
    iso = (1 + 1j * k * r)[..., None, None] * np.eye(3)
    ani = (k**2 * r**2 - 3 - 3j * k * r)[..., None, None] * dh[..., :, None] * dh[..., None, :]
    G = np.einsum("ts,s,tsab->tab", c * e / r**3, a, iso + ani)
    # magnitude scales for the summation round-off bound: sum_s |A_s| |term_s|
    scale_p = np.abs(Mp) @ np.abs(a)
    scale_u = (np.abs(f) * r) @ np.abs(a)
    scale_G = (
        np.abs(c * e / r**3) * (np.abs(1 + 1j * k * r) + np.abs(k**2 * r**2 - 3 - 3j * k * r))
    ) @ np.abs(a)
    return Mp, Mu, Mp @ a, u, G, scale_p, scale_u, scale_G, np.abs(f) * r


# ------------------------------------------------------------------ elementary functions
def test_polynomial_sincos_matches_libm():
    # |x| up to 2e3 rad covers k r for any box of the study (k = 333 /m, r < 0.2 m) with margin.
    x = np.concatenate(
        [np.linspace(-2000.0, 2000.0, 400001), np.array([0.0, math.pi / 4, math.pi / 2, -math.pi])]
    )
    s, c = green.sincos_array(x)
    # fdlibm kernels are < 1 ulp and the 3-part pi/2 reduction adds < 1 ulp at these |x|;
    # libm itself is within 1 ulp: 4 eps (absolute, values are <= 1) bounds the difference.
    assert np.max(np.abs(s - np.sin(x))) <= 4 * EPS
    assert np.max(np.abs(c - np.cos(x))) <= 4 * EPS


def test_polynomial_exp_matches_libm():
    x = np.linspace(-740.0, 700.0, 400001)
    e = green.exp_array(x)
    # degree-13 Taylor on |y| <= ln2/2 (remainder < 5e-18) times an exact 2^n: < 2 ulp relative,
    # except in the subnormal range (x < -708) where the result has fewer significant bits.
    normal = x > -708.0
    assert np.max(np.abs(e[normal] / np.exp(x[normal]) - 1)) <= 4 * EPS
    assert np.all(np.abs(e[~normal] - np.exp(x[~normal])) <= 4 * EPS * np.exp(-708.0))
    assert green.exp_array(np.array([-800.0]))[0] == 0.0


# ------------------------------------------------------------ kernels vs direct formulas
@pytest.mark.parametrize("k", [K_LOSSY, K_LOSSLESS, OMEGA / 340.0 * (1 - 0.1j)])
def test_kernels_match_direct_formulas(k):
    y, a = _sources()
    x = _targets(y)
    rng = np.random.default_rng(2)
    n = rng.standard_normal(x.shape)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    Mp, Mu, p, u, G, sp, su, sG, fr = _reference(x, n, y, a, k)
    # Entrywise: a few ulp per elementary function and product (16 eps), plus the phase:
    # k r is rounded (and r is computed) to ~3 ulp in each implementation, an absolute
    # phase error of 3 eps |k| r that becomes a relative error of exp(-jkr): 8 eps |k| r.
    kr = np.abs(k) * np.linalg.norm(x[:, None, :] - y[None, :, :], axis=2)
    rel = (16 + 8 * kr) * EPS
    assert np.all(np.abs(green.pressure_matrix_of(x, y, k) - Mp) <= rel * np.abs(Mp))
    # n . d cancels when n is nearly normal to d: its rounding (3 eps |n||d|) adds 4 eps |f| r.
    assert np.all(
        np.abs(green.normal_velocity_matrix_of(x, n, y, k, OMEGA, RHO0) - Mu)
        <= rel * np.abs(Mu) + 4 * EPS * fr
    )
    # Sums over n_s sources in another order: add (n_s) eps sum_s |A_s term_s|
    # (worst-case floating-point summation bound, Higham 2002 section 4.2).
    tol = (len(y) + 16 + 8 * kr.max()) * EPS
    assert np.all(np.abs(green.pressure(x, y, a, k) - p) <= tol * sp)
    assert np.all(np.abs(green.velocity(x, y, a, k, OMEGA, RHO0) - u) <= tol * su[:, None])
    assert np.all(np.abs(green.velocity_gradient(x, y, a, k, OMEGA, RHO0) - G) <= tol * sG[:, None, None])
    # the fused kernels (one exponential per pair for two quantities) against the same formulas
    pf, uf = green.pressure_and_velocity(x, y, a, k, OMEGA, RHO0)
    uf2, Gf = green.velocity_and_gradient(x, y, a, k, OMEGA, RHO0)
    assert np.all(np.abs(pf - p) <= tol * sp)
    assert np.all(np.abs(uf - u) <= tol * su[:, None]) and np.all(np.abs(uf2 - u) <= tol * su[:, None])
    assert np.all(np.abs(Gf - G) <= tol * sG[:, None, None])


def test_cell_average_of_one_point_is_point_collocation_and_mean_of_subpoints():
    y, _ = _sources(30)
    x = _targets(y, 20)
    n = np.tile([0.0, 0.0, 1.0], (len(x), 1))
    tu = np.tile([2e-3, 0.0, 0.0], (len(x), 1))
    tv = np.tile([0.0, 3e-3, 0.0], (len(x), 1))
    M1 = green.cell_averaged_normal_velocity_matrix(x, n, tu, tv, 1, y, K_LOSSY, OMEGA, RHO0)
    assert np.allclose(
        M1, green.normal_velocity_matrix_of(x, n, y, K_LOSSY, OMEGA, RHO0), rtol=16 * EPS, atol=0
    )
    M2 = green.cell_averaged_normal_velocity_matrix(x, n, tu, tv, 2, y, K_LOSSY, OMEGA, RHO0)
    ref = (
        sum(
            green.normal_velocity_matrix_of(x + fa * tu + fb * tv, n, y, K_LOSSY, OMEGA, RHO0)
            for fa in (-0.25, 0.25)
            for fb in (-0.25, 0.25)
        )
        / 4
    )
    # four terms summed in another order: 4 + 16 eps relative to the sum of magnitudes
    mag = (
        sum(
            np.abs(green.normal_velocity_matrix_of(x + fa * tu + fb * tv, n, y, K_LOSSY, OMEGA, RHO0))
            for fa in (-0.25, 0.25)
            for fb in (-0.25, 0.25)
        )
        / 4
    )
    assert np.all(np.abs(M2 - ref) <= 20 * EPS * mag)


def test_matrices_are_fortran_ordered_for_lapack():
    y, _ = _sources(10)
    x = _targets(y, 7)
    assert green.pressure_matrix_of(x, y, K_LOSSY).flags.f_contiguous
    assert green.normal_velocity_matrix_of(x, np.ones_like(x), y, K_LOSSY, OMEGA, RHO0).shape == (7, 10)


# ------------------------------------------------------------ derivatives vs differences
def _central(f, x, h):
    """d f / d x_b by central differences, stacked on a last axis b."""
    cols = []
    for b in range(3):
        e = np.zeros(3)
        e[b] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("k", [K_LOSSY, K_LOSSLESS])
def test_velocity_is_minus_grad_p_over_j_omega_rho0(k):
    """eq. 6 against central differences of eq. 5 (acceptance 6)."""
    y, a = _sources()
    r_min = 5e-3
    x = _targets(y, r_min=r_min)
    u = green.velocity(x, y, a, k, OMEGA, RHO0)

    def fd(h):
        return -_central(lambda P: green.pressure(P, y, a, k), x, h) / (1j * OMEGA * RHO0)

    # Central differences err by (h^2/6) f''' ; each derivative of exp(-jkr)/r brings a factor
    # of at most |k| + 3/r, so relative to |grad p| the truncation error is <= (kappa h)^2 / 6
    # with kappa = |k| + 3/r_min; the tolerance (kappa h)^2 keeps a factor 6 of margin.
    # h = 2e-6 m: (kappa h)^2 = 3e-6, while round-off, eps / (kappa h) ~ 1e-13 relative, is negligible.
    kappa = abs(k) + 3 / r_min
    h = 2e-6
    scale = np.max(np.abs(u))
    err_h = np.max(np.abs(fd(h) - u)) / scale
    err_2h = np.max(np.abs(fd(2 * h) - u)) / scale
    assert err_h <= (kappa * h) ** 2
    # second-order convergence: halving h divides the error by ~4 (>= 3 allows the O(h^4) term)
    assert err_2h >= 3 * err_h


@pytest.mark.parametrize("k", [K_LOSSY, K_LOSSLESS])
def test_velocity_gradient_matches_differences_of_velocity(k):
    """du_a/dx_b against central differences of u (acceptance 6)."""
    y, a = _sources()
    r_min = 5e-3
    x = _targets(y, r_min=r_min)
    G = green.velocity_gradient(x, y, a, k, OMEGA, RHO0)

    def fd(h):
        return _central(lambda P: green.velocity(P, y, a, k, OMEGA, RHO0), x, h)  # [n, a, b]

    kappa = abs(k) + 4 / r_min  # one more derivative than above: factor |k| + 4/r
    h = 2e-6
    scale = np.max(np.abs(G))
    err_h = np.max(np.abs(fd(h) - G)) / scale
    err_2h = np.max(np.abs(fd(2 * h) - G)) / scale
    assert err_h <= (kappa * h) ** 2  # same truncation argument as for the velocity
    assert err_2h >= 3 * err_h
    # u is a gradient field: its gradient is symmetric, exactly by construction
    assert np.array_equal(G, np.swapaxes(G, 1, 2))


def test_divergence_of_velocity_is_helmholtz():
    """tr(grad u) = -lap p / (j omega rho0) = k^2 p / (j omega rho0) for a source-free region."""
    y, a = _sources()
    x = _targets(y)
    G = green.velocity_gradient(x, y, a, K_LOSSY, OMEGA, RHO0)
    p = green.pressure(x, y, a, K_LOSSY)
    lhs = np.trace(G, axis1=1, axis2=2)
    rhs = K_LOSSY**2 * p / (1j * OMEGA * RHO0)
    # cancellation between the isotropic and anisotropic parts: relative to the largest
    # diagonal entry, rounding is a few hundred eps (n_s = 60 terms).
    assert np.max(np.abs(lhs - rhs)) <= 1e-12 * np.max(np.abs(G))


def test_out_of_range_wavenumber_is_refused():
    y, a = _sources(5)
    with pytest.raises(ValueError, match="outside the kernels' range"):
        green.pressure(y + 1.0, y, a, 1e7)
    with pytest.raises(ValueError, match="shape"):
        green.pressure(np.zeros((3, 2)), y, a, 1.0)
    with pytest.raises(ValueError, match="one entry per source"):
        green.pressure(y + 1.0, y, a[:3], 1.0)
