"""`levdrop run` outputs: an interrupted run leaves nothing that looks complete and resumes
to exactly the numbers of an uninterrupted run (same scene, same numbers)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from levdrop.fluid.run import PARTIAL, run_scene
from levdrop.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
OVERRIDES = {
    "numerics.mps.particle_spacing": 1.0e-3 / 6,
    "numerics.end_time": 2.0e-3,
    "numerics.snapshot_interval": 1.0e-3,
    "drop.initial.deformation_l2": 0.05,
}


def scene():
    return load_scene(ROOT / "data" / "scenes" / "mps_static_drop.yaml", OVERRIDES)


class Interrupt:
    """A zero traction provider that interrupts the run (like Ctrl-C) once t passes t_stop."""

    def __init__(self, t_stop):
        self.t_stop = t_stop

    def __call__(self, t, surface):
        if t > self.t_stop:
            raise KeyboardInterrupt
        return np.zeros(len(surface)), np.zeros((len(surface), 3))


def test_interrupted_run_leaves_no_complete_output_and_resumes_exactly(tmp_path):
    ref = tmp_path / "ref"
    run_scene(scene(), ref, tractions=Interrupt(1.0), progress=False)
    out = tmp_path / "cut"
    with pytest.raises(KeyboardInterrupt):
        run_scene(scene(), out, tractions=Interrupt(1.3e-3), progress=False)
    # the 1 ms snapshot and the partial series exist; the outputs of a finished run do not
    assert not (out / "timeseries.csv").exists() and not (out / "metrics.json").exists()
    assert (out / PARTIAL).exists() and len(list((out / "snapshots").glob("snap_*.npz"))) == 2
    run_scene(scene(), out, resume=True, progress=False)
    a, b = pd.read_csv(ref / "timeseries.csv"), pd.read_csv(out / "timeseries.csv")
    assert len(a) == len(b) and not (out / PARTIAL).exists()
    # resuming restores positions, velocities, the pressure guess of the solver and the
    # reference densities: the continued run is the same computation, to round-off
    cols = ["t", "volume", "H", "kinetic_energy", "centroid_z"]
    np.testing.assert_allclose(b[cols].to_numpy(), a[cols].to_numpy(), rtol=1e-9, atol=1e-18)


def test_same_scene_same_numbers(tmp_path):
    m1 = run_scene(scene(), tmp_path / "1", progress=False)
    m2 = run_scene(scene(), tmp_path / "2", progress=False)
    assert (tmp_path / "1" / "timeseries.csv").read_bytes() == (
        tmp_path / "2" / "timeseries.csv"
    ).read_bytes()
    assert m1["final"] == m2["final"]


def test_the_snapshot_interval_changes_no_number(tmp_path):
    """Two runs that differ only in numerics.snapshot_interval write the same series byte for byte
    (what lets the pipeline run such a pair once: ``rundir.same_computation``, which tells them
    apart from runs that differ in any other key)."""
    from levdrop.rundir import same_computation

    other = load_scene(
        ROOT / "data" / "scenes" / "mps_static_drop.yaml", {**OVERRIDES, "numerics.snapshot_interval": 4.0e-4}
    )
    assert same_computation(scene(), other)
    run_scene(scene(), tmp_path / "1", progress=False)
    run_scene(other, tmp_path / "2", progress=False)
    assert len(list((tmp_path / "2" / "snapshots").glob("snap_*.npz"))) > len(
        list((tmp_path / "1" / "snapshots").glob("snap_*.npz"))
    )
    assert (tmp_path / "1" / "timeseries.csv").read_bytes() == (
        tmp_path / "2" / "timeseries.csv"
    ).read_bytes()
    for key, value in (("numerics.end_time", 3.0e-3), ("drop.radius", 1.1e-3), ("gravity", 9.81)):
        changed = load_scene(ROOT / "data" / "scenes" / "mps_static_drop.yaml", {**OVERRIDES, key: value})
        assert not same_computation(scene(), changed), key


class _Alternating:
    """In place of ``threads.AdaptiveThreads``: one thread and two by turns, every interval."""

    def __init__(self, most):
        self.counts, self.calls, self.used = (most,), 0, set()

    def count(self):
        import numba

        n = 1 + self.calls % 2
        self.calls += 1
        numba.set_num_threads(n)
        self.used.add(n)
        return n

    def record(self, threads, seconds_per_step):
        pass


class _One(_Alternating):
    def count(self):
        import numba

        numba.set_num_threads(1)
        return 1


@pytest.mark.skipif(
    __import__("numba").config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads to switch between"
)
@pytest.mark.parametrize("name", ["mps_static_drop", "coupled_smoke"])
def test_the_thread_count_changes_no_number(name, tmp_path, monkeypatch):
    """The run may switch numba's thread count between intervals (``threads.AdaptiveThreads``)
    only because no number depends on it: a run on one thread and a run switching between one
    and two threads every interval write the same series byte for byte (the MPS drop, and the
    coupled scene, whose intervals also evaluate the DPSM fields and stresses)."""
    import levdrop.fluid.run as run_module
    from levdrop.coupling import run_coupled  # plain MPS when the scene lists no acoustic stress

    overrides = OVERRIDES if name == "mps_static_drop" else {"numerics.end_time": 6.0e-4}
    sc = load_scene(ROOT / "data" / "scenes" / f"{name}.yaml", overrides)
    switching = []

    def alternating(most):
        switching.append(_Alternating(most))
        return switching[-1]

    monkeypatch.setattr(run_module, "AdaptiveThreads", _One)
    run_coupled(sc, tmp_path / "one", progress=False)
    monkeypatch.setattr(run_module, "AdaptiveThreads", alternating)
    run_coupled(sc, tmp_path / "switching", progress=False)
    assert switching[0].used == {1, 2} and switching[0].calls >= 3
    assert (tmp_path / "one" / "timeseries.csv").read_bytes() == (
        tmp_path / "switching" / "timeseries.csv"
    ).read_bytes()
