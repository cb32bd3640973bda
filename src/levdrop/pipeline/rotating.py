"""The spinning-drop study in the pipeline (issue 14; results/rotating/, behind `--config rotating=true`).

``rotating_point`` runs one point of ``validation.rotating_study`` (a free drop started at the
theory's equilibrium spheroid and spin at the rotational Bond number Sigma0, spacing a / ratio)
and writes its judged row; ``rotating_outputs`` gathers the rows into the study's table (with
each run's cost: steps and wall seconds), its metrics and the figure H against Sigma (theory
curve, the MPS points at each spacing, the two-lobed bifurcation).  What the metrics compare:
the settled H - 1 against the theory's second-moment H - 1 at the run's own settled Sigma
(paper/rotating.md section 13), and the drift of the angular momentum L.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from .. import io
from ..figures.rotating import aspect_ratio_figure, lobe_growth_figure, lobes_long_figure
from ..metrics import Metric, write_metrics

# the theory curve of the figure: Sigma from 0 to just past the bifurcation (0.3135)
CURVE_BONDS = np.linspace(0.0, 0.36, 37)


def point_tag(bond: float, ratio: float) -> str:
    """The metric and file suffix of a point: s0.2_a12."""
    return f"s{bond:g}_a{ratio:g}"


def rotating_point(
    bond: float, ratio: float, end_time: float | None, run_dir, row_json, seed: float = 0.0
) -> dict:
    """One point of the study: the run into ``run_dir``, its judged row into ``row_json``; with
    ``seed`` the two-lobed shape (drop.initial.deformation_m2) is seeded and judged too."""
    from ..validation.rotating_study import run_point

    overrides = {"drop.initial.deformation_m2": float(seed)} if seed else None
    row = run_point(float(bond), float(ratio), run_dir, end_time, progress=True, overrides=overrides)
    # complex lobe rates (only with a two-lobed seed) as two real numbers
    row = {k: ([v.real, v.imag] if isinstance(v, complex) else v) for k, v in row.items()}
    io.write_json(row_json, row)
    return row


def study_table(row_jsons: Sequence[str | Path]) -> pd.DataFrame:
    """The rows of the points, ordered by Sigma0 and spacing."""
    rows = [io.read_json(p) for p in row_jsons]
    if not rows:
        raise ValueError("the spinning-drop study has no points (profile rotating.bonds / ratios)")
    for r in rows:  # a row written before the study recorded its CPU time or the series' H
        r.setdefault("cpu_seconds", math.nan)
        r.setdefault("H_series", r["H"])
    cols = [
        "bond",
        "spacing_ratio",
        "particles",
        "bond_settled",
        "H",
        "H_series",
        "H_theory",
        "H_minus_1_error",
        "H_spread",
        "L_drift",
        "volume_change",
        "finite",
        "steps",
        "wall_seconds",
        "cpu_seconds",
    ]
    return pd.DataFrame(rows)[cols].sort_values(["bond", "spacing_ratio"]).reset_index(drop=True)


def convergence_orders(table: pd.DataFrame) -> pd.DataFrame:
    """The local order of the H - 1 error between consecutive spacings at each Sigma0:
    log(e_coarse / e_fine) / log(ratio_fine / ratio_coarse) (NaN where an error changes sign)."""
    out = []
    for bond, g in table.groupby("bond"):
        g = g.sort_values("spacing_ratio")
        for (_, c), (_, f) in zip(g.iloc[:-1].iterrows(), g.iloc[1:].iterrows()):
            ec, ef = c.H_minus_1_error, f.H_minus_1_error
            same_sign = ec * ef > 0
            order = math.log(ec / ef) / math.log(f.spacing_ratio / c.spacing_ratio) if same_sign else math.nan
            out.append({"bond": bond, "coarse": c.spacing_ratio, "fine": f.spacing_ratio, "order": order})
    return pd.DataFrame(out, columns=["bond", "coarse", "fine", "order"])


def fitted_orders(table: pd.DataFrame) -> pd.DataFrame:
    """The order of the H - 1 error at each Sigma0 over all its spacings: the least-squares slope
    of log |e| against log l0 (scikit-fem's test_convergence), NaN with fewer than three spacings
    or an error that changes sign (no order to fit)."""
    out = []
    for bond, g in table.groupby("bond"):
        e, ratio = g.H_minus_1_error.to_numpy(float), g.spacing_ratio.to_numpy(float)
        fit = len(g) >= 3 and (np.all(e > 0) or np.all(e < 0))
        order = float(np.polyfit(np.log(1.0 / ratio), np.log(np.abs(e)), 1)[0]) if fit else math.nan
        out.append({"bond": bond, "coarse": ratio.min(), "fine": ratio.max(), "order": order})
    return pd.DataFrame(out, columns=["bond", "coarse", "fine", "order"])


# what the accuracy tables say of the study's points (``validation.accuracy``'s shared format)
ACCURACY_REFERENCE = "rotating equilibrium (Chandrasekhar 1965), Σ0 {bond:g}"
ACCURACY_METRIC = "|relative error of H − 1| (the body's second moments) at the run's settled Σ"


def accuracy_table(table: pd.DataFrame) -> pd.DataFrame:
    """The study's points as the stage ``rotating`` of the accuracy-vs-cost tables
    (``validation.accuracy``: knob particle_spacing, x = l0/a, one series and one reference per
    Sigma0, the error |H - 1 error|, the run's wall and CPU seconds).  No point is the study's
    default: the spinning drop has no production setting, the summary says which spacing reaches
    each target at each Sigma0 and at what cost."""
    from ..validation.accuracy import ordered

    rows = []
    for r in table.itertuples():
        rows.append(
            {
                "stage": "rotating",
                "knob": "particle_spacing",
                "series": f"Σ0 {r.bond:g}",
                "setting": f"a/{r.spacing_ratio:g}, Σ0 {r.bond:g}",
                "label": f"a/{r.spacing_ratio:g}",
                "x": 1.0 / float(r.spacing_ratio),
                "reference": ACCURACY_REFERENCE.format(bond=r.bond),
                "metric": ACCURACY_METRIC,
                "error": abs(float(r.H_minus_1_error)),
                "wall_seconds": float(r.wall_seconds),
                "is_default": False,
                "cpu_seconds": float(r.cpu_seconds),
                "particles": int(r.particles),
                "steps": int(r.steps),
            }
        )
    return ordered(pd.DataFrame(rows))


def model_growth_rate(bond: float, drop) -> float:
    """The growth rate (1/s) of the least damped two-lobed wave of the linear Ritz model at
    ``bond`` for ``drop`` (``rotating_study.lobe_rates_theory``; paper/rotating.md section 8)."""
    from ..validation.rotating_study import lobe_rates_theory

    m = drop.material
    rates = lobe_rates_theory(bond, drop.radius, m.density, m.surface_tension, m.kinematic_viscosity)
    return float(np.max(rates.real))


def lobe_table(row_jsons: Sequence[str | Path], drop) -> pd.DataFrame:
    """The seeded points: the Sigma each settled at, the growth rate of the two-lobed envelope
    from 10 ms on (``rotating_study.lobe_envelope_rate``) and the linear Ritz model's at that
    Sigma (``model_growth_rate``), by spacing and Sigma; ``tag`` names the point's run."""
    out = []
    for p in row_jsons:
        r = io.read_json(p)
        out.append(
            {
                "tag": point_tag(r["bond"], r["spacing_ratio"]),
                "bond": r["bond"],
                "spacing_ratio": r["spacing_ratio"],
                "particles": r["particles"],
                "bond_settled": r["bond_settled"],
                "envelope_rate": r["envelope_rate"],
                "model_rate": model_growth_rate(r["bond_settled"], drop),
                "L_drift": r["L_drift"],
                "finite": r["finite"],
                "steps": r["steps"],
                "wall_seconds": r["wall_seconds"],
                "cpu_seconds": r.get("cpu_seconds", math.nan),
            }
        )
    if not out:
        raise ValueError("the bifurcation's bracket has no points (profile rotating.lobes)")
    return pd.DataFrame(out).sort_values(["spacing_ratio", "bond_settled"]).reset_index(drop=True)


def lobe_bracket(table: pd.DataFrame, bifurcation: float) -> pd.DataFrame:
    """Per spacing, the MPS drop's bracket of its two-lobed onset: ``stable`` the largest settled
    Sigma whose lobes decay, ``unstable`` the smallest whose lobes grow (NaN when a side has no
    point), and how they sit about the theory's ``bifurcation``: both margins positive when they
    straddle it."""
    out = []
    for ratio, g in table.groupby("spacing_ratio"):
        decaying = g.bond_settled[g.envelope_rate < 0]
        growing = g.bond_settled[g.envelope_rate > 0]
        lo = float(decaying.max()) if len(decaying) else math.nan
        hi = float(growing.min()) if len(growing) else math.nan
        out.append(
            {
                "spacing_ratio": ratio,
                "stable": lo,
                "unstable": hi,
                "below": bifurcation - lo,
                "above": hi - bifurcation,
                "width": hi - lo,
            }
        )
    return pd.DataFrame(out, columns=["spacing_ratio", "stable", "unstable", "below", "above", "width"])


def lobe_metrics(table: pd.DataFrame, bracket: pd.DataFrame) -> list[Metric]:
    """A growth rate per seeded point (theory: the Ritz model's) and the bracket's three numbers."""
    metrics = []
    for r in table.itertuples():
        metrics.append(
            Metric(
                f"rotating_lobes_rate_{point_tag(r.bond, r.spacing_ratio)}",
                float(r.envelope_rate),
                "1/s",
                "rotating",
                None,
                float(r.model_rate),
                f"Σ0 = {r.bond:g}, a/{r.spacing_ratio:g}: settled Σ {r.bond_settled:.4f}; the two-lobed "
                f"envelope's growth rate from 10 ms on, the Ritz model's {r.model_rate:+.1f} 1/s",
            )
        )
    for b in bracket.itertuples():
        where = f"a/{b.spacing_ratio:g}: lobes decay at Σ {b.stable:.4f}, grow at Σ {b.unstable:.4f}"
        metrics += [
            Metric(
                f"rotating_lobes_{k}_a{b.spacing_ratio:g}", float(getattr(b, k)), "-", "rotating", note=where
            )
            for k in ("below", "above", "width")
        ]
    return metrics


def _lobe_series(run_dirs) -> dict:
    """Each seeded run's |w(t)| (``rotating_study.lobe_amplitude``), by the run directory's tag."""
    from ..validation.rotating_study import lobe_amplitude

    out = {}
    for d in run_dirs:
        ts = pd.read_csv(Path(d) / "timeseries.csv")
        out[Path(d).name] = (ts["t"].to_numpy(), np.abs(lobe_amplitude(ts)))
    return out


def lobes_long_series(run_dir, n_particles: int, spacing: float, density: float) -> pd.DataFrame:
    """The long seeded run's series: t, the two-lobed amplitude |w|, the ratio of the two
    principal axes in the spin plane (square roots of the eigenvalues of the in-plane second
    moments, ``rotating_study.body_second_moments`` with round cells: the lobed shape is far
    from the start's, so the start's cell stretch no longer applies) and the spin (rad/s)."""
    from ..validation.rotating_study import body_second_moments, lobe_amplitude

    ts = pd.read_csv(Path(run_dir) / "timeseries.csv")
    m, mxy = body_second_moments(ts, n_particles, spacing, density)
    half, diff = 0.5 * (m[:, 0] + m[:, 1]), np.hypot(0.5 * (m[:, 0] - m[:, 1]), mxy)
    return pd.DataFrame(
        {
            "t": ts["t"],
            "amplitude": np.abs(lobe_amplitude(ts)),
            "axis_ratio": np.sqrt((half + diff) / (half - diff)),
            "omega": 2.0 * math.pi * ts["omega_z"],
        }
    )


def lobes_long_summary(series: pd.DataFrame) -> dict:
    """How far the lobes grew and whether they settled: the means over the run's third and last
    quarters, the relative change between them, the growth from the start."""
    t = series["t"].to_numpy()
    q = (t - t[0]) / (t[-1] - t[0])
    third, last = series[(q >= 0.5) & (q < 0.75)], series[q >= 0.75]
    amp = float(last["amplitude"].mean())
    return {
        "amplitude_start": float(series["amplitude"].iloc[0]),
        "amplitude": amp,
        "growth": amp / float(series["amplitude"].iloc[0]),
        "change": amp / float(third["amplitude"].mean()) - 1.0,
        "axis_ratio": float(last["axis_ratio"].mean()),
        "omega_start": float(series["omega"].iloc[0]),
        "omega": float(last["omega"].mean()),
        "end_time": float(t[-1]),
    }


def lobes_long_metrics(row: dict, summary: dict, drop) -> list[Metric]:
    """The long seeded run's metrics: its growth and settling, the settled shape and spin, L."""
    from ..validation.rotating_drop import bond_number

    m = drop.material
    bond_end = bond_number(summary["omega"], drop.radius, m.density, m.surface_tension)  # rad/s
    where = (
        f"Σ0 = {row['bond']:g}, a/{row['spacing_ratio']:g}, {1e3 * summary['end_time']:g} ms, seed "
        f"|w| {summary['amplitude_start']:.3f}: the last quarter's |w| {summary['amplitude']:.3f}, "
        f"axis ratio {summary['axis_ratio']:.3f}, spin {summary['omega_start']:.0f} → "
        f"{summary['omega']:.0f} rad/s"
    )
    return [
        Metric(f"rotating_lobes_long_{k}", float(summary[k]), "-", "rotating", note=where)
        for k in ("growth", "change", "amplitude", "axis_ratio")
    ] + [
        Metric("rotating_lobes_long_bond_end", bond_end, "-", "rotating", note=where),
        Metric("rotating_L_drift_lobes_long", float(row["L_drift"]), "-", "rotating", None, 0.0, where),
    ]


def _lobe_model_curve(drop) -> pd.DataFrame:
    """``model_growth_rate`` on the figure's Sigma range."""
    bonds = np.linspace(0.26, 0.36, 11)
    return pd.DataFrame({"bond": bonds, "rate": [model_growth_rate(b, drop) for b in bonds]})


def _material(drop) -> dict:
    """The figure's spin-rate axis: the study scene's drop."""
    m = drop.material
    return {"radius": drop.radius, "density": m.density, "surface_tension": m.surface_tension}


def rotating_outputs(
    row_jsons,
    table_csv,
    metrics_json,
    figure_png,
    accuracy_csv=None,
    lobe_rows=(),
    lobe_runs=(),
    lobes_csv=None,
    lobes_png=None,
    long_run=None,
    long_row=None,
    long_png=None,
) -> None:
    """The study's table, metrics and figure from its points' rows; with ``accuracy_csv`` also
    its stage table of the accuracy-vs-cost summary (``accuracy_table``); with ``lobes_csv`` the
    seeded points' table (``lobe_table``), their metrics and the figure of the lobes' growth;
    with ``long_png`` the long seeded run's metrics and figure (``lobes_long_summary``)."""
    from ..scene import load_scene
    from ..validation.rotating_drop import bifurcation_bond, theory_curve
    from ..validation.rotating_study import SCENE

    table = study_table(row_jsons)
    io.write_csv(table_csv, table)
    if accuracy_csv is not None:
        io.write_csv(accuracy_csv, accuracy_table(table))
    metrics = []
    for r in table.itertuples():
        tag = point_tag(r.bond, r.spacing_ratio)
        where = (
            f"Sigma0 = {r.bond:g}, a/{r.spacing_ratio:g} ({r.particles} particles): settled Sigma "
            f"{r.bond_settled:.4f}, H {r.H:.4f} against the theory's {r.H_theory:.4f}"
        )
        metrics += [
            Metric(f"rotating_H_error_{tag}", float(r.H_minus_1_error), "-", "rotating", None, 0.0, where),
            Metric(f"rotating_L_drift_{tag}", float(r.L_drift), "-", "rotating", None, 0.0, where),
            Metric(
                f"rotating_seconds_{tag}",
                float(r.wall_seconds),
                "s",
                "rotating",
                None,
                None,
                f"{r.steps} steps; {where}",
            ),
        ]
    for o in convergence_orders(table).itertuples():
        metrics.append(
            Metric(
                f"rotating_H_order_s{o.bond:g}_a{o.coarse:g}_a{o.fine:g}",
                float(o.order),
                "-",
                "rotating",
                None,
                None,
                f"Σ0 = {o.bond:g}, a/{o.coarse:g} → a/{o.fine:g}",
            )
        )
    for o in fitted_orders(table).itertuples():
        metrics.append(
            Metric(
                f"rotating_H_fitted_order_s{o.bond:g}",
                float(o.order),
                "-",
                "rotating",
                None,
                None,
                f"Σ0 = {o.bond:g}, least squares over a/{o.coarse:g} … a/{o.fine:g}",
            )
        )
    bif = bifurcation_bond()
    metrics.append(
        Metric(
            "rotating_bifurcation_bond",
            bif,
            "-",
            "rotating",
            None,
            None,
            "the exact two-lobed bifurcation of the axisymmetric branch (second variation; "
            "equivalent-sphere radius)",
        )
    )
    drop = load_scene(SCENE).drop
    if lobes_csv is not None:
        lobes = lobe_table(lobe_rows, drop)
        bracket = lobe_bracket(lobes, bif)
        metrics += lobe_metrics(lobes, bracket)
        io.write_csv(lobes_csv, lobes)
        io.save_figure(
            lobe_growth_figure(_lobe_series(lobe_runs), lobes, _lobe_model_curve(drop), bif), lobes_png
        )
    if long_png is not None:
        row = io.read_json(long_row)
        spacing = drop.radius / float(row["spacing_ratio"])
        series = lobes_long_series(long_run, int(row["particles"]), spacing, drop.material.density)
        summary = lobes_long_summary(series)
        metrics += lobes_long_metrics(row, summary, drop)
        io.save_figure(lobes_long_figure(series, summary, row), long_png)
    write_metrics(metrics_json, metrics)
    curve = theory_curve(CURVE_BONDS)
    points = table.rename(columns={"bond_settled": "Sigma"})
    io.save_figure(
        aspect_ratio_figure(
            curve,
            bif,
            mps_points=pd.DataFrame({"bond": points.Sigma, "H": points.H, "ratio": points.spacing_ratio}),
            material=_material(drop),
        ),
        figure_png,
    )
