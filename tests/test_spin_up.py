"""The long coupled spin-up's judgement (validation.spin_up) on a series whose answer is known:
one made from the drag-limited model itself, with the levitated drop's vertical swing on top."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from levdrop.validation import spin_up as su
from levdrop.validation.measures import REV
from levdrop.validation.rotating_drop import drag_limited_spin_up, equilibrium_shape

A, RHO, SIGMA = 1.0e-3, 1260.0, 63.4e-3  # the article scene's drop
ETA_AIR = 1.29 * 15.1e-6  # its air (rho nu), the Stokes drag's eta0


def _series(alpha, end=2.0, h_rest=1.27):
    """omega_z [rev/s, about -z as the article's drive] and H of a drop that follows the model
    exactly, with a 13.5 Hz swing of 2 % on omega and 0.01 on H (what the bins must average)."""
    t = np.arange(0.0, end + 1e-9, 1e-3)
    m = drag_limited_spin_up(alpha, A, RHO, SIGMA, ETA_AIR, t, bonds_table=su.BRANCH_GRID)
    swing = np.sin(2 * math.pi * 13.5 * t)
    h = np.array([equilibrium_shape(float(b)).aspect_ratio_moments for b in su.BRANCH_GRID])
    return pd.DataFrame(
        {
            "t": t,
            "omega_z": -(m["omega"] / REV) * (1 + 0.02 * swing),
            "H": h_rest + np.interp(m["bond"], su.BRANCH_GRID, h) - 1.0 + 0.01 * swing,
        }
    )


def test_the_judgement_recovers_the_torque_and_the_branch_of_a_model_series():
    """The fitted torque is the series' to 0.2 % (the bins average a 13.5 Hz swing over 1.35
    periods: a residue of ~2 % x 1/(2 pi 1.35) per bin, averaged down over the bins); the early
    slope is lower by the drag's share, ~t/(3 tau) = 1.5 % over 0.2 s; the run follows the model
    to the swing's residue (< 1 %), and its H the branch at its own Sigma to 4e-3: the branch's
    own ~1e-3 over the at-rest span (0.1-0.5 s) plus the swing's residue in one 0.1 s bin
    (0.01 x 1 / (2 pi 1.35) = 1.2e-3) at each end;
    8-10 rev/s^2 stop below the bifurcation (time inf)."""
    ts = _series(9.5)
    s, table = su.analyse(ts)
    assert s["alpha_fit"] == pytest.approx(9.5, rel=2e-3)
    assert 0.97 < s["alpha_early"] / s["alpha_fit"] < 0.995
    assert s["omega_error_max"] < 0.01 and abs(s["omega_error_end"]) < 0.01
    assert np.all(np.sign(table["omega_model"]) == -1)  # the model keeps the run's sense
    assert s["H_end"] == pytest.approx(s["H_branch_end"], abs=4e-3) and s["H_rest"] == pytest.approx(
        1.27, abs=2e-3
    )
    assert s["bond_terminal"] < s["bifurcation_bond"] and s["time_to_bifurcation"] == math.inf
    assert s["omega_bifurcation"] == pytest.approx(56.54, rel=1e-3)  # paper/rotating.md section 10


def test_outputs_of_a_stopped_run_read_its_partial_series(tmp_path):
    """A run that is still going or stopped has only timeseries.partial.csv: its analysis reads
    that, and writes the table, the summary and the figure beside it."""
    _series(9.0, end=0.8).to_csv(tmp_path / "timeseries.partial.csv", index=False)
    from levdrop.pipeline.spin_up import outputs

    s = outputs(tmp_path)
    assert s["t_end"] == pytest.approx(0.8)
    assert {"spin_up.csv", "spin_up.json", "spin_up.png"} <= {p.name for p in tmp_path.iterdir()}
    assert (tmp_path / "spin_up.png").stat().st_size > 10_000
