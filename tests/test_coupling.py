"""The coupled DPSM-MPS run (levdrop.coupling): provider, refusal, a short coupled run.

References: the DPSM field with the scene's own Fibonacci collocation (the same
physical problem solved on a different collocation subset), the rigid-sphere
partial-wave series, the boundary-layer (Busse-Wang, energy-route) torque, and
conservation laws of the MPS run (momentum: centroid acceleration = net force / mass;
angular momentum: dL/dt = applied shear torque).
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from levdrop.acoustics.drop import drop_solve_calls
from levdrop.acoustics.stress import radiation_pressure, surface_totals
from levdrop.coupling import (
    AcousticTractions,
    SourcesOutsideDrop,
    farthest_point_subset,
    run_coupled,
    source_offsets,
)
from levdrop.fluid.run import initial_drop
from levdrop.fluid.surface_mesh import vertex_areas_and_volume
from levdrop.geometry import SurfacePoints, fibonacci_sphere, sphere_surface
from levdrop.scene import load_scene
from levdrop.validation.initial_stress import sphere_series_field, theory_alpha
from levdrop.validation.theory import rigid_sphere_inertia

SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "coupled_smoke.yaml"


@pytest.fixture(scope="module")
def scene():
    return load_scene(SCENE)


@pytest.fixture(scope="module")
def initial(scene):
    """The provider on the initial MPS drop's surface particles (one DPSM solve per drive)."""
    drop = initial_drop(scene)
    geo = drop.geometry()
    sidx, normals, points = geo.surface_index, geo.normals, geo.surface_points
    areas, _ = vertex_areas_and_volume(points, drop.x.mean(axis=0))
    surface = SurfacePoints(points, normals, areas, np.full(len(sidx), -1))
    provider = AcousticTractions(scene)
    prad, tau = provider(0.0, surface)
    return {"surface": surface, "provider": provider, "prad": prad, "tau": tau, "centre": drop.x.mean(axis=0)}


def test_provider_values_finite_and_sized(initial, scene):
    n = len(initial["surface"])
    assert n > scene.numerics.dpsm.drop_surface_points  # a true subset is collocated
    assert initial["prad"].shape == (n,) and initial["tau"].shape == (n, 3)
    assert np.all(np.isfinite(initial["prad"])) and np.all(np.isfinite(initial["tau"]))
    h = initial["provider"].history[-1]
    assert h["n_collocation"] == scene.numerics.dpsm.drop_surface_points and h["n_surface"] == n
    assert initial["provider"].hold == scene.numerics.coupling_interval


def test_bottom_pole_radiation_pressure(initial, scene):
    """P_rad at the lowest surface particle vs (i) the DPSM field collocated on the
    scene's Fibonacci sphere and (ii) the rigid-sphere series, at that same point."""
    surface, prad = initial["surface"], initial["prad"]
    acoustics = initial["provider"].acoustics  # re-uses the wall factorisations
    reference = acoustics.field("f1", acoustics.initial_surface())
    ib = int(np.argmin(surface.points[:, 2]))
    c = np.asarray(scene.drop.centre)
    d = surface.points[ib] - c
    # the series is defined outside the sphere only: the particle's point projected out
    # by 1e-6 a (the MPS surface point is 8e-5 a inside); P_rad changes by ~1e-6 there
    on_sphere = (c + scene.drop.radius * (1 + 1e-6) * d / np.linalg.norm(d))[None]
    dpsm_ref = radiation_pressure(reference, on_sphere)[0]
    series = radiation_pressure(sphere_series_field(scene), on_sphere)[0]
    scale = float(np.max(np.abs(prad)))
    assert prad[ib] > 0 and scale > 20.0  # squeezed at the pole, ~ -36 Pa at the sides (STUDY section 4)
    # Two DPSM solutions with the same walls (their common wall error cancels) and
    # different 288-point drop collocation sets: each is within 3.1 % of max|P_rad| of
    # the series (acceptance check 3 on this scene's 6 mm walls; 2.6 % on the article's
    # 3.5 mm walls), so they differ by less than ~2 x 3.1 %: 5 % (measured 0.03 %).
    assert abs(prad[ib] - dpsm_ref) < 0.05 * scale
    # The series is in the empty-box wave; the drop detunes the near-resonant cavity by
    # 0.7 % in amplitude: check 3's error_raw is 4.5 % of max|P_rad| here: 5 % (measured 0.3 %).
    assert abs(prad[ib] - series) < 0.05 * scale


def test_net_shear_torque_matches_rigid_sphere(initial, scene):
    """Reynolds-shear torque on the MPS surface vs the boundary-layer torque of a rigid sphere."""
    s = initial["surface"]
    tot = surface_totals(s.points, s.normals, s.areas, np.zeros(len(s)), initial["tau"], initial["centre"])
    alpha = tot["torque"] / rigid_sphere_inertia(scene.drop.radius, scene.drop.material.density)
    theory = theory_alpha(scene, scene.drop.radius)["busse_wang"]
    assert alpha[2] < 0  # spin about -z (article)
    # DPSM torque error at a = 1 mm is 0.3 % (check 4); the MPS surface quadrature
    # (380 points, area 0.8 % below 4 pi a^2, normals ~0.1 degree off radial) adds ~1 %:
    # 3 %.  The x, y components vanish by symmetry up to the same quadrature noise.
    assert abs(alpha[2] - theory) < 0.03 * abs(theory)
    assert np.hypot(alpha[0], alpha[1]) < 0.03 * abs(theory)


def test_the_two_drives_side_by_side_give_the_bits_of_one_after_the_other(initial, scene):
    """``DropAcoustics.fields`` re-solves f1 and f2 on two threads when numba has two: the same
    bits as in turn (each re-solve on one BLAS thread, set around both), and both drives timed
    as one stage."""
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("side by side needs two numba threads")
    acoustics = initial["provider"].acoustics
    sub, _, offsets, _ = initial["provider"].collocation(initial["surface"])
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)  # in turn
        in_turn = acoustics.fields(["f1", "f2"], sub, offsets)
        numba.set_num_threads(2)
        calls = acoustics.timer.calls.get("dpsm_drop_f1+f2", 0)  # the side-by-side stage
        side_by_side = [acoustics.fields(["f1", "f2"], sub, offsets) for _ in range(3)]
    finally:
        numba.set_num_threads(before)
    assert acoustics.timer.calls["dpsm_drop_f1+f2"] == calls + 3
    for fields in side_by_side:
        for name in ("f1", "f2"):
            assert np.array_equal(fields[name].strengths, in_turn[name].strengths)
            assert fields[name].condition_numbers == in_turn[name].condition_numbers


def test_farthest_point_subset_deterministic_and_spread():
    pts = fibonacci_sphere(500)
    a = farthest_point_subset(pts, 100)
    assert np.array_equal(a, farthest_point_subset(pts, 100)) and len(np.unique(a)) == 100
    # covering radius of the subset: every point within ~1.5 mean spacings of a chosen one
    # (greedy farthest-point sampling is a 2-approximation of the optimal covering)
    chosen = pts[a]
    far = np.max(np.min(np.linalg.norm(pts[:, None] - chosen[None], axis=2), axis=1))
    assert far < 1.5 * math.sqrt(4 * math.pi / 100)
    assert np.array_equal(farthest_point_subset(pts[:50], 100), np.arange(50))


def test_farthest_point_subset_is_the_greedy_numpy_loop():
    """The compiled loop picks exactly the points of the plain numpy statement of the greedy
    rule (the subset the coupled runs used before it, so their numbers do not move), on a
    jittered sphere with ties broken by the first index."""
    rng = np.random.default_rng(3)
    pts = fibonacci_sphere(1660) * (1.0 + 0.01 * rng.standard_normal((1660, 1)))
    chosen = [int(np.argmin(pts[:, 2]))]
    dist = np.sum((pts - pts[chosen[0]]) ** 2, axis=1)
    for _ in range(1, 288):
        chosen.append(int(np.argmax(dist)))
        dist = np.minimum(dist, np.sum((pts - pts[chosen[-1]]) ** 2, axis=1))
    assert np.array_equal(farthest_point_subset(pts, 288), np.sort(chosen))


def _spheroid(a, c_over_a, n=600):
    u = fibonacci_sphere(n)
    axes = np.array([a, a, c_over_a * a])
    pts = u * axes
    nrm = pts / axes**2
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    return SurfacePoints(pts, nrm, np.ones(n), np.full(n, -1))


def test_source_offsets_follow_the_drop_thickness():
    a = 1e-3
    sphere = sphere_surface((0, 0, 0), a, 300)
    idx = np.arange(300)
    off, info = source_offsets(sphere, idx, 0.3 * a)
    assert np.all(off == 0.3 * a) and info["n_shortened"] == 0 and info["min_clearance"] > 0.99
    # sources past the centre of a sphere: every offset halved once (0.55 a is inside)
    off, info = source_offsets(sphere, idx, 1.1 * a)
    assert np.allclose(off, 0.55 * a) and info["n_shortened"] == 300
    # an oblate spheroid of half thickness 0.25 a: 0.313 a crosses it; the offsets are shortened
    # (halved until the clearance test passes) and no source is left outside
    flat = _spheroid(a, 0.25)
    off, info = source_offsets(flat, np.arange(600), 0.313 * a)
    assert info["n_shortened"] > 0 and info["min_offset"] >= 0.313 * a / 8 and info["min_clearance"] >= 0.9
    # every accepted source is inside the spheroid
    src = flat.points - off[:, None] * flat.normals
    assert np.all(np.sum((src / np.array([a, a, 0.25 * a])) ** 2, axis=1) < 1.0)


def test_a_drop_too_thin_for_its_sources_is_refused():
    # half thickness 0.02 a: even 0.313 a / 8 = 0.039 a is more than the half thickness
    with pytest.raises(SourcesOutsideDrop, match="drop_source_offset"):
        source_offsets(_spheroid(1e-3, 0.02), np.arange(600), 0.313e-3)


# --------------------------------------------------------------- the coupled run
SHORT = 1.0e-3  # s: five coupling intervals (the full smoke scene runs 2 ms in the pipeline)
SHORT_F1 = 4.0e-4  # s: two intervals without reynolds_shear


@pytest.fixture(scope="module")
def runs(scene, tmp_path_factory):
    full = replace(scene, numerics=replace(scene.numerics, end_time=SHORT))
    f1 = replace(
        scene,
        effects=frozenset(e for e in scene.effects if e != "reynolds_shear"),
        numerics=replace(scene.numerics, end_time=SHORT_F1),
    )
    out = {}
    for key, s in (("full", full), ("f1", f1)):
        d = tmp_path_factory.mktemp(key)
        run_coupled(s, d, progress=False)
        out[key] = {
            "ts": pd.read_csv(d / "timeseries.csv"),
            "metrics": json.loads((d / "metrics.json").read_text()),
        }
    return out


def test_coupled_run_is_finite_and_conserves_volume(runs):
    for r in runs.values():
        ts, m = r["ts"], r["metrics"]
        assert m["finite"] and np.all(np.isfinite(ts.select_dtypes("number").to_numpy()))
        # incompressible flow: volume within 1 % (brief), numerically it drifts ~0.1 %/ms
        assert abs(ts["volume"].iloc[-1] / ts["volume"].iloc[0] - 1) < 0.01
    full = runs["full"]
    assert full["metrics"]["coupling"]["n_coupling"] == round(SHORT / 2e-4)
    assert full["ts"]["omega_z"].iloc[-1] < 0  # spin about -z (article)


def test_shear_spins_the_drop_at_the_applied_torque(runs):
    """dLz/dt of (full run - run without reynolds_shear) = the Reynolds-shear torque.

    The difference removes the spurious z torque that MPS on the golden-spiral shell
    lattice (chiral) makes from the axisymmetric radiation pressure: measured 9.4x the
    shear torque at a/6 and -0.8x at a/12, ~0 on the mirror-symmetric cubic lattice
    (reported to the MPS owner).  What is left is the shear's angular momentum, which
    MPS applies with exact moment (fluid.surface_mesh.spread_surface_forces).
    """
    full, f1 = runs["full"], runs["f1"]
    t_end = SHORT_F1
    lz_full = float(full["ts"].loc[np.isclose(full["ts"]["t"], t_end), "Lz"].iloc[0])
    lz_f1 = float(f1["ts"].loc[np.isclose(f1["ts"]["t"], t_end), "Lz"].iloc[0])
    hist = [h for h in full["metrics"]["acoustic_history"] if h["t"] < t_end - 1e-12]
    torque = np.mean([h["shear_torque"][2] for h in hist])
    assert torque < 0
    # MPS spin-up under a prescribed shear is within 3 % (mps_spinup_shear); the two
    # runs' P_rad torques differ only through second-order shape differences: 5 %
    assert abs((lz_full - lz_f1) / t_end - torque) < 0.05 * abs(torque)


class LinearPressure:
    """p = -G (z - z_c) on the surface: the exact net force is +G V e_z (a uniform
    pressure gradient; Gauss), independent of DPSM."""

    def __init__(self, gradient: float):
        self.gradient = gradient

    def __call__(self, t, surface):
        c = (surface.areas[:, None] * surface.points).sum(axis=0) / surface.areas.sum()
        return -self.gradient * (surface.points[:, 2] - c[2]), np.zeros((len(surface), 3))


def _initial_acceleration(ts: pd.DataFrame, interval: float) -> float:
    first = ts[ts["t"] <= interval + 1e-12]
    return float(np.polyfit(first["t"], first["velocity_z"], 1)[0])  # starts from rest


def test_initial_vertical_acceleration(runs, scene, tmp_path):
    """Centroid acceleration at the start = (radiation force - weight) / mass, as far as
    MPS transmits a surface pressure into a net force.

    MPS turns the Dirichlet pressure of eq. 11 into a net force; for a linear surface
    pressure P = G z that force is exactly -G V (divergence theorem), and MPS transmits it
    to within 1 % (boundary pressure along the fitted normal with the true surface area,
    paper/mps.md; before that fix only 0.91 of it).  So: the linear pressure's transmission
    within 3 % of 1 (the surface-point polyhedron inscribed in the drop is ~2 % short in
    volume at a/6), and m (a_z + g) / F_z of the coupled run equal to that same transmission
    within 3 % (P_rad's net force is its l = 1 part, exactly the linear case on a sphere;
    its l >= 2 parts leak into the force only through the discrete surface quadrature,
    ~1 %), and the drop must rise (F_z > weight, STUDY section 5).
    """
    from levdrop.fluid.run import run_scene

    interval = scene.numerics.coupling_interval
    ts, m = runs["full"]["ts"], runs["full"]["metrics"]
    a_z = _initial_acceleration(ts, interval)
    mass = scene.drop.material.density * ts["volume"].iloc[0]
    f_z = m["acoustic_history"][0]["force"][2]  # of the P_rad the particles carried
    g = scene.gravity
    assert f_z > mass * g and a_z > 0  # 1.5 mm below the node the drop is pushed up
    # the same drop under a linear pressure (no DPSM, no gravity)
    G = 1.0e4  # Pa/m: a force of the order of the radiation force (G V = 4e-5 N)
    lin = replace(
        scene,
        effects=frozenset({"surface_tension", "viscosity"}),
        numerics=replace(scene.numerics, end_time=interval),
    )
    run_scene(lin, tmp_path, tractions=LinearPressure(G), progress=False)
    ts_lin = pd.read_csv(tmp_path / "timeseries.csv")
    transmission = _initial_acceleration(ts_lin, interval) * scene.drop.material.density / G
    assert abs(transmission - 1.0) < 0.03  # the exact force -G V (docstring)
    assert abs(mass * (a_z + g) / f_z - transmission) < 0.03 * transmission


def test_only_the_asked_stages_ran(runs):
    full = runs["full"]["metrics"]["stages"]
    f1 = runs["f1"]["metrics"]["stages"]
    for name in ("dpsm_walls_f1", "radiation_pressure", "dpsm_walls_f2", "reynolds_shear"):
        assert name in full
    assert full["dpsm_walls_f1"]["calls"] == 1
    # one re-solve of each drive per coupling interval, in turn or side by side
    assert drop_solve_calls(full) == {"f1": round(SHORT / 2e-4), "f2": round(SHORT / 2e-4)}
    assert set(drop_solve_calls(f1)) == {"f1"} and "radiation_pressure" in f1
    assert not any(k.endswith("_f2") or k == "reynolds_shear" for k in f1)
    assert runs["f1"]["metrics"]["coupling"]["drives"] == ["f1"]


def test_drop_figures_have_units(runs, scene, tmp_path):
    """Figs. 8-10 from the run's outputs: every axis labelled with a unit; the theory
    line of Fig. 10 has the slope of the boundary-layer torque."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from levdrop.figures.drop import fig8, fig9, fig10
    from levdrop.validation.measures import initial_alpha

    drop = initial_drop(scene)  # a snapshot's arrays; a rigid spin of 1 mm/s at the rim for the arrows
    ts = runs["full"]["ts"]
    spin = 1e-3 * np.cross([0, 0, -1.0], drop.x - drop.x.mean(axis=0)) / scene.drop.radius
    f8 = fig8(
        drop.x,
        drop.u + spin,
        np.zeros(drop.n),
        scene.drop.material.density,
        scene.numerics.mps.particle_spacing,
        t=0.0,
    )
    f9 = fig9({scene.drop.radius: ts})
    th = theory_alpha(scene, scene.drop.radius)
    f10 = fig10({scene.drop.radius: ts}, {scene.drop.radius: th})
    for fig in (f8, f9, f10):
        for ax in fig.axes:
            if ax.get_label() == "<colorbar>":
                assert "[" in ax.get_ylabel()
                continue
            assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()
    bw = [ln for ln in f10.axes[0].get_lines() if ln.get_label().startswith("boundary-layer")][0]
    x, y = bw.get_data()
    assert np.isclose((y[1] - y[0]) / ((x[1] - x[0]) * 1e-3), -th["busse_wang"] / (2 * math.pi))
    assert initial_alpha(ts) < 0
    for fig in (f8, f9, f10):
        plt.close(fig)
