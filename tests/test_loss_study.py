"""The physical estimate of the cavity loss factor (validation.loss_study).

References: ISO 9613-2:1996 Table 2 (air absorption at 20 C, 70 % RH, from ISO 9613-1), and a
brute-force quadrature of the wall dissipation and the stored energy of a box mode (the same
Kirchhoff boundary-layer physics, integrated numerically instead of by the closed wall averages).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from levdrop.scene import load_scene
from levdrop.validation.loss_study import (
    air_loss_factor,
    boundary_layer_loss_factor,
    iso9613_absorption,
    physical_loss_factors,
)

SIZE = (0.126, 0.126, 0.0283)


@pytest.mark.parametrize("f, table_db_per_km", [(1000, 5.0), (2000, 9.0), (4000, 22.9), (8000, 76.6)])
def test_iso9613_against_the_table(f, table_db_per_km):
    """ISO 9613-2 Table 2 (20 C, 70 % RH) prints 3 significant figures computed at the exact octave
    mid-band frequencies (1000 x 10^(3k/10) ...), which differ from 1, 2, 4, 8 kHz by <= 1 %; alpha ~ f^1..2,
    so 2 % covers it."""
    assert iso9613_absorption(f, 20.0, 70.0) * 1e3 == pytest.approx(table_db_per_km, rel=0.02)


def _brute_force_eta(size, mode, f, c=340.0, nu=15.1e-6, gamma=1.4, pr=0.71, n=64):
    """eta = P_loss / (2 omega W), every average by midpoint quadrature on each wall and the volume."""
    L = np.asarray(size)
    k_i = np.pi * np.asarray(mode) / L
    omega = 2 * math.pi * f
    k = omega / c
    dv = math.sqrt(2 * nu / omega)
    dt = dv / math.sqrt(pr)
    t = (np.arange(n) + 0.5) / n
    # p = prod cos(k_i x_i), P = 1, rho0 c = 1 units: |u_i| = (k_i / k) |sin(k_i x_i)| prod_{j != i} |cos|
    g = np.stack(np.meshgrid(t * L[0], t * L[1], t * L[2], indexing="ij"), -1)
    p2 = np.prod(np.cos(k_i * g) ** 2, axis=-1)
    W = np.mean(p2) * np.prod(L) / 2.0  # int |p|^2 / (2 rho c^2), rho c^2 = 1
    loss = 0.0
    for ax in range(3):
        o = [i for i in range(3) if i != ax]
        for wall in (0.0, L[ax]):
            uu, vv = np.meshgrid(t * L[o[0]], t * L[o[1]], indexing="ij")
            x = np.zeros(uu.shape + (3,))
            x[..., ax], x[..., o[0]], x[..., o[1]] = wall, uu, vv
            cos2 = np.cos(k_i * x) ** 2
            sin2 = np.sin(k_i * x) ** 2
            p_w = np.prod(cos2, axis=-1)
            ut2 = sum(
                (k_i[tt] / k) ** 2 * sin2[..., tt] * np.prod(np.delete(cos2, tt, axis=-1), axis=-1)
                for tt in o
            )
            area = L[o[0]] * L[o[1]]
            loss += area * np.mean(0.25 * omega * dv * ut2 + 0.25 * (gamma - 1) * omega * dt * p_w)
    return loss / (2 * omega * W)


@pytest.mark.parametrize("mode, f", [((0, 0, 3), 18000.0), ((1, 0, 0), 1350.0), ((2, 1, 1), 5000.0)])
def test_boundary_layer_eta_against_brute_force(mode, f):
    """Closed wall averages vs midpoint quadrature (64 points per edge: error (pi n_i / 64)^2 / 24 < 1e-3)."""
    closed = boundary_layer_loss_factor(SIZE, mode, f, 340.0, 15.1e-6)["eta"]
    assert closed == pytest.approx(_brute_force_eta(SIZE, mode, f), rel=2e-3)


def test_article_loss_factors():
    """The article's box: the driven f1 mode (0,0,3) and f2 mode (1,0,0); eta = 1/(2Q), walls + air."""
    scene = load_scene("data/scenes/article_a1p0.yaml")
    phys = physical_loss_factors(scene, 20.0, 50.0)
    assert phys["f1"]["mode"] == (0, 0, 3) and phys["f2"]["mode"] == (1, 0, 0)
    assert phys["f1"]["mode_frequency"] == pytest.approx(18021.2, abs=0.1)
    # air: eta = alpha / k, 0.44 dB/m at 18 kHz -> 1.5e-4; far below the walls at 1.35 kHz
    assert phys["f1"]["air"] == pytest.approx(
        air_loss_factor(18000.0, 340.0, temperature_c=20.0, relative_humidity=50.0)
    )
    assert phys["f2"]["air"] < 0.05 * phys["f2"]["walls"]
    assert phys["f1"]["Q"] == pytest.approx(1.0 / (2.0 * phys["f1"]["total"]))


def test_reverberation_falls_with_the_loss():
    """a = 1.2 mm, 1 mm below the node (issue 11): the drive is normalised to the empty-box mode, so the
    field at the drop is the same for every eta (to O((eta k L)^2)), while the DPSM P_rad's excess over
    the free-field series - the closed box's reverberation of the drop's scattered field - shrinks as
    the loss damps it; the f2 torque stays within 2 % of the boundary-layer theory (check 4's band)."""
    from dataclasses import replace

    from levdrop.validation.loss_study import loss_point

    scene = load_scene("data/scenes/article_a1p0.yaml")
    scene = replace(scene, drop=replace(scene.drop, centre=(0.0, 0.0, -1.0e-3)))
    lo = loss_point(scene, 3e-4, 1.2e-3, with_equilibrium=False)
    hi = loss_point(scene, 1e-2, 1.2e-3, with_equilibrium=False)
    # the lossy mode cos(k z), Im k = -eta k, changes |u| off the antinode by O((eta k L / 2)^2) = 2.2e-3
    # at eta = 1e-2 (measured 2.3e-3): 5e-3
    assert hi.empty_velocity_at_drop == pytest.approx(lo.empty_velocity_at_drop, rel=5e-3)
    # a lossier box needs a stronger drive: |V0| ~ |sin(k L)| ~ sqrt(detuning^2 + eta^2), detuning 1.2e-3
    # (0.12 % below the (0,0,3) mode): x 8.3 from eta = 3e-4 to 1e-2; > 5 leaves room for the DPSM's own
    # shift of the resonance (measured x 1.35 instead of the ideal x 1.27 from 3e-4 to 1e-3)
    assert hi.face_velocity > 5 * lo.face_velocity
    assert hi.prad_excess < 0.5 * lo.prad_excess
    assert abs(lo.torque_ratio - 1) < 0.02 and abs(hi.torque_ratio - 1) < 0.02
