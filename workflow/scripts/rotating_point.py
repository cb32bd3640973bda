"""One point of the spinning-drop study (with the profile's two-lobed seed for the bifurcation's
bracket): levdrop.pipeline.rotating.rotating_point."""

from levdrop.pipeline import run_logged, use_threads
from levdrop.pipeline.rotating import rotating_point

sm = snakemake  # noqa: F821
use_threads(sm.threads)
run_logged(
    sm.log[0],
    rotating_point,
    # a point of a grid names them in its path, the long lobed run in its params
    float(getattr(sm.params, "bond", None) or sm.wildcards.bond),
    float(getattr(sm.params, "ratio", None) or sm.wildcards.ratio),
    float(sm.params.end_time),
    sm.output.run,
    sm.output.row,
    seed=float(getattr(sm.params, "seed", 0.0)),
)
