"""DPSM solver (acoustics/dpsm.py) against the closed-form box field and against itself.

References: ``analytic.closed_form_drive`` (the exact empty-box field of a drive, same
amplitude rule), the dense solve of the whole [walls + drop] system (for the Schur /
compressed re-solve), LAPACK's condition estimate, and a lossless resonance.
"""

import dataclasses
import math
import warnings

import numpy as np
import pytest

from levdrop.acoustics import dpsm
from levdrop.acoustics.dpsm import COND_LIMIT, DPSMResonanceWarning, DPSMSolver, solve_scene_drive
from levdrop.acoustics.field import AcousticField, mode_amplitude, mode_coefficient
from levdrop.geometry import sphere_surface
from levdrop.scene import Box, Drive, FaceDrive, SceneError, load_scene
from levdrop.validation.closed_form import closed_form_drive
from levdrop.validation.initial_stress import ARTICLE_WALL_OFFSET

SCENE = load_scene("data/scenes/article_a1p0.yaml")
DROP_POINT = np.array([[0.0, 0.0, -1.5e-3]])


def interior_grid(box, margin, n=(24, 24, 8)):
    """A few thousand points (4608) farther than ``margin`` from every wall."""
    h = box.half - margin
    axes = [np.linspace(-h[i], h[i], n[i]) for i in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


def rms_error_of_magnitude(a, b):
    """Relative RMS error of |p|: sqrt(mean((|a|-|b|)^2) / mean(|b|^2))."""
    return float(np.sqrt(np.mean((np.abs(a) - np.abs(b)) ** 2) / np.mean(np.abs(b) ** 2)))


@pytest.fixture(scope="module")
def f1_empty():
    return solve_scene_drive(SCENE, "f1", empty_box=True)


@pytest.fixture(scope="module")
def f2_empty():
    return solve_scene_drive(SCENE, "f2", empty_box=True)


# ------------------------------------------------------------- acceptance 1-2: empty box
def test_f1_matches_closed_form_in_the_interior(f1_empty):
    """Acceptance 1 at the scene's default numerics (wall spacing, offset, points per cell)."""
    P = interior_grid(SCENE.box, 2 * ARTICLE_WALL_OFFSET)  # the article's r_s: same region for every setting
    exact = closed_form_drive(SCENE.box, SCENE.medium, SCENE.drive("f1"))
    err = rms_error_of_magnitude(f1_empty.pressure(P), exact.pressure(P))
    assert err <= 0.01  # the acceptance bound (1 %); measured values in paper/dpsm.md


def test_f2_matches_closed_form_in_the_interior(f2_empty):
    """Acceptance 2: the rotating first-order mode (faces x-, y- at 90 degrees)."""
    P = interior_grid(SCENE.box, 2 * ARTICLE_WALL_OFFSET)  # the article's r_s: same region for every setting
    exact = closed_form_drive(SCENE.box, SCENE.medium, SCENE.drive("f2"))
    assert rms_error_of_magnitude(f2_empty.pressure(P), exact.pressure(P)) <= 0.02  # acceptance bound


def test_each_face_is_scaled_to_its_target_amplitude():
    """The drive rule of field.py: a face alone, in the empty box, has max |p| on its axis = target."""
    solver = dpsm.solver_for(SCENE.box, SCENE.medium, 1350.0, SCENE.numerics.dpsm)
    for fd in SCENE.drive("f2").faces:
        alone = Drive("alone", 1350.0, (fd,))
        fld = solver.solve(alone)
        # the scale is target e^{j phase} / coefficient on exactly this functional: equal to rounding
        coef = mode_coefficient(fld, SCENE.box, fd.face)
        assert abs(coef) == pytest.approx(fd.amplitude, rel=1e-12)
        assert mode_amplitude(fld, SCENE.box, fd.face) == pytest.approx(fd.amplitude, rel=1e-12)
        assert np.angle(coef) == pytest.approx(fd.phase, abs=1e-12)  # the MODE's phase (README)


def test_field_protocol_and_boundary_residual(f1_empty):
    fld = f1_empty
    assert isinstance(fld, AcousticField)
    assert fld.omega == pytest.approx(2 * math.pi * 18000.0)
    assert fld.k == SCENE.medium.wavenumber(18000.0)
    assert fld.pressure(DROP_POINT).shape == (1,)
    assert fld.velocity(DROP_POINT).shape == (1, 3)
    assert fld.velocity_gradient(DROP_POINT).shape == (1, 3, 3)
    assert set(fld.face_velocities) == {"z-"}
    assert len(fld.wall_sources) == len(fld.strengths) and len(fld.drop_sources) == 0
    # eq. 7 holds at the collocation rows to rounding amplified by the condition number
    # (~5e3): 1e-9 relative leaves three orders of margin over cond * eps ~ 1e-12.
    assert fld.residual <= 1e-9
    assert fld.condition_number < COND_LIMIT
    with pytest.raises(ValueError, match="on a source point"):
        fld.pressure(fld.wall_sources[:1])


# --------------------------------------------------- acceptance 3: loss factor independence
@pytest.mark.parametrize("name", ["f1", "f2"])
def test_field_near_the_drop_does_not_depend_on_the_loss_factor(name):
    """|p| and |u| at (0, 0, -1.5 mm) for loss_factor 3e-4, 1e-3, 3e-3, DPSM and closed form.

    Physics: with each face scaled to its target amplitude, the loss enters the normalised
    standing wave only through its quadrature part, i.e. at second order (eta k L)^2 < 1e-3
    in |p| and |u| (and as a node fill-in ~ eta k L * amplitude at a pressure node).  The
    claim is that the stated loss is irrelevant at the accuracy we claim (1 %): tolerance
    0.5 % of the mode amplitude (pressure P, velocity P / (rho0 c)), half that claim.
    Measured (paper/dpsm.md): f1 DPSM 0.12 % in |p|, 0.01 % in |u|; f2 0.5 % of P in |p|
    (the drop sits at the f2 pressure node, where the fill-in is physical: the closed form
    shows the same 0.5 %), 0.003 % in |u|.
    """
    drive = SCENE.drive(name)
    P = drive.faces[0].amplitude
    U = P / (SCENE.medium.density * SCENE.medium.sound_speed)
    results = {"dpsm": [], "exact": []}
    for loss in (3e-4, 1e-3, 3e-3):
        medium = dataclasses.replace(SCENE.medium, loss_factor=loss)
        if loss == SCENE.medium.loss_factor:
            solver = dpsm.solver_for(SCENE.box, medium, drive.frequency, SCENE.numerics.dpsm)
        else:
            solver = DPSMSolver(SCENE.box, medium, drive.frequency, SCENE.numerics.dpsm)
        for key, fld in (
            ("dpsm", solver.solve(drive)),
            ("exact", closed_form_drive(SCENE.box, medium, drive)),
        ):
            results[key].append(
                (abs(fld.pressure(DROP_POINT)[0]), np.linalg.norm(fld.velocity(DROP_POINT)[0]))
            )
    for key, rows in results.items():
        p, u = np.array(rows).T
        assert np.ptp(p) <= 0.006 * P, (key, p)  # 0.5 % of P, plus 0.1 % for the DPSM error itself
        assert np.ptp(u) <= 0.005 * U, (key, u)


# ----------------------------------------------------------- acceptance 4: drop coupling
@pytest.fixture(scope="module")
def coarse_f1_solver():
    """Coarse walls (6 mm, 1302 sources) keep the dense reference solve cheap; the
    compression error depends on the drop-to-wall geometry, not on the wall count."""
    num = dataclasses.replace(SCENE.numerics.dpsm, wall_source_spacing=6e-3, wall_source_offset=4.5e-3)
    return DPSMSolver(SCENE.box, SCENE.medium, 18000.0, num)


def _relative(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _compare(fld, ref, centre):
    near = sphere_surface(centre, 1.3 * SCENE.drop.radius, 60).points  # 0.3 mm off the drop
    far = interior_grid(SCENE.box, 8e-3, (5, 5, 3))
    return max(
        _relative(fld.strengths, ref.strengths),
        _relative(fld.drop_strengths, ref.drop_strengths),
        _relative(fld.pressure(near), ref.pressure(near)),
        _relative(fld.velocity(near), ref.velocity(near)),
        _relative(fld.velocity_gradient(near), ref.velocity_gradient(near)),
        _relative(fld.pressure(far), ref.pressure(far)),
        _relative(fld.velocity(far), ref.velocity(far)),
    )


def test_compressed_re_solve_matches_the_direct_dense_solve(coarse_f1_solver):
    """Acceptance 4: compressed Schur vs the full dense [walls + drop] solve; moved drops
    re-use the wall factorisation (counter) and, inside the expansion ball, the expansion."""
    solver = coarse_f1_solver
    drive = SCENE.drive("f1")
    n_drop = SCENE.numerics.dpsm.drop_surface_points
    r_d = SCENE.numerics.dpsm.drop_source_offset
    centre0 = np.asarray(SCENE.drop.centre)
    steps = [(np.zeros(3), 1), (np.array([0.3e-3, 0.0, 0.4e-3]), 1), (np.array([0.0, 0.0, 2.5e-3]), 2)]
    for shift, builds in steps:
        drop = sphere_surface(centre0 + shift, SCENE.drop.radius, n_drop)
        fld = solver.solve(drive, drop, r_d)
        assert fld.method == "compressed"
        ref = solver.solve(drive, drop, r_d, method="direct")
        # target 1e-6 (brief): measured ~1e-10 (paper/dpsm.md), so the compression is
        # invisible next to the ~1 % discretisation error.
        assert _compare(fld, ref, centre0 + shift) <= 1e-6
        assert fld.residual <= 1e-6  # eq. 7 re-evaluated with the exact kernel
        assert solver.wall_factorisations == 1  # the walls were never re-assembled or re-factorised
        assert solver.expansion_builds == builds  # a 2.5 mm move leaves the ball: one rebuild


@pytest.mark.parametrize("shift", [(0.0, 0.0, 0.0), (3e-4, 0.0, 4e-4)])
def test_local_expansion_is_the_sum_over_every_source_at_the_drop(coarse_f1_solver, shift):
    """The compressed solve's local field (the walls' part from P_L sources inside the ball,
    ``dpsm.LocalField``) against the sum over all wall and drop sources, at the points a
    coupled run evaluates: a denser surface than the collocation, slightly off it.  Measured
    ~5e-9 (paper/dpsm.md section 6); 1e-7 leaves a factor 20 for other drop positions in
    the ball and is still 1e5 below the ~1 % discretisation error of the field."""
    centre = np.asarray(SCENE.drop.centre) + np.asarray(shift)
    drop = sphere_surface(centre, SCENE.drop.radius, SCENE.numerics.dpsm.drop_surface_points)
    fld = coarse_f1_solver.solve(SCENE.drive("f1"), drop)
    points = sphere_surface(centre + [5e-5, 0.0, 1e-4], SCENE.drop.radius, 800).points
    assert fld.local is not None and fld.local.contains(points) and fld.local.contains(drop.points)
    local = (fld.pressure(points), fld.velocity(points), fld.velocity_gradient(points))
    # the fused passes the stresses use give the same numbers (one exponential per pair): only
    # the order of the sums differs, n_s eps ~ 1e-13 of the largest term; 1e-12 of the max
    fused = (*fld.pressure_and_velocity(points), fld.velocity_and_gradient(points)[1])
    assert max(_relative(a, b) for a, b in zip(fused, local)) <= 1e-12
    kept, fld.local = fld.local, None  # the same field as the sum over every source
    full = (fld.pressure(points), fld.velocity(points), fld.velocity_gradient(points))
    fld.local = kept
    assert max(_relative(a, b) for a, b in zip(local, full)) <= 1e-7
    # a point set that reaches outside the ball is summed over every source, unchanged
    far = np.vstack([points[:3], [[0.0, 0.0, 8e-3]]])
    assert not fld.local.contains(far)
    fld_p = fld.pressure(far)
    fld.local = None
    assert np.array_equal(fld_p, fld.pressure(far))
    fld.local = kept


def test_no_local_expansion_near_the_balls_dirichlet_eigenvalue():
    """A check sphere with k R beyond LOCAL_KR_LIMIT (here made so by its ratio; a large drop at a
    high frequency gets there) has no local expansion: the re-solve uses the wall rows, the
    field sums every source, and the compressed solve still matches the direct one."""
    num = dataclasses.replace(SCENE.numerics.dpsm, wall_source_spacing=6e-3, wall_source_offset=4.5e-3)
    solver = DPSMSolver(SCENE.box, SCENE.medium, 18000.0, num, dpsm.Compression(local_check_ratio=10.0))
    drop = sphere_surface(SCENE.drop.centre, SCENE.drop.radius, SCENE.numerics.dpsm.drop_surface_points)
    fld = solver.solve(SCENE.drive("f1"), drop)
    assert fld.method == "compressed" and fld.local is None
    assert abs(solver.k) * 10.0 * solver._expansion.ball_radius > dpsm.LOCAL_KR_LIMIT
    ref = solver.solve(SCENE.drive("f1"), drop, method="direct")
    assert _compare(fld, ref, SCENE.drop.centre) <= 1e-6  # the compression's target, as above


def test_exact_schur_matches_direct_to_rounding(coarse_f1_solver):
    solver = coarse_f1_solver
    drop = sphere_surface(SCENE.drop.centre, SCENE.drop.radius, SCENE.numerics.dpsm.drop_surface_points)
    sch = solver.solve(SCENE.drive("f1"), drop, method="schur")
    ref = solver.solve(SCENE.drive("f1"), drop, method="direct")
    # same linear system by block elimination: rounding times the condition numbers
    # (walls ~2e3, drop ~4, full ~8e3): 1e-10 leaves a factor > 100 over cond * eps.
    assert _compare(sch, ref, SCENE.drop.centre) <= 1e-10
    assert sch.residual <= 1e-10 and ref.residual <= 1e-10
    assert set(ref.condition_numbers) == {"walls", "full"} and set(sch.condition_numbers) == {"walls", "drop"}


def test_rigid_drop_has_zero_normal_velocity_and_scatters(coarse_f1_solver):
    solver = coarse_f1_solver
    drop = sphere_surface(SCENE.drop.centre, SCENE.drop.radius, SCENE.numerics.dpsm.drop_surface_points)
    fld = solver.solve(SCENE.drive("f1"), drop)
    empty = solver.solve(SCENE.drive("f1"))
    u_n = np.einsum("ia,ia->i", fld.velocity(drop.points), drop.normals)
    u_inc = np.einsum("ia,ia->i", empty.velocity(drop.points), drop.normals)
    # at its collocation points the drop is rigid to the compression accuracy (1e-6 above)
    assert np.max(np.abs(u_n)) <= 1e-6 * np.max(np.abs(u_inc))
    # the face velocities are those of the empty box (field.py: the drop does not change the drive)
    assert fld.face_velocities == empty.face_velocities
    # Far from the drop the field changes only through the cavity: the rigid sphere shifts
    # the near-resonant mode by ~ 3 V_drop / V_box ~ 3e-5 (Rayleigh perturbation), which at
    # |detuning + j loss| ~ 1.5e-3 from resonance changes its amplitude by <~ 2 % (measured
    # 0.4 %).  The local scattered field itself decays as (a/r)^3 < 1e-4 there.
    far = np.array([[0.0, 40e-3, -4.7e-3], [30e-3, -30e-3, 4.7e-3]])
    assert np.max(np.abs(fld.pressure(far) - empty.pressure(far))) <= 0.02 * 3600.0


def test_drop_too_close_to_a_wall_falls_back_to_exact_schur(coarse_f1_solver):
    solver = coarse_f1_solver
    z = -SCENE.box.half[2] + 1.6e-3  # 0.6 mm above the bottom plate
    drop = sphere_surface((0.0, 0.0, z), SCENE.drop.radius, 100)
    fld = solver.solve(SCENE.drive("f1"), drop, SCENE.numerics.dpsm.drop_source_offset)
    assert fld.method == "schur"
    ref = solver.solve(SCENE.drive("f1"), drop, SCENE.numerics.dpsm.drop_source_offset, method="direct")
    assert _relative(fld.strengths, ref.strengths) <= 1e-10  # exact algebra, as above


def test_solve_scene_drive_uses_the_scene_drop_and_caches_the_solver():
    fld = solve_scene_drive(SCENE, "f2")
    assert len(fld.drop_sources) == SCENE.numerics.dpsm.drop_surface_points == 288
    r = np.linalg.norm(fld.drop_sources - np.asarray(SCENE.drop.centre), axis=1)
    assert np.allclose(r, SCENE.drop.radius - SCENE.numerics.dpsm.drop_source_offset, rtol=1e-12)
    solver = dpsm.solver_for(SCENE.box, SCENE.medium, 1350.0, SCENE.numerics.dpsm)
    assert solver.wall_factorisations == 1  # shared with the empty-box fixtures above
    with pytest.raises(ValueError, match="either drop or empty_box"):
        solve_scene_drive(SCENE, "f2", drop=sphere_surface((0, 0, 0), 1e-3, 20), empty_box=True)


# -------------------------------------------------------- acceptance 5: resonance, conditioning
def test_lossless_drive_exactly_on_resonance_is_finite_and_flagged():
    """The lossless 3rd z-mode (18 021.2 Hz): the exact response is unbounded, but DPSM's own
    boundary error damps the mode, so the matrix stays well conditioned (measured ~1e4) and
    the field is finite.  It is then set by numerics, not physics: the solve must flag it."""
    box = SCENE.box
    medium = dataclasses.replace(SCENE.medium, loss_factor=0.0)
    f_res = 3 * medium.sound_speed / (2 * box.size[2])
    num = dataclasses.replace(SCENE.numerics.dpsm, wall_source_spacing=6e-3, wall_source_offset=4.5e-3)
    solver = DPSMSolver(box, medium, f_res, num)
    drive = Drive("f1", f_res, (FaceDrive("z-", 3600.0),))
    with pytest.warns(DPSMResonanceWarning, match="medium.loss_factor"):
        fld = solver.solve(drive)
    assert fld.warnings and "cavity mode 3 along z" in fld.warnings[0]
    assert solver.condition_number < COND_LIMIT
    p = fld.pressure(interior_grid(box, 9e-3, (6, 6, 4)))
    assert np.all(np.isfinite(p)) and np.max(np.abs(p)) <= 1.01 * 3600.0  # scaled, not blown up
    # the same drive with the stated loss is not flagged
    with warnings.catch_warnings():
        warnings.simplefilter("error", DPSMResonanceWarning)
        lossy = DPSMSolver(box, SCENE.medium, f_res, num).solve(drive)
    assert lossy.warnings == []


def test_ill_conditioned_walls_raise_a_clear_error():
    """Sources far behind a fine lattice make M numerically singular: a SceneError naming
    the offset (never a silently garbage field)."""
    box = Box((0.01, 0.01, 0.01))
    # offset 12x the spacing: condition ~1e18 (measured), far beyond COND_LIMIT ~4.5e12
    num = dataclasses.replace(SCENE.numerics.dpsm, wall_source_spacing=1e-3, wall_source_offset=12e-3)
    solver = DPSMSolver(box, SCENE.medium, 18000.0, num)
    assert solver.condition_number > COND_LIMIT
    with pytest.raises(SceneError, match=r"^numerics\.dpsm\.wall_source_offset: .*condition estimate"):
        solver.solve(Drive("f1", 18000.0, (FaceDrive("z-", 3600.0),)))


def test_lossless_singular_message_names_the_loss_factor():
    lossless = dataclasses.replace(SCENE.medium, loss_factor=0.0)
    err = dpsm._ill_conditioned("wall system", 1e15, SCENE.box, lossless, 18021.2, SCENE.numerics.dpsm)
    assert err.key == "medium.loss_factor" and "(0, 0, 3)" in str(err) and "loss_factor > 0" in str(err)


def test_bad_calls_are_refused(coarse_f1_solver):
    with pytest.raises(ValueError, match="is at 1350 Hz but this solver at 18000 Hz"):
        coarse_f1_solver.solve(SCENE.drive("f2"))
    with pytest.raises(ValueError, match="method must be one of"):
        coarse_f1_solver.solve(SCENE.drive("f1"), method="lu")
    with pytest.raises(ValueError, match="points_per_cell"):
        DPSMSolver(SCENE.box, SCENE.medium, 18000.0, SCENE.numerics.dpsm, points_per_cell=0)


# ------------------------------------------------------------------------------ heavier
def test_compressed_matches_direct_at_default_resolution():
    """Acceptance 4 at the article's source counts (3888 wall + 288 drop sources)."""
    drop = sphere_surface(SCENE.drop.centre, SCENE.drop.radius, SCENE.numerics.dpsm.drop_surface_points)
    for name in ("f1", "f2"):
        solver = dpsm.solver_for(SCENE.box, SCENE.medium, SCENE.drive(name).frequency, SCENE.numerics.dpsm)
        fld = solver.solve(SCENE.drive(name), drop)
        ref = solver.solve(SCENE.drive(name), drop, method="direct")
        assert _compare(fld, ref, SCENE.drop.centre) <= 1e-6  # target, as above
