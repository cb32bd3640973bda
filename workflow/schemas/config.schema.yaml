$schema: "https://json-schema.org/draft/2020-12/schema"
description: levdrop pipeline configuration (config/config.yaml; `--config KEY=VALUE` overrides)
type: object
additionalProperties: false
properties:
  # a profile is a file config/profiles/<profile>.yaml (schema: profile.schema.yaml)
  profile: {enum: [full, ci], default: full}
  cases:
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
    minItems: 1
    uniqueItems: true
    default: [article_a1p0, article_a1p3]
  radius_sweep_scene: {type: string, pattern: "^[A-Za-z0-9_]+$", default: article_a1p0}
  # a user sweep: the path of a sweep file (config/sweeps/*.yaml, schema in
  # workflow/schemas/sweep.schema.yaml) or null; `--config sweep=PATH`
  sweep: {type: ["string", "null"], default: null}
  # the spinning-drop study (issue 14: ~5 min of 2 cores in the full profile) in the report;
  # off by default so that `snakemake --cores 2` keeps its time; `--config rotating=true`
  # (snakemake reads `--config rotating=true` as the string "true": both spellings are accepted)
  rotating: {enum: [true, false, "true", "false", "True", "False"], default: false}
required: [profile, cases, radius_sweep_scene]
