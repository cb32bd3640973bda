"""The semi-implicit surface tension (fluid/capillary.py, issue 16 goal 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import eval_legendre

from levdrop.fluid.capillary import (
    SurfaceOperator,
    legendre_super_step,
    surface_tension_schemes,
    viscous_stages,
)
from levdrop.fluid.diagnostics import drop_diagnostics
from levdrop.fluid.lattice import initial_particles
from levdrop.fluid.parameters import MPSParameters, stability_limits
from levdrop.fluid.step import MPSDrop

A = 1.0e-3


def _drop(ratio, scheme, eps=0.05):
    p = MPSParameters(
        density=1260.0,
        surface_tension=63.4e-3,
        kinematic_viscosity=20e-6,
        particle_spacing=A / ratio,
        surface_tension_scheme=scheme,
    )
    x, u = initial_particles((0, 0, 0), A, A / ratio, lattice="ring_shells", deformation_l2=eps)
    return MPSDrop(p, x, u)


def _capillary_limit(drop):
    l0 = drop.p.particle_spacing
    return math.sqrt(drop.p.density * l0**3 / (2 * math.pi * drop.p.surface_tension))


def test_schemes_are_registered_and_the_explicit_one_is_the_default():
    assert surface_tension_schemes.names == ("explicit", "semi_implicit")
    assert MPSParameters(1.0, 1.0, 1.0, 1.0).surface_tension_scheme == "explicit"


def test_surface_operator_is_the_laplace_beltrami_operator_on_a_sphere():
    """L (the kernel curvature's response to normal displacements) on the outer shell of the
    sphere: its Rayleigh quotient for h = P2(cos theta) must be the Laplace-Beltrami eigenvalue
    l (l + 1) / R^2 = 6 / R^2 of the shell (R = a - l0/2), within the kernel form's k^4
    shortfall 0.94 (l0/R)^2 ~ 2 % at a/8 (curvature module) plus 2 % for the ring lattice's
    irregular sampling; and L annihilates a uniform displacement (a translation of the heights)."""
    drop = _drop(8, "semi_implicit", eps=0.0)
    geo = drop.geometry()
    xs = drop.x[geo.surface_index]
    op = SurfaceOperator(xs, geo.normals, drop.p.particle_spacing, drop.p.curvature_radius_ratio)
    r = np.linalg.norm(xs, axis=1)
    radius = A - 0.5 * drop.p.particle_spacing
    h = 0.5 * (3 * (xs[:, 2] / r) ** 2 - 1)
    quotient = float(h @ op.apply(h) / (h @ h)) * radius**2 / 6.0
    assert quotient == pytest.approx(1.0, abs=0.04)
    assert np.abs(op.apply(np.ones(len(xs)))).max() < 1e-9 * np.abs(op.apply(h)).max()


def test_curvature_response_is_the_shape_derivative_of_the_mean_curvature_on_a_sphere():
    """J = L - |II|^2 (the semi-implicit increment's operator, ``SurfaceOperator.curvature_response``)
    on the outer shell of the a/8 sphere, against the shape derivative of the mean curvature on
    a sphere of radius R, (l - 1)(l + 2)/R^2 on an l-mode: |II|^2 = n . (L n) must be 2/R^2, J
    must annihilate the normal displacement of a translation (l = 1) and give 4/R^2 on P2
    (where L alone gives 6/R^2), and -2/R^2 on a uniform expansion.  Tolerance: L's own 4 %
    (the test above) of the 2/R^2 or 6/R^2 it subtracts or carries, i.e. 0.08 and 0.24 in units
    of 1/R^2 (measured 2.02, -0.009, 3.93)."""
    drop = _drop(8, "semi_implicit", eps=0.0)
    geo = drop.geometry()
    xs, n = drop.x[geo.surface_index], geo.normals
    op = SurfaceOperator(xs, n, drop.p.particle_spacing, drop.p.curvature_radius_ratio)
    radius = A - 0.5 * drop.p.particle_spacing
    cos = xs[:, 2] / np.linalg.norm(xs, axis=1)

    def quotient(h):
        return float(h @ op.curvature_response(h) / (h @ h)) * radius**2

    assert float(op.second_form.mean()) * radius**2 == pytest.approx(2.0, abs=0.08)
    for c in range(3):  # the normal part of a translation along each axis
        assert abs(quotient(np.ascontiguousarray(n[:, c]))) < 0.08
    assert quotient(cos) == pytest.approx(0.0, abs=0.08)
    assert quotient(0.5 * (3 * cos**2 - 1)) == pytest.approx(4.0, abs=0.24)
    assert quotient(np.ones(len(xs))) == pytest.approx(-2.0, abs=0.08)


def test_semi_implicit_is_stable_where_the_explicit_step_blows_up():
    """a/5 at 2.5x the capillary limit (measured: the explicit step blows up at ~3.6 ms,
    benchmarks/bench_stability_limit.py): the semi-implicit step must stay bounded for 8 ms and
    the drop keep oscillating (H swing > half the ~3 eps = 0.15 of the released mode)."""
    results = {}
    for scheme in ("explicit", "semi_implicit"):
        drop = _drop(5, scheme)
        dt = 2.5 * _capillary_limit(drop)
        hs, vmax = [], 0.0
        try:
            for _ in range(int(8e-3 / dt)):
                drop.step(dt)
                dg = drop_diagnostics(drop.x, drop.u, drop.p.mass, drop.p.particle_spacing, volume=1.0)
                hs.append(dg["H"])
                vmax = max(vmax, dg["max_speed_rel"])
                if vmax > 1.0:
                    break
        except FloatingPointError:
            vmax = math.inf
        results[scheme] = (vmax, max(hs) - min(hs) if hs else 0.0)
    assert results["explicit"][0] > 1.0  # the l = 2 mode's own speeds are ~0.03 m/s
    assert results["semi_implicit"][0] < 0.1
    assert results["semi_implicit"][1] > 0.075


def test_semi_implicit_agrees_with_explicit_at_a_small_step():
    """At 0.3x the capillary limit the implicit increment is O((omega dt)^2): for the l = 2 mode
    (omega dt ~ 0.03) the frequency moves by 0.21 (omega dt)^2 ~ 2e-4, a phase of ~4e-4 rad
    after 3 ms, i.e. |dH| ~ 4e-4 x 0.075 = 3e-5; allowed 1e-4 (short surface waves, which the
    increment changes more, are barely excited)."""
    hs = {}
    for scheme in ("explicit", "semi_implicit"):
        drop = _drop(5, scheme)
        dt = 0.3 * _capillary_limit(drop)
        h = []
        for _ in range(int(3e-3 / dt)):
            drop.step(dt)
            h.append(drop_diagnostics(drop.x, drop.u, drop.p.mass, drop.p.particle_spacing, volume=1.0)["H"])
        hs[scheme] = np.array(h)
    assert np.abs(hs["semi_implicit"] - hs["explicit"]).max() < 1e-4
    assert np.ptp(hs["explicit"]) > 0.05  # the mode moved: the comparison is not of two rests


def test_semi_implicit_limits_and_viscous_stages():
    """No capillary or viscous limit on the semi-implicit step (the viscous term is a
    Runge-Kutta-Legendre super-step whose s stages cover (s^2 + s)/2 Euler sub-steps of half
    its limit 0.2 l0^2 / nu); the explicit scheme keeps both."""
    semi, expl = _drop(12, "semi_implicit"), _drop(12, "explicit")
    lim_s, lim_e = stability_limits(semi.p, 0.01), stability_limits(expl.p, 0.01)
    assert math.isinf(lim_s["capillary"]) and math.isinf(lim_s["viscous"])
    assert math.isfinite(lim_e["capillary"]) and math.isfinite(lim_e["viscous"])
    assert lim_s["advective"] == lim_e["advective"]
    visc = 0.2 * semi.p.particle_spacing**2 / semi.p.kinematic_viscosity
    assert viscous_stages(semi, 0.5 * visc) == 1  # one Euler step of half the limit
    assert viscous_stages(semi, 1.5 * visc) == 2  # 3 half-limit sub-steps: (4 + 2)/2 = 3
    assert viscous_stages(semi, 2.0 * visc) == 3  # 4 sub-steps: 3 stages cover 6
    assert viscous_stages(semi, 2.0e-4) == 3  # a/12, 0.2 ms: 5.8 sub-steps (6 before)


@pytest.mark.parametrize("stages", [1, 2, 3, 5, 8])
def test_legendre_super_step_is_the_legendre_polynomial_and_bounded_on_its_interval(stages):
    """On a diagonal linear rate du/dt = lambda u the super-step multiplies each component by
    P_s(1 + w dt lambda), w = 2/(s^2 + s) (Meyer, Balsara & Aslam 2014): compared with scipy's
    Legendre polynomials to round-off (a three-term recurrence of s <= 8 terms of size <= 1,
    so 1e-12), bounded by 1 over the whole stable interval dt lambda in [-(s^2 + s), 0], and
    first order: 1 + z + O(z^2) for small z."""
    dt = 1.0e-4
    z = np.linspace(-(stages * stages + stages), 0.0, 401)
    lam = z / dt
    out = legendre_super_step(np.ones_like(z), dt, stages, lambda u: lam * u)
    expected = eval_legendre(stages, 1.0 + 2.0 * z / (stages * stages + stages))
    assert np.abs(out - expected).max() < 1e-12
    assert np.abs(out).max() <= 1.0 + 1e-12
    small = np.array([-1e-4])
    r = legendre_super_step(np.ones(1), dt, stages, lambda u: (small / dt) * u)
    assert abs(r[0] - (1.0 + small[0])) < 1e-7  # the z^2 term, < 1e-8 x its coefficient <= 1/2


def test_viscous_super_step_dissipates_noise_at_a_large_step():
    """The drop's own viscosity operator (central pair forces: its kinetic energy form is
    -sum of squares, dissipative) on a random velocity field, a/8 at dt = 16x its viscous
    limit (2.5 ms: 32 Euler sub-steps of half the limit), in the 8 stages ``viscous_stages``
    picks: over 20 repeated super-steps the kinetic energy falls every step (an unstable
    integration makes the shortest modes grow by |P_s| > 1 within a few steps: measured, with
    6 stages the energy grows 1e18-fold in 20 steps, with 4 3 500-fold in the first), and by
    more than half overall (the noise is short waves, damped at nu k^2 ~ 1e4 /s)."""
    drop = _drop(8, "semi_implicit", eps=0.0)
    geo = drop.geometry()
    rng = np.random.default_rng(7)
    drop.u = rng.standard_normal(drop.x.shape) * 1e-3
    visc = 0.2 * drop.p.particle_spacing**2 / drop.p.kinematic_viscosity
    dt = 16.0 * visc
    stages = viscous_stages(drop, dt)
    assert stages == 8  # (64 + 8)/2 = 36 >= 32 > (49 + 7)/2
    energy = [float((drop.u**2).sum())]
    for _ in range(20):
        drop.u = drop.u + dt * drop._super_stepped_viscous_acceleration(dt, geo, stages)
        energy.append(float((drop.u**2).sum()))
    assert all(b < a for a, b in zip(energy, energy[1:]))
    assert energy[-1] < 0.5 * energy[0]
