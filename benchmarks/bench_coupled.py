"""Cost of one coupling interval of the coupled DPSM-MPS run (issue 5), broken into the
DPSM re-solve (collocation subset + drop Schur solve of f1 and f2; the walls are
factorised once per run and listed apart), the stresses (P_rad and tau_R evaluated at
every surface particle) and the MPS sub-steps.  Prints a table.

    python benchmarks/bench_coupled.py [--intervals 10] [--ratios 6,12] [--threads N]
        [--schemes explicit semi_implicit] [--set KEY=VALUE ...]

Each row runs the article's a = 1.0 mm scene (data/scenes/article_a1p0.yaml) for
``--intervals`` coupling intervals of 0.2 ms at MPS spacing a/ratio, in a fresh output
directory, after a one-interval warm-up run (numba compilation, wall factorisation: the
walls column is then the cached solvers' ~0 s), and reads the split that ``coupling.run_coupled``
records in metrics.json.  "builds": the expansion builds of the row's run (once per drive and
ball; the warm-up's ball is kept by the cached solvers when the drop stays inside it), a fixed
cost reported apart from the per-interval re-solve.
``--schemes``: the surface-tension schemes (numerics.mps.surface_tension_scheme) to run,
alternating at each ratio; the last column extrapolates the article's 50 ms run from the
measured intervals (250 intervals; the walls' factorisation once).  ``--set``: further scene
overrides for every row.
Wall-clock on whatever else the machine runs: the load average is printed with the table.
"""

from __future__ import annotations

import argparse
import os
import tempfile


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--intervals", type=int, default=10)
    ap.add_argument("--ratios", default="6,12", help="a / particle spacing, comma separated")
    ap.add_argument("--threads", type=int, default=None, help="NUMBA_NUM_THREADS (default: numba's)")
    ap.add_argument("--schemes", nargs="+", default=["explicit"], help="surface_tension_scheme values")
    ap.add_argument("--set", action="append", default=[], help="a scene override KEY=VALUE (YAML value)")
    args = ap.parse_args()
    if args.threads:
        os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    import numba
    import yaml

    from levdrop.coupling import run_coupled
    from levdrop.scene import load_scene

    path = os.path.join(os.path.dirname(__file__), "..", "data", "scenes", "article_a1p0.yaml")
    print(f"numba threads: {numba.get_num_threads()}   load average: {os.getloadavg()[0]:.1f}")
    extra = {k: yaml.safe_load(v) for k, v in (kv.split("=", 1) for kv in args.set)}
    print(
        f"{'a/l0':>5} {'scheme':>13} {'N':>6} {'Ns':>5} {'sub':>4} {'walls (s)':>9} {'builds (s)':>10} "
        f"{'dpsm (s)':>9} "
        f"{'stress (s)':>10} {'mps (s)':>8} {'total (s)':>9} {'dpsm %':>7} {'mps %':>6} {'50 ms (s)':>9}"
    )
    # compile the numba kernels and factorise the walls once, outside the table
    warm = load_scene(
        path,
        {
            "numerics.mps.particle_spacing": load_scene(path).drop.radius / 6,
            "numerics.end_time": load_scene(path).numerics.coupling_interval,
        },
    )
    with tempfile.TemporaryDirectory() as out:
        run_coupled(warm, out, progress=False)
    for ratio in (float(r) for r in args.ratios.split(",")):
        for scheme in args.schemes:
            base = load_scene(path)
            a = base.drop.radius
            interval = base.numerics.coupling_interval
            scene = load_scene(
                path,
                {
                    "numerics.mps.particle_spacing": a / ratio,
                    "numerics.end_time": args.intervals * interval,
                    "numerics.snapshot_interval": args.intervals * interval,
                    "numerics.mps.surface_tension_scheme": scheme,
                    **extra,
                },
            )
            with tempfile.TemporaryDirectory() as out:
                m = run_coupled(scene, out, progress=False)
            c = m["coupling"]
            per = c["per_interval_seconds"]
            tot = sum(per.values())
            ns = m["acoustic_history"][-1]["n_surface"]
            # the 50 ms run: the fixed costs once (walls, the expansion builds measured here: a
            # drop that leaves its ball in 50 ms costs one more build each), the rest per interval
            full = c["wall_factorisation_seconds"] + c["expansion_build_seconds"] + 0.05 / interval * tot
            print(
                f"{ratio:>5g} {scheme:>13} {m['n_particles']:>6} {ns:>5} {m['time_step']['substeps']:>4} "
                f"{c['wall_factorisation_seconds']:>9.2f} {c['expansion_build_seconds']:>10.2f} "
                f"{per['dpsm_resolve']:>9.3f} "
                f"{per['stresses']:>10.3f} "
                f"{per['mps_substeps']:>8.3f} {tot:>9.3f} {100 * per['dpsm_resolve'] / tot:>6.0f}% "
                f"{100 * per['mps_substeps'] / tot:>5.0f}% {full:>9.0f}",
                flush=True,
            )
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
