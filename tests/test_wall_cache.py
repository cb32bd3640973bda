"""The on-disk DPSM wall cache (acoustics/wall_cache.py): a loaded entry is the factors the
process would compute, bit for bit, and the cache never makes a solve fail or differ.

Reference: the same solver built without a cache in the same process (so with the same
LAPACK thread count). A small box (a few hundred wall sources) keeps each build short.
"""

import dataclasses

import numpy as np
import pytest

from levdrop.acoustics import wall_cache
from levdrop.acoustics.dpsm import DPSMSolver
from levdrop.scene import load_scene
from levdrop.threads import lapack_identity

SCENE = load_scene("data/scenes/article_a1p0.yaml")
# the article's box with 12 mm wall cells: 338 sources, a build of ~0.1 s
NUMERICS = dataclasses.replace(SCENE.numerics.dpsm, wall_source_spacing=12e-3, wall_source_offset=9e-3)
FREQ = SCENE.drive("f1").frequency

pytestmark = pytest.mark.skipif(
    lapack_identity() is None, reason="scipy's OpenBLAS not found: nothing is cached"
)


def solver(cache=None, medium=SCENE.medium):
    return DPSMSolver(SCENE.box, medium, FREQ, NUMERICS, cache=cache)


def factors_equal(a, b):
    return all(np.array_equal(x, y) for x, y in zip(a[:3], b[:3])) and a[3] == b[3]


@pytest.fixture
def cache(tmp_path):
    return wall_cache.WallCache(tmp_path / "cache")


def test_a_loaded_entry_is_the_computed_factors_bit_for_bit(cache):
    plain = solver()
    first = solver(cache)
    assert (first.wall_factorisations, first.wall_cache_loads) == (1, 0)
    assert len(list(cache.directory.glob("*.walls.npz"))) == 1
    second = solver(cache)
    assert (second.wall_factorisations, second.wall_cache_loads) == (0, 1)
    assert (
        factors_equal(plain._wall_lu, second._wall_lu) and plain.condition_number == second.condition_number
    )
    # and what follows from them: the driven field at the drop's centre, equal to the last bit
    p = np.array([[0.0, 0.0, -1.5e-3], [0.01, 0.02, 0.005]])
    drive = SCENE.drive("f1")
    assert np.array_equal(plain.solve(drive).pressure(p), second.solve(drive).pressure(p))


def test_another_input_or_thread_count_is_another_entry(cache):
    solver(cache)
    lossier = dataclasses.replace(SCENE.medium, loss_factor=2 * SCENE.medium.loss_factor)
    other = solver(cache, medium=lossier)
    assert (other.wall_factorisations, other.wall_cache_loads) == (1, 0)
    assert len(list(cache.directory.glob("*.walls.npz"))) == 2
    # OpenBLAS's LU differs in the last bits between thread counts (and CPU kernels): the
    # LAPACK as it runs is in the key
    args = ({"a": np.arange(3.0)}, {"k": 1 + 2j})
    one, two = "OpenBLAS 0.3.28 | Haswell | 1 threads", "OpenBLAS 0.3.28 | Haswell | 2 threads"
    assert wall_cache.wall_key(*args, one) != wall_cache.wall_key(*args, two)
    assert wall_cache.wall_key(*args, one) == wall_cache.wall_key(*args, one)


@pytest.mark.parametrize("damage", ["truncated", "empty", "other_key"])
def test_a_damaged_or_foreign_entry_is_recomputed_not_used(cache, damage):
    plain = solver()
    solver(cache)
    (entry,) = cache.directory.glob("*.walls.npz")
    if damage == "truncated":
        entry.write_bytes(entry.read_bytes()[: entry.stat().st_size // 2])
    elif damage == "empty":
        entry.write_bytes(b"")
    else:  # an entry of another system under this name (a hash prefix collision, or a copied file)
        fact = plain._wall_lu
        with open(entry, "wb") as fh:
            np.savez(fh, key=np.array("another"), lu=fact[0], piv=fact[1], d=fact[2], cond=np.array(fact[3]))
    again = solver(cache)
    assert (again.wall_factorisations, again.wall_cache_loads) == (1, 0)
    assert factors_equal(plain._wall_lu, again._wall_lu)
    assert solver(cache).wall_cache_loads == 1  # written again, whole


def test_a_refused_write_warns_once_and_the_solve_goes_on(tmp_path, capsys, monkeypatch):
    blocker = tmp_path / "not_a_directory"
    blocker.write_text("a file where the cache directory should be")
    monkeypatch.setattr(wall_cache, "_warned", False)
    plain = solver()
    a = solver(wall_cache.WallCache(blocker))
    b = solver(wall_cache.WallCache(blocker))
    assert factors_equal(plain._wall_lu, a._wall_lu) and factors_equal(plain._wall_lu, b._wall_lu)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("levdrop: warning: could not write the DPSM wall cache")
    assert blocker.read_text().startswith("a file")  # nothing of the user's was touched


def test_beyond_the_size_bound_the_least_recently_used_go(cache, monkeypatch):
    solver(cache)
    (oldest,) = cache.directory.glob("*.walls.npz")
    size = oldest.stat().st_size
    monkeypatch.setattr(wall_cache, "MAX_BYTES", int(1.5 * size))  # room for one entry
    lossier = dataclasses.replace(SCENE.medium, loss_factor=2 * SCENE.medium.loss_factor)
    solver(cache, medium=lossier)
    (left,) = cache.directory.glob("*.walls.npz")
    assert left != oldest  # the new entry is kept, the older one removed


def test_the_scene_solvers_use_the_cache_the_environment_names(tmp_path, monkeypatch):
    monkeypatch.setenv(wall_cache.ENV, str(tmp_path / "c"))
    assert wall_cache.from_environment() == wall_cache.WallCache(tmp_path / "c")
    monkeypatch.setenv(wall_cache.ENV, "")
    assert wall_cache.from_environment() is None
    monkeypatch.delenv(wall_cache.ENV)
    assert wall_cache.from_environment() is None


def test_a_coupled_run_writes_the_same_bytes_with_the_cache_empty_full_or_unset(tmp_path):
    """Three `levdrop run`s of the coupled smoke scene (0.6 ms, three couplings): without the
    cache, filling it, loading from it. The series byte for byte equal; the third loaded both
    drives' walls and factorised none."""
    import json

    from robust_cases import run_cli

    scene = "data/scenes/coupled_smoke.yaml"
    sets = ["--set=numerics.end_time=6e-4", "--set=numerics.snapshot_interval=2e-4"]
    cache = {wall_cache.ENV: str(tmp_path / "cache")}
    runs = {"unset": {}, "fill": cache, "load": cache}
    for name, env in runs.items():
        res = run_cli(["run", scene, "--out", str(tmp_path / name), *sets], env=env, timeout=600)
        assert res.returncode == 0, res.stderr
    series = {name: (tmp_path / name / "timeseries.csv").read_bytes() for name in runs}
    assert series["unset"] == series["fill"] == series["load"]
    reuse = {
        n: json.loads((tmp_path / n / "metrics.json").read_text())["coupling"]["solver_reuse"] for n in runs
    }
    assert all(r == {"wall_factorisations": 1, "wall_cache_loads": 0} for r in _walls(reuse["fill"]))
    assert all(r == {"wall_factorisations": 0, "wall_cache_loads": 1} for r in _walls(reuse["load"]))


def _walls(reuse):
    return [{k: v for k, v in drive.items() if k.startswith("wall_")} for drive in reuse.values()]
