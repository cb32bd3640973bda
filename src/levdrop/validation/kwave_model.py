"""k-Wave model of the empty rigid box: the time-domain leg of the acoustic cross-check.

The same box, drives and loss as the DPSM scenes, solved by k-wave-python's
k-space pseudospectral NumPy backend (Treeby & Cox, J. Biomed. Opt. 15, 021314,
2010), and reduced to the steady complex amplitude at the drive frequency.  Every
choice below is explained in paper/crosscheck.md; in short:

Rigid walls by mirror symmetry.  k-Wave's grid is periodic and has no rigid-wall
condition.  A box [-h, h] with rigid walls is the even (mirror) extension onto a
periodic grid of length 2L, with no PML on that axis: p(-h - s) = p(-h + s),
u_n odd.  The k-space scheme keeps this symmetry exactly (its spectral
grad-then-div operator is real and even in k), so u_n = 0 on the walls to
round-off.  A vibrating face is then a plane *mass source* on the wall node: the
face's velocity V into the box and its mirror image -V make a velocity jump 2V,
i.e. d(rho)/dt = 2 rho0 V delta(x_n).  A high-impedance layer is no substitute: its
effective wall position is uncertain by half a cell, which near this cavity
resonance changes the amplitude by tens of percent (paper/crosscheck.md).

Loss.  k-Wave's power-law absorption with y = 2 is the Stokes model
p = c^2 (rho + tau' d(rho)/dt), tau' = 2 alpha_0 c (alpha_0 in Np/((rad/s)^2 m)),
so c_eff^2 = c^2 (1 + 2 j omega alpha_0 c) and k = (omega/c)(1 - j omega alpha_0 c)
to first order.  DPSM's k = (omega/c)(1 - j eta) is matched at the drive frequency
by alpha_0 = eta / (omega c) (:func:`loss_to_alpha_coeff`); the two dispersion
relations then differ by 1.5 eta^2 in k (relative), negligible here.

Steady state.  With that loss every free mode decays as exp(-t/tau_m),
tau_m = omega / (eta omega_m^2); the near-resonant mode (omega_m ~ omega) sets
tau = 1/(omega eta) (:func:`transient_time_constant`; 8.8 ms at 18 kHz and 118 ms
at 1.35 kHz for eta = 1e-3, i.e. 1/(2 pi eta) = 159 periods at any frequency).
The drive is switched on with a raised-cosine ramp (so the far modes are barely
excited), run ``settle_time_constants`` tau, then demodulated (lock-in,
single-bin DFT) over ``n_windows`` consecutive windows of whole periods, each with a
whole number of time steps per period, so the DFT rejects DC and the harmonics
exactly.  What is left of the transient in window n is the near-resonant mode,
B q^n with one complex ratio q = exp((j (omega_m - omega) - 1/tau) T_window) for
every grid point; Aitken's delta-squared extrapolation over the last three windows
removes it (:func:`steady_amplitude`).  The fitted |q| is checked against
exp(-T_window/tau) and the size of the correction is reported.

Time alignment.  A mass source sample injected in step m acts over the half step
before the pressure of step m (recorded at t_m = m dt), so the source is sampled at
t_m - dt/2; with k-Wave's source correction (cos(c k dt / 2)) the steady response of
a resonant mode is then exact in time.  The Stokes absorption term, however, uses the
velocity half a step behind the density, which raises the effective sound speed by
delta_c/c = eta sin(omega dt/2): near resonance this changes the amplitude of the
unit-velocity response by a few percent at CFL 0.3 (it shrinks linearly with dt).
The project's drive scaling (each face to its target amplitude on its axis,
``field.mode_amplitude``) removes that common factor, as it does for DPSM; the
unscaled ratio is reported by the cross-check as a calibration number.

Reductions.  A single face's field is 1D along its axis and is exactly that on the
grid (the discrete operators separate), so a run may model only the axes of its
driven faces (``axes``): f1 is 1D in z, the rotating f2 is 2D in x-y.  The field is
uniform along the axes that are not modelled.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..acoustics.field import face_scale, mode_amplitude
from ..geometry import face_axis_sign
from ..scene import Box, Drive, Medium
from . import kwave_adapter  # imports kwave without the network, before any kwave submodule

AXES = "xyz"
_NP_PER_DB = 1.0 / (20.0 * math.log10(math.e))  # 1 dB = 0.1151 Np


# --------------------------------------------------------------------------- loss and time scales
def loss_to_alpha_coeff(loss_factor: float, frequency: float, sound_speed: float) -> float:
    """k-Wave ``alpha_coeff`` [dB/(MHz^2 cm)] (alpha_power = 2) equal to k = (omega/c)(1 - j eta) at
    ``frequency``.

    Stokes absorption alpha(omega) = alpha_0 omega^2 with alpha_0 = eta/(omega c) [Np/((rad/s)^2 m)],
    so that alpha(omega) = eta omega/c = -Im k.  Unit change as kwave.utils.conversion.neper2db
    (y = 2): dB/(MHz^2 cm) = alpha_0 * (2 pi 1e6)^2 / 100 / (Np per dB).
    """
    if loss_factor < 0:
        raise ValueError(f"loss_factor must be >= 0, got {loss_factor}")
    omega = 2 * math.pi * frequency
    alpha0 = loss_factor / (omega * sound_speed)
    return alpha0 * (2 * math.pi * 1e6) ** 2 / 100.0 / _NP_PER_DB


def alpha_coeff_to_loss(alpha_coeff: float, frequency: float, sound_speed: float) -> float:
    """Inverse of :func:`loss_to_alpha_coeff`."""
    omega = 2 * math.pi * frequency
    alpha0 = alpha_coeff * 100.0 * _NP_PER_DB / (2 * math.pi * 1e6) ** 2
    return alpha0 * omega * sound_speed


def transient_time_constant(loss_factor: float, frequency: float) -> float:
    """Amplitude decay time of the near-resonant free mode, tau = 1/(omega eta) [s].

    Stokes loss gives a free mode of wavenumber k_m the decay rate Im(omega) = alpha_0 c omega_m^2
    = eta omega_m^2/omega; at omega_m = omega this is eta omega (Q = 1/(2 eta)).
    """
    if loss_factor <= 0:
        raise ValueError(
            "a lossless cavity never reaches a steady state in the time domain: loss_factor must be > 0"
        )
    return 1.0 / (2 * math.pi * frequency * loss_factor)


def absorption_lag_sound_speed(sound_speed: float, loss_factor: float, steps_per_period: int) -> float:
    """Effective sound speed of k-Wave's Stokes scheme at the drive frequency.

    The absorption term uses div u half a step behind rho, so the loss factor 1 + j omega tau'
    becomes 1 + tau' (1 - e^{-j omega dt})/dt = 1 + j omega tau' sinc(b) e^{-j b}, b = omega dt/2
    (derived from kspace_solver.Simulation.step).  Its real part adds 2 eta sin(b)^2/b to c^2:
    c_eff = c (1 + eta sin(b)^2 / b), ~ c (1 + eta omega dt / 2).  The closed form with c_eff
    predicts k-Wave's unscaled response (the cross-check tabulates both).
    """
    b = math.pi / steps_per_period
    return sound_speed * (1.0 + loss_factor * math.sin(b) ** 2 / b)


# --------------------------------------------------------------------------- steady amplitude
@dataclass(frozen=True)
class SteadyAmplitude:
    amplitude: np.ndarray  # complex amplitude (extrapolated if accepted, else the last window)
    windows: np.ndarray  # (n_windows, ...) lock-in amplitude of each window
    ratio: complex  # fitted transient ratio q between consecutive windows (nan if not fitted)
    extrapolated: bool
    residual: float  # estimated relative error of ``amplitude`` from the transient


def lock_in(samples: np.ndarray, times: np.ndarray, omega: float) -> np.ndarray:
    """Single-bin DFT: complex amplitude P of p(t) = Re(P e^{j omega t}) over the last axis.

    Exact (no leakage from DC or harmonics) when the samples span a whole number of periods
    with a whole number of samples per period.
    """
    samples = np.asarray(samples, dtype=float)
    return 2.0 * np.mean(samples * np.exp(-1j * omega * np.asarray(times)), axis=-1)


def aitken_extrapolate(
    windows: np.ndarray, expected_ratio: float | None = None
) -> tuple[np.ndarray, complex, bool]:
    """Remove one geometric transient B q^n from the last three window amplitudes.

    One q for all points (a single mode dominates: Shanks/Aitken delta-squared with a
    least-squares ratio).  Rejected (last window returned) when |q| is not a decay
    (|q| >= 0.99, too close to 1 for 1/(1-q)) or is far from the expected decay ratio.
    """
    w = np.asarray(windows)
    if len(w) < 3:
        return w[-1], complex("nan"), False
    d1 = (w[-2] - w[-3]).ravel()
    d2 = (w[-1] - w[-2]).ravel()
    denom = np.vdot(d1, d1)
    if denom == 0:
        return w[-1], complex("nan"), False
    q = complex(np.vdot(d1, d2) / denom)
    ok = 0.0 < abs(q) < 0.99
    if ok and expected_ratio is not None:
        # the transient is the near-resonant mode: |q| must be its decay over one window.  The
        # discrete loss and the weaker far modes move the fitted rate by a few percent; a fit
        # that is off by half (or grows) is not this transient.
        ok = abs(math.log(abs(q)) / math.log(expected_ratio) - 1.0) < 0.5
    if not ok:
        return w[-1], q, False
    return w[-1] + (w[-1] - w[-2]) * q / (1.0 - q), q, True


def steady_amplitude(
    window_amplitudes: np.ndarray, expected_ratio: float | None = None, extrapolate: bool = True
) -> SteadyAmplitude:
    """Steady amplitude from consecutive lock-in windows, with an estimate of its transient error.

    Extrapolated: Aitken over the last three windows; ``residual`` is its change from the
    extrapolation one window earlier (needs 4 windows; that earlier value has the larger
    error, so the estimate is conservative).  Plain: the last window, ``residual`` its
    change over the last window.  Both relative to max|P|.
    """
    w = np.asarray(window_amplitudes)
    scale = float(np.max(np.abs(w[-1]))) or 1.0
    if extrapolate and len(w) >= 3:
        amp, q, used = aitken_extrapolate(w, expected_ratio)
    else:
        amp, q, used = w[-1], complex("nan"), False
    if used and len(w) >= 4:
        prev, _, prev_used = aitken_extrapolate(w[:-1], expected_ratio)
        residual = float(np.max(np.abs(amp - prev))) / scale if prev_used else float("nan")
    elif not used and len(w) >= 2:
        residual = float(np.max(np.abs(w[-1] - w[-2]))) / scale
    else:
        residual = float("nan")
    return SteadyAmplitude(amp, w, q, used, residual)


# --------------------------------------------------------------------------- settings and grid
@dataclass(frozen=True)
class KWaveSettings:
    """Numerics of one k-Wave run (accuracy knobs of the cross-check)."""

    points_per_wavelength: float = 8.0  # target; the realised value is in KWaveGrid.points_per_wavelength
    cfl: float = 0.3  # c dt / dx_min upper bound (3D pseudospectral limit 2/(pi sqrt 3) = 0.37)
    ramp_periods: float = 5.0  # raised-cosine switch-on
    settle_time_constants: float = 0.5  # wait after the ramp before the first window [tau]
    window_time_constants: float = 0.5  # length of each lock-in window [tau], rounded up to whole periods
    min_window_periods: int = 4
    n_windows: int = 4  # Aitken uses the last 3; the 4th gives its error estimate
    extrapolate: bool = True  # False: plain lock-in of the last window (then run ~ln(1/tol) tau)
    probe_stride: int = 1  # keep every n-th sample of the probe time series

    def __post_init__(self):
        if not self.points_per_wavelength >= 2.0:
            raise ValueError(
                f"points_per_wavelength must be >= 2 (Nyquist), got {self.points_per_wavelength}"
            )
        if not 0 < self.cfl <= 2 / (math.pi * math.sqrt(3)):
            raise ValueError(
                f"cfl must be in (0, {2 / (math.pi * math.sqrt(3)):.3f}] (pseudospectral stability), got "
                f"{self.cfl}"
            )
        if self.n_windows < 1 or (self.extrapolate and self.n_windows < 3):
            raise ValueError("n_windows must be >= 1, and >= 3 with extrapolate=True")


def _smooth(n: int, largest: int = 7) -> bool:
    for p in (2, 3, 5, 7):
        if p > largest:
            break
        while n % p == 0:
            n //= p
    return n == 1


def _cells(length: float, target_spacing: float) -> int:
    """Cells across the box: >= length/target, even (the centre plane is a grid plane) and 2N
    7-smooth (fast FFT)."""
    n = max(2, math.ceil(length / target_spacing - 1e-9))
    while n % 2 or not _smooth(2 * n):
        n += 1
    return n


@dataclass(frozen=True)
class KWaveGrid:
    """The doubled periodic grid of the modelled axes and the time stepping of one run."""

    axes: tuple[int, ...]  # modelled axes (0, 1, 2 subset, increasing)
    cells: tuple[int, ...]  # cells across the box; the periodic grid has 2*cells points
    spacing: tuple[float, ...]  # m
    sound_speed: float
    frequency: float
    loss_factor: float
    steps_per_period: int
    ramp_steps: int
    settle_steps: int
    window_steps: int
    n_windows: int

    @property
    def dt(self) -> float:
        return 1.0 / (self.frequency * self.steps_per_period)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(2 * n for n in self.cells)

    @property
    def n_steps(self) -> int:
        return self.ramp_steps + self.settle_steps + self.n_windows * self.window_steps

    @property
    def points_per_wavelength(self) -> float:
        """Realised resolution: wavelength over the coarsest spacing."""
        return self.sound_speed / self.frequency / max(self.spacing)

    @property
    def cfl(self) -> float:
        return self.sound_speed * self.dt / min(self.spacing)

    @property
    def label(self) -> str:
        return f"{len(self.axes)}D " + "x".join(str(s) for s in self.shape)

    def restrict(self, axis: int) -> "KWaveGrid":
        """The same grid and time stepping along one of its axes only (a 1D calibration run)."""
        i = self.axes.index(axis)
        return replace(self, axes=(axis,), cells=(self.cells[i],), spacing=(self.spacing[i],))


def make_grid(
    box: Box, medium: Medium, frequency: float, axes, settings: KWaveSettings, loss_factor: float
) -> KWaveGrid:
    """Cells from the target points per wavelength; dt from the CFL bound with a whole number of
    steps per period; ramp, settling and window lengths in whole periods from tau."""
    axes = tuple(sorted(set(int(a) for a in axes)))
    if not axes or any(a not in (0, 1, 2) for a in axes):
        raise ValueError(f"axes must be a non-empty subset of 0, 1, 2 (x, y, z), got {axes}")
    c = medium.sound_speed
    lam = c / frequency
    cells = tuple(_cells(box.size[a], lam / settings.points_per_wavelength) for a in axes)
    spacing = tuple(box.size[a] / n for a, n in zip(axes, cells))
    steps = math.ceil(lam / min(spacing) / settings.cfl - 1e-9)
    tau_periods = transient_time_constant(loss_factor, frequency) * frequency
    ramp = math.ceil(settings.ramp_periods) * steps
    settle = math.ceil(settings.settle_time_constants * tau_periods) * steps
    window = max(settings.min_window_periods, math.ceil(settings.window_time_constants * tau_periods)) * steps
    return KWaveGrid(
        axes,
        cells,
        spacing,
        c,
        frequency,
        float(loss_factor),
        steps,
        ramp,
        settle,
        window,
        settings.n_windows,
    )


# --------------------------------------------------------------------------- the field (AcousticField)
def _basis(coord: np.ndarray, n_points: int, spacing: float, half: float, order: int = 0) -> np.ndarray:
    """Trigonometric-interpolation basis on the doubled periodic axis, (len(coord), n_points).

    The pseudospectral solution is the band-limited (trigonometric) interpolant of its
    grid values; the Nyquist term is taken as a cosine, symmetric like the field.
    ``order`` = derivative order (0, 1, 2) with respect to the coordinate.
    """
    k = 2 * np.pi * np.fft.fftfreq(n_points, d=spacing)
    xi = np.asarray(coord, dtype=float)[:, None] + half  # distance from the '-' wall (grid node 0)
    e = np.exp(1j * k[None, :] * xi) * (1j * k[None, :]) ** order
    if n_points % 2 == 0:
        kn = k[n_points // 2]  # -pi/d
        c = np.cos(kn * xi[:, 0])
        s = np.sin(kn * xi[:, 0])
        e[:, n_points // 2] = [c, -kn * s, -kn * kn * c][order]
    return e / n_points


@dataclass
class KWaveField:
    """Steady complex pressure of a k-Wave run, on the doubled grid; implements AcousticField.

    Between grid nodes the field is the trigonometric interpolant (exact for the
    pseudospectral solution); along axes that were not modelled it is uniform.
    """

    box: Box
    omega: float
    k: complex
    rho0: float
    grid: KWaveGrid
    amplitude: np.ndarray  # complex, shape grid.shape
    info: dict = field(default_factory=dict)
    probe_t: np.ndarray = field(default_factory=lambda: np.empty(0))  # s, probe time series (diagnostics)
    probe_p: np.ndarray = field(default_factory=lambda: np.empty(0))  # Pa
    _fft: np.ndarray | None = field(default=None, repr=False, compare=False)

    def _coeffs(self) -> np.ndarray:
        if self._fft is None:
            self._fft = np.fft.fftn(self.amplitude)
        return self._fft

    def _eval(self, points: np.ndarray, orders: tuple[int, int, int]) -> np.ndarray:
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if any(orders[a] and a not in self.grid.axes for a in range(3)):
            return np.zeros(len(points), complex)
        C = self._coeffs()
        half = self.box.half
        bases = [
            _basis(points[:, a], 2 * n, d, half[a], orders[a])
            for a, n, d in zip(self.grid.axes, self.grid.cells, self.grid.spacing)
        ]
        out = np.empty(len(points), complex)
        # 3D: the partial contraction is (chunk, M0, M1) complex; keep it near 64 MB
        chunk = max(1, int(4e6 // (C.size // C.shape[-1]))) if C.ndim == 3 else len(points)
        for s in range(0, len(points), chunk):
            sl = slice(s, s + chunk)
            if len(bases) == 1:
                out[sl] = bases[0][sl] @ C
            elif len(bases) == 2:
                out[sl] = np.einsum("nk,nk->n", bases[0][sl] @ C, bases[1][sl])
            else:
                t = np.tensordot(bases[2][sl], C, axes=([1], [2]))  # (n, M0, M1)
                t = np.einsum("nab,nb->na", t, bases[1][sl])
                out[sl] = np.einsum("na,na->n", t, bases[0][sl])
        return out

    def pressure(self, points: np.ndarray) -> np.ndarray:
        return self._eval(points, (0, 0, 0))

    def velocity(self, points: np.ndarray) -> np.ndarray:
        # j omega rho0 u = -grad p
        f = -1.0 / (1j * self.omega * self.rho0)
        return np.stack(
            [f * self._eval(points, tuple(int(a == b) for b in range(3))) for a in range(3)], axis=1
        )

    def velocity_gradient(self, points: np.ndarray) -> np.ndarray:
        f = -1.0 / (1j * self.omega * self.rho0)
        n = len(np.atleast_2d(points))
        g = np.zeros((n, 3, 3), complex)
        for a in range(3):
            for b in range(a, 3):
                orders = [0, 0, 0]
                orders[a] += 1
                orders[b] += 1
                g[:, a, b] = g[:, b, a] = f * self._eval(points, tuple(orders))
        return g

    def pressure_on_grid(self, x, y, z) -> np.ndarray:
        """|x| x |y| x |z| tensor-grid evaluation (fast path for planes and lines)."""
        coords = [np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y, z)]
        C = self._coeffs()
        half = self.box.half
        for i, (a, n, d) in enumerate(zip(self.grid.axes, self.grid.cells, self.grid.spacing)):
            B = _basis(coords[a], 2 * n, d, half[a])  # (n_a, M)
            C = np.moveaxis(np.tensordot(B, C, axes=([1], [i])), 0, i)
        out = C
        # broadcast the uniform (unmodelled) axes
        shape = [len(v) for v in coords]
        full = np.empty(shape, complex)
        idx = [slice(None) if a in self.grid.axes else None for a in range(3)]
        full[...] = out[tuple(idx)]
        return full

    def scaled(self, factor: complex) -> "KWaveField":
        """The same field times ``factor`` (a drive's complex face velocity); probe series kept."""
        return KWaveField(
            self.box,
            self.omega,
            self.k,
            self.rho0,
            self.grid,
            self.amplitude * factor,
            dict(self.info),
            self.probe_t,
            self.probe_p,
        )


# --------------------------------------------------------------------------- running k-Wave
def _face_index(face: str, grid: KWaveGrid) -> tuple[int, int]:
    """(position of the face's axis in grid.axes, node index of the wall on the doubled grid)."""
    ax, side = face_axis_sign(face)
    if ax not in grid.axes:
        raise ValueError(
            f"face {face!r} vibrates along {AXES[ax]}, which this run does not model (axes "
            f"{[AXES[a] for a in grid.axes]})"
        )
    i = grid.axes.index(ax)
    return i, 0 if side < 0 else grid.cells[i]


def solve_box(
    box: Box,
    medium: Medium,
    face_velocities: dict[str, complex],
    grid: KWaveGrid,
    settings: KWaveSettings = KWaveSettings(),
    probe: tuple[float, float, float] | None = None,
) -> KWaveField:
    """Run k-Wave for the empty rigid box with the given complex normal face velocities (m/s, into the box).

    ``grid`` (from :func:`make_grid`) fixes the modelled axes, spacing, time step, loss and run
    length.  Returns the steady complex pressure amplitude (time convention e^{j omega t}).
    ``probe`` (m): the nearest grid node's time series is kept for diagnostics.
    """
    from kwave.kgrid import kWaveGrid
    from kwave.kmedium import kWaveMedium
    from kwave.ksensor import kSensor
    from kwave.ksource import kSource
    from kwave.solvers.kspace_solver import Simulation
    from kwave.solvers.validation import validate_simulation

    if not face_velocities:
        raise ValueError("face_velocities: at least one vibrating face is needed")
    eta = grid.loss_factor
    frequency = grid.frequency
    c, rho0 = medium.sound_speed, medium.density
    omega = 2 * math.pi * frequency
    shape = grid.shape
    nd = len(shape)
    n_steps = grid.n_steps
    dt = grid.dt

    # plane mass sources on the wall nodes (module docstring).  k-Wave's 'additive' pressure source
    # adds s * 2 dt / (nd c d_i) to each of the nd split densities, s * 2 dt/(nd c) * sum_i 1/d_i in
    # all per step; a face on axis a needs 2 rho0 V dt / d_a, hence s = rho0 c V (nd/d_a) / sum_i(1/d_i).
    inv_sum = sum(1.0 / d for d in grid.spacing)
    mask = np.zeros(shape, dtype=bool)
    weights = []
    for face, V in face_velocities.items():
        i, node = _face_index(face, grid)
        sl = [slice(None)] * nd
        sl[i] = node
        plane = np.zeros(shape, dtype=bool)
        plane[tuple(sl)] = True
        mask |= plane
        weights.append((plane, rho0 * c * complex(V) * (nd / grid.spacing[i]) / inv_sum))

    m = np.arange(n_steps)
    t_src = m * dt - 0.5 * dt  # the source of step m acts half a step before t_m (module docstring)
    t_ramp = grid.ramp_steps * dt
    if t_ramp > 0:
        ramp = np.where(t_src < t_ramp, 0.5 - 0.5 * np.cos(np.pi * np.clip(t_src, 0.0, None) / t_ramp), 1.0)
    else:
        ramp = np.ones(n_steps)
    carrier = np.exp(1j * omega * t_src) * ramp
    if len(weights) == 1:
        signal = np.real(weights[0][1] * carrier)[None, :]
    else:
        # one row per source node, in C order of the mask; a node on two faces (an edge) gets both
        flat = mask.ravel()
        rows = np.zeros(int(flat.sum()), complex)
        for plane, w in weights:
            rows += w * plane.ravel()[flat]
        signal = np.real(rows[:, None] * carrier[None, :])

    kgrid = kWaveGrid(list(shape), list(grid.spacing))
    kgrid.setTime(n_steps, dt)
    kmedium = kWaveMedium(
        sound_speed=c, density=rho0, alpha_coeff=loss_to_alpha_coeff(eta, frequency, c), alpha_power=2.0
    )
    source = kSource()
    source.p_mask = mask
    source.p = signal
    source.p_mode = "additive"

    half = box.half
    probe_idx = [0] * nd
    if probe is not None:
        for i, a in enumerate(grid.axes):
            probe_idx[i] = int(round((probe[a] + half[a]) / grid.spacing[i])) % shape[i]
    sensor_mask = np.zeros(shape, dtype=bool)
    sensor_mask[tuple(probe_idx)] = True
    sensor = kSensor(mask=sensor_mask)
    sensor.record = ["p"]
    sensor.record_start_index = n_steps  # k-Wave keeps one sample; the lock-in below reads the whole field

    pml = (0,) * nd  # no PML on any axis: the mirror-doubled periodic grid *is* the rigid box
    validate_simulation(kgrid, kmedium, source, sensor, pml_size=pml)
    t0 = time.perf_counter()
    # kspaceFirstOrder(..., backend="python", pml_size=0) builds exactly this Simulation; we step it
    # ourselves to demodulate the whole field on the fly instead of storing its time series.
    sim = Simulation(
        kgrid,
        kmedium,
        source,
        sensor,
        pml_size=pml,
        pml_alpha=(0.0,) * nd,
        quiet=True,
        use_sg=True,
        use_kspace=True,
        smooth_p0=False,
    )
    kwave_adapter.use_scipy_fft(sim)  # the same transforms, 1.45x faster (kwave_adapter.ScipyFFTNumpy)
    sim.setup()
    first_window = grid.ramp_steps + grid.settle_steps
    windows = np.zeros((grid.n_windows,) + shape, complex)
    stride = max(1, settings.probe_stride)
    probe_p = np.empty((n_steps + stride - 1) // stride)
    phasor = np.exp(-1j * omega * dt * np.arange(grid.steps_per_period))  # e^{-j omega t_m}, t_m mod period
    pidx = tuple(probe_idx)
    for step in range(n_steps):
        sim.step()  # sim.p is now the pressure at t_m = step * dt
        if step % stride == 0:
            probe_p[step // stride] = sim.p[pidx]
        if step >= first_window:
            windows[(step - first_window) // grid.window_steps] += (
                sim.p * phasor[step % grid.steps_per_period]
            )
    windows *= 2.0 / grid.window_steps
    wall = time.perf_counter() - t0

    tau = transient_time_constant(eta, frequency)
    expected_q = math.exp(-grid.window_steps * dt / tau)
    steady = steady_amplitude(windows, expected_q, settings.extrapolate)
    amp = steady.amplitude

    # mirror symmetry about the walls of every modelled axis (exact for the scheme): its residual
    scale = float(np.max(np.abs(amp))) or 1.0
    sym = 0.0
    for i in range(nd):
        mirrored = np.roll(np.flip(amp, axis=i), 1, axis=i)  # node j -> (-j) mod 2N
        sym = max(sym, float(np.max(np.abs(mirrored - amp))) / scale)

    info = dict(
        method="k-Wave",
        dims=nd,
        axes="".join(AXES[a] for a in grid.axes),
        grid=grid.label,
        cells=list(grid.cells),
        spacing_m=list(grid.spacing),
        points_per_wavelength=grid.points_per_wavelength,
        cfl=grid.cfl,
        dt_s=dt,
        steps_per_period=grid.steps_per_period,
        n_steps=n_steps,
        loss_factor=eta,
        alpha_coeff_db_mhz2_cm=loss_to_alpha_coeff(eta, frequency, c),
        tau_s=tau,
        run_time_constants=n_steps * dt / tau,
        window_periods=grid.window_steps // grid.steps_per_period,
        transient_ratio_fitted=abs(steady.ratio) if steady.ratio == steady.ratio else float("nan"),
        transient_ratio_expected=expected_q,
        extrapolated=steady.extrapolated,
        transient_residual=steady.residual,
        symmetry_residual=sym,
        wall_time_s=wall,
        face_velocities={f: [complex(v).real, complex(v).imag] for f, v in face_velocities.items()},
        probe_node=list(probe_idx),
        probe_steady_amplitude=[complex(amp[pidx]).real, complex(amp[pidx]).imag],
        nearest_mode_hz=_nearest_axial_mode(box, c, frequency, grid.axes),
    )
    return KWaveField(
        box,
        omega,
        _k(medium, frequency, eta),
        rho0,
        grid,
        amp,
        info,
        np.arange(0, n_steps, stride) * dt,
        probe_p,
    )


def _nearest_axial_mode(box: Box, c: float, frequency: float, axes) -> float:
    """The lossless rigid-box mode n c / (2 L) nearest to ``frequency`` along the modelled axes
    (the near-resonant mode that carries the switch-on transient)."""
    modes = [
        n * c / (2 * box.size[a]) for a in axes for n in (max(1, round(2 * box.size[a] * frequency / c)),)
    ]
    return float(min(modes, key=lambda f: abs(f - frequency)))


def _k(medium: Medium, frequency: float, eta: float) -> complex:
    return 2 * math.pi * frequency / medium.sound_speed * (1.0 - 1j * eta)


def drive_field(
    box: Box,
    medium: Medium,
    drive: Drive,
    settings: KWaveSettings = KWaveSettings(),
    axes=None,
    loss_factor: float | None = None,
    probe=None,
) -> KWaveField:
    """k-Wave field of a drive, each face scaled by the project's rule (``field.mode_amplitude``).

    A face's unit-velocity response is measured on its own axis and the face is given the
    velocity target/measured * exp(j phase).  One face: the run itself, rescaled.  Several
    faces: the unit responses come from 1D runs along each face's axis on the same spacing
    and time step (:meth:`KWaveGrid.restrict`) — exactly the multi-dimensional single-face
    responses, since the discrete operators separate (tests/test_kwave.py checks it) — and
    one run with all faces vibrating gives the field.  ``axes`` defaults to the axes of the
    driven faces (the exact reduction of the empty box); (0, 1, 2) is the full box.
    ``loss_factor`` defaults to the medium's.
    """
    eta = medium.loss_factor if loss_factor is None else float(loss_factor)
    face_axes = sorted({face_axis_sign(f.face)[0] for f in drive.faces})
    axes = tuple(face_axes) if axes is None else tuple(sorted(set(axes)))
    grid = make_grid(box, medium, drive.frequency, axes, settings, eta)
    t0 = time.perf_counter()
    if len(drive.faces) == 1:
        fd = drive.faces[0]
        unit = solve_box(box, medium, {fd.face: 1.0}, grid, settings, probe)
        measured = mode_amplitude(unit, box, fd.face)
        out = unit.scaled(face_scale(unit, box, fd))  # probe stays at unit velocity
        unit_amplitudes, calib_time = {fd.face: measured}, 0.0
    else:
        velocities, unit_amplitudes, calib_time = {}, {}, 0.0
        for fd in drive.faces:
            ax = face_axis_sign(fd.face)[0]
            unit = solve_box(box, medium, {fd.face: 1.0}, grid.restrict(ax), settings)
            measured = mode_amplitude(unit, box, fd.face)
            velocities[fd.face] = face_scale(unit, box, fd)
            unit_amplitudes[fd.face] = measured
            calib_time += unit.info["wall_time_s"]
        out = solve_box(box, medium, velocities, grid, settings, probe)
    out.info.update(
        drive=drive.name,
        unit_mode_amplitude=unit_amplitudes,
        calibration_wall_time_s=calib_time,
        total_wall_time_s=time.perf_counter() - t0,
        settings=asdict(settings),
    )
    return out
