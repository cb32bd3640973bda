"""Equilibrium shapes of a drop held by surface tension in rigid rotation, and their
stability to the two-lobed (m = 2) family: the reference for the spinning-drop study (issue 14).

Physics (Chandrasekhar 1965, Proc. R. Soc. A 286, 1; Brown & Scriven 1980, Proc. R. Soc. A 371,
331 and PRL 45, 321).  A drop of density rho and surface tension sigma, no gravity, no outer
fluid, spins as a rigid body at Omega about z.  In the rotating frame the pressure is
hydrostatic, p = p0 + rho Omega^2 s^2 / 2 (s the distance from the axis), and the surface
obeys Young-Laplace

    sigma kappa = p0 + rho Omega^2 s^2 / 2,        kappa = k1 + k2 (= 2/a on a sphere).

Units: lengths in a, the radius of the sphere of the same volume; curvature and pressure in
sigma/a; energies in sigma a^2; angular velocity in sqrt(sigma/(rho a^3)); moment of inertia in
rho a^5; angular momentum in sqrt(rho sigma a^7).  The rotational Bond number

    Sigma = rho Omega^2 a^3 / (8 sigma)   (a = equivalent-sphere radius)

makes the centrifugal term 4 Sigma s^2 and Omega = sqrt(8 Sigma).  NOTE on definitions:
Chandrasekhar's Sigma uses the EQUATORIAL radius; his virial (linear-displacement) neutral point
Sigma = 0.4587 is reproduced here by the affine trial function (``affine_trial_quotient``) with
that radius.  With the equivalent-sphere radius the exact m = 2 bifurcation is Sigma = 0.31352
(``bifurcation_bond``): see paper/rotating.md.

Meridian (the angle-arc-length form, e.g. Nurse, Coriell & McFadden 2015, J. Res. NIST 120,
74): xi the arc length from the upper pole, psi the angle of the tangent below the horizontal,

    ds/dxi = cos psi,  dz/dxi = -sin psi,  dpsi/dxi = P + 4 Sigma s^2 - sin(psi)/s,

with k1 = dpsi/dxi (meridional), k2 = sin(psi)/s (azimuthal) and P = p0 a / sigma (= kappa at
the pole).  The shape is symmetric about the equatorial plane, reached where psi = pi/2; the
half volume must be 2 pi / 3.  Near the pole (series, derived in paper/rotating.md)
psi = P xi / 2 + Sigma xi^3, s = xi - P^2 xi^3 / 24, z = h - P xi^2 / 4.

Two independent solvers: shooting on P (``equilibrium_shape``: DOP853 to the psi = pi/2 event,
secant, Brent as fallback, on the volume) and a collocation BVP with P and the arc length as
unknown parameters (``equilibrium_shape_bvp``: scipy.integrate.solve_bvp).

Stability (second variation).  At fixed Omega the equilibria are the stationary points of the
effective potential U = sigma A - (rho Omega^2 / 2) int s^2 dV - p0 (V - V0).  For a normal
displacement zeta = f(xi) cos(m phi) its second variation is int zeta J zeta dA with the Jacobi
operator

    J zeta = -sigma Lap_S zeta - sigma (k1^2 + k2^2) zeta - rho Omega^2 s sin(psi) zeta,

Lap_S f cos(m phi) = [(1/s)(s f')' - m^2 f / s^2] cos(m phi) (derivation: paper/rotating.md).
At fixed angular momentum (an isolated drop: the MPS run) the energy is E = sigma A +
L^2/(2 I) and its second variation is that of U plus Omega^2 (delta I)^2 / I; for m >= 1 the
first-order delta I_z = rho int s^2 zeta dA vanishes (int cos(m phi) dphi = 0), so for the
two-lobed mode both criteria coincide, and the bifurcation is where the lowest m = 2 eigenvalue
of J (weight dA) crosses zero.  J is discretised by Lagrange finite elements on the half
meridian (f = 0 at the pole for m >= 1, natural f' = 0 at the equator: modes even about the
equatorial plane, which the lowest two-lobed mode is); an independent check integrates the
Jacobi ODE J f = 0 from the pole and finds where f'(equator) = 0 (``bifurcation_bond_shooting``).

Dynamics of the m = 2 mode above the bifurcation (``lobe_mode_dynamics``): a two-degree-of-freedom
Ritz model in the rotating frame, displacement xi = q_c grad Phi_c + q_s grad Phi_s with the
potential Phi_c whose normal derivative is the exact eigenfunction f cos(2 phi) (fitted by solid
harmonics r^l P_l^2), Lagrangian T + gyroscopic term rho int xi_dot . (Omega x xi) dV - U, and the
viscous dissipation of that potential flow (Lamb 1932, Sec. 355, exact for the sphere's damping
5 nu / a^2): w = q_c + i q_s obeys M w'' + (D - 2 i g) w' + K w = 0.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.integrate import solve_bvp, solve_ivp
from scipy.linalg import eigh, null_space
from scipy.optimize import brentq, minimize_scalar, root_scalar

from ..scene import SceneError

SPHERE_VOLUME = 4.0 * math.pi / 3.0  # a^3
SPHERE_AREA = 4.0 * math.pi  # a^2
SPHERE_INERTIA = 8.0 * math.pi / 15.0  # rho a^5: I_z of the sphere
XI0 = 1.0e-5  # the meridian ODE starts here off the pole; the series error there is O(XI0^5)
RTOL, ATOL = 1.0e-12, 1.0e-14  # DOP853 tolerances of every shape integration
XI_MAX = 30.0  # a meridian longer than this (pole to equator) is no drop of unit volume
CHANDRASEKHAR_VIRIAL_BOND = 0.4587  # Chandrasekhar 1965: neutral point, Sigma with the equatorial radius


# --------------------------------------------------------------------------- dimensional helpers
def bond_number(omega: float, radius: float, density: float, surface_tension: float) -> float:
    """Sigma = rho Omega^2 a^3 / (8 sigma) (Omega in rad/s, a the equivalent-sphere radius)."""
    return density * omega * omega * radius**3 / (8.0 * surface_tension)


def angular_velocity(bond: float, radius: float, density: float, surface_tension: float) -> float:
    """Omega [rad/s] of a drop at rotational Bond number ``bond``."""
    if not bond >= 0:
        raise SceneError("bond", f"must be >= 0, got {bond}")
    return math.sqrt(8.0 * surface_tension * bond / (density * radius**3))


# --------------------------------------------------------------------------- meridian ODE
def _meridian_rhs(xi, y, pole, bond):
    """(s, z - z_pole, psi, V, int (z - z_pole) dV, int (z - z_pole)^2 dV, int s^2 dV, A), half
    drop (pole to the current point).  Slab volumes pi s^2 (-dz) keep their sign, so the integrals
    are right also where the meridian rises (dimpled shapes)."""
    s, zr, psi = y[0], y[1], y[2]
    sp, cp = math.sin(psi), math.cos(psi)
    dv = math.pi * s * s * sp
    return (
        cp,
        -sp,
        pole + 4.0 * bond * s * s - sp / s,
        dv,
        zr * dv,
        zr * zr * dv,
        0.5 * math.pi * s**4 * sp,
        2.0 * math.pi * s,
    )


def _pole_series(pole: float, bond: float, xi: float) -> list[float]:
    """The state at arc length xi << 1 from the pole (series of paper/rotating.md, error O(xi^5))."""
    s = xi - pole * pole * xi**3 / 24.0
    zr = -pole * xi * xi / 4.0
    v = math.pi * pole * xi**4 / 8.0
    return [
        s,
        zr,
        pole * xi / 2.0 + bond * xi**3,
        v,
        zr * v * 2.0 / 3.0,
        0.0,
        math.pi * pole * xi**6 / 24.0,
        math.pi * xi * xi,
    ]


def _equator_event(xi, y, pole, bond):
    return y[2] - 0.5 * math.pi


_equator_event.terminal = True
_equator_event.direction = 1


def _rim_event(xi, y, pole, bond):
    """psi rising through 0 away from the pole: the top of the rim of a dimpled drop."""
    return y[2]


_rim_event.direction = 1


def _axis_event(xi, y, pole, bond):
    """The meridian came back to the axis before the equator: no drop with this (P, Sigma)."""
    return y[0] - 0.5 * XI0


_axis_event.terminal = True
_axis_event.direction = -1


_LAST_SHOTS: dict = {}  # (pole, bond) -> dense solution of the most recent shots (reused by the root-finds)


def _shoot(pole: float, bond: float, dense: bool = True):
    key = (pole, bond)
    if key in _LAST_SHOTS:
        return _LAST_SHOTS[key]
    sol = solve_ivp(
        _meridian_rhs,
        (XI0, XI_MAX),
        _pole_series(pole, bond, XI0),
        args=(pole, bond),
        method="DOP853",
        rtol=RTOL,
        atol=ATOL,
        dense_output=dense,
        events=(_equator_event, _rim_event, _axis_event),
    )
    ok = sol.status == 1 and len(sol.t_events[0]) == 1
    if len(_LAST_SHOTS) > 16:
        _LAST_SHOTS.clear()
    _LAST_SHOTS[key] = (ok, sol)
    return ok, sol


def _volume_residual(pole: float, bond: float) -> float:
    """Drop volume / sphere volume - 1 of the meridian shot from the pole with (P, Sigma)."""
    ok, sol = _shoot(pole, bond)
    if not ok:
        return math.nan
    return 2.0 * sol.y_events[0][0][3] / SPHERE_VOLUME - 1.0


# --------------------------------------------------------------------------- the shape
@dataclass(frozen=True)
class RotatingShape:
    """An axisymmetric equilibrium (units in the module docstring).  Second moments are volume
    means, <x^2> = <y^2> = <s^2>/2 and <z^2>, the principal moments of the mass distribution
    about the centroid (sphere: 1/5 each)."""

    bond: float  # Sigma
    pole_curvature: float  # P = p0 a / sigma
    arc_length: float  # pole to equator
    equatorial_radius: float
    pole_height: float  # z of the pole above the equatorial plane
    max_height: float  # max z (the rim top of a dimpled drop, else the pole)
    volume: float
    area: float
    inertia: float  # I_z / (rho a^5)
    mean_x2: float  # <x^2> = <y^2>
    mean_z2: float
    method: str
    _profile: Callable = field(repr=False, compare=False)

    # -- derived quantities (the study's diagnostics)
    @property
    def aspect_ratio(self) -> float:
        """Geometric H = equatorial diameter / height (max extent in z), the study's width/height."""
        return self.equatorial_radius / self.max_height

    @property
    def aspect_ratio_moments(self) -> float:
        """H from the second moments, sqrt((M_xx + M_yy) / (2 M_zz)) (fluid/diagnostics.py): b/c
        exactly for a spheroid; equal to the geometric H to first order in Sigma only."""
        return math.sqrt(self.mean_x2 / self.mean_z2)

    @property
    def inertia_ratio(self) -> float:
        return self.inertia / SPHERE_INERTIA

    @property
    def omega(self) -> float:
        """Omega in sqrt(sigma / (rho a^3))."""
        return math.sqrt(8.0 * self.bond)

    @property
    def angular_momentum(self) -> float:
        """L = I Omega in sqrt(rho sigma a^7)."""
        return self.inertia * self.omega

    @property
    def spin_parameter(self) -> float:
        """ell = L / (I_sphere sqrt(8 sigma / (rho a^3))) = sqrt(Sigma) I / I_sphere: a sphere
        spun at Sigma0 has ell = sqrt(Sigma0), conserved as the drop settles."""
        return math.sqrt(self.bond) * self.inertia_ratio

    @property
    def kinetic_energy(self) -> float:
        """T = I Omega^2 / 2 = L^2 / (2 I) in sigma a^2."""
        return 0.5 * self.inertia * self.omega**2

    @property
    def surface_energy(self) -> float:
        return self.area

    @property
    def energy_fixed_omega(self) -> float:
        """Effective potential sigma A - I Omega^2 / 2 (stationary at fixed Omega)."""
        return self.area - self.kinetic_energy

    @property
    def energy_fixed_angular_momentum(self) -> float:
        """sigma A + L^2 / (2 I) (stationary at fixed L; dE/dL = Omega along the branch)."""
        return self.area + self.kinetic_energy

    # -- the meridian
    def profile(self, xi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, z, psi) at arc lengths 0 <= xi <= arc_length from the upper pole (z from the
        equatorial plane)."""
        xi = np.atleast_1d(np.asarray(xi, float))
        if np.any(xi < -1e-12) or np.any(xi > self.arc_length * (1 + 1e-12)):
            raise ValueError("xi must lie in [0, arc_length]")
        s, zr, psi = np.empty_like(xi), np.empty_like(xi), np.empty_like(xi)
        near = xi < XI0
        x = xi[near]
        p, b = self.pole_curvature, self.bond
        s[near], zr[near], psi[near] = x - p * p * x**3 / 24, -p * x * x / 4, p * x / 2 + b * x**3
        if np.any(~near):
            s[~near], zr[~near], psi[~near] = self._profile(xi[~near])
        return s, zr + self.pole_height, psi

    def meridian(self, n: int = 401) -> tuple[np.ndarray, np.ndarray]:
        """(s, z) from the upper pole through the equator to the lower pole, 2n - 1 points."""
        s, z, _ = self.profile(np.linspace(0.0, self.arc_length, n))
        return np.concatenate([s, s[-2::-1]]), np.concatenate([z, -z[-2::-1]])

    def polar_radius(self, theta, n: int = 4001) -> np.ndarray:
        """r(theta) of a star-shaped drop (theta the polar angle from +z), by interpolation in a
        dense sampling of the meridian (cubic: error ~ (pi/2n)^4 r'''' < 1e-12)."""
        from scipy.interpolate import CubicSpline

        s, z, _ = self.profile(np.linspace(0.0, self.arc_length, n))
        th = np.arctan2(s, z)
        if np.any(np.diff(th) <= 0):
            raise ValueError("the drop is not star-shaped about its centre")
        th_full = np.concatenate([th, np.pi - th[-2::-1]])
        r = np.hypot(s, z)
        return CubicSpline(th_full, np.concatenate([r, r[-2::-1]]))(np.asarray(theta, float))


def _shape_from_solution(bond: float, pole: float, sol, method: str) -> RotatingShape:
    y = sol.y_events[0][0]
    xi_end = float(sol.t_events[0][0])
    h = -y[1]
    v_half, mz1, mz2, i_half, a_half = y[3], y[4], y[5], y[6], y[7]
    z2_half = mz2 + 2.0 * h * mz1 + h * h * v_half  # int z^2 dV with z from the equatorial plane
    rims = sol.y_events[1]
    max_h = h + max([r[1] for r in rims if r[1] > 0.0], default=0.0)
    dense = sol.sol

    def profile(xi):
        yy = dense(xi)
        return yy[0], yy[1], yy[2]

    return RotatingShape(
        bond=bond,
        pole_curvature=pole,
        arc_length=xi_end,
        equatorial_radius=y[0],
        pole_height=h,
        max_height=max_h,
        volume=2 * v_half,
        area=2 * a_half,
        inertia=2 * i_half,
        mean_x2=i_half / (2 * v_half),
        mean_z2=z2_half / v_half,
        method=method,
        _profile=profile,
    )


def linear_pole_curvature(bond: float) -> float:
    """P = 2 - 8 Sigma / 3 + O(Sigma^2) (the l = 0 part of the linear theory)."""
    return 2.0 - 8.0 * bond / 3.0


def _bracket_nearest(fun, guess: float, step: float, lo_limit: float, hi_limit: float):
    """A bracket [x0, x1] of width ``step`` holding the sign change of fun nearest to ``guess``:
    intervals are tried outward on both sides in turn, so that of several roots the one on the
    branch being followed (the guess comes from it) is found.  Non-finite values (no meridian)
    are skipped."""
    cache = {}

    def f(k):
        if k not in cache:
            x = guess + k * step
            cache[k] = fun(x) if lo_limit <= x <= hi_limit else math.nan
        return cache[k]

    kmax = int(max(hi_limit - guess, guess - lo_limit) / step) + 1
    for k in range(1, kmax + 1):
        for a, b in ((k - 1, k), (-k, -(k - 1))):
            fa, fb = f(a), f(b)
            if math.isfinite(fa) and math.isfinite(fb) and fa * fb <= 0:
                return guess + a * step, guess + b * step
    raise RuntimeError("no root bracketed")


@functools.lru_cache(maxsize=256)
def equilibrium_shape(bond: float) -> RotatingShape:
    """The axisymmetric equilibrium at rotational Bond number ``bond`` (shooting method): the
    oblate branch from the sphere, for 0 <= Sigma < Sigma_max ~ 0.5685 (``branch_turning_point``).
    Near Sigma_max the branch folds back (the more flattened shape at the same Sigma:
    ``shape_from_pole_curvature``)."""
    bond = float(bond)
    if not (0.0 <= bond < 0.569):
        raise SceneError("bond", f"the axisymmetric branch exists for 0 <= Sigma < 0.5685, got {bond}")
    fun = functools.partial(_volume_residual, bond=bond)
    guess = second_order_pole_curvature(min(bond, 0.35))
    pole = None
    # secant from the second-order guess (5-11 shots); accepted if it converged onto the oblate
    # branch, where the volume falls as P grows (the other root near the fold has dV/dP > 0)
    with warnings.catch_warnings():  # a secant step landing on no meridian only ends this attempt
        warnings.simplefilter("ignore", RuntimeWarning)
        res = root_scalar(fun, x0=guess, x1=guess - 1e-3, method="secant", xtol=1e-14, rtol=1e-15, maxiter=50)
    if res.converged and math.isfinite(res.root) and abs(fun(res.root)) < 1e-12:
        if fun(res.root + 1e-6) < 0.0 < fun(res.root - 1e-6):
            pole = res.root
    if pole is None:  # fall back: the bracket nearest to the linear-theory guess, then Brent
        try:
            lo, hi = _bracket_nearest(fun, linear_pole_curvature(bond), 0.02 + 0.1 * bond, -3.0, 3.0)
        except RuntimeError:
            raise SceneError(
                "bond",
                f"no oblate equilibrium at Sigma = {bond} (the branch folds at "
                "Sigma_max = 0.56852, branch_turning_point)",
            ) from None
        pole = brentq(fun, lo, hi, xtol=1e-14, rtol=1e-15, maxiter=200)
    ok, sol = _shoot(pole, bond)
    return _shape_from_solution(bond, pole, sol, "shooting")


def _bond_at_pole(pole: float) -> float:
    """Sigma of the unit-volume solution with pole curvature P nearest to the guess 3 (2 - P) / 8
    (linear theory, clipped to 0.55): the oblate branch (a second, self-intersecting solution
    exists at small Sigma for P < -0.97)."""
    if pole == 2.0:
        return 0.0
    guess = min(max(3.0 * (2.0 - pole) / 8.0, 0.0), 0.55)
    fun = functools.partial(_volume_residual, pole)
    lo, hi = _bracket_nearest(fun, guess, 0.01, 0.0, 0.65)
    return brentq(fun, max(lo, 0.0), hi, xtol=1e-14, rtol=1e-15)


@functools.lru_cache(maxsize=256)
def shape_from_pole_curvature(pole: float) -> RotatingShape:
    """The equilibrium with pole curvature P (unit volume): a parametrisation of the whole oblate
    branch, through the Sigma turning point, from the sphere (P = 2) to the drop whose poles touch
    (P = ``touching_poles().pole_curvature`` ~ -1.57)."""
    pole = float(pole)
    if not (-1.7 < pole <= 2.0):
        raise SceneError("pole", f"the oblate branch has -1.57 < P <= 2, got {pole}")
    b = _bond_at_pole(pole)
    ok, sol = _shoot(pole, b)
    if not ok or -sol.y_events[0][0][1] <= 0:
        raise SceneError("pole", f"no drop with P = {pole} whose pole lies above the equator")
    return _shape_from_solution(b, pole, sol, "shooting")


# --------------------------------------------------------------------------- second solver: BVP
def equilibrium_shape_bvp(bond: float, nodes: int = 81, tol: float = 1e-9) -> RotatingShape:
    """The same equilibrium by collocation (scipy.integrate.solve_bvp): unknown parameters P and
    the half arc length X, t = (xi - XI0)/(X - XI0) in [0, 1], the eight states of the shooting ODE;
    boundary conditions: the pole series at t = 0 (8), psi = pi/2 and V = 2 pi / 3 at t = 1 (2).
    Initial guess: the linear theory r = 1 + eps P2(cos theta), eps = -2 Sigma / 3."""
    bond = float(bond)
    if not (0.0 <= bond < 0.569):
        raise SceneError("bond", f"the axisymmetric branch exists for 0 <= Sigma < 0.5685, got {bond}")

    def rhs(t, y, p):
        pole, xlen = p
        s, zr, psi = y[0], y[1], y[2]
        sp, cp = np.sin(psi), np.cos(psi)
        dv = np.pi * s * s * sp
        d = np.vstack(
            [
                cp,
                -sp,
                pole + 4 * bond * s * s - sp / s,
                dv,
                zr * dv,
                zr * zr * dv,
                0.5 * np.pi * s**4 * sp,
                2 * np.pi * s,
            ]
        )
        return d * (xlen - XI0)

    def bc(ya, yb, p):
        return np.concatenate(
            [ya - np.array(_pole_series(p[0], bond, XI0)), [yb[2] - 0.5 * np.pi, yb[3] - SPHERE_VOLUME / 2]]
        )

    t = np.linspace(0.0, 1.0, nodes)
    eps = -2.0 * bond / 3.0
    xlen0 = 0.5 * np.pi * (1.0 - 0.25 * eps)  # quarter meridian of the linear shape, O(eps)
    xi = XI0 + t * (xlen0 - XI0)
    theta = xi  # arc length ~ polar angle on the near-sphere
    r = 1.0 + eps * 0.5 * (3 * np.cos(theta) ** 2 - 1)
    s, z = r * np.sin(theta), r * np.cos(theta)
    y0 = np.zeros((8, nodes))
    y0[0], y0[1], y0[2] = s, z - z[0], theta
    y0[3] = np.pi / 3 * (1 - np.cos(theta)) ** 2 * (2 + np.cos(theta))  # spherical cap volume
    y0[7] = 2 * np.pi * (1 - np.cos(theta))
    res = solve_bvp(
        rhs, bc, t, y0, p=[linear_pole_curvature(bond), xlen0], tol=tol, max_nodes=100000, bc_tol=1e-12
    )
    if not res.success:
        raise RuntimeError(f"solve_bvp failed at Sigma = {bond}: {res.message}")
    pole, xlen = res.p
    yb = res.sol(1.0)
    h = -yb[1]
    v_half, mz1, mz2, i_half, a_half = yb[3], yb[4], yb[5], yb[6], yb[7]
    zz = res.sol(np.linspace(0, 1, 2001))[1] + h  # the rim of a dimpled drop rises above the pole
    max_h = max(h, float(zz.max()))
    sol = res.sol

    def profile(x):
        yy = sol((np.asarray(x) - XI0) / (xlen - XI0))
        return yy[0], yy[1], yy[2]

    return RotatingShape(
        bond=bond,
        pole_curvature=float(pole),
        arc_length=float(xlen),
        equatorial_radius=float(yb[0]),
        pole_height=float(h),
        max_height=max_h,
        volume=2 * v_half,
        area=2 * a_half,
        inertia=2 * i_half,
        mean_x2=i_half / (2 * v_half),
        mean_z2=(mz2 + 2 * h * mz1 + h * h * v_half) / v_half,
        method="bvp",
        _profile=profile,
    )


# --------------------------------------------------------------------------- small-Sigma limit
def linear_deformation(bond: float) -> float:
    """eps of r = a (1 + eps P2(cos theta)) + O(Sigma^2): eps = -2 Sigma / 3 (paper/rotating.md)."""
    return -2.0 * bond / 3.0


def linear_polar_radius(theta, bond: float):
    return 1.0 + linear_deformation(bond) * 0.5 * (3.0 * np.cos(theta) ** 2 - 1.0)


def linear_aspect_ratio(bond: float) -> float:
    """H - 1 = Sigma + O(Sigma^2), for the geometric and for the second-moment H alike."""
    return 1.0 + bond


def linear_inertia_ratio(bond: float) -> float:
    """I / I_sphere = 1 - eps = 1 + 2 Sigma / 3 + O(Sigma^2)."""
    return 1.0 + 2.0 * bond / 3.0


def second_order_polar_radius(theta, bond: float):
    """r = 1 - (2/3) S P2 + S^2 (-4/45 - (20/63) P2 + (8/35) P4) + O(S^3) (paper/rotating.md)."""
    x = np.cos(theta)
    p2 = 0.5 * (3 * x * x - 1)
    p4 = (35 * x**4 - 30 * x * x + 3) / 8
    return 1.0 - 2.0 * bond / 3.0 * p2 + bond * bond * (-4.0 / 45.0 - 20.0 / 63.0 * p2 + 8.0 / 35.0 * p4)


def second_order_pole_curvature(bond: float) -> float:
    return 2.0 - 8.0 * bond / 3.0 - 64.0 * bond * bond / 45.0


def second_order_aspect_ratio(bond: float) -> float:
    """Geometric H = 1 + S + S^2 + O(S^3)."""
    return 1.0 + bond + bond * bond


def second_order_aspect_ratio_moments(bond: float) -> float:
    """Second-moment H = 1 + S + (13/14) S^2 + O(S^3): below the geometric H by S^2/14."""
    return 1.0 + bond + 13.0 / 14.0 * bond * bond


def second_order_inertia_ratio(bond: float) -> float:
    return 1.0 + 2.0 * bond / 3.0 + 32.0 / 63.0 * bond * bond


# --------------------------------------------------------------------------- branch and fixed L
def branch_turning_point() -> RotatingShape:
    """The maximum of Sigma along the oblate branch (a fold: beyond it, at fixed Omega, the
    axisymmetric drop has no equilibrium)."""
    res = minimize_scalar(
        lambda p: -shape_from_pole_curvature(p).bond,
        bounds=(-1.3, -0.6),
        method="bounded",
        options={"xatol": 1e-7},
    )
    return shape_from_pole_curvature(float(res.x))


@functools.lru_cache(maxsize=1)
def touching_poles() -> RotatingShape:
    """The end of the spheroid-like branch, where the two poles meet at the centre (pole height
    0; beyond it the family continues as tori).  Returned: the last shape with pole height 1e-6."""

    def height(p):
        ok, sol = _shoot(p, _bond_at_pole(p))
        return -sol.y_events[0][0][1] - 1e-6

    p = brentq(height, -1.69, -1.40, xtol=1e-12)
    return shape_from_pole_curvature(p)


def axisymmetric_branch(poles) -> list[RotatingShape]:
    """Shapes along the branch at the given pole curvatures (monotone parametrisation)."""
    return [shape_from_pole_curvature(float(p)) for p in poles]


def settled_state(bond0: float) -> dict:
    """The equilibrium an isolated drop settles to when started as a sphere in solid-body rotation
    at Sigma0 = rho Omega0^2 a^3 / (8 sigma): L = I_sphere Omega0 is conserved, so
    ell = sqrt(Sigma) I / I_sphere = sqrt(Sigma0), and Omega / Omega0 = sqrt(Sigma / Sigma0).
    ``stable_to_lobes`` (the lowest m = 2 eigenvalue > 0) is False beyond the two-lobed
    bifurcation: there the axisymmetric state exists but viscosity makes the two-lobed mode grow
    (``lobe_mode_dynamics``)."""
    bond0 = float(bond0)
    if not bond0 >= 0:
        raise SceneError("bond0", f"must be >= 0, got {bond0}")
    target = math.sqrt(bond0)
    upper = equilibrium_shape(_SIGMA_SAFE)  # ell grows along the branch (paper/rotating.md)
    if bond0 == 0.0:
        shape = equilibrium_shape(0.0)
    elif target <= upper.spin_parameter:
        b = brentq(
            lambda x: equilibrium_shape(x).spin_parameter - target,
            0.0,
            min(bond0, _SIGMA_SAFE),
            xtol=1e-14,
            rtol=1e-15,
        )
        shape = equilibrium_shape(b)
    else:
        end = touching_poles()
        if target > end.spin_parameter:
            raise SceneError(
                "bond0",
                f"no axisymmetric equilibrium holds ell = {target:.4f} "
                f"(the branch ends at ell = {end.spin_parameter:.4f})",
            )
        p = brentq(
            lambda x: shape_from_pole_curvature(x).spin_parameter - target,
            end.pole_curvature,
            upper.pole_curvature,
            xtol=1e-12,
        )
        shape = shape_from_pole_curvature(p)
    stable = bool(second_variation(shape, 2, count=1)[0][0] > 0)
    ratio = math.sqrt(shape.bond / bond0) if bond0 else 1.0
    return {
        "bond0": bond0,
        "bond": shape.bond,
        "omega_ratio": ratio,
        "H": shape.aspect_ratio,
        "H_moments": shape.aspect_ratio_moments,
        "inertia_ratio": shape.inertia_ratio,
        "spin_parameter": shape.spin_parameter,
        "stable_to_lobes": stable,
        "shape": shape,
    }


_SIGMA_SAFE = 0.55  # below the fold (0.5685): the Sigma parametrisation is single-valued there


def settled_spin(omega0: float, radius: float, density: float, surface_tension: float) -> dict:
    """Dimensional ``settled_state``: a sphere of radius a spun at omega0 [rad/s] settles at
    omega [rad/s] with aspect ratio H."""
    out = settled_state(bond_number(omega0, radius, density, surface_tension))
    out["omega0"] = omega0
    out["omega"] = omega0 * out["omega_ratio"]
    return out


# --------------------------------------------------------------------------- second variation
def jacobi_coefficients(shape: RotatingShape, xi):
    """s, sin psi, k1, k2 and the potential Q = k1^2 + k2^2 + 8 Sigma s sin(psi) of J."""
    s, _, psi = shape.profile(xi)
    sp = np.sin(psi)
    p, b = shape.pole_curvature, shape.bond
    with np.errstate(divide="ignore", invalid="ignore"):
        k2 = np.where(s > 1e-12, sp / np.where(s > 1e-12, s, 1.0), 0.5 * p)
    k1 = p + 4.0 * b * s * s - k2
    return s, sp, k1, k2, k1 * k1 + k2 * k2 + 8.0 * b * s * sp


def _lagrange_reference(degree: int, t: np.ndarray):
    """Lagrange basis on [0, 1] with equispaced nodes: values (degree+1, q), derivatives d/dt."""
    nodes = np.linspace(0.0, 1.0, degree + 1)
    phi = np.ones((degree + 1, len(t)))
    dphi = np.zeros((degree + 1, len(t)))
    for i in range(degree + 1):
        others = [j for j in range(degree + 1) if j != i]
        for j in others:
            phi[i] *= (t - nodes[j]) / (nodes[i] - nodes[j])
        for k in others:
            term = np.ones_like(t) / (nodes[i] - nodes[k])
            for j in others:
                if j != k:
                    term = term * (t - nodes[j]) / (nodes[i] - nodes[j])
            dphi[i] += term
    return phi, dphi


@dataclass(frozen=True)
class _Discretisation:
    stiffness: np.ndarray  # A: the quadratic form of J over the half meridian (per 2 pi or pi)
    mass: np.ndarray  # B: int s f g dxi
    nodes: np.ndarray  # xi of the global dofs (before the pole condition)
    free: np.ndarray  # indices of the dofs kept
    quad_xi: np.ndarray
    quad_w: np.ndarray
    basis: np.ndarray  # (elements, degree+1, q) values at the quadrature points
    connectivity: np.ndarray


def _assemble(shape: RotatingShape, m: int, elements: int, degree: int) -> _Discretisation:
    """Lagrange P_degree elements on the uniform arc-length mesh of [0, X]: A_ij = int [s f_i' f_j'
    + (m^2/s - s Q) f_i f_j] dxi, B_ij = int s f_i f_j dxi (Gauss, degree + 3 points: exact for the
    polynomial parts, the coefficient error converges faster than the element error)."""
    if elements < 2 or degree not in (1, 2, 3):
        raise ValueError("elements >= 2 and degree in (1, 2, 3)")
    gx, gw = np.polynomial.legendre.leggauss(degree + 3)
    t = 0.5 * (gx + 1.0)
    phi, dphi = _lagrange_reference(degree, t)
    h = shape.arc_length / elements
    xq = (np.arange(elements)[:, None] + t[None, :]) * h
    wq = np.broadcast_to(0.5 * gw * h, xq.shape)
    s, sp, k1, k2, q = (c.reshape(xq.shape) for c in jacobi_coefficients(shape, xq.ravel()))
    with np.errstate(divide="ignore"):
        inv_s = np.where(s > 0, 1.0 / np.where(s > 0, s, 1.0), 0.0)
    dphx = dphi / h
    ke = np.einsum("eq,iq,jq->eij", wq * s, dphx, dphx) + np.einsum(
        "eq,iq,jq->eij", wq * (m * m * inv_s - s * q), phi, phi
    )
    me = np.einsum("eq,iq,jq->eij", wq * s, phi, phi)
    conn = np.arange(elements)[:, None] * degree + np.arange(degree + 1)[None, :]
    n = elements * degree + 1
    a = np.zeros((n, n))
    b = np.zeros((n, n))
    rows = np.broadcast_to(conn[:, :, None], ke.shape)
    cols = np.broadcast_to(conn[:, None, :], ke.shape)
    np.add.at(a, (rows, cols), ke)
    np.add.at(b, (rows, cols), me)
    free = np.arange(1 if m >= 1 else 0, n)  # f = 0 at the pole for m >= 1 (f ~ s^m)
    return _Discretisation(
        a,
        b,
        np.linspace(0.0, shape.arc_length, n),
        free,
        xq,
        wq,
        np.broadcast_to(phi, (elements,) + phi.shape),
        conn,
    )


def second_variation(
    shape: RotatingShape,
    m: int = 2,
    elements: int = 60,
    degree: int = 2,
    count: int = 3,
    fixed_angular_momentum: bool = False,
):
    """The lowest ``count`` eigenvalues lambda (sigma / a^2; normalisation int zeta^2 dA) of the
    second variation for zeta = f(xi) cos(m phi), even about the equatorial plane, and their
    eigenfunctions f at the mesh nodes.  Sphere: lambda = (l - 1)(l + 2), l = m, m + 2, ...
    m = 0 is restricted to volume-preserving f (int s f dxi = 0); with ``fixed_angular_momentum``
    the isolated-drop term Omega^2 (delta I)^2 / I is added (it is zero for m >= 1)."""
    d = _assemble(shape, m, elements, degree)
    a, b = d.stiffness, d.mass
    if m == 0:
        basis = d.basis[0]
        wfun = np.zeros(len(d.nodes))
        cons = np.zeros(len(d.nodes))
        s = jacobi_coefficients(shape, d.quad_xi.ravel())[0].reshape(d.quad_xi.shape)
        np.add.at(cons, d.connectivity, np.einsum("eq,iq->ei", d.quad_w * s, basis))
        np.add.at(wfun, d.connectivity, np.einsum("eq,iq->ei", d.quad_w * s**3, basis))
        if fixed_angular_momentum:
            # Q = 4 pi [a(f,f) + 8 Sigma 4 pi (int s^3 f dxi)^2 / I]  (paper/rotating.md)
            a = a + 8.0 * shape.bond * 4.0 * math.pi / shape.inertia * np.outer(wfun, wfun)
        z = null_space(cons[None, :])
        w, v = eigh(z.T @ a @ z, z.T @ b @ z, subset_by_index=[0, count - 1])
        f = z @ v
    else:
        af, bf = a[np.ix_(d.free, d.free)], b[np.ix_(d.free, d.free)]
        w, v = eigh(af, bf, subset_by_index=[0, count - 1])
        f = np.zeros((len(d.nodes), count))
        f[d.free] = v
    return w, d.nodes, f


def quadratic_form(shape: RotatingShape, fun: Callable, dfun: Callable, m: int, panels: int = 400):
    """(a(f, f), b(f, f)) of the half-meridian forms for an explicit f(xi) with derivative dfun
    (composite 8-point Gauss-Legendre on ``panels`` equal panels of [0, X]; error ~ (X/panels)^16
    f^(16), at the level of the shape's own error 1e-12): a check of J independent of the finite
    elements."""
    gx, gw = np.polynomial.legendre.leggauss(8)
    h = shape.arc_length / panels
    x = ((np.arange(panels)[:, None] + 0.5 * (gx[None, :] + 1.0)) * h).ravel()
    w = np.tile(0.5 * gw * h, panels)
    s, sp, k1, k2, q = jacobi_coefficients(shape, x)
    f, df = fun(x), dfun(x)
    a = np.sum(w * (s * df * df + (m * m / s - s * q) * f * f))
    return float(a), float(np.sum(w * s * f * f))


def affine_trial_quotient(shape: RotatingShape) -> float:
    """Rayleigh quotient of J (m = 2) for the normal trace of the affine displacement (x, -y, 0),
    f = s sin(psi): the linear Lagrangian displacement of Chandrasekhar's virial method.  An upper
    bound on the lowest eigenvalue (Rayleigh-Ritz)."""
    p, b = shape.pole_curvature, shape.bond

    def fun(x):
        s, _, psi = shape.profile(x)
        return s * np.sin(psi)

    def dfun(x):
        s, _, psi = shape.profile(x)
        k1 = p + 4 * b * s * s - np.sin(psi) / s
        return np.cos(psi) * np.sin(psi) + s * np.cos(psi) * k1  # (s sin psi)' = cos sin + s cos k1

    a, bb = quadratic_form(shape, fun, dfun, 2)
    return a / bb


def lowest_eigenvalue(bond: float, m: int = 2, elements: int = 60, degree: int = 2) -> float:
    return float(second_variation(equilibrium_shape(bond), m, elements, degree, count=1)[0][0])


@functools.lru_cache(maxsize=16)  # a root of finite-element eigenproblems: the spin-up fit asks ~20 times
def bifurcation_bond(
    m: int = 2, elements: int = 60, degree: int = 2, bracket=(0.29, 0.34), xtol: float = 1e-11
) -> float:
    """Sigma at which the lowest m-lobed eigenvalue of the second variation crosses zero."""
    return brentq(lambda b: lowest_eigenvalue(b, m, elements, degree), *bracket, xtol=xtol)


def lobed_bifurcation(m: int, bracket, elements: int = 60, degree: int = 2) -> RotatingShape:
    """The shape on the branch (parametrised by the pole curvature P, so through the fold) where the
    lowest m-lobed eigenvalue vanishes; ``bracket`` in P.  m = 2: P ~ 1.03; m = 3: P ~ 0."""

    def lam(p):
        return float(second_variation(shape_from_pole_curvature(p), m, elements, degree, count=1)[0][0])

    return shape_from_pole_curvature(brentq(lam, *bracket, xtol=1e-11))


def chandrasekhar_virial_bond(xtol: float = 1e-10) -> tuple[float, float]:
    """(Sigma, Sigma_equatorial) where the affine-trial quotient vanishes; Sigma_equatorial =
    Sigma (s_eq / a)^3 is Chandrasekhar's definition (his 0.4587)."""
    b = brentq(lambda x: affine_trial_quotient(equilibrium_shape(x)), 0.30, 0.34, xtol=xtol)
    return b, b * equilibrium_shape(b).equatorial_radius ** 3


def _jacobi_rhs(xi, y, pole, bond, m):
    """Meridian (s, psi) with the Jacobi field: f' = g / s, g' = s (m^2 / s^2 - Q) f (J f = 0)."""
    s, psi, f, g = y
    sp = math.sin(psi)
    k2 = sp / s
    k1 = pole + 4.0 * bond * s * s - k2
    q = k1 * k1 + k2 * k2 + 8.0 * bond * s * sp
    return (math.cos(psi), k1, g / s, s * (m * m / (s * s) - q) * f)


def _jacobi_end(xi, y, pole, bond, m):
    return y[1] - 0.5 * math.pi


_jacobi_end.terminal = True
_jacobi_end.direction = 1


def jacobi_neutrality(bond: float, m: int = 2) -> float:
    """The angle of (f, f') at the equator of the solution of J f = 0 regular at the pole
    (f ~ xi^m): zero when f is a neutral mode even about the equator."""
    shape = equilibrium_shape(bond)
    p = shape.pole_curvature
    x0 = 1e-4  # f = x^m (1 + O(x^2)): relative start error 1e-8
    y0 = _pole_series(p, bond, x0)
    start = (y0[0], y0[2], x0**m, m * x0**m * (y0[0] / x0))
    sol = solve_ivp(
        _jacobi_rhs,
        (x0, XI_MAX),
        start,
        args=(p, bond, m),
        method="DOP853",
        rtol=RTOL,
        atol=1e-16,
        events=_jacobi_end,
    )
    f, g = sol.y_events[0][0][2:]
    return math.atan2(g, abs(f)) if f != 0 else math.copysign(0.5 * math.pi, g)


def bifurcation_bond_shooting(m: int = 2, bracket=(0.29, 0.34), xtol: float = 1e-12) -> float:
    """Second, independent method: Sigma where the regular Jacobi field has f'(equator) = 0."""
    return brentq(lambda b: jacobi_neutrality(b, m), *bracket, xtol=xtol)


# --------------------------------------------------------------------------- m = 2 dynamics
def _solid_harmonic(degree: int, m: int):
    """H(s, z) with Phi = H cos(m phi) = r^l P_l^m(z/r) cos(m phi), l = degree, m >= 1
    (Condon-Shortley sign dropped), as the polynomial s^m sum_k c_k z^k (s^2 + z^2)^((l-m-k)/2);
    returns H, dH/ds, dH/dz."""
    from numpy.polynomial import legendre as leg

    coef = leg.leg2poly(leg.legder([0] * degree + [1], m))  # d^m P_l / dx^m in powers of x
    terms = [
        (k, c, (degree - m - k) // 2) for k, c in enumerate(coef) if abs(c) > 0 and (degree - m - k) % 2 == 0
    ]

    def h(s, z):
        r2 = s * s + z * z
        val, ds, dz = np.zeros_like(s), np.zeros_like(s), np.zeros_like(s)
        for k, c, q in terms:
            zk, rq = z**k, r2**q
            drq = q * r2 ** (q - 1) if q > 0 else 0.0  # d(R^q)/dR
            dzk = k * z ** (k - 1) if k > 0 else 0.0
            val = val + c * s**m * zk * rq
            ds = ds + c * zk * (m * s ** (m - 1) * rq + s**m * drq * 2.0 * s)
            dz = dz + c * s**m * (dzk * rq + zk * drq * 2.0 * z)
        return val, ds, dz

    return h


@dataclass(frozen=True)
class LobeMode:
    """Ritz model of the m = 2 mode (dimensionless, rho = sigma = a = 1, int zeta^2 dA = 1):
    M w'' + (Oh D - 2 i Omega G) w' + K w = 0 in the rotating frame, w = q_c + i q_s,
    time in sqrt(rho a^3 / sigma), Oh = mu / sqrt(rho sigma a)."""

    bond: float
    stiffness: float  # K = lowest m = 2 eigenvalue of J
    mass: float  # M = int |grad Phi|^2 dV
    gyroscopic: float  # G = g / Omega = -4 pi int int H dH/ds ds dz (sphere: -M)
    dissipation: float  # D / mu = 2 int e:e dV (sphere: 10 M, damping 5 nu / a^2)
    fit_residual: float  # relative L2 misfit of dPhi/dn to the eigenfunction

    def roots(self, ohnesorge: float) -> np.ndarray:
        """All four roots s (1 / time unit) of the real system: the two of each w, w* equation."""
        om = math.sqrt(8.0 * self.bond)
        out = []
        for sign in (1.0, -1.0):
            out.extend(
                np.roots(
                    [
                        self.mass,
                        ohnesorge * self.dissipation - sign * 2j * om * self.gyroscopic,
                        self.stiffness,
                    ]
                )
            )
        return np.array(out)

    def growth_rate(self, ohnesorge: float) -> float:
        return float(np.max(self.roots(ohnesorge).real))


def lobe_mode_dynamics(
    bond: float,
    lmax: int = 14,
    elements: int = 80,
    degree: int = 2,
    angular_points: int = 96,
    radial_points: int = 48,
) -> LobeMode:
    """The Ritz coefficients of the lowest m = 2 mode of the equilibrium at ``bond``: the potential
    is fitted with the solid harmonics l = 2, 4, ..., lmax (scaled by the equatorial radius), the
    volume integrals by Gauss-Legendre in theta and r <= R(theta)."""
    shape = equilibrium_shape(bond)
    w, nodes, f = second_variation(shape, 2, elements, degree, count=1)
    lam = float(w[0])
    d = _assemble(shape, 2, elements, degree)
    fq = np.einsum("ei,eiq->eq", f[d.connectivity, 0], d.basis)  # eigenfunction at quadrature points
    xq, wq = d.quad_xi.ravel(), d.quad_w.ravel()
    fq = fq.ravel()
    s, z, psi = shape.profile(xq)
    norm = 2.0 * math.pi * np.sum(wq * s * fq * fq)  # int zeta^2 dA over the whole surface
    fq = fq / math.sqrt(norm)
    scale = shape.equatorial_radius
    harmonics = [_solid_harmonic(deg, 2) for deg in range(2, lmax + 1, 2)]
    dn = []
    for hfun in harmonics:
        _, hs, hz = hfun(s / scale, z / scale)
        dn.append((np.sin(psi) * hs + np.cos(psi) * hz) / scale)
    dn = np.array(dn).T
    sw = np.sqrt(2.0 * math.pi * wq * s)  # weights of int (.)^2 dA, full surface, cos^2 -> pi x 2 halves
    coef, *_ = np.linalg.lstsq(dn * sw[:, None], fq * sw, rcond=None)
    resid = float(np.linalg.norm((dn @ coef - fq) * sw) / np.linalg.norm(fq * sw))

    def fields(ss, zz):
        val = np.zeros_like(ss)
        ds = np.zeros_like(ss)
        dz = np.zeros_like(ss)
        for c, hfun in zip(coef, harmonics, strict=True):
            v, a1, a2 = hfun(ss / scale, zz / scale)
            val, ds, dz = val + c * v, ds + c * a1 / scale, dz + c * a2 / scale
        return val, ds, dz

    # volume integrals over the upper half (even integrands), polar coordinates r <= R(theta)
    nt, nr = angular_points, radial_points
    gt, gwt = np.polynomial.legendre.leggauss(nt)
    th = 0.25 * np.pi * (gt + 1.0)
    wth = 0.25 * np.pi * gwt
    rth = shape.polar_radius(th)
    gr, gwr = np.polynomial.legendre.leggauss(nr)
    rr = 0.5 * (gr[None, :] + 1.0) * rth[:, None]
    wr = 0.5 * gwr[None, :] * rth[:, None]
    ss, zz = rr * np.sin(th)[:, None], rr * np.cos(th)[:, None]
    jac = wth[:, None] * wr * rr  # ds dz = r dr dtheta
    hv, hs, hz = fields(ss, zz)
    with np.errstate(divide="ignore", invalid="ignore"):
        wkin = hs * hs + hz * hz + 4.0 * hv * hv / (ss * ss)
    mass = 2.0 * math.pi * np.sum(jac * ss * wkin)  # int |grad Phi|^2 dV = pi int W s ds dz, x2 halves
    gyro = 2.0 * (-4.0 * math.pi) * np.sum(jac * hv * hs)  # -4 pi int int H H_s ds dz, x2 halves
    # int |grad grad Phi|^2 dV = int_S d_n(|grad Phi|^2 / 2) dA; the phi average of |grad Phi|^2 is W/2
    eps = 1e-5

    def wfun(a, b):
        v, d1, d2 = fields(a, b)
        return d1 * d1 + d2 * d2 + 4.0 * v * v / (a * a)

    nx, nz = np.sin(psi), np.cos(psi)
    dwn = (wfun(s + eps * nx, z + eps * nz) - wfun(s - eps * nx, z - eps * nz)) / (2 * eps)
    hess = math.pi * np.sum(wq * s * dwn)  # (1/2) x pi (phi) x 2 (halves) x int s d_n W dxi
    return LobeMode(
        bond=float(bond),
        stiffness=lam,
        mass=float(mass),
        gyroscopic=float(gyro),
        dissipation=float(2.0 * hess),
        fit_residual=resid,
    )


def dynamic_instability_bond(bracket=(0.40, 0.46), **kw) -> float:
    """Sigma beyond which the inviscid Ritz model is unstable (K M + Omega^2 G^2 < 0: the negative
    stiffness overcomes the gyroscopic stabilisation).  Between the bifurcation and this Sigma the
    axisymmetric drop is only secularly unstable: the lobes grow at a rate set by viscosity."""

    def margin(b):
        m = lobe_mode_dynamics(b, **kw)
        return m.stiffness * m.mass + 8.0 * b * m.gyroscopic**2

    return brentq(margin, *bracket, xtol=1e-8)


def lobe_growth_rate(
    bond: float, radius: float, density: float, surface_tension: float, kinematic_viscosity: float, **kw
) -> dict:
    """Dimensional growth of the two-lobed mode at ``bond`` (1/s): the viscous (secular) rate, the
    inviscid one (zero unless K < -g^2/M, dynamic instability) and the naive sqrt(-K/M) that
    ignores the Coriolis force."""
    mode = lobe_mode_dynamics(bond, **kw)
    t0 = math.sqrt(density * radius**3 / surface_tension)
    oh = density * kinematic_viscosity / math.sqrt(density * surface_tension * radius)
    naive = math.sqrt(-mode.stiffness / mode.mass) if mode.stiffness < 0 else 0.0
    return {
        "bond": bond,
        "growth_rate": mode.growth_rate(oh) / t0,
        "growth_rate_inviscid": max(0.0, mode.growth_rate(0.0)) / t0,
        "growth_rate_no_coriolis": naive / t0,
        "ohnesorge": oh,
        "time_unit": t0,
        "mode": mode,
    }


# --------------------------------------------------------------------------- planning the MPS study
def time_to_bond(bond: float, alpha: float, radius: float, density: float, surface_tension: float) -> dict:
    """Time for the article's drive to bring the drop to ``bond`` [s], alpha the angular
    acceleration of the sphere [rev/s^2] (Fig. 11: 8-10 rev/s^2 at a = 1 mm).  Two readings:
    ``omega_linear``: Omega(t) = 2 pi alpha t until Omega reaches the equilibrium Omega(Sigma);
    ``constant_torque``: L(t) = I_sphere 2 pi alpha t until L reaches I(Sigma) Omega(Sigma)
    (the drop flattens as it spins up and the same torque accelerates it less).  Both assume the
    spin-up (seconds) is slow next to the shape's settling (a^2/nu = 50 ms): quasi-static."""
    if not alpha > 0:
        raise SceneError("alpha", f"must be > 0 (rev/s^2), got {alpha}")
    om = angular_velocity(bond, radius, density, surface_tension)
    shape = equilibrium_shape(bond)
    return {
        "omega": om,
        "omega_linear": om / (2 * math.pi * alpha),
        "constant_torque": om * shape.inertia_ratio / (2 * math.pi * alpha),
    }


def drag_limited_spin_up(
    alpha: float,
    radius: float,
    density: float,
    surface_tension: float,
    air_viscosity: float,
    times,
    bonds_table=None,
) -> dict:
    """Quasi-static spin-up of the drop under the article's drive against the Stokes rotational
    drag of the air: d(I Omega)/dt = T - D Omega, T = I_sphere 2 pi alpha (the torque that gives
    the sphere alpha rev/s^2, Fig. 11), D = 8 pi eta_air a^3 (the drag of a sphere spinning in
    Stokes flow, the scene's ``air_drag: stokes``), I = I(Sigma(Omega)) the equilibrium's moment
    of inertia (the drop flattens as it spins; quasi-static because the spin-up takes seconds and
    the shape settles in a^2/nu = 50 ms).

    The terminal spin Omega_inf = T / D does not depend on I: the drop stops at
    Sigma_inf = rho Omega_inf^2 a^3 / (8 sigma); below the two-lobed bifurcation (0.3135) it
    never gets there.  Left out: the drag and the acoustic torque of the flattened shape, and the
    drag's growth beyond Stokes (Re = Omega a^2 / nu_air ~ 15 at Omega_inf).  ``times`` [s]:
    where Omega(t) is returned (integrated from rest); ``bonds_table``: the Sigma grid on which
    I(Sigma) is tabulated (default 0 .. min(Sigma_inf, 0.55) in 25 steps).
    Returns omega_terminal, bond_terminal, tau_sphere (= I_sphere / D), time_to_bifurcation (the
    time to reach the two-lobed bifurcation, inf when Sigma_inf is below it), times, omega, bond.
    Omega is tabulated up to Sigma 0.55 (the axisymmetric branch): past the bifurcation the
    returned Omega(t) is that branch's, which the drop leaves."""
    if not alpha > 0:
        raise SceneError("alpha", f"must be > 0 (rev/s^2), got {alpha}")
    if not air_viscosity > 0:
        raise SceneError("air_viscosity", f"must be > 0 (Pa s), got {air_viscosity}")
    i_sphere = SPHERE_INERTIA * density * radius**5
    torque = i_sphere * 2.0 * math.pi * alpha
    drag = 8.0 * math.pi * air_viscosity * radius**3
    om_inf = torque / drag
    bond_inf = bond_number(om_inf, radius, density, surface_tension)
    if bonds_table is None:
        bonds_table = np.linspace(0.0, min(bond_inf, 0.55), 26)
    ratio = np.array([equilibrium_shape(float(b)).inertia_ratio for b in bonds_table])
    om_table = np.array([angular_velocity(float(b), radius, density, surface_tension) for b in bonds_table])
    # L = I(Omega) Omega is monotone in Omega on the branch below its fold: integrate L, invert
    ang = i_sphere * ratio * om_table

    def omega_of(L):
        return float(np.interp(L, ang, om_table))

    t = np.asarray(times, float)

    def rhs(_, y):
        return [torque - drag * omega_of(y[0])]

    # one integration: to the last time asked for, and on to the bifurcation's L when the drive
    # passes it (its time from the event; 100 spin-down times is past any approach to it)
    bif = bifurcation_bond()
    reached = None
    if bond_inf > bif:
        l_bif = (
            i_sphere
            * equilibrium_shape(bif).inertia_ratio
            * angular_velocity(bif, radius, density, surface_tension)
        )

        def reached(_, y):
            return y[0] - l_bif

    t_end = float(t.max()) if reached is None else max(float(t.max()), 100.0 * i_sphere / drag)
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        [0.0],
        t_eval=t,
        events=reached,
        rtol=1e-10,
        atol=1e-20,
        max_step=i_sphere / drag / 50.0,
    )
    omega = np.array([omega_of(L) for L in sol.y[0]])
    t_bif = float(sol.t_events[0][0]) if reached is not None and len(sol.t_events[0]) else math.inf
    return {
        "omega_terminal": om_inf,
        "bond_terminal": bond_inf,
        "tau_sphere": i_sphere / drag,
        "time_to_bifurcation": t_bif,
        "times": t,
        "omega": omega,
        "bond": np.array([bond_number(o, radius, density, surface_tension) for o in omega]),
    }


def mps_time_step_limits(
    radius: float,
    spacing: float,
    density: float,
    surface_tension: float,
    kinematic_viscosity: float,
    speed: float,
) -> dict:
    """The MPS explicit limits (STUDY section 5): viscous 0.2 l0^2 / nu, capillary
    sqrt(rho l0^3 / (2 pi sigma)), advective 0.2 l0 / u_max."""
    out = {
        "viscous": 0.2 * spacing**2 / kinematic_viscosity,
        "capillary": math.sqrt(density * spacing**3 / (2 * math.pi * surface_tension)),
        "advective": 0.2 * spacing / speed if speed > 0 else math.inf,
    }
    out["limit"] = min(out.values())
    out["binding"] = min(("viscous", "capillary", "advective"), key=lambda k: out[k])
    return out


def theory_curve(bonds):
    """The equilibria at the given Sigma as a table (pandas DataFrame): bond, H, H_moments,
    inertia_ratio, spin_parameter, bond0 (the sphere's Sigma0 with the same L), omega_ratio."""
    import pandas as pd

    rows = []
    for b in bonds:
        sh = equilibrium_shape(float(b))
        b0 = sh.spin_parameter**2
        rows.append(
            {
                "bond": sh.bond,
                "H": sh.aspect_ratio,
                "H_moments": sh.aspect_ratio_moments,
                "inertia_ratio": sh.inertia_ratio,
                "spin_parameter": sh.spin_parameter,
                "bond0": b0,
                "omega_ratio": math.sqrt(sh.bond / b0) if b0 > 0 else 1.0,
            }
        )
    return pd.DataFrame(rows)


def spheroid_start(bond: float) -> dict:
    """An MPS start close to the equilibrium at ``bond``: the shell lattices realise
    drop.initial.deformation_l2 = eps as the spheroid (x, y, z) -> (x, y, z (1 + eps)) / sqrt(1 + eps)
    in x, y (fluid/lattice.py), whose I = I_sphere / (1 + eps).  eps = I_sphere / I_eq - 1 gives the
    equilibrium's moment of inertia, so spinning it at the equilibrium Omega gives exactly the
    equilibrium's L (the run then starts near its end state).  The spheroid's H = (1 + eps)^(-3/2)
    is then (I_eq / I_sphere)^(3/2), close to the equilibrium's second-moment H."""
    shape = equilibrium_shape(bond)
    eps = 1.0 / shape.inertia_ratio - 1.0
    return {
        "deformation_l2": eps,
        "omega": shape.omega,
        "H_spheroid": (1.0 + eps) ** -1.5,
        "H_moments": shape.aspect_ratio_moments,
    }


def viscous_settling_time(radius: float, kinematic_viscosity: float, reduction: float = 100.0) -> float:
    """Time for the l = 2 shape oscillation to decay by ``reduction`` at Lamb's rate 5 nu / a^2
    (weak viscosity, Oh << 1; at 20 cSt and a = 1 mm Oh = 0.09)."""
    return math.log(reduction) * radius**2 / (5.0 * kinematic_viscosity)


def study_table(
    bond0s,
    radius: float = 1.0e-3,
    density: float = 1260.0,
    surface_tension: float = 0.0634,
    kinematic_viscosity: float = 20.0e-6,
    spacing_fraction: float = 1.0 / 12.0,
    growth: bool = True,
) -> list[dict]:
    """Per initial Sigma0 of a sphere in solid-body rotation (drop.initial.spin = [0, 0, Omega0]):
    the settled equilibrium at the same L, the growth rate of the lobes if it is unstable to them,
    the rim speed and the MPS explicit time-step limits at l0 = a * spacing_fraction."""
    rows = []
    for b0 in bond0s:
        st = settled_state(b0)
        shape = st["shape"]
        om0 = angular_velocity(b0, radius, density, surface_tension)
        om = om0 * st["omega_ratio"]
        speed = max(om0 * radius, om * shape.equatorial_radius * radius)
        lim = mps_time_step_limits(
            radius, spacing_fraction * radius, density, surface_tension, kinematic_viscosity, speed
        )
        rate = math.nan
        if growth and not st["stable_to_lobes"]:
            rate = lobe_growth_rate(shape.bond, radius, density, surface_tension, kinematic_viscosity)[
                "growth_rate"
            ]
        rows.append(
            {
                "bond0": b0,
                "omega0": om0,
                "bond": shape.bond,
                "omega": om,
                "omega_ratio": st["omega_ratio"],
                "H": shape.aspect_ratio,
                "H_moments": shape.aspect_ratio_moments,
                "inertia_ratio": shape.inertia_ratio,
                "stable_to_lobes": st["stable_to_lobes"],
                "lobe_growth_rate": rate,
                "max_speed": speed,
                **{f"dt_{k}": v for k, v in lim.items()},
            }
        )
    return rows


def report(elements=(20, 40, 80, 160)) -> dict:
    """Every number of paper/rotating.md (a minute or two on one core)."""
    out = {"table": theory_curve([0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55])}
    out["bifurcation_fe"] = {(deg, n): bifurcation_bond(2, n, deg) for deg in (1, 2) for n in elements}
    sb = bifurcation_bond_shooting()
    out["bifurcation"] = sb
    out["bifurcation_shape"] = equilibrium_shape(sb)
    out["virial"] = chandrasekhar_virial_bond()
    out["m3"] = lobed_bifurcation(3, (0.2, -0.2))
    out["m4"] = lobed_bifurcation(4, (-0.7, -0.9))
    out["turning_point"] = branch_turning_point()
    out["touching_poles"] = touching_poles()
    out["dynamic_instability"] = dynamic_instability_bond()
    out["study"] = study_table([0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6])
    out["drive"] = {alpha: time_to_bond(sb, alpha, 1.0e-3, 1260.0, 0.0634) for alpha in (8.0, 10.0)}
    return out


def main() -> None:  # pragma: no cover - prints report()
    r = report()
    print(r["table"].to_string(float_format=lambda v: f"{v:.7f}"))
    for (deg, n), v in r["bifurcation_fe"].items():
        print(f"m = 2 bifurcation, P{deg} elements = {n:3d}: Sigma = {v:.11f}")
    sb, sh = r["bifurcation"], r["bifurcation_shape"]
    print(
        f"m = 2 bifurcation, Jacobi shooting: Sigma = {sb:.11f}, sqrt(Sigma) = {math.sqrt(sb):.6f}, "
        f"Sigma_eq = {sb * sh.equatorial_radius**3:.6f}, H = {sh.aspect_ratio:.5f}, "
        f"H_mom = {sh.aspect_ratio_moments:.5f}, I/Is = {sh.inertia_ratio:.5f}, "
        f"Sigma0 = {sh.spin_parameter**2:.5f}, "
        f"L/sqrt(8 rho sigma a^7) = {sh.angular_momentum / 8**0.5:.5f}"
    )
    print("Chandrasekhar virial (affine trial): Sigma, Sigma_equatorial =", r["virial"])
    for m in (3, 4):
        s = r[f"m{m}"]
        print(
            f"m = {m} bifurcation: Sigma = {s.bond:.7f}, P = {s.pole_curvature:.7f}, H = {s.aspect_ratio:.4f}"
        )
    tp, tc = r["turning_point"], r["touching_poles"]
    print(
        f"turning point: Sigma_max = {tp.bond:.7f} (P = {tp.pole_curvature:.5f}, "
        f"H = {tp.aspect_ratio:.4f}, ell = {tp.spin_parameter:.5f})"
    )
    print(f"poles touch: Sigma = {tc.bond:.6f} (P = {tc.pole_curvature:.5f}, ell = {tc.spin_parameter:.5f})")
    print(f"inviscid (Ritz) dynamic instability of the lobes: Sigma = {r['dynamic_instability']:.5f}")
    print("Sigma0  Omega0[rad/s]  Sigma   Omega[rad/s] H       H_mom   stable  growth[1/s]  dt_min[us]")
    for row in r["study"]:
        print(
            f"{row['bond0']:5.2f}  {row['omega0']:9.2f}  {row['bond']:7.4f}  {row['omega']:9.2f}  "
            f"{row['H']:7.4f} {row['H_moments']:7.4f}  {str(row['stable_to_lobes']):6s} "
            f"{row['lobe_growth_rate']:9.3f} {row['dt_limit'] * 1e6:8.2f} ({row['dt_binding']})"
        )
    for alpha, tt in r["drive"].items():
        print(
            f"alpha = {alpha} rev/s^2: Omega_b = {tt['omega']:.2f} rad/s after {tt['omega_linear']:.2f} s "
            f"(Omega = alpha t) or {tt['constant_torque']:.2f} s (constant torque)"
        )


if __name__ == "__main__":  # pragma: no cover
    main()
