"""What accuracy costs (results/accuracy/) and the MPS resolution study (results/mps_convergence/).

Each stage writes its table in the shared format of ``validation.accuracy``; the summary
reads them all and writes the cheapest setting per target, the fitted orders beside
theory, the metrics and one error-against-time figure per stage.  ``settings`` is always
the profile's ``accuracy`` section (config/profiles/*.yaml).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import pandas as pd

from .. import io
from ..figures.accuracy import error_time_figure
from ..figures.mps import oscillation_convergence
from ..metrics import Metric, write_metrics
from ..scene import load_scene
from ..validation import accuracy_acoustic as acoustic
from ..validation.accuracy import TARGETS, accuracy_metrics, stage_tables, summarise, with_cost
from ..validation.accuracy_drop import coupled_points, coupled_table, mps_points, mps_table, oscillation_table
from ..validation.measures import convergence_order


def dpsm_walls_outputs(scene_path, table: str | Path, settings: Mapping) -> None:
    """Stage "dpsm_walls": the wall sweeps of ``settings`` on the scene -> ``table`` (CSV)."""
    sweeps = acoustic.sweeps_from_config(settings)
    io.write_csv(table, acoustic.wall_sweep(load_scene(scene_path), sweeps["walls"]))


def dpsm_drop_outputs(scene_path, table: str | Path, settings: Mapping) -> None:
    """Stage "dpsm_drop": the drop sweeps of ``settings`` on the scene -> ``table`` (CSV)."""
    sweeps = acoustic.sweeps_from_config(settings)
    io.write_csv(
        table, acoustic.drop_sweep(load_scene(scene_path), sweeps["drop"], finest=sweeps["drop_finest"])
    )


def kwave_outputs(crosscheck_csv, table: str | Path) -> None:
    """Stage "kwave": the k-Wave rows of the cross-check table -> ``table`` (CSV)."""
    io.write_csv(table, acoustic.kwave_table(crosscheck_csv))


def summary_outputs(
    tables: Sequence[str | Path],
    summary: str | Path,
    orders: str | Path,
    metrics: str | Path,
    figures: Mapping[str, str | Path],
    profile: str,
) -> None:
    """Every stage table -> the cheapest setting per target (``summary``), the convergence fits
    (``orders``), the metrics and, for each stage in ``figures`` ({stage: PNG}), its figure."""
    table = stage_tables(tables)
    summ, fits = summarise(table)
    io.write_csv(summary, summ)
    io.write_csv(orders, fits)
    write_metrics(
        metrics, accuracy_metrics(table, summ, fits), extra={"profile": profile, "targets": list(TARGETS)}
    )
    costed = with_cost(table)  # the figures' time axis is the summary's ranking
    missing = set(table["stage"].unique()) - set(figures)
    if missing:
        raise ValueError(f"summary_outputs: no figure path for stage(s) {', '.join(sorted(missing))}")
    for stage in table["stage"].unique():
        io.save_figure(error_time_figure(costed, stage, cost="cost_seconds"), figures[stage])


def _dirs_by_point(paths, points) -> dict:
    """{point: its run directory} from the runs' metrics.json paths, given in the order of
    ``points`` (a point's run need not be in a directory named after it: the coupled point that
    is a radius-sweep run to the last bit is read from the sweep, workflow/rules/accuracy.smk)."""
    paths, points = list(paths), list(points)
    if len(paths) != len(points):
        raise ValueError(f"{len(paths)} runs for {len(points)} points: one run per point, in their order")
    return {point: Path(path).parent for point, path in zip(points, paths)}


def drop_tables_outputs(
    scene_osc,
    mps_runs: Sequence[str | Path],
    coupled_runs: Sequence[str | Path],
    mps_csv: str | Path,
    coupled_csv: str | Path,
    settings: Mapping,
) -> None:
    """The stage tables "mps" and "coupled" from their runs (each run's metrics.json path, in the
    order of ``mps_points(settings)`` and ``coupled_points(settings)``)."""
    mps_dirs = _dirs_by_point(mps_runs, mps_points(settings))
    coupled_dirs = _dirs_by_point(coupled_runs, coupled_points(settings))
    io.write_csv(mps_csv, mps_table(scene_osc, mps_dirs, settings))
    io.write_csv(coupled_csv, coupled_table(coupled_dirs, settings))


def mps_convergence_outputs(
    scene_path, run_dirs, spacings, fig: str | Path, table: str | Path, metrics: str | Path
) -> list[Metric]:
    """The l = 2 resolution study from finished runs of ``scene_path`` (one run directory per
    entry of ``spacings``, m, one of them a/12): figure, table and metrics
    (l2_period_error_a12, l2_decay_error_a12: the a/12 run against the exact viscous mode;
    l2_period_order, l2_decay_order: log-log slopes of |error| against l0 over all runs)."""
    run_dirs, spacings = list(run_dirs), list(spacings)
    if len(run_dirs) != len(spacings) or len(run_dirs) < 2:
        raise ValueError("mps_convergence_outputs: need one run directory per spacing, at least two")
    scene = load_scene(scene_path)
    radius = scene.drop.radius
    mat = scene.drop.material
    material = {
        "density": mat.density,
        "surface_tension": mat.surface_tension,
        "kinematic_viscosity": mat.kinematic_viscosity,
    }
    runs = {}
    for d, sp in zip(run_dirs, spacings):
        d = Path(d)
        info = io.read_json(d / "metrics.json")
        if not math.isclose(info["spacing"], sp, rel_tol=1e-6):
            raise ValueError(f"mps_convergence_outputs: {d} ran at spacing {info['spacing']}, not {sp}")
        runs[int(round(radius / sp))] = (pd.read_csv(d / "timeseries.csv"), info["n_particles"], sp)
    if 12 not in runs:
        raise ValueError("mps_convergence_outputs: the study needs a run at spacing a/12")
    tab = oscillation_table(runs, material)
    io.save_figure(oscillation_convergence(runs, material, tab), fig)
    io.write_csv(table, tab)
    h = 1 / tab["a_over_l0"].to_numpy()
    row = tab[tab["a_over_l0"] == 12].iloc[0]
    note = "fit of H(t) (t > 0) to a damped cosine; reference: exact linear viscous l = 2 mode at a_eq"
    out = [
        Metric(
            "l2_period_error_a12",
            float(row["period_error"]),
            "1",
            "mps_convergence",
            None,
            0.0,
            note + f"; vs Lamb {row['period_error_lamb']:+.4f}",
        ),
        Metric(
            "l2_decay_error_a12",
            float(row["decay_time_error"]),
            "1",
            "mps_convergence",
            None,
            0.0,
            note + f"; vs Lamb {row['decay_time_error_lamb']:+.4f}",
        ),
        Metric(
            "l2_period_order",
            convergence_order(h, tab["period_error"].to_numpy()),
            "1",
            "mps_convergence",
            None,
            None,
            "least-squares slope of log|period error| vs log l0",
        ),
        Metric(
            "l2_decay_order",
            convergence_order(h, tab["decay_time_error"].to_numpy()),
            "1",
            "mps_convergence",
            None,
            None,
            "least-squares slope of log|decay-time error| vs log l0",
        ),
    ]
    write_metrics(metrics, out, extra={"a_over_l0": tab["a_over_l0"].tolist(), "scene": str(scene_path)})
    return out
