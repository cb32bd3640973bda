"""The drop stages of the accuracy-vs-cost study (validation.accuracy_drop) on synthetic runs
whose errors are known by construction."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from levdrop.validation import accuracy_drop as ad
from levdrop.validation.accuracy import cheapest_settings
from levdrop.validation.viscous_mode import viscous_drop_mode

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "data" / "scenes" / "mps_l2_oscillation.yaml"
CI = yaml.safe_load((ROOT / "config" / "profiles" / "ci.yaml").read_text())["accuracy"]
A, RHO, SIGMA, NU = 1.0e-3, 1260.0, 63.4e-3, 20.0e-6


def fake_run(d: Path, frame: pd.DataFrame, n=900, spacing=A / 6, wall=10.0, dt=5e-5):
    d.mkdir(parents=True)
    frame.to_csv(d / "timeseries.csv", index=False)
    (d / "metrics.json").write_text(
        json.dumps(
            {
                "wall_seconds": wall,
                "cpu_seconds": 0.8 * wall,
                "n_particles": n,
                "spacing": spacing,
                "time_step": {"dt": dt},
            }
        )
    )
    return d


def test_mps_rows_measure_the_known_period_and_decay_errors(tmp_path):
    mode = viscous_drop_mode(2, A, RHO, SIGMA, NU)
    t = np.linspace(0, 0.025, 500)
    dirs = {}
    for ratio, (fp, fd) in {5: (1.04, 1.10), 6: (1.02, 1.05)}.items():
        T, tau = mode["period"] * fp, mode["decay_time"] * fd
        H = 1 - 0.07 * np.exp(-t / tau) * np.cos(2 * np.pi * t / T)
        frame = pd.DataFrame({"t": t, "H": H, "p_interior": 2 * SIGMA / A * (1 + 0.01 * ratio / 6)})
        dirs[("osc", ratio, 0.5)] = fake_run(tmp_path / f"o{ratio}", frame, wall=ratio)
        dirs[("static", ratio, 0.5)] = fake_run(tmp_path / f"s{ratio}", frame, wall=ratio / 2)
    table = ad.mps_table(SCENE, dirs, CI)
    per = table[(table.knob == "particle_spacing") & (table.reference == "l = 2 period")].set_index("label")[
        "error"
    ]
    assert per["a/5"] == pytest.approx(0.04, abs=2e-3) and per["a/6"] == pytest.approx(0.02, abs=2e-3)
    dec = table[(table.knob == "particle_spacing") & (table.reference == "l = 2 decay time")].set_index(
        "label"
    )["error"]
    assert dec["a/5"] == pytest.approx(0.10, abs=5e-3)
    # the generic summary works on these rows: 3 % period is reached first by a/6
    best = cheapest_settings(table[table.reference == "l = 2 period"], targets=(0.03,))
    assert best["setting"].iloc[0].startswith("a/6")


def test_coupled_rows_against_the_finest_run(tmp_path):
    t = np.linspace(0, 0.005, 51)
    dirs = {}
    alphas = {(5, 0.1): 10.0, (5, 0.2): 10.1, (5, 0.4): 10.5, (4, 0.2): 9.0}
    for (r, dt), alpha in alphas.items():
        frame = pd.DataFrame({"t": t, "omega_z": -alpha * t, "H": 1.2 + 0 * t})
        dirs[(r, dt)] = fake_run(tmp_path / f"c{r}_{dt}", frame)
    table = ad.coupled_table(dirs, CI)
    a = table[table.reference.str.endswith("alpha_L")].set_index("setting")["error"]
    assert a["a/5, 0.2 ms"] == pytest.approx(0.01, rel=1e-6) and a["a/5, 0.4 ms"] == pytest.approx(
        0.05, rel=1e-6
    )
    assert a["a/4, 0.2 ms"] == pytest.approx(
        abs(9.0 / 10.1 - 1), rel=1e-6
    )  # finest spacing series: a/5 at 0.2 ms
    h = table[table.reference.str.endswith(": H")]["error"]
    assert np.allclose(h, 0.0)


def test_a_coupled_points_cost_leaves_out_the_wall_factorisation(tmp_path):
    """The walls are a fixed cost per box (and ~0 from the wall cache): a point's cost is the
    run's time less metrics.json's coupling.wall_factorisation_seconds, cold cache or warm."""
    t = np.linspace(0, 0.005, 51)
    frame = pd.DataFrame({"t": t, "omega_z": -10.0 * t, "H": 1.2 + 0 * t})
    costs = {}
    for cache, walls in (("cold", 5.0), ("warm", 0.4)):
        dirs = {}
        for r, dt in ((5, 0.1), (5, 0.2), (5, 0.4), (4, 0.2)):
            d = fake_run(tmp_path / cache / f"c{r}_{dt}", frame, wall=20.0 + walls)
            m = json.loads((d / "metrics.json").read_text())
            m["cpu_seconds"] = 16.0 + walls
            m["coupling"] = {"wall_factorisation_seconds": walls}
            (d / "metrics.json").write_text(json.dumps(m))
            dirs[(r, dt)] = d
        table = ad.coupled_table(dirs, CI)
        costs[cache] = table[["wall_seconds", "cpu_seconds"]].to_numpy()
    assert np.allclose(costs["cold"], [20.0, 16.0]) and np.allclose(costs["warm"], costs["cold"])


def test_semi_implicit_and_projected_points_become_their_own_series(tmp_path):
    """The profile's mps_semi_implicit points (and its ``projected`` ones: the exact projection,
    fluid/projection.py) run as kinds "semi" and "proj" at fixed steps; each is a series of its
    own knob, its x the step, its errors those built into the fake run."""
    full = yaml.safe_load((ROOT / "config" / "profiles" / "full.yaml").read_text())["accuracy"]
    points = ad.mps_points(full)
    assert ("proj", 12, 2e-4) in points and ("proj", 12, 4e-4) in points and ("semi", 12, 2e-4) in points
    assert ad.mps_run_name("proj", 12, 4e-4) == "proj_a12_dt400us"
    mode = viscous_drop_mode(2, A, RHO, SIGMA, NU)
    t = np.linspace(0, 0.025, 500)
    dirs = {}
    for kind, fd in (("semi", 1.14), ("proj", 1.05)):
        H = 1 - 0.07 * np.exp(-t / (mode["decay_time"] * fd)) * np.cos(2 * np.pi * t / mode["period"])
        frame = pd.DataFrame({"t": t, "H": H, "p_interior": 2 * SIGMA / A})
        dirs[(kind, 12, 2e-4)] = fake_run(tmp_path / kind, frame, dt=2e-4)
    table = ad.mps_table(SCENE, dirs, full)
    dec = table[table.reference == "l = 2 decay time"].set_index("knob")
    assert dec.loc["time_step_semi_implicit", "error"] == pytest.approx(0.14, abs=5e-3)
    assert dec.loc["time_step_projected", "error"] == pytest.approx(0.05, abs=5e-3)
    assert dec.loc["time_step_projected", "x"] == 2e-4
    assert "exact projection (4 iterations)" in dec.loc["time_step_projected", "setting"]
