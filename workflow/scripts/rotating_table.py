"""The spinning-drop study's tables, metrics and figures: levdrop.pipeline.rotating.rotating_outputs."""

from levdrop.pipeline import run_logged
from levdrop.pipeline.rotating import rotating_outputs

sm = snakemake  # noqa: F821
run_logged(
    sm.log[0],
    rotating_outputs,
    list(sm.input.rows),
    sm.output.table,
    sm.output.metrics,
    sm.output.fig,
    sm.output.accuracy,
    lobe_rows=list(sm.input.lobe_rows),
    lobe_runs=list(sm.input.lobe_runs),
    lobes_csv=sm.output.lobes,
    lobes_png=sm.output.lobes_fig,
    long_run=sm.input.long_run,
    long_row=sm.input.long_row,
    long_png=sm.output.long_fig,
)
