"""The article's drive over seconds: the levitated drop spun up by the rotating field against the
air's drag, toward the two-lobed bifurcation (issue 14, the coupled case; paper/rotating.md
section 17).

One long coupled run of the article scene (``data/scenes/article_a1p0.yaml``: both fields, the
Reynolds-shear torque, gravity, Stokes air drag) at the ci profile's resolution (a/6, 6 mm wall
cells), with the coupling interval lengthened from the article's 0.2 ms to 1 ms and the midpoint
coupling (``LONG_RUN_OVERRIDES``; measured against 0.2 ms over 0.2 s: the spin within 0.6 %), and
its judgement against the quasi-static model ``rotating_drop.drag_limited_spin_up``:

* the spin: the model's one free parameter, the torque (as the sphere's alpha, rev/s^2), is
  fitted to the whole run's spin (binned over ``BIN`` s, which averages the drop's 13.5 Hz
  vertical swing and its l = 2 ringing); beside it the run's early slope (its first
  ``ALPHA_SPAN`` s, where the drag has taken ~2 %) and the residual: whether the run's spin
  follows the model's exponential approach to the terminal T / D, slowed by the flattening;
* the shape: the levitated drop is already flattened by the radiation pressure (H ~ 1.27 at
  rest), so the run's H is compared with H_rest + (H_rot(Sigma(t)) - 1), the at-rest H plus the
  rotating branch's deformation at the run's own Sigma(t) (small deformations add to first
  order; the cross term is second order, ~(H_rest - 1) Sigma).

    python -m levdrop.pipeline.spin_up --end 6.5 --out DIR          # the run (~30 min, 1 core)
    python -m levdrop.pipeline.spin_up --analyse DIR                # its table, summary, figure

(``pipeline.spin_up``) writes DIR/spin_up.csv (the binned series beside the model),
DIR/spin_up.json (the summary) and DIR/spin_up.png.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar

from ..scene import load_scene
from .measures import REV, linear_slope
from .rotating_drop import (
    angular_velocity,
    bifurcation_bond,
    bond_number,
    drag_limited_spin_up,
    equilibrium_shape,
)

SCENE = Path(__file__).resolve().parents[3] / "data" / "scenes" / "article_a1p0.yaml"
# the ci profile's coupled resolution (config/profiles/ci.yaml) and a 1 ms coupling interval: the
# spin-up is quasi-static (seconds against a^2/nu = 50 ms and the 10 ms l = 2 period), and 1 ms
# keeps the spin within 0.6 % of the 0.2 ms run over 0.2 s (paper/rotating.md section 17) at
# 0.26 s of wall per simulated ms instead of 0.6 s; the midpoint coupling, because the held one's
# lag of half an interval pumps the drop's swing in the trap (omega^2 interval / 4 = 1.8 1/s at
# 13.5 Hz): with it the drop left the trap at 0.75 s (section 17)
LONG_RUN_OVERRIDES = {
    "numerics.mps.particle_spacing": 1.0e-3 / 6,
    "numerics.dpsm.wall_source_spacing": 6.0e-3,
    "numerics.coupling_interval": 1.0e-3,
    "numerics.coupling_scheme": "midpoint",
    "numerics.snapshot_interval": 0.1,
}
ALPHA_SPAN = 0.2  # s: the early slope's window (the drag's share by then: t / (2 tau) = 2.3 %)
REST_SPAN = (0.1, 0.5)  # s: the bins whose mean H is the drop's H at rest (``analyse``)
BIN = 0.1  # s: the bins of the comparison (averages the 13.5 Hz swing and the l = 2 ringing)
# the Sigma grid of the branch's I and H (each a shooting solve, cached): the model's I(Sigma) and
# the H_branch column interpolate on it (piecewise linear over 0.01: < 1e-4 of H)
BRANCH_GRID = np.linspace(0.0, 0.55, 56)


def run_long(end_time: float, out_dir, progress: bool = True) -> dict:
    """The long coupled run into ``out_dir`` (``levdrop run`` semantics: resumable)."""
    from ..fluid.run import run_scene

    keys = dict(LONG_RUN_OVERRIDES, **{"numerics.end_time": float(end_time)})
    return run_scene(load_scene(SCENE, keys), out_dir, progress=progress)


def binned(ts: pd.DataFrame, width: float = BIN) -> pd.DataFrame:
    """Means of t, omega_z [rev/s] and H over consecutive bins of ``width`` s (complete bins only)."""
    t = ts["t"].to_numpy()
    k = np.floor((t - t[0]) / width).astype(int)
    g = ts.assign(bin=k).groupby("bin")
    out = pd.DataFrame({"t": g["t"].mean(), "omega": g["omega_z"].mean(), "H": g["H"].mean(), "n": g.size()})
    full = out["n"] >= 0.9 * out["n"].max()
    return out[full].drop(columns="n").reset_index(drop=True)


def analyse(ts: pd.DataFrame, scene=None) -> tuple[dict, pd.DataFrame]:
    """(summary, table) of a long run's series against the drag-limited model."""
    scene = scene or load_scene(SCENE)
    d = scene.drop
    a, rho, sigma = d.radius, d.material.density, d.material.surface_tension
    eta_air = scene.medium.density * scene.medium.kinematic_viscosity
    early = ts[ts["t"] <= ts["t"].iloc[0] + ALPHA_SPAN + 1e-12]
    slope, _ = linear_slope(early["t"].to_numpy(), early["omega_z"].to_numpy())  # rev/s^2
    spin_sign = math.copysign(1.0, slope)
    alpha = abs(slope)
    table = binned(ts)
    tb, wb = table["t"].to_numpy(), np.abs(table["omega"].to_numpy())

    def model_at(al):
        return drag_limited_spin_up(al, a, rho, sigma, eta_air, tb, bonds_table=BRANCH_GRID)

    # the torque that the whole run's spin follows best (one parameter); beside it the early slope
    fit = minimize_scalar(
        lambda al: float(np.sum((model_at(al)["omega"] / REV - wb) ** 2)),
        bounds=(0.5 * alpha, 1.5 * alpha),
        method="bounded",
        options={"xatol": 1e-6 * alpha},
    )
    alpha_fit = float(fit.x)
    model = model_at(alpha_fit)
    table["omega_model"] = spin_sign * model["omega"] / REV
    table["bond"] = [bond_number(REV * abs(w), a, rho, sigma) for w in table["omega"]]
    # H at rest: the mean over the bins of 0.1-0.5 s (the first holds the start's flattening
    # transient), where the drop spins at < 5 rev/s, Sigma < 2e-3 (H - 1 of the branch < 2e-3)
    early_bins = table[(table["t"] >= REST_SPAN[0]) & (table["t"] < REST_SPAN[1])]
    rest = float((early_bins if len(early_bins) else table.iloc[:1])["H"].mean())
    # the series' H is the second-moment one (fluid.diagnostics), so is the branch's
    h_grid = np.array([equilibrium_shape(float(b)).aspect_ratio_moments for b in BRANCH_GRID])
    table["H_branch"] = rest + np.interp(table["bond"], BRANCH_GRID, h_grid) - 1.0
    last = table.iloc[-1]
    summary = {
        "t_end": float(ts["t"].iloc[-1]),
        "alpha_early": alpha,  # rev/s^2, the slope of the first ALPHA_SPAN s
        "alpha_fit": alpha_fit,  # rev/s^2, the model's torque fitted to the whole run
        "alpha_span": ALPHA_SPAN,
        "tau_sphere": model["tau_sphere"],
        "omega_terminal": model["omega_terminal"] / REV,  # rev/s
        "bond_terminal": model["bond_terminal"],
        "time_to_bifurcation": model["time_to_bifurcation"],
        "bifurcation_bond": bifurcation_bond(),
        "omega_bifurcation": angular_velocity(bifurcation_bond(), a, rho, sigma) / REV,  # rev/s
        "omega_end": float(abs(last["omega"])),
        "omega_model_end": float(abs(last["omega_model"])),
        "omega_error_end": float(abs(last["omega"]) / abs(last["omega_model"]) - 1.0),
        "omega_error_max": float(
            np.max(np.abs(table["omega"] / table["omega_model"] - 1.0)[table["t"] > 0.5])
        ),
        "bond_end": float(last["bond"]),
        "H_rest": rest,
        "H_end": float(last["H"]),
        "H_branch_end": float(last["H_branch"]),
        # what the spin adds to H by the end (the branch's) against how far the run's bins stray
        # from the at-rest H plus the branch (the swing modulates the radiation pressure's squeeze)
        "H_spin_change_end": float(last["H_branch"] - rest),
        "H_departure_rms": float(
            np.sqrt(np.mean((table["H"] - table["H_branch"])[table["t"] >= REST_SPAN[0]] ** 2))
        ),
    }
    return summary, table
