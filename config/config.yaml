# Pipeline configuration (validated against workflow/schemas/config.schema.yaml).
# profile: "full" runs the study at the article's settings; "ci" a reduced version whose
# checks keep their tolerances. What a profile runs is config/profiles/<profile>.yaml (the one
# place a profile is defined); the bands it is judged by, data/reference/tolerances.yaml.
profile: full
# the article's cases: scene files under data/scenes/
cases: [article_a1p0, article_a1p3]
# Fig. 11's radius sweep derives its runs from this scene (drop.radius replaced); the radii
# and the duration are the profile's (radius_sweep)
radius_sweep_scene: article_a1p0
# a user sweep: the path of a sweep file (config/sweeps/*.yaml) or null; `--config sweep=PATH`
sweep: null
# the spinning-drop study (issue 14; the profile's `rotating` section says which points): its
# table, figure and metrics in the report. Off by default: it adds ~5 min of 2 cores to the
# full profile. `--config rotating=true`, or the target alone: `snakemake --cores 2 rotating_all`
rotating: false
