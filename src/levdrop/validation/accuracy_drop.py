"""What accuracy costs in time, the drop stages (issue 6, part 1): MPS particle spacing and
time step against the exact viscous l = 2 oscillation (``validation.viscous_mode.viscous_drop_mode``)
and the Laplace pressure, and the coupled run's
coupling interval and particle spacing against its finest run (alpha_L, H).

Each point is one `levdrop run` of a shipped scene with overrides (pipeline rules
``accuracy_mps_run`` / ``accuracy_coupled_run``, workflow/rules/accuracy_drop.smk); the
functions here turn the run directories into rows of the shared table format of
``validation.accuracy`` (stage, knob, series, setting, label, x, reference, metric, error,
wall_seconds, is_default, ...), so that its summary (cheapest setting per target, fitted
orders, figure per stage) serves these stages too.  wall_seconds = the run's own wall time
(metrics.json), cpu_seconds its process CPU time when recorded, both without a coupled
run's wall factorisation (``_times``).

Which points run is a profile's ``accuracy`` section (config/profiles/*.yaml): full —
spacing a/6, a/8, a/10, a/12 (the study's) and time step safety factors 0.25, 0.5 (the
default), 0.9 at a/8; coupled interval 0.1 (finest), 0.2 (the article's and the default),
0.4, 0.8 ms at a/8 and spacing a/6, a/8, a/12 at 0.2 ms (finest a/12), 10 ms each.  ci —
fewer and coarser points.  Their fitted orders and theories are in ``accuracy.FIT_SPECS``.
``oscillation_table`` is the l = 2 resolution study (the fits of the spacing series).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import pandas as pd

from .. import io
from .accuracy import ordered
from .measures import REV, fit_damped_oscillation, initial_alpha, laplace_pressure_error
from .theory import lamb_l2
from .viscous_mode import viscous_drop_mode

DEFAULT_RATIO, DEFAULT_SAFETY, DEFAULT_INTERVAL_MS = 12, 0.5, 0.2


def mps_run_name(kind: str, ratio: float, safety: float) -> str:
    """``safety``: the safety factor, or for kinds "semi" and "proj" the time step in s."""
    if kind in ("semi", "proj"):
        return f"{kind}_a{ratio:g}_dt{safety * 1e6:g}us"
    return f"{kind}_a{ratio:g}_sf{safety:g}"


def coupled_run_name(ratio: float, interval_ms: float) -> str:
    return f"a{ratio:g}_dt{interval_ms:g}ms"


def mps_points(settings: Mapping) -> list[tuple[str, float, float]]:
    """(kind, a/l0, safety factor) of every MPS run of a profile's ``accuracy`` ``settings``."""
    p = settings
    pts = [("osc", r, DEFAULT_SAFETY) for r in p["mps_ratios"]] + [
        ("static", r, DEFAULT_SAFETY) for r in p["mps_ratios"]
    ]
    pts += [("osc", p["mps_safety_ratio"], s) for s in p["mps_safety"] if s != DEFAULT_SAFETY]
    # the semi-implicit surface tension (fluid/capillary.py) at fixed time steps (s), beyond the
    # explicit step's capillary limit: kind "semi", its time step in place of the safety factor
    semi = p.get("mps_semi_implicit")
    if semi:
        pts += [("semi", semi["ratio"], dt) for dt in semi["time_steps"]]
        # the same with the exact projection (fluid/projection.py): kind "proj"
        proj = semi.get("projected")
        if proj:
            pts += [("proj", semi["ratio"], dt) for dt in proj["time_steps"]]
    return list(dict.fromkeys(pts))


def coupled_points(settings: Mapping) -> list[tuple[float, float]]:
    """(a/l0, coupling interval in ms) of every coupled run of a profile's ``accuracy`` ``settings``."""
    p = settings
    pts = [(p["coupled_ratio"], dt) for dt in p["coupled_intervals_ms"]]
    pts += [(r, DEFAULT_INTERVAL_MS) for r in p["coupled_ratios"]]
    return list(dict.fromkeys(pts))


def _run(run_dir) -> tuple[dict, pd.DataFrame]:
    run_dir = Path(run_dir)
    return io.read_json(run_dir / "metrics.json"), pd.read_csv(run_dir / "timeseries.csv")


def _times(m: dict) -> dict:
    """The run's wall and CPU time, less the DPSM walls' factorisation of a coupled run.

    The walls are a fixed cost per box and drive, the same at every setting of the knobs a
    table varies, and ~0 when they come from the wall cache (``acoustics.wall_cache``; the
    pipeline's jobs share it): without subtracting them, a point's cost would depend on
    whether another job had filled the cache first.  They run in a one-thread job on one
    BLAS thread, so their CPU time is their wall time."""
    walls = float(m.get("coupling", {}).get("wall_factorisation_seconds", 0.0))
    return {
        "wall_seconds": float(m["wall_seconds"]) - walls,
        "cpu_seconds": float(m.get("cpu_seconds", math.nan)) - walls,
    }


def mps_table(scene_osc, run_dirs: dict, settings: Mapping) -> pd.DataFrame:
    """Rows of stage "mps" from the run directories {(kind, ratio, safety): dir}."""
    from ..scene import load_scene

    p = settings
    s = load_scene(scene_osc)
    mat, a = s.drop.material, s.drop.radius
    lamb = lamb_l2(a, mat.density, mat.surface_tension, mat.kinematic_viscosity)
    # the reference: the exact linear l = 2 mode of the viscous drop (Lamb's formulas are its
    # small-viscosity limit: at Oh = 0.09 its decay time is 21 % longer than a^2/(5 nu))
    exact = viscous_drop_mode(2, a, mat.density, mat.surface_tension, mat.kinematic_viscosity)
    rows = []
    for (kind, ratio, safety), d in run_dirs.items():
        m, ts = _run(d)
        ts = ts[ts["t"] > 0]  # the t = 0 row has no pressure yet
        base = {"stage": "mps", **_times(m), "n_particles": m["n_particles"], "dt": m["time_step"]["dt"]}
        if kind in ("osc", "semi", "proj"):
            fit = fit_damped_oscillation(
                ts["t"].to_numpy(), ts["H"].to_numpy(), lamb["period_damped"], lamb["decay_time"]
            )
            if kind in ("semi", "proj"):  # fixed steps: x is the step
                scheme, knob, detail = "semi-implicit", "time_step_semi_implicit", ""
                if kind == "proj":
                    its = p["mps_semi_implicit"]["projected"]["iterations"]
                    scheme, knob = "semi-implicit, exact projection", "time_step_projected"
                    detail = f" ({its} iterations)"
                x = m["time_step"]["dt"]
                series = f"a/{ratio:g}, {scheme}"
                setting = f"{series}{detail}, dt {x * 1e6:.3g} us"
                label = f"{x * 1e6:.3g} us"
            elif safety == DEFAULT_SAFETY:
                knob, series, x = "particle_spacing", f"dt: {safety:g} x the stability limits", 1.0 / ratio
            else:
                knob, series, x = "safety_factor", f"a/{ratio:g}", m["time_step"]["dt"]
            if kind == "osc":
                setting = f"a/{ratio:g}, dt {safety:g} x limit"
                label = f"a/{ratio:g}" if knob == "particle_spacing" else f"x{safety:g}"
            for ref, val, ref_value in (
                ("l = 2 period", fit["period"], exact["period"]),
                ("l = 2 decay time", fit["decay_time"], exact["decay_time"]),
            ):
                rows.append(
                    {
                        **base,
                        "knob": knob,
                        "series": series,
                        "setting": setting,
                        "label": label,
                        "x": x,
                        "reference": ref,
                        "metric": "|fitted / exact viscous mode - 1|, eps = 0.05",
                        "error": abs(val / ref_value - 1.0),
                        "is_default": kind == "osc" and ratio == DEFAULT_RATIO and safety == DEFAULT_SAFETY,
                    }
                )
            if knob == "safety_factor" and p["mps_safety_ratio"] in p["mps_ratios"]:
                pass  # the default-dt point of this series is the spacing series' a/ratio run (added below)
        else:
            lp = laplace_pressure_error(ts, mat.surface_tension, m["n_particles"], m["spacing"])
            rows.append(
                {
                    **base,
                    "knob": "particle_spacing",
                    "series": f"dt: {safety:g} x the stability limits",
                    "setting": f"a/{ratio:g}, dt {safety:g} x limit",
                    "label": f"a/{ratio:g}",
                    "x": 1.0 / ratio,
                    "reference": "Laplace pressure",
                    "metric": "max over time |p_interior / (2 sigma/a_eq) - 1|",
                    "error": abs(lp["max_relative_error"]),
                    "is_default": ratio == DEFAULT_RATIO,
                }
            )
    table = pd.DataFrame(rows)
    # the time-step series shares its default-dt point with the spacing series
    r0 = p["mps_safety_ratio"]
    shared = table[
        (table["knob"] == "particle_spacing")
        & (table["label"] == f"a/{r0:g}")
        & table["reference"].str.startswith("l = 2")
    ].copy()
    if len(shared):
        shared["knob"], shared["series"], shared["label"] = (
            "safety_factor",
            f"a/{r0:g}",
            f"x{DEFAULT_SAFETY:g}",
        )
        shared["x"] = shared["dt"]
        table = pd.concat([table, shared], ignore_index=True)
    return ordered(table)


def coupled_table(run_dirs: dict, settings: Mapping) -> pd.DataFrame:
    """Rows of stage "coupled" from {(ratio, interval_ms): dir}: alpha_L (first 10 ms or the
    run) and H at the end against the finest run of each series."""
    p = settings
    res = {}
    for key, d in run_dirs.items():
        m, ts = _run(d)
        res[key] = {"m": m, "alpha": -initial_alpha(ts) / REV, "H": float(ts["H"].iloc[-1])}
    rows = []
    series = [
        (
            "coupling_interval",
            [(p["coupled_ratio"], dt) for dt in p["coupled_intervals_ms"]],
            (p["coupled_ratio"], min(p["coupled_intervals_ms"])),
            f"a/{p['coupled_ratio']:g}",
        ),
        (
            "particle_spacing",
            [(r, DEFAULT_INTERVAL_MS) for r in p["coupled_ratios"]],
            (max(p["coupled_ratios"]), DEFAULT_INTERVAL_MS),
            f"interval {DEFAULT_INTERVAL_MS:g} ms",
        ),
    ]
    for knob, keys, finest, name in series:
        ref = res[finest]
        for key in keys:
            if key == finest:
                continue
            r, dt = key
            v = res[key]
            x = dt * 1e-3 if knob == "coupling_interval" else 1.0 / r
            for what, val, exact in (("alpha_L", v["alpha"], ref["alpha"]), ("H", v["H"], ref["H"] - 1.0)):
                err = abs(val / exact - 1.0) if what == "alpha_L" else abs((val - 1.0) / exact - 1.0)
                rows.append(
                    {
                        "stage": "coupled",
                        "knob": knob,
                        "series": name,
                        "setting": f"a/{r:g}, {dt:g} ms",
                        "label": f"{dt:g} ms" if knob == "coupling_interval" else f"a/{r:g}",
                        "x": x,
                        "reference": f"finest run ({coupled_run_name(*finest)}): {what}",
                        "metric": "|alpha_L / finest - 1|"
                        if what == "alpha_L"
                        else "|(H - 1) / (H_finest - 1) - 1| at the end",
                        "error": err,
                        **_times(v["m"]),
                        "n_particles": v["m"]["n_particles"],
                        "is_default": r == DEFAULT_RATIO and dt == DEFAULT_INTERVAL_MS,
                    }
                )
    return ordered(pd.DataFrame(rows))


def oscillation_table(runs: dict, material: dict) -> pd.DataFrame:
    """Fitted period and decay time of the l = 2 oscillation per resolution, with their errors
    against Lamb (damped-oscillator period, a^2/(5 nu)) and against the exact viscous normal
    mode (``viscous_mode.viscous_drop_mode``), both at a_eq (the radius of N l0^3).

    ``runs``: {a/l0: (timeseries DataFrame, n_particles, spacing)}.  The t = 0 row is dropped
    (the series starts with the released state, step 0)."""
    rows = []
    rho, sigma, nu = material["density"], material["surface_tension"], material["kinematic_viscosity"]
    for n, (f, n_particles, spacing) in sorted(runs.items()):
        f = f[f["t"] > 0]
        a_eq = (3 * n_particles * spacing**3 / (4 * math.pi)) ** (1 / 3)
        lamb = lamb_l2(a_eq, rho, sigma, nu)
        exact = viscous_drop_mode(2, a_eq, rho, sigma, nu)
        t, h = f["t"].to_numpy(), f["H"].to_numpy()
        fit = fit_damped_oscillation(t, h, exact["period"], exact["decay_time"])
        rows.append(
            {
                "a_over_l0": n,
                "spacing": spacing,
                "n_particles": n_particles,
                "a_eq": a_eq,
                "period": fit["period"],
                "decay_time": fit["decay_time"],
                "amplitude": fit["amplitude"],
                "offset": fit["offset"],
                "rms_residual": fit["rms_residual"],
                "period_lamb": lamb["period_damped"],
                "decay_time_lamb": lamb["decay_time"],
                "period_exact": exact["period"],
                "decay_time_exact": exact["decay_time"],
                "period_error_lamb": fit["period"] / lamb["period_damped"] - 1,
                "decay_time_error_lamb": fit["decay_time"] / lamb["decay_time"] - 1,
                "period_error": fit["period"] / exact["period"] - 1,
                "decay_time_error": fit["decay_time"] / exact["decay_time"] - 1,
            }
        )
    return pd.DataFrame(rows)
