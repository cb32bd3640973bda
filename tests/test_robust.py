"""Nothing lost, nothing half-done (issue 12; README, "What levdrop guarantees").

The input edge refuses bad input with one line naming the key and touches nothing (a
property-based fuzz test over the classes of tests/robust_cases.py, and NaN/inf in every
numeric key); the work and memory a scene asks for are estimated and bounded; a run
directory has one owner (a lock) and one identity (the scene's hash); --resume continues
to exactly the numbers of an uninterrupted run after a kill between a snapshot and the
series update, or a full disk; I/O failures are one line with an exit status of their own;
the pipeline quotes every configured value it passes to a shell.  The heavier fault tests
(SIGKILL at >= 20 instants, a real full disk, the fuzz through the CLI) are in
tests/test_faults.py (slow: the pipeline's stability rule runs them).
"""

from __future__ import annotations

import contextlib
import json
import os
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from robust_cases import (
    BAD_INPUT,
    CASE_MEGABYTES,
    CASE_SECONDS,
    ROOT,
    SCENES,
    SMALL_SCENE,
    Case,
    Measured,
    assert_refused,
    main_in_process,
    numeric_keys,
    run_cli,
    run_cli_preloaded,
    scene_doc,
    set_path,
    small_sets,
    tree_state,
)

from levdrop import limits
from levdrop.fluid.run import COLUMNS
from levdrop.scene import load_scene

SMALL_END = 6.0e-4  # 12 MPS steps of 50 us, snapshots at steps 0, 4, 8 and 12
MEASURED = Measured()


@contextlib.contextmanager
def environment(**values):
    old = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def small_run(out: Path, *extra: str) -> list[str]:
    return ["run", str(SMALL_SCENE), "--out", str(out), *small_sets(SMALL_END), *extra]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An uninterrupted small run (a/6), the numbers every interrupted one must reproduce."""
    out = tmp_path_factory.mktemp("reference") / "run"
    res = main_in_process(small_run(out))
    assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(scope="module")
def finished(reference, tmp_path_factory) -> Path:
    """A finished run's directory that no refused command may touch."""
    import shutil

    out = tmp_path_factory.mktemp("finished") / "run"
    shutil.copytree(reference, out)
    return out


def same_run(a: Path, b: Path) -> None:
    """timeseries.csv byte for byte, and every array of the last snapshot equal."""
    assert (a / "timeseries.csv").read_bytes() == (b / "timeseries.csv").read_bytes()
    last_a = sorted((a / "snapshots").glob("snap_*.npz"))
    last_b = sorted((b / "snapshots").glob("snap_*.npz"))
    assert [p.name for p in last_a] == [p.name for p in last_b]
    with np.load(last_a[-1]) as za, np.load(last_b[-1]) as zb:
        assert sorted(za.files) == sorted(zb.files)
        for k in za.files:
            assert np.array_equal(za[k], zb[k]), k
    left = [p.name for p in b.rglob(".*") if p.name != ".levdrop.lock"]
    assert not left and not (b / "series.journal").exists() and not (b / "timeseries.partial.csv").exists()


# ----------------------------------------------------------------------------- the input edge
def test_there_are_at_least_30_classes_of_bad_input():
    assert len(BAD_INPUT) >= 30, sorted(BAD_INPUT)


def _refused_in_process(case: Case, finished: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        args, out = case.argv(work, finished)
        before = tree_state(out)
        # a case the edge let through would start a run: make its first write fail at once
        with environment(LEVDROP_FAULT="locked:*:enospc"):
            res = main_in_process(args)
        assert_refused(res, case.expected_key(work), where=f"{case.cls} {args}")
        assert tree_state(out) == before, f"{case.cls}: {out} changed"
        MEASURED.add(case.cls, res)


@pytest.mark.parametrize("cls", sorted(BAD_INPUT))
@settings(
    max_examples=2,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_fuzz_bad_input_is_refused_in_one_line_touching_nothing(cls, data, finished):
    """Each class of bad input (mutated shipped scenes, --set strings, files, arguments): exit
    2, one line naming the key as the user wrote it, no traceback, --out unchanged (a
    finished run's directory, or one that does not exist stays absent), < 5 s, < 500 MB
    allocated (tracemalloc peak)."""
    _refused_in_process(data.draw(BAD_INPUT[cls]), finished)


NONFINITE = [("nan", ".nan"), ("inf", ".inf"), ("-inf", "-.inf")]


@pytest.mark.parametrize("scene", ["article_a1p0"])  # every key of the schema (the drives too)
def test_nan_and_inf_are_refused_in_every_numeric_key(scene, finished, tmp_path):
    """Every numeric key of the schema (defaults included) with NaN, +inf and -inf, through
    --set and in the file: exit 2 naming exactly that key (jsonschema's bounds let NaN pass)."""
    keys = numeric_keys(scene)
    assert len(keys) >= 40
    n = 0
    for key in keys:
        for name, text in NONFINITE:
            _refused_in_process(Case("nonfinite_set", key, sets=(f"{key}={text}",), scene=scene), finished)
            doc = set_path(scene_doc(scene), key, float(name))
            case = Case(
                "nonfinite_file", key, scene="s.yaml", files=(("s.yaml", yaml.safe_dump(doc).encode()),)
            )
            _refused_in_process(case, finished)
            n += 2
    assert n == 6 * len(keys)


# the heavier classes again through the real command line: a subprocess, its own peak RSS
CLI_SAMPLE = {
    "alias_bomb_file": 0,
    "alias_bomb_in_key": 0,
    "oversized_scene": 0,
    "deeply_nested": 0,
    "nonfinite_set": 0,
    "too_many_particles": 0,
    "step_above_stability": 0,
}


@pytest.mark.parametrize("cls", sorted(CLI_SAMPLE))
def test_fuzz_sample_through_the_cli_within_5_s_and_500_mb(cls, finished, tmp_path):
    """The classes that could take time or memory (alias bombs, /dev/zero, deep nesting, limits),
    run as `python -m levdrop.cli` with its peak RSS measured (os.wait4)."""
    case = _first_example(cls)
    args, out = case.argv(tmp_path, finished)
    before = tree_state(out)
    res = run_cli(args, env={"LEVDROP_FAULT": "locked:*:enospc"}, timeout=30)
    assert_refused(res, case.expected_key(tmp_path), where=cls)
    assert tree_state(out) == before
    MEASURED.add(cls, res)


def _first_example(cls: str) -> Case:
    """A deterministic example of a class (Hypothesis' first, derandomized)."""
    found = []

    @settings(max_examples=1, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
    @given(BAD_INPUT[cls])
    def pick(case):
        found.append(case)

    pick()
    return found[0]


def test_a_refused_step_keeps_a_finished_run(finished):
    """Issue 12 item 3: `--set numerics.mps.time_step=1.0` on a finished run's directory is
    refused before anything is deleted (it used to delete timeseries.csv and 4 snapshots)."""
    before = tree_state(finished)
    res = main_in_process(small_run(finished, "--set=numerics.mps.time_step=1.0"))
    assert_refused(res, "numerics.mps.time_step")
    assert tree_state(finished) == before


# ----------------------------------------------------------------------------- limits
def test_the_estimates_are_what_runs():
    """Particles: the ring-shell lattice fills the sphere at one particle per l0^3 (897 at a/6,
    7 216 at a/12: 1 % of (4 pi/3)(a/l0)^3 = 905, 7 238, the shells' surface layer); walls: the
    cells of geometry.box_surface exactly; steps: choose_substeps over the intervals."""
    from levdrop.fluid.run import initial_drop
    from levdrop.geometry import box_surface

    for ratio in (6, 12):
        scene = load_scene(SMALL_SCENE, {"numerics.mps.particle_spacing": 1e-3 / ratio})
        assert abs(limits.particle_count(scene) / initial_drop(scene).n - 1) < 0.01
    article = load_scene(SCENES / "article_a1p0.yaml")
    for spacing in (4e-3, 6e-3, 2.8e-3):
        s = load_scene(SCENES / "article_a1p0.yaml", {"numerics.dpsm.wall_source_spacing": spacing})
        assert limits.wall_source_count(s) == len(box_surface(s.box, spacing))
    est = limits.check(article, "validate")
    assert est.unknowns == 3072 + 288 and est.drives == ("f1", "f2")
    small = load_scene(
        SMALL_SCENE, {"numerics.mps.particle_spacing": 1e-3 / 6, "numerics.end_time": SMALL_END}
    )
    assert limits.estimate(small, "run").steps == 12  # the reference run takes 12 steps (below)


def test_a_limit_names_its_knob_and_can_be_raised(tmp_path):
    res = main_in_process(["validate", str(SMALL_SCENE), "--limit", "particles=1000"])
    assert_refused(res, "numerics.mps.particle_spacing")
    assert "--limit particles=N" in res.stderr and "7.24e+03" in res.stderr
    res = main_in_process(["validate", str(SMALL_SCENE), "--limit", "particles=1e4"])
    assert res.returncode == 0 and "MPS particles" not in res.stderr


# ----------------------------------------------------------------------------- run directory
def test_resume_with_an_edited_scene_is_refused_naming_the_key(reference, tmp_path):
    """A run cut short by a full disk, resumed with another surface tension: refused naming
    drop.material.surface_tension, nothing changed; a finished run resumed with another end
    time: refused naming numerics.end_time."""
    out = tmp_path / "cut"
    with environment(LEVDROP_FAULT="snapshot_tmp:3:enospc"):
        res = main_in_process(small_run(out))
    assert res.returncode == 4, res.stderr
    before = tree_state(out)
    res = main_in_process(small_run(out, "--resume", "--set=drop.material.surface_tension=0.07"))
    assert_refused(res, "drop.material.surface_tension")
    assert "0.0634 there, 0.07 now" in res.stderr
    assert tree_state(out) == before
    finished = reference
    before = tree_state(finished)
    res = main_in_process(small_run(finished, "--resume", "--set=numerics.end_time=8e-4"))
    assert_refused(res, "numerics.end_time")
    assert tree_state(finished) == before
    # the same scene resumes the cut run to the reference numbers
    res = main_in_process(small_run(out, "--resume"))
    assert res.returncode == 0, res.stderr
    same_run(reference, out)


def _wait_stopped(pid: int, timeout: float = 60.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        if state == "T":
            return
        time.sleep(0.05)
    raise AssertionError(f"process {pid} did not reach the lock")


def test_a_second_run_into_a_locked_directory_is_refused(reference, tmp_path):
    """Run A holds the lock (stopped just after taking it); run B into the same --out exits 5
    with one line naming the lock file and A's pid; A then finishes to the reference numbers."""
    out = tmp_path / "shared"
    a = subprocess.Popen(
        [sys.executable, "-m", "levdrop.cli", *small_run(out)],
        env={**os.environ, "LEVDROP_FAULT": "locked:1:stop"},
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _wait_stopped(a.pid)
        before = tree_state(out)
        res = main_in_process(small_run(out))
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 5 and len(lines) == 1, res.stderr
        assert (
            lines[0].startswith(f"levdrop: error: {out / '.levdrop.lock'}: ") and f"pid {a.pid}" in lines[0]
        )
        assert tree_state(out) == before
    finally:
        a.send_signal(signal.SIGCONT)
        _, err = a.communicate(timeout=300)
    assert a.returncode == 0, err
    same_run(reference, out)


def test_kill_between_snapshot_and_series_resumes_exactly(reference, tmp_path):
    """Issue 12 item 1: SIGKILL right after a snapshot is renamed into place, before the
    partial series is rewritten (the instant that used to lose 100 rows); and in the middle of
    a snapshot's write (its temporary file left behind).  --resume: the reference numbers."""
    for point in ("snapshot:2", "snapshot_tmp:3"):
        out = tmp_path / point.replace(":", "_")
        killed = run_cli_preloaded(small_run(out), env={"LEVDROP_FAULT": point}, timeout=300)
        assert killed.returncode == -signal.SIGKILL, killed.stderr
        assert not (out / "timeseries.csv").exists() and not (out / "metrics.json").exists()
        res = main_in_process(small_run(out, "--resume"))
        assert res.returncode == 0, res.stderr
        same_run(reference, out)


@pytest.mark.parametrize(
    "settings",
    [
        # the semi-implicit surface tension starts each step's fixed point from the last step's
        # implicit increment (``capillary``): a snapshot must carry it, or the resumed run would
        # differ within the fixed point's tolerance
        ("numerics.mps.surface_tension_scheme=semi_implicit",),
        # renormalised_free moves the Dirichlet pressure with the gradient of the last step's
        # pressure (``step.MPSDrop._pressure``), which a snapshot carries
        ("numerics.mps.boundary_pressure=renormalised_free",),
        # the exact projection holds the gauge within the step only and starts from eq. (11)'s
        # pressure: nothing more to carry, which this checks (``projection``)
        ("numerics.mps.surface_tension_scheme=semi_implicit", "numerics.mps.projection_iterations=4"),
    ],
)
def test_a_run_with_state_carried_between_steps_killed_at_a_snapshot_resumes_exactly(tmp_path, settings):
    """Numerics whose step reads more of the last step than x, u and P: SIGKILL after the second
    snapshot, --resume: byte for byte the uninterrupted run."""
    extra = tuple(f"--set={s}" for s in settings)
    ref = tmp_path / "reference"
    res = main_in_process(small_run(ref, *extra))
    assert res.returncode == 0, res.stderr
    out = tmp_path / "killed"
    killed = run_cli_preloaded(small_run(out, *extra), env={"LEVDROP_FAULT": "snapshot:2"}, timeout=300)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    res = main_in_process(small_run(out, "--resume", *extra))
    assert res.returncode == 0, res.stderr
    same_run(ref, out)


def test_disk_full_leaves_nothing_half_written_and_resumes_exactly(reference, tmp_path):
    """ENOSPC injected inside the journal append and inside a snapshot's write: exit 4, one line
    naming the file and what to do, no temporary left, the journal cut back to whole rows; the
    resumed run gives the reference numbers."""
    for point in ("journal_write:3:enospc", "snapshot_tmp:2:enospc"):
        out = tmp_path / point.split(":")[0]
        with environment(LEVDROP_FAULT=point):
            res = main_in_process(small_run(out))
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 4 and len(lines) == 1, res.stderr
        assert lines[0].startswith(f"levdrop: I/O error: {out}") and "No space left on device" in lines[0]
        assert "--resume" in lines[0]
        assert not [p for p in out.rglob(".*") if p.name != ".levdrop.lock"]
        journal = (out / "series.journal").read_bytes()
        header = journal.index(b"\n") + 1
        assert (len(journal) - header) % (8 * len(COLUMNS)) == 0  # whole records only
        res = main_in_process(small_run(out, "--resume"))
        assert res.returncode == 0, res.stderr
        same_run(reference, out)


def test_damaged_snapshots_are_one_line_on_resume_and_export(reference, tmp_path):
    """A truncated or empty snapshot: --resume and export exit 4 naming it and what to do;
    export writes nothing; deleting the damaged snapshot resumes from the one before, exactly."""
    import shutil

    out = tmp_path / "run"
    killed = run_cli_preloaded(small_run(out), env={"LEVDROP_FAULT": "partial:3"}, timeout=300)
    assert killed.returncode == -signal.SIGKILL
    last = sorted((out / "snapshots").glob("snap_*.npz"))[-1]
    for damage in (lambda b: b[: len(b) // 2], lambda b: b""):
        last.write_bytes(damage(reference.joinpath("snapshots", last.name).read_bytes()))
        res = main_in_process(small_run(out, "--resume"))
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 4 and len(lines) == 1 and lines[0].startswith(f"levdrop: I/O error: {last}:")
        assert "delete it" in lines[0]
        vtk = tmp_path / "vtk"
        res = main_in_process(["export", str(out), "--out", str(vtk)])
        assert res.returncode == 4 and len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert not vtk.exists()
    last.unlink()
    res = main_in_process(small_run(out, "--resume"))
    assert res.returncode == 0, res.stderr
    same_run(reference, out)
    shutil.rmtree(out)


def test_out_on_a_read_only_file_system_is_one_line(tmp_path):
    """--out on a read-only mount (root bypasses permission bits, so a real read-only tmpfs):
    exit 4 naming the mount and what to do, before anything runs."""
    ro = tmp_path / "ro"
    ro.mkdir()
    if subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(ro)], capture_output=True
    ).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        res = main_in_process(small_run(ro / "run"))
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 4 and len(lines) == 1
        assert (
            lines[0] == f"levdrop: I/O error: {ro}: Read-only file system; the file system is read-only: "
            "choose a writable --out"
        )
    finally:
        subprocess.run(["umount", str(ro)], check=True)


def test_measured_bounds_of_the_refused_cases():
    """Runs last in this module: every refused case above stayed within 5 s and 500 MB."""
    if not MEASURED.cases:
        pytest.skip("no fuzz case ran in this session")
    print(
        f"\nrefused: {MEASURED.cases} cases of {len(MEASURED.classes)} classes; "
        f"max {MEASURED.seconds:.2f} s, {MEASURED.megabytes:.0f} MB"
    )
    assert MEASURED.seconds < CASE_SECONDS and MEASURED.megabytes < CASE_MEGABYTES


# ----------------------------------------------------------------------------- the pipeline
def _snakemake(*args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if not k.startswith("SNAKEMAKE_")}
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_configured_values_reach_the_shell_as_one_word(tmp_path):
    """A sweep whose values are shell syntax: `snakemake -n -p` shows each as one quoted --set
    word (common.smk set_args: shlex.quote of KEY=json); no value becomes a command."""
    sweep = tmp_path / "evil.yaml"
    evil = ["6.0e-3; touch HACKED", "$(touch HACKED2)", "`touch HACKED3`", "a' b \"c"]
    sweep.write_text(
        yaml.safe_dump(
            {
                "name": "evil",
                "scene": "article_a1p0",
                "key": "drives.f1.faces.0.amplitude",
                "label": "x",
                "values": evil,
            }
        )
    )
    targets = [f"results/sweeps/evil/v{i}/timeseries.csv" for i in range(len(evil))]
    res = _snakemake("-n", "-p", "--config", f"sweep={sweep}", "--", *targets)
    assert res.returncode == 0, res.stderr[-3000:]
    commands = [ln for ln in res.stdout.splitlines() if "levdrop run" in ln]
    assert len(commands) == len(evil), res.stdout[-3000:]
    for cmd, value in zip(sorted(commands), evil):
        words = shlex.split(cmd.split("Shell command:")[-1])
        sets = [words[i + 1] for i, w in enumerate(words) if w == "--set"]
        assert f"drives.f1.faces.0.amplitude={json.dumps(value)}" in sets, (cmd, value)
        assert "touch" not in [w for w in words]  # never a word of its own
    assert not list(ROOT.glob("HACKED*"))


def test_an_empty_case_list_is_refused():
    res = _snakemake("-n", "--config", "cases=[]")
    assert res.returncode != 0 and "cases" in (res.stdout + res.stderr)


def test_a_missing_sweep_file_is_one_line():
    res = _snakemake("-n", "--config", "sweep=/nonexistent/sweep.yaml")
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert "--config sweep: no such file /nonexistent/sweep.yaml" in out and "FileNotFoundError" not in out


def test_the_stability_table_reads_the_fault_tests():
    """The pipeline runs tests/test_faults.py in its stability rule and its table shows what each
    case expects: every test function there has a docstring that pipeline.stability reads."""
    from levdrop.pipeline.stability import test_docstrings

    faults = ROOT / "tests" / "test_faults.py"
    docs = test_docstrings([faults])
    assert len(docs) >= 8 and all(len(d) > 40 for d in docs.values()), docs
    # the full profile's plan: the suite's command runs the module, the table reads it
    res = _snakemake("-n", "-p", "--forcerun", "stability_suite", "--until", "stability_table")
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-2000:]
    suite = out.split("rule stability_suite:")[1].split("rule ")[0]
    table = out.split("rule stability_table:")[1].split("rule ")[0]
    assert "tests/test_faults.py" in suite and "tests/test_faults.py" in table
