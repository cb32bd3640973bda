"""Foundation acceptance (3) and (4): the DPSM field on the rigid drop against exact references.

(3) P_rad (eq. 2) of f1 on the rigid sphere from DPSM vs the partial-wave series
    (sphere.py): error <= 3 % of max |P_rad|.
(4) The Reynolds-shear (eqs. 3-4) angular acceleration of f2 from DPSM vs the
    boundary-layer torque (theory.busse_wang_*, energy route) within 5 % for radii
    0.6-1.5 mm; it reverses with the sign of the phase difference and vanishes at zero.

The checks are the functions the pipeline runs (levdrop.validation.initial_stress), at the
scene defaults: 288 drop points, sources 1.5 point spacings behind them.  Why not the
article's a/12 (0.4 spacings): the velocity gradient at the points, which eq. 4 needs,
then follows the nearest source and the torque is wrong by tens of per cent
(``test_article_drop_offset_overestimates_torque`` keeps that measurement honest).

(3) at 18 kHz: the drop detunes the near-resonant cavity and changes the whole standing
wave by ~0.8 % (1.5 % in P_rad), physics a free-field series cannot have.  The check
compares with the series in the wave the cavity actually has with the drop in it
(``cavity_amplitude_ratio``, fitted 10 mm beside the drop); off resonance (17 kHz) no such
correction is needed and the plain series agrees to 0.3 % (helper measurement,
paper/radiation_stress.md section 7).
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from pathlib import Path

import pytest

from levdrop.scene import load_scene
from levdrop.validation.initial_stress import sphere_prad_error, torque_check

ROOT = Path(__file__).resolve().parents[1]
ARTICLE = ROOT / "data" / "scenes" / "article_a1p0.yaml"
P_RAD_TOL = 0.03  # acceptance (3): fraction of max |P_rad|
ALPHA_TOL = 0.05  # acceptance (4): relative


@lru_cache(maxsize=None)
def scene():
    return load_scene(ARTICLE)


def test_prad_against_series_at_the_article_frequency():
    r = sphere_prad_error(scene())
    print(
        f"\nP_rad DPSM vs series: {r['error']:.3%} (cavity wave), {r['error_raw']:.3%} (empty-box wave), "
        f"amplitude ratio {abs(r['amplitude_ratio']):.5f}"
    )
    assert r["error"] <= P_RAD_TOL
    # the cavity correction is small and physical: a few per mille to a few per cent of amplitude
    assert 0.0 < abs(abs(r["amplitude_ratio"]) - 1.0) < 0.03


def test_prad_against_plain_series_off_resonance():
    """At 17 kHz (5.7 % below the (0,0,3) mode, ~40 loss widths away) the cavity does not
    amplify the drop's scattered field: the plain free-field series is the reference."""
    s = scene()
    f1 = dataclasses.replace(s.drive("f1"), frequency=17000.0)
    s17 = dataclasses.replace(s, drives={**s.drives, "f1": f1})
    r = sphere_prad_error(s17)
    print(f"\n17 kHz: P_rad DPSM vs plain series {r['error_raw']:.3%}")
    assert r["error_raw"] <= P_RAD_TOL


@pytest.mark.parametrize("a", [0.6e-3, 1.0e-3, 1.5e-3])
def test_alpha_against_boundary_layer_torque(a):
    r = torque_check(scene(), a)
    print(
        f"\na = {a * 1e3:.1f} mm: alpha_z {r['alpha'][2]:+.3f} rad/s^2, boundary layer "
        f"{r['busse_wang']:+.3f}, "
        f"eq. 14 as printed {r['eq14']:+.3f}"
    )
    assert r["error"] <= ALPHA_TOL
    assert r["alpha"][2] < 0  # the article's spin about -z with phase +90 deg on y-


def test_alpha_reverses_with_phase_and_vanishes_at_zero_phase():
    """T ~ sin(dphi): the +-90 deg fields are mirror images; at 0 deg the field does not rotate.
    1 % bounds cover the Fibonacci drop, which is not mirror-symmetric (discretisation < 1e-3)."""
    a = scene().drop.radius
    plus = torque_check(scene(), a)["alpha"][2]
    minus = torque_check(scene(), a, phase_sign=-1.0)["alpha"][2]
    zero = torque_check(scene(), a, phase_sign=0.0)["alpha"][2]
    assert minus / plus == pytest.approx(-1.0, abs=0.01)
    assert abs(zero / plus) < 0.01


def test_article_drop_offset_misses_the_torque():
    """The article's r_s = a/12 behind 288 points: the torque is far off (measured 0.65x at
    the default walls; results/acoustic_checks.csv); this is why the default offset is
    1.5 point spacings.  The bound: at least twice the 5 % acceptance band away from 1."""
    s = scene()
    r = torque_check(s, s.drop.radius, drop_source_offset=s.drop.radius / 12)
    assert abs(r["alpha"][2] / r["busse_wang"] - 1.0) > 0.1
