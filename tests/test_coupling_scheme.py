"""numerics.coupling_scheme: where the acoustic tractions see the drop (fluid/run.py).

The held scheme (the article's) evaluates the tractions on the drop at the start of each
coupling interval and holds them over it: a force that lags the motion by half an interval,
which feeds an oscillation in a trap: for x'' = -omega^2 x(t - d) the roots are
s = +-i omega + omega^2 d / 2, so a delay d = interval / 2 grows the swing at
omega^2 interval / 4.  The midpoint scheme evaluates them on the surface moved on by half an
interval with its velocity: no first-order lag.  The trap here is a stand-in for the acoustic
one: a pressure P = K (z - z0)^2 / 2 on the surface, whose net force on the drop is exactly
-K V (z_c - z0) (divergence theorem), so the drop's centroid is a harmonic oscillator with
omega^2 = K / rho, whatever surface tension and viscosity do inside.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from levdrop.fluid.run import run_scene
from levdrop.scene import load_scene

A = 1.0e-3
OMEGA = 2 * math.pi * 50.0  # rad/s: the trap (the acoustic one is 13.5 Hz; faster = a short test)
INTERVAL = 1.0e-3  # s: omega interval = 0.31, a lag the test resolves in two periods
Z0 = 0.2 * A  # the trap's centre; the drop starts at rest at z = 0: amplitude 0.2 a


class Trap:
    """A traction provider (``fluid.tractions``): P = K (z - z0)^2 / 2, held ``hold`` s."""

    hold = INTERVAL

    def __init__(self, density):
        self.k = density * OMEGA**2

    def __call__(self, t, surface):
        z = surface.points[:, 2]
        return 0.5 * self.k * (z - Z0) ** 2, np.zeros((len(z), 3))


def _growth_rate(tmp_path, scheme):
    """The swing's growth rate [1/s]: ln of its peak in the last trap period over its peak in the
    first, per the time between the two peaks."""
    scene = load_scene(
        "data/scenes/rotating_drop.yaml",
        {
            "drop.initial.spin": [0.0, 0.0, 0.0],
            "drop.initial.deformation_l2": 0.0,
            "numerics.mps.particle_spacing": A / 4,
            "numerics.mps.boundary_pressure": "normal_area",  # the trap may push; no torque fix needed
            "numerics.mps.lattice": "ring_shells",  # the lattice its bounds were measured on
            "numerics.coupling_interval": INTERVAL,
            "numerics.coupling_scheme": scheme,
            "numerics.end_time": 0.04,
            "numerics.snapshot_interval": 0.04,
        },
    )
    run_scene(scene, tmp_path / scheme, tractions=Trap(scene.drop.material.density), progress=False)
    ts = pd.read_csv(tmp_path / scheme / "timeseries.csv")
    dz = ts["centroid_z"].to_numpy() - Z0
    t = ts["t"].to_numpy()
    period = 2 * math.pi / OMEGA
    early, late = t <= period, t >= t[-1] - period
    i, j = np.argmax(np.abs(dz) * early), np.argmax(np.abs(dz) * late)
    return math.log(abs(dz[j]) / abs(dz[i])) / (t[j] - t[i])


def test_the_held_coupling_feeds_a_trapped_swing_the_midpoint_one_does_not(tmp_path):
    """Over two trap periods.  Both schemes share the drop's own damping of the swing (the trap
    rings its l = 2 shape, which viscosity damps; measured -3.9 1/s with midpoint); the held
    scheme adds the lag's pumping omega^2 interval / 4 = 24.7 1/s, which the difference of the two
    rates must give to 15 % (the delay model is exact to first order in omega interval = 0.31;
    its next term is 5 %, the peak picking of a 0.3 ms series 1 %), and the midpoint scheme's own
    rate must be small beside it (< 25 %: what is left is the drop's damping and a third-order
    lag)."""
    pumping = OMEGA**2 * INTERVAL / 4
    held = _growth_rate(tmp_path, "held")
    mid = _growth_rate(tmp_path, "midpoint")
    assert held - mid == pytest.approx(pumping, rel=0.15), (held, mid, pumping)
    assert abs(mid) < 0.25 * pumping, (mid, pumping)
