"""No cliff under load (issue 16, goal 5): MPS step throughput with 1 and 2 numba threads, on
its own and with CPU-bound processes competing, for OpenMP's default (spinning) wait and the
passive wait levdrop sets (``levdrop/__init__.py``).  Prints a table; with ``--run-end`` a second
one of whole runs (``fluid.run.run_scene``) on one thread, two, and the thread count the run
chooses from its measured speed (``threads.AdaptiveThreads``).

    python benchmarks/bench_threads.py [--ratio 12] [--steps 15] [--competitors 2] [--repeats 2]
        [--spin-counts N ...] [--run-end 0.012]

Every configuration runs in a fresh process (libgomp reads OMP_WAIT_POLICY once, when it is
loaded), one after the other and alternating over ``--repeats`` rounds, so that the other
jobs of a shared machine load every column alike; the best round counts.  The competitors are
``--competitors`` busy-loop processes started for the loaded columns and ended (by their pid)
after each measurement.  Columns: particle-steps per second of the a/ratio drop (the step of
``bench_mps.py``), and the process CPU time per step (a spinning wait shows as CPU time well
above the one-thread value).  "default" is libgomp's unset policy (spin ~300 000 iterations
at every barrier, then sleep), reproduced by an empty OMP_WAIT_POLICY (libgomp then warns on
stderr, suppressed here); ``--spin-counts`` adds libgomp's spinning wait cut to N iterations
(GOMP_SPINCOUNT, policy "spin:N"), the middle ground between the two.  The load average is
printed with the table: absolute numbers need an idle machine, the ratios within one round do
not.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

CHILD = r"""
import json, os, sys, time
from levdrop.fluid.lattice import initial_particles
from levdrop.fluid.parameters import MPSParameters, stability_limits
from levdrop.fluid.step import MPSDrop
ratio, steps = float(sys.argv[1]), int(sys.argv[2])
a = 1.0e-3
p = MPSParameters(density=1260.0, surface_tension=63.4e-3, kinematic_viscosity=20e-6,
                  particle_spacing=a / ratio)
x, u = initial_particles((0, 0, 0), a, a / ratio, lattice="ring_shells", deformation_l2=0.05)
drop = MPSDrop(p, x, u)
dt = 0.5 * min(stability_limits(p, 0.0).values())
for _ in range(3):
    drop.step(dt)
t0, c0 = time.perf_counter(), time.process_time()
for _ in range(steps):
    drop.step(dt)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({"n": drop.n, "wall": wall, "cpu": cpu}))
"""

# a whole `levdrop run` (the l = 2 drop at a/RATIO for END s, no snapshot but the last), with its
# thread choice (``threads.AdaptiveThreads``) or a fixed count in its place
RUN_CHILD = r"""
import json, sys, tempfile
import levdrop.fluid.run as run
from levdrop.scene import load_scene
from levdrop.threads import AdaptiveThreads
mode, ratio, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
made = []
def tuner(most):  # the run's own choice, or a fixed count (NUMBA_NUM_THREADS, no probe)
    made.append(AdaptiveThreads(most) if mode == "adaptive" else AdaptiveThreads(most, probe_every=None))
    return made[-1]
run.AdaptiveThreads = tuner
scene = load_scene("data/scenes/mps_static_drop.yaml", {
    "numerics.mps.particle_spacing": 1.0e-3 / ratio, "numerics.end_time": end,
    "numerics.snapshot_interval": end, "drop.initial.deformation_l2": 0.05})
with tempfile.TemporaryDirectory() as out:
    run.run_scene(scene, out + "/run", progress=False)
    m = json.load(open(out + "/run/metrics.json"))
print(json.dumps({"n": m["n_particles"], "psteps": m["particle_steps_per_second"],
                  "switches": made[0].switches, "final": made[0].current}))
"""

BUSY = "while True: pass"


def policy_env(policy: str) -> dict:
    """The environment of a wait policy: "" (libgomp's default), "PASSIVE", or "spin:N" (libgomp
    spinning N iterations at a barrier before it sleeps: GOMP_SPINCOUNT=N, OMP_WAIT_POLICY unset)."""
    if policy.startswith("spin:"):
        return {"OMP_WAIT_POLICY": "", "GOMP_SPINCOUNT": policy.split(":", 1)[1]}
    return {"OMP_WAIT_POLICY": policy}


def measure(ratio: float, steps: int, threads: int, policy: str, competitors: int) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), **policy_env(policy))
    busy = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(competitors)]
    try:
        time.sleep(0.5 if busy else 0.0)
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(ratio), str(steps)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
    finally:
        for proc in busy:
            proc.kill()
            proc.wait()
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["psteps"] = res["n"] * steps / res["wall"]
    return res


def measure_run(ratio: float, end: float, mode: str, competitors: int) -> dict:
    """A whole run (RUN_CHILD) with the passive wait: on one thread ("1"), two ("2") or the
    run's choice between them ("adaptive")."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1" if mode == "1" else "2", OMP_WAIT_POLICY="PASSIVE")
    busy = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(competitors)]
    try:
        time.sleep(0.5 if busy else 0.0)
        out = subprocess.run(
            [sys.executable, "-c", RUN_CHILD, mode, str(ratio), str(end)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
            cwd=os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir),
        )
    finally:
        for proc in busy:
            proc.kill()
            proc.wait()
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ratio", type=float, default=12.0, help="a / particle spacing (12: N = 7 216)")
    ap.add_argument("--steps", type=int, default=15)
    ap.add_argument("--competitors", type=int, default=2, help="busy-loop processes in the loaded columns")
    ap.add_argument("--repeats", type=int, default=2, help="alternating rounds; the best counts")
    ap.add_argument(
        "--spin-counts",
        type=int,
        nargs="*",
        default=[],
        help="also libgomp's spinning wait with these GOMP_SPINCOUNT values (policy spin:N)",
    )
    ap.add_argument(
        "--run-end",
        type=float,
        default=0.0,
        help="also whole runs of END s (e.g. 0.012) on 1, 2 and the adaptive count (threads.AdaptiveThreads)",
    )
    args = ap.parse_args()
    policies = ["", "PASSIVE"] + [f"spin:{n}" for n in args.spin_counts]
    configs = [
        (policy, threads, comp) for policy in policies for comp in (0, args.competitors) for threads in (1, 2)
    ]
    best: dict = {}
    load0 = os.getloadavg()[0]
    for _ in range(args.repeats):
        for cfg in configs:
            r = measure(args.ratio, args.steps, cfg[1], cfg[0], cfg[2])
            if cfg not in best or r["psteps"] > best[cfg]["psteps"]:
                best[cfg] = r
    n = next(iter(best.values()))["n"]
    print(
        f"MPS step, N = {n} (a/{args.ratio:g}), {args.steps} steps, best of {args.repeats} rounds; "
        f"load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end ({os.cpu_count()} cpus)"
    )
    print(
        f"{'wait policy':>12} {'competitors':>11} {'threads':>7} {'p-steps/s':>10} {'cpu ms/step':>11} "
        f"{'2 thr / 1 thr':>13} {'/ own idle 2 thr':>16}"
    )
    for policy in policies:
        idle2 = best[(policy, 2, 0)]["psteps"]
        for comp in (0, args.competitors):
            one = best[(policy, 1, comp)]["psteps"]
            for threads in (1, 2):
                r = best[(policy, threads, comp)]
                ratio2 = f"{r['psteps'] / one:.2f}" if threads == 2 else ""
                print(
                    f"{policy or 'default':>12} {comp:>11} {threads:>7} {r['psteps']:>10.3g} "
                    f"{1e3 * r['cpu'] / args.steps:>11.1f} {ratio2:>13} {r['psteps'] / idle2:>16.2f}"
                )
    if args.run_end > 0:
        runs: dict = {}
        for _ in range(args.repeats):
            for comp in (0, args.competitors):
                for mode in ("1", "2", "adaptive"):
                    r = measure_run(args.ratio, args.run_end, mode, comp)
                    if (mode, comp) not in runs or r["psteps"] > runs[(mode, comp)]["psteps"]:
                        runs[(mode, comp)] = r
        print(
            f"\nwhole runs (levdrop run, {args.run_end * 1e3:g} ms, passive wait, best of {args.repeats}); "
            f"load average {os.getloadavg()[0]:.1f} at the end"
        )
        head = ("threads", "competitors", "p-steps/s", "/ 1 thr", "/ idle 2 thr", "switches")
        print(" ".join(f"{h:>{w}}" for h, w in zip(head, (9, 11, 10, 8, 12, 8))))
        idle2 = runs[("2", 0)]["psteps"]
        for comp in (0, args.competitors):
            one = runs[("1", comp)]["psteps"]
            for mode in ("1", "2", "adaptive"):
                r = runs[(mode, comp)]
                print(
                    f"{mode:>9} {comp:>11} {r['psteps']:>10.3g} {r['psteps'] / one:>8.2f} "
                    f"{r['psteps'] / idle2:>12.2f} {r['switches']:>8}"
                )


if __name__ == "__main__":
    main()
