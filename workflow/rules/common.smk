# What every rule file shares: the profile (config/profiles/<profile>.yaml, validated), the
# scene helpers, the `levdrop run` arguments of a derived run, and what each file adds to
# the report.
import json
import os
import re
import shlex
from pathlib import Path

import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate


def _load_yaml(path, what):
    """A YAML file of the configuration, or a one-line error naming it."""
    try:
        return yaml.safe_load(Path(path).read_text())
    except FileNotFoundError:
        raise WorkflowError(f"{what}: no such file {path}") from None
    except yaml.YAMLError as err:
        raise WorkflowError(f"{what}: {path} is not valid YAML ({str(err).splitlines()[0]})") from None


PROFILE = config["profile"]
PROF = _load_yaml(f"config/profiles/{PROFILE}.yaml", f"profile {PROFILE!r}")
validate(PROF, "../schemas/profile.schema.yaml")
CASES = config["cases"]
RUNS = PROF["coupled_runs"]
ARTICLE = "data/reference/article.yaml"
TOLERANCES = "data/reference/tolerances.yaml"
# the spinning-drop study in the report and the accuracy tables (`--config rotating=true`;
# snakemake passes the value as the string "true", the schema accepts both spellings)
ROTATING = str(config.get("rotating", False)).lower() == "true"

# The jobs share their DPSM wall factorisations through an on-disk cache (~3 s per drive
# and job otherwise; levdrop.acoustics.wall_cache: keyed by everything the factors depend
# on, so a loaded entry is the bits a job would compute). A LEVDROP_CACHE of the caller's
# environment is kept.
os.environ.setdefault("LEVDROP_CACHE", str(Path("results/cache").resolve()))

# Scheduling on 2 cores (rule `priority:`): the two-thread jobs first (initial_stress,
# acoustic_checks: they need both cores free), then the longest (stability_suite), the chain
# coupled_run -> equilibrium -> equilibrium_curve, and the 3D k-Wave box; the rest fills in.
# Snakemake's ILP scheduler maximises the summed priority of the jobs it starts, so a
# two-thread job must outrank two one-thread jobs together (50 > 20 + 15): with 30 they still
# ran last (full profile at ebd9b87). Measured before any priority (11bee8a): 48 s of one idle
# core at the end; with the chain first (ebd9b87): 27 s.

# what each rule file contributes to the report: metrics JSON, figures, tables, benchmarks
REPORT_METRICS = []
REPORT_FIGURES = {}
REPORT_TABLES = {}
REPORT_BENCHMARKS = []


def scene_file(name):
    return f"data/scenes/{name}.yaml"


def scene_radius(name):
    return float(_load_yaml(scene_file(name), f"scene {name!r}")["drop"]["radius"])


def set_args(settings):
    """--set arguments of `levdrop run`, each one shell word: KEY=VALUE with the value as JSON
    (which YAML reads back exactly), so no configured value can become shell syntax."""
    return " ".join(f"--set {shlex.quote(f'{k}={json.dumps(v)}')}" for k, v in settings.items())


def run_overrides(radius, end_time, extra=None):
    """The scene overrides of a derived coupled run: spacing radius / particles_per_radius,
    the end time, the profile's further overrides (coupled_runs.set) and ``extra``."""
    return {"numerics.mps.particle_spacing": radius / RUNS["particles_per_radius"],
            "numerics.end_time": end_time, **RUNS.get("set", {}), **(extra or {})}


def run_settings(radius, end_time, extra=None):
    """``run_overrides`` as the --set arguments of `levdrop run`."""
    return set_args(run_overrides(radius, end_time, extra))


def same_computation(scene_a, overrides_a, scene_b, overrides_b):
    """True when two `levdrop run`s (scene file, overrides) compute the same numbers
    (``levdrop.rundir.same_computation``: the same resolved scene but for its snapshot interval)."""
    from levdrop.rundir import same_computation as same
    from levdrop.scene import load_scene

    return same(load_scene(scene_a, overrides_a), load_scene(scene_b, overrides_b))

