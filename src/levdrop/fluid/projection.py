"""The exact projection of the MPS pressure step (scene key numerics.mps.projection_iterations).

Eq. (11) solves L P = s on the interior particles, with L the MPS Laplacian and the source
s = (rho/dt) D u* - gamma rho/dt^2 (d - d0)/d0 (``step.MPSDrop.ppe_system``), and the step then
corrects u^{n+1} = u* - (dt/rho) G P with the scene's pressure gradient G (``terms``).  The
divergence that u^{n+1} is left with, measured with the same D at the same positions, is

    D u^{n+1} = gamma (d0 - d)/(d0 dt) + (dt/rho) (L - D G) P,

so the projection is exact only where the Laplacian equals the divergence of the gradient.  In
MPS they differ (L is the compact kernel sum; D G reaches over 2 r_e, and near the free surface
G carries the boundary term of the surface particles): eq. (11) is an *approximate projection*
in the sense of Almgren, Bell & Szymczak (1996, SIAM J. Sci. Comput. 17, 358) and Almgren, Bell
& Crutchfield (2000, SIAM J. Sci. Comput. 22, 1139), whose left-over divergence the next step's
source removes.  That removal is a step late.  The part (I - L^-1 D G) P of each step's pressure
acts at the step after, and what acts at step n is a weighted sum of the pressures of the steps
before it: a delay of a fraction of dt in the capillary restoring force.  A delay tau in the
restoring force of an oscillator feeds it energy at the rate omega^2 tau, so the l = 2 drop's
damping rate falls in proportion to omega^2 dt whatever its viscosity.  That is the decay error's
growth with the step of paper/mps.md section 6, measured before its cause was known: -3.4 /
-5.0 / -4.6 /s between dt = 20 and 200 us at nu = 10 / 20 / 40 mm^2/s, about the same at
eps = 0.025 and 0.05 (a linear effect).

With ``iterations`` = k > 0 the pressure of eq. (11) is refined to the solution of the exact
projection D G P = s (the same Dirichlet surface pressure, the same source) by k iterations of
flexible GMRES (Saad 1993, SIAM J. Sci. Comput. 14, 461; right preconditioned, so that each
iteration's residual is the true one) preconditioned by L^-1: the PPE's own conjugate gradients
at the loose tolerance PRECONDITIONER_RTOL (a preconditioner that changes from one application
to the next, which is what the flexible variant allows).  D G is not symmetric, so CG does not
apply; GMRES's residual is the smallest over its Krylov space, so it does not grow with k.  The
step's velocity correction is then the gradient of that pressure, and its divergence is the
target to the residual GMRES reaches.  Measured on the l = 2 drop at a/12 (semi-implicit, 30 ms,
fitted against the exact viscous mode; paper/mps.md section 6): the damping rate's change from
dt = 20 to 200 us falls from -5.0 to -0.3 /s when the projection is converged (a scratch
re-projection to convergence), and with 4 / 8 iterations the 200 us step's period and decay
errors fall from +0.65 % and +13.9 % to +0.08 / +0.11 % and +5.3 / +4.3 %; at 400 us, 4
iterations give -0.03 % and +5.5 % (without: +1.02 %, +20.6 %).

k = 0 (the default) is the article's approximate projection, unchanged: nothing here runs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import operators as ops
from .ppe import conjugate_gradients
from .terms import pressure_gradients

if TYPE_CHECKING:
    from .step import MPSDrop, ParticleGeometry, PPESystem

DIM = 3
# relative residual of the inner L^-1 solves (the preconditioner): FGMRES corrects what they
# leave, so they need not be tight (paper/mps.md section 6)
PRECONDITIONER_RTOL = 0.1
PRECONDITIONER_MAXITER = 200


def projected_pressure(
    drop: MPSDrop,
    geo: ParticleGeometry,
    system: PPESystem,
    pressure: np.ndarray,
    areas: np.ndarray | None,
    iterations: int,
) -> tuple[np.ndarray, int, float, float]:
    """The pressure of eq. (11), ``pressure`` (N,), refined by ``iterations`` FGMRES iterations on
    D G P = source over ``system``'s interior rows (surface rows kept: they are Dirichlet).

    ``areas``: this step's surface area elements when the step has them (else computed here once,
    as the correction would).  The gradient is affine in P at a fixed gauge P0 only: the caller
    holds ``drop.pressure_gauge`` (``terms.pressure_gauge``) from before this call through the
    correction that applies the result (``MPSDrop.step`` does).  Returns (pressure, inner CG
    iterations, |s - D G P| / |s - D G P0| as GMRES estimates it at the end, |s - D G P0| / |s|)
    with P0 the pressure passed in."""
    if iterations <= 0 or system.A is None:
        return pressure, 0, 1.0, 0.0
    sidx = geo.surface_index
    if areas is None and len(sidx) >= 4:
        areas = drop.surface_element_areas(geo.surface_points, sidx)[0]
    gradient = pressure_gradients[drop.p.pressure_gradient]
    nb = geo.neighbours
    rows = np.flatnonzero(system.inner).astype(np.int64)
    coef = DIM / drop.d_lattice

    def div_grad(p_full: np.ndarray) -> np.ndarray:
        g = np.ascontiguousarray(gradient(drop, geo, p_full, areas))
        return ops.divergence(drop.x, g, nb.ptr, nb.idx, geo.pair_weights, coef)[rows]

    def div_grad_linear(z: np.ndarray) -> np.ndarray:
        """D G z for an interior change z (zero on the Dirichlet rows): G's gauge and its area mean
        of the surface pressure (``terms``) are offsets that z does not change, so this is the
        gradient of z alone at gauge 0 (no difference of two large numbers)."""
        held = drop.pressure_gauge
        drop.pressure_gauge = 0.0
        try:
            return div_grad(z)
        finally:
            drop.pressure_gauge = held

    base = div_grad(pressure)
    source = system.source[system.inner]
    r0 = source - base
    beta = float(np.linalg.norm(r0))
    scale = max(float(np.linalg.norm(source)), 1e-300)
    if beta == 0.0:
        return pressure, 0, 0.0, 0.0
    A = system.A
    m = len(rows)
    zero = np.zeros(m)
    inner_its = 0
    V = np.empty((iterations + 1, m))
    Z = np.empty((iterations, m))
    H = np.zeros((iterations + 1, iterations))
    V[0] = r0 / beta
    trial = np.zeros_like(pressure)
    k = 0
    for j in range(iterations):
        # z = L^-1 v (zero Dirichlet rows): A = -L on the interior, so A z = -v
        z, its, _ = conjugate_gradients(
            A.indptr,
            A.indices,
            A.data,
            np.ascontiguousarray(-V[j]),
            zero,
            system.M,
            PRECONDITIONER_RTOL,
            PRECONDITIONER_MAXITER,
        )
        inner_its += its if its >= 0 else PRECONDITIONER_MAXITER  # -1: stopped at the cap
        Z[j] = z
        trial[rows] = z
        w = div_grad_linear(trial)
        for i in range(j + 1):  # modified Gram-Schmidt
            H[i, j] = float(w @ V[i])
            w = w - H[i, j] * V[i]
        H[j + 1, j] = float(np.linalg.norm(w))
        k = j + 1
        if H[j + 1, j] <= 1e-14 * beta:  # the Krylov space holds the solution
            break
        V[j + 1] = w / H[j + 1, j]
    e1 = np.zeros(k + 1)
    e1[0] = beta
    y = np.linalg.lstsq(H[: k + 1, :k], e1, rcond=None)[0]
    left = float(np.linalg.norm(e1 - H[: k + 1, :k] @ y))
    out = pressure.copy()
    out[rows] = pressure[rows] + y @ Z[:k]
    return out, inner_its, left / beta, beta / scale
