"""k-Wave leg of the acoustic cross-check (issue 3): the offline adapter, the steady-amplitude
extraction, the loss conversion, the rigid-wall model, and checks 1-2 at the CI profile.

References are independent of the code under test: the closed-form box field
(``validation.closed_form``), k-Wave's own unit conversion, and synthetic time series with a
known answer.  Default budget: well under 3 min (the CI comparison is ~35 s).
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from levdrop.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
ARTICLE = ROOT / "data" / "scenes" / "article_a1p0.yaml"


@pytest.fixture(scope="module")
def scene():
    return load_scene(ARTICLE)


# --------------------------------------------------------------------------- adapter
_BLOCK_NETWORK = textwrap.dedent(
    """
    import os, socket, sys, urllib.request

    class NetworkBlocked(RuntimeError):
        pass

    def refuse(*args, **kwargs):
        raise NetworkBlocked("network access attempted")

    # every way out: sockets, name resolution, urllib
    socket.socket.connect = refuse
    socket.socket.connect_ex = refuse
    socket.create_connection = refuse
    socket.getaddrinfo = refuse
    urllib.request.urlopen = refuse
    urllib.request.urlretrieve = refuse

    # kwave's download first creates kwave/bin/<os>/ in site-packages: record instead of creating
    made = []
    _makedirs = os.makedirs
    def record_makedirs(path, *args, **kwargs):
        if "kwave" in str(path):
            made.append(str(path))
            return None
        return _makedirs(path, *args, **kwargs)
    os.makedirs = record_makedirs
    """
)

_ADAPTER_IMPORT = _BLOCK_NETWORK + textwrap.dedent(
    """
    from levdrop.validation.kwave_adapter import import_kwave, kwave_solver
    kwave = import_kwave()
    kWaveGrid, kWaveMedium, kSource, kSensor, kspaceFirstOrder = kwave_solver()
    from kwave.solvers.kspace_solver import Simulation  # a solver submodule imports normally
    print(kwave.__version__, len(made))
    """
)


def test_adapter_imports_kwave_without_network():
    """In a fresh interpreter with every network path blocked, importing through the adapter
    works and the binary download never starts (it would raise NetworkBlocked, and it would
    first try to create kwave/bin/<os>/)."""
    r = subprocess.run([sys.executable, "-c", _ADAPTER_IMPORT], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    version, n_made = r.stdout.split()
    assert version == "0.6.2"
    assert n_made == "0"


def test_blocked_network_really_blocks_a_plain_import():
    """The control: the same blocking makes a plain ``import kwave`` fail on the network, so the
    test above would catch an adapter that let the download through."""
    r = subprocess.run(
        [sys.executable, "-c", _BLOCK_NETWORK + "import kwave\n"], capture_output=True, text=True, timeout=120
    )
    assert r.returncode != 0
    assert "NetworkBlocked" in r.stderr


def test_adapter_refuses_an_unknown_init(tmp_path):
    """If the download statement is not found exactly once, the adapter raises instead of guessing."""
    from levdrop.validation import kwave_adapter

    fake = tmp_path / "kwave"
    fake.mkdir()
    (fake / "__init__.py").write_text("x = 1\n")
    code = f"""
import sys; sys.path.insert(0, {str(tmp_path)!r})
from levdrop.validation import kwave_adapter
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and "expected exactly one module-level binary-download statement" in r.stderr
    assert kwave_adapter.SUPPORTED_VERSIONS == ("0.6.2",)


# --------------------------------------------------------------------------- loss model
def test_loss_conversion_matches_kwave_units():
    """eta -> alpha_coeff against k-Wave's own neper2db, and the round trip."""
    from kwave.utils.conversion import db2neper, neper2db

    from levdrop.validation import kwave_model as km

    eta, f, c = 1e-3, 18000.0, 340.0
    a = km.loss_to_alpha_coeff(eta, f, c)
    alpha0 = eta / (2 * math.pi * f * c)  # Np/((rad/s)^2 m)
    assert a == pytest.approx(float(neper2db(alpha0, 2)), rel=1e-12)
    # the Stokes attenuation at f equals -Im k of DPSM's k = (omega/c)(1 - j eta)
    assert float(db2neper(a, 2)) * (2 * math.pi * f) ** 2 == pytest.approx(
        eta * 2 * math.pi * f / c, rel=1e-12
    )
    assert km.alpha_coeff_to_loss(a, f, c) == pytest.approx(eta, rel=1e-12)


def test_transient_time_constant():
    """tau = 1/(omega eta): 8.84 ms at 18 kHz and 118 ms at 1.35 kHz for eta = 1e-3 (159 periods)."""
    from levdrop.validation import kwave_model as km

    assert km.transient_time_constant(1e-3, 18000.0) == pytest.approx(8.842e-3, rel=1e-3)
    assert km.transient_time_constant(1e-3, 1350.0) * 1350.0 == pytest.approx(
        1 / (2 * math.pi * 1e-3), rel=1e-12
    )
    with pytest.raises(ValueError, match="never reaches a steady state"):
        km.transient_time_constant(0.0, 18000.0)


# --------------------------------------------------------------------------- amplitude extraction
def _synthetic(n_periods, steps, omega, P, B, dw, tau, noise, dc=0.3, seed=7):
    """p(t) = Re(P e^{j w t}) + Re(B e^{(j(w+dw) - 1/tau) t}) + dc + white noise: known answer P."""
    dt = 2 * math.pi / omega / steps
    t = np.arange(n_periods * steps) * dt
    rng = np.random.default_rng(seed)
    p = np.real(P * np.exp(1j * omega * t)) + np.real(B * np.exp((1j * (omega + dw) - 1 / tau) * t)) + dc
    return t, p + noise * rng.standard_normal(t.size)


def _windows(t, p, omega, start, length):
    from levdrop.validation import kwave_model as km

    n = (len(t) - start) // length
    return np.array(
        [
            km.lock_in(
                p[start + i * length : start + (i + 1) * length],
                t[start + i * length : start + (i + 1) * length],
                omega,
            )
            for i in range(n)
        ]
    )


def test_lock_in_exact_on_whole_periods():
    """No transient, no noise: the single-bin DFT over whole periods returns P exactly
    (DC and harmonics are orthogonal on a whole number of periods)."""
    from levdrop.validation import kwave_model as km

    omega, steps = 2 * math.pi * 18000.0, 27
    t = np.arange(10 * steps) * (2 * math.pi / omega / steps)
    P = 3.6e3 * np.exp(0.7j)
    p = np.real(P * np.exp(1j * omega * t)) + 5.0 + 200.0 * np.cos(2 * omega * t + 0.3)
    assert abs(km.lock_in(p, t, omega) - P) < 1e-9 * abs(P)


def test_extraction_recovers_amplitude_with_transient_and_noise():
    """Known amplitude/phase + a detuned decaying transient as large as the answer + DC + noise.

    Plain lock-in after 7 tau: error ~ |B| e^{-7} = 9e-4 |P| plus noise 2 sigma/sqrt(N) = 2e-4 |P|.
    Aitken extrapolation after only 2.5 tau removes the transient (exact for one mode), leaving
    the noise amplified by ~|1/(1-q)| ~ 3: bound 3e-3 |P|, while the plain value there is ~8 % off.
    """
    from levdrop.validation import kwave_model as km

    omega, steps = 2 * math.pi * 18000.0, 27
    tau_periods = 1 / (2 * math.pi * 1e-3)  # 159 periods, the scene's eta
    tau = tau_periods * 2 * math.pi / omega
    P = 2.9e4 * np.exp(-0.35j)
    B = -0.9 * P
    dw = 2 * math.pi * 21.0  # the f1 cavity mode is 21 Hz above the drive
    noise = 0.01 * abs(P)

    win = math.ceil(0.5 * tau_periods) * steps
    # long run, plain lock-in of the last window
    t, p = _synthetic(int(7.5 * tau_periods), steps, omega, P, B, dw, tau, noise)
    w_long = _windows(t, p, omega, len(t) - win, win)
    plain = km.steady_amplitude(w_long, extrapolate=False)
    assert abs(plain.amplitude - P) / abs(P) < 2e-3
    # short run: 0.5 tau settling + 4 windows of 0.5 tau
    n = int(math.ceil(0.5 * tau_periods) * steps) + 4 * win
    t, p = t[:n], p[:n]
    start = n - 4 * win
    w = _windows(t, p, omega, start, win)
    expected_q = math.exp(-win * (t[1] - t[0]) / tau)
    short_plain = km.steady_amplitude(w, extrapolate=False)
    ext = km.steady_amplitude(w, expected_q)
    assert abs(short_plain.amplitude - P) / abs(P) > 0.05  # the transient is still there
    assert ext.extrapolated
    assert abs(abs(ext.ratio) - expected_q) < 0.02  # the fitted ratio is the transient's decay
    assert abs(ext.amplitude - P) / abs(P) < 3e-3
    assert abs(np.angle(ext.amplitude / P)) < 3e-3
    # the reported residual estimate bounds the actual error (it is the previous, worse, extrapolation)
    assert ext.residual >= 0.5 * abs(ext.amplitude - P) / abs(P)


def test_extraction_refuses_a_non_decaying_ratio():
    """Windows that do not decay geometrically (|q| ~ 1) are not extrapolated."""
    from levdrop.validation import kwave_model as km

    w = np.array([1.0, 2.0, 3.0, 4.0], complex)[:, None] * np.ones((1, 5))
    res = km.steady_amplitude(w, expected_ratio=0.6)
    assert not res.extrapolated
    assert np.allclose(res.amplitude, 4.0)


# --------------------------------------------------------------------------- k-Wave model
def test_rigid_walls_by_mirror_symmetry_and_separability(scene):
    """The mirror-doubled grid keeps p even about both walls to round-off (rigid walls), and a
    single face's 2D response equals the 1D run on the same spacing and time step (the exact
    reduction the calibration of multi-face drives relies on)."""
    from levdrop.validation import kwave_model as km

    med = scene.medium
    settings = km.KWaveSettings(
        points_per_wavelength=4.0, settle_time_constants=0.2, window_time_constants=0.1
    )
    grid = km.make_grid(scene.box, med, 1350.0, (0, 1), settings, med.loss_factor)
    two = km.solve_box(scene.box, med, {"x-": 1.0}, grid, settings)
    one = km.solve_box(scene.box, med, {"x-": 1.0}, grid.restrict(0), settings)
    assert two.info["symmetry_residual"] < 1e-12  # round-off of float64 FFTs
    assert np.max(np.abs(two.amplitude - one.amplitude[:, None])) < 1e-12 * np.max(np.abs(one.amplitude))


def test_scipy_ffts_give_numpys_field_to_round_off(scene, monkeypatch):
    """k-Wave's steps with scipy's FFTs (``kwave_adapter.ScipyFFTNumpy``, what every run uses)
    against the same run with numpy's, the library's own: the same transforms in another
    driver, so the steady field may differ by round-off only.  Bound 1e-12 of the field's
    maximum: ~1e-16 per transform, grown over the run's few hundred steps (measured 3.5e-15
    on the full profile's 3D box)."""
    from levdrop.validation import kwave_adapter
    from levdrop.validation import kwave_model as km

    med = scene.medium
    settings = km.KWaveSettings(
        points_per_wavelength=4.0, settle_time_constants=0.2, window_time_constants=0.1
    )
    grid = km.make_grid(scene.box, med, 1350.0, (0, 1), settings, med.loss_factor)
    swap, sims = kwave_adapter.use_scipy_fft, []

    def spy(sim):
        sims.append(sim)
        if len(sims) == 1:
            swap(sim)  # the first run as every run does; the second keeps numpy's namespace

    monkeypatch.setattr(kwave_adapter, "use_scipy_fft", spy)
    with_scipy = km.solve_box(scene.box, med, {"x-": 1.0}, grid, settings)
    with_numpy = km.solve_box(scene.box, med, {"x-": 1.0}, grid, settings)
    assert isinstance(sims[0].xp, kwave_adapter.ScipyFFTNumpy) and sims[1].xp is np
    scale = np.max(np.abs(with_numpy.amplitude))
    assert np.max(np.abs(with_scipy.amplitude - with_numpy.amplitude)) < 1e-12 * scale


def test_the_fft_swap_refuses_a_simulation_without_its_namespace():
    from levdrop.validation import kwave_adapter

    class Other:
        xp = None

    with pytest.raises(AttributeError, match="no numpy namespace 'xp'"):
        kwave_adapter.use_scipy_fft(Other())


def test_kwave_f1_matches_closed_form_at_unit_velocity(scene):
    """Unscaled (unit face velocity) k-Wave vs the closed form, with a 10x shorter time step
    than the default: k-Wave's Stokes term lags half a step, raising c by eta*sin(omega dt/2)
    (kwave_model docstring); near this resonance the amplitude moves by ~490x that shift, so at
    CFL 0.03 (omega dt/2 = 0.012) the unit response must be within 1 % (0.6 % predicted)."""
    from levdrop.geometry import face_axis_points
    from levdrop.validation import kwave_model as km
    from levdrop.validation.closed_form import FaceModeField

    settings = km.KWaveSettings(points_per_wavelength=8.0, cfl=0.03)
    grid = km.make_grid(scene.box, scene.medium, 18000.0, (2,), settings, scene.medium.loss_factor)
    kw = km.solve_box(scene.box, scene.medium, {"z-": 1.0}, grid, settings)
    cf = FaceModeField.unit(scene.box, scene.medium, 18000.0, "z-")
    P = face_axis_points(scene.box, "z-", 401)
    a, b = kw.pressure(P), cf.pressure(P)
    assert np.max(np.abs(a)) / np.max(np.abs(b)) == pytest.approx(1.0, abs=0.01)
    assert abs(np.degrees(np.angle(np.vdot(b, a)))) < 1.0  # phase: 0.07 deg predicted
    # the AcousticField interface: u from -grad p / (j omega rho0), compared with the closed form
    ua, ub = kw.velocity(P), cf.velocity(P)
    assert np.sqrt(np.mean(np.abs(ua[:, 2] - ub[:, 2]) ** 2) / np.mean(np.abs(ub[:, 2]) ** 2)) < 0.02
    assert np.all(ua[:, :2] == 0)


def test_bad_settings_are_refused():
    from levdrop.validation import kwave_model as km

    with pytest.raises(ValueError, match="points_per_wavelength"):
        km.KWaveSettings(points_per_wavelength=1.5)
    with pytest.raises(ValueError, match="cfl"):
        km.KWaveSettings(cfl=0.5)


def test_face_outside_the_modelled_axes_is_refused(scene):
    from levdrop.validation import kwave_model as km

    grid = km.make_grid(scene.box, scene.medium, 18000.0, (2,), km.KWaveSettings(), scene.medium.loss_factor)
    with pytest.raises(ValueError, match="does not model"):
        km.solve_box(scene.box, scene.medium, {"x-": 1.0}, grid)


# --------------------------------------------------------------------------- checks 1-2 at the CI profile
@pytest.fixture(scope="module")
def ci_comparison(scene, tmp_path_factory):
    import yaml

    from levdrop.metrics import load_bands
    from levdrop.pipeline.crosscheck import load_legs, save_legs
    from levdrop.validation import crosscheck as xc

    out = tmp_path_factory.mktemp("crosscheck")
    root = Path(__file__).resolve().parents[1]
    prof = xc.CrosscheckSettings.from_mapping(
        yaml.safe_load((root / "config/profiles/ci.yaml").read_text())["crosscheck"]
    )
    tol = xc.CrosscheckTolerances.from_bands(load_bands(root / "data/reference/tolerances.yaml", "ci"))
    legs = xc.closed_form_legs(scene, prof) + xc.run_kwave_legs(scene, prof) + xc.run_dpsm_legs(scene, prof)
    save_legs(out / "legs.npz", legs)
    return xc.compare(scene, prof, load_legs(out / "legs.npz"), tol), out


def test_ci_check1_kwave_f1_vs_closed_form(ci_comparison):
    """Acceptance 1: relative RMS of |p| on the axis <= 2 % at >= 8 ppw, nodes within 0.1 mm."""
    comp, _ = ci_comparison
    rows = [r for r in comp.rows if r["comparison"].startswith("1:") and r["status"]]
    assert rows
    for r in rows:
        assert r["rel_rms_abs_p"] <= 0.02, r
        assert r["node_error_mm"] <= 0.1, r
    assert comp.checks["acceptance_1"]["pass"]


def test_ci_check2_dpsm_vs_kwave(ci_comparison):
    """Acceptance 2: DPSM vs k-Wave on the planes, |p| within 2 % (f1) and 3 % (f2)."""
    comp, _ = ci_comparison
    f1 = [r for r in comp.rows if r["comparison"].startswith("2:") and r["drive"] == "f1" and r["status"]]
    f2 = [r for r in comp.rows if r["comparison"].startswith("2:") and r["drive"] == "f2" and r["status"]]
    assert f1 and f2
    assert all(r["rel_rms_abs_p"] <= 0.02 for r in f1), f1
    assert all(r["rel_rms_abs_p"] <= 0.03 for r in f2), f2
    assert comp.checks["acceptance_2"]["pass"]


def test_ci_kwave_unit_response_is_explained_by_its_absorption_lag(ci_comparison):
    """k-Wave's unscaled response differs from the exact one by a few percent at CFL 0.3; the
    closed form with the effective sound speed of the scheme's half-step absorption lag
    (kwave_model.absorption_lag_sound_speed, derived from the time step) predicts it.  What is
    left is the spatial error (<= 0.2 % at >= 4 ppw) and the extraction (3e-4): bound 0.5 %."""
    comp, _ = ci_comparison
    rows = [r for r in comp.rows if r["method"] == "k-Wave" and r["reference"] == "closed form"]
    assert rows
    for r in rows:
        assert abs(r["unit_amplitude_ratio"] - 1.0) > 0.01 or r["cfl"] < 0.2  # the effect is really there
        assert abs(r["unit_amplitude_ratio"] / r["unit_amplitude_ratio_predicted"] - 1.0) < 0.005, r


def test_ci_leg_file_round_trip(ci_comparison):
    from levdrop.pipeline.crosscheck import load_legs

    comp, out = ci_comparison
    legs = load_legs(out / "legs.npz")
    kw = [l for l in legs if l.method == "k-Wave"]
    assert kw and all(np.iscomplexobj(l.samples[n]) for l in kw for n in l.samples)
    assert all(l.info["transient_residual"] < 2e-3 for l in kw)  # extraction error well below the 2 % checks


def test_unknown_crosscheck_stage_is_refused(tmp_path):
    from levdrop.pipeline.crosscheck import run_stage

    root = Path(__file__).resolve().parents[1]
    import yaml

    settings = yaml.safe_load((root / "config/profiles/ci.yaml").read_text())["crosscheck"]
    with pytest.raises(ValueError, match="stage must be one of"):
        run_stage("fast", root / "data/scenes/article_a1p0.yaml", tmp_path / "x.npz", settings)
    assert not (tmp_path / "x.npz").exists()
