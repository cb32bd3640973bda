"""MPS drop validation (issue 4 acceptance), each a scene of data/scenes run through
``run_scene`` at a CI resolution (l0 = a/6, ~900 particles) against physics:
Laplace pressure, conservation of volume, angular momentum and torque balance,
free fall, Lamb's l = 2 oscillation (slow: a/8 and a/12, with its convergence)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from keep_series import keep

from levdrop.fluid.run import choose_substeps, parameters_from_scene, run_scene
from levdrop.scene import SceneError, validate
from levdrop.validation import measures

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "data" / "scenes"
SIGMA, RHO, NU, A = 63.4e-3, 1260.0, 20.0e-6, 1.0e-3


def scene(name: str, n: int = 6, **mps):
    d = yaml.safe_load((SCENES / f"{name}.yaml").read_text())
    d.setdefault("numerics", {}).setdefault("mps", {})
    d["numerics"]["mps"]["particle_spacing"] = d["drop"]["radius"] / n
    d["numerics"]["mps"].update(mps)
    return validate(d, source=name)


_RUNS: dict = {}


def run(tmp_path_factory, name: str, n: int = 6, **mps):
    key = (name, n, tuple(sorted(mps.items())))
    if key not in _RUNS:
        out = tmp_path_factory.mktemp(f"{name}_{n}")
        metrics = run_scene(scene(name, n, **mps), out, progress=False)
        _RUNS[key] = (metrics, pd.read_csv(out / "timeseries.csv"), out)
    return _RUNS[key]


def check_sane(metrics, frame):
    """Acceptance 6: no NaN, no particle escaping (none farther than 1.5 a from the centroid)."""
    assert metrics["finite"]
    assert np.all(np.isfinite(frame.to_numpy(dtype=float)))
    assert frame["max_radius"].max() < 1.5 * A


def test_static_drop(tmp_path_factory):
    metrics, f, out = run(tmp_path_factory, "mps_static_drop")
    check_sane(metrics, f)
    # (the t = 0 row has no pressure yet: it is the initial state, before the first solve)
    lp = measures.laplace_pressure_error(f[f["t"] > 0], SIGMA, metrics["n_particles"], metrics["spacing"])
    assert abs(lp["max_relative_error"]) < 0.05  # acceptance 1: Laplace pressure within 5 %
    assert f["max_speed_rel"].max() < 1e-3  # spurious currents below 1 mm/s at every step
    assert (f["volume"] / f["volume"].iloc[0] - 1).abs().max() < 0.01  # volume within 1 %
    # outputs: columns, snapshots, metrics
    for col in (
        "t",
        "volume",
        "centroid_x",
        "centroid_y",
        "centroid_z",
        "H",
        "omega_x",
        "omega_y",
        "omega_z",
        "Lx",
        "Ly",
        "Lz",
        "kinetic_energy",
    ):
        assert col in f.columns
    snaps = sorted((out / "snapshots").glob("snap_*.npz"))
    assert len(snaps) == 11  # t = 0, every 5 ms to 50 ms
    z = np.load(snaps[-1])
    assert z["positions"].shape == (metrics["n_particles"], 3) and z["surface"].dtype == bool
    assert json.loads((out / "metrics.json").read_text())["time_step"]["criterion"] == "capillary"


def test_solid_rotation_conserves_angular_momentum(tmp_path_factory):
    metrics, f, _ = run(tmp_path_factory, "mps_solid_rotation")
    check_sane(metrics, f)
    L0 = f["Lz"].iloc[0]
    assert (f["Lz"] / L0 - 1).abs().max() < 0.01  # acceptance 3: within 1 % over 50 ms
    assert f["omega_z"].iloc[-1] == pytest.approx(1.0, rel=0.01)  # 1 rev/s, eq. 12
    assert abs(f["H"] - 1).max() < 0.01  # stays a drop (rotational Bond number ~1e-4)


def test_standard_viscosity_loses_the_spin(tmp_path_factory):
    """The article's operator (MPS Laplacian) brakes a freely spinning drop (STUDY 7)."""
    metrics, f, _ = run(tmp_path_factory, "mps_solid_rotation", viscosity_operator="standard")
    assert f["Lz"].iloc[-1] / f["Lz"].iloc[0] < 0.5


def test_spinup_by_prescribed_shear(tmp_path_factory):
    metrics, f, _ = run(tmp_path_factory, "mps_spinup_shear")
    check_sane(metrics, f)
    torque = 8 * math.pi / 3 * 0.01 * A**3  # (8 pi/3) tau0 a^3
    slope, dev = measures.linear_slope(f["t"].to_numpy(), f["Lz"].to_numpy())
    assert slope == pytest.approx(torque, rel=0.03)  # acceptance 4: dL/dt = T within 3 %
    assert dev < 0.01  # linear: no counter-torque bending L(t)
    assert abs(f["Lx"]).max() < 1e-3 * f["Lz"].abs().max()


def test_free_fall(tmp_path_factory):
    metrics, f, _ = run(tmp_path_factory, "mps_free_fall")
    check_sane(metrics, f)
    g = measures.free_fall_acceleration(f["t"].to_numpy(), f["centroid_z"].to_numpy())
    assert g == pytest.approx(-9.8, rel=0.01)  # acceptance 5
    assert abs(f["H"] - f["H"].iloc[0]).max() < 0.005  # shape unchanged (0.5 % in H)
    assert f["max_speed_rel"].max() < 1e-3  # relative to the centroid: a static drop


def test_effects_not_listed_are_not_computed():
    s = scene("mps_static_drop")
    p = parameters_from_scene(s)
    assert p.gravity == (0.0, 0.0, 0.0) and p.air_drag is None
    assert parameters_from_scene(scene("mps_free_fall")).gravity == (0.0, 0.0, -9.8)


def test_unstable_time_step_is_refused():
    s = scene("mps_static_drop", time_step=1e-3)
    with pytest.raises(SceneError, match="numerics.mps.time_step"):
        choose_substeps(s, parameters_from_scene(s), 0.0)
    # no time step given: sub-steps of the 0.2 ms coupling interval below the capillary limit
    s = scene("mps_static_drop", n=12)
    n, dt, which, lim = choose_substeps(s, parameters_from_scene(s), 0.0)
    assert which == "capillary" and dt <= 0.5 * lim["capillary"] and n * dt == pytest.approx(2e-4)


def test_acoustic_effects_need_a_provider(tmp_path):
    d = yaml.safe_load((SCENES / "article_a1p0.yaml").read_text())
    with pytest.raises(SceneError, match="radiation_pressure"):
        run_scene(validate(d), tmp_path)


def _oscillation_table(tmp_path_factory, ns, **mps):
    from levdrop.validation.accuracy_drop import oscillation_table

    runs = {}
    for n in ns:
        metrics, f, _ = run(tmp_path_factory, "mps_l2_oscillation", n, **mps)
        check_sane(metrics, f)
        runs[n] = (f, metrics["n_particles"], metrics["spacing"])
    return oscillation_table(runs, {"density": RHO, "surface_tension": SIGMA, "kinematic_viscosity": NU})


def test_l2_oscillation_converges_to_the_exact_viscous_mode(tmp_path_factory):
    """Acceptance 2 against the exact linear viscous l = 2 mode (validation.viscous_mode.viscous_drop_mode;
    at Oh = 0.089 its decay time is 21 % longer than Lamb's a^2/(5 nu), its period 1.1 %
    longer than Lamb's damped oscillator).  Run with viscous_normal_stress off: with the
    explicit 2 mu du_n/dn on (the default) the errors level off at +2.8 % / -9.6 % instead
    of falling (paper/mps.md §3: the one-sided viscous sum at the surface appears to carry
    that stress already, so adding it counts it twice)."""
    tab = _oscillation_table(tmp_path_factory, (6, 8, 12), viscous_normal_stress=False)
    fine = tab[tab["a_over_l0"] == 12].iloc[0]
    # acceptance 2 at the study's resolution: period within 5 %, decay time within 20 %
    assert abs(fine["period_error"]) < 0.05
    assert abs(fine["decay_time_error"]) < 0.20
    # error falling with the spacing: observed order = least-squares log-log slope over
    # a/6, a/8, a/12 (measured 2.1 for the period, 1.35 for the decay).  Bound 0.5: the
    # fitted errors move by ~0.3 % between fit windows (20 vs 50 ms), which at the a/12
    # period error (0.4 %) alone spans orders 1.3-4; 0.5 is "clearly falling", not a claim
    # of the scheme's order
    h = 1 / tab["a_over_l0"].to_numpy()
    assert measures.convergence_order(h, tab["period_error"].to_numpy()) > 0.5
    assert measures.convergence_order(h, tab["decay_time_error"].to_numpy()) > 0.5


@pytest.mark.slow
def test_long_run_stays_a_drop(tmp_path_factory):
    """500 ms, ten times the article's run, of a deformed drop spinning at 1 rev/s with no field
    and no air: it stays one drop (no NaN, no particle farther than 1.5 a from the centroid), its
    angular momentum L_z stays within 2 % of its start (no torque acts; the pairwise MPS forces
    conserve it) and its volume within 2 %."""
    metrics, f, _ = run(tmp_path_factory, "mps_long_run")
    keep(f)  # for the report's stability figure (pipeline only)
    check_sane(metrics, f)  # 500 ms
    assert (f["Lz"] / f["Lz"].iloc[0] - 1).abs().max() < 0.02
    assert (f["volume"] / f["volume"].iloc[0] - 1).abs().max() < 0.02


class LinearPressure:
    """Surface pressure P = G (z - z_c) on the surface points (z_c their area centroid)."""

    def __init__(self, gradient: float):
        self.gradient = gradient

    def __call__(self, t, surface):
        c = (surface.areas[:, None] * surface.points).sum(axis=0) / surface.areas.sum()
        return self.gradient * (surface.points[:, 2] - c[2]), np.zeros((len(surface.points), 3))


def pressure_force_acceleration(lattice: str, n: int = 6, duration: float = 3e-3, **options) -> float:
    """Centroid acceleration (m/s^2, slope of the mean velocity) of a drop at rest, no
    gravity, under LinearPressure(1e4 Pa/m), over the first ``duration``."""
    from levdrop.fluid.lattice import initial_particles
    from levdrop.fluid.parameters import MPSParameters, stability_limits
    from levdrop.fluid.step import MPSDrop

    params = MPSParameters(
        density=RHO, surface_tension=SIGMA, kinematic_viscosity=NU, particle_spacing=A / n, **options
    )
    x, u = initial_particles((0, 0, 0), A, params.particle_spacing, lattice=lattice)
    drop = MPSDrop(params, x, u)
    steps = math.ceil(duration / (0.5 * min(stability_limits(params, 0.0).values())))
    t, vz = [0.0], [0.0]
    for _ in range(steps):
        drop.step(duration / steps, LinearPressure(1e4))
        t.append(drop.t)
        vz.append(drop.u[:, 2].mean())
    return float(np.polyfit(t, vz, 1)[0])


@pytest.mark.parametrize("lattice", ["ring_shells", "spherical_shells"])
def test_surface_pressure_transmits_its_whole_force(lattice):
    """Divergence theorem: a surface pressure P = G z pushes the drop with -G V e_z, so its
    centroid accelerates at -G/rho (this is how radiation pressure levitates it).
    Measured at a/6: +0.2 % (spiral), +1.0 % (rings) with the default area-consistent
    boundary pressure; 0.88-0.89 of it with the plain difference form."""
    exact = -1e4 / RHO
    # the discrete force is the surface integral over the polyhedron of the surface points
    # (volume 0.75 (l0/a)^2 = 2 % short of N l0^3 at a/6) with vertex normals instead of the
    # polyhedron's area vectors (another O((l0/a)^2)): 3 %
    assert pressure_force_acceleration(lattice) == pytest.approx(exact, rel=0.03)
    if lattice == "ring_shells":
        # the old boundary term carries the pressure with the MPS effective area
        # 2 (D/d0) l0^3 |dvec . n|, 0.90 of the surface at a/6: > 5 % short
        assert pressure_force_acceleration(lattice, boundary_pressure="deficiency") / exact < 0.95
