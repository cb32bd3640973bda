# The coupled DPSM-MPS runs of the article's cases (Figs. 8-10), the radius sweep of Fig. 11,
# the animations, and a user sweep (`--config sweep=config/sweeps/NAME.yaml`). Resolution and
# duration: the profile's coupled_runs and radius_sweep sections.
SWEEP = PROF["radius_sweep"]
SWEEP_SCENE = config["radius_sweep_scene"]
SWEEP_RADII = [f"{r:g}" for r in SWEEP["radii_mm"]]


def sweep_overrides(radius_mm):
    """The scene overrides of the sweep's run at ``radius_mm`` (a SWEEP_RADII string)."""
    radius = float(radius_mm) * 1e-3
    return run_overrides(radius, SWEEP["end_time"], {"drop.radius": radius})


rule coupled_run:
    """levdrop run: the MPS drop coupled to DPSM every coupling interval (article Fig. 4)."""
    input:
        scene="data/scenes/{case}.yaml",
    output:
        timeseries="results/{case}/run/timeseries.csv",
        metrics="results/{case}/run/metrics.json",
    params:
        sets=lambda w: run_settings(scene_radius(w.case), RUNS["end_time"]),
    threads: 1
    priority: 15
    resources:
        mem_mb=3000,
        runtime=60,
    log:
        "results/logs/coupled_run_{case}.log",
    benchmark:
        "results/benchmarks/coupled_run_{case}.tsv"
    shell:
        # one numba thread per run: the two cases (and the sweep) run side by side on 2 cores
        "NUMBA_NUM_THREADS={threads} levdrop run {input.scene:q} --out results/{wildcards.case}/run {params.sets} 2> {log:q}"


rule radius_run:
    """One radius of Fig. 11: the radius-sweep scene with drop.radius replaced, first 10 ms."""
    input:
        scene=scene_file(SWEEP_SCENE),
    output:
        timeseries="results/radius_sweep/a{radius}mm/timeseries.csv",
        metrics="results/radius_sweep/a{radius}mm/metrics.json",
    wildcard_constraints:
        radius="|".join(map(re.escape, SWEEP_RADII)),
    params:
        sets=lambda w: set_args(sweep_overrides(w.radius)),
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    log:
        "results/logs/radius_run_a{radius}mm.log",
    benchmark:
        "results/benchmarks/radius_run_a{radius}mm.tsv"
    shell:
        "NUMBA_NUM_THREADS={threads} levdrop run {input.scene:q} --out results/radius_sweep/a{wildcards.radius}mm {params.sets} 2> {log:q}"


rule drop_figures:
    """Figs. 8 (shape and flow at the end, a = 1.0 mm), 9 (H(t)) and 10 (spin rate), their metrics."""
    input:
        scenes=expand("data/scenes/{case}.yaml", case=CASES),
        timeseries=expand("results/{case}/run/timeseries.csv", case=CASES),
        runs=expand("results/{case}/run/metrics.json", case=CASES),
        heights=expand("results/{case}/levitation_height.json", case=CASES),
        equilibria=expand("results/{case}/equilibrium.json", case=CASES),
        article=ARTICLE,
    output:
        fig8=report("results/fig8_drop.png", caption="../report/fig8.rst", category="Drop"),
        fig9=report("results/fig9_aspect_ratio.png", caption="../report/fig9.rst", category="Drop"),
        fig10=report("results/fig10_spin.png", caption="../report/fig10.rst", category="Drop"),
        metrics="results/drop_metrics.json",
    threads: 1
    resources:
        mem_mb=2000,
    log:
        "results/logs/drop_figures.log",
    benchmark:
        "results/benchmarks/drop_figures.tsv"
    script:
        "../scripts/drop_figures.py"


rule fig11:
    """Fig. 11: alpha_L over the first 10 ms against the initial radius, with the theory."""
    input:
        scene=scene_file(SWEEP_SCENE),
        timeseries=expand("results/radius_sweep/a{radius}mm/timeseries.csv", radius=SWEEP_RADII),
    output:
        fig=report("results/fig11_alpha_radius.png", caption="../report/fig11.rst", category="Drop"),
        table=report("results/fig11_alpha_radius.csv", caption="../report/fig11_table.rst", category="Drop"),
        metrics="results/fig11_metrics.json",
    params:
        radii_mm=SWEEP["radii_mm"],
    threads: 1
    resources:
        mem_mb=1000,
    log:
        "results/logs/fig11.log",
    benchmark:
        "results/benchmarks/fig11.tsv"
    script:
        "../scripts/fig11.py"


rule animation:
    """GIF (and MP4 when ffmpeg exists) of a coupled run: shape by pressure, arrows, H and omega."""
    input:
        timeseries="results/{case}/run/timeseries.csv",
        metrics="results/{case}/run/metrics.json",
    output:
        gif=report("results/{case}/animation.gif", caption="../report/animation.rst", category="Drop", subcategory="{case}"),
    threads: 1
    resources:
        mem_mb=2000,
    log:
        "results/logs/animation_{case}.log",
    benchmark:
        "results/benchmarks/animation_{case}.tsv"
    script:
        "../scripts/animation.py"


REPORT_METRICS += ["results/drop_metrics.json", "results/fig11_metrics.json"]
REPORT_FIGURES.update({"fig8": "results/fig8_drop.png", "fig9": "results/fig9_aspect_ratio.png",
                       "fig10": "results/fig10_spin.png", "fig11": "results/fig11_alpha_radius.png"})
REPORT_FIGURES.update({f"animation_{c}": f"results/{c}/animation.gif" for c in CASES})
REPORT_TABLES.update({"fig11": "results/fig11_alpha_radius.csv"})
REPORT_BENCHMARKS += (expand("results/benchmarks/coupled_run_{case}.tsv", case=CASES)
                      + expand("results/benchmarks/radius_run_a{radius}mm.tsv", radius=SWEEP_RADII)
                      + ["results/benchmarks/drop_figures.tsv", "results/benchmarks/fig11.tsv"]
                      + expand("results/benchmarks/animation_{case}.tsv", case=CASES))

if config.get("sweep"):
    SWEEP_SPEC = _load_yaml(config["sweep"], "--config sweep")
    validate(SWEEP_SPEC, "../schemas/sweep.schema.yaml")
    if not Path(scene_file(SWEEP_SPEC["scene"])).exists():
        raise WorkflowError(f"--config sweep: {config['sweep']}: scene {SWEEP_SPEC['scene']!r} is not a file under data/scenes/")
    SWEEP_NAME = SWEEP_SPEC["name"]
    SWEEP_POINTS = [f"v{i}" for i in range(len(SWEEP_SPEC["values"]))]

    def sweep_settings(point):
        value = SWEEP_SPEC["values"][int(point[1:])]
        radius = float(value) if SWEEP_SPEC["key"] == "drop.radius" else scene_radius(SWEEP_SPEC["scene"])
        end = SWEEP_SPEC.get("end_time", RUNS["end_time"])
        return run_settings(radius, end, {SWEEP_SPEC["key"]: value})

    rule sweep_run:
        """One value of the user sweep: the scene with KEY=VALUE at the profile's resolution."""
        input:
            scene=scene_file(SWEEP_SPEC["scene"]),
        output:
            timeseries=f"results/sweeps/{SWEEP_NAME}/{{point}}/timeseries.csv",
            metrics=f"results/sweeps/{SWEEP_NAME}/{{point}}/metrics.json",
        wildcard_constraints:
            point="|".join(SWEEP_POINTS),
        params:
            sets=lambda w: sweep_settings(w.point),
        threads: 1
        resources:
            mem_mb=3000,
            runtime=60,
        log:
            f"results/logs/sweep_{SWEEP_NAME}_{{point}}.log",
        benchmark:
            f"results/benchmarks/sweep_{SWEEP_NAME}_{{point}}.tsv"
        shell:
            f"NUMBA_NUM_THREADS={{threads}} levdrop run {{input.scene:q}} --out results/sweeps/{SWEEP_NAME}/{{wildcards.point}} {{params.sets}} 2> {{log:q}}"

    rule sweep_summary:
        """The study's metrics of every sweep run against the swept value: figure and table."""
        input:
            sweep=config["sweep"],
            scene=scene_file(SWEEP_SPEC["scene"]),
            timeseries=expand(f"results/sweeps/{SWEEP_NAME}/{{point}}/timeseries.csv", point=SWEEP_POINTS),
        output:
            fig=report(f"results/sweeps/{SWEEP_NAME}/summary.png", caption="../report/sweep.rst", category="Sweeps"),
            table=f"results/sweeps/{SWEEP_NAME}/summary.csv",
            metrics=f"results/sweeps/{SWEEP_NAME}/summary_metrics.json",
        threads: 1
        resources:
            mem_mb=1000,
        log:
            f"results/logs/sweep_{SWEEP_NAME}_summary.log",
        benchmark:
            f"results/benchmarks/sweep_{SWEEP_NAME}_summary.tsv"
        script:
            "../scripts/sweep_summary.py"

    REPORT_FIGURES[f"sweep_{SWEEP_NAME}"] = f"results/sweeps/{SWEEP_NAME}/summary.png"
    REPORT_TABLES["sweep"] = f"results/sweeps/{SWEEP_NAME}/summary.csv"
    REPORT_METRICS.append(f"results/sweeps/{SWEEP_NAME}/summary_metrics.json")
    REPORT_BENCHMARKS += expand(f"results/benchmarks/sweep_{SWEEP_NAME}_{{point}}.tsv", point=SWEEP_POINTS)
    REPORT_BENCHMARKS.append(f"results/benchmarks/sweep_{SWEEP_NAME}_summary.tsv")
