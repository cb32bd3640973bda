"""Neighbour search, PPE assembly and PPE solve against independent references.

* ``neighbour_list`` and the Verlet ``NeighbourSearch`` against a brute-force O(N^2)
  distance matrix (exact set, rows sorted), on random clouds, lattices and degenerate
  layouts; permutation covariance and repeatability (determinism); the kept surface pairs
  (``SurfaceNeighbourSearch``) against a fresh search of the surface;
* ``ppe_matrix`` against a dense matrix assembled from the brute-force pairs;
* the preconditioned CG solve of the PPE against a direct sparse solve, within the
  bound that its stopping rule guarantees; the two-level preconditioner symmetric
  positive definite, also when its coarse space is stale; the extrapolated warm start
  solves the same system as the plain one, within that bound, in fewer iterations;
* full MPS steps: the Verlet list gives bit-identical states to a fresh search every
  step, and two runs of the same state give identical numbers.
"""

from __future__ import annotations

import copy
import dataclasses

import numba
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from levdrop.fluid import operators as ops
from levdrop.fluid.curvature import _solve_small
from levdrop.fluid.lattice import initial_particles
from levdrop.fluid.neighbours import NeighbourSearch, SurfaceNeighbourSearch, neighbour_list
from levdrop.fluid.parameters import MPSParameters, stability_limits
from levdrop.fluid.ppe import (
    PPEPreconditioner,
    cell_aggregates,
    galerkin_coarse,
    ppe_preconditioners,
    preconditioner_operator,
)
from levdrop.fluid.step import MPSDrop

A = 1.0e-3


def brute_force(x, r):
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    n = len(x)
    return [np.flatnonzero((d2[i] < r * r) & (np.arange(n) != i)) for i in range(n)]


def assert_matches(nb, x, r):
    assert nb.ptr.dtype == np.int64 and nb.idx.dtype == np.int32
    assert len(nb.ptr) == len(x) + 1 and nb.ptr[0] == 0 and nb.ptr[-1] == len(nb.idx)
    for i, ref in enumerate(brute_force(x, r)):
        # exact set and increasing order (the contract every operator's determinism relies on)
        assert np.array_equal(nb.idx[nb.ptr[i] : nb.ptr[i + 1]], ref), i


def clouds():
    rng = np.random.default_rng(3)
    l0 = A / 6
    shells, _ = initial_particles((0, 0, 0), A, l0, lattice="spherical_shells")
    cubic, _ = initial_particles((0, 0, 0), A, l0, lattice="cubic", deformation_l2=0.3)
    far = rng.uniform(-1, 1, (300, 3)) * 1e-3
    far[0] = (1.0, -2.0, 3.0)  # a stray particle metres away: the grid must coarsen, not explode
    return {
        "random": (rng.uniform(-1, 1, (700, 3)) * 1e-3, 0.25e-3),
        "shells+jitter": (shells + 0.1 * l0 * rng.standard_normal(shells.shape), 2.1 * l0),
        "cubic spheroid": (cubic, 2.1 * l0),  # lattice distances exactly at cell-boundary multiples
        "stray particle": (far, 0.3e-3),
        "plane": (np.column_stack([rng.uniform(0, 1e-3, (400, 2)), np.zeros(400)]), 0.1e-3),
        "one cell": (rng.uniform(0, 1e-5, (50, 3)), 1.0),
        "duplicates": (np.repeat(rng.uniform(0, 1e-3, (40, 3)), 3, axis=0), 0.3e-3),
    }


@pytest.mark.parametrize("name", list(clouds()))
def test_neighbour_list_matches_brute_force(name):
    x, r = clouds()[name]
    assert_matches(neighbour_list(x, r), x, r)


def test_neighbour_list_edge_cases():
    # strict inequality: a pair exactly r apart (r a power of two: exact arithmetic) is not a pair
    x = np.array([[0.0, 0.0, 0.0], [0.25, 0.0, 0.0], [0.0, 0.125, 0.0]])
    nb = neighbour_list(x, 0.25)
    assert np.array_equal(nb.idx[nb.ptr[0] : nb.ptr[1]], [2])
    assert np.array_equal(nb.idx[nb.ptr[1] : nb.ptr[2]], [])
    assert neighbour_list(np.zeros((0, 3)), 1.0).ptr.tolist() == [0]
    assert neighbour_list(np.zeros((1, 3)), 1.0).ptr.tolist() == [0, 0]


def test_neighbour_list_is_deterministic_and_permutation_covariant():
    x, r = clouds()["shells+jitter"]
    a, b = neighbour_list(x, r), neighbour_list(x.copy(), r)
    assert np.array_equal(a.ptr, b.ptr) and np.array_equal(a.idx, b.idx)
    perm = np.random.default_rng(5).permutation(len(x))
    c = neighbour_list(x[perm], r)
    inv = np.argsort(perm)
    for i in range(0, len(x), 7):
        got = np.sort(perm[c.idx[c.ptr[inv[i]] : c.ptr[inv[i] + 1]]])
        assert np.array_equal(got, a.idx[a.ptr[i] : a.ptr[i + 1]])


def test_verlet_search_equals_fresh_search():
    rng = np.random.default_rng(7)
    l0 = A / 6
    r = 2.1 * l0
    x, _ = initial_particles((0, 0, 0), A, l0, lattice="spherical_shells")
    search = NeighbourSearch(skin=0.1)
    moves = [0.01 * l0 * rng.standard_normal(x.shape) for _ in range(12)]
    moves[5] = 0.3 * l0 * rng.standard_normal(x.shape)  # beyond the skin: must search afresh
    for k, dx in enumerate(moves):
        x = x + dx
        radius = r if k != 8 else 1.05 * r  # a larger radius than the list was built for
        got, ref = search(x, radius), neighbour_list(x, radius)
        assert np.array_equal(got.ptr, ref.ptr) and np.array_equal(got.idx, ref.idx), k
    assert 2 <= search.fresh_searches < len(moves)  # the filter path was used, and the jump caught
    # a common translation changes no distance: no fresh search, however large
    before = search.fresh_searches
    for shift in (1e-3, 5e-3):
        y = x + np.array([shift, -shift, 0.5 * shift])
        got, ref = search(y, r), neighbour_list(y, r)
        assert np.array_equal(got.ptr, ref.ptr) and np.array_equal(got.idx, ref.idx)
    assert search.fresh_searches == before
    with pytest.raises(ValueError):
        NeighbourSearch(skin=-0.1)


def test_surface_pairs_equal_a_fresh_search_of_the_surface():
    # SurfaceNeighbourSearch against neighbour_list of the surface particles, which the brute force
    # above checks: the same pairs in the same order, while the kept list is valid, after a jump
    # beyond its skin, and when a surface particle is not among the candidates it was built for
    rng = np.random.default_rng(11)
    l0 = A / 6
    window = 2.5 * l0
    x, _ = initial_particles((0, 0, 0), A, l0, lattice="spherical_shells")
    radius = np.linalg.norm(x, axis=1)
    search = SurfaceNeighbourSearch(skin=0.2)
    for k in range(10):
        x = x + (0.3 if k == 4 else 0.01) * l0 * rng.standard_normal(x.shape)
        # a surface set that changes from call to call, and on call 7 takes particles from
        # deeper inside than the candidates of the list in use
        depth = 1.5 * l0 if k != 7 else 3.5 * l0
        surface = np.flatnonzero(radius > radius.max() - depth - 0.1 * l0 * rng.random(len(x)))
        candidates = radius > radius.max() - 2.0 * l0
        got, ref = search(x, surface, candidates, window), neighbour_list(x[surface], window)
        assert np.array_equal(got.ptr, ref.ptr) and np.array_equal(got.idx, ref.idx), k
    # built at the start, after the jump of call 4 and for call 7's deeper surface; kept otherwise
    assert search.fresh_searches == 3
    with pytest.raises(ValueError):
        SurfaceNeighbourSearch(skin=-1.0)


def _drop_state(n_over=6, steps=3, lattice="spherical_shells"):
    l0 = A / n_over
    p = MPSParameters(density=1260.0, surface_tension=63.4e-3, kinematic_viscosity=20e-6, particle_spacing=l0)
    x, u = initial_particles((0, 0, 0), A, l0, lattice=lattice, deformation_l2=0.1)
    drop = MPSDrop(p, x, u)
    dt = 0.5 * min(stability_limits(p, 0.0).values())
    for _ in range(steps):
        drop.step(dt)
    return drop, dt


def test_ppe_matrix_matches_dense_reference():
    drop, _ = _drop_state()
    x, re = drop.x, drop.p.influence_radius
    nb = neighbour_list(x, re)
    surf = drop.surface
    coef = 6.0 / (drop.lam0 * drop.d_lattice)
    row_of, indptr, indices, data = ops.ppe_matrix(x, nb.ptr, nb.idx, re, surf, coef)
    inner = np.flatnonzero(~surf)
    assert np.array_equal(np.flatnonzero(row_of >= 0), inner)
    assert np.array_equal(row_of[inner], np.arange(len(inner)))
    m = len(inner)
    got = sp.csr_matrix((data, indices, indptr), shape=(m, m)).toarray()
    # reference: dense weights from the brute-force distance matrix
    r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=2))
    np.fill_diagonal(r, np.inf)
    w = np.where(r < re, re / r - 1.0, 0.0)
    ref = -coef * w[np.ix_(inner, inner)]
    ref[np.arange(m), np.arange(m)] = coef * w[inner].sum(axis=1)
    # same terms summed in a different order: round-off of a ~30-term sum
    assert np.allclose(got, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    assert np.array_equal(got, got.T)  # symmetric bit for bit (w_ij from the same distance)
    # diagonal first in each row
    assert np.all(data[indptr[:-1]] > 0) and np.array_equal(indices[indptr[:-1]], np.arange(m))


def _system(drop, dt):
    """The PPE system of the drop's current state, built as solve_ppe builds it."""
    p, re = drop.p, drop.p.influence_radius
    nb = neighbour_list(drop.x, re)
    d, _, _ = ops.kernel_sums(drop.x, nb.ptr, nb.idx, re)
    surf = drop.surface
    coef = 6.0 / (drop.lam0 * drop.d_lattice)
    row_of, indptr, indices, data = ops.ppe_matrix(drop.x, nb.ptr, nb.idx, re, surf, coef)
    psurf = np.where(surf, 2 * p.surface_tension / A, 0.0)
    return nb, d, surf, psurf, sp.csr_matrix((data, indices, indptr)), row_of >= 0


@pytest.mark.parametrize("kind", ["two_level", "jacobi"])
def test_ppe_solve_matches_direct_solve(kind):
    drop, dt = _drop_state()
    nb, d, surf, psurf, Amat, inner = _system(drop, dt)
    drop.preconditioner = ppe_preconditioners[kind](drop.p.particle_spacing)
    if kind == "two_level":  # the coarse correction also at this small size (default: N >= 2 000)
        drop.preconditioner = PPEPreconditioner(aggregate_size=4.0 * drop.p.particle_spacing, min_rows=0)
    ustar = drop.u + 1e-3 * np.random.default_rng(2).standard_normal(drop.u.shape)
    geo = dataclasses.replace(
        drop.geometry(),
        neighbours=nb,
        pair_weights=ops.pair_weights(drop.x, nb.ptr, nb.idx, drop.p.influence_radius),
        number_density=d,
        surface=surf,
    )
    pres, its, res = drop.solve_ppe(geo, ustar, psurf, dt)
    # the right-hand side, rebuilt independently of solve_ppe's code path
    p = drop.p
    div = ops.divergence(
        drop.x,
        ustar,
        nb.ptr,
        nb.idx,
        ops.pair_weights(drop.x, nb.ptr, nb.idx, p.influence_radius),
        3 / drop.d_lattice,
    )
    src = p.density / dt * div - p.density * p.density_correction / dt**2 * (d - drop.d_ref) / drop.d_ref
    lap = 6.0 / (drop.lam0 * drop.d_lattice)
    pw = ops.pair_weights(drop.x, nb.ptr, nb.idx, p.influence_radius)
    b = (-src + ops.dirichlet_rhs(nb.ptr, nb.idx, pw, surf, lap, psurf))[inner]
    direct = spsolve(Amat.tocsc(), b)
    rtol = p.solver_rtol
    # CG stops at |b - A x| <= rtol |b|; then |x - x*| <= cond(A) rtol |x*| (cond from the spectrum)
    assert np.linalg.norm(Amat @ pres[inner] - b) <= rtol * np.linalg.norm(b) * (1 + 1e-6)
    ev = np.linalg.eigvalsh(Amat.toarray())
    assert ev[0] > 0  # SPD, as CG needs
    assert np.linalg.norm(pres[inner] - direct) <= (ev[-1] / ev[0]) * rtol * np.linalg.norm(direct)
    assert np.array_equal(pres[surf], psurf[surf]) and its > 0 and res <= rtol * (1 + 1e-6)
    assert kind == "jacobi" or drop.preconditioner.builds == 1  # the coarse correction was in use


def test_the_default_solver_tolerance_moves_a_step_far_less_than_the_flow():
    """The default CG tolerance (1e-6, ``parameters.MPSParameters.solver_rtol``) against a solve
    to 1e-13 from the same state: CG still iterates (at 1e-5 it stopped at the extrapolated
    guess at a/12), and the step's velocities and pressures move by < 1e-4 of the flow's largest
    speed and of the surface pressure's range, a fortieth of the smallest error the study
    reports for the drop (the l = 2 period at a/12, +0.28 %).  The error does not build up over
    steps: the velocity it leaves is dt/rho grad(dP) with dP = 0 on the Dirichlet surface, which
    the next step's projection removes (to the mismatch of the discrete gradient and
    Laplacian).  Measured here: 7 iterations, 1.2e-6 of the speed, 1.4e-5 of the pressure range
    (a/12: 4 iterations, 2.0e-6 of the speed and 2.4e-5 of the l = 2 mode's pressure swing,
    ``benchmarks/bench_ppe_tolerance.py``)."""
    drop, dt = _drop_state(steps=20, lattice="ring_shells")
    assert drop.p.solver_rtol == 1e-6
    exact = copy.deepcopy(drop)
    exact.p = dataclasses.replace(exact.p, solver_rtol=1e-13)
    exact.step(dt)
    info = drop.step(dt)
    assert info.cg_iterations >= 1
    assert np.array_equal(drop.surface, exact.surface)
    speed = np.abs(exact.u).max()
    swing = np.ptp(exact.pressure[exact.surface])
    assert np.abs(drop.u - exact.u).max() < 1e-4 * speed
    assert np.abs(drop.pressure - exact.pressure).max() < 1e-4 * swing


def test_the_extrapolated_warm_start_solves_the_same_system_in_fewer_iterations():
    drop, dt = _drop_state(steps=8)
    assert np.array_equal(drop.pressure_guess(), 2.0 * drop.pressure - drop.pressure_previous)
    start = MPSDrop(drop.p, drop.x, drop.u)  # no solved pressure yet: the last one (zero) alone
    assert start.pressure_previous is None and start.pressure_guess() is start.pressure
    _, _, _, _, Amat, _ = _system(drop, dt)
    ev = np.linalg.eigvalsh(Amat.toarray())
    cond, rtol = ev[-1] / ev[0], drop.p.solver_rtol
    its_plain, its_extrapolated = [], []
    for _ in range(8):
        plain = copy.deepcopy(drop)  # the same state and caches, started from P^n alone
        plain.pressure_previous = None
        its_plain.append(plain.step(dt).cg_iterations)
        its_extrapolated.append(drop.step(dt).cg_iterations)
        surf, inner = drop.surface, ~drop.surface
        # the same system (its Dirichlet rows equal bit for bit) from two starts: CG stops at
        # |b - A x| <= rtol |b|, so each solution is within cond(A) rtol of the exact one, and
        # the two within twice that (cond from the spectrum eight steps earlier: 1 % margin)
        assert np.array_equal(drop.surface, plain.surface)
        assert np.array_equal(drop.pressure[surf], plain.pressure[surf])
        diff = np.linalg.norm(drop.pressure[inner] - plain.pressure[inner])
        assert diff <= 2.02 * cond * rtol * np.linalg.norm(plain.pressure[inner])
    # measured: 12-13 against 14 iterations per step here (the two differ by 4-7e-9 against the
    # bound's 2.8e-7, cond 13.7); 12.8 against 19.0 at a/12 (benchmarks/bench_mps.py)
    assert sum(its_extrapolated) < sum(its_plain), (its_extrapolated, its_plain)


def _dense_preconditioner(op, m):
    return np.column_stack([op.matvec(e) for e in np.eye(m)])


def test_two_level_preconditioner_is_spd_also_when_stale():
    drop, dt = _drop_state(steps=1)
    _, _, _, _, A0, inner0 = _system(drop, dt)
    pc = PPEPreconditioner(aggregate_size=4.0 * drop.p.particle_spacing, refresh_steps=1000, min_rows=0)
    M0 = _dense_preconditioner(
        preconditioner_operator(pc.arrays(A0, np.flatnonzero(inner0), drop.x)), A0.shape[0]
    )
    for _ in range(15):  # let the particles and the surface set move on; keep the old coarse space
        drop.step(dt)
    _, _, _, _, A1, inner1 = _system(drop, dt)
    assert not np.array_equal(inner0, inner1) or A0.nnz != A1.nnz or not np.allclose(A0.data, A1.data)
    M1 = _dense_preconditioner(
        preconditioner_operator(pc.arrays(A1, np.flatnonzero(inner1), drop.x)), A1.shape[0]
    )
    assert pc.builds == 1
    for M in (M0, M1):
        # symmetric to round-off of the coarse solve, positive definite (what CG requires)
        assert np.abs(M - M.T).max() <= 1e-10 * np.abs(M).max()
        assert np.linalg.eigvalsh(0.5 * (M + M.T))[0] > 0


def test_aggregates_and_galerkin_matrix():
    drop, dt = _drop_state(steps=1)
    _, _, _, _, Amat, inner = _system(drop, dt)
    rows = np.flatnonzero(inner).astype(np.int64)
    size = 4.0 * drop.p.particle_spacing
    agg, mc = cell_aggregates(drop.x, rows, size)
    # each aggregate is one cube of side `size`
    cells = np.floor((drop.x[rows] - drop.x[rows].min(axis=0)) / size).astype(int)
    for c in range(mc):
        assert len(np.unique(cells[agg == c], axis=0)) == 1
    assert len(np.unique(cells, axis=0)) == mc
    cptr, cols, vals = galerkin_coarse(
        Amat.indptr.astype(np.int64), Amat.indices.astype(np.int64), Amat.data, agg, mc
    )
    P = sp.csr_matrix((np.ones(len(rows)), (np.arange(len(rows)), agg)), shape=(len(rows), mc))
    ref = (P.T @ Amat @ P).toarray()
    got = sp.csr_matrix((vals, cols, cptr), shape=(mc, mc)).toarray()
    assert np.allclose(got, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_small_solver_matches_lapack():
    rng = np.random.default_rng(11)
    for k in range(50):
        m = rng.standard_normal((7, 7))
        if k % 2:
            m = m @ m.T + 1e-3 * np.eye(7)  # the SPD normal equations of the curvature fit
        b = rng.standard_normal(7)
        out = np.empty(7)
        _solve_small(m.copy(), b.copy(), out)
        # backward-stable elimination: error ~ cond * machine epsilon
        assert np.linalg.norm(out - np.linalg.solve(m, b)) <= 1e-13 * np.linalg.cond(m) * np.linalg.norm(out)
    out = np.empty(3)
    _solve_small(np.zeros((3, 3)), np.ones(3), out)
    assert np.all(np.isnan(out))


def test_verlet_steps_are_bit_identical_to_fresh_search_steps_and_deterministic():
    runs = []
    for skin in (0.1, None, 0.1):
        l0 = A / 6
        p = MPSParameters(
            density=1260.0,
            surface_tension=63.4e-3,
            kinematic_viscosity=20e-6,
            particle_spacing=l0,
            neighbour_skin=skin,
        )
        x, u = initial_particles((0, 0, 0), A, l0, lattice="cubic", deformation_l2=0.05)  # fast transient
        drop = MPSDrop(p, x, u)
        dt = 0.5 * min(stability_limits(p, 0.0).values())
        for _ in range(12):
            drop.step(dt)
        runs.append(drop)
    for other in runs[1:]:
        assert np.array_equal(runs[0].x, other.x) and np.array_equal(runs[0].pressure, other.pressure)
    assert 1 < runs[0].neighbour_search.fresh_searches < 12


def test_steps_do_not_depend_on_the_thread_count():
    # every parallel kernel writes per-particle results from sorted neighbour rows, the
    # serial parts are fixed-order: the numbers must not depend on how the loops are split
    states = []
    before = numba.get_num_threads()
    try:
        for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
            numba.set_num_threads(threads)
            drop, _ = _drop_state(steps=6)
            states.append((drop.x.copy(), drop.pressure.copy()))
    finally:
        numba.set_num_threads(before)
    for x, p in states[1:]:
        assert np.array_equal(x, states[0][0]) and np.array_equal(p, states[0][1])
