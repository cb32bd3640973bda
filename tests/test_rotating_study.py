"""The spinning-drop study's MPS side (validation/rotating_study.py): its start, its judgement,
and one short run of its scene (the study itself is run on purpose: paper/rotating.md section 13)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from levdrop.scene import SceneError, load_scene
from levdrop.validation import rotating_study as rs
from levdrop.validation.rotating_drop import bond_number, equilibrium_shape

A, RHO, SIGMA = 1.0e-3, 1260.0, 0.0634


def test_start_has_the_equilibriums_spin_and_inertia():
    o = rs.start_overrides(0.2, 8, A, RHO, SIGMA)
    omega = o["drop.initial.spin"][2]
    # Sigma = rho Omega^2 a^3 / (8 sigma) back from the spin: exact up to rounding
    assert bond_number(omega, A, RHO, SIGMA) == pytest.approx(0.2, rel=1e-12)
    # the spheroid's I = I_sphere / (1 + eps) is the equilibrium's (rotating_drop.spheroid_start)
    eps = o["drop.initial.deformation_l2"]
    assert 1.0 / (1.0 + eps) == pytest.approx(equilibrium_shape(0.2).inertia_ratio, rel=1e-12)
    assert o["numerics.mps.particle_spacing"] == pytest.approx(A / 8)
    load_scene(rs.SCENE, o)  # the overrides make a valid scene


@pytest.mark.parametrize("key, args", [("bond", (0.6, 8)), ("bond", (-0.1, 8)), ("spacing_ratio", (0.2, 3))])
def test_start_refuses_what_the_study_cannot_run(key, args):
    with pytest.raises(SceneError, match=f"^{key}"):
        rs.start_overrides(*args, A, RHO, SIGMA)


def test_judgement_of_a_series_at_the_theorys_equilibrium():
    # a synthetic series sitting exactly on the theory at Sigma = 0.15: zero error, no drift
    shape = equilibrium_shape(0.15)
    omega = math.sqrt(8 * SIGMA * 0.15 / (RHO * A**3))
    n = 50
    ts = pd.DataFrame(
        {
            "t": np.linspace(0.0, 0.02, n),
            "omega_z": np.full(n, omega / (2 * math.pi)),
            "H": np.full(n, shape.aspect_ratio_moments),
            "Lz": np.full(n, 3.0e-12),
            "volume": np.full(n, 4.19e-9),
        }
    )
    j = rs.settled(ts, A, RHO, SIGMA, ts["H"])
    assert j["bond_settled"] == pytest.approx(0.15, rel=1e-12)
    assert abs(j["H_minus_1_error"]) < 1e-9
    assert j["L_drift"] == 0.0 and j["finite"]


def _start_series(bond, ratio, lattice):
    """One series row of the study's start (the diagnostics of ``fluid.run``) and its cells."""
    from levdrop.fluid.diagnostics import drop_diagnostics
    from levdrop.fluid.lattice import cell_axes, initial_particles

    eps = rs.spheroid_start(bond)["deformation_l2"]
    l0 = A / ratio
    x, u = initial_particles((0.0, 0.0, 0.0), A, l0, lattice=lattice, deformation_l2=eps)
    row = drop_diagnostics(x, u, RHO * l0**3, l0)
    return pd.DataFrame([row]), len(x), l0, cell_axes(lattice, eps), (1.0 + eps) ** -1.5


@pytest.mark.parametrize("ratio", [6, 8, 12])
@pytest.mark.parametrize("bond", [0.1, 0.3])
def test_the_body_aspect_ratio_of_the_start_is_the_spheroids(bond, ratio):
    """The start is the spheroid x^2/b^2 + ... with b/c = s^(-3/2) exactly (the affine map of the
    round shells).  With its cells stretched as the lattice (``cell_axes``) the body's H is that
    to the spiral shells' own anisotropy (H - 1 at rest 1.9e-5 / 5.9e-6 / 1.2e-6 at a/6 / a/8 /
    a/12, measured: <= 0.02 % of H - 1 at Sigma >= 0.1; bound 0.1 % of H - 1, a fifth of the
    smallest a/6 error the study resolves).  The series' H, which adds the round cube's l0^2/12,
    misses by the stretch, an h^2 error of the measure: 1.25 / 0.71 / 0.32 % of H - 1 at a/6 /
    a/8 / a/12 (Sigma 0.1; 1.58 / 0.89 / 0.40 % at 0.3), asserted as at least half of
    1.25 % (6 / ratio)^2."""
    ts, n, l0, cells, exact = _start_series(bond, ratio, "spherical_shells")
    h = rs.body_aspect_ratio(ts, n, l0, RHO, cells)[0]
    assert abs((h - 1) / (exact - 1) - 1) < 1e-3
    series = ts["H"].iloc[0]
    assert (series - 1) / (exact - 1) - 1 < -0.5 * 0.0125 * (6 / ratio) ** 2


def test_the_ring_shells_carry_an_anisotropy_the_study_does_not_measure_through():
    """Why the study's scene has the spiral shells: the ring shells' second moments at rest are
    anisotropic by the ring count round(pi r / l0) of each shell, H - 1 = -3.2e-3, -1.6e-3,
    +8e-5, +3.3e-4, -5e-5 at a/6, a/8, a/12, a/16, a/20 (measured), a sign-changing error of
    the measure that no spacing's order can be read through; the spiral shells' is below 2e-5."""
    for ratio, bound in ((6, 2e-3), (8, 1e-3)):
        ts, n, l0, cells, _ = _start_series(0.0, ratio, "ring_shells")
        assert abs(rs.body_aspect_ratio(ts, n, l0, RHO, cells)[0] - 1) > bound
        ts, n, l0, cells, _ = _start_series(0.0, ratio, "spherical_shells")
        assert abs(rs.body_aspect_ratio(ts, n, l0, RHO, cells)[0] - 1) < 2e-5


def test_a_short_run_of_the_study_scene(tmp_path):
    # a/4 (~250 particles), 1 ms: the run is finite, L is conserved to round-off (the scene's
    # torque-free boundary pressure, the central pair forces and the symplectic update; with the
    # plain normal_area it was 6e-6 here; the series keeps 10 digits: bound 1e-9, the is
    # 5e-3 per run), the drop stays near its
    # start (Sigma settles within 5 % of Sigma0 in 1 ms: it cannot move far in a sixth of the
    # rotating l = 2 period)
    row = rs.run_point(0.2, 4, tmp_path / "run", end_time=1.0e-3)
    assert row["finite"] and row["steps"] > 0
    assert row["L_drift"] < 1e-9
    assert row["bond_settled"] == pytest.approx(0.2, rel=0.05)
    assert (tmp_path / "run" / "metrics.json").exists()


def test_lobe_fit_recovers_two_modes_and_an_offset():
    # a synthetic w(t) with the model's rates at Sigma = 0.05 (lab frame) and a static offset
    rates = rs.lobe_rates_theory(0.05, A, RHO, SIGMA, 2e-5)
    t = np.linspace(1e-3, 0.02, 400)
    w = 0.02 * np.exp(rates[0] * (t - t[0])) + (0.01 + 0.005j) * np.exp(rates[1] * (t - t[0])) + 0.003
    fit = rs.fit_lobe_rates(t, w, rates * (1 + 0.05))  # started 5 % off
    assert np.allclose(fit["rates"], rates, rtol=1e-8)
    assert fit["misfit"] < 1e-8


def test_lobe_envelope_rate_is_the_slow_waves_real_part():
    """|w| of a slow wave turning at 2 Omega with a fast one decayed by 10 ms: the slope of
    ln |w| from 10 ms on is the slow wave's growth rate, to the fast wave's residue: at 10 ms it
    is 0.02 exp(-3.5) / 0.035 = 1.7 % of |w| and gone 3 ms later, which can tilt a 30 ms fit of
    ln |w| by at most 0.017 / 0.03 s = 0.6 1/s (measured 0.07); a series that ends before the
    window is refused."""
    t = np.linspace(0.0, 0.04, 401)
    slow, fast = 14.7 + 710.0j, -350.0 - 30.0j
    w = 0.03 * np.exp(slow * t) + 0.02 * np.exp(fast * t)
    assert rs.lobe_envelope_rate(t, w) == pytest.approx(14.7, abs=0.6)
    assert rs.lobe_envelope_rate(t, 0.03 * np.exp((-16.3 + 716j) * t)) == pytest.approx(-16.3, rel=1e-9)
    with pytest.raises(ValueError, match="envelope"):
        rs.lobe_envelope_rate(t[:50], w[:50])


def test_the_models_lab_rates_at_rest_and_spinning():
    # at rest the two rates are the l = 2 pair -D/2M +- i sqrt(K/M - ...): complex conjugates
    r0 = rs.lobe_rates_theory(0.0, A, RHO, SIGMA, 2e-5)
    assert r0[0] == pytest.approx(np.conj(r0[1]), rel=1e-6)
    # spinning (inviscid, near the sphere): i (Omega -+ sqrt(Omega^2 + omega0^2)) in the lab, so
    # their half sum is the spin Omega (the pattern's prograde drift, G = -M on the sphere)
    r = rs.lobe_rates_theory(1e-4, A, RHO, SIGMA, 0.0)
    omega = math.sqrt(8 * SIGMA * 1e-4 / (RHO * A**3))
    assert 0.5 * (r[0] + r[1]).imag == pytest.approx(omega, rel=1e-3)


@pytest.fixture(scope="module")
def lobe_runs(tmp_path_factory):
    """a/6, 20 cSt, seeded with deformation_m2 = 0.03, 20 ms: at rest and at Sigma = 0.05.  On the
    boundary pressure and lattice these bounds were set with, normal_area_torque_free and
    ring_shells: with the scene's
    renormalised_free the a/6 retrograde wave is off by -3.05 % (prograde -0.76 %, splitting
    -1.63 %, at rest -1.67 %), at a/12 and 30 ms by -1.52 % (+0.11, -0.51, -0.62 %;
    paper/rotating.md section 19)."""
    root = tmp_path_factory.mktemp("lobes")
    keys = {
        "drop.initial.deformation_m2": 0.03,
        "drop.material.kinematic_viscosity": 2e-5,
        "numerics.mps.boundary_pressure": "normal_area_torque_free",
        "numerics.mps.lattice": "ring_shells",
    }
    return {b: rs.run_point(b, 6, root / f"b{b}", end_time=0.02, overrides=keys) for b in (0.0, 0.05)}


def test_the_two_lobed_mode_of_a_drop_at_rest_is_the_viscous_l2_mode(lobe_runs):
    # at rest the m = 2 seed is the l = 2 mode, whatever its m: against the exact viscous mode
    # (Prosperetti's characteristic equation, validation.viscous_mode; not the Ritz model's
    # Lamb damping).  Bounds from the a/6 l = 2 errors of the m = 0 runs (README / paper/mps.md:
    # period +1.2 %, decay +16 % at a/6): frequency 2 %, decay 25 %.  Measured: frequency
    # +0.002 %, decay -15.6 %, fit misfit 0.013
    from levdrop.validation.viscous_mode import viscous_drop_mode

    exact = viscous_drop_mode(2, A, RHO, SIGMA, 2e-5)["rate"]
    s = lobe_runs[0.0]["rate_prograde"]
    assert abs(s.imag / exact.imag - 1) < 0.02
    assert abs(s.real / exact.real - 1) < 0.25
    assert lobe_runs[0.0]["lobe_fit_misfit"] < 0.05


def test_spin_splits_the_two_lobed_mode_as_the_coriolis_force_says(lobe_runs):
    # at Sigma = 0.05 the prograde and retrograde waves of the seed run at i (Omega +- sqrt(Omega^2
    # + omega0^2)) (Ritz model, lab frame): a test of the Coriolis dynamics of the MPS drop, where
    # its shape is still right.  Bounds: the a/6 l = 2 frequency error (2 %, above) plus the
    # model's own O(Sigma^2) shape corrections, 3 %.  Measured: +1.08 / +1.50 %, splitting
    # +1.34 %, L drift 0 to the series' 10 digits (a/12, 30 ms: +0.98 / +1.29 %; paper/rotating.md
    # section 14)
    r = lobe_runs[0.05]
    assert abs(r["frequency_error_retrograde"]) < 0.03
    assert abs(r["frequency_error_prograde"]) < 0.03
    assert abs(r["splitting_error"]) < 0.03
    assert r["L_drift"] < 1e-9  # torque-free boundary pressure: round-off (the issue asks 0.5 %)


def test_the_start_follows_an_overridden_drop(tmp_path):
    # a smaller, denser drop: the start's spin is that drop's equilibrium Omega at Sigma, and the
    # judgement uses the same drop (so a 1 ms run still reads Sigma ~ 0.2)
    keys = {"drop.radius": 0.8e-3, "drop.material.density": 1400.0, "numerics.end_time": 1.0e-3}
    row = rs.run_point(0.2, 4, tmp_path / "run", overrides=keys)
    assert row["bond_settled"] == pytest.approx(0.2, rel=0.05)


# ------------------------------------------------------------------ the pipeline's study outputs
def _row(bond, ratio, error):
    h_theory = equilibrium_shape(bond).aspect_ratio_moments
    return {
        "bond": bond,
        "spacing_ratio": ratio,
        "particles": int(4.19 * ratio**3),
        "omega_settled": 1.0,
        "bond_settled": bond,
        "H": 1.0 + (1.0 + error) * (h_theory - 1.0),
        "H_spread": 1e-3,
        "H_theory": h_theory,
        "H_minus_1_error": error,
        "L_drift": 0.0,
        "volume_change": 1e-3,
        "finite": True,
        "steps": 100 * int(ratio),
        "wall_seconds": 0.5 * ratio,
        "cpu_seconds": 0.4 * ratio**4,
    }


def _synthetic_rows(tmp_path, scale=0.09):
    """Row files of a study whose H - 1 error is exactly -scale (6 / ratio)^p: p = 1.5 at Sigma0 0.1,
    p = 2 at 0.2, at a/6, a/8, a/12."""
    from levdrop import io
    from levdrop.pipeline import rotating as pr

    rows = []
    for bond, p in ((0.1, 1.5), (0.2, 2.0)):
        for ratio in (6, 8, 12):
            path = tmp_path / f"{pr.point_tag(bond, ratio)}.json"
            io.write_json(path, _row(bond, ratio, -scale * (6 / ratio) ** p))
            rows.append(path)
    return rows


def test_pipeline_study_outputs_from_its_points(tmp_path):
    """pipeline.rotating gathers the points' rows into the table (with each run's cost), one
    metric of each kind per point that the tolerances judge, the local orders and the figure.
    Synthetic rows whose error is exactly -0.027 (6 / ratio)^p give the order p back exactly."""
    from levdrop.metrics import gate, load_bands, read_metrics
    from levdrop.pipeline import rotating as pr

    rows = _synthetic_rows(tmp_path, scale=0.027)  # inside the 3 % band of tolerances.yaml
    table, metrics, fig = tmp_path / "t.csv", tmp_path / "m.json", tmp_path / "f.png"
    pr.rotating_outputs(rows[::-1], table, metrics, fig)  # any order of the inputs
    t = pd.read_csv(table)
    assert list(t.bond) == [0.1] * 3 + [0.2] * 3 and list(t.spacing_ratio) == [6, 8, 12] * 2
    assert {"steps", "wall_seconds"} <= set(t.columns)
    ms = {m.name: m for m in read_metrics([metrics])}
    assert ms["rotating_H_error_s0.2_a12"].value == pytest.approx(-0.027 / 4)
    assert ms["rotating_H_order_s0.1_a8_a12"].value == pytest.approx(1.5, rel=1e-12)
    assert ms["rotating_H_fitted_order_s0.1"].value == pytest.approx(1.5, rel=1e-12)
    assert ms["rotating_H_order_s0.2_a6_a8"].value == pytest.approx(2.0, rel=1e-12)
    assert ms["rotating_bifurcation_bond"].value == pytest.approx(0.31352, abs=1e-5)  # paper/rotating.md
    assert fig.stat().st_size > 10_000
    # every metric has a judgement; L conserved passes its 0.5 % band, a drift of 1 % would fail
    # (the gate also lists the study's other metrics, absent here: only the rotating ones count)
    bands = load_bands("data/reference/tolerances.yaml")
    judged, failures = gate(list(ms.values()), bands)
    assert not [f for f in failures if f.startswith("rotating")], failures
    status = {r["name"]: r["status"] for r in judged}
    assert status["rotating_L_drift_s0.1_a6"] == "pass" and status["rotating_H_error_s0.2_a12"] == "pass"
    # the 3 %: a point 4 % off fails the gate, as an L drift of 1 % does
    rounder = dataclasses.replace(ms["rotating_H_error_s0.2_a12"], value=-0.04)
    drifting = dataclasses.replace(ms["rotating_L_drift_s0.1_a6"], value=0.01)
    _, failures = gate([rounder, drifting], bands)
    assert any(f.startswith("rotating_H_error_s0.2_a12") for f in failures)
    assert any(f.startswith("rotating_L_drift_s0.1_a6") for f in failures)


def test_the_study_is_a_stage_of_the_accuracy_tables(tmp_path):
    """With --config rotating=true the points are the stage `rotating` of the accuracy-vs-cost
    summary: the shared columns, one series per Sigma0, the cheapest spacing per target ranked by
    CPU time, and the power fit of the error in l0/a.  Synthetic errors 0.09 (6 / ratio)^p: the
    fit returns p exactly; 10 % is reached first at a/6 (0.09), 3 % at a/12 only for p = 2
    (0.0225; p = 1.5 gives 0.032 there), 1 % nowhere."""
    from levdrop.pipeline import rotating as pr
    from levdrop.pipeline.accuracy import summary_outputs
    from levdrop.validation.accuracy import COLUMNS

    rows = _synthetic_rows(tmp_path)
    acc = tmp_path / "accuracy_rotating.csv"
    pr.rotating_outputs(rows, tmp_path / "t.csv", tmp_path / "m.json", tmp_path / "f.png", acc)
    t = pd.read_csv(acc)
    assert list(t.columns[: len(COLUMNS)]) == COLUMNS and set(t.stage) == {"rotating"}
    assert np.all(t.error > 0) and t.cpu_seconds.max() == pytest.approx(0.4 * 12**4)
    out = {k: tmp_path / f"{k}.csv" for k in ("summary", "orders")}
    fig = tmp_path / "accuracy_rotating.png"
    summary_outputs([acc], out["summary"], out["orders"], tmp_path / "am.json", {"rotating": fig}, "test")
    orders = pd.read_csv(out["orders"]).set_index("series")
    assert orders.loc["Σ0 0.1", "measured"] == pytest.approx(1.5, rel=1e-9)
    assert orders.loc["Σ0 0.2", "measured"] == pytest.approx(2.0, rel=1e-9)
    assert set(orders.theory) == {1.0}
    summ = pd.read_csv(out["summary"])
    got = {(r.reference.split("Σ0 ")[1], r.target): r.setting for r in summ.itertuples()}
    assert got[("0.1", 0.1)] == "a/6, Σ0 0.1" and got[("0.2", 0.03)] == "a/12, Σ0 0.2"
    assert got[("0.1", 0.03)] == "not reached" and got[("0.2", 0.01)] == "not reached"
    assert fig.stat().st_size > 10_000


def test_convergence_orders_skip_a_sign_change():
    from levdrop.pipeline.rotating import convergence_orders

    t = pd.DataFrame([_row(0.1, 6, 0.04), _row(0.1, 8, -0.0085), _row(0.1, 12, -0.004)])
    o = convergence_orders(t)
    assert math.isnan(o.order.iloc[0]) and o.order.iloc[1] == pytest.approx(
        math.log(0.0085 / 0.004) / math.log(1.5)
    )


def _lobe_run(root, bond, ratio, rate):
    """A seeded point's row and its run directory with a series whose two-lobed amplitude grows
    at ``rate`` while it turns at 710 rad/s: w = 0.03 exp((rate + 710 i) t)."""
    from levdrop import io
    from levdrop.pipeline import rotating as pr

    tag = pr.point_tag(bond, ratio)
    t = np.linspace(0.0, 0.04, 201)
    w = 0.03 * np.exp((rate + 710j) * t)
    run = root / "runs" / tag
    run.mkdir(parents=True)
    # lobe_amplitude: w = (Iyy - Ixx - 2 i Ixy) / Izz
    ts = pd.DataFrame(
        {"t": t, "Ixx": np.zeros_like(t), "Iyy": w.real, "Ixy": -0.5 * w.imag, "Izz": np.ones_like(t)}
    )
    ts.to_csv(run / "timeseries.csv", index=False)
    row = {**_row(bond, ratio, 0.0), "envelope_rate": rs.lobe_envelope_rate(t, w)}
    path = root / "rows" / f"{tag}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    io.write_json(path, row)
    return path, run


def test_the_bifurcations_bracket_from_seeded_points(tmp_path):
    """pipeline.rotating's lobe stage: the envelope rates' signs give the bracket (the largest
    settled Sigma whose lobes decay, the smallest whose lobes grow) and its margins about the
    theory's 0.3135, which the gate judges (both > 0, width <= 0.05, issue 14); the Ritz model's
    rate at each settled Sigma is the metric's theory (negative below the bifurcation, positive
    above); the figure is drawn.  A drop whose lobes already grow at 0.30 fails the gate."""
    from levdrop.metrics import gate, load_bands, read_metrics
    from levdrop.pipeline import rotating as pr

    def study(root, rates):
        made = [_lobe_run(root, b, 12, r) for b, r in rates.items()]
        out = {k: root / k for k in ("t.csv", "m.json", "f.png", "lobes.csv", "lobes.png")}
        pr.rotating_outputs(
            _synthetic_rows(root, scale=0.027),
            out["t.csv"],
            out["m.json"],
            out["f.png"],
            lobe_rows=[m[0] for m in made],
            lobe_runs=[m[1] for m in made],
            lobes_csv=out["lobes.csv"],
            lobes_png=out["lobes.png"],
        )
        return {m.name: m for m in read_metrics([out["m.json"]])}, out

    ms, out = study(tmp_path / "ok", {0.28: -21.0, 0.30: -8.0, 0.33: 12.0, 0.35: 26.0})
    assert ms["rotating_lobes_below_a12"].value == pytest.approx(ms["rotating_bifurcation_bond"].value - 0.30)
    assert ms["rotating_lobes_above_a12"].value == pytest.approx(0.33 - ms["rotating_bifurcation_bond"].value)
    assert ms["rotating_lobes_width_a12"].value == pytest.approx(0.03)
    assert ms["rotating_lobes_rate_s0.33_a12"].value == pytest.approx(12.0, rel=1e-9)
    assert ms["rotating_lobes_rate_s0.28_a12"].theory < 0 < ms["rotating_lobes_rate_s0.35_a12"].theory
    assert out["lobes.png"].stat().st_size > 10_000
    assert list(pd.read_csv(out["lobes.csv"]).bond_settled) == [0.28, 0.30, 0.33, 0.35]
    bands = load_bands("data/reference/tolerances.yaml")
    judged, failures = gate(list(ms.values()), bands)
    assert not [f for f in failures if f.startswith("rotating_lobes")], failures
    assert {r["name"]: r["status"] for r in judged}["rotating_lobes_width_a12"] == "pass"
    early, _ = study(tmp_path / "early", {0.28: -21.0, 0.30: 3.0, 0.33: 12.0})
    _, failures = gate(list(early.values()), bands)
    assert any(f.startswith("rotating_lobes_above_a12") for f in failures), failures


def test_the_long_lobed_run_is_judged_by_its_growth_and_its_settling(tmp_path):
    """pipeline.rotating's long seeded run: a synthetic series whose lobes grow logistically from
    |w| = 0.06 to 0.6 by 60 ms and hold it to 200 ms gives a tenfold growth, no change between
    the last two quarters, the axis ratio of moments (1 + |w|) : (1 - |w|) in the spin plane
    (an ellipse whose x^2 and y^2 sums are I_zz (1 -+ |w|) / 2; the cells' own moments made nil
    by a 1 nm spacing), the spin it ends at and the gate's passes; the same run stopped at 40 ms, while the
    lobes still grow, fails the settling band."""
    from levdrop.metrics import gate, load_bands
    from levdrop.pipeline import rotating as pr
    from levdrop.scene import load_scene

    drop = load_scene(rs.SCENE).drop

    def run(end):
        t = np.linspace(0.0, end, 401)
        amp = 0.6 / (1.0 + 9.0 * np.exp(-t / 0.006))
        izz = np.full_like(t, 1e-12)
        sx, sy = 0.5 * izz * (1 - amp), 0.5 * izz * (1 + amp)  # mass times the sums of x^2, y^2
        sz = 0.3 * izz
        ts = pd.DataFrame(
            {
                "t": t,
                "Ixx": sy + sz,
                "Iyy": sx + sz,
                "Izz": sx + sy,
                "Ixy": np.zeros_like(t),
                "omega_z": (300.0 + 100.0 * np.exp(-t / 0.02)) / (2 * math.pi),
            }
        )
        d = tmp_path / f"long{end:g}"
        d.mkdir()
        ts.to_csv(d / "timeseries.csv", index=False)
        return pr.lobes_long_series(d, 1, 1e-9, 1.0), amp  # l0 = 1 nm: the cube term is nil

    series, amp = run(0.2)
    s = pr.lobes_long_summary(series)
    assert s["growth"] == pytest.approx(0.6 / 0.06, rel=1e-6)
    assert abs(s["change"]) < 1e-6
    assert s["axis_ratio"] == pytest.approx(math.sqrt(1.6 / 0.4), rel=1e-6)
    assert s["omega"] == pytest.approx(300.0, rel=1e-3)
    row = {"bond": 0.4, "spacing_ratio": 8, "L_drift": 0.0}
    bands = load_bands("data/reference/tolerances.yaml")
    _, failures = gate(pr.lobes_long_metrics(row, s, drop), bands)
    assert not [f for f in failures if f.startswith("rotating")], failures
    short = pr.lobes_long_summary(run(0.04)[0])
    _, failures = gate(pr.lobes_long_metrics(row, short, drop), bands)
    assert any(f.startswith("rotating_lobes_long_change") for f in failures), failures
