"""levdrop against a particle code people would pick instead (issue 16, goal 1): the same free
l = 2 oscillation (a = 1.0 mm glycerol, eps = 0.05, zero gravity) in levdrop and in
SPlisHSPlasH 2.19 (DFSPH, Weiler et al. 2018 implicit viscosity, Akinci et al. 2013 surface
tension), side by side in one run, alternating; the fitted period and decay time of H(t)
against the exact viscous mode (``validation.viscous_mode.viscous_drop_mode``, fitted with
``validation.measures.fit_damped_oscillation``) and the wall time per simulated millisecond.
Prints a table.

    python benchmarks/bench_peer.py [--ratios 6 12] [--end-time 0.03] [--threads 2]
        [--repeats 1] [--levdrop-rows explicit semi_implicit projected projected_0.4ms]
        [--levdrop-set KEY=VALUE ...] [--peer-python .venv-peer/bin/python] [--peer-gamma G]

levdrop's rows (``LEVDROP_ROWS``): the explicit default; the semi-implicit surface tension at
one step per 0.2 ms coupling interval; the same with the exact projection
(``numerics.mps.projection_iterations`` 4, fluid/projection.py); and that at 0.4 ms steps, the
free drop's coupling interval set to the step (the interval caps a free drop's step too).

The peer is the optional extra ``peer`` (``pip install -e .[peer]``, i.e. pysplishsplash, in a
venv of its own: ``python -m venv .venv-peer && .venv-peer/bin/pip install pysplishsplash``).
Two things a headless run of it needs, found the hard way:

* ``import pysplishsplash`` segfaults here: the wheel bundles its own libGLdispatch, which
  clashes with the system's; loading the system's first works around it
  (``LD_PRELOAD=/usr/lib/x86_64-linux-gnu/libGLdispatch.so.0``, what this script does when
  that file exists; ``--ld-preload`` to change it).
* the run ends at the scene's ``Configuration.stopAt`` (``SimulatorBase.init(stopAt=...)`` does
  not end a headless run).
* the material's ``surfaceTension`` and ``viscosity`` in the scene file do not reach the
  methods here: read back after ``initSimulation`` they are the defaults (gamma 0.05 and a
  viscosity of 0.01 m^2/s, 500x glycerol's, which freezes the drop), so they are set on the
  method objects (``setValueFloat``) and read back into the child's output ("applied").

The peer's drop is the l = 2 shape r = a (1 + eps P2(cos theta)) (volume-preserving radius)
given as a closed triangle mesh that SPlisHSPlasH samples with particles of radius l0/2 (its
own initial arrangement, as a user would make it); H is computed from the particle positions
at every time step with the same second-moment formula as levdrop's (``fluid.diagnostics``),
inside a time-step callback whose own time is subtracted from the peer's wall time.  Akinci's
coefficient gamma is not the physical sigma (its two force terms do not even share units), so
unless ``--peer-gamma`` is given it is calibrated at each resolution by a short inviscid run:
the capillary restoring force is linear in gamma, so gamma = gamma0 (omega_Rayleigh /
omega_measured)^2 makes the peer's inviscid l = 2 frequency Rayleigh's, the peer's best case
(the calibration run's time is not counted).  The peer's step is its CFL step capped at
MAX_DT = 0.2 ms (its CFL rule alone takes ~1.5 ms steps at a/6, too coarse for a 10 ms
period).  Both codes run with ``--threads`` threads and
OpenMP's passive wait (the spinning default slows both alike on a loaded machine).  The load
average is printed with the table: absolute times need an idle machine, the ratio within one
run does not.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "data" / "scenes" / "mps_l2_oscillation.yaml"
A, RHO, SIGMA, NU, EPS = 1.0e-3, 1260.0, 63.4e-3, 20.0e-6, 0.05
# the peer's largest step (its CFL rule alone takes ~1.5 ms steps at a/6, 7 per l = 2 period):
# 50 steps per period, levdrop's coupling interval
MAX_DT = 2.0e-4
# H released from eps swings by ~3 eps; a run whose H swings by less than a fifth of that
# does not oscillate (its fitted period and decay are noise)
NO_OSCILLATION = 0.2

PEER_CHILD = r"""
import json, sys, time
import numpy as np
import pysplishsplash as sph

cfg = json.loads(sys.argv[1])
a, eps, l0, out = cfg["a"], cfg["eps"], cfg["spacing"], cfg["out"]
# the l = 2 surface, volume kept (levdrop.fluid.lattice.l2_radius_scale), as a closed mesh
scale = (1.0 + 0.6 * eps * eps + 2.0 * eps**3 / 35.0) ** (-1.0 / 3.0)
nt, nph = 96, 192
th = np.linspace(0.0, np.pi, nt + 1)
ph = np.linspace(0.0, 2 * np.pi, nph, endpoint=False)
radius = lambda t: a * scale * (1.0 + eps * 0.5 * (3.0 * np.cos(t) ** 2 - 1.0))
verts = [(0.0, 0.0, radius(0.0))]
for t in th[1:-1]:
    verts += [(radius(t) * np.sin(t) * np.cos(q), radius(t) * np.sin(t) * np.sin(q), radius(t) * np.cos(t))
              for q in ph]
verts.append((0.0, 0.0, -radius(np.pi)))
faces = [(0, 1 + j, 1 + (j + 1) % nph) for j in range(nph)]
for i in range(nt - 2):
    for j in range(nph):
        p0, p1 = 1 + i * nph + j, 1 + i * nph + (j + 1) % nph
        faces += [(p0, p0 + nph, p1 + nph), (p0, p1 + nph, p1)]
last, ring = len(verts) - 1, 1 + (nt - 2) * nph
faces += [(last, ring + (j + 1) % nph, ring + j) for j in range(nph)]
mesh = f"{out}/drop.ply"
with open(mesh, "w") as f:
    f.write(f"ply\nformat ascii 1.0\nelement vertex {len(verts)}\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\n"
            "end_header\n")
    f.writelines("%.9g %.9g %.9g\n" % v for v in verts)
    f.writelines("3 %d %d %d\n" % fc for fc in faces)
scene = {
    "Configuration": {"particleRadius": 0.5 * l0, "density0": cfg["rho"], "simulationMethod": 4,
                      "gravitation": [0.0, 0.0, 0.0], "stopAt": cfg["end_time"],
                      "cflMaxTimeStepSize": cfg["max_dt"],
                      "enablePartioExport": False, "enableVTKExport": False},
    "Materials": [{"id": "Fluid", "density0": cfg["rho"],
                   "viscosityMethod": 6 if cfg["nu"] > 0 else 0, "viscosity": cfg["nu"],
                   "surfaceTensionMethod": 2, "surfaceTension": cfg["gamma"]}],
    "FluidModels": [{"particleFile": mesh, "id": "Fluid"}],
}
with open(f"{out}/scene.json", "w") as f:
    json.dump(scene, f)
base = sph.Exec.SimulatorBase()
base.init(sceneFile=f"{out}/scene.json", useGui=False, outputDir=f"{out}/peer_out", initialPause=False)
base.initSimulation()
fluid = sph.Simulation.getCurrent().getFluidModel(0)
n = fluid.getNumActiveParticles0()
# the scene file's material coefficients do not reach the methods (read back: the defaults,
# gamma 0.05 and a viscosity of 0.01 m^2/s, which freezes the drop): set them on the objects
surface_tension = fluid.getSurfaceTensionBase()
surface_tension.setValueFloat(sph.SurfaceTension_Akinci2013.SURFACE_TENSION, cfg["gamma"])
applied = {"gamma": surface_tension.getValueFloat(sph.SurfaceTension_Akinci2013.SURFACE_TENSION)}
if cfg["nu"] > 0:
    viscosity = fluid.getViscosityBase()
    viscosity.setValueFloat(sph.Viscosity_Weiler2018.VISCOSITY_COEFFICIENT, cfg["nu"])
    applied["nu"] = viscosity.getValueFloat(sph.Viscosity_Weiler2018.VISCOSITY_COEFFICIENT)
tm = sph.TimeManager.getCurrent()
ts, hs, spent = [], [], [0.0]

def sample():
    c0 = time.perf_counter()
    x = np.asarray(fluid.getFieldBuffer("position"), dtype=np.float64)[:n]
    r = x - x.mean(axis=0)
    m = (r * r).mean(axis=0) + l0 * l0 / 12.0  # levdrop.fluid.diagnostics.aspect_ratio
    ts.append(float(tm.getTime()))
    hs.append(float(np.sqrt(0.5 * (m[0] + m[1]) / m[2])))
    spent[0] += time.perf_counter() - c0

sample()
base.setTimeStepCB(sample)
t0 = time.perf_counter()
base.runSimulation()
wall = time.perf_counter() - t0 - spent[0]
base.cleanup()
print(json.dumps({"n": int(n), "t": ts, "H": hs, "wall": wall, "steps": len(ts) - 1, "applied": applied}))
"""


def _env(threads: int) -> dict:
    return dict(
        os.environ, NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads), OMP_WAIT_POLICY="PASSIVE"
    )


SEMI = "numerics.mps.surface_tension_scheme=semi_implicit"
PROJECTED = "numerics.mps.projection_iterations=4"
# levdrop's rows: name -> its scene overrides
LEVDROP_ROWS = {
    "explicit": ["numerics.mps.surface_tension_scheme=explicit"],
    "semi_implicit": [SEMI],
    "projected": [SEMI, PROJECTED],
    "projected_0.4ms": [SEMI, PROJECTED, "numerics.mps.time_step=4e-4", "numerics.coupling_interval=4e-4"],
}


def run_levdrop(ratio: float, end_time: float, threads: int, sets: list[str]) -> dict:
    import pandas as pd

    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "levdrop.cli", "run", str(SCENE), "--out", out]
        for kv in [f"numerics.mps.particle_spacing={A / ratio!r}", f"numerics.end_time={end_time!r}", *sets]:
            cmd += ["--set", kv]
        subprocess.run(cmd, env=_env(threads), check=True, stderr=subprocess.DEVNULL)
        m = json.loads(Path(out, "metrics.json").read_text())
        # the run's own wall time (diagnostics and outputs included; not the interpreter's start
        # and numba's cache load): the counterpart of the peer's runSimulation time
        wall = m["wall_seconds"]
        ts = pd.read_csv(Path(out, "timeseries.csv"))
    ts = ts[ts["t"] > 0]
    return {
        "n": m["n_particles"],
        "t": ts["t"].tolist(),
        "H": ts["H"].tolist(),
        "wall": wall,
        "steps": m["steps"],
        "spacing": m["spacing"],
    }


def run_peer(
    python: str, preload: str | None, ratio: float, end_time: float, threads: int, gamma: float, nu: float
) -> dict:
    env = _env(threads)
    if preload:
        env["LD_PRELOAD"] = preload
    with tempfile.TemporaryDirectory() as out:
        cfg = {
            "a": A,
            "eps": EPS,
            "spacing": A / ratio,
            "rho": RHO,
            "nu": nu,
            "gamma": gamma,
            "end_time": end_time,
            "out": out,
            "max_dt": MAX_DT,
        }
        res = subprocess.run(
            [python, "-c", PEER_CHILD, json.dumps(cfg)], env=env, capture_output=True, text=True, cwd=out
        )
    if res.returncode != 0:
        raise RuntimeError(f"the peer run failed (exit {res.returncode}): {res.stderr.strip()[-400:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def fit(run: dict, a_eq: float) -> dict:
    """Fitted period and decay of H(t) against the exact viscous l = 2 mode at a_eq."""
    import numpy as np

    from levdrop.validation.measures import fit_damped_oscillation
    from levdrop.validation.viscous_mode import viscous_drop_mode

    exact = viscous_drop_mode(2, a_eq, RHO, SIGMA, NU)
    t, h = np.asarray(run["t"]), np.asarray(run["H"])
    try:
        f = fit_damped_oscillation(t, h, exact["period"], exact["decay_time"])
    except RuntimeError:
        return {"period_error": math.nan, "decay_error": math.nan, "swing": float(h.max() - h.min())}
    return {
        "period_error": f["period"] / exact["period"] - 1.0,
        "decay_error": f["decay_time"] / exact["decay_time"] - 1.0,
        "swing": float(h.max() - h.min()),
        "rms": f["rms_residual"],
    }


def calibrate_gamma(python, preload, ratio, threads, gamma0=1.0) -> tuple[float, dict]:
    """gamma making the peer's inviscid l = 2 frequency Rayleigh's sqrt(8 sigma / (rho a^3))
    (module docstring); gamma0 itself when that run does not oscillate (nothing to calibrate on)."""
    import numpy as np

    from levdrop.validation.measures import fit_damped_oscillation

    omega = math.sqrt(8.0 * SIGMA / (RHO * A**3))
    period = 2 * math.pi / omega
    run = run_peer(python, preload, ratio, 2.0 * period, threads, gamma0, 0.0)
    t, h = np.asarray(run["t"]), np.asarray(run["H"])
    info = {"gamma0": gamma0, "swing": float(h.max() - h.min()), "oscillates": False}
    if info["swing"] < NO_OSCILLATION * 3 * EPS:
        return gamma0, info
    try:
        f = fit_damped_oscillation(t, h, period, 1.0)
    except RuntimeError:
        return gamma0, info
    if not 0.1 * period < f["period"] < 2.0 * t[-1]:
        return gamma0, info
    info.update(oscillates=True, period_gamma0=f["period"])
    return gamma0 * (f["period"] / period) ** 2, info


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ratios", type=float, nargs="+", default=[6.0, 12.0], help="a / particle spacing")
    ap.add_argument("--end-time", type=float, default=0.03)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1, help="alternating rounds; the fastest of each counts")
    ap.add_argument("--levdrop-set", action="append", default=[], help="a scene override for levdrop's runs")
    ap.add_argument(
        "--levdrop-rows",
        nargs="+",
        default=list(LEVDROP_ROWS),
        choices=list(LEVDROP_ROWS),
        help="levdrop's configurations, one row each (LEVDROP_ROWS)",
    )
    ap.add_argument("--peer-python", default=str(ROOT / ".venv-peer" / "bin" / "python"))
    ap.add_argument("--ld-preload", default="/usr/lib/x86_64-linux-gnu/libGLdispatch.so.0")
    ap.add_argument(
        "--peer-gamma", type=float, default=None, help="Akinci's coefficient (default: calibrated)"
    )
    args = ap.parse_args()
    preload = args.ld_preload if args.ld_preload and os.path.exists(args.ld_preload) else None
    load0 = os.getloadavg()[0]
    calibration = {}
    for r in args.ratios:
        if args.peer_gamma:
            calibration[r] = (args.peer_gamma, {})
        else:
            calibration[r] = calibrate_gamma(args.peer_python, preload, r, args.threads)
    gammas = {r: g for r, (g, _) in calibration.items()}

    codes = [f"levdrop {row}" for row in args.levdrop_rows] + ["SPlisHSPlasH"]
    best: dict = {}
    for _ in range(args.repeats):
        for ratio in args.ratios:
            for code in codes:
                if code.startswith("levdrop"):
                    sets = [*LEVDROP_ROWS[code.split()[1]], *args.levdrop_set]
                    run = run_levdrop(ratio, args.end_time, args.threads, sets)
                else:
                    run = run_peer(
                        args.peer_python, preload, ratio, args.end_time, args.threads, gammas[ratio], NU
                    )
                key = (code, ratio)
                if key not in best or run["wall"] < best[key]["wall"]:
                    best[key] = run
    print(
        f"l = 2 drop, a = {A * 1e3:g} mm glycerol, eps = {EPS}, zero g, {args.end_time * 1e3:g} ms; "
        f"{args.threads} threads each, best of {args.repeats} alternating rounds; load average "
        f"{load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end ({os.cpu_count()} cpus)"
    )
    if args.levdrop_set:
        print(f"levdrop overrides: {' '.join(args.levdrop_set)}")
    print(
        f"{'code':>24} {'a/l0':>5} {'N':>6} {'steps':>6} {'wall (s)':>9} {'s / sim ms':>10} {'period':>8} "
        f"{'decay':>8} {'H swing':>8} {'/ peer':>11}"
    )
    for ratio in args.ratios:
        per_ms = {}
        peer_per_ms = best[("SPlisHSPlasH", ratio)]["wall"] / (args.end_time * 1e3)
        for code in codes:
            run = best[(code, ratio)]
            a_eq = (3 * run["n"] / (4 * math.pi)) ** (1 / 3) * A / ratio if code != "SPlisHSPlasH" else A
            f = fit(run, a_eq)
            per_ms[code] = run["wall"] / (args.end_time * 1e3)
            ratio_txt = f"{per_ms[code] / peer_per_ms:.2f}" if code != "SPlisHSPlasH" else ""
            note = "" if code != "SPlisHSPlasH" else f"  gamma {gammas[ratio]:.4g}"
            if f["swing"] < NO_OSCILLATION * 3 * EPS:
                note += "  (no l = 2 oscillation: the fit means nothing)"
            print(
                f"{code:>24} {ratio:>5g} {run['n']:>6} {run['steps']:>6} {run['wall']:>9.1f} "
                f"{per_ms[code]:>10.2f} "
                f"{100 * f['period_error']:>+7.2f}% {100 * f['decay_error']:>+7.1f}% {f['swing']:>8.4f} "
                f"{ratio_txt:>11}{note}"
            )
    for r, (g, info) in calibration.items():
        if not info:
            continue
        if info["oscillates"]:
            what = f"l = 2 period {info['period_gamma0'] * 1e3:.3g} ms -> gamma {g:.4g}"
        else:
            what = "no l = 2 oscillation to calibrate on: gamma kept"
        print(
            f"peer calibration a/{r:g}: inviscid run at gamma {info['gamma0']:g}, H swing "
            f"{info['swing']:.4f}: {what}"
        )
    print(
        "period, decay: fitted / exact viscous mode - 1 (a damped cosine fitted to H(t), t > 0); "
        "H swing: max - min of H (~3 eps = 0.15 released from rest)"
    )


if __name__ == "__main__":
    main()
