"""The largest stable MPS step against the particle spacing, explicit and semi-implicit surface
tension (issue 16, goal 3; fluid/capillary.py).  Prints a table.

    python benchmarks/bench_stability_limit.py [--ratios 6 8 12] [--end-time 0.01]
        [--factors 0.5 0.75 1 1.3 1.7 2.2 3 4 6 9] [--schemes explicit semi_implicit]
        [--projection-iterations K]

The drop of the l = 2 check (a = 1 mm glycerol, eps = 0.05, viscosity and surface tension,
zero g), stepped directly (``MPSDrop.step``, no scene refusal of a step above the limits)
with a fixed dt = factor x the capillary limit sqrt(rho l0^3 / (2 pi sigma)) for
``--end-time``; a run is unstable when the largest particle speed relative to the drop
exceeds 1 m/s (40x the l = 2 mode's), the step raises (non-finite values, a pressure solve
that does not converge) or the drop leaves the window of H in [0.5, 2].  For each scheme and
spacing the table gives the largest stable factor of those tried and the first unstable one
(factors are tried in increasing order and a scheme stops at its first failure).  At a/12
the explicit viscous limit 0.2 l0^2 / nu is 1.62x the capillary one: an explicit step fails
there too (the semi-implicit scheme takes its viscous term in a Runge-Kutta-Legendre
super-step, ``fluid.capillary``).  ``--projection-iterations`` sets
numerics.mps.projection_iterations for every run (the exact projection, ``fluid.projection``).
"""

from __future__ import annotations

import argparse
import math
import os
import time


def stable(ratio: float, scheme: str, dt: float, end_time: float, projection: int = 0) -> tuple[bool, str]:
    from levdrop.fluid.diagnostics import drop_diagnostics
    from levdrop.fluid.lattice import initial_particles
    from levdrop.fluid.step import MPSDrop, MPSParameters

    a = 1.0e-3
    p = MPSParameters(
        density=1260.0,
        surface_tension=63.4e-3,
        kinematic_viscosity=20e-6,
        particle_spacing=a / ratio,
        surface_tension_scheme=scheme,
        projection_iterations=projection,
    )
    x, u = initial_particles((0, 0, 0), a, a / ratio, lattice="ring_shells", deformation_l2=0.05)
    drop = MPSDrop(p, x, u)
    try:
        for _ in range(int(math.ceil(end_time / dt - 1e-9))):
            drop.step(dt)
            dg = drop_diagnostics(drop.x, drop.u, p.mass, a / ratio, volume=1.0)
            if dg["max_speed_rel"] > 1.0 or not 0.5 < dg["H"] < 2.0:
                return False, f"blew up at {drop.t * 1e3:.2f} ms"
    except (FloatingPointError, ValueError, ArithmeticError) as err:
        return False, f"{type(err).__name__} at {drop.t * 1e3:.2f} ms"
    return True, "ok"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ratios", type=float, nargs="+", default=[6.0, 8.0, 12.0])
    ap.add_argument("--end-time", type=float, default=0.01)
    ap.add_argument("--factors", type=float, nargs="+", default=[0.5, 0.75, 1, 1.3, 1.7, 2.2, 3, 4, 6, 9])
    ap.add_argument("--schemes", nargs="+", default=["explicit", "semi_implicit"])
    ap.add_argument("--projection-iterations", type=int, default=0, help="numerics.mps.projection_iterations")
    args = ap.parse_args()
    load0 = os.getloadavg()[0]
    rows = []
    for ratio in args.ratios:
        l0 = 1.0e-3 / ratio
        cap = math.sqrt(1260.0 * l0**3 / (2 * math.pi * 63.4e-3))
        visc = 0.2 * l0**2 / 20e-6
        for scheme in args.schemes:
            last_ok, first_bad, why = None, None, ""
            t0 = time.process_time()
            for f in sorted(args.factors):
                ok, why_f = stable(ratio, scheme, f * cap, args.end_time, args.projection_iterations)
                if ok:
                    last_ok = f
                else:
                    first_bad, why = f, why_f
                    break
            rows.append((ratio, scheme, cap, visc, last_ok, first_bad, why, time.process_time() - t0))
    print(
        f"largest stable step, l = 2 drop, {args.end_time * 1e3:g} ms per try; load average {load0:.1f} "
        f"at the start, {os.getloadavg()[0]:.1f} at the end; projection iterations "
        f"{args.projection_iterations}"
    )
    print(
        f"{'a/l0':>5} {'scheme':>13} {'cap. limit':>10} {'visc. limit':>11} {'stable at':>16} "
        f"{'unstable at':>16} {'cpu (s)':>8}  how it failed"
    )
    for ratio, scheme, cap, visc, ok, bad, why, cpu in rows:
        ok_txt = f"{ok:g}x = {ok * cap * 1e6:.0f} us" if ok else "none tried"
        bad_txt = f"{bad:g}x = {bad * cap * 1e6:.0f} us" if bad else "none tried"
        print(
            f"{ratio:>5g} {scheme:>13} {cap * 1e6:>7.1f} us {visc * 1e6:>8.1f} us {ok_txt:>16} {bad_txt:>16} "
            f"{cpu:>8.1f}  {why}"
        )


if __name__ == "__main__":
    main()
