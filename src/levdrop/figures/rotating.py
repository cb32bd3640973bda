"""The spinning drop (issue 14): aspect ratio against the rotational Bond number, the classical
figure of rotating-drop experiments (Wang et al. 1986; Brown & Scriven 1980), with the theory of
``validation.rotating_drop`` and, when the study has run, the MPS points.

* ``aspect_ratio_figure``: (a) H = width/height against Sigma = rho Omega^2 a^3 / (8 sigma) of
  the settled drop: geometric H and second-moment H of the axisymmetric equilibria (solid where
  stable to the two-lobed mode, dashed beyond the bifurcation), the linear limit 1 + Sigma, the
  bifurcation marked; a top axis gives the spin rate of a glycerol drop of a = 1 mm.  Optional
  MPS points (Sigma, H[, error]).  (b) optional meridians of a few equilibria.

The functions take computed tables and return Figures; saving is the caller's
(``levdrop.io.save_figure``).
"""

from __future__ import annotations

import math

import numpy as np

from .style import figure, panel_label

GLYCEROL = {"radius": 1.0e-3, "density": 1260.0, "surface_tension": 0.0634}  # STUDY Table 1, a = 1 mm


def _spin_axis(bond, radius, density, surface_tension):
    """Sigma -> spin rate [rev/s] and back, for the secondary axis (clipped at Sigma >= 0)."""
    k = 8.0 * surface_tension / (density * radius**3)

    def forward(b):
        return np.sqrt(k * np.clip(b, 0.0, None)) / (2.0 * math.pi)

    def inverse(f):
        return (2.0 * math.pi * np.asarray(f)) ** 2 / k

    return forward, inverse


def aspect_ratio_figure(
    curve,
    bifurcation: float,
    mps_points=None,
    shapes=None,
    virial: float | None = None,
    material: dict | None = None,
):
    """``curve``: DataFrame/dict with columns bond, H, H_moments (``rotating_drop.theory_curve``);
    ``bifurcation``: Sigma of the two-lobed bifurcation; ``mps_points``: rows (Sigma, H) or
    (Sigma, H, error), or a DataFrame with columns bond, H[, H_err] (with a column ``ratio``, the
    spacing a / l0: one marker per spacing); ``shapes``: optional list of
    RotatingShape for panel (b); ``virial``: Chandrasekhar's virial neutral point (in Sigma on the
    equivalent-sphere radius) to mark beside the exact value."""
    mat = dict(GLYCEROL, **(material or {}))
    bond = np.asarray(curve["bond"], float)
    h_geo = np.asarray(curve["H"], float)
    h_mom = np.asarray(curve["H_moments"], float)
    if not (len(bond) == len(h_geo) == len(h_mom) and len(bond) >= 2):
        raise ValueError("curve needs bond, H, H_moments columns of equal length >= 2")
    two = shapes is not None and len(shapes) > 0
    fig, axes = figure(1, 2 if two else 1, figsize=(9.6 if two else 5.6, 4.2), squeeze=False)
    ax = axes[0, 0]
    stable = bond <= bifurcation
    for h, label, ls in ((h_geo, "H = diameter / height", "-"), (h_mom, "H from second moments", "--")):
        (line,) = ax.plot(bond[stable], h[stable], ls, color="C0" if ls == "-" else "C1", lw=1.8, label=label)
        beyond = np.flatnonzero(~stable)
        if len(beyond):
            beyond = np.concatenate([beyond[:1] - 1, beyond]) if beyond[0] > 0 else beyond  # no gap
            ax.plot(bond[beyond], h[beyond], ls, color=line.get_color(), lw=0.9, alpha=0.6)
    if np.any(~stable):
        ax.plot([], [], "-", color="0.5", lw=0.9, alpha=0.6, label="beyond it: unstable to lobes")
    xs = np.linspace(0.0, bond.max(), 50)
    ax.plot(xs, 1.0 + xs, ":", color="0.3", lw=1.2, label=r"linear limit $1 + \Sigma$")
    ax.axvline(bifurcation, color="C3", lw=1.0)
    ax.text(
        bifurcation,
        0.97,
        f" two-lobed\n bifurcation\n Σ = {bifurcation:.4f}",
        color="C3",
        transform=ax.get_xaxis_transform(),
        va="top",
        ha="left",
        fontsize=8,
    )
    if virial is not None:
        ax.axvline(virial, color="C3", lw=0.8, ls=":", label=f"virial estimate, Σ = {virial:.4f}")
    if mps_points is not None and hasattr(mps_points, "columns") and "ratio" in mps_points.columns:
        # one marker per spacing: the points' convergence towards the second-moment curve
        for i, (ratio, g) in enumerate(sorted(mps_points.groupby("ratio"), key=lambda kv: kv[0])):
            ax.plot(
                g["bond"],
                g["H"],
                "osD^v"[i % 5],
                ms=5,
                color=f"C{(i + 4) % 10}",
                mfc="white" if i < 2 else None,
                mew=1.3,
                label=f"MPS a/{ratio:g} (settled, second moments)",
            )
    elif mps_points is not None:
        if hasattr(mps_points, "columns"):
            pts = np.column_stack(
                [mps_points["bond"], mps_points["H"]]
                + ([mps_points["H_err"]] if "H_err" in mps_points.columns else [])
            )
        else:
            pts = np.atleast_2d(np.asarray(mps_points, float))
        err = pts[:, 2] if pts.shape[1] > 2 else None
        ax.errorbar(
            pts[:, 0],
            pts[:, 1],
            yerr=err,
            fmt="o",
            ms=5,
            color="k",
            mfc="white",
            capsize=2,
            label="MPS (settled)",
        )
    ax.set_xlabel(r"rotational Bond number $\Sigma = \rho\Omega^2 a^3 / 8\sigma$ [–]")
    ax.set_ylabel("aspect ratio H = width / height [–]")
    ax.set_xlim(0.0, bond.max() * 1.02)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 0.92), frameon=False)
    fwd, inv = _spin_axis(bond, mat["radius"], mat["density"], mat["surface_tension"])
    top = ax.secondary_xaxis("top", functions=(fwd, inv))
    fmax = float(fwd(bond.max()))
    # a square-root axis: ticks below 20 rev/s would crowd at the left end
    top.set_xticks(list(range(20, int(fmax) + 1, 10 if fmax < 100 else 20)))
    top.set_xlabel(f"spin rate at a = {mat['radius'] * 1e3:.1f} mm, glycerol [rev/s]")
    if two:
        panel_label(ax, "(a)")
        bx = axes[0, 1]
        for i, sh in enumerate(shapes):
            s, z = sh.meridian(201)
            bx.plot(
                np.concatenate([s, -s[::-1]]),
                np.concatenate([z, z[::-1]]),
                color=f"C{i}",
                lw=1.3,
                solid_capstyle="round",
                label=f"Σ = {sh.bond:.3f}, H = {sh.aspect_ratio:.2f}",
            )
        bx.set_aspect("equal")
        bx.set_xlabel("x / a [–]")
        bx.set_ylabel("z / a [–]")
        bx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2, frameon=False)
        panel_label(bx, "(b) meridians")
    return fig


def spin_up_figure(table, summary: dict):
    """The long coupled run against the drag-limited spin-up (``validation.spin_up``).

    ``table``: bins with t, omega (the run, rev/s), omega_model, H, H_branch; ``summary``: its
    omega_terminal and omega_bifurcation (rev/s), bond_terminal, bifurcation_bond.  (a) |spin| of the run
    and of the model against t, with the terminal spin and the spin of the two-lobed bifurcation
    (as horizontal lines: the model stops below it when Sigma_inf is); (b) H of the run and the
    at-rest H plus the rotating branch's deformation at the run's own Sigma(t)."""
    t = np.asarray(table["t"], float)
    fig, axes = figure(1, 2, figsize=(10.0, 4.0))
    ax = axes[0]
    ax.plot(
        t, np.abs(table["omega"]), "o", ms=3.5, color="C0", label="coupled MPS-DPSM run (a/6, 0.1 s bins)"
    )
    ax.plot(t, np.abs(table["omega_model"]), "-", color="C1", label="drag-limited model (torque fitted)")
    om_bif = summary["omega_bifurcation"]
    ax.axhline(summary["omega_terminal"], color="C1", ls=":", lw=1.0)
    ax.axhline(om_bif, color="C3", ls="--", lw=1.0)
    for level, text, colour in (
        (summary["omega_terminal"], f"terminal spin: Σ∞ = {summary['bond_terminal']:.3f}", "C1"),
        (om_bif, f"two-lobed bifurcation Σ = {summary['bifurcation_bond']:.4f}", "C3"),
    ):
        ax.text(
            0.02,
            level,
            text,
            va="bottom",
            ha="left",
            fontsize=8,
            color=colour,
            transform=ax.get_yaxis_transform(),
        )
    ax.set_ylim(0.0, 1.12 * om_bif)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|spin rate| (rev/s)")
    ax.legend(loc="center right", fontsize=8)
    panel_label(ax, "(a)")
    ax = axes[1]
    ax.plot(t, table["H"], "o", ms=3.5, color="C0", label="run (0.1 s bins)")
    ax.plot(t, table["H_branch"], "-", color="C2", label="H at rest + rotating branch at the run's Σ(t)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("H (second moments)")
    ax.legend(loc="lower right", fontsize=8)
    panel_label(ax, "(b)")
    return fig


def lobe_growth_figure(series: dict, table, model_curve, bifurcation: float):
    """The two-lobed bifurcation of the MPS drop (``pipeline.rotating.lobe_table``).

    ``series``: run tag (s0.33_a12) -> (t, |w|), the two-lobed amplitude of each seeded run;
    ``table``: its rows (tag, bond, spacing_ratio, bond_settled, envelope_rate, model_rate);
    ``model_curve``: bond, rate of the linear Ritz model.  (a) |w| against t at the finest
    spacing, log scale, with the envelope fitted from 10 ms on; (b) the envelope's growth rate
    against the settled Sigma at every spacing, the model's curve, the exact bifurcation."""
    from ..validation.rotating_study import LOBE_ENVELOPE_START

    fig, axes = figure(1, 2, figsize=(10.0, 4.0))
    ax = axes[0]
    finest = float(table["spacing_ratio"].max())
    rows = table[table["spacing_ratio"] == finest].sort_values("bond_settled")
    for k, r in enumerate(rows.itertuples()):
        if r.tag not in series:
            continue
        t, w = series[r.tag]
        colour = f"C{k}"
        ax.semilogy(
            t * 1e3, w, color=colour, lw=0.9, label=f"Σ = {r.bond_settled:.3f}: {r.envelope_rate:+.1f} 1/s"
        )
        # the fitted envelope: slope envelope_rate through the window's mean of ln |w|
        keep = t >= LOBE_ENVELOPE_START
        tk = t[keep]
        c = np.mean(np.log(w[keep])) - r.envelope_rate * np.mean(tk)
        ax.semilogy(tk * 1e3, np.exp(c + r.envelope_rate * tk), "--", color=colour, lw=1.2)
    ax.axvline(LOBE_ENVELOPE_START * 1e3, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("two-lobed amplitude |w|")
    ax.set_title(f"a/{finest:g}: seeded lobes (dashed: envelope fitted from 10 ms)", fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    panel_label(ax, "(a)")
    ax = axes[1]
    ax.plot(model_curve["bond"], model_curve["rate"], "-", color="0.3", lw=1.2, label="linear Ritz model")
    markers = "os^Dv"
    for k, (ratio, g) in enumerate(table.groupby("spacing_ratio")):
        ax.plot(
            g["bond_settled"],
            g["envelope_rate"],
            markers[k % len(markers)],
            ms=6,
            mfc="none",
            color=f"C{k}",
            label=f"MPS a/{ratio:g}",
        )
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.axvline(bifurcation, color="C3", ls="--", lw=1.0)
    ax.text(
        bifurcation,
        0.97,
        f" bifurcation\n Σ = {bifurcation:.4f}",
        color="C3",
        fontsize=8,
        va="top",
        transform=ax.get_xaxis_transform(),
    )
    ax.set_xlabel("settled Σ")
    ax.set_ylabel("growth rate of the lobes (1/s)")
    ax.legend(loc="lower right", fontsize=8)
    panel_label(ax, "(b)")
    return fig


def lobes_long_figure(series, summary: dict, row: dict):
    """The seeded run past the bifurcation, until the lobes settle (``pipeline.rotating.
    lobes_long_series`` / ``lobes_long_summary``): (a) the two-lobed amplitude |w| against t, log
    scale, with its last quarter's mean; (b) the ratio of the principal axes in the spin plane and
    the spin rate (right axis): the lobed drop turns slower as its moment of inertia grows (L is
    conserved)."""
    t = np.asarray(series["t"], float) * 1e3
    fig, axes = figure(1, 2, figsize=(10.0, 4.0))
    ax = axes[0]
    ax.semilogy(t, series["amplitude"], color="C0", lw=1.2, label="MPS")
    ax.axhline(
        summary["amplitude"], color="C1", ls="--", lw=1.0, label=f"last quarter: {summary['amplitude']:.3f}"
    )
    ax.axvspan(0.75 * t[-1], t[-1], color="0.9", lw=0)
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("two-lobed amplitude |w|")
    ax.set_title(
        f"Σ0 = {row['bond']:g} (above the bifurcation), a/{row['spacing_ratio']:g}, seeded |w| = "
        f"{summary['amplitude_start']:.3f}",
        fontsize=9,
    )
    ax.legend(loc="lower right", fontsize=8)
    panel_label(ax, "(a)")
    ax = axes[1]
    ax.plot(t, series["axis_ratio"], color="C0", lw=1.2, label="axis ratio in the spin plane")
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("ratio of the principal axes in the spin plane")
    right = ax.twinx()
    right.plot(t, series["omega"], color="C3", lw=1.0, ls="--", label="spin rate")
    right.set_ylabel("spin rate (rad/s)", color="C3")
    right.tick_params(axis="y", colors="C3")
    lines = ax.get_lines() + right.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="center right", fontsize=8)
    panel_label(ax, "(b)")
    return fig
