"""Free-surface detection: which particles carry the Dirichlet pressure (eq. 11).

``number_density`` (article): d_i < beta d0, beta = 0.8.  On a cubic lattice the
outer layer of a staircase surface is missed where a particle keeps most of its
neighbourhood (a flat face has d/d0 ~ 0.78-0.85), and in a disordered drop the
number density of interior particles fluctuates across 0.8 d0.

``cone`` (default): the geometric test of Marrone et al. (2010, CPC 181) in a
simple form.  A particle is on the surface when the cone of half-angle
``cone_half_angle`` opening along its outward normal (minus the deficiency vector
sum_j w r_ij / r^2) holds no neighbour within ``cone_radius``: there is empty
space outside it.  A loose number-density pre-filter (d < 0.97 d0) skips the
cone scan for particles with a complete neighbourhood.  It does not depend on a
threshold near the surface value of d and so is insensitive to lattice order.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .registry import Registry

# the free-surface tests by name (scene key numerics.mps.surface_detection):
# (x, neighbours, d, dvec, d0, **options) -> (N,) bool
surface_detections: Registry = Registry("numerics.mps.surface_detection")


def outward_normals(dvec: np.ndarray) -> np.ndarray:
    """Unit outward normal estimate: the neighbourhood lies on the side of sum_j w r_ij / r^2
    (zero where the deficiency vector is)."""
    return _outward_normals(np.ascontiguousarray(dvec, dtype=np.float64))


@njit(cache=True)
def _outward_normals(dvec):
    # the arithmetic of -dvec / np.linalg.norm(dvec, axis=1), ((x^2 + y^2) + z^2), bit for bit
    out = np.zeros_like(dvec)
    for i in range(dvec.shape[0]):
        nrm = np.sqrt(dvec[i, 0] * dvec[i, 0] + dvec[i, 1] * dvec[i, 1] + dvec[i, 2] * dvec[i, 2])
        if nrm > 0.0:
            out[i, 0] = -(dvec[i, 0] / nrm)
            out[i, 1] = -(dvec[i, 1] / nrm)
            out[i, 2] = -(dvec[i, 2] / nrm)
    return out


@njit(cache=True)
def _cone_empty(x, normals, candidate, ptr, idx, cos_half, radius2):
    # serial: the candidates (~a quarter of the particles at a/12) are few and bunched in the
    # index order, so two threads took longer than one (a/12: 0.28 against 0.16 ms; a/19: 0.57
    # against 0.43 ms, cProfile of the l = 2 drop, 2026-12-18)
    n = x.shape[0]
    out = np.zeros(n, np.bool_)
    for i in range(n):
        if not candidate[i]:
            continue
        empty = True
        for k in range(np.uintp(ptr[i]), np.uintp(ptr[i + 1])):
            j = np.uintp(idx[k])
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dz = x[j, 2] - x[i, 2]
            r2 = dx * dx + dy * dy + dz * dz
            if r2 >= radius2:
                continue
            c = dx * normals[i, 0] + dy * normals[i, 1] + dz * normals[i, 2]
            if c > 0.0 and c * c > cos_half * cos_half * r2:
                empty = False
                break
        out[i] = empty
    return out


@surface_detections.register("number_density")
def number_density_surface(x, nbrs, d, dvec, d0, *, threshold: float = 0.8, **_) -> np.ndarray:
    """The article's test: d_i < beta d0 (beta = ``threshold``, 0.8; Koshizuka & Oka 1996)."""
    return d < threshold * d0


@surface_detections.register("cone")
def cone_surface(
    x,
    nbrs,
    d,
    dvec,
    d0,
    *,
    cone_half_angle_deg: float = 45.0,
    cone_radius: float | None = None,
    prefilter: float = 0.97,
    **_,
) -> np.ndarray:
    """The neighbour-free cone along the outward normal (Marrone et al. 2010, CPC 181; module docstring)."""
    radius = nbrs.radius if cone_radius is None else cone_radius
    normals = outward_normals(dvec)
    cand = d < prefilter * d0
    cone = _cone_empty(
        x, normals, cand, nbrs.ptr, nbrs.idx, np.cos(np.radians(cone_half_angle_deg)), radius * radius
    )
    # a particle that lost most of its neighbourhood is on the surface whatever its cone holds
    return cone | (d < 0.5 * d0)


def detect_surface(
    x: np.ndarray, nbrs, d: np.ndarray, dvec: np.ndarray, d0: float, *, method: str = "cone", **options
) -> np.ndarray:
    """Boolean (N,) flag of surface particles by the test ``method`` (``surface_detections``);
    ``options``: the test's own (``threshold`` of number_density; the cone's angle, radius, pre-filter)."""
    return surface_detections[method](x, nbrs, d, dvec, d0, **options)
