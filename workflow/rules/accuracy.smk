# What accuracy costs in time (issue 6, part 1): one table per stage in the shared format of
# levdrop.validation.accuracy (stage, knob, series, setting, label, x, reference, metric, error,
# wall_seconds, is_default, ...), then one summary: the cheapest setting per target accuracy,
# the fitted orders beside theory, the metrics and one error-against-time figure per stage.
# Stages: DPSM walls and drop (one-thread sweeps, side by side on 2 cores), k-Wave (the
# cross-check's rows, not re-run), MPS spacing and time step, the coupled run's interval and
# spacing (one `levdrop run` job per point). What runs: the profile's `accuracy` section.
from levdrop.validation.accuracy_drop import coupled_points, coupled_run_name, mps_points, mps_run_name

ACC = PROF["accuracy"]
ACC_DIR = "results/accuracy"
ACC_RUNS = f"{ACC_DIR}/runs"
ACC_SCENE = "data/scenes/article_a1p0.yaml"
ACC_STAGES = ["dpsm_walls", "dpsm_drop", "kwave", "mps", "coupled"]
ACC_TABLES = [f"{ACC_DIR}/{s}.csv" for s in ACC_STAGES]
if ROTATING:  # the spinning drop's spacings, written by rotating_table (rotating.smk)
    ACC_STAGES.append("rotating")
    ACC_TABLES.append("results/rotating/accuracy_rotating.csv")
MPS_POINTS = {mps_run_name(*p): p for p in mps_points(ACC)}
COUPLED_POINTS = {coupled_run_name(*p): p for p in coupled_points(ACC)}
MPS_SCENES = {"osc": "data/scenes/mps_l2_oscillation.yaml", "static": "data/scenes/mps_static_drop.yaml",
              "semi": "data/scenes/mps_l2_oscillation.yaml", "proj": "data/scenes/mps_l2_oscillation.yaml"}


rule accuracy_dpsm_walls:
    """DPSM wall source spacing, offset and cell averaging vs the closed-form f1/f2 fields, timed."""
    input:
        scene=ACC_SCENE,
    output:
        table=f"{ACC_DIR}/dpsm_walls.csv",
    params:
        settings=ACC,
    threads: 1
    resources:
        # largest wall system: 5208 sources (h = 3 mm), a 434 MB complex matrix factorised in place
        mem_mb=3000,
    log:
        "results/logs/accuracy_dpsm_walls.log",
    benchmark:
        "results/benchmarks/accuracy_dpsm_walls.tsv"
    script:
        "../scripts/accuracy_dpsm_walls.py"


rule accuracy_dpsm_drop:
    """DPSM drop points and source offset vs the rigid-sphere series, the boundary-layer torque
    and the finest drop, timed."""
    input:
        scene=ACC_SCENE,
    output:
        table=f"{ACC_DIR}/dpsm_drop.csv",
    params:
        settings=ACC,
    threads: 1
    resources:
        mem_mb=2500,
    log:
        "results/logs/accuracy_dpsm_drop.log",
    benchmark:
        "results/benchmarks/accuracy_dpsm_drop.tsv"
    script:
        "../scripts/accuracy_dpsm_drop.py"


rule accuracy_kwave:
    """k-Wave points per wavelength: the k-Wave rows of the cross-check table (not re-run)."""
    input:
        crosscheck="results/crosscheck/crosscheck.csv",
    output:
        table=f"{ACC_DIR}/kwave.csv",
    threads: 1
    resources:
        mem_mb=500,
    log:
        "results/logs/accuracy_kwave.log",
    benchmark:
        "results/benchmarks/accuracy_kwave.tsv"
    script:
        "../scripts/accuracy_kwave.py"


def mps_point_settings(w):
    kind, ratio, safety = MPS_POINTS[w.name]
    end = ACC["static_end_time"] if kind == "static" else ACC["oscillation_end_time"]
    if kind in ("semi", "proj"):  # the semi-implicit surface tension at a fixed step (safety: the step, s)
        step = {"numerics.mps.surface_tension_scheme": "semi_implicit", "numerics.mps.time_step": safety}
        if kind == "proj":  # with the exact projection; a free drop's interval no shorter than its step
            step["numerics.mps.projection_iterations"] = ACC["mps_semi_implicit"]["projected"]["iterations"]
            step["numerics.coupling_interval"] = max(safety, 2.0e-4)
    else:
        step = {"numerics.mps.safety_factor": safety}
    return set_args({"numerics.mps.particle_spacing": 1.0e-3 / ratio, **step,
                     "numerics.end_time": end, "numerics.snapshot_interval": 1.0})


rule accuracy_mps_run:
    """One MPS point: the l = 2 oscillation or the static drop at one spacing and time step."""
    input:
        scene=lambda w: MPS_SCENES[MPS_POINTS[w.name][0]],
    output:
        metrics=f"{ACC_RUNS}/mps_{{name}}/metrics.json",
        timeseries=f"{ACC_RUNS}/mps_{{name}}/timeseries.csv",
    wildcard_constraints:
        name="|".join(map(re.escape, MPS_POINTS)) or "none",
    params:
        sets=mps_point_settings,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    log:
        "results/logs/accuracy_mps_{name}.log",
    benchmark:
        "results/benchmarks/accuracy_mps_{name}.tsv"
    shell:
        f"NUMBA_NUM_THREADS={{threads}} levdrop run {{input.scene:q}} --out {ACC_RUNS}/mps_{{wildcards.name}} {{params.sets}} 2> {{log:q}}"


def coupled_point_overrides(name):
    ratio, interval_ms = COUPLED_POINTS[name]
    return {"numerics.mps.particle_spacing": 1.0e-3 / ratio, "numerics.coupling_interval": interval_ms * 1e-3,
            "numerics.end_time": ACC["coupled_end_time"], "numerics.snapshot_interval": 1.0,
            **RUNS.get("set", {})}


def coupled_point_settings(w):
    return set_args(coupled_point_overrides(w.name))


def _coupled_point_dir(name):
    """Where a coupled point's run is: a radius-sweep run that computes the same numbers
    (``same_computation``: in the full profile the a/12, 0.2 ms point is the sweep's a = 1.0 mm
    run, its series equal byte for byte; only its snapshots differ, 0.6 % of that run's wall
    time) is read from the sweep rather than run twice; otherwise its own run."""
    over = coupled_point_overrides(name)
    for r in SWEEP_RADII:
        if same_computation(ACC_SCENE, over, scene_file(SWEEP_SCENE), sweep_overrides(r)):
            return f"results/radius_sweep/a{r}mm"
    return f"{ACC_RUNS}/coupled_{name}"


COUPLED_DIRS = {name: _coupled_point_dir(name) for name in COUPLED_POINTS}
COUPLED_OWN_RUNS = [n for n, d in COUPLED_DIRS.items() if d == f"{ACC_RUNS}/coupled_{n}"]


rule accuracy_coupled_run:
    """One coupled point: the a = 1.0 mm case at one spacing and coupling interval, first 10 ms."""
    input:
        scene=ACC_SCENE,
    output:
        metrics=f"{ACC_RUNS}/coupled_{{name}}/metrics.json",
        timeseries=f"{ACC_RUNS}/coupled_{{name}}/timeseries.csv",
    wildcard_constraints:
        name="|".join(map(re.escape, COUPLED_OWN_RUNS)) or "none",
    params:
        sets=coupled_point_settings,
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    log:
        "results/logs/accuracy_coupled_{name}.log",
    benchmark:
        "results/benchmarks/accuracy_coupled_{name}.tsv"
    shell:
        f"NUMBA_NUM_THREADS={{threads}} levdrop run {{input.scene:q}} --out {ACC_RUNS}/coupled_{{wildcards.name}} {{params.sets}} 2> {{log:q}}"


rule accuracy_drop_tables:
    """The MPS and coupled stages' tables from their runs."""
    input:
        mps=expand(f"{ACC_RUNS}/mps_{{name}}/metrics.json", name=list(MPS_POINTS)),  # in mps_points' order
        coupled=[f"{COUPLED_DIRS[n]}/metrics.json" for n in COUPLED_POINTS],  # in coupled_points' order
        scene=MPS_SCENES["osc"],
    output:
        mps=f"{ACC_DIR}/mps.csv",
        coupled=f"{ACC_DIR}/coupled.csv",
    params:
        settings=ACC,
    threads: 1
    resources:
        mem_mb=1000,
    log:
        "results/logs/accuracy_drop_tables.log",
    benchmark:
        "results/benchmarks/accuracy_drop_tables.tsv"
    script:
        "../scripts/accuracy_drop_tables.py"


rule accuracy_summary:
    """Cheapest setting per target accuracy, convergence orders, metrics, one figure per stage."""
    input:
        tables=ACC_TABLES,
    output:
        summary=report(f"{ACC_DIR}/accuracy_summary.csv", caption="../report/accuracy_summary.rst", category="Accuracy and cost"),
        orders=report(f"{ACC_DIR}/accuracy_orders.csv", caption="../report/accuracy_orders.rst", category="Accuracy and cost"),
        metrics=f"{ACC_DIR}/accuracy_metrics.json",
        # one error-vs-time figure per stage: fig_<stage>
        **{f"fig_{s}": report(f"{ACC_DIR}/accuracy_{s}.png", caption=f"../report/accuracy_{s}.rst", category="Accuracy and cost")
           for s in ACC_STAGES},
    params:
        stages=ACC_STAGES,
        profile=PROFILE,
    threads: 1
    resources:
        mem_mb=1000,
    log:
        "results/logs/accuracy_summary.log",
    benchmark:
        "results/benchmarks/accuracy_summary.tsv"
    script:
        "../scripts/accuracy_summary.py"


rule accuracy_all:
    input:
        f"{ACC_DIR}/accuracy_summary.csv",
        f"{ACC_DIR}/accuracy_orders.csv",
        f"{ACC_DIR}/accuracy_metrics.json",
        expand(f"{ACC_DIR}/accuracy_{{stage}}.png", stage=ACC_STAGES),


REPORT_METRICS += [f"{ACC_DIR}/accuracy_metrics.json"]
REPORT_FIGURES.update({f"accuracy_{s}": f"{ACC_DIR}/accuracy_{s}.png" for s in ACC_STAGES})
REPORT_TABLES["accuracy_summary"] = f"{ACC_DIR}/accuracy_summary.csv"
REPORT_TABLES["accuracy_orders"] = f"{ACC_DIR}/accuracy_orders.csv"
REPORT_BENCHMARKS += [f"results/benchmarks/accuracy_{r}.tsv" for r in ("dpsm_walls", "dpsm_drop", "kwave", "drop_tables", "summary")]
REPORT_BENCHMARKS += expand("results/benchmarks/accuracy_mps_{name}.tsv", name=list(MPS_POINTS))
REPORT_BENCHMARKS += expand("results/benchmarks/accuracy_coupled_{name}.tsv", name=COUPLED_OWN_RUNS)


# The l = 2 resolution study (convergence plot) from the spacing series, against the exact
# viscous mode; only where the profile asks for it (it needs the a/12 run)
if ACC["mps_convergence"]:
    CONV_RATIOS = ACC["mps_ratios"]

    rule mps_convergence:
        """l = 2 period and decay time against the exact viscous mode at a/6 ... a/12: figure, table, orders."""
        input:
            scene=MPS_SCENES["osc"],
            runs=[f"{ACC_RUNS}/mps_{mps_run_name('osc', r, 0.5)}/metrics.json" for r in CONV_RATIOS],
        output:
            fig=report("results/mps_convergence/mps_convergence.png", caption="../report/mps_convergence.rst", category="MPS"),
            table="results/mps_convergence/mps_convergence.csv",
            metrics="results/mps_convergence/mps_convergence_metrics.json",
        params:
            spacings=[1.0e-3 / r for r in CONV_RATIOS],
        threads: 1
        resources:
            mem_mb=1000,
        log:
            "results/logs/mps_convergence.log",
        benchmark:
            "results/benchmarks/mps_convergence.tsv"
        script:
            "../scripts/mps_convergence.py"

    REPORT_METRICS.append("results/mps_convergence/mps_convergence_metrics.json")
    REPORT_BENCHMARKS.append("results/benchmarks/mps_convergence.tsv")
    REPORT_FIGURES["mps_convergence"] = "results/mps_convergence/mps_convergence.png"
