"""Work and memory a scene asks for, estimated before anything runs, and the limits on them.

Every subcommand that solves (``field``, ``forces``, ``run``; ``validate`` checks what
``run`` and ``forces`` would need) estimates from the scene alone, in milliseconds:

* **MPS particles** N = (4 pi / 3) (a / l0)^3: the particles of a lattice of spacing l0 that
  fill a sphere of radius a (ring shells, golden-spiral shells and the cubic lattice all
  hold one particle per l0^3: 897 at a/6, 7 216 at a/12, measured);
* **DPSM unknowns**: one source per wall cell, sum over the six faces of
  ceil(L_i / s) ceil(L_j / s) for the wall spacing s (``geometry.face_points``), plus
  numerics.dpsm.drop_surface_points;
* **MPS steps**: the coupling intervals to numerics.end_time times the sub-steps per
  interval that ``fluid.parameters.choose_substeps`` picks for the initial state (the run
  re-evaluates them with the current speed; a drop set spinning needs more later);
* **memory**: the interpreter with numpy, scipy and numba (``BASE_BYTES``), one dense
  complex n_W x n_W wall LU per drive kept (16 n_W^2 bytes) plus one being factorised, the
  drop blocks (16 n_W (n_D + 2 P) x 3 with the P = 192 equivalent sources, 2 x 16 n_D^2), the
  MPS state and neighbour lists (``BYTES_PER_PARTICLE``), the exact projection's 2 k + 1
  vectors per particle (numerics.mps.projection_iterations = k) and the series rows kept in
  memory (``BYTES_PER_ROW``).  Calibrated on this machine (ru_maxrss): ``levdrop forces`` of the
  article scene needs 0.64 GB at 4 mm walls (estimate 0.82 GB), 0.40 GB at 6 mm (0.47 GB);
  an MPS run 0.26 GB at a/6 and 0.31 GB at a/18 (24 408 particles; estimate 0.45 GB).

Each estimate has a limit (``Limits``; defaults for this 2-core, 24 GB machine) raised on
the command line with ``--limit NAME=VALUE``; above it the command refuses with one line
(exit status 2): the key that drives the estimate, the estimate, the limit and the knob.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from .scene import FACES, Scene, SceneError, schema

BASE_BYTES = 0.35e9  # python, numpy, scipy, numba and the compiled kernels (ru_maxrss, idle run)
BYTES_PER_PARTICLE = 4096  # state, Verlet list at 1.1 r_e (~52 neighbours), PPE matrix: ~2 kB measured, x2
BYTES_PER_ROW = 2048  # one row of the series as a Python dict of 22 floats
EQUIVALENT_SOURCES = 192  # acoustics.dpsm.Compression.n_equivalent


@dataclass(frozen=True)
class Limits:
    """What a command may ask for (``--limit NAME=VALUE``)."""

    particles: float = 1.0e6  # MPS particles: a/62; the study runs a/12 (7 216)
    unknowns: float = 2.0e4  # DPSM sources: a 6.4 GB wall LU; the article scene has 3 360
    memory_gb: float = 16.0  # of the machine's 24 GB: room for the system and a second job
    steps: float = 2.0e6  # MPS steps: the 500 ms run at a/12 takes ~23 000

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in fields(cls)]


def parse_limits(items: list[str] | None) -> Limits:
    """``--limit NAME=VALUE`` strings -> Limits (SceneError naming --limit if malformed)."""
    out = Limits()
    for item in items or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or name not in Limits.names():
            raise SceneError(
                "--limit", f"expects NAME=VALUE with NAME one of {', '.join(Limits.names())} (got {item!r})"
            )
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise SceneError(f"--limit {name}", f"must be a positive finite number (got {text!r})")
        out = replace(out, **{name: value})
    return out


@dataclass(frozen=True)
class Estimate:
    """What a command would compute, from the scene alone (module docstring)."""

    particles: float = 0.0
    wall_sources: float = 0.0
    drop_points: float = 0.0
    drives: tuple[str, ...] = ()
    steps: float = 0.0
    dt: float = math.nan
    criterion: str = ""
    memory_bytes: float = BASE_BYTES
    memory_parts: tuple[tuple[str, float], ...] = ()

    @property
    def unknowns(self) -> float:
        return self.wall_sources + self.drop_points if self.drives else 0.0

    def line(self) -> str:
        """One line for ``levdrop validate``."""
        parts = []
        if self.particles:
            parts.append(f"~{self.particles:.3g} MPS particles")
        if self.drives:
            parts.append(
                f"{self.unknowns:.0f} DPSM unknowns ({self.wall_sources:.0f} wall + "
                f"{self.drop_points:.0f} drop, drives {', '.join(self.drives)})"
            )
        if self.steps:
            parts.append(f"~{self.steps:.3g} MPS steps (dt {self.dt:.3g} s, {self.criterion})")
        parts.append(f"~{self.memory_bytes / 1e9:.2g} GB")
        return "; ".join(parts)


def particle_count(scene: Scene) -> float:
    """(4 pi / 3)(a / l0)^3 (module docstring)."""
    return 4.0 / 3.0 * math.pi * (scene.drop.radius / scene.numerics.mps.particle_spacing) ** 3


def wall_source_count(scene: Scene) -> float:
    """Sources of the DPSM walls: one per cell of every face (``geometry.face_points``)."""
    s = scene.numerics.dpsm.wall_source_spacing
    size = scene.box.size
    total = 0.0
    for face in FACES:
        ax = "xyz".index(face[0])
        i, j = [k for k in range(3) if k != ax]
        total += max(1.0, math.ceil(size[i] / s - 1e-9)) * max(1.0, math.ceil(size[j] / s - 1e-9))
    return total


def acoustic_drives(scene: Scene, command: str, drive: str | None = None) -> tuple[str, ...]:
    """The drives a command solves: ``field`` its --drive; ``forces`` and a coupled ``run``
    the drives of the stresses the effects ask for (``acoustics.drop.DropAcoustics``)."""
    if command == "field":
        return (drive,) if drive else ()
    out = []
    if scene.has("levitation_field") and scene.has("radiation_pressure"):
        out.append("f1")
    if scene.has("rotation_field") and scene.has("reynolds_shear"):
        out.append("f2")
    return tuple(out)


def mps_steps(scene: Scene) -> tuple[float, float, str]:
    """(steps, dt, limiting criterion) of ``run`` from the initial state (module docstring).

    SceneError from ``choose_substeps`` if numerics.mps.time_step exceeds the stability limit."""
    from .fluid.parameters import choose_substeps, parameters_from_scene

    d = scene.drop
    # the largest particle speed relative to the centroid at the start: the initial spin
    umax = math.sqrt(sum(w * w for w in d.initial.spin)) * d.radius
    n_sub, dt, which, _ = choose_substeps(scene, parameters_from_scene(scene), umax)
    intervals = math.ceil(scene.numerics.end_time / scene.numerics.coupling_interval - 1e-9)
    return float(intervals) * n_sub, dt, which


def estimate(scene: Scene, command: str, drive: str | None = None, n_points: int = 0) -> Estimate:
    """The work and memory of ``command`` (validate, field, forces, run) on ``scene``."""
    drives = acoustic_drives(scene, command, drive)
    n_w = wall_source_count(scene) if drives else 0.0
    n_d = float(scene.numerics.dpsm.drop_surface_points) if drives else 0.0
    runs = command in ("run", "validate") and scene.drop.model == "fluid"
    n = particle_count(scene) if runs else 0.0
    steps, dt, which = 0.0, math.nan, ""
    if runs:  # builds nothing: the limits of the initial state
        steps, dt, which = mps_steps(scene)
    parts = []
    if drives:
        parts.append(("numerics.dpsm.wall_source_spacing", 16.0 * (len(drives) + 1) * n_w * n_w))
        parts.append(
            (
                "numerics.dpsm.drop_surface_points",
                16.0 * 3 * n_w * (n_d + 2 * EQUIVALENT_SOURCES) + 32.0 * n_d * n_d,
            )
        )
    if n:
        parts.append(("numerics.mps.particle_spacing", BYTES_PER_PARTICLE * n))
        k = scene.numerics.mps.projection_iterations
        if k:  # the exact projection's Krylov basis and preconditioned vectors (fluid/projection.py)
            parts.append(("numerics.mps.projection_iterations", 8.0 * (2 * k + 1) * n))
    if steps:
        parts.append(("numerics.end_time", BYTES_PER_ROW * steps))
    if n_points:
        parts.append(("--points", 200.0 * n_points))  # 11 output columns and the evaluation's work arrays
    return Estimate(
        particles=n,
        wall_sources=n_w,
        drop_points=n_d,
        drives=drives,
        steps=steps,
        dt=dt,
        criterion=which,
        memory_bytes=BASE_BYTES + sum(v for _, v in parts),
        memory_parts=tuple(parts),
    )


def _knob(name: str, value: float) -> str:
    return f"raise it with --limit {name}=N" if name != "memory_gb" else "raise it with --limit memory_gb=G"


def check(
    scene: Scene, command: str, limits: Limits | None = None, drive: str | None = None, n_points: int = 0
) -> Estimate:
    """The estimate, or SceneError naming the key that drives the first estimate above its limit."""
    limits = limits or Limits()
    # particles first: an absurd spacing must not even reach the step estimate
    if command in ("run", "validate") and scene.drop.model == "fluid":
        n = particle_count(scene)
        if n > limits.particles:
            ratio = scene.drop.radius / scene.numerics.mps.particle_spacing
            raise SceneError(
                "numerics.mps.particle_spacing",
                f"~{n:.3g} MPS particles (radius/spacing = {ratio:.3g}): above the limit "
                f"{limits.particles:.3g} ({_knob('particles', limits.particles)})",
            )
    est = estimate(scene, command, drive, n_points)
    # in this order: each later estimate grows with the earlier ones (rows in memory with steps)
    if est.unknowns > limits.unknowns:
        key = (
            "numerics.dpsm.wall_source_spacing"
            if est.wall_sources >= est.drop_points
            else "numerics.dpsm.drop_surface_points"
        )
        raise SceneError(
            key,
            f"{est.unknowns:.3g} DPSM unknowns ({est.wall_sources:.3g} wall sources + {est.drop_points:.3g} "
            f"drop points): above the limit {limits.unknowns:.3g} ({_knob('unknowns', limits.unknowns)})",
        )
    if est.steps > limits.steps:
        key = _steps_key(scene, est.steps)
        raise SceneError(
            key,
            f"~{est.steps:.3g} MPS steps to numerics.end_time = {scene.numerics.end_time:g} s at dt = "
            f"{est.dt:.3g} s ({est.criterion}): above the limit {limits.steps:.3g} "
            f"({_knob('steps', limits.steps)})",
        )
    if est.memory_bytes > limits.memory_gb * 1e9:
        key = max(est.memory_parts, key=lambda kv: kv[1])[0]
        raise SceneError(
            key,
            f"needs ~{est.memory_bytes / 1e9:.3g} GB of memory: above the limit {limits.memory_gb:g} GB "
            f"({_knob('memory_gb', limits.memory_gb)})",
        )
    return est


# the scene keys that set the number of MPS steps besides the spacing (checked first, as
# particles), with the value each falls back to when it is the culprit: its schema default
STEP_KEYS = (
    "numerics.mps.time_step",
    "numerics.mps.safety_factor",
    "numerics.coupling_interval",
    "numerics.end_time",
)


def _steps_key(scene: Scene, steps: float) -> str:
    """The key whose return to its default value removes the most steps: what to change."""
    best, fewest = STEP_KEYS[-1], steps
    for key in STEP_KEYS:
        candidate = _with_default(scene, key)
        if candidate is scene:
            continue
        n = mps_steps(candidate)[0]
        if n < fewest:
            best, fewest = key, n
    return best


def _with_default(scene: Scene, key: str) -> Scene:
    """The scene with one numerics key at its schema default (the same scene if it is there)."""
    node = schema()
    for part in key.split("."):
        node = node["properties"][part]
    default = node["default"]
    num = scene.numerics
    if key.startswith("numerics.mps."):
        name = key.rsplit(".", 1)[1]
        if getattr(num.mps, name) == default:
            return scene
        return replace(scene, numerics=replace(num, mps=replace(num.mps, **{name: default})))
    name = key.rsplit(".", 1)[1]
    if getattr(num, name) == default:
        return scene
    return replace(scene, numerics=replace(num, **{name: default}))
