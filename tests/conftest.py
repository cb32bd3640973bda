"""Suite-wide hooks: the reduced pipeline of ``tests/test_pipeline.py`` runs beside the rest.

That pipeline (`snakemake --cores 2 --config profile=ci` in a copy of the workflow) is ~5 of
the suite's ~12 minutes, and the rest of the suite is serial: run one after the other, one of
the two cores idles through most of the suite.  So when the pipeline's tests are selected, the
pipeline starts as a background process at the session's start, its tests are sorted last,
and they wait for it.  Nothing it checks changes; only the two parts overlap.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

# the suite is hermetic: a developer's on-disk DPSM wall cache (levdrop.acoustics.wall_cache)
# is not used, so the counts of factorisations the tests check are the process's own
os.environ.pop("LEVDROP_CACHE", None)

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW_FILES = ["Snakefile", "workflow", "config", "data", "paper", "tests"]
PIPELINE_TESTS = "test_pipeline.py"


def pytest_collection_modifyitems(items):
    # the pipeline's tests last (a stable sort: every other test keeps its place), so that the
    # rest of the suite runs while they would only wait
    items.sort(key=lambda item: item.path.name == PIPELINE_TESTS)


@pytest.fixture(scope="session", autouse=True)
def ci_pipeline_in_background(request, tmp_path_factory):
    """(work directory, the running snakemake process, its log file, its start on the monotonic
    clock) when the pipeline's tests
    are selected, else None.  At the session's end a pipeline still running (the session was
    interrupted, or stopped at a first failure) is stopped with its jobs (its process group)."""
    if not any(item.path.name == PIPELINE_TESTS for item in request.session.items):
        yield None
        return
    work = tmp_path_factory.mktemp("pipeline")
    for name in WORKFLOW_FILES:
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, work / name)
    snakemake = Path(sys.executable).with_name("snakemake")
    cmd = [str(snakemake) if snakemake.exists() else "snakemake", "--cores", "2", "--config", "profile=ci"]
    log_path = work / "snakemake.log"
    with log_path.open("w") as log:
        proc = subprocess.Popen(cmd, cwd=work, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    yield work, proc, log_path, time.monotonic()
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=60)
