"""DPSM: the sound field in the box, with or without the drop (article eqs. 5-7).

Every boundary point x_i (normal n_i into the medium) carries one point source
r_s behind it (Placko & Kundu 2007).  The square system

    sum_s M_u[i, s] A_s = V_i                                               (eq. 7)

(M_u = normal velocity of a unit source, eq. 6) prescribes the face velocity on a
vibrating face and u_n = 0 on rigid walls and on the acoustically rigid drop.

Structure of the solve, so that the coupled run re-solves cheaply (the walls never move):

* walls (W): M_WW is assembled (numba, ``green``) and LU-factorised ONCE per solver;
  the empty-box response of each face to unit normal velocity is one more
  right-hand side, cached per face.  A drive scales each face by the rule of
  ``field.face_scale`` (empty box, that face alone): V_f = target e^{j phase} / mode coefficient.
* drop (D): block elimination of the wall unknowns (Schur complement on the drop)

      A_W = A_W0 - M_WW^{-1} M_WD A_D,    (M_DD - M_DW M_WW^{-1} M_WD) A_D = -M_DW A_W0,

  with A_W0 the empty-box wall strengths.  The expensive factor M_WW^{-1} M_WD
  (n_D right-hand sides through the wall LU, 8 n_W^2 n_D flops) is compressed with
  equivalent sources (kernel-independent FMM, Ying, Biros & Zorin, J. Comput. Phys.
  196, 591, 2004): the field that the drop's sources radiate onto the walls is
  reproduced by P equivalent sources on a sphere R_e around a fixed expansion centre,
  fitted on a check sphere R_c > R_e by truncated-SVD least squares,

      M_WD ~= M_WE Q,   Q = pinv(G(check, equiv)) G(check, drop sources),

  which is exact up to the fit error everywhere outside the check sphere (uniqueness of
  the exterior Dirichlet problem).  Z = M_WW^{-1} M_WE (P right-hand sides) is computed
  once per expansion centre; a re-solve with a moved or deformed drop then costs
  O(n_D n_W P + n_D^3) and never touches the wall factorisation.  When the drop's
  sources leave the expansion ball the expansion is rebuilt about a new centre.

  The walls' part of the field is regular inside the ball (its sources lie behind the
  walls), so it is also kept as a LOCAL expansion (the incoming half of the same FMM
  scheme): P_L sources on a sphere R_L outside the ball reproduce it on a check sphere
  R_i that encloses every drop point the ball allows (uniqueness of the interior
  Dirichlet problem; k R_i << pi, far from an interior eigenvalue).  The empty box's
  field gives coefficients c0 = fit_L G(check_i, W) A_W0 and the walls' reaction to
  the drop's equivalent sources W = fit_L G(check_i, W) Z (P_L x P, once per
  expansion), so that a re-solve needs no wall row at the drop:

      M_DW Z ~= M_DL W,   M_DW A_W0 ~= M_DL c0,

  and the solved field is evaluated at points inside R_i from P_L + n_D sources
  (``DPSMField.local``) instead of n_W + n_D: a coupled interval's stresses at ~1 700
  surface particles cost 1/5 of the sum over the walls.  Measured error against the
  sum over every source: ~1e-9 of max |p|, |u|, |grad u| (paper/dpsm.md section 6).

Methods: ``"compressed"`` (default, above), ``"schur"`` (exact Schur complement with
the cached wall LU: the fallback when the drop is too close to a wall for the
expansion), ``"direct"`` (assemble and factorise the whole [walls + drop] system:
the reference).

Conditioning: after the LU, LAPACK zgecon gives a 1-norm estimate of the condition
number of the column-equilibrated matrix (each column scaled to a unit diagonal, so
the wall and drop sources, 3.15 mm and 0.083 mm behind their points, are comparable).
Above ``COND_LIMIT`` = 1/(1e3 eps) ~ 4.5e12 the solve raises a SceneError naming the
setting to change instead of returning a field that has lost all its digits.
"""

from __future__ import annotations

import contextlib
import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from ..geometry import SurfacePoints, box_surface, face_axis_sign, fibonacci_sphere, sphere_surface
from ..scene import FACES, Box, DPSMNumerics, Drive, Medium, Scene, SceneError
from ..threads import lapack_identity, serial_blas
from . import green
from .field import face_scale, mode_coefficient
from .wall_cache import WallCache, from_environment, wall_key

COND_LIMIT = 1.0 / (np.finfo(float).eps * 1e3)  # ~4.5e12: <= ~1e-3 relative error left
# Wall conditions are imposed on the mean normal velocity over q x q midpoint sub-points of
# each cell (q = 1: the article's point collocation).  q = 2 removes the lattice-ripple
# admittance error exp(-2 pi r_s / h) at ~2x the assembly cost (paper/dpsm.md).
POINTS_PER_CELL = 2
RESONANCE_BAND = 1e-2  # lossless drives this close to a 1D cavity mode are flagged


METHODS = ("compressed", "schur", "direct")
# the local expansion's check sphere stays below this k R (the ball's first Dirichlet eigenvalue
# is k R = pi, where the interior fit loses uniqueness; 2 keeps a margin of 1.5 in k R)
LOCAL_KR_LIMIT = 2.0


class DPSMResonanceWarning(RuntimeWarning):
    """A lossless drive sits on a cavity resonance: the field is finite but not physical."""


# ----------------------------------------------------------------------------- helpers
def _equilibrated_lu(M: np.ndarray):
    """LU of M D, D = diag(1/|M_ii|) (column equilibration), in place; (lu, piv, d, cond).

    Column scaling does not change the solution (A = D y) nor the pivots of partial
    pivoting; it makes the condition estimate meaningful when sources sit at very
    different distances behind their points.  cond is the LAPACK zgecon 1-norm estimate.
    """
    d = 1.0 / np.abs(np.diagonal(M))
    M *= d[np.newaxis, :]
    anorm = float(np.abs(M).sum(axis=0).max())
    lu, piv = sla.lu_factor(M, overwrite_a=True, check_finite=False)
    rcond, info = lapack.zgecon(lu, anorm, norm="1")
    cond = math.inf if (info != 0 or rcond == 0 or not np.isfinite(rcond)) else 1.0 / rcond
    return lu, piv, d, cond


def _lu_solve(fact, rhs: np.ndarray) -> np.ndarray:
    lu, piv, d, _ = fact
    y = sla.lu_solve((lu, piv), rhs, check_finite=False)
    return d[:, np.newaxis] * y if y.ndim == 2 else d * y


def cavity_modes_near(
    box: Box, sound_speed: float, frequency: float, n: int = 3
) -> list[tuple[float, tuple[int, int, int]]]:
    """The n rigid-box modes f_lmn = (c/2) sqrt(sum (l_a/L_a)^2) closest to ``frequency``."""
    L = np.asarray(box.size)
    top = np.ceil(2 * frequency * 1.2 * L / sound_speed).astype(int) + 1
    idx = np.stack(np.meshgrid(*[np.arange(t + 1) for t in top], indexing="ij"), -1).reshape(-1, 3)
    idx = idx[idx.sum(axis=1) > 0]
    f = 0.5 * sound_speed * np.sqrt(((idx / L) ** 2).sum(axis=1))
    order = np.argsort(np.abs(f - frequency))[:n]
    return [(float(f[i]), tuple(int(v) for v in idx[i])) for i in order]


def _ill_conditioned(
    what: str, cond: float, box: Box, medium: Medium, frequency: float, numerics: DPSMNumerics
) -> SceneError:
    """The one-line error for a system that would return digits of noise."""
    f_mode, lmn = cavity_modes_near(box, medium.sound_speed, frequency, 1)[0]
    detune = abs(frequency - f_mode) / f_mode
    head = (
        f"the DPSM {what} at {frequency:g} Hz is singular to working precision (condition estimate "
        f"{cond:.3g} > {COND_LIMIT:.3g})"
    )
    if medium.loss_factor < 1e-6 or detune < 3 * max(medium.loss_factor, 1e-6):
        return SceneError(
            "medium.loss_factor",
            f"{head}: the drive sits on the lossless cavity resonance {lmn} at {f_mode:.6g} Hz "
            f"(detuning {detune:.2e}); use loss_factor > 0 (e.g. 1e-3)",
        )
    if what.startswith("drop"):
        return SceneError(
            "numerics.dpsm.drop_source_offset",
            f"{head}: the drop's sources are too far behind its points for their spacing (offset "
            f"{numerics.drop_source_offset:g} m, {numerics.drop_surface_points} points); reduce "
            "drop_source_offset",
        )
    return SceneError(
        "numerics.dpsm.wall_source_offset",
        f"{head}: sources too far behind their points for this spacing (offset "
        f"{numerics.wall_source_offset:g} m, "
        f"spacing {numerics.wall_source_spacing:g} m); reduce wall_source_offset or increase "
        "wall_source_spacing",
    )


def wall_cell_tangents(box: Box, wall: SurfacePoints, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Edge vectors (t_u, t_v) of the cell of every wall point (the grid of
    ``geometry.face_points``: n = ceil(size / spacing) cells per edge)."""
    tu = np.zeros((len(wall), 3))
    tv = np.zeros((len(wall), 3))
    for fi, face in enumerate(FACES):
        ax, _ = face_axis_sign(face)
        u, v = [i for i in range(3) if i != ax]
        m = wall.label == fi
        tu[m, u] = box.size[u] / max(1, math.ceil(box.size[u] / spacing - 1e-9))
        tv[m, v] = box.size[v] / max(1, math.ceil(box.size[v] / spacing - 1e-9))
    if not np.allclose(np.linalg.norm(np.cross(tu, tv), axis=1), wall.areas, rtol=1e-12):
        raise ValueError("wall cells do not match geometry.face_points (cell areas differ)")
    return tu, tv


# ------------------------------------------------------------------------------- field
class DPSMField:
    """A solved DPSM field (implements ``field.AcousticField``).

    p, u and grad u anywhere are sums over all sources (eqs. 5-6), never a matrix.
    ``strengths`` holds the wall sources first, then the drop's.  ``local`` (a compressed
    solve's ``LocalField``, else None): the same field inside a ball about the drop from
    far fewer sources; a set of points that lies wholly inside it is evaluated there.
    """

    def __init__(
        self,
        *,
        omega: float,
        k: complex,
        rho0: float,
        wall_sources: np.ndarray,
        drop_sources: np.ndarray,
        strengths: np.ndarray,
        face_velocities: Mapping[str, complex],
        condition_number: float,
        condition_numbers: Mapping[str, float],
        collocation: SurfacePoints,
        prescribed: np.ndarray,
        method: str,
        cell_tangents: tuple[np.ndarray, np.ndarray] | None = None,
        points_per_cell: int = 1,
        timings: Mapping[str, float] | None = None,
        local: "LocalField | None" = None,
    ):
        self.omega = float(omega)
        self.k = complex(k)
        self.rho0 = float(rho0)
        self.wall_sources = wall_sources
        self.drop_sources = drop_sources
        self.sources = np.ascontiguousarray(np.concatenate([wall_sources, drop_sources]))
        self.strengths = np.ascontiguousarray(strengths, dtype=complex)
        self.face_velocities = dict(face_velocities)
        self.condition_number = float(condition_number)
        self.condition_numbers = dict(condition_numbers)
        self.collocation = collocation
        self.prescribed = prescribed
        self.method = method
        n = len(collocation)
        self.cell_tangents = (
            cell_tangents if cell_tangents is not None else (np.zeros((n, 3)), np.zeros((n, 3)))
        )
        self.points_per_cell = int(points_per_cell)
        self.timings = dict(timings or {})
        self._residual: float | None = None
        self.warnings: list[str] = []  # resonance flags (DPSMSolver.resonance_warnings)
        if len(self.strengths) != len(self.sources):
            raise ValueError("one strength per source")
        self.local = local

    def _sources_for(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(sources, strengths) that represent the field at ``points``: the local expansion's
        when every point lies inside its ball, else all the sources."""
        loc = self.local
        if loc is not None and loc.contains(points):
            return loc.sources, loc.strengths
        return self.sources, self.strengths

    @property
    def wall_strengths(self) -> np.ndarray:
        return self.strengths[: len(self.wall_sources)]

    @property
    def drop_strengths(self) -> np.ndarray:
        return self.strengths[len(self.wall_sources) :]

    @staticmethod
    def _finite(values: np.ndarray) -> np.ndarray:
        if not np.all(np.isfinite(values)):
            raise ValueError(
                "DPSM field evaluated on a source point (r = 0): evaluate in the medium, not on a source"
            )
        return values

    def pressure(self, points: np.ndarray) -> np.ndarray:
        src, a = self._sources_for(points)
        return self._finite(green.pressure(points, src, a, self.k))

    def velocity(self, points: np.ndarray) -> np.ndarray:
        src, a = self._sources_for(points)
        return self._finite(green.velocity(points, src, a, self.k, self.omega, self.rho0))

    def velocity_gradient(self, points: np.ndarray) -> np.ndarray:
        src, a = self._sources_for(points)
        return self._finite(green.velocity_gradient(points, src, a, self.k, self.omega, self.rho0))

    def pressure_and_velocity(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(pressure, velocity) at ``points`` in one pass over the sources (``stress``)."""
        src, a = self._sources_for(points)
        p, u = green.pressure_and_velocity(points, src, a, self.k, self.omega, self.rho0)
        return self._finite(p), self._finite(u)

    def velocity_and_gradient(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(velocity, velocity gradient) at ``points`` in one pass over the sources (``stress``)."""
        src, a = self._sources_for(points)
        u, g = green.velocity_and_gradient(points, src, a, self.k, self.omega, self.rho0)
        return self._finite(u), self._finite(g)

    def normal_velocity_error(self, points_per_cell: int | None = None) -> np.ndarray:
        """u_n - V at every collocation point (walls, then drop), exact kernel.

        Each row is the condition the solver imposed: u_n averaged over the q x q midpoint
        sub-points of the wall cells (q = ``points_per_cell``, 1 = at the point itself; the
        drop's rows are always point values).  Pass points_per_cell to measure it otherwise.
        """
        q = self.points_per_cell if points_per_cell is None else int(points_per_cell)
        tu, tv = self.cell_tangents
        un = np.zeros(len(self.collocation), complex)
        for a in range(q):
            for b in range(q):
                fa, fb = (a + 0.5) / q - 0.5, (b + 0.5) / q - 0.5
                u = self.velocity(self.collocation.points + fa * tu + fb * tv)
                un += np.einsum("ia,ia->i", u, self.collocation.normals)
        return un / (q * q) - self.prescribed

    @property
    def residual(self) -> float:
        """max_i |u_n(x_i) - V_i| / max_i |V_i|: how well eq. 7 holds (computed once, lazily).

        For ``method="compressed"`` this includes the compression error, since u_n is
        re-evaluated with the exact kernel from all sources.
        """
        if self._residual is None:
            err = self.normal_velocity_error()
            self._residual = float(np.max(np.abs(err)) / np.max(np.abs(self.prescribed)))
        return self._residual


# ------------------------------------------------------------------------- expansion
@dataclass(frozen=True)
class Compression:
    """Equivalent-source compression of the drop -> wall interaction (module docstring).

    When an expansion is built, its centre is the centroid of the drop's sources and its
    ball radius R_b = ``ball_factor`` x their largest distance from it: the drop may move
    or deform within that ball before the expansion is rebuilt.  ``n_equivalent``
    sources lie on the sphere ``equivalent_ratio * R_b`` and 2 n_equivalent check points
    on ``check_ratio * R_b`` (Fibonacci lattices); every wall point must be farther than
    ``wall_clearance`` x the check radius, else the exact Schur complement is used.
    Defaults: relative error ~1e-10 against the direct solve (measured, paper/dpsm.md).
    """

    n_equivalent: int = 192
    ball_factor: float = 2.0
    equivalent_ratio: float = 1.2
    check_ratio: float = 2.5
    rcond: float = 1e-13  # relative SVD truncation of the least-squares fit
    wall_clearance: float = 1.5
    # the local (incoming) expansion of the walls' field inside the ball (module docstring):
    # n_local sources on local_source_ratio * R_b, fitted on 2 n_local check points on
    # local_check_ratio * R_b.  The check sphere encloses every drop point the ball allows
    # (sources within R_b, points one drop_source_offset outside them, ~0.25 R_b); the
    # sources stay inside the wall clearance (1.5 check_ratio R_b = 3.75 R_b).  Measured
    # against the sum over every source at 1 660 points on the a = 1 mm drop, at rest and
    # moved 0.5 mm inside the ball (max error over p, u, grad u / their max; f1, f2):
    # 192 sources, check 1.25 R_b, sources 3.5 R_b: 2e-7; 300 the same: 2e-8; 300, check
    # 1.5 R_b: 5e-9 (the drop's u_n = 0 then holds to 6e-10 of max |u|, exact kernel).
    n_local: int = 300
    local_check_ratio: float = 1.5
    local_source_ratio: float = 3.5


@dataclass(frozen=True)
class LocalField:
    """A field inside the ball |x - centre| <= radius from the sources ``sources`` with
    ``strengths`` (the local expansion of the walls' part and the drop's own sources)."""

    centre: np.ndarray
    radius: float
    sources: np.ndarray
    strengths: np.ndarray

    def contains(self, points: np.ndarray) -> bool:
        return _inside(np.atleast_2d(np.asarray(points, float)), self.centre, self.radius)


@dataclass
class _Expansion:
    centre: np.ndarray
    ball_radius: float
    equivalent: np.ndarray  # (P, 3)
    check: np.ndarray  # (Nc, 3)
    fit: np.ndarray  # (P, Nc) truncated-SVD pseudo-inverse of G(check, equivalent)
    Z: np.ndarray  # (n_W, P) = M_WW^{-1} M_WE
    rank: int
    # the local expansion (None, radius 0, where k R_i > LOCAL_KR_LIMIT): it holds for points
    # within local_radius of the centre
    local_radius: float
    local_sources: np.ndarray | None  # (P_L, 3)
    local_check: np.ndarray | None  # (2 P_L, 3)
    local_fit: np.ndarray | None  # (P_L, 2 P_L) pseudo-inverse of G(local_check, local_sources)
    W: np.ndarray | None  # (P_L, P): local coefficients of the walls' reaction to each equivalent source

    incident: dict = field(default_factory=dict)  # face velocities -> local coefficients of A_W0

    def incident_coefficients(self, velocities, wall_sources: np.ndarray, A0: np.ndarray, k) -> np.ndarray:
        """Local coefficients (P_L,) of the empty box's field A0 (a function of the face
        ``velocities`` alone: computed once per drive and expansion)."""
        key = tuple(sorted(velocities.items()))
        if key not in self.incident:
            self.incident[key] = self.local_fit @ green.pressure(self.local_check, wall_sources, A0, k)
        return self.incident[key]


def _pseudo_inverse(G: np.ndarray, rcond: float) -> tuple[np.ndarray, int]:
    """Truncated-SVD pseudo-inverse of G (singular values below rcond times the largest
    dropped) and its rank: the least-squares fit of equivalent sources to check values."""
    U, s, Vh = np.linalg.svd(G, full_matrices=False)
    rank = int(np.sum(s > rcond * s[0]))
    return (Vh[:rank].conj().T / s[:rank]) @ U[:, :rank].conj().T, rank


def _inside(points: np.ndarray, centre: np.ndarray, radius: float) -> bool:
    return bool(np.all(np.sum((points - centre) ** 2, axis=1) <= radius * radius))


# ---------------------------------------------------------------------------- solver
class DPSMSolver:
    """DPSM in the box at one frequency; the wall system is factorised once.

    Parameters are the scene's objects: ``box`` (geometry), ``medium`` (k, rho0),
    ``frequency`` (Hz) and ``dpsm_numerics`` (wall_source_spacing, wall_source_offset,
    drop_source_offset).  Counters ``wall_factorisations`` and ``expansion_builds`` show
    what a re-solve re-used (``expansion_build_seconds``: the builds' summed wall time).
    """

    def __init__(
        self,
        box: Box,
        medium: Medium,
        frequency: float,
        dpsm_numerics: DPSMNumerics,
        compression: Compression = Compression(),
        points_per_cell: int = POINTS_PER_CELL,
        cache: WallCache | None = None,
    ):
        if not frequency > 0:
            raise ValueError(f"frequency must be > 0 Hz (got {frequency!r})")
        self.box = box
        self.medium = medium
        self.frequency = float(frequency)
        self.numerics = dpsm_numerics
        self.compression = compression
        self.omega = 2 * math.pi * self.frequency
        self.k = medium.wavenumber(self.frequency)
        self.rho0 = medium.density
        self.wall = box_surface(box, dpsm_numerics.wall_source_spacing)
        self.wall_sources = np.ascontiguousarray(self.wall.sources_behind(dpsm_numerics.wall_source_offset))
        if int(points_per_cell) != points_per_cell or points_per_cell < 1:
            raise ValueError(f"points_per_cell must be an integer >= 1 (got {points_per_cell!r})")
        self.points_per_cell = int(points_per_cell)
        self.wall_tangents = wall_cell_tangents(box, self.wall, dpsm_numerics.wall_source_spacing)
        self.cache = cache
        self.wall_factorisations = 0
        self.wall_cache_loads = 0
        self.expansion_builds = 0
        self.expansion_build_seconds = 0.0  # summed over every build (a run reports it apart)
        self.timings: dict[str, float] = {}
        self._unit: dict[str, tuple[np.ndarray, float]] = {}
        self._face_velocities: dict[Drive, dict[str, complex]] = {}
        self._expansion: _Expansion | None = None
        self._factorise_walls()

    @property
    def n_wall(self) -> int:
        return len(self.wall)

    # ----------------------------------------------------------------- walls
    def _factorise_walls(self) -> None:
        """M_WW's LU, from the wall cache when one is given and holds it (``wall_cache``)."""
        t0 = time.perf_counter()
        key = None
        lapack = lapack_identity() if self.cache is not None else None
        if lapack is not None:
            tu, tv = self.wall_tangents
            key = wall_key(
                {
                    "points": self.wall.points,
                    "normals": self.wall.normals,
                    "tu": tu,
                    "tv": tv,
                    "sources": self.wall_sources,
                },
                {
                    "k": self.k,
                    "omega": self.omega,
                    "rho0": self.rho0,
                    "points_per_cell": self.points_per_cell,
                },
                lapack,
            )
            fact = self.cache.load(key, self.n_wall)
            if fact is not None:
                self._wall_lu = fact
                self.wall_cache_loads += 1
                self.condition_number = fact[3]
                self.timings.update(wall_cache_load=time.perf_counter() - t0)
                return
        M = self._wall_rows(self.wall_sources)
        t1 = time.perf_counter()
        self._wall_lu = _equilibrated_lu(M)
        del M  # overwritten by its LU factors
        t2 = time.perf_counter()
        self.wall_factorisations += 1
        self.condition_number = self._wall_lu[3]
        self.timings.update(wall_assembly=t1 - t0, wall_factorisation=t2 - t1)
        if key is not None:
            self.cache.store(key, self._wall_lu)

    def _wall_rows(self, sources: np.ndarray) -> np.ndarray:
        """Rows of the wall conditions for ``sources``: cell-averaged normal velocity."""
        tu, tv = self.wall_tangents
        return green.cell_averaged_normal_velocity_matrix(
            self.wall.points,
            self.wall.normals,
            tu,
            tv,
            self.points_per_cell,
            sources,
            self.k,
            self.omega,
            self.rho0,
        )

    def _check_walls(self) -> None:
        c = self.condition_number
        if not (c <= COND_LIMIT):
            raise _ill_conditioned("wall system", c, self.box, self.medium, self.frequency, self.numerics)

    def face_mask(self, face: str) -> np.ndarray:
        return self.wall.label == FACES.index(face)

    def unit_response(self, face: str) -> tuple[np.ndarray, complex, "DPSMField"]:
        """Empty-box wall strengths for unit normal velocity on ``face`` (0 elsewhere), and
        the complex mode coefficient it produces (``field.mode_coefficient``), and the field.
        Cached per face."""
        if face not in FACES:
            raise ValueError(f"unknown face {face!r}; allowed: {', '.join(FACES)}")
        if face not in self._unit:
            self._check_walls()
            todo = [f for f in FACES if f not in self._unit]  # all faces: one multi-RHS solve
            rhs = np.zeros((self.n_wall, len(todo)), complex, order="F")
            for j, f in enumerate(todo):
                rhs[self.face_mask(f), j] = 1.0
            A = _lu_solve(self._wall_lu, rhs)
            for j, f in enumerate(todo):
                a = np.ascontiguousarray(A[:, j])
                if not np.all(np.isfinite(a)):
                    raise ValueError(
                        f"DPSM unit response of face {f} is not finite (condition "
                        f"{self.condition_number:.3g})"
                    )
                unit = self._field(a, np.zeros((0, 3)), {f: 1.0}, rhs[:, j], None, "empty", {})
                self._unit[f] = (a, mode_coefficient(unit, self.box, f), unit)
        return self._unit[face]

    def face_velocities(self, drive: Drive) -> dict[str, complex]:
        """Normal velocity (into the box) of each face of ``drive`` (``field.face_scale``)."""
        if not math.isclose(drive.frequency, self.frequency, rel_tol=1e-12):
            raise ValueError(
                f"drive {drive.name!r} is at {drive.frequency:g} Hz but this solver at {self.frequency:g} Hz"
            )
        # cached per drive (a frozen scene object): the empty box's mode coefficient of a face
        # costs a field evaluation, and a coupled run asks for the same drive every interval
        if drive not in self._face_velocities:
            self._face_velocities[drive] = {
                fd.face: face_scale(self.unit_response(fd.face)[2], self.box, fd) for fd in drive.faces
            }
        return dict(self._face_velocities[drive])

    def _empty(self, velocities: Mapping[str, complex]) -> tuple[np.ndarray, np.ndarray]:
        A = np.zeros(self.n_wall, complex)
        V = np.zeros(self.n_wall, complex)
        for f, v in velocities.items():
            A += v * self.unit_response(f)[0]
            V[self.face_mask(f)] = v
        return A, V

    def _field(
        self, strengths, drop_sources, velocities, prescribed, drop, method, conds, timings=None, local=None
    ) -> DPSMField:
        colloc = self.wall if drop is None else SurfacePoints.concatenate([self.wall, drop])
        tu, tv = self.wall_tangents
        if drop is not None:
            tu = np.concatenate([tu, np.zeros((len(drop), 3))])
            tv = np.concatenate([tv, np.zeros((len(drop), 3))])
        conds = {"walls": self.condition_number, **conds}
        return DPSMField(
            omega=self.omega,
            k=self.k,
            rho0=self.rho0,
            wall_sources=self.wall_sources,
            drop_sources=np.asarray(drop_sources, float).reshape(-1, 3),
            strengths=strengths,
            face_velocities=velocities,
            condition_number=max(conds.values()),
            condition_numbers=conds,
            collocation=colloc,
            prescribed=np.asarray(prescribed, complex),
            method=method,
            timings=timings,
            cell_tangents=(tu, tv),
            points_per_cell=self.points_per_cell,
            local=local,
        )

    # ----------------------------------------------------------------- solve
    def solve(
        self,
        drive: Drive,
        drop: SurfacePoints | None = None,
        drop_source_offset=None,
        method: str = "compressed",
    ) -> DPSMField:
        """The field of ``drive``; with ``drop`` (points + outward normals) an acoustically
        rigid drop (u_n = 0) whose sources sit ``drop_source_offset`` behind its points
        (scalar or one per point; default numerics.drop_source_offset).

        method: "compressed" (default), "schur" or "direct" (module docstring).  The face
        velocities are always those of the empty box (``face_velocities``).
        """
        if method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)} (got {method!r})")
        self._check_walls()
        velocities = self.face_velocities(drive)
        A0, V_W = self._empty(velocities)
        if drop is None:
            return self._checked(self._field(A0, np.zeros((0, 3)), velocities, V_W, None, "empty", {}))
        drop_sources = self._drop_sources(drop, drop_source_offset)
        if method == "direct":
            fld = self._solve_direct(velocities, V_W, drop, drop_sources)
        else:
            if method == "compressed":
                exp = self._expansion_for(drop_sources)
                if exp is None:
                    method = "schur"  # drop too close to a wall for the expansion
            fld = self._solve_schur(
                velocities, A0, V_W, drop, drop_sources, self._expansion if method == "compressed" else None
            )
        return self._checked(fld)

    def _drop_sources(self, drop: SurfacePoints, drop_source_offset) -> np.ndarray:
        offset = self.numerics.drop_source_offset if drop_source_offset is None else drop_source_offset
        offset = np.broadcast_to(np.asarray(offset, float), (len(drop),))
        if np.any(offset <= 0):
            raise ValueError("drop_source_offset must be > 0")
        return np.ascontiguousarray(drop.points - offset[:, None] * drop.normals)

    def prepare(self, drive: Drive, drop: SurfacePoints, drop_source_offset=None) -> bool:
        """What ``solve(drive, drop, drop_source_offset)`` (compressed) would set up before its
        re-solve, done now on the calling thread: the walls' check, the drive's face velocities and
        the expansion about the drop's sources (built when they have left its ball).  True when
        the re-solve that follows is the compressed one, whose dense work runs on the calling
        thread's BLAS alone (``_solve_schur``): such re-solves of two drives may run side by side
        on two threads with the same bits (``acoustics.drop``); False when the drop is too close
        to a wall for an expansion (the exact Schur re-solve uses BLAS's threads)."""
        self._check_walls()
        self.face_velocities(drive)
        return self._expansion_for(self._drop_sources(drop, drop_source_offset)) is not None

    def _checked(self, fld: DPSMField) -> DPSMField:
        for name, c in fld.condition_numbers.items():
            if not (c <= COND_LIMIT):
                what = {
                    "walls": "wall system",
                    "drop": "drop Schur complement",
                    "full": "walls+drop system",
                }.get(name, name)
                raise _ill_conditioned(what, c, self.box, self.medium, self.frequency, self.numerics)
        if not np.all(np.isfinite(fld.strengths)):
            raise ValueError(
                f"DPSM source strengths are not finite at {self.frequency:g} Hz (condition "
                f"{fld.condition_number:.3g})"
            )
        fld.warnings.extend(self.resonance_warnings(fld.face_velocities))
        for w in fld.warnings:
            warnings.warn(w, DPSMResonanceWarning, stacklevel=3)
        return fld

    def resonance_warnings(self, faces) -> list[str]:
        """Flags for a lossless medium driven within 1 % of a 1D cavity mode of a driven face.

        There the exact response is unbounded, but the DPSM matrix stays well conditioned:
        the discretisation's own boundary error damps the mode (measured: condition ~1e4
        exactly on the 18 021 Hz mode).  The result is finite yet set by numerics, not physics.
        """
        if self.medium.loss_factor > 0:
            return []
        out = []
        for face in faces:
            ax, _ = face_axis_sign(face)
            L = self.box.size[ax]
            n = max(1, round(2 * L * self.frequency / self.medium.sound_speed))
            f_n = n * self.medium.sound_speed / (2 * L)
            if abs(self.frequency - f_n) <= RESONANCE_BAND * f_n:
                out.append(
                    f"medium.loss_factor: lossless drive of face {face} at {self.frequency:g} Hz is within "
                    f"{abs(self.frequency - f_n) / f_n:.1e} of the cavity mode {n} along {'xyz'[ax]} "
                    f"({f_n:.6g} Hz); "
                    f"the DPSM response there is limited only by discretisation error (condition "
                    f"{self.condition_number:.3g}); use loss_factor > 0"
                )
        return out

    def _drop_wall_rows(self, drop: SurfacePoints) -> np.ndarray:
        """M_DW: the normal velocity at the drop's points of each wall source."""
        return green.normal_velocity_matrix(
            drop.points, drop.normals, self.wall_sources, self.k, self.omega, self.rho0
        )

    def _solve_schur(self, velocities, A0, V_W, drop, drop_sources, exp: _Expansion | None) -> DPSMField:
        # the compressed re-solve is small dense work (a few hundred rows): on this thread's
        # BLAS (``levdrop.threads``); the exact Schur complement's n_W-row solves keep the threads
        with serial_blas() if exp is not None else contextlib.nullcontext():
            return self._schur(velocities, A0, V_W, drop, drop_sources, exp)

    def _schur(self, velocities, A0, V_W, drop, drop_sources, exp: _Expansion | None) -> DPSMField:
        t0 = time.perf_counter()
        M_DD = green.normal_velocity_matrix(
            drop.points, drop.normals, drop_sources, self.k, self.omega, self.rho0
        )
        local = None
        if exp is None:
            # exact: X = M_WW^{-1} M_WD through the cached LU (8 n_W^2 n_D flops)
            M_DW = self._drop_wall_rows(drop)
            M_WD = self._wall_rows(drop_sources)
            X = _lu_solve(self._wall_lu, M_WD)
            del M_WD
            S = M_DD - M_DW @ X
            rhs = -(M_DW @ A0)  # minus the incident normal velocity on the drop
            method = "schur"
        else:
            # compressed: M_WW^{-1} M_WD ~= Z Q  (Q: P x n_D equivalent strengths)
            Q = exp.fit @ green.pressure_matrix(exp.check, drop_sources, self.k)
            if exp.W is not None and _inside(drop.points, exp.centre, exp.local_radius):
                # the walls' field at the drop from the local expansion (module docstring)
                M_DL = green.normal_velocity_matrix(
                    drop.points, drop.normals, exp.local_sources, self.k, self.omega, self.rho0
                )
                c0 = exp.incident_coefficients(velocities, self.wall_sources, A0, self.k)
                S = M_DD - (M_DL @ exp.W) @ Q
                rhs = -(M_DL @ c0)
            else:  # a drop point outside the local ball: the wall rows themselves
                M_DW = self._drop_wall_rows(drop)
                S = M_DD - (M_DW @ exp.Z) @ Q
                rhs = -(M_DW @ A0)
                c0 = None
            method = "compressed"
        fact = _equilibrated_lu(np.asfortranarray(S))
        A_D = _lu_solve(fact, rhs)
        if exp is None:
            A_W = A0 - X @ A_D
        else:
            QA = Q @ A_D
            A_W = A0 - exp.Z @ QA
            if c0 is not None:
                local = LocalField(
                    exp.centre,
                    exp.local_radius,
                    np.ascontiguousarray(np.concatenate([exp.local_sources, drop_sources])),
                    np.ascontiguousarray(np.concatenate([c0 - exp.W @ QA, A_D])),
                )
        t1 = time.perf_counter()
        prescribed = np.concatenate([V_W, np.zeros(len(drop), complex)])
        return self._field(
            np.concatenate([A_W, A_D]),
            drop_sources,
            velocities,
            prescribed,
            drop,
            method,
            {"drop": fact[3]},
            {"drop_solve": t1 - t0},
            local,
        )

    def _solve_direct(self, velocities, V_W, drop, drop_sources) -> DPSMField:
        """Reference: the whole [walls + drop] system assembled and factorised from scratch."""
        t0 = time.perf_counter()
        sources = np.concatenate([self.wall_sources, drop_sources])
        M = np.empty((self.n_wall + len(drop), len(sources)), complex, order="F")
        M[: self.n_wall] = self._wall_rows(sources)
        M[self.n_wall :] = green.normal_velocity_matrix(
            drop.points, drop.normals, sources, self.k, self.omega, self.rho0
        )
        t1 = time.perf_counter()
        fact = _equilibrated_lu(M)
        del M
        V = np.concatenate([V_W, np.zeros(len(drop), complex)])
        A = _lu_solve(fact, V)
        t2 = time.perf_counter()
        return self._field(
            A,
            drop_sources,
            velocities,
            V,
            drop,
            "direct",
            {"full": fact[3]},
            {"direct_assembly": t1 - t0, "direct_factorisation_solve": t2 - t1},
        )

    # ------------------------------------------------------------- expansion
    def _expansion_for(self, drop_sources: np.ndarray) -> _Expansion | None:
        """The current expansion if it encloses the drop's sources, else a new one about their
        centroid; None if the drop is too close to a wall for any expansion (use "schur")."""
        exp = self._expansion
        if exp is not None and np.all(np.linalg.norm(drop_sources - exp.centre, axis=1) <= exp.ball_radius):
            return exp
        c = self.compression
        centre = drop_sources.mean(axis=0)
        extent = float(np.max(np.linalg.norm(drop_sources - centre, axis=1)))
        R_b = c.ball_factor * max(extent, 1e-12)
        R_c = c.check_ratio * R_b
        wall_distance = float(np.min(np.linalg.norm(self.wall.points - centre, axis=1)))
        if wall_distance < c.wall_clearance * R_c:
            self._expansion = None
            return None
        return self._build_expansion(centre, R_b)

    def expansion_state(self) -> np.ndarray | None:
        """(centre x, y, z, ball radius) of the current expansion, None if there is none: what a
        resumed coupled run needs to rebuild the same expansion (``restore_expansion``)."""
        exp = self._expansion
        return None if exp is None else np.array([*exp.centre, exp.ball_radius])

    def restore_expansion(self, state: np.ndarray) -> None:
        """Rebuild the expansion ``expansion_state`` gave: the same centre and ball, so the same
        equivalent sources and Z, the same round-off as the run that saved it."""
        state = np.asarray(state, float)
        self._build_expansion(state[:3].copy(), float(state[3]))

    def _build_expansion(self, centre: np.ndarray, R_b: float) -> _Expansion:
        c = self.compression
        R_c = c.check_ratio * R_b
        t0 = time.perf_counter()
        P = c.n_equivalent
        equivalent = centre + c.equivalent_ratio * R_b * fibonacci_sphere(P)
        check = centre + R_c * fibonacci_sphere(2 * P)
        fit, rank = _pseudo_inverse(green.pressure_matrix(check, equivalent, self.k), c.rcond)
        M_WE = self._wall_rows(equivalent)
        Z = np.ascontiguousarray(_lu_solve(self._wall_lu, M_WE))
        # the local expansion of the walls' field (module docstring), unless the check sphere
        # comes near the ball's first Dirichlet eigenvalue k R = pi (a = 1 mm at 18 kHz: 0.7),
        # where matching the pressure on it no longer fixes the field inside: then none (the
        # re-solve uses the wall rows, and fields sum every source)
        R_i = c.local_check_ratio * R_b
        if abs(self.k) * R_i <= LOCAL_KR_LIMIT:
            local_sources = centre + c.local_source_ratio * R_b * fibonacci_sphere(c.n_local)
            local_check = centre + R_i * fibonacci_sphere(2 * c.n_local)
            local_fit = _pseudo_inverse(green.pressure_matrix(local_check, local_sources, self.k), c.rcond)[0]
            W = local_fit @ (green.pressure_matrix(local_check, self.wall_sources, self.k) @ Z)
        else:
            R_i, local_sources, local_check, local_fit, W = 0.0, None, None, None, None
        self._expansion = _Expansion(
            centre, R_b, equivalent, check, fit, Z, rank, R_i, local_sources, local_check, local_fit, W
        )
        self.expansion_builds += 1
        self.timings["expansion_build"] = time.perf_counter() - t0
        self.expansion_build_seconds += self.timings["expansion_build"]
        return self._expansion


# ---------------------------------------------------------------------- scene glue
def solver_for(box: Box, medium: Medium, frequency: float, dpsm_numerics: DPSMNumerics) -> DPSMSolver:
    """A cached solver per (box, medium, frequency, wall numerics): the wall LU is built once.

    The drop's settings do not enter the key (they are passed to ``solve``), so drops of
    other radii or offsets re-use the same factorised walls.  Across processes, the
    factors are kept in ``LEVDROP_CACHE`` when it is set (``wall_cache``)."""
    walls = (
        dpsm_numerics.wall_source_spacing,
        dpsm_numerics.wall_source_offset,
        dpsm_numerics.wall_points_per_cell,
    )
    return _wall_solver(box, medium, frequency, walls, dpsm_numerics)


_WALL_SOLVERS: "dict[tuple, DPSMSolver]" = {}


def _wall_solver(box, medium, frequency, walls, dpsm_numerics) -> DPSMSolver:
    key = (box, medium, frequency, walls)
    if key not in _WALL_SOLVERS:
        if len(_WALL_SOLVERS) >= 4:  # a few drives/settings at a time; each holds an n_W^2 LU
            _WALL_SOLVERS.pop(next(iter(_WALL_SOLVERS)))
        _WALL_SOLVERS[key] = DPSMSolver(
            box, medium, frequency, dpsm_numerics, points_per_cell=walls[2], cache=from_environment()
        )
    return _WALL_SOLVERS[key]


def scene_drop_surface(scene: Scene) -> SurfacePoints:
    """The scene's initial drop as DPSM collocation points (Fibonacci sphere,
    numerics.dpsm.drop_surface_points of them)."""
    return sphere_surface(scene.drop.centre, scene.drop.radius, scene.numerics.dpsm.drop_surface_points)


def solve_scene_drive(
    scene: Scene,
    name: str,
    drop: SurfacePoints | None = None,
    *,
    empty_box: bool = False,
    method: str = "compressed",
) -> DPSMField:
    """Field of drive ``name`` of ``scene`` with ``scene.numerics.dpsm``.

    drop=None (default) puts the scene's initial spherical drop in the box
    (``scene_drop_surface``); pass SurfacePoints (e.g. the MPS surface particles with
    outward normals) to use another drop, or ``empty_box=True`` for no drop.  The drop's
    sources sit numerics.dpsm.drop_source_offset behind its points.  The solver (wall LU,
    unit face responses, expansion) is cached across calls.
    """
    drive = scene.drive(name)
    solver = solver_for(scene.box, scene.medium, drive.frequency, scene.numerics.dpsm)
    if empty_box:
        if drop is not None:
            raise ValueError("pass either drop or empty_box=True, not both")
        return solver.solve(drive, None, method=method)
    if drop is None:
        drop = scene_drop_surface(scene)
    return solver.solve(drive, drop, scene.numerics.dpsm.drop_source_offset, method=method)
