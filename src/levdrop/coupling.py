"""The coupled DPSM-MPS run (article Fig. 4): ``run_coupled(scene, out_dir)``.

Every coupling interval (scene.numerics.coupling_interval, the article's 0.2 ms "dt")
the current MPS surface particles define the drop for DPSM; DPSM gives P_rad (eq. 2,
from the f1 field) and tau_R (eqs. 3-4, from the f2 field) on every surface particle;
MPS sub-steps to the next coupling with these values carried on the particles
(``fluid.tractions.HeldTractions``).

DPSM collocation (a measured decision, not the article's): the article puts one DPSM
source a/12 behind EVERY surface particle.  With sources that close the velocity
gradient at a point, which eq. 4 needs, is dominated by the nearest source and the
Reynolds-shear torque comes out ~3x too large (paper/dpsm.md).  Here a well-spread,
deterministic subset of scene.numerics.dpsm.drop_surface_points (288) surface particles
(farthest-point sampling) carries the collocation points, their sources
scene.numerics.dpsm.drop_source_offset (1.5 mean point spacings) behind them along the
MPS outward normals; the solved field is then EVALUATED at all surface particles (a
DPSM field can be evaluated anywhere).  Sources must lie inside the drop: a drop
thinner than about two offsets somewhere gets shorter offsets there
(``source_offsets``); one too thin even for 1/8 of the offset is refused
(``SourcesOutsideDrop``), never solved with sources in the air.

Which acoustic stages run is the scene's ``effects`` (``acoustics.drop.DropAcoustics``):
radiation_pressure -> f1, reynolds_shear -> f2.  Their wall time is recorded per stage
(``levdrop.timing.StageTimer``) and written to metrics.json under "stages".
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from .acoustics.drop import DropAcoustics, SurfaceStresses
from .acoustics.stress import surface_totals
from .geometry import SurfacePoints
from .scene import Scene, SceneError
from .timing import StageTimer

ACOUSTIC_EFFECTS = ("radiation_pressure", "reynolds_shear")
MIN_CLEARANCE = 0.9  # source_offsets
MAX_HALVINGS = 3  # source_offsets: down to 1/8 of the offset where the drop is thin


class SourcesOutsideDrop(SceneError):
    """The drop is too thin somewhere for the DPSM sources behind its surface."""


def farthest_point_subset(points: np.ndarray, n: int) -> np.ndarray:
    """Indices of ``n`` well-spread points (greedy farthest-point sampling), deterministic.

    Starts from the lowest point (smallest z, ties by index) and adds, one at a time,
    the point farthest from those already chosen: the chosen set covers the surface
    with a near-uniform spacing whatever the particle arrangement.  n >= len: all.
    """
    points = np.ascontiguousarray(points, dtype=float)
    m = len(points)
    if n >= m:
        return np.arange(m)
    return np.sort(_farthest_points(points, int(n), int(np.argmin(points[:, 2]))))


@njit(cache=True)
def _farthest_points(points, n, first):
    """The greedy loop of ``farthest_point_subset`` (n passes over the points; a numpy pass
    per chosen point cost ~20 ms of a coupling interval at 1 660 surface particles).  The
    squared distance is summed x, y, z in that order and the first maximum wins, as numpy's
    sum over three components and argmax do: the same subset."""
    m = points.shape[0]
    chosen = np.empty(n, dtype=np.int64)
    dist = np.empty(m)
    chosen[0] = first
    for k in range(m):
        dx = points[k, 0] - points[first, 0]
        dy = points[k, 1] - points[first, 1]
        dz = points[k, 2] - points[first, 2]
        dist[k] = dx * dx + dy * dy + dz * dz
    for i in range(1, n):
        j = 0
        for k in range(1, m):
            if dist[k] > dist[j]:
                j = k
        chosen[i] = j
        for k in range(m):
            dx = points[k, 0] - points[j, 0]
            dy = points[k, 1] - points[j, 1]
            dz = points[k, 2] - points[j, 2]
            d2 = dx * dx + dy * dy + dz * dz
            if d2 < dist[k]:
                dist[k] = d2
    return chosen


def _source_clearance(surface: SurfacePoints, subset: np.ndarray, offset: np.ndarray):
    """(clearance = distance to the nearest surface particle / offset, True where the source
    is on the air side of that particle) for sources ``offset`` behind the subset."""
    src = surface.points[subset] - offset[:, None] * surface.normals[subset]
    dist, near = cKDTree(surface.points).query(src)
    side = np.einsum("ij,ij->i", src - surface.points[near], surface.normals[near])
    return dist / offset, side > 0.0


def source_offsets(surface: SurfacePoints, subset: np.ndarray, offset: float) -> tuple[np.ndarray, dict]:
    """Per-point DPSM source offsets that keep every source inside the drop.

    A source ``offset`` behind point i along its outward normal is inside a smooth drop
    whose local thickness exceeds ~2 offsets; then its nearest surface particle is at a
    distance close to ``offset`` (its own particle, exactly ``offset`` away, is the
    nearest on a convex drop) and the source is behind (against the normal of) that
    particle.  A source fails when another surface particle is closer than MIN_CLEARANCE
    = 0.9 offsets (in a layer of thickness 2h a source at depth d has clearance
    min(d, 2h - d)/d: 0.9 refuses sources more than ~5 % past the mid-surface) or when
    it lies on the air side of its nearest particle.

    Where the drop is thin (a strongly flattened or dimpled drop: the a = 1.3 mm case
    flattens to H ~ 1.5) the offset of the failing points only is halved, up to
    MAX_HALVINGS times; sources closer to their point make the local field less smooth
    (paper/dpsm.md: at 0.4 spacings the torque is 0.65x), but the thin parts are the
    poles, where the shear's lever arm sin(theta) is small.  A drop too thin even then is
    refused (``SourcesOutsideDrop``), never solved with sources in the air.  Returns the
    offsets and a record: the smallest clearance, how many points were shortened, the
    smallest offset.
    """
    off = np.full(len(subset), float(offset))
    for _ in range(MAX_HALVINGS + 1):
        clearance, air_side = _source_clearance(surface, subset, off)
        bad = (clearance < MIN_CLEARANCE) | air_side
        if not bad.any():
            return off, {
                "min_clearance": float(clearance.min()),
                "n_shortened": int(np.sum(off < offset)),
                "min_offset": float(off.min()),
            }
        if off[bad].min() <= offset * 0.5**MAX_HALVINGS * (1 + 1e-12):
            break
        off[bad] *= 0.5
    i = int(np.flatnonzero(bad)[0])
    raise SourcesOutsideDrop(
        "numerics.dpsm.drop_source_offset",
        f"even {off[i]:.3g} m ({offset:g} m halved {MAX_HALVINGS} times) puts {int(bad.sum())} DPSM "
        "source(s) outside "
        f"or across the drop (e.g. behind surface point {tuple(np.round(surface.points[subset][i], 6))}): "
        "the drop is "
        f"thinner than ~2 offsets there; use fewer drop_surface_points or a smaller offset",
    )


class AcousticTractions:
    """Traction provider of the coupled run: P_rad and tau_R on the MPS surface particles.

    ``provider(t, surface) -> (prad (Ns,), tau (Ns, 3))`` in Pa (``fluid.tractions``),
    ``hold`` = coupling interval so ``run_scene`` calls it once per interval.  Walls are
    factorised once per drive (on the first call); each call re-solves the drop part.
    ``history`` holds one record per call (t, net force and torque of the evaluated
    stresses, collocation subset size, smallest source clearance).
    """

    def __init__(self, scene: Scene, timer: StageTimer | None = None):
        if not any(scene.has(e) for e in ACOUSTIC_EFFECTS):
            raise SceneError("effects", "the coupled provider needs radiation_pressure and/or reynolds_shear")
        self.scene = scene
        self.timer = timer or StageTimer()
        self.acoustics = DropAcoustics(scene, self.timer)
        self.hold = scene.numerics.coupling_interval
        self.n_collocation = scene.numerics.dpsm.drop_surface_points
        self.offset = scene.numerics.dpsm.drop_source_offset
        self.history: list[dict] = []

    def collocation(self, surface: SurfacePoints) -> tuple[SurfacePoints, np.ndarray, np.ndarray, dict]:
        """The DPSM drop: a spread subset of the surface particles (module docstring)."""
        with self.timer.stage("collocation_subset"):
            idx = farthest_point_subset(surface.points, self.n_collocation)
            offsets, info = source_offsets(surface, idx, self.offset)
            # equal area elements; DPSM collocates u_n = 0 at points, areas only label the set
            total = float(np.sum(surface.areas))
            sub = SurfacePoints(
                surface.points[idx],
                surface.normals[idx],
                np.full(len(idx), total / len(idx)),
                np.full(len(idx), -1),
            )
        return sub, idx, offsets, info

    def stresses(self, surface: SurfacePoints) -> tuple[SurfaceStresses, dict]:
        """Solve the needed drives on the collocation subset; P_rad and tau_R at ALL points of ``surface``."""
        sub, idx, offsets, info = self.collocation(surface)
        st = self.acoustics.stresses(surface, collocation=sub, source_offset=offsets)
        info.update(n_collocation=len(idx), n_surface=len(surface))
        return st, info

    def carried_state(self) -> dict[str, np.ndarray]:
        """What a snapshot carries for an exact resume (``fluid.resume``): the centre and ball of
        each drive's drop-wall expansion (``DPSMSolver.expansion_state``)."""
        out = {}
        for name, solver in self.acoustics.solvers.items():
            state = solver.expansion_state()
            if state is not None:
                out[f"dpsm_expansion_{name}"] = state
        return out

    def restore_carried_state(self, arrays) -> None:
        for name in self.acoustics.needed_drives:
            key = f"dpsm_expansion_{name}"
            if key in arrays:
                with self.timer.stage(f"dpsm_walls_{name}"):
                    solver = self.acoustics.solver(name)
                solver.restore_expansion(arrays[key])

    def __call__(self, t: float, surface: SurfacePoints):
        st, info = self.stresses(surface)
        if not (np.all(np.isfinite(st.prad)) and np.all(np.isfinite(st.tau))):
            raise FloatingPointError(f"non-finite acoustic stresses at t = {t:.6g} s")
        centre = (surface.areas[:, None] * surface.points).sum(axis=0) / surface.areas.sum()
        tot = st.totals(centre)
        # the Reynolds-shear torque alone: the P_rad part of the torque is not physical
        # (P_rad n is normal; its torque comes only from the ~0.1 degree noise of the MPS
        # normals) and is not what MPS applies (P_rad enters as a Dirichlet pressure)
        shear = surface_totals(
            surface.points, surface.normals, surface.areas, np.zeros(len(surface)), st.tau, centre
        )
        self.history.append(
            {
                "t": float(t),
                "force": tot["force"].tolist(),
                "torque": tot["torque"].tolist(),
                "shear_torque": shear["torque"].tolist(),
                **info,
            }
        )
        return st.prad, st.tau


def has_acoustic_effects(scene: Scene) -> bool:
    return any(scene.has(e) for e in ACOUSTIC_EFFECTS)


def run_coupled(scene: Scene, out_dir, resume: bool = False, progress: bool = True) -> dict:
    """Run the scene: coupled DPSM-MPS when it lists radiation_pressure / reynolds_shear,
    plain MPS otherwise.  Writes run_scene's outputs; metrics.json gains "stages" (wall
    time and calls per acoustic stage), "coupling" (cost per coupling interval) and
    "acoustic_history" (net acoustic force and torque at every coupling).  Returns the metrics.
    """
    from .fluid.run import check_runnable, run_scene

    out = Path(out_dir)
    check_runnable(scene)  # before any DPSM work
    if not has_acoustic_effects(scene):
        return run_scene(scene, out, resume=resume, progress=progress)
    timer = StageTimer()
    provider = AcousticTractions(scene, timer)
    t0 = time.perf_counter()

    def coupled_metrics(metrics: dict) -> dict:
        """run_scene's metrics with the acoustic stages and the cost per coupling interval,
        added before metrics.json is written (once, as the last output of the run)."""
        wall = time.perf_counter() - t0
        stages = timer.as_dict()
        n_coupling = len(provider.history)
        walls = sum(v["seconds"] for k, v in stages.items() if k.startswith("dpsm_walls_"))
        resolve = sum(
            v["seconds"] for k, v in stages.items() if k.startswith("dpsm_drop_") or k == "collocation_subset"
        )
        stress = sum(v["seconds"] for k, v in stages.items() if k in ("radiation_pressure", "reynolds_shear"))
        mps = max(wall - walls - resolve - stress, 0.0)
        # the expansion builds (once per ball, inside the first re-solve) are a fixed cost like
        # the walls': reported apart so that the per-interval re-solve is the recurring cost
        builds = provider.acoustics.expansion_build_seconds
        resolve -= builds
        per = (lambda x: x / n_coupling) if n_coupling else (lambda x: math.nan)
        metrics["stages"] = {**stages, **metrics.get("stages", {})}
        metrics["coupling"] = {
            "interval": scene.numerics.coupling_interval,
            "n_coupling": n_coupling,
            "drives": provider.acoustics.needed_drives,
            "wall_factorisation_seconds": walls,
            "expansion_build_seconds": builds,
            "per_interval_seconds": {
                "dpsm_resolve": per(resolve),
                "stresses": per(stress),
                "mps_substeps": per(mps),
            },
            "solver_reuse": {
                name: {
                    "wall_factorisations": sv.wall_factorisations,
                    "wall_cache_loads": sv.wall_cache_loads,
                    "expansion_builds": sv.expansion_builds,
                }
                for name, sv in provider.acoustics.solvers.items()
            },
            "n_collocation": provider.n_collocation,
            "drop_source_offset": provider.offset,
            "min_source_clearance": min((h["min_clearance"] for h in provider.history), default=math.nan),
        }
        metrics["acoustic_history"] = provider.history
        return metrics

    return run_scene(
        scene, out, resume=resume, tractions=provider, progress=progress, finish_metrics=coupled_metrics
    )
