"""The static equilibrium of the levitated drop (levdrop.equilibrium) and its linear theory.

References: closed-form geometry (sphere, spheroid), the first-order curvature of r = a(1 + eps P_l),
the linear small-deformation theory (validation.shape_theory) with its O(eps^2) departure,
the rigid-sphere levitation height (validation.levitation.equilibrium_height) as sigma -> infinity,
the divergence-theorem identities behind the force equation, and the CLI's contract.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import legendre as npleg

from levdrop.equilibrium import (
    AxisymmetricShape,
    EquilibriumProblem,
    axisymmetric_curvature,
    solve_equilibrium,
)
from levdrop.geometry import fibonacci_sphere
from levdrop.scene import load_scene
from levdrop.validation.shape_theory import linear_aspect_ratios, linear_eps, linear_shape

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "data" / "scenes" / "article_a1p0.yaml"
A = 1.0e-3


def spheroid_series(b: float, c: float, degree: int = 40) -> np.ndarray:
    """Legendre coefficients c_l of r(theta)/a - 1 for the spheroid of semi-axes (b, b, c), a = 1e-3."""
    x, w = npleg.leggauss(200)
    r = 1.0 / np.sqrt((1 - x * x) / b**2 + x * x / c**2)
    P = np.array([npleg.legval(x, np.eye(degree + 1)[deg]) for deg in range(degree + 1)])
    return (2 * np.arange(degree + 1) + 1) / 2.0 * (P @ (w * (r / A - 1.0)))


# ------------------------------------------------------------------------------ geometry
def test_sphere_curvature_volume_and_moments():
    shape = AxisymmetricShape(A, np.zeros(1), (0.0, 0.0, 0.0))
    x = np.linspace(-0.999, 0.999, 11)
    assert np.allclose(shape.profile(x)["kappa"], 2.0 / A, rtol=1e-13)
    assert shape.volume() == pytest.approx(4.0 / 3.0 * math.pi * A**3, rel=1e-13)
    assert shape.centroid_offset() == pytest.approx(0.0, abs=1e-18)
    assert shape.aspect_ratio_moments() == pytest.approx(1.0, abs=1e-13)


def test_spheroid_against_closed_form():
    """An oblate spheroid H = b/c = 1.4 (r(theta) as a degree-40 Legendre series: its coefficients
    fall geometrically, ~(0.17)^l for this eccentricity, so truncation < 1e-12)."""
    b, c = 1.4 ** (1 / 3) * A, 1.4 ** (-2 / 3) * A
    shape = AxisymmetricShape(A, spheroid_series(b, c), (0.0, 0.0, 0.0))
    assert shape.volume() == pytest.approx(4 / 3 * math.pi * b * b * c, rel=1e-10)
    assert shape.aspect_ratio_moments() == pytest.approx(b / c, rel=1e-10)  # second moments b^2/5, c^2/5
    assert shape.extent()["H_extent"] == pytest.approx(b / c, rel=1e-6)  # sampled on 2001 angles
    # principal curvatures of the spheroid at the pole (b/c^2 ... ) and the equator
    x = np.array([1.0 - 1e-12, 0.0])
    k = shape.profile(x)["kappa"]
    assert k[0] == pytest.approx(2.0 * c / b**2, rel=1e-8)  # both radii at the pole b^2/c
    assert k[1] == pytest.approx(b / c**2 + 1.0 / b, rel=1e-8)  # meridian b/c^2, azimuthal 1/b


def test_curvature_first_order_in_eps():
    """kappa of r = a(1 + eps P_l) = 2/a + (l-1)(l+2) eps P_l / a + O(eps^2): error 4x smaller per halving."""
    x = np.linspace(-0.95, 0.95, 9)
    for deg in (2, 3, 4):
        errs = []
        for eps in (1e-2, 5e-3):
            c = np.zeros(deg + 1)
            c[deg] = eps
            k = AxisymmetricShape(A, c, (0, 0, 0)).profile(x)["kappa"]
            lin = 2 / A + (deg - 1) * (deg + 2) * eps * npleg.legval(x, np.eye(deg + 1)[deg]) / A
            errs.append(np.max(np.abs(k - lin)) * A)
        assert math.log2(errs[0] / errs[1]) == pytest.approx(2.0, abs=0.05)


def test_curvature_formula_is_symmetric_in_direction():
    """r(theta) and r(pi - theta) describe mirror images: same curvature at mirrored points."""
    r, rt, rtt = np.array([1.1]), np.array([0.2]), np.array([-0.3])
    theta = 0.7
    k1 = axisymmetric_curvature(r, rt, rtt, rt / math.tan(theta))
    k2 = axisymmetric_curvature(r, -rt, rtt, -rt / math.tan(math.pi - theta))
    assert k1 == pytest.approx(k2, rel=1e-14)


def test_equal_area_points_on_a_sphere_are_the_fibonacci_lattice():
    shape = AxisymmetricShape(A, np.zeros(3), (0.0, 0.0, -1e-3))
    pts = shape.equal_area_points(288)
    # the cumulative area is integrated by trapezoids on 4001 nodes: O(h^2) ~ 1e-7 relative
    assert np.allclose(pts.points, np.array([0, 0, -1e-3]) + A * fibonacci_sphere(288), atol=1e-9)
    assert np.allclose(pts.normals, fibonacci_sphere(288), atol=1e-6)


def test_divergence_identities_behind_the_force_equation():
    """oint kappa n_z dA = 0 and oint z n_z dA = V for any closed surface (the force equation is the
    n_z projection of the normal-stress balance); Gauss-Legendre 40 x 16 on a deformed shape."""
    c = np.array([0.0, 0.02, -0.15, -0.01, 0.02])
    shape = AxisymmetricShape(A, c, (0.0, 0.0, 0.0))
    quad, info = shape.quadrature(40, 16)
    nz, dA = quad.normals[:, 2], quad.areas
    kappa = info["kappa"]
    assert abs(np.sum(kappa * nz * dA)) * A < 1e-10  # (2/a) x 4 pi a^2 scale
    assert np.sum(quad.points[:, 2] * nz * dA) == pytest.approx(shape.volume(), rel=1e-10)


def test_linear_theory_formulas():
    p = np.array([5.0, -12.0, 30.0, 6.0, -1.0])
    eps = linear_eps(p, A, 0.0634)
    assert eps[0] == eps[1] == 0.0
    assert eps[2] == pytest.approx(-A * 30.0 / (0.0634 * 4))
    assert eps[4] == pytest.approx(A * 1.0 / (0.0634 * 18))
    H, Hx = linear_aspect_ratios(eps)
    assert H == pytest.approx(1 - 1.5 * eps[2])
    assert Hx == pytest.approx(1 - 1.5 * eps[2] + (3 / 8 - 1) * eps[4])


# ------------------------------------------------------------------------- the solver
@pytest.fixture(scope="module")
def scene():
    return load_scene(SCENE)


def _stiffer(scene, factor):
    m = replace(scene.drop.material, surface_tension=scene.drop.material.surface_tension * factor)
    return replace(scene, drop=replace(scene.drop, material=m))


@pytest.fixture(scope="module")
def article(scene):
    return solve_equilibrium(scene, with_f2=False)


def test_article_equilibrium_balances(article, scene):
    """At the solution: volume, centroid and the vertical force balance hold to the Newton tolerance
    (1e-8), the net acoustic force recomputed on the full 3D quadrature equals the weight, and the
    normal-stress residual left by the Galerkin truncation at L = 10 is below 1e-3 sigma/a
    (the series' coefficients fall ~10x per two degrees: measured c_10 ~ 1e-5)."""
    assert article.converged and article.residual < 1e-8
    assert article.shape.volume() == pytest.approx(4 / 3 * math.pi * A**3, rel=1e-7)
    assert article.force[2] / article.weight == pytest.approx(1.0, abs=1e-6)
    assert (
        abs(article.force[0]) + abs(article.force[1]) < 1e-3 * article.weight
    )  # C4v symmetry: no lateral force
    assert article.pointwise_residual < 1e-3
    # the drop hangs below the node (z < 0) and above where the rigid sphere would (issue 11)
    assert -1.5e-3 < article.z_eq < 0.0
    assert article.H > 1.0 and article.shape.coeffs[2] < 0  # oblate
    assert article.prad_azimuthal_spread < 0.02  # the box's m = 4 part is small (axisymmetry)


def test_small_deformation_limit_is_the_linear_theory(scene):
    """sigma x 8 and x 16: H - 1 -> the linear theory's -(3/2) eps_2, the departure O(eps^2)
    (departure ratio 4 per halving of eps: order 2 +- 0.15 allows the O(eps^3) rest, measured
    2.01 between x16 and x32), and z_eq -> the rigid-sphere height O(eps) (ratio 2 +- 0.2)."""
    lin = linear_shape(scene)
    dep, dz = [], []
    for f in (8.0, 16.0):
        r = solve_equilibrium(_stiffer(scene, f), with_f2=False)
        dep.append(abs((r.H - 1.0) - (lin.H - 1.0) / f))
        dz.append(abs(r.z_eq - lin.z_eq))
        assert (r.H - 1.0) == pytest.approx((lin.H - 1.0) / f, rel=0.1)  # eps_2 ~ 0.016 or 0.008
    assert math.log2(dep[0] / dep[1]) == pytest.approx(2.0, abs=0.15)
    assert math.log2(dz[0] / dz[1]) == pytest.approx(1.0, abs=0.2)


def test_fixed_height_at_z_eq_is_the_free_equilibrium(article, scene):
    """Holding the centroid at z_eq with the effective gravity F_z/(rho V) = g gives the same shape."""
    r = solve_equilibrium(
        scene,
        with_f2=False,
        fixed_height=article.z_eq,
        u0=np.concatenate([article.shape.coeffs, [article.z_eq / A, 0.0]]),
    )
    assert r.H == pytest.approx(article.H, abs=1e-6)


def test_no_equilibrium_without_surface_tension(scene):
    from levdrop.scene import SceneError

    s = replace(scene, effects=scene.effects - {"surface_tension"})
    with pytest.raises(SceneError, match="surface_tension"):
        EquilibriumProblem(s)


# ------------------------------------------------------------------------------- CLI
def test_cli_bad_input_is_one_line_exit_2(tmp_path):
    out = tmp_path / "eq.json"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "levdrop.cli",
            "equilibrium",
            str(SCENE),
            "--out",
            str(out),
            "--set",
            "effects=[levitation_field, gravity]",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "effects" in proc.stderr
    assert not out.exists()


def test_cli_writes_the_equilibrium(tmp_path):
    out = tmp_path / "eq.json"
    proc = subprocess.run(
        [sys.executable, "-m", "levdrop.cli", "equilibrium", str(SCENE), "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    for key in ("H", "z_eq", "force", "torque", "iterations", "residual", "stages", "shape"):
        assert key in data
    assert data["shape"]["meridian"]["rho"]
    # the reported force includes f2's Reynolds shear, which the normal-stress balance leaves out:
    # its vertical part is measured 8e-6 of the weight (tau_R ~ 1e-3 of P_rad); 1e-4 bounds it
    assert data["force_over_weight"] == pytest.approx(1.0, abs=1e-4)
