"""Fault tests (issue 12), slow: the pipeline's stability rule runs them (rule stability_suite).

A small run (the static drop at a/6, 897 particles, 1 ms: 20 MPS steps in 5 coupling
intervals, a snapshot after each) is killed with SIGKILL at every named instant of its life
(``levdrop.rundir``: 28 instants, among them right after a snapshot is renamed into place
and before the partial series is rewritten), at random wall-clock instants, twice in a row,
and stopped by a full disk (a real tmpfs, and ENOSPC injected into each kind of write);
each time ``--resume`` must give a timeseries.csv identical byte for byte, and a last
snapshot identical array for array, to the uninterrupted run.  Two runs started together
into one directory: one runs, the other is refused naming the lock.  The fuzz test of
tests/test_robust.py again, every class through the command line: its first example in a
fresh interpreter with its own wall time and peak memory measured, two more in the fork server.
The killed and resumed runs start in the fork server (``robust_cases.run_cli_preloaded``,
tests/cli_server.py: the same ``levdrop.cli.main`` in a process of its own, without the ~1 s of
a fresh interpreter's imports); the reference run, the random-instant kills and the lock test
start fresh interpreters.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from robust_cases import (
    BAD_INPUT,
    CASE_MEGABYTES,
    CASE_SECONDS,
    SMALL_SCENE,
    Measured,
    assert_refused,
    run_cli,
    run_cli_preloaded,
    small_sets,
    tree_state,
)

pytestmark = pytest.mark.slow

END = 1.0e-3  # 20 MPS steps of 50 us; snapshots at steps 0, 4, 8, 12, 16, 20
# every named instant of rundir.fault_point a run of END passes (N: the N-th pass)
KILL_POINTS = [
    "locked:1",
    "cleared:1",
    "journal_write:1",
    "journal:1",
    "snapshot_tmp:1",
    "snapshot:1",
    "partial:1",
    "interval:1",
    "journal_write:2",
    "journal:2",
    "snapshot_tmp:2",
    "snapshot:2",
    "partial:2",
    "interval:2",
    "interval:3",
    "journal:3",
    "snapshot:3",
    "partial:3",
    "interval:4",
    "snapshot_tmp:4",
    "snapshot:4",
    "interval:5",
    "journal:6",
    "snapshot_tmp:6",
    "snapshot:6",
    "partial:6",
    "series:1",
    "complete:1",
]
FUZZ = Measured()


def run_args(out: Path, *extra: str) -> list[str]:
    return ["run", str(SMALL_SCENE), "--out", str(out), *small_sets(END), *extra]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run, through the command line; its wall time."""
    out = tmp_path_factory.mktemp("faults") / "reference"
    res = run_cli(run_args(out), timeout=600)
    assert res.returncode == 0, res.stderr
    return out, res.seconds


def same_run(a: Path, b: Path) -> None:
    """timeseries.csv byte for byte, every array of the last snapshot equal, nothing left over."""
    assert (a / "timeseries.csv").read_bytes() == (b / "timeseries.csv").read_bytes()
    snaps_a = sorted((a / "snapshots").glob("snap_*.npz"))
    snaps_b = sorted((b / "snapshots").glob("snap_*.npz"))
    assert [p.name for p in snaps_a] == [p.name for p in snaps_b]
    with np.load(snaps_a[-1]) as za, np.load(snaps_b[-1]) as zb:
        assert sorted(za.files) == sorted(zb.files)
        for k in za.files:
            assert np.array_equal(za[k], zb[k]), k
    assert (a / "metrics.json").exists() and (b / "metrics.json").exists()
    left = [p.name for p in b.rglob(".*") if p.name != ".levdrop.lock"]
    assert not left and not (b / "series.journal").exists() and not (b / "timeseries.partial.csv").exists()


def resume_to_the_end(out: Path) -> None:
    res = run_cli_preloaded(run_args(out, "--resume"), timeout=600)
    assert res.returncode == 0, res.stderr


@pytest.mark.parametrize("point", KILL_POINTS)
def test_sigkill_at_every_instant_then_resume_gives_the_same_numbers(point, reference, tmp_path):
    """SIGKILL at one named instant of the run (rundir.fault_point), then --resume: timeseries.csv
    and the last snapshot identical to the uninterrupted run (no gap, no duplicate row)."""
    ref, _ = reference
    out = tmp_path / "run"
    killed = run_cli_preloaded(run_args(out), env={"LEVDROP_FAULT": point}, timeout=600)
    assert killed.returncode == -signal.SIGKILL, f"{point}: not killed ({killed.returncode}): {killed.stderr}"
    if point != "complete:1":
        assert not (out / "metrics.json").exists(), "an interrupted run looks complete"
    resume_to_the_end(out)
    same_run(ref, out)


@pytest.mark.parametrize("point", ["locked:1", "cleared:1", "snapshot:3"])
def test_sigkill_of_a_fresh_run_over_a_finished_one(point, reference, tmp_path):
    """A fresh run (no --resume) into the directory of a finished run of the same scene, killed
    while it replaces it: --resume still ends at the uninterrupted numbers."""
    import shutil

    ref, _ = reference
    out = tmp_path / "run"
    shutil.copytree(ref, out)
    killed = run_cli_preloaded(run_args(out), env={"LEVDROP_FAULT": point}, timeout=600)
    assert killed.returncode == -signal.SIGKILL
    resume_to_the_end(out)
    same_run(ref, out)


def test_sigkill_twice_then_resume(reference, tmp_path):
    """Killed in an interval, resumed, killed again right after the resumed run's first snapshot,
    resumed again: the uninterrupted numbers."""
    ref, _ = reference
    out = tmp_path / "run"
    assert run_cli_preloaded(run_args(out), env={"LEVDROP_FAULT": "interval:2"}).returncode == -signal.SIGKILL
    again = run_cli_preloaded(run_args(out, "--resume"), env={"LEVDROP_FAULT": "snapshot:1"})
    assert again.returncode == -signal.SIGKILL
    resume_to_the_end(out)
    same_run(ref, out)


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.9])
def test_sigkill_at_a_random_instant_then_resume(fraction, reference, tmp_path):
    """SIGKILL from outside at a wall-clock instant (a fraction of the uninterrupted run's wall
    time: wherever the run happens to be), then --resume: the uninterrupted numbers."""
    ref, seconds = reference
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "levdrop.cli", *run_args(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    time.sleep(fraction * seconds)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    resume_to_the_end(out)
    same_run(ref, out)


def _mount_tmpfs(where: Path, size: str) -> bool:
    where.mkdir(parents=True, exist_ok=True)
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)]).returncode == 0


@pytest.mark.parametrize("size", ["32k", "100k", "180k", "240k"])
def test_a_full_disk_stops_with_one_line_and_resumes_exactly(size, reference, tmp_path):
    """A real full disk: --out on a tmpfs too small for the run (the run needs ~270 kB: 43 kB
    a snapshot).  Exit 4, one line naming the file and what to do, no temporary file left;
    the tmpfs enlarged, --resume gives the uninterrupted numbers."""
    ref, _ = reference
    disk = tmp_path / "disk"
    if not _mount_tmpfs(disk, size):
        pytest.skip("cannot mount a tmpfs here (not root, or no CAP_SYS_ADMIN)")
    try:
        out = disk / "run"
        res = run_cli_preloaded(run_args(out), timeout=600)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 4, res.stderr
        assert lines[-1].startswith(f"levdrop: I/O error: {out}") and "No space left on device" in lines[-1]
        assert "Traceback" not in res.stderr
        assert not [p for p in out.rglob(".*") if p.name != ".levdrop.lock"]
        subprocess.run(["mount", "-o", "remount,size=4m", str(disk)], check=True)
        resume_to_the_end(out)
        same_run(ref, out)
    finally:
        subprocess.run(["umount", str(disk)], check=True)


@pytest.mark.parametrize(
    "point", ["journal_write:2", "snapshot_tmp:3", "snapshot:4", "partial:5", "series:1"]
)
def test_enospc_in_each_kind_of_write_resumes_exactly(point, reference, tmp_path):
    """ENOSPC injected in the journal append, a snapshot's write, the partial series, the final
    series: exit 4 with one line, nothing half-written; --resume: the uninterrupted numbers."""
    ref, _ = reference
    out = tmp_path / "run"
    res = run_cli_preloaded(run_args(out), env={"LEVDROP_FAULT": f"{point}:enospc"})
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 4 and lines[-1].startswith("levdrop: I/O error: "), res.stderr
    assert "No space left on device" in lines[-1] and "Traceback" not in res.stderr
    assert not [p for p in out.rglob(".*") if p.name != ".levdrop.lock"]
    resume_to_the_end(out)
    same_run(ref, out)


def test_sigkill_of_a_coupled_run_then_resume_gives_the_same_numbers(tmp_path):
    """The coupled smoke run (DPSM + MPS, a/6, 6 mm walls; 0.6 ms) killed right after its third
    snapshot: --resume gives the uninterrupted numbers byte for byte (the snapshot carries the
    DPSM expansion's centre and ball, fluid/resume.py)."""
    scene = str(SMALL_SCENE.with_name("coupled_smoke.yaml"))
    sets = ["--set=numerics.end_time=6e-4", "--set=numerics.snapshot_interval=2e-4"]
    ref, out = tmp_path / "reference", tmp_path / "cut"
    assert run_cli(["run", scene, "--out", str(ref), *sets], timeout=900).returncode == 0
    killed = run_cli_preloaded(
        ["run", scene, "--out", str(out), *sets], env={"LEVDROP_FAULT": "snapshot:3"}, timeout=900
    )
    assert killed.returncode == -signal.SIGKILL
    assert (
        run_cli_preloaded(["run", scene, "--out", str(out), "--resume", *sets], timeout=900).returncode == 0
    )
    same_run(ref, out)


def test_two_runs_started_together_one_is_refused_naming_the_lock(reference, tmp_path):
    """Two `levdrop run` into one --out at the same instant: exactly one runs (to the reference
    numbers), the other exits 5 with one line naming the lock file.  Each stops itself right
    after taking the lock (LEVDROP_FAULT locked:1:stop) until the test continues it: the 1 ms run
    lasts about a second, so without the stop the second process (still importing) could find the
    first one finished and run after it, and the test would not meet the lock it is about."""
    ref, _ = reference
    out = tmp_path / "run"
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "levdrop.cli", *run_args(out)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "LEVDROP_FAULT": "locked:1:stop"},
        )
        for _ in range(2)
    ]
    # the one that took the lock is stopped holding it; the other must be refused
    deadline = time.monotonic() + 600
    while all(p.poll() is None for p in procs) and time.monotonic() < deadline:
        time.sleep(0.05)
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGCONT)
    results = [(p.wait(timeout=600), p.stderr.read()) for p in procs]
    codes = sorted(rc for rc, _ in results)
    assert codes == [0, 5], results
    refused = next(err for rc, err in results if rc == 5).strip().splitlines()
    assert len(refused) == 1 and f"{out / '.levdrop.lock'}: the run directory is locked" in refused[0]
    same_run(ref, out)


@pytest.mark.parametrize("cls", sorted(BAD_INPUT))
@settings(
    max_examples=3,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_fuzz_every_class_through_the_cli(cls, data, reference, tmp_path_factory):
    """Each class of bad input through the command line (3 examples each): exit 2, one line
    naming the key, no traceback, --out unchanged.  The first example of a class runs as
    `python -m levdrop.cli`, a fresh interpreter, within < 5 s wall and < 500 MB peak RSS of
    the process (os.wait4); the other two run in a child of the fork server
    (``run_cli_preloaded``), which has no interpreter start to time and no peak of its own
    (a forked child counts the server's pages), so only their outcome is checked."""
    ref, _ = reference
    case = data.draw(BAD_INPUT[cls])
    work = tmp_path_factory.mktemp("fuzz")
    finished = work / "finished"
    import shutil

    shutil.copytree(ref, finished)
    args, out = case.argv(work, finished)
    before = tree_state(out)
    fresh = cls not in FUZZ.classes
    run = run_cli if fresh else run_cli_preloaded
    res = run(args, env={"LEVDROP_FAULT": "locked:*:enospc"}, timeout=60)
    assert_refused(res, case.expected_key(work), where=f"{cls} {args}", bounds=fresh)
    assert tree_state(out) == before
    if fresh:
        FUZZ.add(cls, res)
    shutil.rmtree(work)


def test_fuzz_through_the_cli_bounds():
    """After the fuzz above: how many cases and classes ran, the largest wall time and peak RSS."""
    if not FUZZ.cases:
        pytest.skip("the fuzz test did not run")
    print(
        f"\nCLI fuzz, fresh interpreters: {FUZZ.cases} cases of {len(FUZZ.classes)} classes; "
        f"max {FUZZ.seconds:.2f} s, {FUZZ.megabytes:.0f} MB peak RSS"
    )
    assert FUZZ.seconds < CASE_SECONDS and FUZZ.megabytes < CASE_MEGABYTES
    assert len(FUZZ.classes) >= 30


def test_resume_of_another_scene_through_the_cli_names_the_keys(reference, tmp_path):
    """--resume of a cut run with two keys edited: one line naming both, the directory unchanged."""
    out = tmp_path / "run"
    assert run_cli_preloaded(run_args(out), env={"LEVDROP_FAULT": "snapshot:3"}).returncode == -signal.SIGKILL
    before = tree_state(out)
    res = run_cli(  # a refusal: its bounds are the real interpreter's (assert_refused)
        run_args(out, "--resume", "--set=drop.material.density=1200", "--set=gravity=9.81")
    )
    assert_refused(res, "drop.material.density, gravity")
    assert tree_state(out) == before
