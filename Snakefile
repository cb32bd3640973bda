# levdrop: the whole study. `snakemake --cores 2` regenerates every figure, table and the
# report under results/; `--config profile=ci` runs the reduced profile CI runs. What a
# profile runs is config/profiles/<profile>.yaml; the bands it is judged by are
# data/reference/tolerances.yaml. Rules are thin: each calls one levdrop.pipeline function
# through a workflow/scripts/ file (ARCHITECTURE.md maps every output to its rule).
from snakemake.utils import min_version, validate

min_version("9.0")

configfile: "config/config.yaml"
validate(config, "workflow/schemas/config.schema.yaml")

include: "workflow/rules/common.smk"
include: "workflow/rules/acoustics.smk"
include: "workflow/rules/crosscheck.smk"
include: "workflow/rules/drop.smk"
include: "workflow/rules/equilibrium.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/accuracy.smk"
include: "workflow/rules/rotating.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        "results/report.html",
        "results/gate.ok",
