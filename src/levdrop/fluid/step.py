"""The semi-implicit MPS step (article section 2.3, eqs. 8-11; SMAC-like).

    1. neighbours (cell list or Verlet list), number density d_i, deficiency vectors
    2. surface particles (``surface``), their curvature, normals and surface points
       (``curvature``), tractions on them (``tractions``)
    3. explicit forces: viscosity, gravity, surface shear tau / air drag
       -> provisional velocity u*
    4. pressure Poisson equation, eq. (11), on the interior particles with the
       Dirichlet condition p = P_rad + sigma kappa on the surface particles:
           lap P_i = rho/dt div u*_i  -  gamma rho/dt^2 (d_i - d0)/d0
       (the second term, gamma small, is the number-density correction of Tanaka &
       Masunaga 2010 that stops the slow volume drift of a divergence-only source),
       solved by compiled conjugate gradients (``ppe.conjugate_gradients``) with the
       two-level preconditioner of ``ppe`` (or plain Jacobi, numerics.mps.ppe_preconditioner),
       warm started from the previous pressure (see ``solve_ppe``)
    5. u^{n+1} = u* - dt/rho grad P;  x^{n+1} = x^n + dt u^{n+1}
       (symplectic Euler: with pair forces that are central and antisymmetric the
       angular momentum is then conserved exactly by the update).

Every numerical choice is a variant chosen by the name the scene gives it, from a
registry (``registry``): the viscosity operator and the pressure gradient with its
boundary term (``terms``), the free-surface test (``surface``), the curvature form
(``curvature``), the PPE preconditioner (``ppe``), how sigma kappa enters the PPE
(``capillary``: explicit, or semi-implicit with no capillary limit on dt).  The stages of a step (neighbours,
surface, curvature, explicit, ppe, correction) are timed by the drop's ``StageTimer``.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp

from ..geometry import SurfacePoints
from ..threads import one_thread_below, serial_blas
from ..timing import StageTimer
from . import operators as ops
from .capillary import legendre_super_step, surface_tension_schemes, viscous_stages
from .curvature import curvature_forms
from .diagnostics import centroid, rigid_motion
from .neighbours import NeighbourList, NeighbourSearch, SurfaceNeighbourSearch, neighbour_list
from .parameters import MPSParameters
from .ppe import PreconditionerArrays, conjugate_gradients, ppe_preconditioners
from .projection import projected_pressure
from .surface import detect_surface, outward_normals
from .surface_mesh import spread_surface_forces, star_triangulation, vertex_areas_and_volume
from .terms import pressure_gradients, viscosity_operators

DIM = 3
# the star triangulation of the surface points (qhull, ~30 % of a step at N = 7 000) is reused
# while the surface particles are the same ones, for at most this many steps: in that time a
# particle moves < 0.2 l0 per step (advective limit), so the triangles stay a valid
# triangulation of the same points and only their areas, recomputed every step, change
TRIANGULATION_REUSE_STEPS = 10
# the surface offset of the boundary pressure renormalised_free (``_surface_offset_geometry``):
# the degree of its smoothing fit, and the fewest surface particles it is fitted on
SURFACE_OFFSET_DEGREE = 4
# the particles whose surface pairs ``neighbours.SurfaceNeighbourSearch`` keeps: the surface and
# those with d < SURFACE_CANDIDATE d0 (the cone test's own pre-filter, ``surface``, below which
# every particle it flags lies; a surface particle outside the candidates only makes the list be
# taken afresh).  At a/12 1 716 candidates for 1 660 surface particles, and in 300 steps of the
# l = 2 drop no surface particle outside them
SURFACE_CANDIDATE = 0.97
SURFACE_FIT_MIN = 40
# below this particle count the PPE's Dirichlet right-hand side runs on one numba thread
# (``threads.one_thread_below``, as CG below ``ppe.PCG_PARALLEL_NONZEROS``).  Measured on two
# idle threads, ms per call, one thread / two: N = 7 216 0.21 / 0.38, N = 28 704 1.25 / 1.03
# (cProfile of the l = 2 drop, 2026-12-18): break-even near 15 000.  No number depends on it.
DIRICHLET_PARALLEL_PARTICLES = 15_000
# a traction provider (see ``tractions``): (t, SurfacePoints) -> (prad (Ns,), tau (Ns, 3))
TractionFn = Callable[[float, SurfacePoints], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class ParticleGeometry:
    """What a step derives from the positions before any force (``MPSDrop.geometry``)."""

    neighbours: NeighbourList
    # w(r_ij) of every pair of ``neighbours`` at these positions, in its order: the step's pair
    # kernels read it (``operators.pair_weights``) instead of a square root and a division each
    pair_weights: np.ndarray
    number_density: np.ndarray  # d_i = sum_j w(r_ij), (N,)
    deficiency: np.ndarray  # deficiency vector sum_j w r_ij / r^2, (N, 3)
    second_moment: np.ndarray  # sum_j w r^2, (N,)
    surface: np.ndarray  # (N,) bool: the free-surface particles
    surface_index: np.ndarray  # (Ns,) their indices
    curvature: np.ndarray  # (Ns,) mean curvature kappa (zero without surface tension)
    normals: np.ndarray  # (Ns, 3) outward normals
    surface_points: np.ndarray  # (Ns, 3) points on the fluid surface
    # the pairs of surface particles (numbered 0..Ns-1) closer than the curvature's fit window,
    # exactly ``neighbour_list(x[surface_index], window)`` (None without surface tension): the
    # curvature and the semi-implicit surface operator (``capillary.SurfaceOperator``) read them
    surface_pairs: NeighbourList | None = None


@dataclass
class StepInfo:
    """What one step did (for diagnostics and the benchmark); stage times are in ``MPSDrop.timer``."""

    n_surface: int = 0
    cg_iterations: int = 0
    cg_residual: float = 0.0


class MPSDrop:
    """The drop as MPS particles: state (x, u, p, surface flags, t) and the step.

    ``timer`` (a ``levdrop.timing.StageTimer``) accumulates the wall time of every
    step's stages; ``neighbour_search`` and ``preconditioner`` are the step's
    neighbour search and PPE preconditioner, kept across steps (their counters
    ``fresh_searches`` and ``builds`` are what the benchmark reports).
    """

    def __init__(
        self,
        params: MPSParameters,
        positions: np.ndarray,
        velocities: np.ndarray,
        t: float = 0.0,
        pressure: np.ndarray | None = None,
        reference: np.ndarray | None = None,
    ):
        self.p = params
        self.x = np.ascontiguousarray(positions, dtype=np.float64).copy()
        self.u = np.ascontiguousarray(velocities, dtype=np.float64).copy()
        self.t = float(t)
        self.n = len(self.x)
        self.pressure = np.zeros(self.n) if pressure is None else np.asarray(pressure, float).copy()
        # the pressure of the step before ``pressure`` (None until two steps have solved one):
        # the PPE's warm start extrapolates from both (``pressure_guess``)
        self.pressure_previous: np.ndarray | None = None
        # the semi-implicit surface tension's last implicit increment of the surface pressure,
        # where its next fixed point starts (``capillary``; None before the first such step)
        self.capillary_increment: np.ndarray | None = None
        self.surface = np.zeros(self.n, bool)
        self.kappa = np.zeros(0)
        self.surface_index = np.zeros(0, np.int64)
        self.surface_points = np.zeros((0, 3))
        self.surface_normals = np.zeros((0, 3))
        self.surface_areas = np.zeros(0)
        self.steps = 0
        self.timer = StageTimer()
        # Verlet list kept across steps (exactly neighbour_list's result; ``neighbours``)
        skin = params.neighbour_skin
        self.neighbour_search = neighbour_list if skin is None else NeighbourSearch(skin)
        # the curvature's pairs of surface particles, from a list kept over the near-surface ones
        self.surface_neighbour_search = SurfaceNeighbourSearch()
        self.preconditioner = ppe_preconditioners[params.ppe_preconditioner](params.particle_spacing)
        self._triangulation = None  # (surface index, step, triangles): surface_element_areas
        self._surface_measure = None  # (surface points, areas, volume) of the last surface_element_areas
        self._geometry_cache = None  # (steps, positions array, ParticleGeometry): ``geometry``
        self._ppe_system = None  # the PPE system of the step under way (``ppe_system``)
        self.pressure_gauge = None  # P0 of the conservative gradient when held (``terms.pressure_gauge``)
        self.neighbours: NeighbourList | None = None  # the last step's neighbour list (at its start)
        re = params.influence_radius
        # d0 and lambda0 (article: 'd0 its value in the initial lattice'): the ideal
        # cubic lattice; the PPE density term uses the drop's own interior mean, so a
        # non-cubic start (spherical shells) is not pushed towards the cubic density.
        self.d_lattice, self.lam0 = ops.lattice_constants(re, params.particle_spacing)
        # reference number density of each particle: its value in the initial lattice.
        # The PPE density term compares d_i with it, so a particle next to the surface
        # (whose d is low because neighbours are missing) is not pulled in, and a
        # non-cubic start (spherical shells) is not pushed towards the cubic density.
        if reference is None:
            nb = neighbour_list(self.x, re)
            d, _, _ = ops.kernel_sums(self.x, nb.ptr, nb.idx, re)
            self.d_ref = d.copy()
        else:
            self.d_ref = np.asarray(reference, float).copy()
        self.m2_bulk = self.lam0 * self.d_lattice  # sum w r^2 in a full neighbourhood

    # ------------------------------------------------------------------ pieces
    def geometry(self) -> ParticleGeometry:
        """Neighbours, kernel sums, surface flags, curvature and surface points at the current
        positions, exactly as the next step will find them; the next step reuses them (kept
        while the positions are these, ``_geometry_now``), so that a caller who needs the
        surface first (the tractions of a coupled run, the first row of a series) costs no
        second geometry.  Timed in ``timer`` like the step's own."""
        return self._geometry_now()

    def _geometry_now(self) -> ParticleGeometry:
        cached = self._geometry_cache
        if cached is not None and cached[0] == self.steps and cached[1] is self.x:
            return cached[2]
        # the kept Verlet list gives exactly the fresh search's list (``neighbours``)
        geo = self._particle_geometry(self.neighbour_search, self.timer)
        self._geometry_cache = (self.steps, self.x, geo)
        return geo

    def _particle_geometry(self, search, timer: StageTimer) -> ParticleGeometry:
        p = self.p
        re = p.influence_radius
        with timer.stage("neighbours"):
            if isinstance(search, NeighbourSearch):  # the kept list filtered and summed in one pass
                nb, d, dvec, m2, weights = search.with_sums(self.x, re)
            else:
                nb = search(self.x, re)
                d, dvec, m2 = ops.kernel_sums(self.x, nb.ptr, nb.idx, re)
                weights = ops.pair_weights(self.x, nb.ptr, nb.idx, re)
        with timer.stage("surface"):
            surf = detect_surface(
                self.x, nb, d, dvec, self.d_lattice, method=p.surface_detection, threshold=p.surface_threshold
            )
            sidx = np.flatnonzero(surf)
            normals0 = outward_normals(dvec[sidx])
        # without surface tension no curvature is computed, and no curvature stage recorded
        with timer.stage("curvature") if p.surface_tension_on else contextlib.nullcontext():
            kappa, normals, points, pairs = self._surface_geometry(sidx, normals0, nb, d)
        return ParticleGeometry(nb, weights, d, dvec, m2, surf, sidx, kappa, normals, points, pairs)

    def surface_element_areas(self, points, sidx):
        """Area elements of the surface points and the enclosed volume, the triangulation
        reused while the surface set is unchanged (TRIANGULATION_REUSE_STEPS)."""
        centre = centroid(self.x)
        cache = self._triangulation
        if (
            cache is None
            or self.steps - cache[1] >= TRIANGULATION_REUSE_STEPS
            or len(cache[0]) != len(sidx)
            or not np.array_equal(cache[0], sidx)
        ):
            triangles = star_triangulation(points, centre)
            cache = self._triangulation = (np.array(sidx, copy=True), self.steps, triangles)
        areas, volume = vertex_areas_and_volume(points, centre, cache[2])
        self._surface_measure = (points, areas, volume)
        return areas, volume

    def surface_volume(self) -> float:
        """The volume enclosed by the surface points of the last step (``surface_points``), from
        the step's own area elements when it computed them for these points (no second
        triangulation), else from the kept triangulation (``surface_element_areas``); NaN with
        fewer than four surface points."""
        points = self.surface_points
        if len(points) < 4:
            return math.nan
        measure = self._surface_measure
        if measure is not None and measure[0] is points:
            return measure[2]
        return self.surface_element_areas(points, self.surface_index)[1]

    def _surface_geometry(self, sidx, normals0, nb: NeighbourList, number_density):
        """(kappa, normals, surface points, surface pairs) of the surface particles.  With surface tension the
        local surface fit gives the curvature (of the scene's curvature_form) and refined
        normals (``curvature``); without it no curvature is computed (only what the scene
        needs runs): the normals are the deficiency-vector normals and the surface points
        lie l0/2 outside the particles.  The boundary pressure renormalised_free puts the
        surface at each particle's layer half thickness instead (``_surface_offset_geometry``)."""
        p = self.p
        if p.surface_tension_on:
            # the surface pairs within the fit window, from the kept list (``neighbours``)
            window = p.curvature_radius_ratio * p.particle_spacing
            candidates = number_density < SURFACE_CANDIDATE * self.d_lattice
            pairs = self.surface_neighbour_search(self.x, sidx, candidates, window)
            out = curvature_forms[p.curvature_form](
                self.x[sidx], normals0, p.particle_spacing, p.curvature_radius_ratio, neighbours=pairs
            )
            if p.boundary_pressure == "renormalised_free" and len(sidx) >= SURFACE_FIT_MIN:
                out = self._surface_offset_geometry(sidx, out, nb)
            return (*out, pairs)
        return np.zeros(len(sidx)), normals0, self.x[sidx] + 0.5 * p.particle_spacing * normals0, None

    def _surface_offset_geometry(self, sidx, geometry, nb: NeighbourList):
        """(kappa, normals, surface points) with the fluid surface at a distance h_i from each
        surface particle, h_i the half thickness of its layer cell, instead of l0/2.

        A particle stands for a volume l0^3; a surface particle's cell spans the layer from the
        surface inwards, so its thickness is l0^3 over its cell's area.  On the undeformed
        lattice that is l0 (h = l0/2, the default), but the outer layer of an affinely deformed
        lattice (the spheroid start of a spinning drop, the flow of an l = 2 mode) is thicker
        where it is stretched along the normal: at Sigma = 0.3 h is 0.41 l0 at the poles and
        0.55 l0 at the equator, and the l0/2 surface is rounder than the particles' body by 5 % of
        H - 1 (paper/rotating.md section 19).  h_i = c_i (1 + c_i kappa_i), c_i = l0^3 / (2 dA_i)
        (the cell's mid-area is the surface element dA_i shrunk by the curvature), dA_i the area
        per surface point from their density, pi R^2 / 3 / sum_j (1 - r_ij^2/R^2)^2 over the
        surface points within R = r_e; the h_i are then smoothed by a least-squares fit in the
        monomials of the direction from the centroid to degree SURFACE_OFFSET_DEGREE (the
        curvature differentiates the surface twice: an unsmoothed h would put the cells' area
        noise into kappa) and clipped to [0.3, 0.7] l0.  The curvature is that of the surface
        through the moved points (the particles moved by h_i - l0/2 along their normals)."""
        p = self.p
        l0 = p.particle_spacing
        kappa, normals, points = geometry
        ptr, idx = nb.ptr, nb.idx
        rows = np.repeat(np.arange(self.n), np.diff(ptr))
        pos = np.full(self.n, -1, np.int64)
        pos[sidx] = np.arange(len(sidx))
        keep = (pos[rows] >= 0) & (pos[idx] >= 0)
        a, b = pos[rows[keep]], pos[idx[keep]]
        R = p.influence_radius
        r2 = ((points[a] - points[b]) ** 2).sum(axis=1)
        density = 1.0 + np.bincount(a, np.where(r2 < R * R, (1.0 - r2 / (R * R)) ** 2, 0.0), len(sidx))
        c = l0**3 / (2.0 * (np.pi * R * R / 3.0) / density)
        h = c * (1.0 + c * kappa)
        u = points - points.mean(axis=0)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        deg = SURFACE_OFFSET_DEGREE
        basis = np.stack(
            [
                u[:, 0] ** i * u[:, 1] ** j * u[:, 2] ** k
                for i in range(deg + 1)
                for j in range(deg + 1 - i)
                for k in range(deg + 1 - i - j)
            ],
            axis=1,
        )
        with serial_blas():  # normal equations with a small ridge: the monomials on the sphere are dependent
            gram = basis.T @ basis
            gram[np.diag_indices_from(gram)] += 1e-9 * np.trace(gram) / len(gram)
            h = basis @ np.linalg.solve(gram, basis.T @ h)
        h = np.clip(h, 0.3 * l0, 0.7 * l0)
        moved = self.x[sidx] + (h - 0.5 * l0)[:, None] * normals
        return curvature_forms[p.curvature_form](moved, normals, l0, p.curvature_radius_ratio)

    def step(
        self, dt: float, tractions: TractionFn | tuple[np.ndarray, np.ndarray] | None = None
    ) -> StepInfo:
        """Advance by dt.

        ``tractions``: None; a provider fn(t, SurfacePoints) -> (prad (Ns,), tau (Ns, 3))
        called with this step's surface particles (``tractions`` module); a
        ``tractions.HeldTractions``; or a pair of arrays (prad, tau) in the order of
        the surface particles this step will detect (``surface_index`` of the
        geometry at the current positions, see ``geometry()``)."""
        timer = self.timer
        geo = self._geometry_now()
        self._geometry_cache = None
        self._ppe_system = None
        with timer.stage("explicit"):
            ustar, prad, areas = self._provisional_velocity(dt, geo, tractions)
        with timer.stage("ppe"):
            pres, its, res = self._pressure(dt, geo, ustar, prad)
        project = bool(self.p.projection_iterations) and self._ppe_system is not None
        try:
            if project:
                # eq. (11)'s approximate projection refined to the exact one (``projection``), whose
                # gradient is linear in P only at a fixed gauge P0: the PPE pressure's minimum, held
                # through the correction (``terms.pressure_gauge``)
                self.pressure_gauge = float(pres.min())
                with timer.stage("projection"):
                    pres, inner, _, _ = projected_pressure(
                        self, geo, self._ppe_system, pres, areas, self.p.projection_iterations
                    )
                its += inner
            with timer.stage("correction"):
                self._correct(dt, geo, ustar, pres, areas)
        finally:
            self.pressure_gauge = None
        return StepInfo(n_surface=len(geo.surface_index), cg_iterations=its, cg_residual=res)

    def _provisional_velocity(self, dt, geo: ParticleGeometry, tractions):
        """u* = u + dt (g + nu lap u + surface forces / m - article drag u), the explicit part of
        eq. (10).  Returns (u*, P_rad of the surface particles, this step's surface area
        elements or None when no surface force needed them)."""
        p = self.p
        nb, sidx, normals, points = geo.neighbours, geo.surface_index, geo.normals, geo.surface_points
        acc = np.zeros_like(self.u)
        acc += np.asarray(p.gravity)
        if p.viscosity_on and p.kinematic_viscosity > 0:
            stages = viscous_stages(self, dt) if p.surface_tension_scheme == "semi_implicit" else 1
            if stages == 1:
                acc += p.kinematic_viscosity * viscosity_operators[p.viscosity_operator](self, geo)
            else:
                acc += self._super_stepped_viscous_acceleration(dt, geo, stages)
        prad = np.zeros(len(sidx))
        areas = None
        stokes = p.air_drag is not None and p.air_drag[0] == "stokes"
        if (tractions is not None or stokes) and len(sidx) >= 4:
            areas, _ = self.surface_element_areas(points, sidx)
            tau = np.zeros((len(sidx), 3))
            if tractions is not None:
                if callable(tractions):
                    pr, ta = tractions(self.t, SurfacePoints(points, normals, areas, np.full(len(sidx), -1)))
                elif hasattr(tractions, "values"):  # tractions.HeldTractions
                    pr, ta = tractions.values(self.x, sidx)
                else:
                    pr, ta = tractions
                prad = np.asarray(pr, float).reshape(len(sidx))
                tau = tau + np.asarray(ta, float).reshape(len(sidx), 3)
            if stokes:
                tau = tau + self._stokes_drag_traction(points, p.air_drag[1])
            if np.any(tau):
                forces = spread_surface_forces(
                    self.x,
                    sidx.astype(np.int64),
                    points,
                    tau * areas[:, None],
                    nb.ptr,
                    nb.idx,
                    p.influence_radius,
                )
                acc += forces / p.mass
            self.surface_areas = areas
        if p.air_drag is not None and p.air_drag[0] == "article":
            acc -= p.air_drag[1] * self.u
        return self.u + dt * acc, prad, areas

    def _super_stepped_viscous_acceleration(self, dt, geo: ParticleGeometry, stages: int) -> np.ndarray:
        """(u_v - u^n) / dt, u_v the velocity after dt of du/dt = nu lap u on the positions of the
        step, by ``capillary.legendre_super_step`` in ``stages`` stages (``capillary.viscous_stages``)."""
        p = self.p
        u0 = self.u
        operator = viscosity_operators[p.viscosity_operator]

        def rate(u):
            self.u = u  # the viscosity operators read the drop's velocity
            return p.kinematic_viscosity * operator(self, geo)

        try:
            return (legendre_super_step(u0, dt, stages, rate) - u0) / dt
        finally:
            self.u = u0

    def _pressure(self, dt, geo: ParticleGeometry, ustar, prad):
        """Eq. (11) with the Dirichlet surface pressure P_rad + sigma kappa (+ 2 mu e_nn with
        viscous_normal_stress); returns (pressure, CG iterations, residual)."""
        p = self.p
        nb, sidx = geo.neighbours, geo.surface_index
        psurf = np.zeros(self.n)
        psurf[sidx] = prad + (p.surface_tension * geo.curvature if p.surface_tension_on else 0.0)
        if p.viscous_normal_stress and p.viscosity_on and len(sidx):
            enn = ops.normal_strain_rate(
                self.x, ustar, sidx.astype(np.int64), geo.normals, nb.ptr, nb.idx, p.influence_radius
            )
            psurf[sidx] += 2.0 * p.density * p.kinematic_viscosity * enn
        if p.boundary_pressure == "renormalised_free" and len(sidx):
            # p = sigma kappa holds at the surface points; the Dirichlet rows are the particle
            # centres, h_i inside: p_i = psurf_i - (s_i - x_i) . grad P_i, with the renormalised
            # gradient of the last step's pressure at these positions (zero at the start; it reads
            # only the pressure, which a snapshot carries: a resumed run is the same byte for byte,
            # tests/test_robust.py)
            g = ops.pressure_gradient_renormalised_rows(
                self.x, self.pressure, sidx.astype(np.int64), nb.ptr, nb.idx, geo.pair_weights
            )
            psurf[sidx] -= np.einsum("ij,ij->i", geo.surface_points - self.x[sidx], g)
        return surface_tension_schemes[p.surface_tension_scheme](self, geo, ustar, psurf, dt)

    def _correct(self, dt, geo: ParticleGeometry, ustar, pres, areas) -> None:
        """u^{n+1} = u* - dt/rho grad P (the scene's pressure_gradient), x^{n+1} = x^n + dt u^{n+1}."""
        p = self.p
        grad = pressure_gradients[p.pressure_gradient](self, geo, pres, areas)
        unew = ustar - (dt / p.density) * grad
        if not np.all(np.isfinite(unew)):
            raise FloatingPointError(
                f"MPS step produced non-finite velocities at t = {self.t:.6g} s (dt = {dt:.3g} s)"
            )
        self.u = unew
        self.x = self.x + dt * self.u
        self.pressure_previous = self.pressure if self.steps > 0 else None  # step 0's is the zero start
        self.pressure = pres
        self.surface = geo.surface
        self.kappa = geo.curvature
        self.surface_index = geo.surface_index
        self.surface_points = geo.surface_points
        self.surface_normals = geo.normals
        self.neighbours = geo.neighbours
        self.t += dt
        self.steps += 1

    def _stokes_drag_traction(self, points, eta0):
        """Stokes traction on a sphere translating with U and spinning with Omega:
        -3 eta0 U / (2a) - 3 eta0 Omega x r_hat  (total 6 pi eta0 a U and 8 pi eta0 a^3 Omega),
        r_hat from the centroid."""
        centre, U, Om = rigid_motion(self.x, self.u)
        a = (3 * self.n * self.p.particle_spacing**3 / (4 * math.pi)) ** (1 / 3)
        rhat = points - centre
        rhat /= np.linalg.norm(rhat, axis=1, keepdims=True)
        return -1.5 * eta0 / a * U[None, :] - 3.0 * eta0 * np.cross(Om[None, :], rhat)

    def solve_ppe(self, geo: ParticleGeometry, ustar, psurf, dt):
        """Eq. (11) on the interior particles; returns the full pressure (surface rows = Dirichlet).

        Compiled conjugate gradients (``ppe.conjugate_gradients``), warm started from the previous
        pressure, preconditioned by the scene's ppe_preconditioner (``ppe.ppe_preconditioners``):
        ``two_level`` (Jacobi + a coarse correction on 4 l0 aggregates, SPD, kept over several steps;
        plain Jacobi below 2 000 interior particles), whose iteration count does not grow
        with N as Jacobi's does (~N^(1/3)), or plain ``jacobi`` (the benchmark's reference).
        Returns (pressure, CG iterations, relative residual)."""
        system = self.ppe_system(geo, ustar, dt)
        return self.solve_ppe_system(system, psurf, self.pressure_guess())

    def pressure_guess(self) -> np.ndarray:
        """CG's warm start for this step's PPE: the linear extrapolation 2 P^n - P^(n-1) of the
        last two steps' pressures (P^n alone until there are two).  The pressure changes smoothly
        from step to step, so the extrapolation starts CG nearer the solution: 19.0 -> 12.8
        iterations per step at a/12 (``benchmarks/bench_mps.py``; a quadratic extrapolation
        gave 13.0, no better; paper/mps.md section 6).  It changes the solution only within the
        solver's tolerance (numerics.mps.solver_rtol); a snapshot carries P^(n-1) so that a
        resume starts the same way (``resume.carried_state``)."""
        if self.pressure_previous is None:
            return self.pressure
        return 2.0 * self.pressure - self.pressure_previous

    def ppe_system(self, geo: ParticleGeometry, ustar, dt) -> "PPESystem":
        """The matrix, source and preconditioner of eq. (11) at this step (``solve_ppe_system``
        solves it for a Dirichlet surface pressure; the semi-implicit surface tension solves it
        for several, ``capillary``)."""
        p = self.p
        nb, d, surf = geo.neighbours, geo.number_density, geo.surface
        lap = 2 * DIM / (self.lam0 * self.d_lattice)  # MPS Laplacian coefficient
        # the matrix and div u* of the interior rows in one pass (the surface rows are Dirichlet)
        row_of, indptr, indices, data, div = ops.ppe_matrix_divergence(
            self.x, ustar, nb.ptr, nb.idx, geo.pair_weights, surf, lap, DIM / self.d_lattice
        )
        inner = row_of >= 0
        m = int(inner.sum())
        if m == 0:
            self._ppe_system = PPESystem(nb, geo.pair_weights, surf, inner, lap, None, None, None)
            return self._ppe_system
        src = p.density / dt * div
        if p.density_correction > 0:
            src = src - p.density * p.density_correction / dt**2 * (d - self.d_ref) / self.d_ref
        # 32-bit indices when they fit: scipy's matrix-vector product then moves less memory
        itype = np.int32 if len(data) < 2**31 else np.int64
        A = sp.csr_matrix((data, indices.astype(itype, copy=False), indptr.astype(itype)), shape=(m, m))
        M = self.preconditioner.arrays(A, np.flatnonzero(inner), self.x)
        self._ppe_system = PPESystem(nb, geo.pair_weights, surf, inner, lap, A, M, src)
        return self._ppe_system

    def solve_ppe_system(self, system: "PPESystem", psurf, guess, rtol=None, with_source=True):
        """Solve ``system`` for the Dirichlet surface pressure ``psurf`` (N,; surface rows used),
        CG warm started from ``guess`` (N,); without the source: the pressure that psurf alone
        makes (the harmonic extension of a surface pressure).  (pressure, iterations, residual)."""
        p = self.p
        pres = psurf.copy()
        if system.A is None:
            return pres, 0, 0.0
        nb, surf, inner, A = system.nb, system.surface, system.inner, system.A
        # -lap P = -src  with the Dirichlet neighbours moved to the right-hand side
        with one_thread_below(len(surf), DIRICHLET_PARALLEL_PARTICLES):
            b = ops.dirichlet_rhs(nb.ptr, nb.idx, system.pair_weights, surf, system.lap, psurf)
        if with_source:
            b = -system.source + b
        x0 = np.ascontiguousarray(guess[inner])
        bi = np.ascontiguousarray(b[inner])
        rtol = p.solver_rtol if rtol is None else rtol
        sol, its, res = conjugate_gradients(
            A.indptr, A.indices, A.data, bi, x0, system.M, rtol, p.solver_maxiter
        )
        if its < 0 or not np.all(np.isfinite(sol)):
            raise FloatingPointError(
                f"pressure Poisson solve did not converge in {p.solver_maxiter} iterations "
                f"at t = {self.t:.6g} s"
            )
        if with_source:
            self.preconditioner.record(its)
        pres[inner] = sol
        return pres, its, res


@dataclass(frozen=True)
class PPESystem:
    """Eq. (11) assembled at one step (``MPSDrop.ppe_system``): A over the interior rows
    (``inner``), its preconditioner M, the source (N,), the Laplacian coefficient."""

    nb: NeighbourList
    pair_weights: np.ndarray  # of nb's pairs (``ParticleGeometry.pair_weights``)
    surface: np.ndarray
    inner: np.ndarray
    lap: float
    A: sp.csr_matrix | None
    M: PreconditionerArrays | None  # M^-1 (``ppe.PreconditionerArrays``)
    source: np.ndarray | None
