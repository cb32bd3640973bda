# The stability suite: the heavier hard cases of tests/test_stability.py (marked slow) and the
# 500 ms run, and, where the profile asks (stability.fault_tests), the fault tests of
# tests/test_faults.py (issue 12: SIGKILL at every instant of a run and resume, a full disk,
# concurrent runs, the CLI fuzz; 408 s of the suite's 492 s in the full profile on 2026-12-17, ~120 s of
# 242 s since the kill-and-resume runs fork from a preloaded interpreter, tests/cli_server.py);
# each case with its outcome in the report, and the gate fails when one fails (metric
# stability_failed_cases).
STABILITY_TESTS = ["tests/test_stability.py", "tests/test_mps_drop.py"]
if PROF["stability"]["fault_tests"]:
    STABILITY_TESTS.append("tests/test_faults.py")

rule stability_suite:
    """pytest -m slow on the stability cases; JUnit XML -> table and metrics."""
    input:
        tests=STABILITY_TESTS,
    output:
        junit="results/stability/junit.xml",
        series=directory("results/stability/series"),  # each case's run (tests/keep_series.py)
    params:
        faults="tests/test_faults.py" if PROF["stability"]["fault_tests"] else "",
    threads: 1
    priority: 20
    resources:
        mem_mb=3000,
        runtime=60,
    log:
        "results/logs/stability_suite.log",
    benchmark:
        "results/benchmarks/stability_suite.tsv"
    # a failing case must not stop the pipeline: the table and the gate report it
    shell:
        "mkdir -p {output.series:q} && LEVDROP_STABILITY_SERIES={output.series:q} "
        "NUMBA_NUM_THREADS={threads} python -m pytest -q -p no:cacheprovider -m slow tests/test_stability.py "
        "tests/test_mps_drop.py::test_long_run_stays_a_drop {params.faults} "
        "--junitxml={output.junit} > {log} 2>&1 || true"


rule stability_table:
    """The stability cases' table (what physics expects of each, from its test's docstring) and metric."""
    input:
        junit="results/stability/junit.xml",
        series="results/stability/series",
        tests=STABILITY_TESTS,
    output:
        table=report("results/stability/stability.csv", caption="../report/stability.rst", category="Stability"),
        metrics="results/stability/stability_metrics.json",
        fig=report("results/stability/stability.png", caption="../report/stability_figure.rst", category="Stability"),
    threads: 1
    resources:
        mem_mb=500,
    log:
        "results/logs/stability_table.log",
    benchmark:
        "results/benchmarks/stability_table.tsv"
    script:
        "../scripts/stability_table.py"


REPORT_METRICS.append("results/stability/stability_metrics.json")
REPORT_TABLES["stability"] = "results/stability/stability.csv"
REPORT_FIGURES["stability"] = "results/stability/stability.png"
REPORT_BENCHMARKS += ["results/benchmarks/stability_suite.tsv", "results/benchmarks/stability_table.tsv"]
