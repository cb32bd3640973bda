"""How surface tension enters the pressure solve (scene key numerics.mps.surface_tension_scheme).

``explicit`` (the article's scheme): the Dirichlet surface pressure of eq. (11) is
p_s = P_rad + sigma kappa(x^n), the curvature of the positions at the start of the step.  A
capillary wave of wavenumber k then advances by the symplectic Euler map of an oscillator of
frequency omega_k^2 = sigma k^3 / rho, stable only while dt omega_k < 2; the shortest wave on
the particles (k ~ pi / l0) gives the capillary limit dt < ~sqrt(rho l0^3 / (2 pi sigma))
(Brackbill, Kothe & Zemach 1992), 43 us at a/12: measured, the explicit step at a/12 is
stable at 1.0x and unstable at 1.3x that limit (paper/mps.md section 6).  Denner & van Wachem
(2015, JCP 285) read the limit as the temporal sampling of the shortest capillary waves,
whatever the treatment of surface tension, and show it can be exceeded where such waves are
absent; Denner, Evrard & van Wachem (2022, JCP) breach it with an implicit linearised surface
tension in a fully coupled solver.  Here too the step beyond the limit does not resolve the
shortest waves (they alias to ~pi/2 per step, below) but keeps them bounded, and viscosity,
nu k^2 dt ~ 3 at k = pi/l0 and dt = 0.1 ms at a/12, damps them.

``semi_implicit``: the curvature at the positions the step moves the surface to, linearised
(the idea of Baensch 2001, Numer. Math. 88, and Hysing 2006, IJNMF 51, who write the
curvature of the new interface as the Laplace-Beltrami operator of its position and treat
the increment implicitly; Sussman & Ohta 2009, SIAM J. Sci. Comput. 31, do the same with a
volume-preserving motion by mean curvature).  With the curvature's response to a normal
displacement h of the surface particles

    kappa(x + h n) ~ kappa(x) + J h,    J = L - |II|^2,

the shape derivative of the mean curvature (-lap_s h - |II|^2 h, |II|^2 = k1^2 + k2^2 the
squared second fundamental form; Huisken 1984, J. Differential Geom. 20, section 3, has it
for the flow h' = -kappa), with -lap_s the positive graph Laplacian of the kernel form, L h_i =
4 sum_j w_ij (h_i - h_j) / sum_j w_ij rho_ij^2 (``curvature._kernel_mean_curvature``; w the fit
weights, rho the tangential distances), and |II|^2 from the same L: -lap_s n = |II|^2 n +
grad_s kappa for the unit normal n, so |II|^2_i = n_i . (L n)_i (the three components of the
normals as fields; no fit, no k1 = k2 assumption).  On a sphere J is (l - 1)(l + 2)/R^2 on an
l-mode: zero on a translation (l = 1), 4/R^2 on l = 2, where L alone is 6/R^2 (measured on the
a/8 shell, tests/test_capillary.py: |II|^2 R^2 = 2.02, J on P1 -0.01 / R^2 and on P2 3.93 /
R^2).  Until 2026-12-18 the increment used L alone, which made the weight act as 1.6 a on the
l = 2 mode (paper/mps.md section 6).  The surface pressure is

    p_s = P_rad + sigma [kappa(x^n) + a dt J (u_n^{n+1} - u_n^n)],    a = 1/2,

u_n the normal velocity of the surface particles.  The increment uses u^{n+1} - u^n, not
u^{n+1} alone: for the linear oscillator (h, v) of one capillary mode (omega^2 = sigma/rho
Lambda J, Lambda the Dirichlet-to-Neumann factor) the step v' = v - dt omega^2 [h + a dt
(v' - v)], h' = h + dt v' is, in (h, dt v), the matrix [[1 - b s, 1], [-b s, 1]] with
s = (omega dt)^2, b = 1 / (1 + a s): its determinant is exactly 1 (no numerical damping of any
mode, like the explicit symplectic Euler, a = 0), its trace 2 - b s lies in (-2, 2) for every
s when a >= 1/4 (unconditionally stable; a = 0 needs s < 4, the capillary limit), and a
resolved mode's frequency is omega (1 - (a/2 - 1/24) s + ...): -0.21 s for a = 1/2, -0.3 % at
the l = 2 mode with dt = 0.2 ms.  The implicit form with u^{n+1} alone (Hysing's, a = 1) has
determinant 1/(1 + s) and damps every mode at the rate dt omega^2 / 2: +47 % on the l = 2
mode's damping rate at dt = 0.2 ms (its decay time -32 %), not used.  a = 1/2 puts the
unresolved short waves at a phase ~pi/2 per step instead of the marginal pi of
a = 1/4, and keeps the margin when the true curvature response is up to half again the
graph Laplacian (the fourth-order correction of the kernel form).

u_n^{n+1} depends on the pressure through the correction, so p_s is the solution of the
surface equations R(P_S) = P_rad + sigma kappa + sigma a dt J (u_n^{n+1}(P) - u_n^n) - P_S = 0
together with eq. (11).  Solved by a preconditioned fixed point: the first iterate is the
explicit pressure; each update dP_S = M^-1 R with M = I + (sigma a dt^2 / rho) L D, D the
diagonal of the surface particles' own normal-gradient response to their pressure
(-(D/d0) dvec_i . n_i: exact for the short waves, whose interior response decays within a
wavelength, and an overestimate for long ones, which only slows the convergence a little
since their implicit term is O(s) small; M has L, not J: SPD, and J - L = -|II|^2 matters
only on the longest waves, where the implicit term is small), followed by the interior
pressure that dP_S makes (eq. 11 without source: linear, so the sum is exact).  Stops when
max |R| < 1e-4 of the largest surface pressure (0.013 Pa at a = 1 mm, 1e-3 of the l = 2 mode's
pressure swing at eps = 0.05); 1-2 updates at dt = 0.1-0.2 ms.

The viscous term of eq. (10) is explicit in both; ``semi_implicit`` integrates it over the
step by an explicit super-step (``viscous_stages``, on the positions of the step), so that the
step is set by the advective limit and the coupling interval, not by the viscous limit
(0.2 l0^2 / nu = 69 us at a/12, measured unstable at 1.0x, stable at 0.75x).  On the frozen
positions du/dt = nu L u is linear (L the viscosity operator, its spectrum real and <= 0), and
the first-order Runge-Kutta-Legendre method of Meyer, Balsara & Aslam (2014, JCP 257, eqs.
(7)-(9)) takes the whole step in s stages (s evaluations of L):

    Y_0 = u,  Y_1 = Y_0 + w dt F(Y_0),  Y_j = mu_j Y_{j-1} + nu_j Y_{j-2} + mu_j w dt F(Y_{j-1}),
    mu_j = (2j - 1)/j,  nu_j = (1 - j)/j,  w = 2 / (s^2 + s),  F = nu L,

whose amplification factor is the Legendre polynomial P_s(1 + w z), z = dt lambda: |P_s| <= 1
for z in [-(s^2 + s), 0], i.e. stable up to (s^2 + s)/2 forward-Euler limits, against s for s
Euler sub-steps.  The stages are chosen with the same margin the Euler sub-steps had (each no
longer than half the limit, VISCOUS_SUBSTEP_FRACTION): (s^2 + s)/2 >= dt / (0.5 x 0.2 l0^2 /
nu).  At a/12 and dt = 0.2 ms that is 3 stages instead of 6 sub-steps.  Like the sub-steps
it is first order (R(z) = 1 + z + (s - 1)(s + 2) / (4 s (s + 1)) z^2, against 1/2 exactly);
for the l = 2 mode's boundary layer, z ~ omega dt = 0.12 at 0.2 ms, the second-order term is
a 3 % error of a 12 % per-step decrement of those short modes only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from numba import njit, prange

from . import operators as ops
from .neighbours import NeighbourList, neighbour_list
from .ppe import PreconditionerArrays, conjugate_gradients
from .registry import Registry

if TYPE_CHECKING:
    from .step import MPSDrop, ParticleGeometry

DIM = 3
# the weight of the new-time curvature increment (module docstring: >= 1/4 for unconditional
# stability, no damping at any value; 1/2 keeps a factor-2 margin)
IMPLICIT_WEIGHT = 0.5
# the fixed point stops at this fraction of the largest surface pressure
RESIDUAL_TOLERANCE = 1.0e-4
MAX_UPDATES = 12
# the margin of semi_implicit's viscous super-step: its stages are chosen as if each were an
# Euler sub-step of at most this fraction of 0.2 l0^2 / nu (module docstring)
VISCOUS_SUBSTEP_FRACTION = 0.5

# (drop, geometry, u*, Dirichlet surface pressure without the implicit part (N,), dt)
#   -> (pressure (N,), CG iterations, relative residual)
surface_tension_schemes: Registry = Registry("numerics.mps.surface_tension_scheme")


@surface_tension_schemes.register("explicit")
def explicit_surface_tension(drop: MPSDrop, geo: ParticleGeometry, ustar, psurf, dt):
    """p_s = P_rad + sigma kappa(x^n): one pressure solve (the article's scheme)."""
    return drop.solve_ppe(geo, ustar, psurf, dt)


@njit(cache=True, parallel=True)
def _graph_laplacian_rows(xs, normals, ptr, idx, radius):
    """The symmetric weighted graph Laplacian S of the surface list (ptr, idx), rows diagonal
    first, and m2_i = sum_j w_ij rho_ij^2: L = diag(4 / m2) S (module docstring).  Weights
    (1 - r^2/R^2)^2 as the curvature fit's, rho^2 = r^2 - ((x_j - x_i) . n_i)^2."""
    ns = xs.shape[0]
    indptr = np.empty(ns + 1, np.int64)
    indptr[0] = 0
    for i in range(ns):
        indptr[i + 1] = indptr[i] + 1 + (ptr[i + 1] - ptr[i])
    cols = np.empty(indptr[ns], np.int32)
    vals = np.zeros(indptr[ns])
    m2 = np.zeros(ns)
    r2max = radius * radius
    for i in prange(ns):
        acc = 0.0
        wsum = 0.0
        q0 = indptr[i]
        for q in range(ptr[i], ptr[i + 1]):
            j = idx[q]
            dx = xs[j, 0] - xs[i, 0]
            dy = xs[j, 1] - xs[i, 1]
            dz = xs[j, 2] - xs[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            s = 1.0 - r2 / r2max
            w = s * s if s > 0.0 else 0.0
            zn = dx * normals[i, 0] + dy * normals[i, 1] + dz * normals[i, 2]
            acc += w * (r2 - zn * zn)
            wsum += w
            cols[q0 + 1 + q - ptr[i]] = j
            vals[q0 + 1 + q - ptr[i]] = -w
        cols[q0] = i
        vals[q0] = wsum
        m2[i] = acc
    return indptr, cols, vals, m2


class SurfaceOperator:
    """L = diag(4/m2) S of the surface particles and the solve of the fixed point's update
    M d = R, M = I + c L D (module docstring), as the SPD system (diag(m2 / (4 D)) + c S) g =
    diag(m2 / 4) R, d = g / D: S is symmetric positive semi-definite and the diagonal positive,
    so the compiled conjugate gradients solve it (``ppe.conjugate_gradients``, Jacobi; ~0.1 ms at Ns = 1 400,
    where a sparse LU of M took ~40 ms)."""

    def __init__(self, xs, normals, spacing: float, radius_ratio: float, pairs: NeighbourList | None = None):
        """``pairs``: the pairs of ``xs`` within the window radius_ratio x spacing when the caller
        has them (``ParticleGeometry.surface_pairs``, exactly this search's result); else searched."""
        xs = np.ascontiguousarray(xs, dtype=np.float64)
        radius = radius_ratio * spacing
        nb = neighbour_list(xs, radius) if pairs is None else pairs
        if nb.radius != radius or len(nb.ptr) != len(xs) + 1:
            raise ValueError(
                f"surface pairs for radius {nb.radius:g} and {len(nb.ptr) - 1} points, "
                f"not {radius:g} and {len(xs)}"
            )
        normals = np.ascontiguousarray(normals, dtype=np.float64)
        self.indptr, self.cols, self.vals, m2 = _graph_laplacian_rows(xs, normals, nb.ptr, nb.idx, radius)
        n = len(xs)
        self.S = sp.csr_matrix((self.vals, self.cols, self.indptr), shape=(n, n))
        # a row without neighbours in the window has S = 0 there: L = 0 whatever the floor
        self.quarter_m2 = np.maximum(0.25 * m2, 1e-300)
        # |II|^2 = k1^2 + k2^2 at each particle, n . (L n) (module docstring)
        self.second_form = sum(normals[:, c] * self.apply(normals[:, c]) for c in range(DIM))

    def apply(self, h: np.ndarray) -> np.ndarray:
        """L h."""
        return (self.S @ h) / self.quarter_m2

    def curvature_response(self, h: np.ndarray) -> np.ndarray:
        """J h = L h - |II|^2 h: the change of the mean curvature when the surface particles move
        by h along their normals (module docstring)."""
        return self.apply(h) - self.second_form * h

    def solve_update(self, resid: np.ndarray, c: float, own: np.ndarray) -> np.ndarray:
        """d with (I + c L diag(own)) d = resid."""
        diag_extra = self.quarter_m2 / own
        data = c * self.vals
        data[self.indptr[:-1]] += diag_extra  # each row's diagonal is stored first
        rhs = self.quarter_m2 * resid
        jacobi = PreconditionerArrays.from_inverse_diagonal(1.0 / data[self.indptr[:-1]])
        g, its, _ = conjugate_gradients(
            self.indptr, self.cols, data, rhs, np.zeros(len(rhs)), jacobi, 1e-6, 10 * len(rhs) + 100
        )
        if its < 0:
            raise FloatingPointError(
                "the surface update of the semi-implicit surface tension did not converge"
            )
        return g / own


def _normal_gradient(drop: MPSDrop, geo: ParticleGeometry, areas):
    """P -> n_i . grad P_i at the surface particles, as the step's correction computes it: the
    compiled surface-only kernel for the default conservative gradient with a normal boundary
    term (``operators.normal_pressure_gradient_rows``), the scene's full gradient otherwise."""
    from .terms import boundary_area_factor, pressure_gauge, pressure_gradients

    p = drop.p
    sidx, normals = geo.surface_index, geo.normals
    if p.pressure_gradient != "conservative" or p.boundary_pressure not in ("normal_area", "normal"):

        def full(pres):
            grad = pressure_gradients[p.pressure_gradient](drop, geo, pres, areas)
            return np.einsum("ij,ij->i", grad[sidx], normals)

        return full
    rows = sidx.astype(np.int64)
    nb = geo.neighbours
    coef = DIM / drop.d_lattice

    def surface_only(pres):
        beta, p_ref = np.zeros(len(sidx)), 0.0
        if p.boundary_pressure == "normal_area":
            beta_value, p_ref = boundary_area_factor(drop, geo, pres[sidx], areas)
            beta = np.full(len(sidx), beta_value)
        return ops.normal_pressure_gradient_rows(
            drop.x,
            pres,
            pressure_gauge(drop, pres),
            rows,
            normals,
            beta,
            p_ref,
            nb.ptr,
            nb.idx,
            p.influence_radius,
            coef,
        )

    return surface_only


def viscous_stages(drop: MPSDrop, dt: float) -> int:
    """Stages s of ``semi_implicit``'s viscous super-step over dt (module docstring): the fewest
    with (s^2 + s)/2 >= dt / (VISCOUS_SUBSTEP_FRACTION x 0.2 l0^2 / nu); 1 is one Euler step."""
    p = drop.p
    if not (p.viscosity_on and p.kinematic_viscosity > 0):
        return 1
    limit = 0.2 * p.particle_spacing**2 / p.kinematic_viscosity
    euler_steps = dt / (VISCOUS_SUBSTEP_FRACTION * limit)
    s = 1
    while s * (s + 1) / 2 < euler_steps * (1.0 - 1e-9):
        s += 1
    return s


def legendre_super_step(u: np.ndarray, dt: float, stages: int, rate) -> np.ndarray:
    """u after dt of du/dt = rate(u) (linear, spectrum on the negative real axis) by the
    first-order Runge-Kutta-Legendre method in ``stages`` stages (Meyer, Balsara & Aslam 2014;
    module docstring); one stage is forward Euler."""
    w = 2.0 / (stages * stages + stages)
    before, now = u, u + (w * dt) * rate(u)
    for j in range(2, stages + 1):
        mu = (2.0 * j - 1.0) / j
        before, now = now, mu * now + ((1.0 - j) / j) * before + (mu * w * dt) * rate(now)
    return now


@surface_tension_schemes.register("semi_implicit")
def semi_implicit_surface_tension(drop: MPSDrop, geo: ParticleGeometry, ustar, psurf, dt):
    """p_s with the linearised new-time curvature increment sigma a dt J (u_n^{n+1} - u_n^n),
    solved with eq. (11) by the preconditioned fixed point of the module docstring."""
    p = drop.p
    sidx = geo.surface_index
    system = drop.ppe_system(geo, ustar, dt)
    if not p.surface_tension_on or len(sidx) < 4 or system.A is None:
        return drop.solve_ppe_system(system, psurf, drop.pressure_guess())
    # first iterate: the explicit surface pressure plus the implicit increment each particle
    # had at the last step (it changes slowly: fewer updates than starting from zero)
    last = drop.capillary_increment
    start = psurf.copy()
    if last is not None and last.shape == psurf.shape:
        start[sidx] += last[sidx]
    pres, its, res = drop.solve_ppe_system(system, start, drop.pressure_guess())
    normals = geo.normals
    L = SurfaceOperator(
        drop.x[sidx], normals, p.particle_spacing, p.curvature_radius_ratio, pairs=geo.surface_pairs
    )
    un_old = np.einsum("ij,ij->i", drop.u[sidx], normals)
    un_star = np.einsum("ij,ij->i", ustar[sidx], normals)
    coef = DIM / drop.d_lattice
    # the surface particles' own normal-gradient response to their pressure (module docstring)
    own = -coef * np.einsum("ij,ij->i", geo.deficiency[sidx], normals)
    k_impl = p.surface_tension * IMPLICIT_WEIGHT * dt
    areas = drop.surface_element_areas(geo.surface_points, sidx)[0]
    normal_gradient = _normal_gradient(drop, geo, areas)
    tol = RESIDUAL_TOLERANCE * max(float(np.abs(psurf[sidx]).max()), 1e-30)
    psi = psurf[sidx]
    for _ in range(MAX_UPDATES):
        un_new = un_star - (dt / p.density) * normal_gradient(pres)
        resid = psi + k_impl * L.curvature_response(un_new - un_old) - pres[sidx]
        if float(np.abs(resid).max()) <= tol:
            break
        dsurf = np.zeros(drop.n)
        dsurf[sidx] = L.solve_update(resid, k_impl * dt / p.density, own)
        # the interior pressure that the surface change makes (eq. 11 without source)
        dp, dits, _ = drop.solve_ppe_system(system, dsurf, np.zeros(drop.n), rtol=1e-3, with_source=False)
        pres = pres + dp
        its += dits
    else:
        raise FloatingPointError(
            f"semi-implicit surface pressure did not converge in {MAX_UPDATES} updates at t = {drop.t:.6g} s "
            f"(max residual {float(np.abs(resid).max()):.3g} Pa, tolerance {tol:.3g} Pa)"
        )
    increment = np.zeros(drop.n)
    increment[sidx] = pres[sidx] - psi
    drop.capillary_increment = increment
    return pres, its, res
