"""MPS step speed: particle-steps per second of the full step (neighbours, surface and
curvature, explicit forces, pressure Poisson solve, correction) at N ~ 1 000, 7 000 and
30 000, with the share of each stage, and the growth of the cost per step from the
middle size to the largest against N log N.  A static-drop state slightly deformed
(eps = 0.05) so the pressure solve has real work.  Prints a table.

    python benchmarks/bench_mps.py [--steps 20] [--repeats 3] [--warmup 25] [--threads N]
        [--threading-layer omp|workqueue] [--lattice ring_shells] [--sizes 6 12 19]
        [--reference]

``--reference`` runs the step with a fresh neighbour search every step and the
Jacobi-preconditioned PPE (the algorithms before the Verlet list and the two-level
preconditioner: the parameters neighbour_skin = None, ppe_preconditioner = "jacobi",
the scene keys numerics.mps.neighbour_skin / ppe_preconditioner) for a ratio within
one run.  The cost of a step is the minimum over ``--repeats`` blocks of ``--steps``
steps (robust against other jobs on the machine); the columns "fresh" and "pc" count
fresh neighbour searches and coarse-space builds of the PPE preconditioner during the
timed steps.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from dataclasses import replace


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument(
        "--repeats", type=int, default=3, help="timed blocks of --steps steps; the fastest counts"
    )
    ap.add_argument("--threads", type=int, default=None, help="NUMBA_NUM_THREADS (default: numba's)")
    ap.add_argument(
        "--threading-layer",
        default=None,
        choices=("omp", "workqueue", "tbb"),
        help="NUMBA_THREADING_LAYER (default: numba's choice, omp here)",
    )
    ap.add_argument(
        "--lattice",
        default="ring_shells",
        choices=("cubic", "spherical_shells", "ring_shells"),
        help="initial lattice (default: the scenes' default)",
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=[6, 12, 19], help="a/l0 values")
    ap.add_argument("--warmup", type=int, default=25, help="steps before the timed blocks")
    ap.add_argument("--reference", action="store_true", help="fresh neighbour search + Jacobi PPE")
    args = ap.parse_args()
    if args.threads:
        os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    if args.threading_layer:
        os.environ["NUMBA_THREADING_LAYER"] = args.threading_layer
    import numba

    from levdrop.fluid.lattice import initial_particles
    from levdrop.fluid.neighbours import NeighbourSearch
    from levdrop.fluid.parameters import MPSParameters, stability_limits
    from levdrop.fluid.step import MPSDrop
    from levdrop.timing import StageTimer

    a = 1.0e-3
    mode = "reference (fresh search, Jacobi)" if args.reference else "default"
    print(
        f"numba threads: {numba.get_num_threads()}   load average: {os.getloadavg()[0]:.1f}   "
        f"lattice: {args.lattice}   step: {mode}"
    )
    print(
        f"{'a/l0':>5} {'N':>7} {'dt (s)':>9} {'ms/step':>8} {'p-steps/s':>10} {'CG it':>6} "
        f"{'neigh':>6} {'surface':>7} {'explicit':>8} {'ppe':>6} {'correct':>7} {'fresh':>6} {'pc':>3}"
    )
    rows = []
    for n_over in args.sizes:
        l0 = a / n_over
        p = MPSParameters(
            density=1260.0, surface_tension=63.4e-3, kinematic_viscosity=20e-6, particle_spacing=l0
        )
        if args.reference:
            p = replace(p, neighbour_skin=None, ppe_preconditioner="jacobi")
        x, u = initial_particles((0, 0, 0), a, l0, lattice=args.lattice, deformation_l2=0.05)
        drop = MPSDrop(p, x, u)
        dt = 0.5 * min(stability_limits(p, 0.0).values())
        # compile, and let the start-up transient pass: the PPE's warm start needs ~20 steps to
        # reach its steady iteration count (33 -> 13 at a/12), and blocks timed before that
        # would be compared at different CG iteration counts
        for _ in range(args.warmup):
            drop.step(dt)
        best = None
        search, pc = drop.neighbour_search, drop.preconditioner
        verlet = isinstance(search, NeighbourSearch)  # not with neighbour_skin None
        for _ in range(args.repeats):
            fresh0 = search.fresh_searches if verlet else 0
            builds0 = pc.builds
            drop.timer = StageTimer()  # this block's stage times
            its = 0
            t0 = time.perf_counter()
            for _ in range(args.steps):
                info = drop.step(dt)
                its += info.cg_iterations
            wall = time.perf_counter() - t0
            fresh = search.fresh_searches - fresh0 if verlet else args.steps  # else: one per step
            builds = pc.builds - builds0
            if best is None or wall < best[0]:
                best = (wall, dict(drop.timer.seconds), its, fresh, builds)
        wall, stages, its, fresh, builds = best
        tot = sum(stages.values())
        share = {k: 100 * v / tot for k, v in stages.items()}  # "surface" column: detection + curvature
        ms = 1e3 * wall / args.steps
        rows.append((drop.n, ms))
        surface = share["surface"] + share.get("curvature", 0.0)
        print(
            f"{n_over:>5} {drop.n:>7} {dt:>9.2e} {ms:>8.1f} {drop.n * args.steps / wall:>10.3g} "
            f"{its / args.steps:>6.1f} {share['neighbours']:>5.0f}% {surface:>6.0f}% "
            f"{share['explicit']:>7.0f}% {share['ppe']:>5.0f}% {share['correction']:>6.0f}% "
            f"{fresh:>6d} {builds:>3d}"
        )
    print(f"threading layer: {numba.threading_layer()}   load average at the end: {os.getloadavg()[0]:.1f}")
    if len(rows) >= 2:
        (n1, c1), (n2, c2) = rows[-2], rows[-1]
        nlogn = n2 * math.log(n2) / (n1 * math.log(n1))
        expo = math.log(c2 / c1) / math.log(n2 / n1)
        print(
            f"cost per step N = {n1} -> {n2}: x{c2 / c1:.2f} (N log N: x{nlogn:.2f}, N: x{n2 / n1:.2f}); "
            f"growth exponent d ln(cost)/d ln(N) = {expo:.2f}"
        )


if __name__ == "__main__":
    main()
