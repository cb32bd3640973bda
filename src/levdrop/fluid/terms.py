"""The operator variants of the MPS momentum equation (article eqs. 8 and 10), one function each.

``step.MPSDrop.step`` composes them by name: the viscous term nu lap u of eq. (10) in the
explicit part (``viscosity_operators``, scene key numerics.mps.viscosity_operator) and the
pressure gradient of eq. (8) in the correction (``pressure_gradients``, key
numerics.mps.pressure_gradient; its ``conservative`` form takes the surface particles'
boundary term from ``boundary_pressures``, key numerics.mps.boundary_pressure).  Each
variant receives the drop and the step's ``ParticleGeometry`` and returns the operator's
value at every particle; the numba kernels that do the work are in ``operators``
(whose docstring derives the two families, standard and conservative).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import operators as ops
from .registry import Registry

if TYPE_CHECKING:
    from .step import MPSDrop, ParticleGeometry

DIM = 3

# (drop, geometry) -> lap u (N, 3), times nu the viscous acceleration of eq. (10)
viscosity_operators: Registry = Registry("numerics.mps.viscosity_operator")
# (drop, geometry, pressure (N,), this step's surface area elements or None) -> grad P (N, 3)
pressure_gradients: Registry = Registry("numerics.mps.pressure_gradient")
boundary_pressures: Registry = Registry("numerics.mps.boundary_pressure")


# --------------------------------------------------------------------------- viscosity
@viscosity_operators.register("central")
def central_viscosity(drop: MPSDrop, geo: ParticleGeometry) -> np.ndarray:
    """Central pair forces sum_j (A_i + A_j)/2 w (u_ij . e_ij) e_ij, A_i = 2 D (D + 2) / sum_j w r^2
    (Monaghan 1997, Cleary's form in MPS; ``operators``): ~ lap u + 2 grad div u, zero for
    solid-body rotation, conserves angular momentum.  sum_j w r^2 is floored at a quarter of
    its full-neighbourhood value: A_i stays below four times the bulk coefficient on a particle
    that has lost most of its neighbours."""
    nb = geo.neighbours
    a_loc = 2 * DIM * (DIM + 2) / np.maximum(geo.second_moment, 0.25 * drop.m2_bulk)
    return ops.viscous_central(drop.x, drop.u, nb.ptr, nb.idx, geo.pair_weights, a_loc)


@viscosity_operators.register("standard")
def standard_viscosity(drop: MPSDrop, geo: ParticleGeometry) -> np.ndarray:
    """The MPS Laplacian (2D / lambda0 d0) sum_j w (u_j - u_i) (Koshizuka & Oka 1996): the
    article's lap U of eq. (10); with a one-sided surface neighbourhood it brakes a rigid rotation."""
    nb = geo.neighbours
    coef = 2 * DIM / (drop.lam0 * drop.d_lattice)
    return ops.laplacian_vector(drop.x, drop.u, nb.ptr, nb.idx, drop.p.influence_radius, coef)


# --------------------------------------------------------------------------- pressure gradient
def pressure_gauge(drop: MPSDrop, pressure: np.ndarray) -> float:
    """P0 of the conservative gradient's pair sum (P_i + P_j - 2 P0): min P, every pair repulsive;
    while the step refines its pressure to the exact projection (``projection``), the minimum of
    eq. (11)'s pressure, held (``MPSDrop.pressure_gauge``), so that the gradient is linear in P."""
    held = getattr(drop, "pressure_gauge", None)
    return float(pressure.min()) if held is None else held


@pressure_gradients.register("conservative")
def conservative_gradient(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """Pairwise antisymmetric sum form (P_i + P_j - 2 P0) r_ij w / r^2, P0 = min P, on every pair
    (``operators``: momentum and angular momentum conserved to round-off); the surface
    particles' boundary term, the whole force of the exterior, is the scene's boundary_pressure."""
    return boundary_pressures[drop.p.boundary_pressure](drop, geo, pressure, areas)


@pressure_gradients.register("standard")
def standard_gradient(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """Article eq. (8) with P_i replaced by P_hat_i = min(P_i, min_j P_j) (Koshizuka & Oka 1996):
    every pair repulsive, an outward push on one-sided neighbourhoods."""
    return _eq8_gradient(drop, geo, pressure, use_min=True)


@pressure_gradients.register("difference")
def difference_gradient(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """Article eq. (8) as printed: (D/d0) sum_j (P_j - P_i) r_ij w / r^2."""
    return _eq8_gradient(drop, geo, pressure, use_min=False)


def _eq8_gradient(drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, use_min: bool) -> np.ndarray:
    """``operators.pressure_gradient_standard``: eq. (8), with P_hat_i for P_i when ``use_min``."""
    nb = geo.neighbours
    return ops.pressure_gradient_standard(
        drop.x, pressure, nb.ptr, nb.idx, drop.p.influence_radius, DIM / drop.d_lattice, use_min
    )


# --------------------------------------------------------------------------- boundary pressure
@boundary_pressures.register("normal_area")
def normal_area_boundary(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """The boundary term along the fitted normal, -2 (P_i - P0 + beta (P_i - p_ref)) (dvec_i . n_i) n_i,
    with the departure of the surface pressure from its area mean p_ref carried by the true
    surface area (``boundary_area_factor``): a pressure P = G z pushes the drop with -G V."""
    sidx = geo.surface_index
    beta = np.zeros(drop.n)
    p_ref = 0.0
    if len(sidx) >= 4:  # a triangulated surface needs at least a tetrahedron
        beta[sidx], p_ref = boundary_area_factor(drop, geo, pressure[sidx], areas)
    return _normal_boundary_gradient(drop, geo, pressure, beta, p_ref)


@boundary_pressures.register("normal_area_torque_free")
def torque_free_boundary(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """``normal_area`` with the net torque of the pressure force about the centroid removed, for a
    FREE drop (the scene refuses it with a radiation or prescribed pressure, which may torque the
    drop).  The pair part of the conservative gradient is central and torque-free; the boundary
    term, a force along each surface particle's fitted normal, is not: on a non-axisymmetric drop
    its torque is the discrete error of a force that is internal in the continuum (surface
    tension and the liquid's own pressure exert no net torque on a free drop).  Measured on a
    two-lobed drop spinning at Sigma = 0.33 (a/6): it was the whole of dL/dt (to 2-6 %), 2.3 % of
    L in 20 ms (paper/rotating.md section 15).  The torque T is removed by the rigid-rotation
    field alpha x (r - r_s) on the surface particles about their own centroid r_s, alpha =
    -I_s^-1 T (I_s their inertia tensor about r_s): it sums to no force, so the net force of the
    surface pressure is kept, and it is the smallest such change that cancels T."""
    grad = normal_area_boundary(drop, geo, pressure, areas)
    sidx = geo.surface_index
    if len(sidx) < 4:
        return grad
    r = drop.x - drop.x.mean(axis=0)
    torque = np.cross(r, grad).sum(axis=0)  # of the gradient; the force is -(m/rho) grad
    rs = r[sidx] - r[sidx].mean(axis=0)
    inertia = np.einsum("ij,ij->", rs, rs) * np.eye(3) - rs.T @ rs
    alpha = -np.linalg.solve(inertia, torque)
    grad[sidx] += np.cross(alpha, rs)
    return grad


@boundary_pressures.register("normal")
def normal_boundary(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """The boundary term along the fitted normal only, -2 (P_i - P0) (dvec_i . n_i) n_i
    (``operators.pressure_gradient_normal_boundary`` with beta = 0): ~0.9 of the surface area."""
    return _normal_boundary_gradient(drop, geo, pressure, np.zeros(drop.n), 0.0)


@boundary_pressures.register("deficiency")
def deficiency_boundary(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """The plain difference form on the surface particles, boundary term -2 (P_i - P0) dvec_i along
    the deficiency vector: its direction follows the lattice (a spurious torque on a chiral one)."""
    nb = geo.neighbours
    return ops.pressure_gradient_conservative(
        drop.x,
        pressure,
        pressure_gauge(drop, pressure),
        geo.surface,
        nb.ptr,
        nb.idx,
        drop.p.influence_radius,
        DIM / drop.d_lattice,
    )


@boundary_pressures.register("renormalised_free")
def renormalised_free_boundary(
    drop: MPSDrop, geo: ParticleGeometry, pressure: np.ndarray, areas: np.ndarray | None
) -> np.ndarray:
    """For a FREE drop (the scene refuses it with gravity, a radiation or a prescribed
    pressure): the renormalised gradient (``operators.pressure_gradient_renormalised_rows``) at
    every particle instead of the pair form, with its net force and its net torque about the
    centroid removed.  Exact for a linear pressure up to the surface, so the hydrostatics of a
    body force (the centrifugal one of a spinning drop) is consistent where the pair form's
    is not: a surface particle's one-sided pair sum sees half of the normal gradient and the
    boundary term's area factor beta carries the surface pressure's variation into the surface
    layer (paper/rotating.md sections 13, 17-19).  The step pairs it with the Dirichlet pressure
    moved from the surface point to the particle centre and the surface at each surface
    particle's layer half thickness (``step.MPSDrop``: ``_surface_offset_geometry``,
    ``_pressure``).  The net force and torque are discretisation errors of a gradient that is
    neither antisymmetric nor central (a free drop's pressure exerts none); they are removed by
    a uniform shift and the rigid-rotation field alpha x (r - r_s) on the surface particles
    (as ``torque_free_boundary``), so momentum and angular momentum stay those of the start."""
    rows = np.arange(drop.n, dtype=np.int64)
    nb = geo.neighbours
    grad = ops.pressure_gradient_renormalised_rows(drop.x, pressure, rows, nb.ptr, nb.idx, geo.pair_weights)
    sidx = geo.surface_index
    if len(sidx) < 4:
        return grad
    grad[sidx] -= grad.sum(axis=0) / len(sidx)
    r = drop.x - drop.x.mean(axis=0)
    torque = np.cross(r, grad).sum(axis=0)
    rs = r[sidx] - r[sidx].mean(axis=0)
    inertia = np.einsum("ij,ij->", rs, rs) * np.eye(3) - rs.T @ rs
    alpha = -np.linalg.solve(inertia, torque)
    grad[sidx] += np.cross(alpha, rs)
    return grad


def _normal_boundary_gradient(drop: MPSDrop, geo: ParticleGeometry, pressure, beta, p_ref) -> np.ndarray:
    """``operators.pressure_gradient_normal_boundary`` with the fitted normals of the surface particles."""
    nb = geo.neighbours
    normals = np.zeros((drop.n, 3))
    normals[geo.surface_index] = geo.normals
    return ops.pressure_gradient_normal_boundary(
        drop.x,
        pressure,
        pressure_gauge(drop, pressure),
        geo.surface,
        normals,
        beta,
        p_ref,
        nb.ptr,
        nb.idx,
        geo.pair_weights,
        DIM / drop.d_lattice,
    )


def boundary_area_factor(
    drop: MPSDrop, geo: ParticleGeometry, p_s: np.ndarray, areas: np.ndarray | None = None
) -> tuple[float, float]:
    """(beta, p_ref) of the area-consistent boundary pressure (``normal_area_boundary``).

    The surface particles' boundary term pushes particle i with the effective area
    A_i = 2 (D/d0) l0^3 |dvec_i . n_i|: the same area with which its pair forces
    carry the interior pressure outwards, so a uniform pressure is in equilibrium
    particle by particle.  But sum A_i is only 0.90 (a/6) to 0.92 (a/12) of the
    drop's surface (the MPS kernel's one-sided deficiency is short of a half
    neighbourhood), so a pressure that varies over the surface is transmitted at
    ~90 %: P = G z pushes the drop with 0.9 G V instead of G V (divergence theorem),
    and the capillary restoring pressure of a shape mode is 10 % too weak (the l = 2
    period ~5 % too long).  The departure of P_i from its area mean p_ref is therefore
    applied with the area of the surface, beta = sum dA / sum A - 1 (dA the
    triangulated area elements of the surface points, ``areas`` when this step has
    them already): the mean keeps the local balance with the pairs, the varying part
    gets the true area.
    """
    sidx, normals, points = geo.surface_index, geo.normals, geo.surface_points
    if areas is None:
        areas, _ = drop.surface_element_areas(points, sidx)
    dvec_s = geo.deficiency[sidx]
    aeff = -2.0 * (DIM / drop.d_lattice) * drop.p.particle_spacing**3 * np.einsum("ij,ij->i", dvec_s, normals)
    beta = areas.sum() / aeff.sum() - 1.0
    p_ref = float((areas * p_s).sum() / areas.sum())
    return beta, p_ref
