"""Whole-drop diagnostics of a particle cloud (article eqs. 12-13 and Fig. 9).

All particles have the same mass dm = rho l0^3.

* centroid: mean position.
* inertia tensor (eq. 13) and angular momentum about the centroid; spin rate
  omega_L = I^{-1} L / (2 pi) in rev/s (eq. 12).
* kinetic energy: sum dm |u|^2 / 2 (translation included).
* volume: NOT N l0^3 (constant by construction).  The volume enclosed by the
  surface points (each surface particle's centre moved out along its normal by
  l0/2 onto the fluid surface it represents, ``curvature.surface_curvature``),
  triangulated through their directions from the centroid
  (``surface_mesh.vertex_areas_and_volume``).  A uniform compression of the drop moves
  the surface points in and shows one to one.
* aspect ratio H = width / height (the article's, about the vertical z axis),
  from the second moments of the mass distribution: for a homogeneous spheroid of
  semi-axes (b, b, c), <x^2> = <y^2> = b^2/5 and <z^2> = c^2/5, so
  H = sqrt((M_xx + M_yy) / (2 M_zz)) = b / c exactly.  Each particle is a cube of
  side l0 and adds its own l0^2/12 to every diagonal moment.  Unlike the extent of
  the surface particles it averages over all particles (no staircase jumps of one
  spacing) and it agrees with b/c of an l = 2 shape to first order in its amplitude.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .surface_mesh import vertex_areas_and_volume


@njit(cache=True)
def centroid(x: np.ndarray) -> np.ndarray:
    """The mean of the rows of x (N, 3): numpy's ``x.mean(axis=0)`` bit for bit (it too adds the
    rows in order, then divides), ~8 us against ~130 us at N = 7 216; a step and its tractions
    take it several times."""
    n = x.shape[0]
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for i in range(n):
        s0 += x[i, 0]
        s1 += x[i, 1]
        s2 += x[i, 2]
    out = np.empty(3)
    out[0] = s0 / n
    out[1] = s1 / n
    out[2] = s2 / n
    return out


def inertia_tensor(x: np.ndarray, mass: float, centre: np.ndarray) -> np.ndarray:
    """Eq. (13): sum dm [(r.r) E - r r^T] about ``centre``."""
    r = x - centre
    rr = np.einsum("ij,ij->", r, r)
    return mass * (rr * np.eye(3) - r.T @ r)


def angular_momentum(x: np.ndarray, u: np.ndarray, mass: float, centre: np.ndarray) -> np.ndarray:
    return mass * np.cross(x - centre, u).sum(axis=0)


def rigid_motion(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The centroid, its velocity and the solid-body angular velocity I^{-1} L (rad/s), from the one
    compiled pass of the per-step diagnostics (``_cloud_sums``; the Stokes drag needs it every
    step: 0.06 ms at N = 7 216 against 0.35 ms for ``inertia_tensor`` and ``angular_momentum``,
    which stay as the numpy statements the tests compare with).  L is taken with u, not
    u - U: the two differ by (sum r) x U, zero to round-off about the centroid."""
    c, U, rr, lmom, _, _, _ = _cloud_sums(
        np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(u, dtype=np.float64)
    )
    inertia = np.trace(rr) * np.eye(3) - rr
    return c, U, np.linalg.solve(inertia, lmom)


def aspect_ratio(x: np.ndarray, spacing: float) -> float:
    """H = width/height about z from the second moments (see the module docstring)."""
    r = x - x.mean(axis=0)
    m = (r * r).mean(axis=0) + spacing * spacing / 12.0
    return float(math.sqrt(0.5 * (m[0] + m[1]) / m[2]))


@njit(cache=True)
def _cloud_sums(x, u):
    """One serial pass pair over the particles (deterministic, no temporaries): the means of
    x and u, then about the centroid c the sums of r r^T, r x u, |u|^2, and the largest
    |u - <u>|^2 and |r|^2 (r = x - c).  The per-step diagnostics of a run cost ~1.6 ms at
    N = 7 216 as fifteen numpy passes, ~0.05 ms here."""
    n = x.shape[0]
    c = np.zeros(3)
    um = np.zeros(3)
    for i in range(n):
        for a in range(3):
            c[a] += x[i, a]
            um[a] += u[i, a]
    for a in range(3):
        c[a] /= n
        um[a] /= n
    rr = np.zeros((3, 3))
    lmom = np.zeros(3)
    u2 = 0.0
    du2_max = 0.0
    r2_max = 0.0
    for i in range(n):
        r0 = x[i, 0] - c[0]
        r1 = x[i, 1] - c[1]
        r2 = x[i, 2] - c[2]
        rr[0, 0] += r0 * r0
        rr[0, 1] += r0 * r1
        rr[0, 2] += r0 * r2
        rr[1, 1] += r1 * r1
        rr[1, 2] += r1 * r2
        rr[2, 2] += r2 * r2
        lmom[0] += r1 * u[i, 2] - r2 * u[i, 1]
        lmom[1] += r2 * u[i, 0] - r0 * u[i, 2]
        lmom[2] += r0 * u[i, 1] - r1 * u[i, 0]
        u2 += u[i, 0] * u[i, 0] + u[i, 1] * u[i, 1] + u[i, 2] * u[i, 2]
        d0 = u[i, 0] - um[0]
        d1 = u[i, 1] - um[1]
        d2 = u[i, 2] - um[2]
        du2_max = max(du2_max, d0 * d0 + d1 * d1 + d2 * d2)
        r2_max = max(r2_max, r0 * r0 + r1 * r1 + r2 * r2)
    rr[1, 0] = rr[0, 1]
    rr[2, 0] = rr[0, 2]
    rr[2, 1] = rr[1, 2]
    return c, um, rr, lmom, u2, du2_max, r2_max


def drop_diagnostics(
    x: np.ndarray,
    u: np.ndarray,
    mass: float,
    spacing: float,
    surface_points: np.ndarray | None = None,
    volume: float | None = None,
) -> dict:
    """Every per-step diagnostic as a flat dict of SI floats (omega in rev/s).

    ``volume``: the enclosed volume when the caller has it already (the step's own
    triangulation of the same surface points, ``step.MPSDrop.surface_volume``); otherwise it
    is computed from ``surface_points`` (a fresh triangulation), NaN without them."""
    c, um, rr, lmom, u2, du2_max, r2_max = _cloud_sums(
        np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(u, dtype=np.float64)
    )
    n = len(x)
    # eq. (13) about the centroid: sum dm [(r.r) E - r r^T]
    inertia = mass * (np.trace(rr) * np.eye(3) - rr)
    L = mass * lmom
    omega = np.linalg.solve(inertia, L) / (2 * math.pi)
    # H from the second moments, each particle a cube adding l0^2/12 (``aspect_ratio``)
    m = np.diag(rr) / n + spacing * spacing / 12.0
    out = {
        "centroid_x": c[0],
        "centroid_y": c[1],
        "centroid_z": c[2],
        "velocity_x": um[0],
        "velocity_y": um[1],
        "velocity_z": um[2],
        "H": float(math.sqrt(0.5 * (m[0] + m[1]) / m[2])),
        "omega_x": omega[0],
        "omega_y": omega[1],
        "omega_z": omega[2],
        "Lx": L[0],
        "Ly": L[1],
        "Lz": L[2],
        "Ixx": inertia[0, 0],
        "Iyy": inertia[1, 1],
        "Izz": inertia[2, 2],
        "Ixy": inertia[0, 1],
        "Ixz": inertia[0, 2],
        "Iyz": inertia[1, 2],
        "kinetic_energy": 0.5 * mass * u2,
        "max_speed_rel": math.sqrt(du2_max),
        "max_radius": math.sqrt(r2_max),
    }
    if volume is not None:
        out["volume"] = float(volume)
    elif surface_points is not None and len(surface_points) >= 4:
        _, vol = vertex_areas_and_volume(surface_points, c)
        out["volume"] = vol
    else:
        out["volume"] = math.nan
    return out


@njit(cache=True)
def _component_sizes(ptr, idx):
    """Sizes of the connected pieces of the symmetric CSR graph (ptr, idx), by breadth-first
    search from each unvisited particle in index order (serial, deterministic)."""
    n = ptr.shape[0] - 1
    seen = np.zeros(n, np.bool_)
    queue = np.empty(n, np.int64)
    sizes = np.empty(n, np.int64)
    pieces = 0
    for s in range(n):
        if seen[s]:
            continue
        seen[s] = True
        queue[0] = s
        head = 0
        tail = 1
        while head < tail:
            i = queue[head]
            head += 1
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                if not seen[j]:
                    seen[j] = True
                    queue[tail] = j
                    tail += 1
        sizes[pieces] = tail
        pieces += 1
    return sizes[:pieces]


def fragments(ptr: np.ndarray, idx: np.ndarray) -> tuple[int, float]:
    """(number of connected pieces, fraction of particles in the largest) of the particle
    set, two particles being connected when they are neighbours (within r_e, the CSR lists
    of ``neighbours.neighbour_list``).  One piece holding every particle is one drop; a
    drop that breaks up (or sheds particles) has more pieces.  (A numba breadth-first search:
    ~0.2 ms at N = 7 216, where scipy's connected_components with its matrix set-up took ~5 ms.)"""
    n = len(ptr) - 1
    if n == 0:
        return 0, 1.0
    sizes = _component_sizes(np.asarray(ptr, np.int64), np.asarray(idx))
    return len(sizes), float(sizes.max() / n)
