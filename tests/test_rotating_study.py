"""The spinning-drop study's MPS side (validation/rotating_study.py): its start, its judgement,
and one short run of its scene (the study itself is run on purpose: paper/rotating.md section 13)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from levdrop.scene import SceneError, load_scene
from levdrop.validation import rotating_study as rs
from levdrop.validation.rotating_drop import equilibrium_shape

A, RHO, SIGMA = 1.0e-3, 1260.0, 0.0634


def test_start_has_the_equilibriums_spin_and_inertia():
    o = rs.start_overrides(0.2, 8, A, RHO, SIGMA)
    omega = o["drop.initial.spin"][2]
    # Sigma = rho Omega^2 a^3 / (8 sigma) back from the spin: exact up to rounding
    assert rho_bond(omega) == pytest.approx(0.2, rel=1e-12)
    # the spheroid's I = I_sphere / (1 + eps) is the equilibrium's (rotating_drop.spheroid_start)
    eps = o["drop.initial.deformation_l2"]
    assert 1.0 / (1.0 + eps) == pytest.approx(equilibrium_shape(0.2).inertia_ratio, rel=1e-12)
    assert o["numerics.mps.particle_spacing"] == pytest.approx(A / 8)
    load_scene(rs.SCENE, o)  # the overrides make a valid scene


def rho_bond(omega: float) -> float:
    return RHO * omega**2 * A**3 / (8 * SIGMA)


@pytest.mark.parametrize("key, args", [("bond", (0.6, 8)), ("bond", (-0.1, 8)), ("spacing_ratio", (0.2, 3))])
def test_start_refuses_what_the_study_cannot_run(key, args):
    with pytest.raises(SceneError, match=f"^{key}"):
        rs.start_overrides(*args, A, RHO, SIGMA)


def test_judgement_of_a_series_at_the_theorys_equilibrium():
    # a synthetic series sitting exactly on the theory at Sigma = 0.15: zero error, no drift
    shape = equilibrium_shape(0.15)
    omega = math.sqrt(8 * SIGMA * 0.15 / (RHO * A**3))
    n = 50
    ts = pd.DataFrame(
        {
            "t": np.linspace(0.0, 0.02, n),
            "omega_z": np.full(n, omega / (2 * math.pi)),
            "H": np.full(n, shape.aspect_ratio_moments),
            "Lz": np.full(n, 3.0e-12),
            "volume": np.full(n, 4.19e-9),
        }
    )
    j = rs.settled(ts, A, RHO, SIGMA)
    assert j["bond_settled"] == pytest.approx(0.15, rel=1e-12)
    assert abs(j["H_minus_1_error"]) < 1e-9
    assert j["L_drift"] == 0.0 and j["finite"]


def test_a_short_run_of_the_study_scene(tmp_path):
    # a/4 (~250 particles), 1 ms: the run is finite, L is conserved (the pair forces and the
    # symplectic update conserve it; the surface particles' boundary-pressure term along the
    # fitted normal is not a pair force: measured 6e-6 of L here, <= 2e-5 over the study's 25 ms
    # runs; bound 1e-4, the is 5e-3 per run), the drop stays near its
    # start (Sigma settles within 5 % of Sigma0 in 1 ms: it cannot move far in a sixth of the
    # rotating l = 2 period)
    row = rs.run_point(0.2, 4, tmp_path / "run", end_time=1.0e-3)
    assert row["finite"] and row["steps"] > 0
    assert row["L_drift"] < 1e-4
    assert row["bond_settled"] == pytest.approx(0.2, rel=0.05)
    assert (tmp_path / "run" / "metrics.json").exists()
