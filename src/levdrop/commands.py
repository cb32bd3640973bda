"""What the CLI subcommands do (thin glue between the scene, the solvers and the files).

Inputs are checked before any solve, so bad input writes nothing: the scene (at the
edge, ``cli``), the work and memory it asks for (``levdrop.limits``), the input files and
the output paths (``rundir.check_writable``: a path of the wrong kind, a read-only file
system); every output is written atomically (``levdrop.io``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import io
from .limits import Limits, check
from .rundir import check_writable
from .scene import Scene, SceneError

if TYPE_CHECKING:  # pandas is imported where a table is read or written: a refusal needs none
    import pandas as pd

# a --points file is read up to this size (~7 million points of three 12-digit numbers)
MAX_POINTS_BYTES = 256 << 20


class InputError(SceneError):
    """Bad command-line input other than the scene itself."""


def _read_points(path: Path, scene: Scene) -> np.ndarray:
    import pandas as pd

    if path.is_dir():
        raise InputError("--points", f"{path} is a directory; give a CSV file with columns x, y, z")
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise InputError("--points", f"no such file {path}") from None
    if size > MAX_POINTS_BYTES:
        raise InputError("--points", f"{path} is larger than {MAX_POINTS_BYTES} bytes; split it")
    try:
        frame = pd.read_csv(path)
    except FileNotFoundError:
        raise InputError("--points", f"no such file {path}") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, ValueError):
        raise InputError("--points", f"{path} is not a CSV file with columns x, y, z") from None
    except OSError as err:
        raise io.named_os_error(err, path) from None
    missing = [c for c in ("x", "y", "z") if c not in frame.columns]
    if missing:
        raise InputError(
            "--points",
            f"{path} lacks column(s) {', '.join(missing)}; needs x, y, z in metres (has "
            f"{', '.join(map(str, frame.columns))})",
        )
    pts = frame[["x", "y", "z"]].apply(pd.to_numeric, errors="coerce").to_numpy(dtype=float)
    if len(pts) == 0:
        raise InputError("--points", f"{path} has a header but no points; give at least one row x, y, z")
    if not np.all(np.isfinite(pts)):
        raise InputError("--points", f"{path} has non-numeric, empty or non-finite x, y, z values")
    outside = np.any(np.abs(pts) > scene.box.half + 1e-12, axis=1)
    if outside.any():
        i = int(np.argmax(outside))
        raise InputError(
            "--points",
            f"row {i + 2} of {path} ({tuple(pts[i])}) lies outside the box {scene.box.size} m centred on "
            "the origin",
        )
    return pts


def field_command(scene: Scene, drive: str, points_csv: Path, out: Path, limits: Limits | None = None) -> int:
    """``levdrop field``: complex p and u of one drive (scaled to its targets), drop present."""
    import pandas as pd

    scene.drive(drive)  # raises SceneError naming the drive if absent
    check_writable(out, "file")
    pts = _read_points(points_csv, scene)
    check(scene, "field", limits, drive=drive, n_points=len(pts))
    from .acoustics.drop import DropAcoustics

    acoustics = DropAcoustics(scene)
    field = acoustics.field(drive, acoustics.initial_surface())
    p = field.pressure(pts)
    u = field.velocity(pts)
    frame = pd.DataFrame({"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2], "p_re": p.real, "p_im": p.imag})
    for i, ax in enumerate("xyz"):
        frame[f"u{ax}_re"] = u[:, i].real
        frame[f"u{ax}_im"] = u[:, i].imag
    io.write_csv(out, frame)
    print(f"levdrop field: {len(pts)} points of drive {drive} -> {out}", file=sys.stderr)
    return 0


def forces_frame(stresses) -> pd.DataFrame:
    """The surface table of ``levdrop forces`` (README): one row per drop surface point."""
    import pandas as pd

    surface = stresses.surface
    return pd.DataFrame(
        {
            "x": surface.points[:, 0],
            "y": surface.points[:, 1],
            "z": surface.points[:, 2],
            "nx": surface.normals[:, 0],
            "ny": surface.normals[:, 1],
            "nz": surface.normals[:, 2],
            "area": surface.areas,
            "prad": stresses.prad,
            "tau_x": stresses.tau[:, 0],
            "tau_y": stresses.tau[:, 1],
            "tau_z": stresses.tau[:, 2],
        }
    )


def forces_command(scene: Scene, out: Path, limits: Limits | None = None) -> int:
    """``levdrop forces``: P_rad (f1) and tau_R (f2) on the initial drop; net force, torque, alpha."""
    check_writable(out, "file")
    check_writable(out.with_suffix(".json"), "file")
    check(scene, "forces", limits)
    from .acoustics.drop import DropAcoustics
    from .validation.theory import rigid_sphere_inertia

    acoustics = DropAcoustics(scene)
    st = acoustics.stresses(acoustics.initial_surface())
    totals = st.totals(scene.drop.centre)
    inertia = rigid_sphere_inertia(scene.drop.radius, scene.drop.material.density)
    meta = {
        "scene": scene.name,
        "force": np.asarray(totals["force"]),
        "torque": np.asarray(totals["torque"]),
        "alpha": np.asarray(totals["torque"]) / inertia,
        "units": {"force": "N", "torque": "N m", "alpha": "rad/s^2"},
        "inertia": inertia,
        "stages": acoustics.timer.as_dict(),
        "condition_number": {k: f.condition_number for k, f in st.fields.items()},
    }
    io.write_json(out.with_suffix(".json"), meta)
    io.write_csv(out, forces_frame(st))
    print(
        f"levdrop forces: {len(st.surface)} surface points -> {out} and {out.with_suffix('.json')}",
        file=sys.stderr,
    )
    return 0


def run_command(scene: Scene, out: Path, resume: bool = False, limits: Limits | None = None) -> int:
    """``levdrop run``: time integration of the scene (MPS drop; coupled to DPSM when the
    scene lists radiation_pressure / reynolds_shear, ``coupling.run_coupled``)."""
    from .fluid.parameters import check_runnable

    check_runnable(scene)
    check(scene, "run", limits)
    check_writable(out, "dir")
    from .coupling import run_coupled

    run_coupled(scene, out, resume=resume)
    return 0


def equilibrium_command(scene: Scene, out: Path) -> int:
    """``levdrop equilibrium``: the drop's static equilibrium shape and height (``levdrop.equilibrium``)."""
    from .equilibrium import NoEquilibrium, solve_equilibrium

    try:
        result = solve_equilibrium(scene)
    except NoEquilibrium as err:
        raise InputError("drives.f1", f"no static equilibrium for this scene: {err}") from None
    io.write_json(out, result.to_dict())
    print(
        f"levdrop equilibrium: H = {result.H:.4f}, z_eq = {result.z_eq * 1e3:.4f} mm, {result.iterations} "
        f"iterations, {result.dpsm_solves} DPSM solves, {result.seconds:.1f} s -> {out}",
        file=sys.stderr,
    )
    return 0


def export_command(run_dir: Path, out: Path) -> int:
    """``levdrop export``: the run's snapshots as VTK files for ParaView (``levdrop.export``)."""
    from .export import export_vtk

    check_writable(out, "dir")
    try:
        pvd = export_vtk(run_dir, out)
    except ValueError as err:  # no snapshots, or a file that is not a levdrop snapshot
        raise InputError("RUN_DIR", str(err)) from None
    print(f"levdrop export: {run_dir} -> {pvd}", file=sys.stderr)
    return 0
