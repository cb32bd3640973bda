"""The `levdrop` command line (README, "Command line"): outputs, units, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from levdrop.acoustics.dpsm import solve_scene_drive
from levdrop.acoustics.drop import drop_solve_calls
from levdrop.cli import main
from levdrop.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
ARTICLE = ROOT / "data" / "scenes" / "article_a1p0.yaml"


@pytest.fixture(scope="module")
def coarse_scene(tmp_path_factory) -> Path:
    """The article scene with coarse walls (8 mm) so the CLI runs in seconds; physics unchanged."""
    d = yaml.safe_load(ARTICLE.read_text())
    d["numerics"]["dpsm"]["wall_source_spacing"] = 8e-3
    d["name"] = "coarse"
    p = tmp_path_factory.mktemp("scene") / "coarse.yaml"
    p.write_text(yaml.safe_dump(d))
    return p


def test_field_command_columns_and_values(coarse_scene, tmp_path):
    pts = pd.DataFrame({"x": [0.0, 0.01, -0.02], "y": [0.0, 0.0, 0.015], "z": [-0.0045, 0.004, 0.0]})
    src = tmp_path / "in.csv"
    pts.to_csv(src, index=False)
    out = tmp_path / "out.csv"
    assert main(["field", str(coarse_scene), "--drive", "f1", "--points", str(src), "--out", str(out)]) == 0
    got = pd.read_csv(out)
    assert list(got.columns) == [
        "x",
        "y",
        "z",
        "p_re",
        "p_im",
        "ux_re",
        "ux_im",
        "uy_re",
        "uy_im",
        "uz_re",
        "uz_im",
    ]
    # The CLI is plumbing: it must return exactly the library's field of the scene's drive with
    # the scene's drop (accuracy itself is tested in test_dpsm.py), to CSV round-off (10 digits).
    scene = load_scene(coarse_scene)
    lib = solve_scene_drive(scene, "f1")
    P = pts.to_numpy()
    assert np.allclose(got.p_re + 1j * got.p_im, lib.pressure(P), rtol=1e-8, atol=0)
    u = lib.velocity(P)
    for i, ax in enumerate("xyz"):
        assert np.allclose(
            got[f"u{ax}_re"] + 1j * got[f"u{ax}_im"], u[:, i], rtol=1e-8, atol=1e-12 * np.abs(u).max()
        )
    # the drive is scaled to its target: |p| near the antinode z = -4.7 mm is close to 3.6 kPa
    assert 3000 < abs(lib.pressure(np.array([[0.0, 0.0, -4.72e-3]]))[0]) < 4200


def test_forces_command_outputs(coarse_scene, tmp_path):
    out = tmp_path / "forces.csv"
    assert main(["forces", str(coarse_scene), "--out", str(out)]) == 0
    table = pd.read_csv(out)
    for col in ["x", "y", "z", "nx", "ny", "nz", "prad", "tau_x", "tau_y", "tau_z"]:
        assert col in table.columns
    meta = json.loads(out.with_suffix(".json").read_text())
    for key in ("force", "torque", "alpha"):
        assert len(meta[key]) == 3 and all(np.isfinite(meta[key]))
    # the f2 field spins the drop about -z (article; scene phase +90 deg on y-)
    assert meta["alpha"][2] < 0
    # levitation: the f1 radiation force on the drop 1.5 mm below the node points up
    assert meta["force"][2] > 0
    assert set(meta["stages"]) >= {"dpsm_walls_f1", "dpsm_walls_f2"}
    assert drop_solve_calls(meta["stages"]) == {"f1": 1, "f2": 1}  # in turn or side by side


@pytest.mark.parametrize(
    "content,word",
    [
        ("a,b\n1,2\n", "lacks column"),
        ("x,y,z\n0,0,1.0\n", "outside the box"),
        ("x,y,z\n0,zero,0\n", "non-numeric"),
    ],
)
def test_field_bad_points_exit_2(coarse_scene, tmp_path, content, word):
    src = tmp_path / "in.csv"
    src.write_text(content)
    out = tmp_path / "o" / "out.csv"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "levdrop.cli",
            "field",
            str(coarse_scene),
            "--drive",
            "f1",
            "--points",
            str(src),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2, r.stderr
    assert (
        r.stderr.startswith("levdrop: error: --points:") and word in r.stderr and "Traceback" not in r.stderr
    )
    assert not out.parent.exists()


def test_field_unknown_drive_exit_2(coarse_scene, tmp_path, capsys):
    src = tmp_path / "in.csv"
    src.write_text("x,y,z\n0,0,0\n")
    assert (
        main(
            [
                "field",
                str(coarse_scene),
                "--drive",
                "f3",
                "--points",
                str(src),
                "--out",
                str(tmp_path / "o.csv"),
            ]
        )
        == 2
    )
    assert "drives.f3" in capsys.readouterr().err
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["validate", "data/scenes/mps_static_drop.yaml"],
        ["run", "data/scenes/mps_static_drop.yaml", "--out", "{out}", "--set", "numerics.end_time=100"],
        ["run", "data/scenes/mps_static_drop.yaml", "--out", "{out}", "--set", "numerics.mps.time_step=1"],
    ],
    ids=["validate", "steps_limit", "unstable_step"],
)
def test_validation_and_the_work_limits_import_no_solver(argv, tmp_path):
    """`levdrop validate` and a refusal by the work limits or the step's stability limit build
    the MPS parameters and the time step from the scene alone (``fluid.parameters``): in a fresh
    interpreter they import neither numba nor scipy nor pandas, whose imports took ~0.65 s of
    the 1.1 s such a refusal used to take (0.45-0.5 s now)."""
    args = [a.replace("{out}", str(tmp_path / "run")) for a in argv]
    code = (
        "import sys\n"
        "from levdrop.cli import main\n"
        f"rc = main({args!r})\n"
        "heavy = sorted(m for m in ('numba', 'scipy', 'pandas') if m in sys.modules)\n"
        "print(rc, ','.join(heavy) or '-')\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=Path(__file__).parents[1]
    )
    rc, heavy = res.stdout.splitlines()[-1].split()
    assert (int(rc), heavy) == (0 if argv[0] == "validate" else 2, "-"), res.stderr
    assert not (tmp_path / "run").exists()
