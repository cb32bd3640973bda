"""Accuracy against cost (issue 6, part 1): error against wall time, one figure per stage.

Works on any stage table of ``levdrop.validation.accuracy`` (columns stage, knob, series,
setting, label, reference, error, wall_seconds, is_default): one panel per reference,
one colour per series, every point labelled with its setting, the targets dashed.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from .style import draw, figure, log_ticks, marker_boxes, place_labels

STAGE_TITLES = {
    "dpsm_walls": "DPSM walls: error of |p| against the closed form vs the cost of the setting\n"
    "(labels h / r_s / q: wall grid spacing h in mm, source depth r_s in mm, q x q points averaged per "
    "wall cell)",
    "dpsm_drop": "DPSM drop: P_rad and torque errors vs drop-solve time\n"
    "(labels N / r_s: N surface points, source depth r_s in units of h_D, the spacing of those points)",
    "kwave": "k-Wave: error of |p| against the closed form vs run time\n"
    "(labels: grid points per wavelength, ppw)",
    "mps": "MPS drop alone: errors against the exact viscous mode and the Laplace pressure vs run time\n"
    "(labels: particle spacing as a fraction of the radius, the time-step safety factor, or the time step)",
    "coupled": "Coupled DPSM-MPS run: differences from the finest run vs run time\n"
    "(labels: coupling interval, or particle spacing as a fraction of the radius)",
}
MARKERS = "osD^v<>pXh"


def _time_label(df: pd.DataFrame, cost: str) -> str:
    if cost == "cost_seconds":  # validation.accuracy.with_cost: CPU time where measured, else wall time
        cpu = df["cpu_seconds"].astype(float) if "cpu_seconds" in df else pd.Series(np.nan, index=df.index)
        if np.isfinite(cpu).all():
            return "CPU time, one thread (s)"
        if not np.isfinite(cpu).any():
            return "wall time (s)"
        return "CPU time (s) where measured, else wall time (s)"
    return {"wall_seconds": "wall time (s)", "cpu_seconds": "CPU time (s)"}.get(cost, f"{cost} (s)")


def error_time_figure(
    table: pd.DataFrame,
    stage: str,
    targets: Sequence[float] = (0.10, 0.03, 0.01),
    references: Sequence[str] | None = None,
    cost: str = "wall_seconds",
    ncols: int = 3,
    title: str | None = None,
):
    """Log-log error (%) against ``cost`` (s) for one stage; returns the Figure.

    ``references``: the panels, in order (default: every reference of the stage).  Points
    of one series are joined in the order of their knob value ``x``; the study's default
    setting is ringed; a setting shared by several series is labelled once per panel.
    ``cost``: a time column of the table ("wall_seconds", or "cost_seconds" of
    ``validation.accuracy.with_cost``: CPU time where measured, the ranking of the summary).
    """
    df = table[table["stage"] == stage]
    if df.empty:
        raise ValueError(f"no rows of stage {stage!r}")
    if cost not in df:
        raise ValueError(f"stage {stage!r} has no column {cost!r}")
    refs = list(references) if references is not None else list(dict.fromkeys(df["reference"]))
    n = len(refs)
    ncols = 2 if n == 4 else max(1, min(ncols, n))  # four panels: 2 x 2, no empty half row
    nrows = math.ceil(n / ncols)
    fig, axes = figure(nrows, ncols, figsize=(4.8 * ncols, 4.0 * nrows + 0.6), squeeze=False, layout=None)
    series = list(dict.fromkeys(zip(df["knob"], df["series"])))
    colours = {s: f"C{i % 10}" for i, s in enumerate(series)}
    markers = {s: MARKERS[i % len(MARKERS)] for i, s in enumerate(series)}
    handles: dict[str, object] = {}
    ringed: dict = {}  # axes -> the (time, error) of the study's setting, ringed
    for i, ref in enumerate(refs):
        ax = axes[i // ncols][i % ncols]
        sub = df[df["reference"] == ref]
        for s in series:
            g = sub[(sub["knob"] == s[0]) & (sub["series"] == s[1])].sort_values("x")
            if g.empty:
                continue
            t = g[cost].astype(float).to_numpy()
            e = 100.0 * g["error"].astype(float).to_numpy()
            ok = (t > 0) & (e > 0) & np.isfinite(t) & np.isfinite(e)
            name = f"{s[0]} ({s[1]})" if s[1] else s[0]
            (line,) = ax.plot(
                t[ok], e[ok], "-", color=colours[s], marker=markers[s], ms=4.5, lw=0.9, label=name
            )
            handles.setdefault(name, line)
            for (_, r), good, ti, ei in zip(g.iterrows(), ok, t, e):
                if good and bool(r.get("is_default", False)):
                    ax.plot(ti, ei, "o", ms=11, mfc="none", mec="k", mew=1.2)
                    ringed.setdefault(ax, []).append((ti, ei))
        for tgt in targets:
            ax.axhline(100.0 * tgt, color="0.5", ls="--", lw=0.7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.margins(0.15)
        ax.set_xlabel(_time_label(df, cost))
        ax.set_ylabel("error (%)")
        metric = sub["metric"].iloc[0] if "metric" in sub and len(sub) else ""
        ax.set_title(f"({chr(97 + i)}) {ref}\n{metric}", fontsize=8)
    for ax in (axes[i // ncols][i % ncols] for i in range(n)):
        log_ticks(ax)
        lo, hi = ax.get_ylim()
        for tgt in targets:  # the target's label at the right end of its line, if in view
            if lo < 100.0 * tgt < hi:
                ax.annotate(
                    f"{100 * tgt:g} %",
                    (1.0, 100.0 * tgt),
                    xycoords=("axes fraction", "data"),
                    xytext=(-2, 1),
                    textcoords="offset points",
                    ha="right",
                    va="bottom",
                    fontsize=7,
                    color="0.4",
                )
    if ringed:
        handles["the study's setting"] = Line2D(
            [], [], ls="none", marker="o", ms=11, mfc="none", mec="k", mew=1.2
        )
    empty = [axes[j // ncols][j % ncols] for j in range(n, nrows * ncols)]
    for ax in empty:
        ax.set_visible(False)
    fig.suptitle(title or STAGE_TITLES.get(stage, f"{stage}: error vs time"), fontsize=9)
    height = 4.0 * nrows + 0.6  # inches: room for the suptitle + 2-line titles, x labels + legend
    legend_rows = 0 if empty else math.ceil(len(handles) / 3)
    fig.subplots_adjust(
        left=0.08,
        right=0.98,
        top=1 - 1.05 / height,
        bottom=(0.7 + 0.17 * legend_rows) / height,
        wspace=0.3,
        hspace=0.55,
    )
    legend_kw = dict(fontsize=7, title="series", title_fontsize=7, frameon=False)
    if empty:  # the legend in the grid's empty cell
        box = empty[0].get_position()
        fig.legend(
            list(handles.values()),
            list(handles.keys()),
            loc="center",
            bbox_to_anchor=(box.x0 + 0.5 * box.width, box.y0 + 0.5 * box.height),
            ncols=1,
            **legend_kw,
        )
    else:
        fig.legend(
            list(handles.values()),
            list(handles.keys()),
            loc="lower center",
            bbox_to_anchor=(0.5, 0.0),
            ncols=min(3, len(handles)),
            **legend_kw,
        )
    # labels last: their overlap test needs the final layout and limits
    renderer = draw(fig)
    left_out = 0
    for i, ref in enumerate(refs):
        ax = axes[i // ncols][i % ncols]
        sub = df[df["reference"] == ref]
        seen: dict[str, tuple[float, float, str, str]] = {}
        for s in series:
            g = sub[(sub["knob"] == s[0]) & (sub["series"] == s[1])]
            for _, r in g.iterrows():
                ti, ei = float(r[cost]), 100.0 * float(r["error"])
                if ti > 0 and ei > 0 and math.isfinite(ti) and math.isfinite(ei):
                    seen.setdefault(r["setting"], (ti, ei, str(r.get("label", r["setting"])), colours[s]))
        pts = sorted(seen.values(), key=lambda p: (p[0], p[1]))
        avoid = marker_boxes(ax, np.array([(p[0], p[1]) for p in pts]), 6.0) + marker_boxes(
            ax, np.array(ringed.get(ax, np.zeros((0, 2)))), 12.0
        )
        left_out += len(place_labels(ax, pts, avoid=avoid, renderer=renderer))
    if left_out:
        fig.text(
            0.99,
            0.005,
            f"{left_out} point label(s) left out where they would overlap; every point is in the stage table",
            ha="right",
            va="bottom",
            fontsize=6.5,
            color="0.4",
        )
    return fig
