"""The exact projection of the pressure step (fluid/projection.py, numerics.mps.projection_iterations)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from levdrop.fluid import operators as ops
from levdrop.fluid.diagnostics import drop_diagnostics
from levdrop.fluid.lattice import initial_particles
from levdrop.fluid.parameters import MPSParameters
from levdrop.fluid.projection import projected_pressure
from levdrop.fluid.step import MPSDrop
from levdrop.fluid.terms import pressure_gradients
from levdrop.scene import SceneError
from levdrop.validation.measures import fit_damped_oscillation
from levdrop.validation.viscous_mode import viscous_drop_mode

A, RHO, SIGMA, NU = 1.0e-3, 1260.0, 63.4e-3, 20e-6


def _drop(ratio, iterations=0, **kw):
    p = MPSParameters(
        density=RHO,
        surface_tension=SIGMA,
        kinematic_viscosity=NU,
        particle_spacing=A / ratio,
        surface_tension_scheme="semi_implicit",
        projection_iterations=iterations,
        **kw,
    )
    x, u = initial_particles((0, 0, 0), A, A / ratio, lattice="ring_shells", deformation_l2=0.05)
    return MPSDrop(p, x, u)


def test_the_residual_of_the_exact_projection_falls_with_the_iterations():
    """One step's pieces by hand (a/6, semi-implicit, after 10 steps of 0.2 ms): the PPE pressure P0
    leaves |s - D G P0| larger than |s| itself (L is not D G); FGMRES's residual is the smallest
    over a growing Krylov space, so it must not grow with the iterations, and at the held gauge
    the gradient is linear in P, so the residual FGMRES estimates must be the true one (to the
    round-off of a few hundred thousand pair terms against |s|: 1e-9 relative).  The last check
    is a measured regression guard: 8 iterations took the residual to 0.054 of the start
    (2026-12-18), so it must stay below 0.1."""
    drop = _drop(6)
    dt = 2e-4
    for _ in range(10):
        drop.step(dt)
    geo = drop.geometry()
    ustar, prad, areas = drop._provisional_velocity(dt, geo, None)
    pres, _, _ = drop._pressure(dt, geo, ustar, prad)
    system = drop._ppe_system
    areas = drop.surface_element_areas(geo.surface_points, geo.surface_index)[0]
    rows = np.flatnonzero(system.inner).astype(np.int64)
    source = system.source[system.inner]
    drop.pressure_gauge = float(pres.min())  # as the step holds it (MPSDrop.step)

    def residual(P):
        g = np.ascontiguousarray(pressure_gradients[drop.p.pressure_gradient](drop, geo, P, areas))
        nb = geo.neighbours
        dg = ops.divergence(drop.x, g, nb.ptr, nb.idx, geo.pair_weights, 3 / drop.d_lattice)[rows]
        return float(np.linalg.norm(source - dg))

    r0 = residual(pres)
    assert r0 > float(np.linalg.norm(source))
    last = r0
    for k in (1, 2, 4, 8):
        P, inner, estimate, start = projected_pressure(drop, geo, system, pres, areas, k)
        true = residual(P) / r0
        assert start == pytest.approx(r0 / np.linalg.norm(source), rel=1e-12)
        assert inner > 0
        assert true == pytest.approx(estimate, rel=1e-9, abs=1e-9)
        assert np.array_equal(P[geo.surface], pres[geo.surface])  # the Dirichlet rows stay
        assert true <= last * (1 + 1e-9)
        last = true
    assert last < 0.1


def _decay_error(ratio, dt, iterations, end=0.03):
    drop = _drop(ratio, iterations)
    t, h = [], []
    for _ in range(int(round(end / dt))):
        drop.step(dt)
        t.append(drop.t)
        h.append(drop_diagnostics(drop.x, drop.u, drop.p.mass, drop.p.particle_spacing, volume=1.0)["H"])
    a_eq = (3 * drop.n / (4 * math.pi)) ** (1 / 3) * drop.p.particle_spacing
    exact = viscous_drop_mode(2, a_eq, RHO, SIGMA, NU)
    fit = fit_damped_oscillation(np.array(t), np.array(h), exact["period"], exact["decay_time"])
    return fit["decay_time"] / exact["decay_time"] - 1.0


def test_the_exact_projection_removes_the_decay_errors_growth_with_the_step():
    """The approximate projection's left-over divergence is removed a step late; the lagged part
    of the pressure feeds the l = 2 mode at a rate ~ omega^2 dt (projection module docstring), so
    its decay time grows with the step: at a/12 the damping rate fell by 0.057 omega^2 dt
    between 20 and 200 us, which at a/6 between 0.1 and 0.2 ms is >= 3 points of decay-time
    error (measured 6.5: 19.7 -> 26.2 %).  With the projection converged (8 iterations: 5 % of
    the residual left, so ~5 % of the lag) the two steps must agree to the fit's scatter across
    steps, which was +-0.5 points between 25 and 200 us (9.6, 9.4, 8.7, 9.6 %): within 1.5."""
    approximate = [_decay_error(6, dt, 0) for dt in (1e-4, 2e-4)]
    exact = [_decay_error(6, dt, 8) for dt in (1e-4, 2e-4)]
    assert approximate[1] - approximate[0] > 0.03
    assert abs(exact[1] - exact[0]) < 0.015
    assert exact[1] < approximate[1]  # and the large step is the nearer to the exact mode


def test_a_projection_needs_a_gradient_linear_in_the_pressure():
    with pytest.raises(SceneError, match="numerics.mps.projection_iterations"):
        MPSParameters(RHO, SIGMA, NU, A / 6, pressure_gradient="standard", projection_iterations=2)
    assert MPSParameters(RHO, SIGMA, NU, A / 6).projection_iterations == 0


def test_the_memory_estimate_counts_the_projections_vectors():
    """The exact projection keeps 2 k + 1 vectors of the interior rows (its Krylov basis and the
    preconditioned directions): the work limits' memory estimate (``levdrop.limits``) adds
    8 (2 k + 1) bytes per particle, so a large k at a fine spacing is refused before it runs."""
    from pathlib import Path

    from levdrop import limits
    from levdrop.scene import load_scene

    scene = Path(__file__).resolve().parents[1] / "data" / "scenes" / "mps_l2_oscillation.yaml"
    plain = limits.estimate(load_scene(scene), "run")
    projected = limits.estimate(load_scene(scene, {"numerics.mps.projection_iterations": 4}), "run")
    assert projected.memory_bytes - plain.memory_bytes == pytest.approx(8.0 * 9 * plain.particles)
    assert dict(projected.memory_parts)["numerics.mps.projection_iterations"] > 0
