"""What accuracy costs in time (issue 6, part 1): the shared table of every stage, the
cheapest setting per target accuracy, and the measured convergence beside theory.

Every stage (``accuracy_acoustic``: DPSM walls and drop, k-Wave; ``accuracy_drop``: MPS and
the coupled run) writes one long table (a pandas DataFrame, one row per setting and
reference) in this shared format, so that the same summary, fits and figure serve all:

    stage         "dpsm_walls", "dpsm_drop", "kwave", "mps", "coupled" (and "rotating",
                  the spinning drop's spacings, ``pipeline.rotating.accuracy_table``)
    knob          the scene key (or solver setting) the series varies, e.g. "wall_source_spacing"
    series        the settings held fixed along that series, e.g. "r_s 4.5 mm, q 2"
    setting       the full setting in words, unique within a stage ("h 4 mm, r_s 4.5 mm, q 2")
    label         a short form of it for the figures ("4/4.5/q2")
    x             the knob's value in the variable its convergence is fitted in (see FIT_SPECS)
    reference     what the error is measured against ("closed form f1", ...)
    metric        how ("relative RMS of |p| in the interior", ...)
    error         the error, a fraction (0.01 = 1 %)
    wall_seconds  wall-clock time of the computation the knob controls
    is_default    True for the study's setting
    cpu_seconds   its process CPU time (one-thread jobs: robust to what else runs; the
                  summary ranks by it where present, ``with_cost``)
    ...           stage-specific columns (counts, condition numbers, time breakdown)

``cheapest_settings`` (any stage's table): for each target accuracy the cheapest setting
that reaches it.  ``convergence_table``: measured convergence orders/rates next to the
theoretical ones (``FIT_SPECS`` says which theory, or that there is none).
``summarise`` does both; ``accuracy_metrics`` gives the numbers the gate watches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from ..metrics import Metric
from .measures import fit_convergence

TARGETS = (0.10, 0.03, 0.01)  # the target accuracies (fractions)
COLUMNS = [
    "stage",
    "knob",
    "series",
    "setting",
    "label",
    "x",
    "reference",
    "metric",
    "error",
    "wall_seconds",
    "is_default",
]


def ordered(df: pd.DataFrame) -> pd.DataFrame:
    """The table's shared columns first (``COLUMNS``), then the stage's own."""
    rest = [c for c in df.columns if c not in COLUMNS]
    return df[[c for c in COLUMNS if c in df.columns] + rest].reset_index(drop=True)


def _time_columns(table: pd.DataFrame) -> list[str]:
    return [c for c in table.columns if c.endswith("_seconds")]


def combine_references(table: pd.DataFrame, references: Sequence[str], name: str) -> pd.DataFrame:
    """Rows for a setting that must meet several references at once (e.g. both drives):
    error = the largest of them, every ``*_seconds`` column = their sum, per (stage, setting).

    Only settings measured against every one of ``references`` are kept; each keeps the
    knob/series of its first occurrence."""
    sub = table[table["reference"].isin(references)]
    if sub.empty:
        return table.iloc[0:0].copy()
    per = sub.drop_duplicates(["stage", "setting", "reference"])
    g = per.groupby(["stage", "setting"], sort=False)
    spec = {"error": ("error", "max"), "n": ("reference", "nunique")}
    spec.update(
        {c: (c, lambda v: float(np.sum(v.to_numpy(float)))) for c in _time_columns(per)}
    )  # NaN stays NaN
    agg = g.agg(**spec)
    agg = agg[agg["n"] == len(set(references))].drop(columns="n")
    first = sub.drop_duplicates(["stage", "knob", "series", "setting"]).set_index(["stage", "setting"])
    keep = [
        c
        for c in COLUMNS
        if c not in ("stage", "setting", "error", "reference", "metric") and c not in agg.columns
    ]
    out = first[keep].join(agg, how="inner").reset_index()
    out["reference"] = name
    out["metric"] = "largest of: " + ", ".join(references)
    return ordered(out)


def with_cost(table: pd.DataFrame) -> pd.DataFrame:
    """Add ``cost_seconds``: the process CPU time where a sweep measured it, else the wall time.

    Why: the sweeps run as one-thread jobs beside other jobs on a 2-core machine, where
    the wall time of one setting varies 2-3x with what else runs (measured) while its CPU
    time varies ~20 %; the ranking of settings should not depend on the neighbours.  k-Wave
    rows (wall time of the cross-check's one-thread job) have no CPU time."""
    out = table.copy()
    wall = out["wall_seconds"].astype(float)
    cpu = out["cpu_seconds"].astype(float) if "cpu_seconds" in out else pd.Series(np.nan, index=out.index)
    out["cost_seconds"] = cpu.where(np.isfinite(cpu), wall)
    return out


def cheapest_settings(
    table: pd.DataFrame,
    targets: Sequence[float] = TARGETS,
    by: Sequence[str] = ("stage", "reference"),
    cost: str = "wall_seconds",
) -> pd.DataFrame:
    """For each group of ``by`` and each target: the cheapest setting whose error <= target.

    Works on any stage's table (columns stage, reference, setting, error and ``cost``).
    A setting that appears in several series is counted once.  When no setting reaches a
    target the row says so (reached False, setting "not reached") and ``best_error`` gives
    the smallest error measured.  Every ``*_seconds`` column of the chosen setting is
    carried along.  Columns: *by, target, reached, setting, label, error, is_default,
    <time columns>, default_setting, default_error, default_<cost>, n_settings, best_error.
    """
    need = {"setting", "error", cost, *by}
    missing = need - set(table.columns)
    if missing:
        raise ValueError(f"cheapest_settings: table lacks column(s) {', '.join(sorted(missing))}")
    times = [cost] + [c for c in _time_columns(table) if c != cost]
    rows = []
    for key, g in table.groupby(list(by), sort=False):
        key = key if isinstance(key, tuple) else (key,)
        g = g.drop_duplicates("setting")
        g = g[np.isfinite(g["error"].astype(float)) & np.isfinite(g[cost].astype(float))]
        dflt = g[g["is_default"].astype(bool)] if "is_default" in g else g.iloc[0:0]
        d = dflt.iloc[0] if len(dflt) else None
        for t in targets:
            row = dict(zip(by, key))
            row["target"] = t
            ok = g[g["error"] <= t]
            if len(ok):
                c = ok.loc[ok[cost].astype(float).idxmin()]
                row.update(
                    reached=True,
                    setting=c["setting"],
                    label=c.get("label", c["setting"]),
                    error=float(c["error"]),
                    is_default=bool(c.get("is_default", False)),
                    **{k: float(c[k]) for k in times},
                )
            else:
                row.update(
                    reached=False,
                    setting="not reached",
                    label="",
                    error=math.nan,
                    is_default=False,
                    **{k: math.nan for k in times},
                )
            row.update(
                default_setting=d["setting"] if d is not None else "",
                default_error=float(d["error"]) if d is not None else math.nan,
                **{f"default_{cost}": float(d[cost]) if d is not None else math.nan},
                n_settings=len(g),
                best_error=float(g["error"].min()) if len(g) else math.nan,
            )
            rows.append(row)
    cols = [
        *by,
        "target",
        "reached",
        "setting",
        "label",
        "error",
        "is_default",
        *times,
        "default_setting",
        "default_error",
        f"default_{cost}",
        "n_settings",
        "best_error",
    ]
    return pd.DataFrame(rows, columns=cols)


@dataclass(frozen=True)
class FitSpec:
    """Which rows to fit and the theory to set beside the measured slope.

    Rows of ``stage`` and ``knob`` (and, if given, whose series/reference contain the
    strings), fitted per (series, reference) on ``x`` within ``x_range``.  ``theory`` is the
    predicted order/rate (None: there is none) and ``theory_note`` says where it comes from.
    """

    stage: str
    knob: str
    kind: str  # "power" (order in x) or "exponential" (rate in x)
    x_name: str
    theory: float | None
    theory_note: str
    series: str | None = None
    reference: str | None = None
    x_range: tuple[float, float] = (-math.inf, math.inf)


FIT_SPECS: list[FitSpec] = [
    FitSpec(
        "dpsm_walls",
        "wall_source_spacing",
        "power",
        "h (m)",
        None,
        "no algebraic order: the source lattice's ripple leaves a wall admittance ~exp(-2 pi q r_s/h) "
        "(paper/dpsm.md section 2), exponential in 1/h at fixed r_s; the fitted slope is a local order",
    ),
    FitSpec(
        "dpsm_walls",
        "wall_source_offset",
        "exponential",
        "r_s/h",
        4.0 * math.pi,
        "rate 2 pi q = 4 pi for q = 2 if the lattice ripple (paper/dpsm.md section 2) set the error; "
        "fitted below the optimum r_s/h <= 1.2, where conditioning and edges take over",
        series="q 2",
        x_range=(0.0, 1.2),
    ),
    FitSpec(
        "dpsm_walls",
        "wall_points_per_cell",
        "exponential",
        "q",
        2.0 * math.pi * 4.5 / 4.0,
        "rate 2 pi r_s/h per unit of q (= 7.07 at 4 mm / 4.5 mm) if the q-point midpoint rule's "
        "first surviving lattice harmonic set the error",
    ),
    FitSpec(
        "dpsm_drop",
        "drop_source_offset",
        "exponential",
        "r_s/h_D",
        2.0 * math.pi,
        "rate 2 pi: point collocation leaves the ripple exp(-2 pi r_s/h_D) of the drop's source lattice "
        "(paper/dpsm.md sections 2 and 7); fitted up to 1 spacing, where the self-reference error reaches "
        "5e-3",
        reference="finest drop",
        x_range=(0.0, 1.05),
    ),
    FitSpec(
        "dpsm_drop",
        "drop_surface_points",
        "power",
        "h_D (m)",
        None,
        "none: at a fixed r_s/h_D the error is set by r_s/h_D, not by h_D (the field of a sphere with ka "
        "= 0.33 "
        "needs few multipoles); a slope near 0 is the expected result",
        reference="finest drop",
    ),
    FitSpec(
        "kwave",
        "points_per_wavelength",
        "power",
        "1/ppw",
        1.0,
        "order 1: at fixed CFL the error is k-Wave's absorption lag, c_eff = c(1 + eta omega dt/2), dt ~ dx "
        "(paper/crosscheck.md section 3), amplified by the cavity; the k-space scheme is otherwise exact "
        "in time "
        "and spectral in space",
        series="CFL 0.3",
    ),
    # the drop stages (validation.accuracy_drop)
    FitSpec(
        "mps",
        "particle_spacing",
        "power",
        "l0/a",
        1.0,
        "order 1 expected: the MPS operators are first-order consistent at the free surface "
        "(truncated kernels, the l0/2 surface layer), second order inside (Koshizuka & Oka 1996; Tamai & "
        "Koshizuka 2014)",
    ),
    FitSpec(
        "mps",
        "safety_factor",
        "power",
        "dt (s)",
        1.0,
        "order 1: symplectic Euler with the semi-implicit pressure is first order in dt",
    ),
    FitSpec(
        "mps",
        "time_step_semi_implicit",
        "power",
        "dt (s)",
        1.0,
        "order 1, as the explicit step (the symplectic implicit increment moves the frequency by "
        "O(dt^2) only, fluid/capillary.py); the decay's first-order error is the approximate "
        "projection's lag (fluid/projection.py), not the increment's (paper/mps.md section 6)",
    ),
    FitSpec(
        "mps",
        "time_step_projected",
        "power",
        "dt (s)",
        1.0,
        "order 1 still (symplectic Euler; the period keeps the implicit increment's frequency "
        "error), but with the exact projection (fluid/projection.py) the lagged pressure's "
        "anti-damping is gone: the decay error is flat in dt, the spacing's error dominates "
        "(paper/mps.md section 6)",
    ),
    FitSpec(
        "coupled",
        "coupling_interval",
        "power",
        "interval (s)",
        1.0,
        "order 1: the tractions are held constant over an interval (a first-order splitting)",
    ),
    FitSpec("coupled", "particle_spacing", "power", "l0/a", 1.0, "order 1, as the MPS stage"),
    # the spinning drop (pipeline.rotating, with --config rotating=true)
    FitSpec(
        "rotating",
        "particle_spacing",
        "power",
        "l0/a",
        1.0,
        "order 1, as the MPS stage: the error sits in the surface layer's discrete hydrostatics "
        "(paper/rotating.md section 13); where the error changes sign between spacings (Σ0 0.1) "
        "the fit of |error| means nothing",
    ),
]


def convergence_table(table: pd.DataFrame, specs: Iterable[FitSpec] = FIT_SPECS) -> pd.DataFrame:
    """Measured slopes next to the theoretical ones, one row per (spec, series, reference)."""
    rows = []
    for sp in specs:
        sub = table[(table["stage"] == sp.stage) & (table["knob"] == sp.knob)]
        if sp.series is not None:
            sub = sub[sub["series"].str.contains(sp.series, regex=False)]
        if sp.reference is not None:
            sub = sub[sub["reference"].str.contains(sp.reference, regex=False)]
        sub = sub[(sub["x"] >= sp.x_range[0]) & (sub["x"] <= sp.x_range[1])]
        for (series, ref), g in sub.groupby(["series", "reference"], sort=False):
            g = g.drop_duplicates("setting")
            if len(g) < 2:
                continue  # a single setting (e.g. the article's walls) has no slope
            fit = fit_convergence(g["x"], g["error"], sp.kind)
            rows.append(
                {
                    "stage": sp.stage,
                    "knob": sp.knob,
                    "series": series,
                    "reference": ref,
                    "kind": sp.kind,
                    "x": sp.x_name,
                    "x_min": float(g["x"].min()),
                    "x_max": float(g["x"].max()),
                    "measured": fit["slope"],
                    "stderr": fit["stderr"],
                    "n_points": fit["n"],
                    "theory": sp.theory if sp.theory is not None else math.nan,
                    "theory_note": sp.theory_note,
                }
            )
    return pd.DataFrame(
        rows,
        columns=[
            "stage",
            "knob",
            "series",
            "reference",
            "kind",
            "x",
            "x_min",
            "x_max",
            "measured",
            "stderr",
            "n_points",
            "theory",
            "theory_note",
        ],
    )


# Requirements a setting must meet together (one row per stage in the summary).
COMBINED = {"dpsm_walls": (("closed form f1", "closed form f2"), "closed form f1 and f2")}


def with_combined(table: pd.DataFrame, combined: Mapping[str, tuple] = COMBINED) -> pd.DataFrame:
    """``table`` plus the rows of ``combine_references`` for each stage in ``combined``."""
    parts = [table]
    for stage, (refs, name) in combined.items():
        sub = table[table["stage"] == stage]
        if len(sub):
            parts.append(combine_references(sub, refs, name))
    return pd.concat(parts, ignore_index=True)


def _drop_combined(table: pd.DataFrame) -> pd.DataFrame:
    """The drop's joint requirement: P_rad off resonance and the torque, from the table's own names."""
    sub = table[table["stage"] == "dpsm_drop"]
    if sub.empty:
        return table.iloc[0:0]
    refs = [r for r in sub["reference"].unique() if "off resonance" in r or r == "boundary-layer torque"]
    return (
        combine_references(sub, refs, "P_rad off resonance and torque") if len(refs) == 2 else table.iloc[0:0]
    )


def accuracy_metrics(table: pd.DataFrame, summary: pd.DataFrame, orders: pd.DataFrame) -> list[Metric]:
    """The numbers the gate can watch (bands proposed in paper/accuracy.md, owned by the lead)."""
    out: list[Metric] = []

    def order_of(stage, knob, ref_part, series_part=None):
        o = orders[
            (orders["stage"] == stage)
            & (orders["knob"] == knob)
            & orders["reference"].str.contains(ref_part, regex=False)
        ]
        if series_part is not None:
            o = o[o["series"].str.contains(series_part, regex=False)]
        return o.iloc[0] if len(o) else None

    walls = table[table["stage"] == "dpsm_walls"]
    if len(walls):
        for d in ("f1", "f2"):
            w = walls[walls["reference"] == f"closed form {d}"]
            q = {
                int(r["points_per_cell"]): float(r["error"])
                for _, r in w[w["knob"] == "wall_points_per_cell"].iterrows()
            }
            if 1 in q and 2 in q:
                out.append(
                    Metric(
                        f"accuracy_walls_cell_averaging_gain_{d}",
                        q[1] / q[2],
                        "-",
                        "accuracy",
                        None,
                        None,
                        f"error with point collocation (q 1) over error with 2x2 cell averaging "
                        f"(q 2) at the study's 4 mm / 4.5 mm, {d}",
                    )
                )
        o = order_of("dpsm_walls", "wall_source_spacing", "closed form f1", "r_s 4.5 mm, q 2")
        if o is not None:
            out.append(
                Metric(
                    "accuracy_walls_spacing_order_f1",
                    float(o["measured"]),
                    "-",
                    "accuracy",
                    None,
                    None,
                    "local order of the f1 error in h at r_s 4.5 mm, q 2 (no algebraic theory)",
                )
            )
    drop = table[table["stage"] == "dpsm_drop"]
    if len(drop):
        o = order_of("dpsm_drop", "drop_source_offset", ": P_rad", "N 288")
        if o is not None:
            out.append(
                Metric(
                    "accuracy_drop_offset_rate_prad",
                    float(o["measured"]),
                    "-",
                    "accuracy",
                    None,
                    2 * math.pi,
                    "exponential rate of the P_rad error (vs the finest drop) in r_s/h_D, 288 points; "
                    "theory 2 pi (lattice ripple of point collocation)",
                )
            )
        o = order_of("dpsm_drop", "drop_source_offset", ": alpha_z", "N 288")
        if o is not None:
            out.append(
                Metric(
                    "accuracy_drop_offset_rate_alpha",
                    float(o["measured"]),
                    "-",
                    "accuracy",
                    None,
                    2 * math.pi,
                    "exponential rate of the alpha_z error (vs the finest drop) in r_s/h_D, 288 points; "
                    "theory 2 pi",
                )
            )
        dd = drop[drop["is_default"].astype(bool)].drop_duplicates("reference")
        for _, r in dd.iterrows():
            ref = str(r["reference"])
            tag = (
                "self_prad"
                if ref.endswith(": P_rad")
                else "self_alpha"
                if ref.endswith(": alpha_z")
                else "series_18khz"
                if "18 kHz" in ref
                else "series_off_resonance"
                if "off resonance" in ref
                else "torque"
                if ref == "boundary-layer torque"
                else None
            )
            if tag:
                out.append(
                    Metric(
                        f"accuracy_drop_default_error_{tag}",
                        float(r["error"]),
                        "-",
                        "accuracy",
                        None,
                        0.0,
                        f"study's drop setting ({r['setting']}) against {ref}",
                    )
                )
    kw = table[table["stage"] == "kwave"]
    if len(kw):
        o = order_of("kwave", "points_per_wavelength", "closed form f1", "f1 1D")
        if o is not None and o["n_points"] >= 2:
            out.append(
                Metric(
                    "accuracy_kwave_f1_order",
                    float(o["measured"]),
                    "-",
                    "accuracy",
                    None,
                    1.0,
                    "order of k-Wave's f1 error in 1/ppw at CFL 0.3 (absorption lag ~ dt ~ dx: 1)",
                )
            )
    # the defaults against the cheapest setting that reaches 1 % (CPU seconds: ``with_cost``)
    for _, r in summary[(summary["target"] == 0.01)].iterrows():
        if r["stage"] == "dpsm_walls" and r["reference"] == COMBINED["dpsm_walls"][1] and r["reached"]:
            out.append(
                Metric(
                    "accuracy_walls_cheapest_1pct_cpu_seconds",
                    float(r["cost_seconds"]),
                    "s",
                    "accuracy",
                    None,
                    None,
                    f"CPU time of the cheapest wall setting with f1 and f2 within 1 %: {r['setting']}",
                )
            )
            if math.isfinite(r["default_cost_seconds"]):
                out.append(
                    Metric(
                        "accuracy_walls_default_over_cheapest_1pct",
                        float(r["default_cost_seconds"] / r["cost_seconds"]),
                        "-",
                        "accuracy",
                        None,
                        None,
                        f"CPU time of the study's walls ({r['default_setting']}) over the cheapest 1 % "
                        "setting",
                    )
                )
    return out


def stage_tables(paths: Iterable[str | Path]) -> pd.DataFrame:
    """Concatenate stage tables written by the sweeps (any stages, same columns first)."""
    frames = [pd.read_csv(p) for p in paths]
    return pd.concat(frames, ignore_index=True)


def summarise(table: pd.DataFrame, targets: Sequence[float] = TARGETS, specs: Iterable[FitSpec] = FIT_SPECS):
    """(summary, orders): the cheapest setting per target, ranked by ``cost_seconds``
    (``with_cost``), including the joint requirements (``COMBINED``, the drop's P_rad off
    resonance + torque), and the convergence fits."""
    full = with_cost(pd.concat([with_combined(table), _drop_combined(table)], ignore_index=True))
    return cheapest_settings(full, targets, cost="cost_seconds"), convergence_table(table, specs)
