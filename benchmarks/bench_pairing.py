"""Why jobs side by side slow each other (issue 16): the pipeline's kinds of work, each as a
one-thread process, alone and paired with a second process, as a table of rates.

    python benchmarks/bench_pairing.py [--seconds 8] [--kinds mps fft lu scalar]

Kinds (each the inner loop of a pipeline rule, one thread: NUMBA_NUM_THREADS=1,
OPENBLAS_NUM_THREADS=1, as Snakemake runs a ``threads: 1`` job):

* ``mps``: the MPS step of the a/12 drop (N = 7 216; coupled, radius, accuracy and stability runs);
* ``fft``: a complex 3D FFT pair on the 3D k-Wave box's grid (216 x 216 x 48, the mirror-doubled
  108 x 108 x 24 box: crosscheck_kwave_box, whose NumPy backend is FFTs);
* ``lu``: an LU solve of a complex 1 500 x 1 500 system (the DPSM solves: walls, drop, equilibria);
* ``scalar``: a compiled loop of sines on a few kB (pure arithmetic, no memory traffic).

Each process repeats its unit for ``--seconds`` and reports units per second; a pair is
started together, so that the two overlap for (nearly) the whole window.  The table gives each
kind's rate paired with each other kind as a fraction of its rate alone (1.00: no slowdown).
Alone rates are measured before and after the pairs (their spread is the machine's noise).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

CHILD = r"""
import json, sys, time
import numpy as np
kind, seconds = sys.argv[1], float(sys.argv[2])
if kind == "mps":
    from levdrop.fluid.lattice import initial_particles
    from levdrop.fluid.parameters import MPSParameters, stability_limits
    from levdrop.fluid.step import MPSDrop
    a = 1.0e-3
    p = MPSParameters(
        density=1260.0, surface_tension=63.4e-3, kinematic_viscosity=20e-6, particle_spacing=a / 12
    )
    x, u = initial_particles((0, 0, 0), a, a / 12, lattice="ring_shells", deformation_l2=0.05)
    drop = MPSDrop(p, x, u)
    dt = 0.5 * min(stability_limits(p, 0.0).values())
    for _ in range(3):
        drop.step(dt)
    unit = lambda: drop.step(dt)
elif kind == "fft":
    rng = np.random.default_rng(0)
    field = rng.standard_normal((216, 216, 48))
    unit = lambda: np.real(np.fft.ifftn(np.fft.fftn(field)))
elif kind == "lu":
    import scipy.linalg as sl
    rng = np.random.default_rng(0)
    m = rng.standard_normal((1500, 1500)) + 1j * rng.standard_normal((1500, 1500)) + 40 * np.eye(1500)
    b = rng.standard_normal(1500) + 0j
    unit = lambda: sl.lu_solve(sl.lu_factor(m), b)
elif kind == "scalar":
    from numba import njit
    @njit(cache=False)
    def loop(x):
        s = 0.0
        for i in range(x.shape[0]):
            for j in range(200):
                s += np.sin(x[i] + j)
        return s
    xs = np.random.default_rng(0).random(2000)
    loop(xs)
    unit = lambda: loop(xs)
else:
    raise SystemExit(f"unknown kind {kind}")
unit()
print("ready", flush=True)
sys.stdin.readline()  # the parent's go: both processes start their window together
n, t0 = 0, time.perf_counter()
while time.perf_counter() - t0 < seconds:
    unit()
    n += 1
print(json.dumps({"kind": kind, "rate": n / (time.perf_counter() - t0)}), flush=True)
"""


def run_together(kinds: list[str], seconds: float) -> list[float]:
    """Start one process per kind, let all warm up, start their windows together; their rates."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", CHILD, k, str(seconds)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )
        for k in kinds
    ]
    for p in procs:
        line = p.stdout.readline()
        if line.strip() != "ready":
            raise RuntimeError(f"a {kinds} process did not start: {line!r}")
    for p in procs:
        p.stdin.write("go\n")
        p.stdin.flush()
    rates = []
    for p in procs:
        out, _ = p.communicate(timeout=600)
        rates.append(json.loads(out.strip().splitlines()[-1])["rate"])
    return rates


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=8.0, help="each process's measuring window")
    ap.add_argument("--kinds", nargs="+", default=["mps", "fft", "lu", "scalar"])
    args = ap.parse_args()
    load0 = os.getloadavg()[0]
    alone = {k: [run_together([k], args.seconds)[0]] for k in args.kinds}
    paired: dict[tuple[str, str], float] = {}
    for i, a in enumerate(args.kinds):
        for b in args.kinds[i:]:
            ra, rb = run_together([a, b], args.seconds)
            paired[(a, b)] = ra
            paired[(b, a)] = rb if a != b else min(ra, rb)
    for k in args.kinds:
        alone[k].append(run_together([k], args.seconds)[0])
    print(
        f"one-thread processes, {args.seconds:g} s windows; load average {load0:.1f} at the start, "
        f"{os.getloadavg()[0]:.1f} at the end ({os.cpu_count()} cpus)"
    )
    print(
        f"{'kind':>7} {'alone (units/s)':>16} {'spread':>7}  "
        + " ".join(f"{'+ ' + b:>9}" for b in args.kinds)
    )
    for a in args.kinds:
        ref = max(alone[a])
        spread = (max(alone[a]) - min(alone[a])) / ref
        cells = " ".join(f"{paired[(a, b)] / ref:>9.2f}" for b in args.kinds)
        print(f"{a:>7} {ref:>16.3g} {spread:>6.0%}  {cells}")
    print("(each cell: the row kind's rate beside the column kind, over its best rate alone)")


if __name__ == "__main__":
    main()
