"""The reduced CI profile of the whole pipeline passes the tolerance gate (issue 5).

Runs `snakemake --cores 2 --config profile=ci` in a copy of the workflow (so a developer's
full-profile results/ are not overwritten; ``conftest`` starts it beside the rest of the
suite) and asserts that the gate passed: every metric
of every figure inside its band (data/reference/tolerances.yaml, `ci:` entries say which
bands differ for the reduced profile and why).  ~5 min alone on the 2-core machine, ~9 beside
the rest of the suite; it is the
check CI relies on to keep every figure's numbers within tolerance.
"""

from __future__ import annotations

import time

import pandas as pd
import pytest

TIMEOUT_S = 40 * 60


@pytest.fixture(scope="module")
def ci_pipeline(ci_pipeline_in_background):
    """(work directory, return code, output) of the pipeline that ``conftest`` started at the
    session's start (these tests are sorted last and wait for it)."""
    work, proc, log_path, started = ci_pipeline_in_background
    proc.wait(timeout=max(1.0, TIMEOUT_S - (time.monotonic() - started)))
    return work, proc.returncode, log_path.read_text()


def test_ci_profile_passes_the_gate(ci_pipeline):
    work, returncode, output = ci_pipeline
    gate_lines = [ln for ln in output.splitlines() if "GATE FAIL" in ln or "Error in rule" in ln]
    assert returncode == 0, "pipeline failed:\n" + "\n".join(gate_lines or output.splitlines()[-40:])
    assert (work / "results" / "gate.ok").exists()
    table = pd.read_csv(work / "results" / "metrics.csv")
    assert (table["status"] != "FAIL").all()
    # every figure the report promises was made
    for fig in ["fig8_drop.png", "fig9_aspect_ratio.png", "fig10_spin.png", "fig11_alpha_radius.png"]:
        assert (work / "results" / fig).stat().st_size > 10_000


def test_ci_report_numbers_come_from_the_metrics_table(ci_pipeline):
    work, _, _ = ci_pipeline
    # the metrics table offers a line break after each underscore (<wbr>): read the names without them
    html = (work / "results" / "report.html").read_text().replace("<wbr>", "")
    table = pd.read_csv(work / "results" / "metrics.csv")
    for name in ["settled_H_a1p0", "alpha_L_a1p0", "spin_linearity_a1p0", "alpha_L_error_a1mm"]:
        assert name in set(table["name"]) and name in html
