"""MPS building blocks against independent references: neighbour search (brute force),
operators (exact on linear / quadratic fields, conservation identities), surface
detection (lattice ground truth), curvature (spheres and spheroids of known curvature),
surface areas / volume (analytic sphere), diagnostics (homogeneous spheroid)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from levdrop.fluid import operators as ops
from levdrop.fluid.curvature import surface_curvature
from levdrop.fluid.diagnostics import aspect_ratio, drop_diagnostics, inertia_tensor
from levdrop.fluid.lattice import cubic_lattice, initial_particles, l2_surface_radius, shell_lattice
from levdrop.fluid.neighbours import neighbour_list
from levdrop.fluid.step import MPSDrop, MPSParameters
from levdrop.fluid.surface import detect_surface
from levdrop.fluid.surface_mesh import spread_surface_forces, vertex_areas_and_volume

A = 1.0e-3


def test_neighbour_list_matches_brute_force():
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, (600, 3)) * 1e-3
    r = 0.3e-3
    nb = neighbour_list(x, r)
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    for i in range(len(x)):
        ref = np.flatnonzero((d[i] < r) & (np.arange(len(x)) != i))
        assert np.array_equal(np.sort(nb.idx[nb.ptr[i] : nb.ptr[i + 1]]), ref)


def test_lattice_counts_match_the_study():
    # STUDY section 6: ~7200 particles at a/12, ~900 at a/6 (N l0^3 = 4/3 pi a^3 to O(l0^2))
    for n, expect in ((12, 7238), (6, 905)):
        for x in (cubic_lattice(A, A / n), shell_lattice(A, A / n)):
            assert abs(len(x) - expect) / expect < 0.02  # staircase / shell-count rounding: < 2 %


def _interior_mask(x, depth):
    return np.linalg.norm(x, axis=1) < A - depth


def test_operators_exact_on_linear_and_quadratic_fields():
    l0 = A / 8
    re = 2.1 * l0
    x = cubic_lattice(A, l0)
    nb = neighbour_list(x, re)
    d0, lam = ops.lattice_constants(re, l0)
    inner = _interior_mask(x, re + 1e-9)
    # pressure gradient (eq. 8, difference form) of a linear field: exact on a full cubic neighbourhood
    g = np.array([3.0, -2.0, 1.0]) * 1e3
    p = x @ g
    grad = ops.pressure_gradient_standard(x, p, nb.ptr, nb.idx, re, 3 / d0, False)
    assert np.allclose(grad[inner], g, rtol=1e-10)
    # divergence of u = G x: trace G
    G = np.array([[1.0, 2.0, 0.0], [0.5, -3.0, 1.0], [0.0, 1.0, 4.0]])
    u = x @ G.T
    div = ops.divergence(x, u, nb.ptr, nb.idx, ops.pair_weights(x, nb.ptr, nb.idx, re), 3 / d0)
    assert np.allclose(div[inner], np.trace(G), rtol=1e-10)
    # MPS Laplacian of |x|^2 is 6 (exact: the lattice's second moment is isotropic)
    r2 = np.repeat((x * x).sum(1)[:, None], 3, 1)
    lap = ops.laplacian_vector(x, r2, nb.ptr, nb.idx, re, 6 / (lam * d0))
    assert np.allclose(lap[inner, 0], 6.0, rtol=1e-10)
    # central viscosity: ~ nu (lap u + 2 grad div u).  Deep inside (neighbours of
    # neighbours complete, so the local normalisation is uniform): zero for any
    # linear field, and lap u for u = (y^2, 0, 0) up to the cubic lattice's
    # fourth-moment anisotropy (sum w e_x^2 e_y^2 is 6 % below its isotropic value 1/15)
    _, _, m2 = ops.kernel_sums(x, nb.ptr, nb.idx, re)
    pw = ops.pair_weights(x, nb.ptr, nb.idx, re)
    deep = _interior_mask(x, 2 * re + 1e-9)
    vis = ops.viscous_central(x, x @ G.T, nb.ptr, nb.idx, pw, 30.0 / m2)
    assert np.abs(vis[deep]).max() < 1e-9 * np.abs(G).max()
    u = np.column_stack([x[:, 1] ** 2, 0 * x[:, 0], 0 * x[:, 0]])
    vis = ops.viscous_central(x, u, nb.ptr, nb.idx, pw, 30.0 / m2)
    assert np.allclose(vis[deep, 0], 2.0, rtol=0.07)
    assert np.abs(vis[deep, 1:]).max() < 1e-9


def test_conservative_operators_conserve_momentum_and_angular_momentum():
    rng = np.random.default_rng(1)
    l0 = A / 6
    re = 2.1 * l0
    x, _ = initial_particles((0, 0, 0), A, l0, lattice="spherical_shells")
    x = x + 0.05 * l0 * rng.standard_normal(x.shape)
    u = rng.standard_normal(x.shape)
    p = rng.standard_normal(len(x))
    nb = neighbour_list(x, re)
    d, dvec, m2 = ops.kernel_sums(x, nb.ptr, nb.idx, re)
    pw = ops.pair_weights(x, nb.ptr, nb.idx, re)
    noforce = np.zeros(len(x), bool)  # no surface term: every pair antisymmetric and central
    f = ops.pressure_gradient_conservative(x, p, p.min(), noforce, nb.ptr, nb.idx, re, 1.0)
    v = ops.viscous_central(x, u, nb.ptr, nb.idx, pw, 30.0 / m2)
    for force in (f, v):
        scale = np.abs(force).sum()
        assert np.abs(force.sum(0)).max() < 1e-12 * scale  # round-off of the pair sums
        assert np.abs(np.cross(x, force).sum(0)).max() < 1e-12 * scale * A
    # solid-body rotation: the central viscous force vanishes identically; the MPS
    # Laplacian does not near the surface (the article's counter-torque, STUDY section 7)
    om = np.array([0.0, 0.0, 10.0])
    ur = np.cross(om, x)
    assert np.abs(ops.viscous_central(x, ur, nb.ptr, nb.idx, pw, 30.0 / m2)).max() < 1e-9
    lap = ops.laplacian_vector(x, ur, nb.ptr, nb.idx, re, 1.0)
    assert np.cross(x, lap).sum(0)[2] < 0  # a torque against the spin


def _exposed(x, l0, eps):
    """Ground truth on a lattice cut by a shape: a face-neighbour site lies outside it."""
    out = np.zeros(len(x), bool)
    for ax in range(3):
        for s in (-1, 1):
            y = x.copy()
            y[:, ax] += s * l0
            r = np.linalg.norm(y, axis=1)
            ct = np.divide(y[:, 2], r, out=np.zeros_like(r), where=r > 0)
            out |= r >= l2_surface_radius(ct, A, eps)
    return out


def surface_misdetection(
    n: int, eps: float, jitter: float, method: str, seed: int = 1
) -> tuple[int, int, int]:
    """(false positives, false negatives, true surface count) on a cubic lattice cut by r = a(1 + eps P2)."""
    l0 = A / n
    re = 2.1 * l0
    x = cubic_lattice(A, l0, eps)
    truth = _exposed(x, l0, eps)
    x = x + jitter * l0 * np.random.default_rng(seed).standard_normal(x.shape)
    nb = neighbour_list(x, re)
    d, dvec, _ = ops.kernel_sums(x, nb.ptr, nb.idx, re)
    d0, _ = ops.lattice_constants(re, l0)
    s = detect_surface(x, nb, d, dvec, d0, method=method)
    return int((s & ~truth).sum()), int((~s & truth).sum()), int(truth.sum())


def test_surface_detection_on_lattices():
    # perfect cubic lattice: the cone test never misses an exposed particle
    fp, fn, nt = surface_misdetection(12, 0.0, 0.0, "cone")
    assert fn == 0 and fp < 0.15 * nt  # extra: staircase particles that see empty space at 45 deg
    # number density (article, 0.8 d0) misses flat-faced particles at a/12
    fp, fn, nt = surface_misdetection(12, 0.0, 0.0, "number_density")
    assert fp == 0 and fn > 0
    # spherical shells: both find exactly the outer shell
    l0 = A / 8
    re = 2.1 * l0
    x = shell_lattice(A, l0)
    nb = neighbour_list(x, re)
    d, dvec, _ = ops.kernel_sums(x, nb.ptr, nb.idx, re)
    d0, _ = ops.lattice_constants(re, l0)
    outer = np.linalg.norm(x, axis=1) > A - l0
    for method in ("cone", "number_density"):
        assert np.array_equal(detect_surface(x, nb, d, dvec, d0, method=method), outer)


@pytest.mark.parametrize("n", [6, 8, 12])
def test_curvature_of_a_sphere(n):
    l0 = A / n
    x = shell_lattice(A, l0)
    outer = np.linalg.norm(x, axis=1) > A - l0
    xs = x[outer]
    n0 = xs / np.linalg.norm(xs, axis=1, keepdims=True)
    kappa, nrm, pts = surface_curvature(xs, n0, l0)
    # centres at a - l0/2; the fluid surface (offset l0/2) has kappa = 2/a.  The
    # residual is the fit's truncation error O((window/a)^4): < 1 % even at a/6.
    assert abs(kappa.mean() * A / 2 - 1) < 0.01
    assert kappa.std() * A / 2 < 0.01
    assert np.allclose(np.linalg.norm(pts, axis=1), A, rtol=1e-3)
    # volume and area of the surface points: an inscribed polyhedron with edges ~ l0,
    # whose faces sit up to e^2/(8a) inside the sphere: 3 e^2/(8 a^2) at most in volume
    areas, vol = vertex_areas_and_volume(pts, np.zeros(3))
    assert 0 < 1 - areas.sum() / (4 * math.pi * A * A) < 0.75 * (l0 / A) ** 2
    assert 0 < 1 - vol / (4 / 3 * math.pi * A**3) < 0.75 * (l0 / A) ** 2


def test_compiled_area_elements_and_normals_equal_their_numpy_statements():
    # the compiled loops claim the numpy statements' arithmetic bit for bit (``surface_mesh``,
    # ``surface``, ``diagnostics.centroid``): compare with those statements on a star-shaped
    # cloud and random vectors
    from levdrop.fluid.surface import outward_normals
    from levdrop.fluid.surface_mesh import star_triangulation

    rng = np.random.default_rng(4)
    v = rng.standard_normal((900, 3))
    pts = A * (1 + 0.05 * rng.random((900, 1))) * v / np.linalg.norm(v, axis=1, keepdims=True)
    centre = pts.mean(axis=0)
    tri = star_triangulation(pts, centre)
    p = pts - centre
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    ref_volume = float(np.abs(np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0).sum())
    ref_areas = np.zeros(len(pts))
    for k in range(3):
        ref_areas += np.bincount(tri[:, k], weights=area / 3.0, minlength=len(pts))
    areas, volume = vertex_areas_and_volume(pts, centre, tri)
    assert np.array_equal(areas, ref_areas) and volume == ref_volume
    dvec = rng.standard_normal((500, 3)) * 1e6
    dvec[7] = 0.0  # no direction: a zero normal
    nrm = np.linalg.norm(dvec, axis=1, keepdims=True)
    ref = -np.divide(dvec, nrm, out=np.zeros_like(dvec), where=nrm > 0)
    assert np.array_equal(outward_normals(dvec), ref)
    # the centroid: numpy adds the rows of a C-ordered (N, 3) array in order along axis 0
    from levdrop.fluid.diagnostics import centroid

    for n in (7, 7216, 30001):
        x = 0.3 + 1e-3 * rng.standard_normal((n, 3))
        assert np.array_equal(centroid(x), x.mean(axis=0))


def spheroid_mean_curvature(p, b, c):
    """k1 + k2 = div(grad F / |grad F|) of F = rho^2/b^2 + z^2/c^2 - 1 at points p on it."""
    rho2 = p[:, 0] ** 2 + p[:, 1] ** 2
    z = p[:, 2]
    s = np.sqrt(rho2 / b**4 + z**2 / c**4)
    return (2 / b**2 + 1 / c**2) / s - (rho2 / b**6 + z**2 / c**6) / s**3


@pytest.mark.parametrize("eps", [-0.2, 0.2])
def test_curvature_of_a_spheroid(eps):
    # the affine-stretched shell lattice: its outer layer lies on a spheroid, and the
    # fluid surface is (to O(l0 * eps)) the spheroid with semi-axes grown by l0/2
    n = 12
    l0 = A / n
    x = shell_lattice(A, l0, eps)
    r0 = shell_lattice(A, l0)
    outer = np.linalg.norm(r0, axis=1) > A - l0
    xs = x[outer]
    s = 1 + eps
    b, c = (A - l0 / 2) / math.sqrt(s), (A - l0 / 2) * s
    n0 = xs / np.array([b * b, b * b, c * c])
    n0 /= np.linalg.norm(n0, axis=1, keepdims=True)
    kappa, nrm, pts = surface_curvature(xs, n0, l0, offset=0.0)  # compare on the centre surface itself
    ref = spheroid_mean_curvature(xs, b, c)
    err = kappa / ref - 1
    # window 2.5 l0 on a surface whose curvature varies by ~2 eps over a radius:
    # fit bias O((window/a)^2 eps) ~ 1 %, plus the golden-spiral sampling irregularity
    assert abs(err.mean()) < 0.01
    assert np.sqrt(np.mean(err**2)) < 0.03


def test_number_density_detects_a_compressed_drop_volume():
    l0 = A / 8
    x = shell_lattice(A, l0)
    outer = np.linalg.norm(x, axis=1) > A - l0
    for scale in (1.0, 0.99):
        xs = x[outer] * scale
        kappa, nrm, pts = surface_curvature(xs, xs / np.linalg.norm(xs, axis=1, keepdims=True), l0)
        _, vol = vertex_areas_and_volume(pts, np.zeros(3))
        if scale == 1.0:
            v1 = vol
    # shrinking the surface layer by 1 % (radius) is seen as ~3 % less volume
    assert vol / v1 == pytest.approx(((A * 0.99 - l0 / 2 * 0.99 + l0 / 2) / A) ** 3, rel=2e-3)


def test_aspect_ratio_and_inertia_of_a_spheroid():
    # homogeneous spheroid b = b, c: H = b/c exactly from the second moments
    l0 = A / 20
    for eps in (-0.2, 0.0, 0.3):
        x = shell_lattice(A, l0, eps)
        assert aspect_ratio(x, l0) == pytest.approx(1 / (1 + eps) ** 1.5, rel=5e-3)
    x = cubic_lattice(A, l0)
    inertia = inertia_tensor(x, 1.0, x.mean(0))
    # sphere: I = (2/5) M a^2 (with each particle's own cube inertia l0^2/6 missing: O(l0^2/a^2))
    assert inertia[2, 2] / (len(x) * 0.4 * A * A) == pytest.approx(1.0, rel=0.02)


def test_diagnostics_of_a_solid_rotation():
    l0 = A / 8
    om = np.array([0.0, 0.0, 2 * math.pi * 3.0])  # 3 rev/s
    x, u = initial_particles((1e-3, 0, 0), A, l0, spin=om)
    dg = drop_diagnostics(x, u, 1.0, l0)
    assert dg["omega_z"] == pytest.approx(3.0, rel=1e-12)  # eq. 12: exact for a solid rotation
    assert abs(dg["omega_x"]) < 1e-12 and abs(dg["omega_y"]) < 1e-12


def test_surface_force_spreading_refuses_a_torn_surface():
    """A surface particle whose neighbours lie in a plane with it (a sheet torn off the drop) has
    a singular moment matrix: numpy's LinAlgError, which a run turns into a clean stop with its
    last good state (fluid/run.py), not a division by zero inside the compiled loop."""
    l0 = A / 6
    re = 2.1 * l0
    g = np.arange(-2, 3) * l0
    x = np.array([(i, j, 0.0) for i in g for j in g])  # a flat 5 x 5 patch
    nb = neighbour_list(x, re)
    centre = np.array([12], np.int64)
    pts = x[centre] + np.array([[0.0, 0.0, 0.5 * l0]])
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        spread_surface_forces(x, centre, pts, np.ones((1, 3)), nb.ptr, nb.idx, re)


def test_surface_force_spreading_keeps_force_and_moment():
    l0 = A / 6
    re = 2.1 * l0
    x = shell_lattice(A, l0)
    outer = np.flatnonzero(np.linalg.norm(x, axis=1) > A - l0)
    nb = neighbour_list(x, re)
    rng = np.random.default_rng(3)
    pts = x[outer] * (A / np.linalg.norm(x[outer], axis=1, keepdims=True))  # on the fluid surface
    F = rng.standard_normal((len(outer), 3))
    f = spread_surface_forces(x, outer.astype(np.int64), pts, F, nb.ptr, nb.idx, re)
    assert np.allclose(f.sum(0), F.sum(0), atol=1e-10)
    assert np.allclose(np.cross(x, f).sum(0), np.cross(pts, F).sum(0), atol=1e-13)
    # the compiled loop's weights are the minimum-norm ones of its docstring, written in numpy
    # (weighted moment matrix, dense solve): equal to round-off (the 4 x 4 systems are well
    # conditioned, cond ~ (r_e / l0)^2 in these units)
    ref = np.zeros_like(x)
    for k, i in enumerate(outer):
        js = np.concatenate([[i], nb.idx[nb.ptr[i] : nb.ptr[i + 1]]])
        r = np.linalg.norm(x[js] - x[i], axis=1)
        om = np.maximum(re / np.where(r > 0, r, 1.0) - 1.0, 0.0)
        om[0] = 3.0  # w(r_e / 4) = 3 (about w(l0 / 2)) on the particle itself
        v = np.column_stack([np.ones(len(js)), x[js] - pts[k]])
        phi = om * (v @ np.linalg.solve((v * om[:, None]).T @ v, [1.0, 0.0, 0.0, 0.0]))
        ref[js] += phi[:, None] * F[k]
    assert np.abs(f - ref).max() <= 1e-12 * np.abs(ref).max()


def _oblate_mean_curvature(s, z, b, c, offset=0.0):
    """k1 + k2 of the oblate spheroid (b, b, c) at the points of parametric latitude through
    (s, z), or of its parallel surface at distance ``offset`` outside (each principal
    curvature k becomes k / (1 + k offset))."""
    beta = np.arctan2(z / c, s / b)
    q = b * b * np.sin(beta) ** 2 + c * c * np.cos(beta) ** 2
    k1, k2 = b * c / q**1.5, c / (b * np.sqrt(q))  # meridional, azimuthal
    return k1 / (1 + k1 * offset) + k2 / (1 + k2 * offset)


def test_the_surface_a_deformed_drop_shows_its_curvature_is_the_shells_parallel_surface():
    """Where the curvature of a deformed MPS drop comes from (paper/rotating.md section 13).
    The ring-shell lattice deformed into a spheroid (deformation_l2 = -0.2, the settled shape
    of a drop spun at Sigma ~ 0.3) puts its outer shell on the spheroid of semi-axes
    r_out (1+eps)^(-1/2), r_out (1+eps); the surface points lie l0/2 outside along the normal,
    on the shell's PARALLEL surface, which is rounder than the spheroid the drop stands for (the
    affine image of the sphere of radius a).  The step's curvature (kernel form) matches the
    parallel surface's exact k1 + k2 to second order in l0; against the affine image its
    equator-pole contrast is off at first order: a geometric O(l0) of the particle
    representation, not of the curvature operator.  Orders are fitted slopes of log error
    against log l0 over a/6 ... a/16 (scikit-fem's convergence test)."""
    eps = -0.2
    ratios = (6, 8, 12, 16)
    parallel, contrast = [], []
    for n in ratios:
        l0 = A / n
        x0, _ = initial_particles((0, 0, 0), A, l0, lattice="ring_shells")
        r_out = np.linalg.norm(x0, axis=1).max()
        x, u = initial_particles((0, 0, 0), A, l0, lattice="ring_shells", deformation_l2=eps)
        params = MPSParameters(
            density=1260.0, surface_tension=0.0634, kinematic_viscosity=2e-5, particle_spacing=l0
        )
        geo = MPSDrop(params, x, u).geometry()
        xs = x[geo.surface_index]
        s, z = np.hypot(xs[:, 0], xs[:, 1]), xs[:, 2]
        shell = (r_out / math.sqrt(1 + eps), r_out * (1 + eps))
        drop = (A / math.sqrt(1 + eps), A * (1 + eps))
        equator, pole = np.abs(z) < 0.3 * shell[1], np.abs(z) > 0.8 * shell[1]
        err = geo.curvature / _oblate_mean_curvature(s, z, *shell, offset=0.5 * l0) - 1
        parallel.append(np.sqrt(np.mean(err**2)))
        err = geo.curvature / _oblate_mean_curvature(s, z, *drop) - 1
        contrast.append(err[pole].mean() - err[equator].mean())
    slope = lambda e: np.polyfit(np.log(1.0 / np.array(ratios)), np.log(np.abs(e)), 1)[0]  # noqa: E731
    # the operator on the surface it sees: rms 0.26, 0.14, 0.062, 0.036 % at a/6 ... a/16 (order
    # 2.0, measured); bound at a/12 5x the measured value, order above 1.5 (second order, not first)
    assert parallel[2] < 3e-3
    assert slope(parallel) > 1.5
    # the drop's curvature contrast between pole and equator: 5.6, 4.1, 2.8, 2.1 % (order 0.98,
    # measured), of one sign (the MPS surface is rounder: poles too curved, equator too flat)
    assert all(c > 0 for c in contrast)
    assert 0.7 < slope(contrast) < 1.3
