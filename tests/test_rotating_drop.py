"""The rotating-drop reference (validation/rotating_drop.py) against analytic limits, a second
solver, conservation laws and the literature's number (paper/rotating.md)."""

import math

import numpy as np
import pytest

from levdrop.scene import SceneError
from levdrop.validation import rotating_drop as rd

# The shape ODE is integrated at rtol 1e-12, the volume closed by Brent to 1e-14: shape numbers
# carry errors ~1e-12 (a few times the tolerance through the root-find and the quadratures).
SHAPE_TOL = 1e-10


def test_sphere_at_zero_bond():
    sh = rd.equilibrium_shape(0.0)
    assert sh.pole_curvature == pytest.approx(2.0, abs=SHAPE_TOL)
    assert sh.equatorial_radius == pytest.approx(1.0, abs=SHAPE_TOL)
    assert sh.pole_height == pytest.approx(1.0, abs=SHAPE_TOL)
    assert sh.arc_length == pytest.approx(0.5 * math.pi, abs=SHAPE_TOL)
    assert sh.area == pytest.approx(rd.SPHERE_AREA, rel=SHAPE_TOL)
    assert sh.inertia == pytest.approx(rd.SPHERE_INERTIA, rel=SHAPE_TOL)
    assert sh.mean_x2 == pytest.approx(0.2, abs=SHAPE_TOL) and sh.mean_z2 == pytest.approx(0.2, abs=SHAPE_TOL)
    assert sh.aspect_ratio == pytest.approx(1.0, abs=SHAPE_TOL)
    assert sh.aspect_ratio_moments == pytest.approx(1.0, abs=SHAPE_TOL)
    th = np.linspace(0, math.pi, 37)
    assert np.max(np.abs(sh.polar_radius(th) - 1.0)) < SHAPE_TOL
    assert sh.energy_fixed_angular_momentum == pytest.approx(4 * math.pi, rel=SHAPE_TOL)


@pytest.mark.parametrize("bond", [0.1, 0.3, 0.5])
def test_bvp_agrees_with_shooting_and_keeps_the_volume(bond):
    a, b = rd.equilibrium_shape(bond), rd.equilibrium_shape_bvp(bond)
    # solve_bvp at tol 1e-9 (relative collocation residual) with bc_tol 1e-12: solution error
    # ~ tol x the problem's condition number (O(10) here): 1e-8 bounds it
    for name in ("pole_curvature", "arc_length", "equatorial_radius", "pole_height", "inertia", "mean_z2"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), abs=1e-8), name
    assert b.aspect_ratio == pytest.approx(a.aspect_ratio, abs=1e-8)
    # volume of the BVP's meridian recomputed independently: V = int pi s^2 (-dz) on the returned
    # (s, z), composite Simpson on 4001 points (error ~ h^4 f'''' / 180 < 1e-12)
    from scipy.integrate import simpson

    xi = np.linspace(0.0, b.arc_length, 4001)
    s, z, psi = b.profile(xi)
    vol = 2.0 * simpson(np.pi * s * s * np.sin(psi), x=xi)
    assert vol == pytest.approx(rd.SPHERE_VOLUME, rel=1e-8)
    assert b.volume == pytest.approx(rd.SPHERE_VOLUME, rel=1e-10)


def test_equatorial_force_balance():
    """Vertical force on the upper half: surface tension 2 pi s_eq sigma pulls down, the pressure
    on the equatorial disc pushes up: 2 = s_eq P + 2 Sigma s_eq^3 exactly (paper/rotating.md);
    independent of the volume closure and of the ODE's curvature terms."""
    for bond in (0.05, 0.2, 0.4, 0.55):
        sh = rd.equilibrium_shape(bond)
        r = sh.equatorial_radius
        assert r * sh.pole_curvature + 2 * bond * r**3 == pytest.approx(2.0, abs=SHAPE_TOL)


def test_young_laplace_residual_by_finite_differences():
    """The returned meridian (s, z) differentiated numerically, without psi: k1 from the plane
    curve's curvature, k2 = n_s / s; sigma kappa - p0 - rho Omega^2 s^2 / 2 must vanish up to
    the central-difference truncation O(h^2), shown by halving h."""
    bond = 0.4
    sh = rd.equilibrium_shape(bond)
    xi = np.linspace(0.2, sh.arc_length - 0.05, 50)

    def residual(h):
        s0, z0, _ = sh.profile(xi)
        sp, zp, _ = sh.profile(xi + h)
        sm, zm, _ = sh.profile(xi - h)
        ds, dz = (sp - sm) / (2 * h), (zp - zm) / (2 * h)
        d2s, d2z = (sp - 2 * s0 + sm) / h**2, (zp - 2 * z0 + zm) / h**2
        speed = np.hypot(ds, dz)
        k1 = (ds * d2z - dz * d2s) / speed**3 * -1.0  # meridian runs clockwise in the (s, z) plane
        k2 = -dz / speed / s0
        return k1 + k2 - sh.pole_curvature - 4 * bond * s0**2

    r2, r1 = residual(2e-3), residual(1e-3)
    # pure truncation c h^2 + O(h^4): halving h divides the residual by 4 ...
    assert np.max(np.abs(r2)) / np.max(np.abs(r1)) == pytest.approx(4.0, rel=0.01)
    # ... and what Richardson extrapolation (4 r(h/2) - r(h)) / 3 leaves is the meridian's own
    # error: the DOP853 interpolant's curvature, position error ~1e-11 over steps ~0.05, i.e.
    # ~1e-11 / 0.05^2 x a few < 1e-8 (measured 4.5e-9, the same at every h: no truncation left)
    e1 = np.max(np.abs(4 * r1 - r2) / 3)
    assert e1 < 1e-8


def test_linear_limit_and_its_order():
    """H - 1 = Sigma + O(Sigma^2) for both H's; the departure's measured order is 2, and against
    the second-order theory (H = 1 + S + S^2, H_mom = 1 + S + 13 S^2 / 14) it is 3."""
    bonds = np.array([0.0025, 0.005, 0.01, 0.02])
    shapes = [rd.equilibrium_shape(b) for b in bonds]
    th = np.linspace(0, math.pi, 91)
    cases = (
        (lambda s: s.aspect_ratio, lambda b: 1 + b, rd.second_order_aspect_ratio),
        (lambda s: s.aspect_ratio_moments, lambda b: 1 + b, rd.second_order_aspect_ratio_moments),
        (lambda s: s.inertia_ratio, rd.linear_inertia_ratio, rd.second_order_inertia_ratio),
        (lambda s: s.pole_curvature, rd.linear_pole_curvature, rd.second_order_pole_curvature),
    )
    for getter, first, second in cases:
        num = np.array([getter(s) for s in shapes])
        d1 = np.abs(num - np.array([first(b) for b in bonds]))
        d2 = np.abs(num - np.array([second(b) for b in bonds]))
        slope1 = np.polyfit(np.log(bonds), np.log(d1), 1)[0]
        slope2 = np.polyfit(np.log(bonds), np.log(d2), 1)[0]
        # next terms relative c3 S / c2 ~ 1.2 x 0.02: the fitted slopes sit within 0.05 of 2 and 3
        assert slope1 == pytest.approx(2.0, abs=0.05)
        assert slope2 == pytest.approx(3.0, abs=0.05)
    for b in bonds:  # the linear shape is the literal eps = -2 Sigma / 3 of the brief
        assert rd.linear_aspect_ratio(b) == 1.0 + b
    r_lin = np.array(
        [
            np.max(np.abs(s.polar_radius(th) - rd.linear_polar_radius(th, b)))
            for s, b in zip(shapes, bonds, strict=True)
        ]
    )
    assert np.polyfit(np.log(bonds), np.log(r_lin), 1)[0] == pytest.approx(2.0, abs=0.05)


def test_energy_is_stationary_along_the_branch():
    """dE_L/dL = Omega along the equilibria (E_L = sigma A + L^2 / 2I): a check of A, I and Omega
    together; centred differences in Sigma, error O(h^2) ~ 1e-6 at h = 1e-3."""
    for b in (0.1, 0.3):
        lo, hi = rd.equilibrium_shape(b - 1e-3), rd.equilibrium_shape(b + 1e-3)
        slope = (hi.energy_fixed_angular_momentum - lo.energy_fixed_angular_momentum) / (
            hi.angular_momentum - lo.angular_momentum
        )
        assert slope == pytest.approx(rd.equilibrium_shape(b).omega, rel=1e-5)


def test_second_variation_on_the_sphere_and_the_translation_identity():
    sphere = rd.equilibrium_shape(0.0)
    errs = []
    for n in (10, 20):
        w, _, _ = rd.second_variation(sphere, 2, n, 2, count=2)
        errs.append(np.abs(w - [4.0, 18.0]))  # sigma (l - 1)(l + 2) / a^2, l = 2, 4
    assert errs[1][0] < 1e-6
    assert errs[0][0] / errs[1][0] == pytest.approx(16.0, rel=0.1)  # P2 elements: O(h^4)
    w3, _, _ = rd.second_variation(sphere, 3, 20, 2, count=1)
    assert w3[0] == pytest.approx(10.0, abs=1e-5)  # l = 3
    w0, _, _ = rd.second_variation(sphere, 0, 20, 2, count=1)
    assert w0[0] == pytest.approx(4.0, abs=1e-5)  # volume-preserving m = 0: l = 2
    # a sideways translation zeta = n_x (m = 1, f = sin psi) leaves A and V unchanged and lowers the
    # centrifugal potential by rho Omega^2 V d^2 / 2: int zeta J zeta dA = -8 Sigma V exactly, i.e.
    # a(f, f) = -4 Sigma V / pi on the half meridian, for every equilibrium
    for b in (0.15, 0.45):
        sh = rd.equilibrium_shape(b)

        def dfun(x, sh=sh, b=b):
            s, _, psi = sh.profile(x)
            return np.cos(psi) * (sh.pole_curvature + 4 * b * s * s - np.sin(psi) / s)

        a, _ = rd.quadratic_form(sh, lambda x, sh=sh: np.sin(sh.profile(x)[2]), dfun, 1)
        assert a == pytest.approx(-4 * b * sh.volume / math.pi, rel=1e-9)


def test_two_lobed_bifurcation():
    """Two methods: the shooting of the Jacobi ODE to f'(equator) = 0 gives the neutral Sigma;
    there the P2 finite-element eigenvalue of the second variation must vanish up to its own
    discretisation error, which falls as h^4 (ratio 16 per halving) -- the two methods agree."""
    shoot = rd.bifurcation_bond_shooting()
    assert shoot == pytest.approx(0.3135198505, abs=2e-9)  # the value of paper/rotating.md
    sh = rd.equilibrium_shape(shoot)
    lam = [rd.second_variation(sh, 2, n, 2, count=1)[0][0] for n in (10, 20, 40)]
    assert abs(lam[2]) < 1e-6
    assert lam[0] / lam[1] == pytest.approx(16.0, rel=0.1) and lam[1] / lam[2] == pytest.approx(16.0, rel=0.1)
    # Chandrasekhar (1965)'s 0.4587: his virial method (a linear Lagrangian displacement, here the
    # affine trial's Rayleigh quotient) with Sigma on the EQUATORIAL radius; 4 digits printed, so
    # +-5e-5.  Rayleigh-Ritz: the trial's neutral point lies beyond the exact one.
    virial, virial_eq = rd.chandrasekhar_virial_bond()
    assert virial_eq == pytest.approx(rd.CHANDRASEKHAR_VIRIAL_BOND, abs=5e-5)
    assert virial > shoot
    # a sphere spun at Sigma0 settles at fixed L; the bifurcation's Sigma0 = 0.5185 lies between
    assert rd.settled_state(0.49)["stable_to_lobes"] and not rd.settled_state(0.55)["stable_to_lobes"]


def test_fixed_angular_momentum_branch_conserves_L():
    """A sphere spun at Omega0 settles where I Omega = I_sphere Omega0."""
    for b0 in (0.5, 0.9):
        st = rd.settled_state(b0)
        sh = st["shape"]
        assert sh.inertia * sh.omega == pytest.approx(rd.SPHERE_INERTIA * math.sqrt(8 * b0), rel=1e-12)
        assert st["omega_ratio"] == pytest.approx(math.sqrt(sh.bond / b0), rel=1e-14)
        assert st["bond"] < b0 and st["omega_ratio"] < 1.0  # it flattens, I grows, Omega falls
    omega0 = 400.0
    out = rd.settled_spin(omega0, 1e-3, 1260.0, 0.0634)
    assert out["shape"].inertia_ratio * out["omega"] == pytest.approx(omega0, rel=1e-12)
    with pytest.raises(SceneError, match="bond0"):
        rd.settled_state(-0.1)


def test_lobe_mode_model_on_the_sphere():
    """The Ritz model's sphere limits: Lamb's l = 2 frequency omega^2 = 8 sigma / (rho a^3), Lamb's
    viscous damping 5 nu / a^2 and the Coriolis splitting of the m = +-2 pair by +-Omega in the
    rotating frame (Ledoux's C = 1/l for a potential mode)."""
    m = rd.lobe_mode_dynamics(0.0, lmax=6, elements=40)
    assert m.stiffness / m.mass == pytest.approx(8.0, rel=1e-6)  # FE error of lambda, O(h^4)
    assert m.dissipation / (2 * m.mass) == pytest.approx(5.0, rel=1e-6)
    assert m.gyroscopic / m.mass == pytest.approx(-1.0, rel=1e-6)
    assert m.fit_residual < 1e-5
    roots = m.roots(0.1)
    assert np.allclose(roots.real, -0.5)  # damping 5 Oh
    small = rd.lobe_mode_dynamics(0.01, lmax=6, elements=40)
    om = math.sqrt(8 * 0.01)
    freqs = np.sort(np.abs(small.roots(0.0).imag))
    # rotating-frame frequencies w -+ Omega |G|/M: the pair splits by 2 Omega (C = 1/2) up to the
    # O(Sigma^2) change of G/M with the shape (-0.99964 at Sigma = 0.2)
    assert (freqs[2] - freqs[0]) / (2 * om) == pytest.approx(1.0, abs=1e-4)


def test_time_to_reach_the_bifurcation_and_time_step_limits():
    sb = 0.31352
    tt = rd.time_to_bond(sb, 8.0, 1.0e-3, 1260.0, 0.0634)
    assert tt["omega"] == pytest.approx(math.sqrt(8 * 0.0634 * sb / (1260.0 * 1e-9)), rel=1e-12)
    assert tt["omega_linear"] == pytest.approx(tt["omega"] / (2 * math.pi * 8.0), rel=1e-12)
    assert tt["constant_torque"] > tt["omega_linear"]
    lim = rd.mps_time_step_limits(1e-3, 1e-3 / 12, 1260.0, 0.0634, 20e-6, 0.5)
    assert lim["viscous"] == pytest.approx(0.2 * (1e-3 / 12) ** 2 / 20e-6)  # STUDY section 5
    assert lim["capillary"] == pytest.approx(4.28e-5, rel=1e-2)
    with pytest.raises(SceneError, match="alpha"):
        rd.time_to_bond(sb, 0.0, 1e-3, 1260.0, 0.0634)
    with pytest.raises(SceneError, match="bond"):
        rd.equilibrium_shape(0.6)


AIR_VISCOSITY = 1.29 * 15.1e-6  # Pa s: the article scene's air (rho nu), the Stokes drag's eta0


def test_spin_up_against_the_air_drag_stops_below_the_bifurcation():
    """The drag-limited spin-up (the article's drive against Stokes rotational drag).
    Terminal spin T / D exactly (torque I_s 2 pi alpha, drag 8 pi eta a^3); a weak drive (the
    drop stays a sphere, I = I_s) follows the closed form Omega_inf (1 - exp(-t / tau)) to the
    interpolation's error (I tabulated, 1e-6); a strong one flattens the drop, whose larger I
    makes it spin up more slowly than that (same T and D); the article's 8-10 rev/s^2 end at
    Sigma_inf = 0.12-0.18, below the bifurcation (time inf), and a drive that passes it
    reaches it in a time between the sphere's (I_s, a lower bound) and infinity."""
    a, rho, sigma = 1.0e-3, 1260.0, 0.0634
    i_s = rd.SPHERE_INERTIA * rho * a**5
    drag = 8 * math.pi * AIR_VISCOSITY * a**3
    t = np.linspace(0.0, 15.0, 16)
    weak = rd.drag_limited_spin_up(0.05, a, rho, sigma, AIR_VISCOSITY, t)
    assert weak["omega_terminal"] == pytest.approx(i_s * 2 * math.pi * 0.05 / drag, rel=1e-12)
    assert weak["tau_sphere"] == pytest.approx(i_s / drag, rel=1e-12)
    exact = weak["omega_terminal"] * (1 - np.exp(-t / weak["tau_sphere"]))
    assert np.max(np.abs(weak["omega"] - exact)) < 1e-6 * weak["omega_terminal"]
    for alpha, lo, hi in ((8.0, 0.11, 0.12), (10.0, 0.18, 0.19)):
        r = rd.drag_limited_spin_up(alpha, a, rho, sigma, AIR_VISCOSITY, t)
        assert lo < r["bond_terminal"] < hi and r["time_to_bifurcation"] == math.inf
        sphere = r["omega_terminal"] * (1 - np.exp(-t / r["tau_sphere"]))
        assert np.all(r["omega"][1:] < sphere[1:]) and np.all(np.diff(r["omega"]) > 0)
    fast = rd.drag_limited_spin_up(20.0, a, rho, sigma, AIR_VISCOSITY, t)
    om_b = rd.angular_velocity(rd.bifurcation_bond(), a, rho, sigma)
    t_sphere = -fast["tau_sphere"] * math.log(1 - om_b / fast["omega_terminal"])
    assert t_sphere < fast["time_to_bifurcation"] < math.inf
    with pytest.raises(SceneError, match="air_viscosity"):
        rd.drag_limited_spin_up(8.0, a, rho, sigma, 0.0, t)


def test_figure_renders(tmp_path):
    from levdrop.figures.rotating import aspect_ratio_figure
    from levdrop.io import save_figure

    curve = rd.theory_curve([0.0, 0.2, 0.4])
    fig = aspect_ratio_figure(curve, bifurcation=0.3135, mps_points=[(0.2, 1.24, 0.01)])
    save_figure(fig, tmp_path / "h.png")
    assert (tmp_path / "h.png").stat().st_size > 1000
