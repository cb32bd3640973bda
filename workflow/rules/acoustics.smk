# Article Figs. 6 and 7: the f1/f2 fields in the box with the initial drop and the radiation
# stresses on it; the DPSM acceptance checks; the levitation height of each case.

rule initial_stress:
    """DPSM fields, P_rad and tau_R on the initial drop of one case; Figs. 6-7 and their metrics."""
    input:
        scene="data/scenes/{case}.yaml",
        article=ARTICLE,
    output:
        fig6=report("results/{case}/fig6_fields.png", caption="../report/fig6.rst", category="Acoustics", subcategory="{case}"),
        fig7=report("results/{case}/fig7_stresses.png", caption="../report/fig7.rst", category="Acoustics", subcategory="{case}"),
        metrics="results/{case}/initial_stress_metrics.json",
        forces="results/{case}/initial_forces.csv",
    threads: 2
    priority: 50
    resources:
        mem_mb=4000,
    log:
        "results/logs/initial_stress_{case}.log",
    benchmark:
        "results/benchmarks/initial_stress_{case}.tsv"
    script:
        "../scripts/initial_stress.py"


rule acoustic_checks:
    """Acceptance checks of the DPSM solver against exact fields (errors 1-5)."""
    input:
        scene="data/scenes/article_a1p0.yaml",
    output:
        table=report("results/acoustic_checks.csv", caption="../report/acoustic_checks.rst", category="Acoustics"),
        metrics="results/acoustic_checks.json",
    threads: 2
    priority: 50
    resources:
        mem_mb=4000,
    log:
        "results/logs/acoustic_checks.log",
    benchmark:
        "results/benchmarks/acoustic_checks.tsv"
    script:
        "../scripts/acoustic_checks.py"


rule levitation_height:
    """Height where f1's radiation force on the rigid spherical drop balances its weight."""
    input:
        scene="data/scenes/{case}.yaml",
    output:
        height="results/{case}/levitation_height.json",
    threads: 1
    resources:
        mem_mb=3000,
    log:
        "results/logs/levitation_height_{case}.log",
    benchmark:
        "results/benchmarks/levitation_height_{case}.tsv"
    script:
        "../scripts/levitation_height.py"


REPORT_METRICS += expand("results/{case}/initial_stress_metrics.json", case=CASES)
REPORT_METRICS += ["results/acoustic_checks.json"]
REPORT_FIGURES.update({f"fig6_{c}": f"results/{c}/fig6_fields.png" for c in CASES})
REPORT_FIGURES.update({f"fig7_{c}": f"results/{c}/fig7_stresses.png" for c in CASES})
REPORT_TABLES["acoustic_checks"] = "results/acoustic_checks.csv"
REPORT_BENCHMARKS += expand("results/benchmarks/initial_stress_{case}.tsv", case=CASES)
REPORT_BENCHMARKS += ["results/benchmarks/acoustic_checks.tsv"]
REPORT_BENCHMARKS += expand("results/benchmarks/levitation_height_{case}.tsv", case=CASES)
