# The spinning-drop study (issue 14; validation.rotating_study, paper/rotating.md section 13): a
# free drop started at the rotating equilibrium at each of the profile's Sigma0 (rotating.bonds)
# and spacings (rotating.ratios), judged at its own settled Sigma against the theory; the table
# (with each run's cost), the figure H against Sigma and the metrics; and the bifurcation's
# bracket: points seeded with the two-lobed shape (rotating.lobes), judged by the sign of its
# growth. Its rules are always defined; the target `rotating_all` runs them alone, and
# `--config rotating=true` puts them in the report (off by default).
ROT = PROF["rotating"]
ROT_TAGS = [f"s{b:g}_a{r:g}" for b in ROT["bonds"] for r in ROT["ratios"]]
LOBES = ROT["lobes"]
LOBE_TAGS = [f"s{b:g}_a{r:g}" for b in LOBES["bonds"] for r in LOBES["ratios"]]


rule rotating_point:
    """One point: the run (results/rotating/runs/TAG/, a `levdrop run` directory) and its judged row."""
    input:
        scene="data/scenes/rotating_drop.yaml",
    output:
        run=directory("results/rotating/runs/s{bond}_a{ratio}"),
        row="results/rotating/rows/s{bond}_a{ratio}.json",
    wildcard_constraints:
        bond=r"[0-9.]+",
        ratio=r"[0-9.]+",
    params:
        end_time=ROT["end_time"],
    threads: 1
    resources:
        mem_mb=2000,  # an a/16 point: 17 138 particles
        runtime=15,
    log:
        "results/logs/rotating_point_s{bond}_a{ratio}.log",
    benchmark:
        "results/benchmarks/rotating_point_s{bond}_a{ratio}.tsv"
    script:
        "../scripts/rotating_point.py"


rule rotating_lobe_point:
    """One seeded point of the bifurcation's bracket: the run with the two-lobed seed (profile
    rotating.lobes.seed) and its judged row, with the envelope's growth rate."""
    input:
        scene="data/scenes/rotating_drop.yaml",
    output:
        run=directory("results/rotating/lobes/runs/s{bond}_a{ratio}"),
        row="results/rotating/lobes/rows/s{bond}_a{ratio}.json",
    wildcard_constraints:
        bond=r"[0-9.]+",
        ratio=r"[0-9.]+",
    params:
        end_time=LOBES["end_time"],
        seed=LOBES["seed"],
    threads: 1
    resources:
        mem_mb=1500,
        runtime=15,
    log:
        "results/logs/rotating_lobe_point_s{bond}_a{ratio}.log",
    benchmark:
        "results/benchmarks/rotating_lobe_point_s{bond}_a{ratio}.tsv"
    script:
        "../scripts/rotating_point.py"


rule rotating_lobes_long:
    """The seeded run past the bifurcation (profile rotating.lobes.long), long enough for the
    lobes to grow and settle into a two-lobed shape."""
    input:
        scene="data/scenes/rotating_drop.yaml",
    output:
        run=directory("results/rotating/lobes/long"),
        row="results/rotating/lobes/long.json",
    params:
        bond=LOBES["long"]["bond"],
        ratio=LOBES["long"]["ratio"],
        end_time=LOBES["long"]["end_time"],
        seed=LOBES["seed"],
    threads: 1
    resources:
        mem_mb=1500,
        runtime=30,
    log:
        "results/logs/rotating_lobes_long.log",
    benchmark:
        "results/benchmarks/rotating_lobes_long.tsv"
    script:
        "../scripts/rotating_point.py"


rule rotating_table:
    """The study's tables, metrics and figures from its points."""
    input:
        rows=expand("results/rotating/rows/{tag}.json", tag=ROT_TAGS),
        lobe_rows=expand("results/rotating/lobes/rows/{tag}.json", tag=LOBE_TAGS),
        lobe_runs=expand("results/rotating/lobes/runs/{tag}", tag=LOBE_TAGS),
        long_run="results/rotating/lobes/long",
        long_row="results/rotating/lobes/long.json",
    output:
        table="results/rotating/rotating_study.csv",
        metrics="results/rotating/rotating_metrics.json",
        accuracy="results/rotating/accuracy_rotating.csv",  # its stage of the accuracy tables
        fig=report("results/rotating/rotating_aspect_ratio.png", caption="../report/rotating.rst", category="Spinning drop"),
        lobes="results/rotating/rotating_lobes.csv",
        lobes_fig=report("results/rotating/rotating_lobes.png", caption="../report/rotating_lobes.rst", category="Spinning drop"),
        long_fig=report("results/rotating/rotating_lobes_long.png", caption="../report/rotating_lobes_long.rst", category="Spinning drop"),
    threads: 1
    resources:
        mem_mb=1000,
    log:
        "results/logs/rotating_table.log",
    benchmark:
        "results/benchmarks/rotating_table.tsv"
    script:
        "../scripts/rotating_table.py"


rule rotating_all:
    """The spinning-drop study alone: `snakemake --cores 2 rotating_all`."""
    input:
        "results/rotating/rotating_study.csv",
        "results/rotating/rotating_aspect_ratio.png",
        "results/rotating/rotating_lobes.png",
        "results/rotating/rotating_lobes_long.png",


if ROTATING:
    REPORT_METRICS.append("results/rotating/rotating_metrics.json")
    REPORT_TABLES["rotating"] = "results/rotating/rotating_study.csv"
    REPORT_FIGURES["rotating"] = "results/rotating/rotating_aspect_ratio.png"
    REPORT_TABLES["rotating_lobes"] = "results/rotating/rotating_lobes.csv"
    REPORT_FIGURES["rotating_lobes"] = "results/rotating/rotating_lobes.png"
    REPORT_FIGURES["rotating_lobes_long"] = "results/rotating/rotating_lobes_long.png"
    REPORT_BENCHMARKS += [f"results/benchmarks/rotating_point_s{b:g}_a{r:g}.tsv" for b in ROT["bonds"] for r in ROT["ratios"]]
    REPORT_BENCHMARKS += [f"results/benchmarks/rotating_lobe_point_s{b:g}_a{r:g}.tsv" for b in LOBES["bonds"] for r in LOBES["ratios"]]
    REPORT_BENCHMARKS.append("results/benchmarks/rotating_lobes_long.tsv")
    REPORT_BENCHMARKS.append("results/benchmarks/rotating_table.tsv")
