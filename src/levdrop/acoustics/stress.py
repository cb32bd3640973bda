"""Time-averaged acoustic stresses on the drop surface: the article's eqs. 1-4.

All functions take any :class:`~levdrop.acoustics.field.AcousticField` (DPSM,
closed form, rigid-sphere series) and complex amplitudes with e^{j omega t}; the
time average of a product is <a b> = (1/2) Re(a b*).

Eq. 2, Langevin radiation pressure
    P_rad = <p^2>/(2 rho0 c^2) - rho0 <u.u>/2 = |p|^2/(4 rho0 c^2) - rho0 |u|^2/4.
    c is the medium's real sound speed.  Unless given, it is taken as
    omega / Re(k): for the loss model of ``scene.Medium.wavenumber``,
    k = (omega/c)(1 - j eta), this returns the scene's sound speed exactly.

Eq. 4, effective normal velocity through the Stokes layer (derivation; the scan's
"(n x grad).u" is zero for potential flow and cannot be what was meant)
    Let xi be the distance from the wall along the outward normal n and U_s the
    slip velocity, i.e. the tangential velocity of the inviscid (potential) field on
    the wall.  Inside the Stokes layer (thickness delta = sqrt(2 nu0/omega) << a,
    curvature negligible) the tangential velocity is the Stokes solution

        u_t(xi) = U_s (1 - exp(-(1+j) xi/delta)),

    and continuity, d w/d xi + div_s u_t = 0 (the compressible term j omega p/(rho0 c^2)
    is the same with and without the layer and cancels in the difference), with w = 0
    on the rigid wall gives the normal velocity w(xi) = -int_0^xi div_s u_t.  The
    inviscid field has w_inv(xi) = -xi div_s U_s near the wall.  Outside the layer the
    real flow exceeds the inviscid one by the displacement velocity

        v = w - w_inv = div_s U_s int_0^inf exp(-(1+j) xi/delta) d xi
          = delta/(1+j) div_s U_s = sqrt(nu0/(j omega)) div_s U_s,            (eq. 4)

    since (1+j)^2 = 2j.  sqrt(eta0/(j omega rho0)) = sqrt(nu0/(j omega)) is eq. 4's
    prefactor; the principal root is used, sqrt(1/j) = exp(-j pi/4).  The surface
    divergence of the slip velocity comes pointwise from the field's velocity gradient
    G[a, b] = d u_a/d x_b: with the tangential projector T = I - n n and the total
    curvature kappa = div_s n (2/a on a sphere, n outward),

        div_s u_t = div_s (u - n u_n) = tr(T G) - kappa u_n - n . grad_s u_n
                  = tr(T G) - kappa u_n       (grad_s u_n is tangential).

    On a rigid collocation point u_n = 0, so the kappa term vanishes and is dropped
    unless a curvature is passed (for a numerical field with small residual u_n).

Eq. 3, Reynolds shear (the scan's "r0" is rho0)
    tau_R = -rho0 <v u_t> = -(rho0/2) Re(v u_t*), a tangential vector per unit area.
    On a rigid sphere in a uniform oscillating velocity U it integrates to the torque
    3 pi rho0 a^2 Re(sqrt(nu0/(j omega)) U x U*), identical to the energy (Busse-Wang)
    route of ``theory.py`` (paper/radiation_stress.md).

Eq. 1, surface force per unit area F = -P_rad n + tau_R, n outward from the drop;
``surface_totals`` sums it over area elements into the net force and torque.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "radiation_pressure",
    "boundary_layer_velocity",
    "surface_divergence_slip",
    "reynolds_shear",
    "surface_totals",
    "surface_acceleration",
]


def _sound_speed(field, sound_speed: float | None) -> float:
    if sound_speed is not None:
        return float(sound_speed)
    return float(field.omega / np.real(field.k))


def _unit_normals(points: np.ndarray, normals) -> np.ndarray:
    n = np.atleast_2d(np.asarray(normals, dtype=float))
    if n.shape != points.shape:
        raise ValueError(f"normals must have the shape of points {points.shape} (got {n.shape})")
    norm = np.linalg.norm(n, axis=1)
    if np.any(norm == 0):
        raise ValueError("normals must be non-zero vectors")
    return n / norm[:, None]


def _pressure_and_velocity(field, points):
    """(p, u) at points: in one pass where the field offers it (``DPSMField``), else two calls."""
    if hasattr(field, "pressure_and_velocity"):
        return field.pressure_and_velocity(points)
    return field.pressure(points), field.velocity(points)


def _velocity_and_gradient(field, points):
    """(u, grad u) at points: in one pass where the field offers it, else two calls."""
    if hasattr(field, "velocity_and_gradient"):
        return field.velocity_and_gradient(points)
    return field.velocity(points), field.velocity_gradient(points)


def radiation_pressure(field, points, sound_speed: float | None = None) -> np.ndarray:
    """Langevin radiation pressure P_rad (N,) in Pa at ``points`` (eq. 2)."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    c = _sound_speed(field, sound_speed)
    p, u = _pressure_and_velocity(field, points)
    rho0 = field.rho0
    # <p^2> = |p|^2/2, <u.u> = |u|^2/2
    return np.abs(p) ** 2 / (4.0 * rho0 * c * c) - 0.25 * rho0 * np.sum(np.abs(u) ** 2, axis=1)


def surface_divergence_slip(field, points, normals, curvature=None) -> np.ndarray:
    """div_s u_t (N,) complex, 1/s: tr((I - n n) G) - kappa u_n (module docstring).

    ``curvature``: total curvature kappa = div_s n (scalar or (N,)), 2/a on a sphere;
    None drops the term, exact where u_n = 0 (rigid collocation points).
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    n = _unit_normals(points, normals)
    if curvature is None:
        return _divergence_of_slip(field.velocity_gradient(points), n)
    u, G = _velocity_and_gradient(field, points)
    return _divergence_of_slip(G, n, u, curvature)


def _divergence_of_slip(G, n, u=None, curvature=None) -> np.ndarray:
    """tr((I - n n) G) - kappa u_n from the velocity gradient (and velocity, with kappa)."""
    trace = np.einsum("kaa->k", G) - np.einsum("ka,kab,kb->k", n, G, n)
    if curvature is None:
        return trace
    return trace - np.asarray(curvature, dtype=float) * np.sum(u * n, axis=1)


def _layer_depth(field, nu0: float) -> complex:
    """sqrt(nu0/(j omega)) = delta/(1+j), delta = sqrt(2 nu0/omega): eq. 4's factor."""
    if not nu0 > 0:
        raise ValueError(f"nu0 (kinematic viscosity of the medium) must be > 0 (got {nu0!r})")
    return np.sqrt(nu0 / (1j * field.omega))


def boundary_layer_velocity(field, points, normals, nu0: float, curvature=None) -> np.ndarray:
    """Effective normal velocity v (N,) complex of eq. 4: sqrt(nu0/(j omega)) div_s u_t."""
    return _layer_depth(field, nu0) * surface_divergence_slip(field, points, normals, curvature)


def reynolds_shear(field, points, normals, nu0: float, curvature=None) -> np.ndarray:
    """Reynolds shear tau_R = -rho0 <v u_t> (N, 3) in Pa, tangential (eq. 3)."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    n = _unit_normals(points, normals)
    depth = _layer_depth(field, nu0)
    u, G = _velocity_and_gradient(field, points)  # one pass over the sources for both
    u_t = u - np.sum(u * n, axis=1)[:, None] * n
    v = depth * _divergence_of_slip(G, n, u, curvature)  # eq. 4
    return -0.5 * field.rho0 * np.real(v[:, None] * np.conj(u_t))


def surface_totals(points, normals, areas, prad, tau, centre) -> dict:
    """Net force (3,) N and torque (3,) N m about ``centre`` of F = -P_rad n + tau_R (eq. 1)."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    n = _unit_normals(points, normals)
    areas = np.asarray(areas, dtype=float).reshape(-1)
    prad = np.asarray(prad, dtype=float).reshape(-1)
    tau = np.asarray(tau, dtype=float).reshape(len(points), 3)
    if not (len(areas) == len(prad) == len(points)):
        raise ValueError("points, normals, areas, prad and tau must have one row per surface point")
    f = (-prad[:, None] * n + tau) * areas[:, None]
    arm = points - np.asarray(centre, dtype=float).reshape(3)
    return {"force": f.sum(axis=0), "torque": np.cross(arm, f).sum(axis=0)}


def surface_acceleration(tau, rho_L: float, spacing: float) -> np.ndarray:
    """Acceleration of a surface particle from tau_R: tau_R / ((4/3) rho_L dr), m/s^2.

    The surface-force term of the article's eq. 10: the shear acts on a layer of
    equivalent thickness (4/3) dr (volume of a sphere of radius dr over its cross
    section).  Same shape as ``tau``; Fig. 7b plots its magnitude.
    """
    if not (rho_L > 0 and spacing > 0):
        raise ValueError(f"rho_L and spacing must be > 0 (got {rho_L!r}, {spacing!r})")
    return np.asarray(tau, dtype=float) / (4.0 / 3.0 * rho_L * spacing)
