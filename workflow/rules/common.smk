# The run's effective config, its per-stage parts, the run's paths and the input functions
# of the per-station rules.
import hashlib
import json
import os
import sys

from pipeline import config as colony_config

import yaml
from snakemake.io import get_flag_value, is_flagged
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


#: The run's artifact folders (pipeline.config.Config.folder), where a rule has no file to
#: name one by (a station list that is empty in a planning-only mission).
LAYOUT = {kind: str(path) for kind, path in colony_config.layout(RUN).items()}


def folders(**spec):
    """A params function: ``--<kind> DIR`` per kind, DIR the folder holding a declared file.

    ``kind="input.left:2"``: two levels above ``input.left`` (a list's first file). So
    each stage works on the files Snakemake gives it, wherever a storage plugin put them.
    """

    def flags(wildcards, input, output):
        parts = []
        for kind, where in spec.items():
            source, levels = where.split(":")
            which, name = source.split(".")
            files = getattr({"input": input, "output": output}[which], name)
            path = files if isinstance(files, str) else (files[0] if len(files) else None)
            folder = LAYOUT[kind] if path is None else str(path)
            for _ in range(int(levels) if path is not None else 0):
                folder = os.path.dirname(folder)
            parts.append(f"--{kind} {folder}")
        return " ".join(parts)

    return flags


def stage_config(stage):
    """The config file of ``stage``: only the sections it reads (pipeline.config.STAGE_SECTIONS)."""
    return f"{STAGE_CONFIGS}/{stage}.yaml"


def stage_config_text(stage):
    """The text of a stage's config file (``effective``: the whole config)."""
    part = EFFECTIVE if stage == "effective" else colony_config.stage_config(EFFECTIVE, stage)
    return colony_config.dump(part)


def write_stage_config(stage, path, log):
    """Write a stage's config file, and its digest to the job's log."""
    text = stage_config_text(stage)
    with open(path, "w") as f:
        f.write(text)
    with open(log, "w") as f:
        f.write(f"{path}: sha1 {hashlib.sha1(text.encode()).hexdigest()}\n")


def planned_stations(wildcards):
    """Station ids, known once the plan checkpoint has run."""
    # the file's own open() retrieves it first under a storage plugin
    with checkpoints.plan.get().output.stations.open() as f:
        return [s["id"] for s in json.load(f)["stations"]]


def declared(path):
    """``path`` as its rule declared it.

    Under a storage plugin a rule's output is its local copy, flagged with its storage
    object, which expand() refuses; the declared path is the object's query less the
    default storage prefix (as Snakemake's own Job._to_iofile recovers it).
    """
    if not is_flagged(path, "storage_object"):
        return path
    prefix = workflow.storage_settings.default_storage_prefix or ""
    query = get_flag_value(path, "storage_object").query
    return query[len(prefix) :].lstrip("/") if prefix and query.startswith(prefix) else query


def station_files(pattern):
    """Input function: ``pattern`` (with ``{station}``) for every planned station."""

    def files(wildcards):
        return expand(declared(pattern), station=planned_stations(wildcards))

    return files


STAGES = ["world", "plan", "render", "calibrate", "sparse", "dense", "integrate", "floorplan"]
PER_STATION = ["render", "calibrate", "compare_calibrate", "sparse", "dense", "compare_dense"]


def benchmark_files(wildcards):
    """Every job's benchmark file (the report's runtime table)."""
    stations = planned_stations(wildcards)
    files = [f"{BENCH}/{s}.tsv" for s in STAGES if s not in PER_STATION]
    files += [f"{BENCH}/{s}/{station}.tsv" for s in PER_STATION for station in stations]
    return files + [f"{BENCH}/evaluate_{s}.tsv" for s in STAGES]
