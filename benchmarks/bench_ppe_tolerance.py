"""What the pressure solve's tolerance costs and changes (issue 16, goal 4; the default
numerics.mps.solver_rtol, ``fluid.parameters.MPSParameters.solver_rtol``).  Prints a table.

    python benchmarks/bench_ppe_tolerance.py [--ratio 12] [--warmup 60] [--rtols 1e-8 1e-7 1e-6 1e-5]

The l = 2 drop of the accuracy check (a = 1 mm glycerol, eps = 0.05, zero g) is stepped
``--warmup`` steps at half the smallest stability limit, so that the PPE's warm start has
reached its steady iteration count; from that one state (deep copies) one step is taken with
each tolerance and once to 1e-13, the reference.  Columns: CG iterations of the step, the
largest and rms pressure difference from the reference (Pa), the largest velocity difference
over the largest speed, and the pressure difference over the l = 2 mode's pressure swing
sigma/a (l - 1)(l + 2) eps.  A tolerance whose row shows 0 iterations stops at the
extrapolated guess itself: it no longer solves.  Deterministic: no timing here (CG's cost is
its iterations; ``bench_mps.py`` times the step).
"""

from __future__ import annotations

import argparse
import copy
from dataclasses import replace

import numpy as np

A, RHO, SIGMA, NU, EPS = 1.0e-3, 1260.0, 63.4e-3, 20.0e-6, 0.05


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ratio", type=float, default=12.0, help="a / l0")
    ap.add_argument("--warmup", type=int, default=60, help="steps before the compared step")
    ap.add_argument("--rtols", type=float, nargs="+", default=[1e-8, 1e-7, 1e-6, 1e-5])
    args = ap.parse_args()

    from levdrop.fluid.lattice import initial_particles
    from levdrop.fluid.parameters import MPSParameters, stability_limits
    from levdrop.fluid.step import MPSDrop

    l0 = A / args.ratio
    p = MPSParameters(density=RHO, surface_tension=SIGMA, kinematic_viscosity=NU, particle_spacing=l0)
    x, u = initial_particles((0, 0, 0), A, l0, lattice="ring_shells", deformation_l2=EPS)
    drop = MPSDrop(p, x, u)
    dt = 0.5 * min(stability_limits(p, 0.0).values())
    for _ in range(args.warmup):
        drop.step(dt)

    def one_step(rtol: float) -> tuple[MPSDrop, int]:
        d = copy.deepcopy(drop)
        d.p = replace(d.p, solver_rtol=rtol)
        return d, d.step(dt).cg_iterations

    ref, _ = one_step(1e-13)
    speed = float(np.abs(ref.u).max())
    swing = SIGMA / A * (2 - 1) * (2 + 2) * EPS
    print(
        f"a/l0 {args.ratio:g}, N = {drop.n}, dt = {dt:.3g} s, after {args.warmup} steps; "
        f"reference rtol 1e-13; default rtol {p.solver_rtol:g}"
    )
    print(
        f"{'rtol':>7} {'CG it':>6} {'max|dP| Pa':>11} {'rms|dP| Pa':>11} {'max|du|/|u|':>12} {'dP/swing':>9}"
    )
    for rtol in args.rtols:
        d, its = one_step(rtol)
        dp = np.abs(d.pressure - ref.pressure)
        du = float(np.abs(d.u - ref.u).max()) / speed
        print(
            f"{rtol:>7.0e} {its:>6d} {dp.max():>11.2e} {np.sqrt((dp**2).mean()):>11.2e} "
            f"{du:>12.2e} {dp.max() / swing:>9.1e}"
        )


if __name__ == "__main__":
    main()
