"""What the run does around the step, made cheap (issue 16, goal 2), gives the same numbers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from levdrop.fluid.diagnostics import (
    angular_momentum,
    aspect_ratio,
    drop_diagnostics,
    fragments,
    inertia_tensor,
)
from levdrop.fluid.lattice import initial_particles
from levdrop.fluid.neighbours import neighbour_list
from levdrop.fluid.parameters import MPSParameters, stability_limits
from levdrop.fluid.step import MPSDrop

A = 1.0e-3


def _params(ratio=6):
    return MPSParameters(
        density=1260.0, surface_tension=63.4e-3, kinematic_viscosity=20e-6, particle_spacing=A / ratio
    )


def test_fragments_agree_with_scipy_connected_components():
    """Three clouds far apart plus two lone particles: 5 pieces; the numba search must give
    scipy's count and largest piece exactly (integers)."""
    rng = np.random.default_rng(3)
    clouds = [rng.normal(size=(n, 3)) * 0.3 + 10.0 * k for k, n in enumerate((300, 120, 40))]
    x = np.concatenate(clouds + [np.array([[50.0, 0, 0], [-50.0, 0, 0]])])
    nb = neighbour_list(x, 0.6)
    graph = csr_matrix((np.ones(len(nb.idx), dtype=np.int8), nb.idx, nb.ptr), shape=(len(x), len(x)))
    count, labels = connected_components(graph, directed=False)
    pieces, largest = fragments(nb.ptr, nb.idx)
    assert pieces == count
    assert largest == np.bincount(labels).max() / len(x)


def test_diagnostics_equal_the_numpy_formulas():
    """The one-pass kernel against the eq. (13) / second-moment formulas it replaces: equal up to
    the round-off of a different summation order (~N eps = 1e-13 relative for N = 900)."""
    x, _ = initial_particles((1e-3, -2e-3, 5e-3), A, A / 6, lattice="ring_shells", deformation_l2=0.1)
    rng = np.random.default_rng(0)
    u = rng.normal(size=x.shape) * 1e-2 + np.array([0.1, 0.0, -0.2])
    mass = 1260.0 * (A / 6) ** 3
    dg = drop_diagnostics(x, u, mass, A / 6, volume=1.0)
    c = x.mean(axis=0)
    inertia = inertia_tensor(x, mass, c)
    L = angular_momentum(x, u, mass, c)
    omega = np.linalg.solve(inertia, L) / (2 * np.pi)
    ref = {
        "H": aspect_ratio(x, A / 6),
        "Lx": L[0],
        "Lz": L[2],
        "omega_y": omega[1],
        "Ixx": inertia[0, 0],
        "Ixz": inertia[0, 2],
        "kinetic_energy": 0.5 * mass * float((u * u).sum()),
        "max_speed_rel": float(np.sqrt(((u - u.mean(axis=0)) ** 2).sum(axis=1)).max()),
        "max_radius": float(np.sqrt(((x - c) ** 2).sum(axis=1)).max()),
        "centroid_z": c[2],
        "velocity_x": u[:, 0].mean(),
    }
    for k, v in ref.items():
        assert dg[k] == pytest.approx(v, rel=1e-11, abs=1e-14 * abs(inertia[0, 0]) if k == "Ixz" else 0), k
    assert dg["volume"] == 1.0


def test_a_step_after_geometry_is_the_step_without_it():
    """geometry() keeps what it computed for the next step: the step must come out bit for bit
    as without that call, and the kept geometry must not outlive a change of positions."""
    p = _params()
    x, u = initial_particles((0, 0, 0), A, p.particle_spacing, lattice="ring_shells", deformation_l2=0.05)
    dt = 0.5 * min(stability_limits(p, 0.0).values())
    plain, reused = MPSDrop(p, x, u), MPSDrop(p, x, u)
    for _ in range(3):
        plain.step(dt)
        geo = reused.geometry()
        reused.step(dt)
    assert np.array_equal(plain.x, reused.x) and np.array_equal(plain.u, reused.u)
    assert np.array_equal(plain.pressure, reused.pressure)
    # positions replaced (a restored state): the kept geometry is not used
    reused.x = reused.x + 1e-6
    assert reused.geometry() is not geo


def test_run_reports_its_split(tmp_path):
    """metrics.json: the end-to-end rate and where the wall time went; the shares add up to 1."""
    from levdrop.fluid.run import run_scene
    from levdrop.scene import load_scene

    scene = load_scene(
        "data/scenes/mps_l2_oscillation.yaml",
        {"numerics.mps.particle_spacing": A / 5, "numerics.end_time": 1.0e-3},
    )
    m = run_scene(scene, tmp_path, progress=False)
    s = m["run_split"]
    assert set(s["seconds"]) >= {"step", "diagnostics", "checks", "snapshots", "other"}
    assert sum(s["fractions"].values()) == pytest.approx(1.0, abs=1e-9)
    assert 0.0 <= s["overhead_fraction"] < 1.0
    assert s["particle_steps_per_second"] == pytest.approx(m["particle_steps_per_second"])
    assert s["step_particle_steps_per_second"] >= s["particle_steps_per_second"]


def test_fused_kernels_equal_the_separate_ones_bit_for_bit():
    """The one-pass kernels of the step (Verlet filter + kernel sums + pair weights, PPE matrix +
    divergence) must give exactly the numbers of the kernels they fuse: same pairs, same order,
    same operations."""
    from levdrop.fluid import operators as ops
    from levdrop.fluid.neighbours import NeighbourSearch

    p = _params()
    x, u = initial_particles((0, 0, 0), A, p.particle_spacing, lattice="ring_shells", deformation_l2=0.05)
    re = p.influence_radius
    search = NeighbourSearch(0.1)
    search(x, re)  # the kept list at x
    rng = np.random.default_rng(1)
    x2 = x + rng.normal(size=x.shape) * 1e-3 * p.particle_spacing  # within the skin
    u = rng.normal(size=x.shape) * 1e-2  # a velocity with a divergence to compare
    nb, d, dvec, m2, pw = search.with_sums(x2, re)
    assert search.fresh_searches == 1  # the kept list was used
    fresh = neighbour_list(x2, re)
    assert np.array_equal(nb.ptr, fresh.ptr) and np.array_equal(nb.idx, fresh.idx)
    for fused, sep in zip((d, dvec, m2), ops.kernel_sums(x2, nb.ptr, nb.idx, re)):
        assert np.array_equal(fused, sep)
    assert np.array_equal(pw, ops.pair_weights(x2, nb.ptr, nb.idx, re))
    surf = d < 0.9 * d.max()
    fused = ops.ppe_matrix_divergence(x2, u, nb.ptr, nb.idx, pw, surf, 2.0, 0.5)
    for a, b in zip(fused[:4], ops.ppe_matrix(x2, nb.ptr, nb.idx, re, surf, 2.0)):
        assert np.array_equal(a, b)
    div = ops.divergence(x2, u, nb.ptr, nb.idx, pw, 0.5)
    assert np.array_equal(fused[4][~surf], div[~surf]) and not fused[4][surf].any()


@pytest.mark.skipif(
    __import__("numba").config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads to choose between"
)
def test_the_thread_count_follows_the_measured_speed():
    """``threads.AdaptiveThreads`` on synthetic interval times: it probes the other count every
    ``probe_every`` intervals, keeps it when it was faster by more than ``margin``, and comes back
    when the load goes away; a difference inside the margin (noise) changes nothing."""
    import numba

    from levdrop.threads import AdaptiveThreads

    def run(tuner, per_step, intervals):
        used = []
        for _ in range(intervals):
            n = tuner.count()
            used.append(n)
            tuner.record(n, per_step[n])
        return used

    try:
        idle, loaded, noisy = {2: 0.6, 1: 1.0}, {2: 1.3, 1: 1.0}, {2: 1.0, 1: 0.97}
        tuner = AdaptiveThreads(2, probe_every=10, probe_length=2)
        assert run(tuner, idle, 30).count(1) == 4 and tuner.current == 2  # two probes, kept 2
        used = run(tuner, loaded, 20)  # 30 % slower on two threads: the next probe switches
        assert tuner.current == 1 and used[-1] == 1 and tuner.switches == 1
        run(tuner, idle, 20)  # the load is gone: the probe on two threads switches back
        assert tuner.current == 2 and tuner.switches == 2
        quiet = AdaptiveThreads(2, probe_every=10, probe_length=2)
        run(quiet, noisy, 50)
        assert quiet.current == 2 and quiet.switches == 0
        single = AdaptiveThreads(1)
        assert run(single, {1: 1.0}, 30) == [1] * 30 and single.switches == 0
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def test_one_thread_below_runs_small_work_on_one_thread_and_restores_the_count():
    """``threads.one_thread_below``: one numba thread inside the block when the work is below the
    limit, the caller's count otherwise and after the block (also when the block raises), and
    a kernel's result is the same either way (each row from one thread)."""
    import numba

    from levdrop.fluid.ppe import _matvec
    from levdrop.threads import one_thread_below

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs two numba threads")
    rng = np.random.default_rng(3)
    A = csr_matrix(rng.random((300, 300)) * (rng.random((300, 300)) < 0.05))
    v = rng.random(300)
    parallel, serial = np.empty(300), np.empty(300)
    try:
        numba.set_num_threads(2)
        with one_thread_below(10, 100):
            assert numba.get_num_threads() == 1
            _matvec(A.indptr, A.indices, A.data, v, serial)
        assert numba.get_num_threads() == 2
        with one_thread_below(100, 100):
            assert numba.get_num_threads() == 2
            _matvec(A.indptr, A.indices, A.data, v, parallel)
        with pytest.raises(RuntimeError), one_thread_below(0, 1):
            raise RuntimeError
        assert numba.get_num_threads() == 2
        # and both are the product: ~15 terms a row, round-off ~1e-15 relative, far inside 1e-12
        assert np.array_equal(parallel, serial) and np.allclose(serial, A @ v, rtol=1e-12)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
