"""The long coupled spin-up (issue 14; ``validation.spin_up``): its table, summary and figure,
and the command that runs it (a study run on purpose: ~30 min of one core for 6.5 s).

    python -m levdrop.pipeline.spin_up --end 6.5 --out DIR    # the run, then its outputs
    python -m levdrop.pipeline.spin_up --analyse DIR          # the outputs of a run (finished or stopped)
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from .. import io
from ..figures.rotating import spin_up_figure
from ..validation.spin_up import analyse, run_long


def outputs(run_dir) -> dict:
    """spin_up.csv, spin_up.json and spin_up.png beside a run's series; a run still going or
    stopped (timeseries.partial.csv only) is analysed up to its last row."""
    run_dir = Path(run_dir)
    series = run_dir / "timeseries.csv"
    if not series.exists():
        series = run_dir / "timeseries.partial.csv"
    summary, table = analyse(pd.read_csv(series))
    io.write_csv(run_dir / "spin_up.csv", table)
    io.write_json(run_dir / "spin_up.json", summary)
    io.save_figure(spin_up_figure(table, summary), run_dir / "spin_up.png")
    return summary


def main(argv=None) -> None:  # pragma: no cover - a study run on purpose
    ap = argparse.ArgumentParser(
        prog="python -m levdrop.pipeline.spin_up", description=__doc__.split("\n")[0]
    )
    ap.add_argument("--end", type=float, default=6.5, help="end time [s] (6.5 s: ~30 min on one core)")
    ap.add_argument("--out", help="run directory (the run, then its outputs)")
    ap.add_argument("--analyse", metavar="DIR", help="the outputs of an existing run directory only")
    args = ap.parse_args(argv)
    if args.analyse:
        run_dir = Path(args.analyse)
    elif args.out:
        run_dir = Path(args.out)
        run_long(args.end, run_dir)
    else:
        ap.error("give --out DIR (run, then outputs) or --analyse DIR")
    s = outputs(run_dir)
    print(
        f"alpha fitted {s['alpha_fit']:.3f} rev/s^2 (first {s['alpha_span']:g} s: {s['alpha_early']:.3f}); "
        f"terminal {s['omega_terminal']:.2f} rev/s, Sigma_inf {s['bond_terminal']:.4f} "
        f"(bifurcation {s['bifurcation_bond']:.4f}; time to it {s['time_to_bifurcation']:.3g} s), "
        f"tau {s['tau_sphere']:.3f} s\n"
        f"at t = {s['t_end']:.3f} s: spin {s['omega_end']:.3f} rev/s against the model's "
        f"{s['omega_model_end']:.3f} ({100 * s['omega_error_end']:+.2f} %; max after 0.5 s "
        f"{100 * s['omega_error_max']:.2f} %), Sigma {s['bond_end']:.4f}, H {s['H_end']:.4f} against "
        f"{s['H_branch_end']:.4f} (H_rest {s['H_rest']:.4f} + branch: the spin's "
        f"+{s['H_spin_change_end']:.4f}; "
        f"the bins' rms departure {s['H_departure_rms']:.4f})"
    )


if __name__ == "__main__":  # pragma: no cover
    main()
