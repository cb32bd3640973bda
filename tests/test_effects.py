"""Only the effects a scene calls for are computed (issue 6, part 3).

The shipped effects-only scenes, cut to two coupling intervals at CI resolution (a/6
particles, 6 mm DPSM wall cells): each run records which stages ran; removing an effect
removes its stage, and changes only what that effect drives.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from levdrop.acoustics.drop import DROP_STAGE, drop_solve_calls
from levdrop.cli import main
from levdrop.coupling import run_coupled
from levdrop.scene import SceneError, load_scene

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"
COARSE = {
    "numerics.mps.particle_spacing": 1.0e-3 / 6,
    "numerics.dpsm.wall_source_spacing": 6.0e-3,
    "numerics.end_time": 4.0e-4,
    "numerics.snapshot_interval": 4.0e-4,
}


def run(tmp_path, name, **extra):
    scene = load_scene(SCENES / f"{name}.yaml", {**COARSE, **extra})
    out = tmp_path / name
    metrics = run_coupled(scene, out, progress=False)
    return metrics, pd.read_csv(out / "timeseries.csv")


def acoustic_stages(metrics):
    """The acoustic stages that ran, each drive's drop re-solve by its own name (dpsm_drop_f1 and
    dpsm_drop_f2 also when both were re-solved side by side, ``acoustics.drop.drop_solve_calls``)."""
    st = metrics["stages"]
    out = {k for k in st if not k.startswith(("mps_", DROP_STAGE))}
    return out | {DROP_STAGE + drive for drive in drop_solve_calls(st)}


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    return run(tmp_path_factory.mktemp("full"), "article_a1p0")


def test_full_scene_runs_both_drives(full):
    metrics, _ = full
    st = acoustic_stages(metrics)
    assert {"dpsm_drop_f1", "dpsm_drop_f2", "radiation_pressure", "reynolds_shear"} <= st
    assert {"mps_neighbours", "mps_ppe"} <= set(metrics["stages"])


def test_spinup_only_solves_no_levitation_field(tmp_path, full):
    metrics, ts = run(tmp_path, "spinup_only")
    st = acoustic_stages(metrics)
    assert "dpsm_drop_f2" in st and "reynolds_shear" in st
    assert not any("f1" in k for k in st) and "radiation_pressure" not in st
    # the shear still spins the drop about -z (same sign as in the full scene)
    assert ts["Lz"].iloc[-1] < 0 and full[1]["Lz"].iloc[-1] < 0


def test_levitation_only_solves_no_rotation_field_and_does_not_spin(tmp_path, full):
    metrics, ts = run(tmp_path, "levitation_only")
    st = acoustic_stages(metrics)
    assert "dpsm_drop_f1" in st and "radiation_pressure" in st
    assert not any("f2" in k for k in st) and "reynolds_shear" not in st
    # without tau_R nothing spins the drop: |Lz| is orders below the full scene's
    assert abs(ts["Lz"].iloc[-1]) < 1e-3 * abs(full[1]["Lz"].iloc[-1])
    # and removing the shear changes only the spin: the levitation (centroid motion, shape) is
    # driven by P_rad and gravity; the shear's force is ~1e-4 of the weight over 0.4 ms
    full_ts = full[1]
    dz = abs(ts["centroid_z"].iloc[-1] - full_ts["centroid_z"].iloc[-1])
    assert dz < 1e-3 * abs(full_ts["centroid_z"].iloc[-1] - full_ts["centroid_z"].iloc[0]) + 1e-12
    assert abs(ts["H"].iloc[-1] - full_ts["H"].iloc[-1]) < 1e-4


def test_free_drop_has_no_acoustics(tmp_path):
    metrics, _ = run(tmp_path, "mps_l2_oscillation", **{"numerics.mps.particle_spacing": 1.0e-3 / 6})
    assert acoustic_stages(metrics) == set() and "mps_ppe" in metrics["stages"]


def test_rigid_drop_is_not_time_stepped(tmp_path, capsys):
    """initial_stress_only: a rigid drop; `levdrop forces` computes its stresses (DPSM only),
    `levdrop run` refuses it in one line before any solver work."""
    scene = load_scene(SCENES / "initial_stress_only.yaml", COARSE)
    with pytest.raises(SceneError, match="drop.model"):
        run_coupled(scene, tmp_path / "r", progress=False)
    assert not (tmp_path / "r").exists()
    assert main(["run", str(SCENES / "initial_stress_only.yaml"), "--out", str(tmp_path / "r")]) == 2
    assert "drop.model" in capsys.readouterr().err
    out = tmp_path / "f.csv"
    assert (
        main(
            [
                "forces",
                str(SCENES / "initial_stress_only.yaml"),
                "--out",
                str(out),
                "--set",
                "numerics.dpsm.wall_source_spacing=6.0e-3",
            ]
        )
        == 0
    )
    f = pd.read_csv(out)
    assert (
        np.all(np.isfinite(f[["prad", "tau_x", "tau_y", "tau_z"]].to_numpy())) and f["prad"].abs().max() > 1.0
    )


def test_no_surface_tension_no_curvature(tmp_path):
    """Without surface_tension the capillary pressure and the curvature fit are skipped (the
    stage mps_curvature is absent); the run is otherwise the same kind of run."""
    base = {
        "numerics.mps.particle_spacing": 1.0e-3 / 6,
        "numerics.end_time": 4.0e-4,
        "numerics.snapshot_interval": 4.0e-4,
    }
    with_st = run_coupled(
        load_scene(SCENES / "mps_l2_oscillation.yaml", base), tmp_path / "a", progress=False
    )
    without = run_coupled(
        load_scene(SCENES / "mps_l2_oscillation.yaml", {**base, "effects": ["viscosity"]}),
        tmp_path / "b",
        progress=False,
    )
    assert "mps_curvature" in with_st["stages"] and "mps_curvature" not in without["stages"]
    assert {"mps_neighbours", "mps_surface", "mps_ppe"} <= set(without["stages"])
    assert without["finite"] and abs(without["volume_change"]) < 0.01
    # with no capillary pressure nothing pulls the deformed drop round: its interior pressure
    # stays near zero, against 2 sigma / a = 127 Pa with surface tension
    a = pd.read_csv(tmp_path / "a" / "timeseries.csv")["p_interior"].iloc[-1]
    b = pd.read_csv(tmp_path / "b" / "timeseries.csv")["p_interior"].iloc[-1]
    assert a > 100.0 and abs(b) < 10.0
