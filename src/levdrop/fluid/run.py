"""Time integration of a scene's MPS drop: ``run_scene(scene, out_dir)``.

Outputs (all written atomically, ``levdrop.io``):

* ``timeseries.csv``: one row per MPS step: t, volume, centroid_x/y/z, H, omega_x/y/z
  (rev/s, eq. 12), Lx/Ly/Lz (kg m^2/s), kinetic_energy (J), and velocity_x/y/z,
  max_speed_rel (largest particle speed relative to the centroid, m/s), max_radius,
  p_interior (mean interior pressure, Pa), n_surface, cg_iterations, dt.
* ``snapshots/snap_NNNNNN.npz`` (compressed) every numerics.snapshot_interval and at
  the end: t (s), step, positions (N, 3) m, velocity (N, 3) m/s, pressure (N,) Pa,
  surface (N,) bool, d_ref (N,) reference number densities (for --resume), spacing, and
  the step's caches (``fluid.resume``: the Verlet list's reference positions, the surface
  triangulation, the previous step's pressure of the PPE's warm start) so that a resumed
  run continues bit for bit;
  in a run with acoustic tractions also prad (N,) Pa and tau (N, 3) Pa, the radiation
  pressure and Reynolds shear applied at that step (zero off the surface).
* while running, ``timeseries.partial.csv`` (rewritten at every snapshot, a readable copy)
  and ``series.journal`` (the rows up to the last snapshot, which that snapshot counts):
  timeseries.csv and metrics.json are written only when the run completes, so an
  interrupted run never leaves outputs that look complete; ``--resume`` continues from
  the last snapshot and the journal's rows up to it, whatever instant the run was killed
  at.  The directory is locked for the run and carries the scene's identity
  (``levdrop.rundir``: lock, identity, the order of the writes).
* ``stopped.json`` instead, when the run cannot go on (non-finite state, the drop breaking
  up or shedding particles, DPSM refusing a too-thin drop): the reason and the snapshot of
  the last good state (the start of the failing coupling interval); ``RunStopped`` is
  raised (``levdrop run`` exits with status 3 and one line).
* ``metrics.json``: resolution, time step and its limiting stability criterion,
  wall time, particle-steps per second and a summary of the run.

Time stepping: the coupling interval (numerics.coupling_interval, the article's
0.2 ms) is split into equal MPS sub-steps no longer than safety_factor times the
smallest stability limit (advective, viscous, capillary; ``parameters.stability_limits``),
re-evaluated at every interval with the current largest speed.  A scene whose
numerics.mps.time_step exceeds the stable limit is refused (SceneError) rather
than run into a blow-up.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from .. import io
from ..errors import DropBreakup, RunStopped
from ..geometry import SurfacePoints
from ..rundir import PARTIAL as PARTIAL  # re-exported: the partial series's name (tests)
from ..rundir import RunDirectory, fault_point
from ..scene import Scene, SceneError
from ..threads import AdaptiveThreads
from ..timing import StageTimer
from .diagnostics import drop_diagnostics
from .lattice import initial_particles
from .parameters import FROM_EFFECTS, MPSParameters, check_runnable, choose_substeps, parameters_from_scene  # noqa: F401  (re-exported: the run's names for them)
from .resume import carried_state, restore_carried_state
from .step import MPSDrop, StepInfo
from .tractions import HeldTractions, PrescribedTractions, SumOfTractions

COLUMNS = [
    "t",
    "volume",
    "centroid_x",
    "centroid_y",
    "centroid_z",
    "H",
    "omega_x",
    "omega_y",
    "omega_z",
    "Lx",
    "Ly",
    "Lz",
    "Ixx",
    "Iyy",
    "Izz",
    "Ixy",
    "Ixz",
    "Iyz",
    "kinetic_energy",
    "velocity_x",
    "velocity_y",
    "velocity_z",
    "max_speed_rel",
    "max_radius",
    "p_interior",
    "n_surface",
    "cg_iterations",
    "dt",
]


def initial_drop(scene: Scene, params: MPSParameters | None = None) -> MPSDrop:
    params = params or parameters_from_scene(scene)
    d = scene.drop
    x, u = initial_particles(
        d.centre,
        d.radius,
        params.particle_spacing,
        lattice=scene.numerics.mps.lattice,
        deformation_l2=d.initial.deformation_l2,
        spin=d.initial.spin,
        velocity=d.initial.velocity,
        deformation_m2=d.initial.deformation_m2,
    )
    return MPSDrop(params, x, u)


def _check_effects(scene: Scene, tractions) -> None:
    for eff in ("radiation_pressure", "reynolds_shear"):
        if scene.has(eff) and tractions is None:
            raise SceneError(
                "effects",
                f"{eff} needs the acoustic traction provider of a coupled run; "
                "the standalone MPS run computes it from nothing (remove it or "
                "run coupled)",
            )


def _snapshot(drop: MPSDrop, held: HeldTractions | None = None) -> dict[str, np.ndarray]:
    """The arrays of a snapshot (module docstring); ``RunDirectory.snapshot`` writes them."""
    extra = {}
    if held is not None and held.valid.any():
        # the acoustic tractions of the last step on its surface particles (zero elsewhere)
        prad, tau = np.zeros(drop.n), np.zeros((drop.n, 3))
        sidx = drop.surface_index
        if len(sidx):
            prad[sidx], tau[sidx] = held.values(drop.x, sidx)
        extra = {"prad": prad, "tau": tau}
    # the step's caches (Verlet list, triangulation), the DPSM expansion: an exact resume
    extra.update(carried_state(drop, held))
    return dict(
        t=drop.t,
        step=drop.steps,
        positions=drop.x,
        velocity=drop.u,
        pressure=drop.pressure,
        surface=drop.surface,
        d_ref=drop.d_ref,
        spacing=drop.p.particle_spacing,
        **extra,
    )


def _row(drop: MPSDrop, info, dt) -> dict:
    # the volume from the step's own area elements of these surface points (no triangulation here)
    dg = drop_diagnostics(
        drop.x, drop.u, drop.p.mass, drop.p.particle_spacing, drop.surface_points, drop.surface_volume()
    )
    inner = ~drop.surface
    dg.update(
        t=drop.t,
        p_interior=float(drop.pressure[inner].mean()) if inner.any() else math.nan,
        n_surface=info.n_surface,
        cg_iterations=info.cg_iterations,
        dt=dt,
    )
    return {k: dg[k] for k in COLUMNS}


def _progress(name, drop, end, elapsed, dt, which, rows, tty) -> None:
    """A progress bar on a terminal (rewritten in place), a progress line every 5 s otherwise."""
    frac = min(drop.t / end, 1.0) if end > 0 else 1.0
    eta = elapsed * (1 - frac) / frac if frac > 0 else math.nan
    state = (
        f"t = {drop.t * 1e3:.2f}/{end * 1e3:.2f} ms, step {drop.steps}, dt = {dt:.3g} s ({which}), "
        f"V/V0 = {rows[-1]['volume'] / rows[0]['volume']:.4f}, H = {rows[-1]['H']:.4f}, "
        f"{elapsed:.0f} s elapsed, ~{eta:.0f} s left"
    )
    if tty:
        bar = "#" * int(30 * frac)
        print(
            f"\r{name} [{bar:<30}] {100 * frac:5.1f}% {state}",
            end="\n" if frac >= 1 else "",
            file=sys.stderr,
            flush=True,
        )
    else:
        print(f"levdrop run {name}: {100 * frac:5.1f}% {state}", file=sys.stderr, flush=True)


def wall_split(wall: float, step_timer: StageTimer, split: StageTimer, n: int, steps: int) -> dict:
    """Where a run's wall time went: the MPS step (the drop's stage timer), the acoustic
    tractions' refresh of a coupled run, and the bookkeeping outside both (diagnostics rows,
    break-up checks, snapshots and series files, progress, the rest); shares of the wall time,
    and the particle-steps per second end to end and of the step alone."""
    step = float(sum(step_timer.seconds.values()))
    parts = {"step": step, **{k: float(v) for k, v in split.seconds.items()}}
    parts["other"] = max(wall - sum(parts.values()), 0.0)
    overhead = wall - step - parts.get("tractions", 0.0)
    return {
        "seconds": parts,
        "fractions": {k: v / wall if wall > 0 else math.nan for k, v in parts.items()},
        # outside the step and the tractions: what issue 16 asks to keep <= 10 %
        "overhead_fraction": overhead / wall if wall > 0 else math.nan,
        "particle_steps_per_second": n * steps / wall if wall > 0 else math.nan,
        "step_particle_steps_per_second": n * steps / step if step > 0 else math.nan,
    }


def format_split(s: dict) -> str:
    """One line: the end-to-end and the step's particle-steps per second, and the shares."""
    shares = ", ".join(f"{k} {100 * v:.1f} %" for k, v in s["fractions"].items())
    return (
        f"{s['particle_steps_per_second']:.3g} particle-steps/s end to end "
        f"({s['step_particle_steps_per_second']:.3g} in the step); wall time: {shares}; "
        f"outside the step {100 * s['overhead_fraction']:.1f} %"
    )


# a drop "breaks up" when its largest connected piece holds less than this fraction of the
# particles (a few shed particles of 7 000 already count: MPS cannot follow spray)
ONE_DROP_FRACTION = 0.995


class _GoodState:
    """A copy of the drop's state at the start of an interval, to fall back to."""

    def __init__(self, drop: MPSDrop, n_rows: int):
        self.x, self.u, self.p = drop.x.copy(), drop.u.copy(), drop.pressure.copy()
        self.p_previous, self.increment = drop.pressure_previous, drop.capillary_increment
        self.t, self.steps, self.n_rows = drop.t, drop.steps, n_rows
        self.surface = drop.surface.copy()

    def restore(self, drop: MPSDrop) -> None:
        drop.x, drop.u, drop.pressure, drop.t, drop.steps = self.x, self.u, self.p, self.t, self.steps
        drop.pressure_previous, drop.capillary_increment = self.p_previous, self.increment
        drop.surface = self.surface


def _interval(scene, params, drop, held, provider, rows, end, split: StageTimer | None = None):
    """One coupling interval: refresh the held tractions, then the MPS sub-steps.  ``split``
    times what is not the step (the tractions' refresh, the diagnostics rows and their checks)."""
    split = split or StageTimer()
    interval = scene.numerics.coupling_interval
    # particles move with the fluid: only speeds relative to the drop's translation
    # limit the step (a uniformly translating drop is an exact solution at any dt)
    umax = float(np.sqrt(((drop.u - drop.u.mean(axis=0)) ** 2).sum(axis=1)).max())
    _, dt, which, _ = choose_substeps(scene, params, umax)
    span = min(interval, end - drop.t)
    n_here = max(1, math.ceil(span / dt - 1e-9))
    dt_here = span / n_here
    if held is not None and drop.t >= held.t_eval + provider.hold - 1e-12:
        geo = drop.geometry()  # the geometry the next step reuses
        with split.stage("tractions"):
            sidx, points = geo.surface_index, geo.surface_points
            areas, _ = drop.surface_element_areas(points, sidx)  # the step's cached triangulation
            if scene.numerics.coupling_scheme == "midpoint":
                # the tractions held over [t, t + span] are those of the drop at t + span/2 (its
                # surface moved on with its velocity): the held scheme's lag of half an interval,
                # which feeds the drop's swing in the trap, is gone to first order
                points = points + 0.5 * span * drop.u[sidx]
            held.refresh(drop.t, SurfacePoints(points, geo.normals, areas, np.full(len(sidx), -1)), sidx)
    for _ in range(n_here):
        info = drop.step(dt_here, held if held is not None else provider)
        with split.stage("diagnostics"):
            row = _row(drop, info, dt_here)
        rows.append(row)
        if not all(math.isfinite(v) for v in row.values() if isinstance(v, float)):
            raise FloatingPointError(f"non-finite diagnostics at t = {drop.t:.6g} s")
        if row["H"] > scene.numerics.max_aspect_ratio:
            raise DropBreakup(
                f"the drop flattened to H = {row['H']:.2f} > numerics.max_aspect_ratio = "
                f"{scene.numerics.max_aspect_ratio:g} at t = {drop.t:.6g} s (near break-up)"
            )
        if row["max_radius"] > 3.0 * scene.drop.radius:
            raise DropBreakup(
                f"a particle left the drop (r = {row['max_radius']:.3g} m from the centroid, "
                f"3 radii) at t = {drop.t:.6g} s"
            )
    return dt_here, which


def _check_one_drop(drop: MPSDrop, scene: Scene) -> None:
    """Break-up: the particle set must stay one connected piece (diagnostics.fragments), judged on
    the last step's neighbour list (its start positions: a fresh search here cost ~9 ms at
    N = 7 216, 60 % of a step; a drop that breaks up in the last sub-step is caught one
    interval later, and the series' max_radius check catches shed particles at every step)."""
    from .diagnostics import fragments
    from .neighbours import neighbour_list

    nb = drop.neighbours if drop.neighbours is not None else neighbour_list(drop.x, drop.p.influence_radius)
    pieces, largest = fragments(nb.ptr, nb.idx)
    if largest < ONE_DROP_FRACTION:
        raise DropBreakup(
            f"the drop broke up into {pieces} pieces (the largest holds "
            f"{100 * largest:.1f} % of the particles) at t = {drop.t:.6g} s"
        )


def _relative_speed(drop: MPSDrop) -> float:
    return float(np.abs(drop.u - drop.u.mean(axis=0)).max())


def run_scene(
    scene: Scene, out_dir, resume: bool = False, tractions=None, progress: bool = True, finish_metrics=None
) -> dict:
    """Integrate the scene's drop to numerics.end_time; write timeseries.csv, metrics.json, snapshots.

    ``tractions``: an acoustic traction provider (``tractions`` module docstring), e.g.
    the coupled DPSM run's; scene.tractions are added when the scene lists
    prescribed_traction.  ``finish_metrics(metrics) -> metrics`` adds to the metrics before
    they are written (the coupled run's stages), so metrics.json is written once, last.
    Every check (the scene, the time step, --out, the lock, the identity of a resumed run)
    comes before the first write or delete.  Returns the metrics dict.
    """
    out = Path(out_dir)
    check_runnable(scene)
    _check_effects(scene, tractions)
    params = parameters_from_scene(scene)
    prescribed = None
    if scene.has("prescribed_traction"):
        prescribed = PrescribedTractions(scene.tractions.pressure, scene.tractions.azimuthal_shear)
    provider = SumOfTractions(prescribed, tractions) if (prescribed or tractions) else None

    rundir = RunDirectory(out, scene, COLUMNS)
    rundir.check_target()
    drop = None
    if resume:
        rundir.check_resumable()  # a refused --resume touches nothing, not even the lock
    else:
        drop = initial_drop(scene, params)
        choose_substeps(scene, params, _relative_speed(drop))  # a refused step refuses here, before any write
    with rundir.locked():
        point = None
        if resume:
            done = rundir.complete()
            if done is not None:
                rundir.tidy_complete()
                if progress:
                    io.log(f"levdrop run {scene.name}: {out} is complete; nothing to resume")
                return done
            point = rundir.resume_point()
        rows: list[dict] = []
        if point is not None:
            z = point.arrays
            drop = MPSDrop(
                params,
                z["positions"],
                z["velocity"],
                t=float(z["t"]),
                pressure=z["pressure"],
                reference=z["d_ref"],
            )
            drop.steps = int(z["step"])
            restore_carried_state(drop, z, provider)  # caches: the same round-off as before the stop
            rows = point.rows
        elif drop is None:
            drop = initial_drop(scene, params)
        first_step = choose_substeps(scene, params, _relative_speed(drop))  # may refuse: no write yet
        if point is not None:
            rundir.start_resumed(point)
        else:
            rundir.start_fresh()
        return _integrate(scene, params, drop, rows, rundir, provider, progress, finish_metrics, first_step)


def _integrate(scene, params, drop, rows, rundir, provider, progress, finish_metrics, first_step):
    """The run proper, in a locked directory whose earlier files are cleared (or resumed from
    ``rows`` and the matching ``drop``); ``first_step``: choose_substeps of the start."""
    n_sub, dt, which, lim = first_step
    held = None
    if provider is not None and getattr(provider, "hold", None):
        held = HeldTractions(provider, drop.n)

    end = scene.numerics.end_time
    snap_every = scene.numerics.snapshot_interval
    next_snap = (math.floor(drop.t / snap_every + 1e-9) + 1) * snap_every
    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    split = StageTimer()  # the run's wall time outside the MPS step (run_split in metrics.json)
    if not rows:
        # the initial state: its surface (for the volume) and the first row of the series
        geo = drop.geometry()  # the first step reuses it
        drop.surface, drop.surface_index = geo.surface, geo.surface_index
        drop.surface_points = geo.surface_points
        with split.stage("diagnostics"):
            rows = [_row(drop, StepInfo(n_surface=len(geo.surface_index)), 0.0)]
        with split.stage("snapshots"):
            rundir.snapshot(drop.steps, _snapshot(drop), rows)
    tty = sys.stderr.isatty()
    last_print = wall0
    steps0 = drop.steps
    limiting = {"criterion": which, "limits": lim, "substeps": n_sub, "dt": dt}
    dt_min = dt
    # numba's thread count per interval from the measured speed: one thread when other processes
    # compete for the cores (``threads.AdaptiveThreads``; the numbers do not depend on it)
    tuner = AdaptiveThreads(numba.get_num_threads())
    try:
        while drop.t < end - 1e-12:
            good = _GoodState(drop, len(rows))
            try:
                threads_here = tuner.count()
                t_interval, steps_before = time.perf_counter(), drop.steps
                dt_here, which = _interval(scene, params, drop, held, provider, rows, end, split)
                tuner.record(
                    threads_here, (time.perf_counter() - t_interval) / max(1, drop.steps - steps_before)
                )
                with split.stage("checks"):
                    _check_one_drop(drop, scene)
            # ArithmeticError: FloatingPointError, and what a compiled kernel raises on a division
            # by zero (ZeroDivisionError) or an overflow: a numerical breakdown stops the run cleanly
            except (ArithmeticError, np.linalg.LinAlgError, DropBreakup, SceneError) as err:
                # stop with the last good state saved (snapshot + series up to it), never NaN
                good.restore(drop)
                del rows[good.n_rows :]
                path = rundir.snapshot(drop.steps, _snapshot(drop, held), rows)
                rundir.stopped(
                    {
                        "t_last_good": drop.t,
                        "snapshot": str(path),
                        "reason": str(err),
                        "kind": type(err).__name__,
                    }
                )
                raise RunStopped(
                    f"{scene.name} stopped at t = {drop.t * 1e3:.3f} ms: {err}; the last good state "
                    f"is saved in {path} (--resume continues from it)"
                ) from err
            dt_min = min(dt_min, dt_here)
            fault_point("interval")
            if drop.t >= next_snap - 1e-12 or drop.t >= end - 1e-12:
                # journal, snapshot, partial series (rundir); timeseries.csv appears only at the end
                with split.stage("snapshots"):
                    rundir.snapshot(drop.steps, _snapshot(drop, held), rows)
                next_snap += snap_every
            now = time.perf_counter()
            if progress and (now - last_print > (0.5 if tty else 5.0) or drop.t >= end - 1e-12):
                with split.stage("progress"):
                    last_print = now
                    _progress(scene.name, drop, end, now - wall0, dt_here, which, rows, tty)
    finally:
        numba.set_num_threads(tuner.counts[0])
    wall = time.perf_counter() - wall0
    cpu = time.process_time() - cpu0
    frame = pd.DataFrame(rows, columns=COLUMNS)
    run_split = wall_split(wall, drop.timer, split, drop.n, drop.steps - steps0)
    if progress:
        print(f"levdrop run {scene.name}: {format_split(run_split)}", file=sys.stderr, flush=True)
    r0 = rows[0]
    metrics = {
        "scene": scene.name,
        "n_particles": drop.n,
        "spacing": params.particle_spacing,
        "density": params.density,  # rho_L, kg/m^3 (for P/rho_L in figures and animations)
        "radius_over_spacing": scene.drop.radius / params.particle_spacing,
        "lattice": scene.numerics.mps.lattice,
        "operators": {
            "pressure_gradient": params.pressure_gradient,
            "viscosity": params.viscosity_operator,
            "surface_detection": params.surface_detection,
        },
        "effects": sorted(scene.effects),
        # the MPS stages that ran (a stage the scene's effects do not need is absent), with
        # their summed wall time (the drop's StageTimer); a coupled run adds its acoustic
        # stages (coupling.run_coupled)
        "stages": {f"mps_{k}": v for k, v in drop.timer.as_dict().items()},
        "time_step": limiting,
        "dt_min": dt_min,
        "steps": drop.steps,
        "t_end": drop.t,
        "wall_seconds": wall,
        "cpu_seconds": cpu,  # process CPU time, all threads (steadier than wall time on a loaded machine)
        # end to end (the whole run's wall time); run_split: the step's own rate and where the
        # rest of the wall time went (diagnostics, checks, snapshots, progress, tractions)
        "particle_steps_per_second": drop.n * (drop.steps - steps0) / wall if wall > 0 else None,
        "run_split": run_split,
        "volume_change": frame["volume"].iloc[-1] / r0["volume"] - 1.0,
        "max_volume_change": float((frame["volume"] / r0["volume"] - 1.0).abs().max()),
        "max_speed_rel_max": float(frame["max_speed_rel"].max()),
        "max_radius_max": float(frame["max_radius"].max()),
        "final": {k: rows[-1][k] for k in COLUMNS},
        "finite": bool(np.all(np.isfinite(drop.x)) and np.all(np.isfinite(drop.u))),
    }
    if finish_metrics is not None:
        metrics = finish_metrics(metrics)
    rundir.finish(frame, metrics)
    return metrics
