"""Initial particles: a lattice filling the drop at spacing l0 (STUDY section 6).

Three lattices:

* ``cubic``: the standard MPS start, simple cubic points l0 (i, j, k) about the drop
  centre, kept where they lie inside the shape.  Uniform number density, but the
  surface is a staircase of depth up to l0.
* ``spherical_shells``: concentric shells at radii a - (k + 1/2) l0, each carrying
  round(4 pi r_k^2 / l0^2) golden-spiral points.  The outer layer is then a smooth
  sphere a half spacing inside the surface (what a particle of side l0 implies), so
  curvature and surface area start without staircase noise; interior number density
  varies by a few per cent.  The golden spiral has a handedness about z: under an
  axisymmetric surface pressure alone the drop spins up by itself (measured
  dLz/dt = -1.5e-10 N m at a/6 and +2.6e-10 N m at a/12 under -36 + 50 cos^2 theta
  Pa, as large as the Reynolds-shear torque the study measures) with the plain
  difference-form boundary pressure; with the default boundary pressure along the
  fitted normal (``operators.pressure_gradient_normal_boundary``) 6.6e-12 N m at a/6,
  the chiral bias of the fitted normals.  Kept for comparison.
* ``ring_shells`` (the scene default): the same shell radii, each shell of
  ~round(4 pi r_k^2 / l0^2) points built from iso-latitude rings (``ring_shell``).
  The point set is exactly mirror symmetric under y -> -y and z -> -z, so an
  axisymmetric load cannot produce a z torque (Lz is odd under y -> -y; measured
  ~1e-25 N m, round-off).  Same smooth outer sphere and curvature as the spiral;
  interior number density varies a little more (d/d0 0.96..1.10 against 0.97..1.02,
  near the polar rings of the innermost shells), which the per-particle reference
  density of the PPE (``step.MPSDrop.d_ref``) absorbs.  Its regular rings once made
  the prescribed-shear spin-up fail after ~20 ms at a/6 (-3.4 %); the cause was not the
  lattice but the least-squares curvature, whose response to one short surface ripple
  that this lattice supports is negative (a capillary instability, switched off with
  surface tension); the Laplacian-form curvature (``curvature``) is stable at every
  wavelength and the spin-up holds to -0.8 % over 50 ms.  The rings are not mirror
  symmetric under x -> -x (odd ring counts), so an axisymmetric load leaves a small
  net x force (8e-8 N under -36 + 50 cos^2 theta Pa at a/6, 0.2 % of the weight).
Shape: ``deformation_l2`` eps is the scene's r = a (1 + eps P2(cos theta)) with the
volume kept (radius rescaled by (1 + 3 eps^2/5 + 2 eps^3/35)^(-1/3), the exact
volume of that shape).  The cubic lattice is cut by that surface; the shell lattices
are stretched by the volume-preserving affine map (x, y, z) -> (x, y, z (1 + eps)) /
sqrt(1 + eps) in x, y, the spheroid that agrees with the l = 2 shape to first order
in eps (and keeps the number density uniform).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..geometry import fibonacci_sphere
from .registry import Registry

# the initial lattices by name (scene key numerics.mps.lattice): (radius, spacing, eps) -> (N, 3)
lattices: Registry[Callable[[float, float, float], np.ndarray]] = Registry("numerics.mps.lattice")


def l2_radius_scale(eps: float) -> float:
    """Factor on a that keeps the volume of r = a (1 + eps P2) equal to 4/3 pi a^3."""
    return (1.0 + 0.6 * eps * eps + 2.0 * eps**3 / 35.0) ** (-1.0 / 3.0)


def l2_surface_radius(cos_theta: np.ndarray, radius: float, eps: float) -> np.ndarray:
    p2 = 0.5 * (3.0 * cos_theta**2 - 1.0)
    return radius * l2_radius_scale(eps) * (1.0 + eps * p2)


def cell_axes(lattice: str, deformation_l2: float = 0.0, deformation_m2: float = 0.0) -> np.ndarray:
    """The factors on x, y, z of a particle's cell (a cube of side l0 on the round lattice) after
    ``initial_particles``' maps: the shell lattices are stretched by the volume-preserving affine
    map (x, y, z) (1/sqrt(s), 1/sqrt(s), s), s = 1 + eps (module docstring), and the two-lobed
    seed by (1 + e, 1/(1 + e), 1), so their cells are boxes; the cubic lattice is cut by the
    shape, its cells stay cubes.  A cell's own second moment is l0^2/12 times the factors
    squared: the part of the body's second moments the particle centres do not carry
    (``validation.rotating_study.body_aspect_ratio``)."""
    f = np.ones(3)
    if lattice != "cubic" and deformation_l2:
        s = 1.0 + deformation_l2
        f *= np.array([1.0 / math.sqrt(s), 1.0 / math.sqrt(s), s])
    if deformation_m2:
        f *= np.array([1.0 + deformation_m2, 1.0 / (1.0 + deformation_m2), 1.0])
    return f


@lattices.register("cubic")
def cubic_lattice(radius: float, spacing: float, eps: float = 0.0) -> np.ndarray:
    """Simple cubic points (about the origin) inside r = a (1 + eps P2(cos theta)): the
    standard MPS start (Koshizuka & Oka 1996), uniform number density, staircase surface."""
    m = int(math.ceil(radius * (1.0 + abs(eps)) * 1.2 / spacing)) + 1
    k = np.arange(-m, m + 1, dtype=float)
    g = np.stack(np.meshgrid(k, k, k, indexing="ij"), axis=-1).reshape(-1, 3) * spacing
    r = np.linalg.norm(g, axis=1)
    cos_t = np.divide(g[:, 2], r, out=np.zeros_like(r), where=r > 0)
    return g[r < l2_surface_radius(cos_t, radius, eps)]


@lattices.register("spherical_shells")
def shell_lattice(radius: float, spacing: float, eps: float = 0.0) -> np.ndarray:
    """Concentric golden-spiral shells at a - (k + 1/2) l0 (about the origin): a smooth
    outer sphere, chiral about z (module docstring)."""
    pts = []
    r = radius - 0.5 * spacing
    while r > 0.25 * spacing:
        n = max(1, int(round(4.0 * math.pi * r * r / (spacing * spacing))))
        # rotate each shell differently so the spiral seams do not line up
        u = fibonacci_sphere(n) if n > 1 else np.zeros((1, 3))
        ang = 2.399963 * len(pts)
        c, s = math.cos(ang), math.sin(ang)
        u = u @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T
        pts.append(r * u)
        r -= spacing
    if r > -0.25 * spacing and r <= 0.25 * spacing:  # centre left over
        pts.append(np.zeros((1, 3)))
    x = np.concatenate(pts)
    if eps:
        s = 1.0 + eps
        x = x * np.array([1.0 / math.sqrt(s), 1.0 / math.sqrt(s), s])
    return x


def ring_shell(radius: float, spacing: float, phase: int = 0) -> np.ndarray:
    """~round(4 pi r^2 / l0^2) points on a sphere of radius r as iso-latitude rings.

    Ring j of m = round(pi r / l0) sits at theta_j = (j + 1/2) pi / m (polar spacing
    ~ l0) with n_j = max(1, round(N sin(theta_j) / sum_k sin(theta_k))) points (azimuthal
    spacing ~ l0, so the area per point is ~ l0^2 like the golden spiral) at
    phi = 2 pi (i + delta_j) / n_j, delta_j in {0, 1/2}.  Each ring is mapped onto itself
    by phi -> -phi (i -> n_j - i, or n_j - 1 - i for delta = 1/2), i.e. y -> -y; rings j
    and m - 1 - j are equal (z -> -z).  delta alternates from ring to ring (and with
    ``phase`` from shell to shell) so neighbouring rings interleave like a staggered grid
    instead of stacking their points along meridians.
    """
    n_target = max(1, int(round(4.0 * math.pi * radius * radius / (spacing * spacing))))
    if n_target == 1:
        return np.zeros((1, 3))
    # a shell of <= 4 points (r = l0/2) is one equatorial ring: two rings of two would
    # put 4 points 0.7 l0 apart where the spiral has 3
    m = 1 if n_target <= 4 else max(2, int(round(math.pi * radius / spacing)))
    theta = (np.arange(m) + 0.5) * math.pi / m
    half = (m + 1) // 2  # rings from the north pole to the equator; the rest mirrored
    w = np.sin(theta)
    counts = np.maximum(1, np.rint(n_target * w / w.sum()).astype(int))
    counts = np.concatenate([counts[:half], counts[: m - half][::-1]])
    pts = []
    for j in range(m):
        k = min(j, m - 1 - j)  # same offset for mirror rings (z -> -z symmetry)
        delta = 0.5 * ((k + phase) % 2)
        n = counts[j]
        phi = 2.0 * math.pi * (np.arange(n) + delta) / n
        st, ct = math.sin(theta[j]), math.cos(theta[j])
        if j >= half:  # exact mirror of ring m-1-j (round-off identical z)
            ct = -math.cos(theta[m - 1 - j])
            st = math.sin(theta[m - 1 - j])
        pts.append(np.column_stack([st * np.cos(phi), st * np.sin(phi), np.full(n, ct)]))
    return radius * np.concatenate(pts)


@lattices.register("ring_shells")
def ring_shell_lattice(radius: float, spacing: float, eps: float = 0.0) -> np.ndarray:
    """Mirror-symmetric shells at a - (k + 1/2) l0 (the radii of ``shell_lattice``), iso-latitude
    rings (``ring_shell``): the scene default."""
    pts = []
    r = radius - 0.5 * spacing
    k = 0
    while r > 0.25 * spacing:
        pts.append(ring_shell(r, spacing, phase=k))
        r -= spacing
        k += 1
    if r > -0.25 * spacing and r <= 0.25 * spacing:  # centre left over
        pts.append(np.zeros((1, 3)))
    x = np.concatenate(pts)
    if eps:
        s = 1.0 + eps
        x = x * np.array([1.0 / math.sqrt(s), 1.0 / math.sqrt(s), s])
    return x


def initial_particles(
    centre,
    radius: float,
    spacing: float,
    *,
    lattice: str = "cubic",
    deformation_l2: float = 0.0,
    spin=(0.0, 0.0, 0.0),
    velocity=(0.0, 0.0, 0.0),
    deformation_m2: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Positions (N, 3) and velocities (N, 3): solid-body spin about the centroid plus translation.

    ``deformation_m2`` e seeds the two-lobed mode of a spinning drop (paper/rotating.md section
    14): the volume-preserving map (x, y, z) -> (x (1 + e), y / (1 + e), z) of the lattice
    (after its l2 shape), whose surface is r = a (1 + e sin^2(theta) cos(2 phi)) to first order
    in e, the l = 2, m = 2 spherical harmonic."""
    x = lattices[lattice](radius, spacing, deformation_l2)
    if deformation_m2:
        x = x * np.array([1.0 + deformation_m2, 1.0 / (1.0 + deformation_m2), 1.0])
    x = x - x.mean(axis=0)  # centroid exactly at the drop centre
    u = np.cross(np.asarray(spin, float), x) + np.asarray(velocity, float)
    return x + np.asarray(centre, float), u
