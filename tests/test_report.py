"""The report a newcomer reads first (levdrop.pipeline.report, paper/report.html.j2).

* the first screen: the verdict with the counts by status, the headline table and the three
  sentences, built from the gate's rows (a changed number or status changes the page);
* the stage-time table: every job summed by rule, with a total; every rule that runs a job has
  a ``benchmark:`` and its file reaches the report;
* every stability case says what physics expects of it (its docstring);
* rendered by headless Chromium (where it is installed: Debian's package; skipped otherwise),
  every image of the page loads and the page does not overrun a 1400 px window.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from levdrop import io  # noqa: E402
from levdrop.metrics import Metric, write_metrics  # noqa: E402
from levdrop.pipeline import report  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TOLERANCES = """
check1_f1_empty_box_error: {max: 0.01, reason: closed form, summary: "DPSM against the exact wave"}
prad_side_article_a1p0:
  rel: 0.05
  reason: series
  article: {status: agrees, rel: 0.05, reason: read to the pascal}
accel_max_article_a1p0:
  rel: 0.03
  reason: closed form
  article:
    status: explained
    explained_by: [check4_torque_error_1p0mm]
    factor: 1.41421356
    factor_rel: 0.03
    reason: the boundary-layer depth
    summary: "x sqrt(2): the article's boundary-layer depth"
check4_torque_error_1p0mm: {max: 0.05, reason: energy route}
settled_H_a1p0:
  status: pending
  issue: 11
  reason: static equilibrium
  article: {status: pending, issue: 11, reason: r, summary: "equilibrium pending"}
spin_linearity_a1p0: {min: 0.9, reason: linear}
torque_error_a1p0: {max: 0.15, reason: theory}
coupling_cost_mps_a1p0: {status: measured, reason: a cost}
"""


def metrics(accel=0.1292, linearity=0.951):
    return [
        Metric("check1_f1_empty_box_error", 0.0047, "-", "Fig. 6", None, 0.0),
        Metric("prad_side_article_a1p0", -35.56, "Pa", "Fig. 7a", -36.0, -34.1),
        Metric("accel_max_article_a1p0", accel, "m/s^2", "Fig. 7b", 0.18, accel * 0.995),
        Metric("check4_torque_error_1p0mm", 0.0037, "-", "Fig. 11", None, 0.0),
        Metric("settled_H_a1p0", 1.29, "-", "Fig. 9", 1.2, None),
        Metric("spin_linearity_a1p0", linearity, "-", "Fig. 10", None, 1.0),
        Metric("torque_error_a1p0", 0.0157, "-", "Fig. 10", None, 0.0),
        Metric("coupling_cost_mps_a1p0", 1.8, "s", "cost"),
    ]


def png(path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [0, 1])
    io.save_figure(fig, path)
    plt.close(fig)
    return path


def bench(path: Path, seconds: float, cpu: float) -> Path:
    io.write_text(path, f"s\th:m:s\tmax_rss\tmean_load\tcpu_time\n{seconds}\t0:00:00\t100\t50\t{cpu}\n")
    return path


def render(tmp_path, ms, figures=None, tables=None, tolerances="", allow=()) -> str:
    """The report of ``ms``; the gate must pass but for failures starting with one of ``allow``."""
    (tmp_path / "tol.yaml").write_text(TOLERANCES + tolerances)
    write_metrics(tmp_path / "m.json", ms)
    benches = [
        bench(tmp_path / "coupled_run_article_a1p0.tsv", 900.0, 240.0),
        bench(tmp_path / "coupled_run_article_a1p3.tsv", 980.0, 210.0),
        bench(tmp_path / "fig11.tsv", 8.0, 2.0),
    ]
    failures = report.build_report(
        ROOT / "paper" / "report.html.j2",
        tmp_path / "report.html",
        [tmp_path / "m.json"],
        figures or {},
        tables or {},
        benches,
        tmp_path / "tol.yaml",
        "full",
        extra={"captions": {}},
        rules_dir=ROOT / "workflow" / "rules",
    )
    assert [f for f in failures if not f.startswith(tuple(allow))] == []
    return (tmp_path / "report.html").read_text()


def first_screen(html: str) -> str:
    return html[: html.index("<h2>1. Set-up</h2>")]


def test_the_first_screen_gives_the_verdict_headline_and_sentences(tmp_path):
    html = first_screen(render(tmp_path, metrics()))
    assert "Verdict: the tolerance gate passed." in html
    assert "8 metrics: 6 pass, 1 differs, explanation pending, 1 measured (no reference)" in html
    assert (
        "3 of the article's numbers: 1 agrees, 1 differs, explained, 1 differs, explanation pending" in html
    )
    assert 'id="headline"' in html and "peak τ_R acceleration" in html
    assert (
        "What agrees." in html and "P_rad, sides, a = 1.0 mm (-35.6 against the article&#39;s -36 Pa)" in html
    )
    assert "What differs, and why." in html
    assert "x sqrt(2): the article&#39;s boundary-layer depth" in html  # the judgement's summary
    assert "New beyond the article." in html and "= 0.951)" in html
    assert "within their bands or reported" not in html


def test_the_spinning_drop_section_renders_its_table_and_orders(tmp_path):
    """With the spinning-drop study (`--config rotating=true`) the report has its section: the
    points with four-digit shapes, the largest L drift, the bifurcation, the local orders (a NaN
    order, where the error changes sign, shown as a dash)."""
    from levdrop.pipeline.rotating import rotating_outputs

    sys.path.insert(0, str(ROOT / "tests"))
    from test_rotating_study import _lobe_run, _row

    rows = []
    points = (
        (0.1, 6, 0.02),
        (0.1, 8, -0.0085),
        (0.1, 12, -0.004),
        (0.2, 6, -0.017),
        (0.2, 8, -0.015),
        (0.2, 12, -0.006),
    )
    for bond, ratio, err in points:
        io.write_json(tmp_path / f"r{bond}_{ratio}.json", _row(bond, ratio, err))
        rows.append(tmp_path / f"r{bond}_{ratio}.json")
    lobes = [_lobe_run(tmp_path / "lobes", b, 8, rate) for b, rate in ((0.30, -8.0), (0.33, 12.0))]
    rotating_outputs(
        rows,
        tmp_path / "rot.csv",
        tmp_path / "rot.json",
        tmp_path / "rot.png",
        lobe_rows=[x[0] for x in lobes],
        lobe_runs=[x[1] for x in lobes],
        lobes_csv=tmp_path / "lobes.csv",
        lobes_png=tmp_path / "lobes.png",
    )
    ms = metrics() + [Metric(**m) for m in io.read_json(tmp_path / "rot.json")["metrics"]]
    # the long seeded run's judgement (its series: test_rotating_study)
    from levdrop.pipeline.rotating import lobes_long_metrics
    from levdrop.scene import load_scene
    from levdrop.validation.rotating_study import SCENE

    summary = {"amplitude_start": 0.06, "amplitude": 0.6, "growth": 10.0, "change": 0.001}
    summary.update(axis_ratio=2.0, omega_start=400.0, omega=300.0, end_time=0.2)
    ms += lobes_long_metrics(
        {"bond": 0.4, "spacing_ratio": 8, "L_drift": 0.0}, summary, load_scene(SCENE).drop
    )
    tol = (ROOT / "data" / "reference" / "tolerances.yaml").read_text()
    tol = tol[tol.index("rotating_H_error_*:") :]  # the study's judgements, as shipped
    tables = {"rotating": tmp_path / "rot.csv", "rotating_lobes": tmp_path / "lobes.csv"}
    figures = {"rotating": tmp_path / "rot.png", "rotating_lobes": tmp_path / "lobes.png"}
    # the error at Sigma0 0.1 changes sign: no order to fit, which the gate fails (and only that)
    html = render(tmp_path, ms, figures, tables, "\n" + tol, allow=("rotating_H_fitted_order_s0.1 = NaN",))
    section = html[html.index('id="spinning-drop"') : html.index("<h2>10.")]
    # the seeded points: their rates, and the bracket they make (0.30 stable, 0.33 growing)
    assert "The two-lobed bifurcation" in section and "+12.0" in section and "-8.0" in section
    assert "The lobes grew 10.0-fold" in section and "spin 400 → 300 rad/s" in section
    assert "a/8: lobes decay at Σ 0.3000, grow at Σ 0.3300 (0.030 apart" in section
    # the fitted order: a dash where the sign changes, the least-squares slope where it does not
    slope = np.polyfit(np.log([1 / 6, 1 / 8, 1 / 12]), np.log([0.017, 0.015, 0.006]), 1)[0]
    assert "Σ0 = 0.1, least squares over a/6 … a/12: –" in section
    assert f"Σ0 = 0.2, least squares over a/6 … a/12: {slope:.2f}" in section
    assert "Σ = 0.3135" in section and "Largest drift of L in any run: 0.00 %" in section
    from levdrop.validation.rotating_drop import equilibrium_shape

    assert f"{equilibrium_shape(0.2).aspect_ratio_moments:.4f}" in section  # H theory, four digits
    # log(0.017 / 0.015) / log(8 / 6) = 0.435
    assert "Σ0 = 0.1, a/6 → a/8: –" in section and "Σ0 = 0.2, a/6 → a/8: 0.44" in section


def test_the_first_screen_follows_the_metrics(tmp_path):
    """Numbers and statuses on the first screen come from the metrics, not the template."""
    html = first_screen(render(tmp_path, metrics(accel=0.1301, linearity=0.97)))
    assert '<td class="num">0.13</td>' in html and "= 0.97)" in html


def test_a_failure_is_on_the_first_screen(tmp_path):
    (tmp_path / "tol.yaml").write_text(TOLERANCES)
    write_metrics(tmp_path / "m.json", metrics(linearity=0.5))
    failures = report.build_report(
        ROOT / "paper" / "report.html.j2",
        tmp_path / "r.html",
        [tmp_path / "m.json"],
        {},
        {},
        [],
        tmp_path / "tol.yaml",
        "full",
        extra={"captions": {}},
    )
    html = first_screen((tmp_path / "r.html").read_text())
    assert failures and "Verdict: the tolerance gate FAILED." in html and "spin_linearity_a1p0 = 0.5" in html
    assert "New beyond the article." not in html  # its claim rests on the failed check


def test_stage_times_sum_every_job_by_rule_with_a_total(tmp_path):
    html = render(tmp_path, metrics())
    times = html[html.index('id="times"') :]
    row = re.search(r"<td>coupled_run</td><td class=\"num\">2</td><td class=\"num\">([\d,]+)</td>", times)
    assert row and row.group(1) == "1,880"  # 900 + 980 s, two jobs of one rule
    assert "1,888 s = 31 min" in times  # the total of all three jobs


def test_every_rule_that_runs_a_job_has_a_benchmark_that_reaches_the_report():
    patterns = report.rule_benchmarks(ROOT / "workflow" / "rules")
    assert len(patterns) > 20
    # rules that only collect (all, *_all) or write the report itself need none
    missing = [
        r for r, p in patterns.items() if p is None and r not in ("report", "gate") and not r.endswith("_all")
    ]
    assert not missing, f"rules without benchmark: {missing}"
    text = "\n".join(p.read_text() for p in (ROOT / "workflow" / "rules").glob("*.smk"))
    added = "\n".join(
        ln for ln in text.splitlines() if "REPORT_BENCHMARKS" in ln or ln.strip().startswith("+")
    )
    for rule, pat in patterns.items():
        if pat:
            stem = re.split(r"\{", Path(pat).name)[0].removesuffix(".tsv")
            parts = stem.split("_")
            # added literally, or by a comprehension: f".../accuracy_{r}.tsv" for r in ("dpsm_walls", ...)
            listed = stem in added or any(
                "_".join(parts[:k]) + "_{" in added and f'"{"_".join(parts[k:])}"' in added
                for k in range(1, len(parts))
            )
            assert listed, f"{rule}: its benchmark {pat} is not added to REPORT_BENCHMARKS"


def test_rule_of_matches_wildcards():
    pats = {
        "sweep_run": "b/sweep_{SWEEP_NAME}_{{point}}.tsv",
        "sweep_summary": "b/sweep_{SWEEP_NAME}_summary.tsv",
        "radius_run": "b/radius_run_a{radius}mm.tsv",
        "fig11": "b/fig11.tsv",
    }
    assert report.rule_of("radius_run_a1.15mm", pats) == "radius_run"
    assert report.rule_of("sweep_amp_summary", pats) == "sweep_summary"
    assert report.rule_of("sweep_amp_p3", pats) == "sweep_run"
    assert report.rule_of("fig11", pats) == "fig11" and report.rule_of("other", pats) == "other"


def test_every_stability_case_says_what_physics_expects():
    from levdrop.pipeline.stability import test_docstrings

    docs = test_docstrings([ROOT / "tests" / "test_stability.py", ROOT / "tests" / "test_mps_drop.py"])
    for name in (
        "test_long_run_stays_a_drop",
        "test_strong_flattening_stays_stable",
        "test_very_viscous_drop",
        "test_beyond_break_up_stops_with_last_good_state",
        "test_wall_sources_far_from_the_walls_stay_accurate",
    ):
        assert len(docs[name]) > 40, name


def test_timing_command_prints_the_rules_and_the_total(tmp_path, capsys):
    bench(tmp_path / "coupled_run_article_a1p0.tsv", 900.0, 240.0)
    bench(tmp_path / "fig11.tsv", 60.0, 30.0)
    assert report.main(["timing", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1].split()[-3:] == ["2", "16.0", "4.5"]


# ------------------------------------------------------------------ the page in a browser
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PROBE = """<script>window.addEventListener('load', () => {
  const imgs = [...document.images];
  document.title = JSON.stringify({images: imgs.length,
    broken: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt),
    scrollWidth: document.documentElement.scrollWidth, width: innerWidth});
});</script>"""


def chromium_probe(html_path: Path, width: int = 1400) -> dict:
    probe = html_path.with_name(html_path.stem + "_probe.html")
    probe.write_text(html_path.read_text().replace("</body>", PROBE + "</body>"))
    with tempfile.TemporaryDirectory() as profile:
        # the flags of a closed network (no background connections, no first-run, own profile)
        cmd = [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={profile}",
            f"--window-size={width},1000",
            "--virtual-time-budget=10000",
            "--dump-dom",
            probe.as_uri(),
        ]
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=240).stdout
    title = re.search(r"<title>(.*?)</title>", out, re.S)
    assert title, "chromium printed no page"
    return json.loads(title.group(1).replace("&quot;", '"'))


@pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium is not installed (Debian: apt-get install chromium)"
)
def test_the_report_renders_in_chromium_with_every_image(tmp_path):
    figs = {"fig6_article_a1p0": png(tmp_path / "fig6.png"), "fig7_article_a1p0": png(tmp_path / "fig7.png")}
    render(tmp_path, metrics(), figures=figs)
    seen = chromium_probe(tmp_path / "report.html")
    assert seen["images"] == 2 and seen["broken"] == []
    assert seen["scrollWidth"] <= seen["width"], "the page overruns a 1400 px window"


@pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed")
def test_a_broken_image_is_caught(tmp_path):
    page = tmp_path / "p.html"
    page.write_text(
        '<html><head><title>x</title></head><body><img alt="gone" src="data:image/png;base64,AAAA">'
        "</body></html>"
    )
    assert chromium_probe(page)["broken"] == ["gone"]
