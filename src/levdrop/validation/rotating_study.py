"""The MPS side of the spinning-drop study (issue 14): run a free drop started close to the
rotating equilibrium at a rotational Bond number Sigma, and judge its settled shape against the
theory of ``rotating_drop``.

A point is the scene ``data/scenes/rotating_drop.yaml`` with the overrides of
``start_overrides``: the spheroid with the equilibrium's moment of inertia, spun at the
equilibrium's Omega (``rotating_drop.spheroid_start``), at the spacing a / ratio.  A run
conserves its angular momentum L, so the drop settles wherever the MPS equilibrium of that L
lies; the judgement is therefore self-consistent (paper/rotating.md section 9): the settled
Omega gives the settled Sigma = rho Omega^2 a^3 / (8 sigma), and the H of the body's second
moments (``body_aspect_ratio``: each particle's cell stretched as the start) is compared with
the theory's ``H_moments`` at that Sigma, as the relative error of H - 1.

    python -m levdrop.validation.rotating_study --bond 0.1 0.2 --ratio 6 8 --out DIR

prints the table (and writes DIR/rotating_study.csv); an a/12 point costs ~80 s (25 ms, 1 875
steps at 0.5 of the capillary limit, 2 cores; paper/rotating.md section 13).  ``--lobes E``
seeds the two-lobed mode (drop.initial.deformation_m2 = E) and fits its prograde and
retrograde waves against the Ritz model of ``rotating_drop`` (section 14).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from ..fluid.lattice import cell_axes
from ..io import write_csv
from ..scene import SceneError, load_scene, parse_overrides
from .measures import REV
from .rotating_drop import (
    angular_velocity,
    bond_number,
    equilibrium_shape,
    lobe_mode_dynamics,
    spheroid_start,
)

SCENE = Path(__file__).resolve().parents[3] / "data" / "scenes" / "rotating_drop.yaml"
# the settled values are means over the last part of the run: the l = 2 transient of the start
# decays with a^2/(5 nu) = 4 ms at 50 cSt; the window spans ~one rotating-frame l = 2 period
SETTLED_FRACTION = 0.4


def start_overrides(
    bond: float, spacing_ratio: float, radius: float, density: float, surface_tension: float
) -> dict:
    """Scene overrides (``scene.apply_overrides``) of a start close to the equilibrium at ``bond``."""
    if not 0.0 <= bond < 0.55:
        raise SceneError(
            "bond", f"{bond!r}: the study's Sigma must be in [0, 0.55) (the axisymmetric branch)"
        )
    if spacing_ratio < 4:
        raise SceneError(
            "spacing_ratio", f"{spacing_ratio!r}: a / l0 must be >= 4 (a drop of a few particles)"
        )
    start = spheroid_start(bond)
    return {
        "drop.initial.spin": [0.0, 0.0, angular_velocity(bond, radius, density, surface_tension)],
        "drop.initial.deformation_l2": float(start["deformation_l2"]),
        "numerics.mps.particle_spacing": radius / spacing_ratio,
    }


def body_second_moments(
    ts: pd.DataFrame, n_particles: int, spacing: float, density: float, cells=(1.0, 1.0, 1.0)
) -> tuple[np.ndarray, np.ndarray]:
    """The body's second moments per unit mass about the centroid, per row of a series: the
    diagonal (rows, 3) and the xy entry (rows,).  The centres' come from the series' inertia
    tensor, M_ii = (tr I / 2 - I_ii) / (rho l0^3 N), M_xy = -I_xy / (rho l0^3 N); each cell adds
    its own on the diagonal, l0^2/12 times its axes' factors ``cells`` squared
    (``lattice.cell_axes``; the round cube by default)."""
    inertia = ts[["Ixx", "Iyy", "Izz"]].to_numpy()
    mass = density * spacing**3 * n_particles
    m = (0.5 * inertia.sum(axis=1, keepdims=True) - inertia) / mass
    m = m + spacing * spacing / 12.0 * np.asarray(cells, float) ** 2
    return m, -ts["Ixy"].to_numpy() / mass if "Ixy" in ts else np.zeros(len(ts))


def body_aspect_ratio(
    ts: pd.DataFrame, n_particles: int, spacing: float, density: float, cells
) -> np.ndarray:
    """H of the body the particles stand for, per row of a series: sqrt((M_xx + M_yy) / (2 M_zz))
    of ``body_second_moments`` with each cell stretched as the start (``cells``).

    The series' H adds the round cube's l0^2/12 on every axis.  On the affinely stretched
    start that misses the stretch, and the start spheroid's H - 1 comes out 1.25 / 0.71 /
    0.32 / 0.18 % low at a/6, a/8, a/12, a/16 on spherical shells (Sigma0 = 0.1; 1.58 ...
    0.22 % at 0.3), an h^2 error of the measure alone, while with the stretched cells it is
    exact to 0.02 % (paper/rotating.md section 20).  The settling flow moves the particles by
    a fraction of l0, so the cells keep their start's shape to that order."""
    m, _ = body_second_moments(ts, n_particles, spacing, density, cells)
    return np.sqrt(0.5 * (m[:, 0] + m[:, 1]) / m[:, 2])


def settled(ts: pd.DataFrame, radius: float, density: float, surface_tension: float, h) -> dict:
    """The settled state of a run's series and its judgement against the theory; ``h`` is the
    H of the body per row (``body_aspect_ratio``)."""
    t = ts["t"].to_numpy()
    in_window = t >= t[-1] - SETTLED_FRACTION * (t[-1] - t[0])
    last = ts[in_window]
    omega = float(REV * last["omega_z"].mean())  # rev/s in the series
    bond = bond_number(omega, radius, density, surface_tension)
    h_window = np.asarray(h, float)[in_window]
    h_mean = float(h_window.mean())
    h_theory = equilibrium_shape(bond).aspect_ratio_moments
    lz = ts["Lz"].to_numpy()
    finite = bool(np.all(np.isfinite(ts.select_dtypes("number").to_numpy())))
    return {
        "omega_settled": omega,
        "bond_settled": bond,
        "H": h_mean,
        "H_spread": float(h_window.max() - h_window.min()),
        "H_series": float(last["H"].mean()),
        "H_theory": h_theory,
        # a drop at rest (Sigma = 0) has no H - 1 or L to compare relatively
        "H_minus_1_error": (h_mean - 1.0) / (h_theory - 1.0) - 1.0 if h_theory - 1.0 > 1e-9 else math.nan,
        "L_drift": float(np.max(np.abs(lz / lz[0] - 1.0))) if lz[0] != 0 else math.nan,
        "volume_change": float(ts["volume"].iloc[-1] / ts["volume"].iloc[0] - 1.0),
        "finite": finite,
    }


def run_point(
    bond: float, spacing_ratio: float, out_dir, end_time: float | None = None, progress=False, overrides=None
) -> dict:
    """Run one point of the study into ``out_dir`` (a run directory) and judge it; ``overrides``
    (dotted scene keys, ``scene.apply_overrides``) go on top of the start's, which is computed
    for the drop they describe (a changed radius, density or surface tension moves the start)."""
    from ..fluid.run import run_scene

    overrides = dict(overrides or {})
    d = load_scene(SCENE, overrides).drop
    keys = start_overrides(bond, spacing_ratio, d.radius, d.material.density, d.material.surface_tension)
    keys.update(overrides)
    if end_time is not None:
        keys["numerics.end_time"] = end_time
    scene = load_scene(SCENE, keys)
    t0, c0 = time.perf_counter(), time.process_time()
    metrics = run_scene(scene, out_dir, progress=progress)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ts = pd.read_csv(Path(out_dir) / "timeseries.csv")
    row = {"bond": bond, "spacing_ratio": spacing_ratio, "particles": int(metrics["n_particles"])}
    d = scene.drop
    cells = cell_axes(scene.numerics.mps.lattice, d.initial.deformation_l2, d.initial.deformation_m2)
    h = body_aspect_ratio(
        ts, row["particles"], scene.numerics.mps.particle_spacing, d.material.density, cells
    )
    row.update(settled(ts, d.radius, d.material.density, d.material.surface_tension, h))
    # the process CPU time beside the wall time: the accuracy tables rank by it (a point's wall
    # time varies with what else runs on the 2 cores, ``validation.accuracy.with_cost``)
    row.update(steps=int(metrics["steps"]), wall_seconds=wall, cpu_seconds=cpu)
    if scene.drop.initial.deformation_m2:
        row.update(
            judge_lobes(
                ts, d.radius, d.material.density, d.material.surface_tension, d.material.kinematic_viscosity
            )
        )
    return row


# --------------------------------------------------------------------------- the two-lobed mode
def lobe_amplitude(ts: pd.DataFrame) -> np.ndarray:
    """The complex amplitude of the two-lobed (m = 2) shape, w = (M_xx - M_yy + 2 i M_xy) / (M_xx +
    M_yy) from the second moments M = tr(I)/2 E - I about the centroid: a pattern x^2 - y^2 turned
    by psi about z has w proportional to exp(2 i psi); the axisymmetric drop has w = 0."""
    return ((ts["Iyy"] - ts["Ixx"]).to_numpy() - 2j * ts["Ixy"].to_numpy()) / ts["Izz"].to_numpy()


def lobe_rates_theory(bond: float, radius: float, density: float, surface_tension: float, nu: float):
    """The two complex rates s (1/s) of the m = 2 mode in the LAB frame, w ~ exp(s t), from the
    Ritz model of ``rotating_drop.lobe_mode_dynamics`` (rotating frame) plus 2 i Omega (the
    pattern turns with the frame), sorted by frequency (retrograde first)."""
    t0 = math.sqrt(density * radius**3 / surface_tension)
    oh = density * nu / math.sqrt(density * surface_tension * radius)
    mode = lobe_mode_dynamics(bond)
    omega = angular_velocity(bond, radius, density, surface_tension)
    rates = mode.roots(oh)[:2] / t0 + 2j * omega
    return np.array(sorted(rates, key=lambda z: z.imag))


def fit_lobe_rates(t: np.ndarray, w: np.ndarray, guess) -> dict:
    """Fit w(t) = A exp(s1 t) + B exp(s2 t) + C (C: the lattice's and the seed's static m = 2
    content) by least squares from the ``guess`` rates; the rates sorted by frequency, and the
    relative misfit."""
    t = np.asarray(t, float) - t[0]

    def model(p):
        return (
            (p[0] + 1j * p[1]) * np.exp((p[4] + 1j * p[5]) * t)
            + (p[2] + 1j * p[3]) * np.exp((p[6] + 1j * p[7]) * t)
            + (p[8] + 1j * p[9])
        )

    def residual(p):
        e = model(p) - w
        return np.r_[e.real, e.imag]

    g = sorted(guess, key=lambda z: z.imag)
    p0 = [w[0].real / 2, 0.0, w[0].real / 2, 0.0, g[0].real, g[0].imag, g[1].real, g[1].imag, 0.0, 0.0]
    sol = least_squares(residual, p0, x_scale="jac")
    rates = sorted([sol.x[4] + 1j * sol.x[5], sol.x[6] + 1j * sol.x[7]], key=lambda z: z.imag)
    misfit = float(np.linalg.norm(residual(sol.x)) / np.linalg.norm(np.r_[w.real, w.imag]))
    return {"rates": np.array(rates), "misfit": misfit}


# the seed's fast transient (higher modes of the affine start, the l = 2 m = 0 adjustment) is left
# out of the fit: 1 ms, a tenth of the l = 2 period
LOBE_FIT_START = 1.0e-3


# the envelope's window: from 10 ms on, when the fast (retrograde) wave, damped at ~350 1/s at
# 50 cSt, has fallen by e^-3.5 and |w| is the slow (prograde) wave alone
LOBE_ENVELOPE_START = 1.0e-2


def lobe_envelope_rate(t: np.ndarray, w: np.ndarray, start: float = LOBE_ENVELOPE_START) -> float:
    """The growth rate [1/s] of the two-lobed amplitude's envelope: the least-squares slope of
    ln |w| from ``start`` on.  The sign of the slow wave's real part — the bifurcation's test —
    without the two-exponential fit, which is ill-posed once the fast wave has decayed (its
    misfit is 3-10 % at 50 cSt: paper/rotating.md section 17)."""
    t = np.asarray(t, float)
    keep = t >= start
    if keep.sum() < 3:
        raise ValueError(f"the series needs rows after t = {start} s for the lobes' envelope")
    return float(np.polyfit(t[keep], np.log(np.abs(np.asarray(w)[keep])), 1)[0])


def judge_lobes(ts: pd.DataFrame, radius: float, density: float, surface_tension: float, nu: float) -> dict:
    """The m = 2 mode of a seeded run against the Ritz model at the run's own mean Omega."""
    omega = float(REV * ts["omega_z"].mean())
    bond = bond_number(omega, radius, density, surface_tension)
    theory = lobe_rates_theory(bond, radius, density, surface_tension, nu)
    keep = ts["t"].to_numpy() >= LOBE_FIT_START
    fit = fit_lobe_rates(ts["t"].to_numpy()[keep], lobe_amplitude(ts)[keep], theory)
    s, r = fit["rates"], theory
    return {
        "bond_mean": bond,
        "rate_retrograde": s[0],
        "rate_prograde": s[1],
        "theory_retrograde": r[0],
        "theory_prograde": r[1],
        "frequency_error_retrograde": s[0].imag / r[0].imag - 1.0,
        "frequency_error_prograde": s[1].imag / r[1].imag - 1.0,
        "splitting_error": (s[1].imag - s[0].imag) / (r[1].imag - r[0].imag) - 1.0,
        "decay_ratio_retrograde": s[0].real / r[0].real,
        "decay_ratio_prograde": s[1].real / r[1].real,
        "lobe_fit_misfit": fit["misfit"],
        "envelope_rate": lobe_envelope_rate(ts["t"].to_numpy(), lobe_amplitude(ts)),
    }


def format_lobes(r: dict) -> str:
    return (
        f"    m = 2: retrograde {r['rate_retrograde'].real:+.1f}{r['rate_retrograde'].imag:+.1f}i "
        f"(model {r['theory_retrograde'].real:+.1f}{r['theory_retrograde'].imag:+.1f}i), prograde "
        f"{r['rate_prograde'].real:+.1f}{r['rate_prograde'].imag:+.1f}i (model "
        f"{r['theory_prograde'].real:+.1f}{r['theory_prograde'].imag:+.1f}i) 1/s; frequency errors "
        f"{100 * r['frequency_error_retrograde']:+.2f} / {100 * r['frequency_error_prograde']:+.2f} %, "
        f"splitting {100 * r['splitting_error']:+.2f} %, decay / model {r['decay_ratio_retrograde']:.2f} / "
        f"{r['decay_ratio_prograde']:.2f}, fit misfit {r['lobe_fit_misfit']:.3f}; envelope "
        f"{r['envelope_rate']:+.1f} 1/s from {1e3 * LOBE_ENVELOPE_START:g} ms on"
    )


def format_row(r: dict) -> str:
    """One line of the printed table."""
    return (
        f"Sigma0 {r['bond']:5.3f} a/{r['spacing_ratio']:<4g} N {r['particles']:6d}: "
        f"settled Sigma {r['bond_settled']:.4f}, H {r['H']:.4f} (theory {r['H_theory']:.4f}), "
        f"H-1 error {100 * r['H_minus_1_error']:+6.2f} %, L drift {100 * r['L_drift']:.3f} %, "
        f"V change {100 * r['volume_change']:+.2f} %, {r['steps']} steps, {r['wall_seconds']:.0f} s"
    )


def main(argv=None) -> None:  # pragma: no cover - a study run on purpose
    ap = argparse.ArgumentParser(
        prog="python -m levdrop.validation.rotating_study", description=__doc__.split("\n")[0]
    )
    ap.add_argument("--bond", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    ap.add_argument("--ratio", type=float, nargs="+", default=[6, 8, 12])
    ap.add_argument("--end", type=float, default=None, help="end time [s] (the scene's 25 ms by default)")
    ap.add_argument("--out", required=True, help="directory for the runs and rotating_study.csv")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", help="a scene key for every point")
    ap.add_argument(
        "--lobes",
        type=float,
        default=0.0,
        metavar="E",
        help="seed the two-lobed mode (deformation_m2) and fit it",
    )
    args = ap.parse_args(argv)
    extra = parse_overrides(args.set)
    if args.lobes:
        extra["drop.initial.deformation_m2"] = args.lobes
    out = Path(args.out)
    rows = []
    for bond in args.bond:
        for ratio in args.ratio:
            rows.append(run_point(bond, ratio, out / f"bond{bond:g}_a{ratio:g}", args.end, overrides=extra))
            print(format_row(rows[-1]), flush=True)
            if "rate_prograde" in rows[-1]:
                print(format_lobes(rows[-1]), flush=True)
    table = pd.DataFrame(rows)
    for col in table.columns:  # complex rates as two real columns
        if table[col].dtype == complex:
            table[col + "_re"], table[col + "_im"] = table[col].to_numpy().real, table[col].to_numpy().imag
            table = table.drop(columns=col)
    write_csv(out / "rotating_study.csv", table)


if __name__ == "__main__":  # pragma: no cover
    main()
