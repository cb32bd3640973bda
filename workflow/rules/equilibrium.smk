# The static equilibrium of the levitated drop (issue 11): a second method for the drop's shape,
# a nonlinear solve (no time stepping). For each case: the equilibrium, its linear theory and the
# quasi-static shape at the heights the coupled run passes (Fig. 9's overlay); where the profile
# asks (equilibrium section): the H(A) / z_eq(A) curves to the folds, and the loss-factor study.
EQ = PROF["equilibrium"]


rule equilibrium:
    """Static equilibrium shape and height of one case beside its coupled run's 35-50 ms window."""
    input:
        scene="data/scenes/{case}.yaml",
        timeseries="results/{case}/run/timeseries.csv",
        article=ARTICLE,
    output:
        result="results/{case}/equilibrium.json",
        metrics="results/{case}/equilibrium_metrics.json",
    threads: 1
    priority: 12
    resources:
        mem_mb=3000,
    log:
        "results/logs/equilibrium_{case}.log",
    benchmark:
        "results/benchmarks/equilibrium_{case}.tsv"
    script:
        "../scripts/equilibrium.py"


REPORT_METRICS += expand("results/{case}/equilibrium_metrics.json", case=CASES)
REPORT_BENCHMARKS += expand("results/benchmarks/equilibrium_{case}.tsv", case=CASES)

if EQ.get("curve"):
    # the user sweep's runs are points of the curve when it varies an f1 amplitude of a case
    # (config/sweeps/f1_amplitude.yaml): `--config sweep=config/sweeps/f1_amplitude.yaml`
    from levdrop.pipeline.equilibrium import sweeps_f1_amplitude

    CURVE_SWEEP = {}
    if config.get("sweep") and sweeps_f1_amplitude(SWEEP_SPEC, CASES):
        CURVE_SWEEP = dict(
            sweep=config["sweep"],
            sweep_timeseries=expand(f"results/sweeps/{SWEEP_NAME}/{{point}}/timeseries.csv", point=SWEEP_POINTS),
        )

    rule equilibrium_curve:
        """H(A) and z_eq(A) of the static equilibrium by continuation in the f1 amplitude, to the folds,
        with the coupled runs on it."""
        input:
            unpack(lambda w: CURVE_SWEEP),
            scenes=expand("data/scenes/{case}.yaml", case=CASES),
            article=ARTICLE,
            coupled=expand("results/{case}/run/timeseries.csv", case=CASES),
        output:
            table="results/equilibrium/curves.csv",
            fig=report("results/equilibrium/curves.png", caption="../report/equilibrium_curves.rst", category="Drop"),
            summary="results/equilibrium/curves.json",
            metrics="results/equilibrium/curves_metrics.json",
        params:
            settings=EQ["curve"],
        threads: 1
        priority: 12
        resources:
            mem_mb=3000,
            runtime=60,
        log:
            "results/logs/equilibrium_curve.log",
        benchmark:
            "results/benchmarks/equilibrium_curve.tsv"
        script:
            "../scripts/equilibrium_curve.py"

    REPORT_METRICS.append("results/equilibrium/curves_metrics.json")
    REPORT_FIGURES["equilibrium_curves"] = "results/equilibrium/curves.png"
    REPORT_BENCHMARKS.append("results/benchmarks/equilibrium_curve.tsv")

if EQ.get("loss_sweep"):

    rule loss_sweep:
        """What the assumed cavity loss decides: drive, reverberation, height, torque, shape against eta."""
        input:
            scene="data/scenes/article_a1p0.yaml",
        output:
            table=report("results/loss/loss_sweep.csv", caption="../report/loss_table.rst", category="Acoustics"),
            fig=report("results/loss/loss_sweep.png", caption="../report/loss_sweep.rst", category="Acoustics"),
            summary="results/loss/loss_sweep.json",
            metrics="results/loss/loss_metrics.json",
        params:
            settings=EQ["loss_sweep"],
        threads: 1
        resources:
            mem_mb=4000,
            runtime=90,
        log:
            "results/logs/loss_sweep.log",
        benchmark:
            "results/benchmarks/loss_sweep.tsv"
        script:
            "../scripts/loss_sweep.py"

    REPORT_METRICS.append("results/loss/loss_metrics.json")
    REPORT_FIGURES["loss_sweep"] = "results/loss/loss_sweep.png"
    REPORT_TABLES["loss_sweep"] = "results/loss/loss_sweep.csv"
    REPORT_BENCHMARKS.append("results/benchmarks/loss_sweep.tsv")
