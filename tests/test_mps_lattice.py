"""The mirror-symmetric initial lattice (``ring_shells``) against the properties that
make it the default: exact reflection symmetry (so an axisymmetric load gives no z
torque, a conservation-by-symmetry reference), the shells' number density and radial
structure, the sphere's curvature, and the spurious spin-up of a short MPS run under
an axisymmetric surface pressure, measured against the chiral golden-spiral shells."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from levdrop.fluid.curvature import surface_curvature
from levdrop.fluid.diagnostics import angular_momentum
from levdrop.fluid.lattice import initial_particles, ring_shell, ring_shell_lattice, shell_lattice
from levdrop.fluid.parameters import MPSParameters, stability_limits
from levdrop.fluid.step import MPSDrop

A = 1.0e-3
SIGMA, RHO, NU = 63.4e-3, 1260.0, 20.0e-6  # glycerol, Table 1
# the physical Reynolds-shear torque the study measures (coupled run at the article's drive)
SHEAR_TORQUE = 1.5e-10  # N m
Y_MIRROR = np.diag([1.0, -1.0, 1.0])
Z_MIRROR = np.diag([1.0, 1.0, -1.0])


def mirror_mismatch(x: np.ndarray, mirror: np.ndarray) -> tuple[float, bool]:
    """(largest distance from a reflected point to its nearest original, one-to-one?)."""
    dist, idx = cKDTree(x).query(x @ mirror)
    return float(dist.max()), len(np.unique(idx)) == len(x)


@pytest.mark.parametrize("n,eps", [(6, 0.0), (12, 0.0), (8, 0.2)])
def test_ring_shells_are_mirror_symmetric(n, eps):
    l0 = A / n
    x, _ = initial_particles((0, 0, 0), A, l0, lattice="ring_shells", deformation_l2=eps)
    for mirror in (Y_MIRROR, Z_MIRROR):
        dmax, bijective = mirror_mismatch(x, mirror)
        # the reflected set is the set itself: cos/sin of 2 pi (n - i)/n vs -2 pi i/n and
        # the centroid shift differ by round-off (~1e-16 a, a few ulps times N terms)
        assert bijective and dmax < 1e-12 * A
    # the golden spiral is chiral: its reflection misses itself by a large part of l0
    dmax, _ = mirror_mismatch(shell_lattice(A, l0, eps), Y_MIRROR)
    assert dmax > 0.3 * l0


@pytest.mark.parametrize("n", [6, 8, 12])
def test_ring_shells_keep_the_shell_structure_and_density(n):
    l0 = A / n
    x = ring_shell_lattice(A, l0)
    old = shell_lattice(A, l0)
    # N l0^3 = 4/3 pi a^3: one particle per l0^3 of drop volume.  Shells of round(4 pi r^2/l0^2)
    # points at a - (k + 1/2) l0 fill it to O((l0/a)^2) (measured -0.75 % at a/6); the
    # ring rounding changes each shell by a few points only (< 0.2 % here)
    ideal = 4.0 / 3.0 * math.pi * A**3 / l0**3
    assert abs(len(x) / ideal - 1) < 0.01
    assert abs(len(x) - len(old)) < 0.002 * len(old)
    # same radii as the spiral shells, so the outer layer sits exactly l0/2 inside the surface
    radii = np.unique(np.round(np.linalg.norm(x, axis=1) / l0, 9))
    assert np.allclose(radii, np.unique(np.round(np.linalg.norm(old, axis=1) / l0, 9)))
    assert radii.max() == pytest.approx(n - 0.5, rel=1e-12)
    # each shell carries 4 pi r^2 / l0^2 points up to the rounding of its rings (one per ring)
    for r in radii[radii > 2]:
        m = round(math.pi * r)
        count = len(ring_shell(r * l0, l0))
        assert abs(count - 4 * math.pi * r * r) <= m
    # no two particles closer than 0.8 l0 (the spiral's closest pair is 0.84 l0)
    dn, _ = cKDTree(x).query(x, k=2)
    assert dn[:, 1].min() > 0.8 * l0


@pytest.mark.parametrize("n", [6, 12])
def test_curvature_of_the_ring_shell_sphere(n):
    l0 = A / n
    x = ring_shell_lattice(A, l0)
    xs = x[np.linalg.norm(x, axis=1) > A - l0]
    kappa, _, pts = surface_curvature(xs, xs / np.linalg.norm(xs, axis=1, keepdims=True), l0)
    # same bound as the spiral shells (test_mps_operators): the fit's truncation error
    # O((window/a)^4) < 1 % even at a/6 (measured -0.13 % at a/6, -0.01 % at a/12)
    assert abs(kappa.mean() * A / 2 - 1) < 0.01
    assert kappa.std() * A / 2 < 0.01
    assert np.allclose(np.linalg.norm(pts, axis=1), A, rtol=1e-3)


class Cos2Pressure:
    """Axisymmetric normal pressure like P_rad of the standing wave on the drop
    (STUDY issue 7: ~ +14 Pa at the poles, ~ -36 Pa at the equator): -36 + 50 cos^2 theta Pa
    about the z axis through the surface centroid; no shear.  Its exact torque is zero."""

    def __call__(self, t, surface):
        c = (surface.areas[:, None] * surface.points).sum(axis=0) / surface.areas.sum()
        r = surface.points - c
        cos_t = r[:, 2] / np.linalg.norm(r, axis=1)
        return -36.0 + 50.0 * cos_t**2, np.zeros((len(r), 3))


def spurious_torque(lattice: str, n: int = 6, duration: float = 5e-3, **options) -> float:
    """dLz/dt (N m, least-squares slope) of a drop at rest under Cos2Pressure."""
    params = MPSParameters(
        density=RHO, surface_tension=SIGMA, kinematic_viscosity=NU, particle_spacing=A / n, **options
    )
    x, u = initial_particles((0, 0, 0), A, params.particle_spacing, lattice=lattice)
    drop = MPSDrop(params, x, u)
    steps = math.ceil(duration / (0.5 * min(stability_limits(params, 0.0).values())))  # as run_scene
    t, lz = [0.0], [0.0]
    for _ in range(steps):
        drop.step(duration / steps, Cos2Pressure())
        t.append(drop.t)
        lz.append(angular_momentum(drop.x, drop.u, params.mass, drop.x.mean(axis=0))[2])
    return float(np.polyfit(t, lz, 1)[0])


def test_axisymmetric_pressure_spins_only_the_chiral_lattice():
    """a/6, 5 ms (83 steps).  Reference: zero torque (the load is axisymmetric; Lz is
    odd under y -> -y, so a y-mirror-symmetric drop cannot gain Lz except by round-off).
    Measured: ring shells ~2e-25 N m; golden-spiral shells -1.5e-10 N m (1x the shear
    torque) with the plain difference-form boundary pressure, 6.6e-12 N m with the
    default boundary pressure along the fitted normal."""
    new = spurious_torque("ring_shells")
    old = spurious_torque("spherical_shells", boundary_pressure="deficiency")
    # the brief's requirement: below 1e-3 of the physical torque (round-off is ~1e-12 of it)
    assert abs(new) < 1e-3 * SHEAR_TORQUE
    # the chirality of the spiral is what the new lattice removes: it does spin up (>= 10 %)
    assert abs(old) > 0.1 * SHEAR_TORQUE
    # the boundary pressure along the fitted normal removes most of it on any lattice: what
    # is left is the normals' own chiral bias (~1e-3 rad; torque ~ 50 Pa * 4 pi a^2 * a * 1e-3)
    projected = spurious_torque("spherical_shells")
    assert abs(projected) < 0.1 * SHEAR_TORQUE


def curvature_jacobian(lattice: str, n: int, **options) -> np.ndarray:
    """d kappa_i / d h_j (1/m^2) of the outer shell of the initial sphere, h_j a radial
    displacement of surface particle j (finite differences, step 1e-4 l0)."""
    l0 = A / n
    x, _ = initial_particles((0, 0, 0), A, l0, lattice=lattice)
    xs = x[np.linalg.norm(x, axis=1) > A - l0]
    nr = xs / np.linalg.norm(xs, axis=1, keepdims=True)
    k0, _, _ = surface_curvature(xs, nr, l0, **options)
    h = 1e-4 * l0
    jac = np.zeros((len(xs), len(xs)))
    for j in range(len(xs)):
        y = xs.copy()
        y[j] += h * nr[j]
        jac[:, j] = (surface_curvature(y, nr, l0, **options)[0] - k0) / h
    return jac


@pytest.mark.parametrize("lattice", ["ring_shells", "spherical_shells"])
def test_curvature_response_is_stable_at_every_wavelength(lattice):
    """Reference: a sphere's mean curvature responds to r = a + h Y_lm with
    dkappa = (l - 1)(l + 2) h / a^2 (Lamb): -2 (l = 0), 0 (l = 1, translation), 4 (l = 2),
    10 (l = 3), and > 0 for every l >= 2.  A negative eigenvalue beyond l = 0 is a surface
    ripple that lowers the Laplace pressure under its crests and grows: the fit's own
    curvature has one on the ring lattice (-6.3/a^2, the mps_spinup_shear blow-up after
    30 ms at a/6) and many with a 3 l0 window; the Laplacian (kernel) form has none."""
    ev = np.sort(np.linalg.eigvals(curvature_jacobian(lattice, 6)).real * A * A)
    # finite-difference and lattice-sampling error of the low modes: 1 % of (l-1)(l+2)
    assert ev[0] == pytest.approx(-2.0, abs=0.05)
    assert np.allclose(ev[1:4], 0.0, atol=0.05)
    assert np.allclose(ev[4:9], 4.0, rtol=0.02)  # the l = 2 stiffness (fourth-order corrected)
    assert np.allclose(ev[9:16], 10.0, rtol=0.03)
    assert ev[16:].min() > 10.0  # l >= 4: stiffer still, never negative
    if lattice == "ring_shells":
        fit = np.sort(np.linalg.eigvals(curvature_jacobian(lattice, 6, kernel_form=False)).real * A * A)
        assert fit[0] < -4.0  # the unstable ripple of the least-squares curvature
