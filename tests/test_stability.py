"""Hard cases that must stay numerically stable (issue 6, part 2).

Each case says what physics expects and checks it, besides finite fields, bounded energy,
volume bounds and solver diagnostics — or a clear, early refusal.  CI resolution: MPS a/6
(~900 particles), DPSM walls at 6 mm cells where only the drop matters; runs of a few
milliseconds.  The heavier cases are marked slow: the pipeline runs them (rule
stability_suite, with the 500 ms run tests/test_mps_drop.py::test_long_run_stays_a_drop) and
reports each case with its outcome; the refusal of a too-large explicit step is checked here
at the CLI.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from keep_series import keep

from levdrop.acoustics.dpsm import COND_LIMIT
from levdrop.acoustics.drop import DropAcoustics
from levdrop.cli import main
from levdrop.coupling import run_coupled
from levdrop.errors import RunStopped
from levdrop.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"
A = 1.0e-3
CI = {"numerics.mps.particle_spacing": A / 6, "numerics.dpsm.wall_source_spacing": 6.0e-3}


def scene(name, **over):
    return load_scene(SCENES / f"{name}.yaml", {**CI, **over})


def run(tmp_path, name, **over):
    s = scene(name, **over)
    out = tmp_path / name
    metrics = run_coupled(s, out, progress=False)
    ts = pd.read_csv(out / "timeseries.csv")
    keep(ts)  # for the report's stability figure (pipeline only)
    return s, metrics, ts


def rigid_stresses(**over):
    """Net force, condition numbers and the P_rad field of the rigid initial drop."""
    s = load_scene(SCENES / "initial_stress_only.yaml", over)
    ac = DropAcoustics(s)
    st = ac.stresses(ac.initial_surface())
    cond = {k: max(f.condition_numbers.values()) for k, f in st.fields.items()}
    return st.totals(np.asarray(s.drop.centre))["force"], cond, st


@pytest.fixture(scope="module")
def reference_force():
    force, cond, _ = rigid_stresses(**{"numerics.dpsm.wall_source_spacing": 6.0e-3})
    return force


# ------------------------------------------------------------------ acoustics
def test_lossless_drive_exactly_on_resonance(reference_force):
    """On the lossless 3rd-order cavity resonance (f = 3c/(2 L_z)) the continuous problem has
    no finite solution; the discretised cavity is detuned by its own error, so DPSM stays
    finite with a moderate condition number and says so (a warning).  Every face is scaled to
    its mode's target amplitude, so the levitation force stays that of the lossy model: the
    lossy field differs from the mode by O(loss) ~ 1e-3 and the resonance's mode shape by the
    discretisation error of the 6 mm walls (~3 %, coupled_smoke.yaml): 10 % bound."""
    f_res = 3 * 340.0 / (2 * 0.0283)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        force, cond, _ = rigid_stresses(
            **{
                "medium.loss_factor": 0.0,
                "drives.f1.frequency": f_res,
                "numerics.dpsm.wall_source_spacing": 6.0e-3,
            }
        )
    assert np.all(np.isfinite(force)) and cond["f1"] < COND_LIMIT
    assert any("cavity mode 3 along z" in str(w.message) for w in caught)
    assert abs(force[2] / reference_force[2] - 1) < 0.10


@pytest.mark.slow
def test_wall_sources_far_from_the_walls_stay_accurate(reference_force):
    """Sources 14 mm behind a 4 mm grid (3.5 spacings): the matrix is ill-conditioned (the
    sources' fields are smooth and nearly dependent) but far below the refusal limit, and the
    solution is still right: the force within 3 % of the 6 mm-wall reference (its own error)."""
    force, cond, _ = rigid_stresses(
        **{"numerics.dpsm.wall_source_offset": 14.0e-3, "numerics.dpsm.wall_source_spacing": 4.0e-3}
    )
    assert 1e6 < cond["f1"] < COND_LIMIT and np.all(np.isfinite(force))
    assert abs(force[2] / reference_force[2] - 1) < 0.03


def test_wall_sources_too_close_are_inaccurate_not_unstable(reference_force):
    """Sources 0.5 mm behind a 6 mm grid (0.08 spacings): well conditioned, finite, but each
    source only controls its own point and the wall between points leaks (the lattice-ripple
    admittance, paper/dpsm.md): the field is wrong by tens of per cent.  The empty-box check
    (study check 1) is what flags it: its error exceeds 10 % here against 0.5 % at the
    defaults."""
    from levdrop.validation.initial_stress import empty_box_error

    force, cond, _ = rigid_stresses(
        **{"numerics.dpsm.wall_source_offset": 0.5e-3, "numerics.dpsm.wall_source_spacing": 6.0e-3}
    )
    assert np.all(np.isfinite(force)) and cond["f1"] < 1e5
    s = load_scene(
        SCENES / "initial_stress_only.yaml",
        {"numerics.dpsm.wall_source_offset": 0.5e-3, "numerics.dpsm.wall_source_spacing": 6.0e-3},
    )
    assert empty_box_error(s, "f1")["error"] > 0.10


# ------------------------------------------------------------------ drop size
@pytest.mark.parametrize("radius", [0.3e-3, 2.0e-3])
def test_small_and_large_drop(tmp_path, radius):
    """a = 0.3 mm (ka = 0.1) and a = 2 mm (ka = 0.67): the coupled run stays finite, keeps its
    volume (1 %), its sources inside, and the drop moves the way the net force says: up, since
    at the start height the radiation force exceeds the weight for both (F/W > 1, validation.levitation)."""
    s, m, ts = run(
        tmp_path,
        "article_a1p0",
        **{
            "drop.radius": radius,
            "numerics.mps.particle_spacing": radius / 6,
            "numerics.end_time": 1.0e-3,
            "numerics.snapshot_interval": 1.0e-3,
        },
    )
    assert m["finite"] and abs(m["volume_change"]) < 0.01
    assert m["coupling"]["min_source_clearance"] >= 0.9
    assert ts["velocity_z"].iloc[-1] > 0


# ------------------------------------------------------------------ amplitude
@pytest.mark.slow
def test_strong_flattening_stays_stable(tmp_path):
    """f1 at 5 kPa (P_rad x 1.9): the drop flattens well beyond the study's H ~ 1.2 but stays one
    drop; kinetic energy stays below the work the acoustic stress can do on it, ~ P_rad a^3
    (~1e-7 J); volume within 5 % (see the bound's comment)."""
    s, m, ts = run(
        tmp_path,
        "levitation_only",
        **{
            "drives.f1.faces.0.amplitude": 5000.0,
            "numerics.end_time": 8.0e-3,
            "numerics.snapshot_interval": 4.0e-3,
        },
    )
    assert 1.3 < ts["H"].max() < s.numerics.max_aspect_ratio
    # Volume: 5 %, not the 1 % of gentle runs.  The measured volume is the polyhedron of the
    # surface points, l0/2 outside the particle centres; a drop flattened to H = 2 has 9.5 %
    # more area (oblate spheroid), which alone reads as +(l0/2) dA / V = +2.4 % at a/6, and
    # MPS at a/6 compresses under the stretching (measured max +4.2 % at H = 2, +1.6 % at the
    # end).  A known shortfall at this resolution (paper/mps.md); the study's runs stay at 1 %.
    assert m["finite"] and m["max_volume_change"] < 0.05
    assert ts["kinetic_energy"].max() < 100 * 1e-9  # 100 Pa x (1 mm)^3 = 1e-7 J


@pytest.mark.slow
def test_beyond_break_up_stops_with_last_good_state(tmp_path, capsys):
    """f1 at 7.2 kPa (P_rad x 4, ~4x the Laplace pressure): no static shape holds the drop; it
    flattens into a sheet past H = 3.  The run stops with a one-line reason (exit 3), the last
    good state saved as a snapshot, no NaN anywhere, and no outputs that look complete."""
    out = tmp_path / "r"
    args = ["run", str(SCENES / "levitation_only.yaml"), "--out", str(out)]
    for k, v in {**CI, "drives.f1.faces.0.amplitude": 7200.0, "numerics.end_time": 0.02}.items():
        args += ["--set", f"{k}={json.dumps(v)}"]
    assert main(args) == 3
    err = capsys.readouterr().err.strip().splitlines()  # progress lines, then the one-line reason
    assert "run stopped" in err[-1] and "last good state" in err[-1] and "H = " in err[-1]
    stop = json.loads((out / "stopped.json").read_text())
    assert stop["kind"] == "DropBreakup"
    snap = np.load(stop["snapshot"])
    assert np.all(np.isfinite(snap["positions"])) and np.all(np.isfinite(snap["velocity"]))
    partial = pd.read_csv(out / "timeseries.partial.csv")
    keep(partial)
    assert np.all(np.isfinite(partial[["H", "volume", "kinetic_energy"]].to_numpy()))
    assert partial["t"].iloc[-1] == pytest.approx(float(snap["t"]))
    assert not (out / "timeseries.csv").exists() and not (out / "metrics.json").exists()
    with pytest.raises(RunStopped):
        run_coupled(
            load_scene(
                SCENES / "levitation_only.yaml",
                {**CI, "drives.f1.faces.0.amplitude": 7200.0, "numerics.end_time": 0.02},
            ),
            tmp_path / "r2",
            progress=False,
        )


# ------------------------------------------------------------------ viscosity
def l2_surface_energy(s, eps=0.05):
    """Excess surface energy of r = a (1 + eps P2): sigma 4 pi a^2 (l-1)(l+2)/(2(2l+1)) eps^2
    = sigma 4 pi a^2 0.4 eps^2 (Lamb; small eps)."""
    return s.drop.material.surface_tension * 4 * math.pi * s.drop.radius**2 * 0.4 * eps**2


def test_water_like_viscosity(tmp_path):
    """1 cSt: the l = 2 oscillation barely decays (decay time a^2/(5 nu) = 200 ms); the energy
    stays bounded by the initial surface energy (kinetic energy never exceeds it: 10 % margin
    for the O(eps^3) terms of the energy and the lattice's own surface energy)."""
    s, m, ts = run(
        tmp_path,
        "mps_l2_oscillation",
        **{"drop.material.kinematic_viscosity": 1.0e-6, "numerics.end_time": 12.0e-3},
    )
    e0 = l2_surface_energy(s)
    assert m["finite"] and ts["kinetic_energy"].max() < 1.1 * e0
    assert ts["kinetic_energy"].max() > 0.3 * e0  # it does oscillate (energy goes into motion)
    assert abs(m["volume_change"]) < 0.01


@pytest.mark.slow
def test_very_viscous_drop(tmp_path):
    """1000 cSt: Ohnesorge number mu/sqrt(rho sigma a) = 3.5, overdamped: the deformation
    creeps back without overshoot (H decreases monotonically towards 1 and never goes below
    it by more than the lattice noise); the explicit viscous limit sets the step."""
    s, m, ts = run(
        tmp_path,
        "mps_l2_oscillation",
        **{"drop.material.kinematic_viscosity": 1.0e-3, "numerics.end_time": 4.0e-3},
    )
    assert m["time_step"]["criterion"] == "viscous"
    dev = np.abs(ts["H"].to_numpy() - 1.0)  # the prolate start (H < 1) creeps back to round
    assert dev[-1] < dev[0]
    assert np.all(np.diff(dev) < 1e-4)  # monotone: no overshoot, up to round-off of the moments
    assert m["finite"] and abs(m["volume_change"]) < 0.01


# ------------------------------------------------------------------ time step, start, spin
def test_time_step_above_the_limit_is_refused_at_the_cli(tmp_path, capsys):
    out = tmp_path / "r"
    assert (
        main(
            [
                "run",
                str(SCENES / "mps_static_drop.yaml"),
                "--out",
                str(out),
                "--set",
                "numerics.mps.time_step=1e-3",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "numerics.mps.time_step" in err and len(err.strip().splitlines()) == 1
    assert not (out / "timeseries.csv").exists()


@pytest.mark.parametrize("z_start", [-2.2e-3, -0.3e-3, -4.0e-3])
def test_drop_far_from_its_levitation_height(tmp_path, z_start):
    """Released ~1 mm below, ~1 mm above, and 2.8 mm below the force-balance height
    (z_eq = -1.24 mm): the drop must accelerate the way the net force F_z - m g says, with
    F_z the DPSM radiation force on the rigid sphere at that height (validation.levitation; an
    independent solve).  Below the trap's strongest point (~-2.4 mm, where sin 2kz peaks) the
    force falls off again: from -4 mm the drop falls out of the trap.  Finite, volume 1 %."""
    from levdrop.validation.levitation import levitation_force

    s, m, ts = run(
        tmp_path,
        "levitation_only",
        **{
            "drop.centre": [0.0, 0.0, z_start],
            "numerics.end_time": 2.0e-3,
            "numerics.snapshot_interval": 2.0e-3,
        },
    )
    weight = s.drop.material.density * 4 / 3 * math.pi * s.drop.radius**3 * s.gravity
    net = levitation_force(s, z_start) - weight
    assert abs(net) > 0.1 * weight  # the start is far from the balance
    assert np.sign(ts["velocity_z"].iloc[-1]) == np.sign(net)
    assert m["finite"] and abs(m["volume_change"]) < 0.01


def test_fast_spin(tmp_path):
    """Spinning at 6 rev/s (rim speed 38 mm/s, ten times the study's at 50 ms): angular momentum
    conserved within 1 % (no torque), and the drop stays nearly round: the rotational Bond
    number rho Omega^2 a^3 / sigma = 0.028 flattens it by O(1 %) (Chandrasekhar 1965)."""
    omega = 2 * math.pi * 6.0
    s, m, ts = run(
        tmp_path,
        "mps_solid_rotation",
        **{"drop.initial.spin": [0.0, 0.0, omega], "numerics.end_time": 10.0e-3},
    )
    L = ts["Lz"].to_numpy()
    assert abs(L[-1] / L[0] - 1) < 0.01
    assert ts["H"].max() < 1.05 and m["finite"] and m["max_radius_max"] < 1.3 * s.drop.radius


def test_spinning_drop_beyond_the_two_lobed_bifurcation(tmp_path):
    """The spinning-drop study's fastest case (issue 14; paper/rotating.md): a drop started as the
    study starts its points, at the equilibrium of Sigma = 0.33 (406 rad/s, 65 rev/s, rim speed
    0.45 m/s), just above the two-lobed bifurcation (0.3135), seeded with a 3 % two-lobed shape,
    20 ms at a/6.  There the lobes grow only secularly (~8 1/s at 20 cSt, paper section 8): in 20
    ms the drop stays one, spinning drop.  Expected: L conserved to round-off (the study scene's
    torque-free boundary pressure; the issue asks 0.5 %, the plain normal_area lost 2.3 % here),
    finite, flattened (H > 1.2; the theory's H_moments 1.47, the MPS drop is rounder,
    section 13), one connected drop within 1.5 equatorial radii.  (Spun up from a sphere at
    Sigma0 = 0.55 instead, the violent first oscillation, H 1.0 -> 1.8, costs 1.5 % of L at a/6
    and 0.76 % at a/8 with the plain normal_area boundary pressure: section 15.)"""
    from levdrop.validation import rotating_study as rs

    keys = {"drop.initial.deformation_m2": 0.03, "drop.material.kinematic_viscosity": 2.0e-5}
    row = rs.run_point(0.33, 6, tmp_path / "spin", end_time=20.0e-3, overrides=keys)
    ts = pd.read_csv(tmp_path / "spin" / "timeseries.csv")
    keep(ts)
    m = json.loads((tmp_path / "spin" / "metrics.json").read_text())
    assert row["L_drift"] < 1e-9
    assert m["finite"] and ts["H"].iloc[-1] > 1.2
    assert m["max_radius_max"] < 1.5 * 1.2 * A  # the equator of the settled shape is ~1.2 a
