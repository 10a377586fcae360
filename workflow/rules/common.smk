# The run's effective config, its per-stage parts, the run's paths and the input functions
# of the per-station rules.
import hashlib
import json
import sys

from pipeline import config as colony_config

import yaml
from snakemake.utils import update_config


def _typed(value):
    """A --config value with its nested scalars typed (Snakemake leaves them strings)."""
    if isinstance(value, dict):
        return {k: _typed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed(v) for v in value]
    if isinstance(value, str):
        try:
            return yaml.safe_load(value)
        except yaml.YAMLError:
            return value
    return value


# Every --configfile and --config merged by Snakemake, defaults filled, every check of
# pipeline.config passed: a bad config stops the workflow here, in one line, before any job.
_SOURCES = [str(f) for f in workflow.overwrite_configfiles] or ["configs/default.yaml"]
_OVERRIDES = workflow.config_settings.overwrite_config
if _OVERRIDES:
    _SOURCES.append("--config")
    for _key, _value in _OVERRIDES.items():
        if isinstance(_value, dict | list):
            update_config(config, {_key: _typed(_value)})
try:
    EFFECTIVE = colony_config.validate(dict(config), " + ".join(_SOURCES))
except colony_config.ConfigError as exc:
    sys.exit(f"colony: config error: {exc}")

RUN = EFFECTIVE["run"]
RESULTS = f"results/{RUN}"
RENDERS = f"renders/{RUN}"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"
STAGE_CONFIGS = f"{RESULTS}/config"


def stage_config(stage):
    """The config file of ``stage``: only the sections it reads (pipeline.config.STAGE_SECTIONS)."""
    return f"{STAGE_CONFIGS}/{stage}.yaml"


wildcard_constraints:
    station=r"[A-Za-z0-9_.-]+",
    stage="|".join(["effective", *colony_config.STAGE_SECTIONS]),


def stage_config_text(stage):
    """The text of a stage's config file (``effective``: the whole config)."""
    part = EFFECTIVE if stage == "effective" else colony_config.stage_config(EFFECTIVE, stage)
    return colony_config.dump(part)


# One job per stage config. The digest of its text is a param, so Snakemake reruns it (and
# so the stage reading it) when, and only when, that stage's sections change.
rule stage_config:
    output:
        f"{STAGE_CONFIGS}/{{stage}}.yaml",
    params:
        sha1=lambda wildcards: hashlib.sha1(stage_config_text(wildcards.stage).encode()).hexdigest(),
    localrule: True
    run:
        with open(output[0], "w") as f:
            f.write(stage_config_text(wildcards.stage))


def planned_stations(wildcards):
    """Station ids, known once the plan checkpoint has run."""
    with open(checkpoints.plan.get().output.stations) as f:
        return [s["id"] for s in json.load(f)["stations"]]


def station_files(pattern):
    """Input function: ``pattern`` (with ``{station}``) for every planned station."""

    def files(wildcards):
        return expand(pattern, station=planned_stations(wildcards))

    return files
