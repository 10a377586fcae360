# The run's effective config, its per-stage parts, the run's paths and the input functions
# of the per-station rules.
import hashlib
import json
import os
import re
import shutil
import sys
import types

from pipeline import config as colony_config
from pipeline import study as colony_study

import yaml
from snakemake.io import AnnotatedString, _IOFile, get_flag_value, is_flagged
from snakemake.io import strip_wildcard_constraints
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
# A study file (pipeline.study) gives one mission per variant; a mission file gives one.
_SOURCES = [str(f) for f in workflow.overwrite_configfiles] or ["configs/default.yaml"]
# --config's values (Snakemake merged them after the files' into config)
_OVERRIDES = workflow.config_settings.config
if _OVERRIDES:
    _SOURCES.append("--config")
    for _key, _value in _OVERRIDES.items():
        if isinstance(_value, dict | list):
            update_config(config, {_key: _typed(_value)})
try:
    if colony_study.is_study(config):  # --config may set the study's own keys
        STUDY = colony_study.load(dict(config), " + ".join(_SOURCES))
        MISSIONS = STUDY.runs
    else:
        STUDY = None
        _effective = colony_config.validate(dict(config), " + ".join(_SOURCES))
        MISSIONS = {_effective["run"]: _effective}
except colony_config.ConfigError as exc:
    sys.exit(f"colony: config error: {exc}")

# Every path holds the run: each mission of a study is a value of the {run} wildcard.
RESULTS = "results/{run}"
RENDERS = "renders/{run}"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"
STAGE_CONFIGS = f"{RESULTS}/config"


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
            folder = str(colony_config.layout(wildcards.run)[kind]) if path is None else str(path)
            for _ in range(int(levels) if path is not None else 0):
                folder = os.path.dirname(folder)
            parts.append(f"--{kind} {folder}")
        return " ".join(parts)

    return flags


def stage_config(stage):
    """The config file of ``stage``: only the sections it reads (pipeline.config.STAGE_SECTIONS)."""
    return f"{STAGE_CONFIGS}/{stage}.yaml"


def stage_config_text(run, stage):
    """The text of a run's stage config file (``effective``: the whole config)."""
    effective = MISSIONS[run]
    part = effective if stage == "effective" else colony_config.stage_config(effective, stage)
    return colony_config.dump(part)


def write_stage_config(stage, path, log):
    """Write a stage's config file (``<run>/config/<stage>.yaml``), its digest to the log.

    The run is read off the path, so that the rule's code, and so its existing jobs, stay
    as they were before runs were a wildcard.
    """
    text = stage_config_text(os.path.basename(os.path.dirname(os.path.dirname(path))), stage)
    with open(path, "w") as f:
        f.write(text)
    with open(log, "w") as f:
        f.write(f"{path}: sha1 {hashlib.sha1(text.encode()).hexdigest()}\n")


#: The missions that explore in rounds (plan.explore.rounds > 1; workflow/rules/explore.smk).
EXPLORING = [run for run, cfg in MISSIONS.items() if cfg["plan"]["explore"]["rounds"] > 1]


def station_ids(stations_file):
    """The station ids of a plan checkpoint's stations.json."""
    # the file's own open() retrieves it first under a storage plugin
    with stations_file.open() as f:
        return [s["id"] for s in json.load(f)["stations"]]


def planned_stations(wildcards):
    """Station ids, known once the plan checkpoint has run (the run's plan's source's)."""
    if wildcards.run in EXPLORING:
        return station_ids(checkpoints.explore_plan.get(run=wildcards.run).output.stations)
    return station_ids(checkpoints.plan.get(run=SOURCES[wildcards.run]["plan"]).output.stations)


def station_round(station):
    """The exploration round that planned a station: ``e<k>s<nn>`` in round k, else 0."""
    m = re.fullmatch(r"e(\d+)s\d+", station)
    return int(m.group(1)) if m else 0


def station_plan(pattern):
    """Input function: the plan's file ``pattern`` that holds the station.

    An exploring mission's station is in the plan of the round that planned it (its
    final plan is made from the renders that station leads to).
    """

    def files(wildcards):
        path = declared(pattern)
        if wildcards.run in EXPLORING:
            name = os.path.basename(str(path))
            return f"results/{wildcards.run}/rounds/{station_round(wildcards.station)}/plan/{name}"
        return expand(path, run=wildcards.run)

    files.pattern = pattern  # what the rule reads (share.smk's graph of the jobs)
    return files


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
        stations = planned_stations(wildcards)
        return expand(declared(pattern), run=wildcards.run, station=stations)

    files.pattern = pattern  # what the rule reads (share.smk's graph of the jobs)
    return files


STAGES = ["world", "plan", "render", "calibrate", "sparse", "dense", "integrate", "floorplan", "measure", "view", "explore"]
PER_STATION = ["render", "calibrate", "compare_calibrate", "sparse", "dense", "compare_dense"]


def benchmark_files(wildcards):
    """Every job's benchmark file (the report's runtime table)."""
    stations = planned_stations(wildcards)
    bench = BENCH.format(run=wildcards.run)
    files = [f"{bench}/{s}.tsv" for s in STAGES if s not in PER_STATION and s != "explore"]
    if wildcards.run in EXPLORING:  # every round's plan, and its map and floor plan but the last's
        last = explored_rounds(wildcards.run)
        files += [f"{bench}/rounds/{k}/plan.tsv" for k in range(last + 1)]
        files += [f"{bench}/rounds/{k}/{s}.tsv" for k in range(last) for s in ("integrate", "floorplan")]
    files += [f"{bench}/{s}.tsv" for s in ("viewpoints", "render_views")]
    files += [f"{bench}/{s}/{station}.tsv" for s in PER_STATION for station in stations]
    return files + [f"{bench}/evaluate_{s}.tsv" for s in STAGES]


# ---- a study's shared jobs (share.smk): the graph of the rules, the copies

#: Each run's own rules, never shared: they name the run (its stage configs, its metrics
#: with the run and the paths of its figures, its report) or read every job's benchmark.
#: An exploring mission's rounds and its plan are its own too: its later rounds depend on
#: its maps, so on every stage's config (share.smk keeps only its world shared).
def own_rule(name):
    return (
        name in ("stage_config", "report", "plan_round", "integrate_round", "floorplan_round", "explore_plan")
        or name.startswith("evaluate_")
    )


def plain_path(path):
    """A rule's file pattern as written (Snakemake adds the wildcards' constraints)."""
    return strip_wildcard_constraints(str(declared(path)))


def rule_outputs(rule):
    """A rule's outputs by name, as written, folders flagged as such."""
    return {
        name: directory(plain_path(o)) if is_flagged(o, "directory") else plain_path(o)
        for name, o in rule.output.items()
    }


def read_pattern(item):
    """The file pattern an input names: a string, or a station_files function's pattern."""
    func = item._file if isinstance(item, _IOFile) else item
    func = func.callable if isinstance(func, AnnotatedString) and func.callable else func
    return getattr(func, "pattern", None) if callable(func) else plain_path(item)


def rule_reads():
    """Per rule: the rules whose outputs its inputs are (the stage configs aside)."""
    made_by = {}
    for r in workflow.rules:  # a file an own rule makes too (explore_plan's) is the other's
        for o in r.output:
            if not own_rule(r.name) or plain_path(o) not in made_by:
                made_by[plain_path(o)] = r.name
    reads = {}
    for r in workflow.rules:
        if own_rule(r.name) or r.name == "all" or not r.output:
            continue
        ups = set()
        for item in r.input:
            pattern = read_pattern(item)
            if str(pattern).startswith(f"{STAGE_CONFIGS}/"):
                continue  # its stage config: in the job's key by its sections
            if pattern is None or str(pattern) not in made_by:
                raise WorkflowError(f"share.smk: {r.name} reads {item}, which no rule makes")
            ups.add(made_by[str(pattern)])
        reads[r.name] = sorted(ups)
    return reads


def copy_from(rule_name):
    """Input function: the source run's outputs of ``rule_name``."""
    patterns = rule_outputs(workflow.get_rule(rule_name))

    def inputs(wildcards):
        values = {**dict(wildcards.items()), "run": SOURCES[wildcards.run][rule_name]}
        return {name: str(p).format(**values) for name, p in patterns.items()}

    return inputs


def copy_outputs(input, output, log, source, note="shared: copied from run"):
    """Copy a shared job's outputs (files or folders) from the run that made them."""
    for name, dst in output.items():
        src = input[name]
        if os.path.isdir(src):
            shutil.rmtree(dst, ignore_errors=True)
            shutil.copytree(src, dst)
        else:
            shutil.copyfile(src, dst)
    with open(log, "w") as f:
        f.write(f"{note} {source}\n")


# ---- an exploring mission's rounds (explore.smk)

ROUND = f"{RESULTS}/rounds/{{round}}"


def explored_rounds(run):
    """The round that ended the exploration (planning each one up to it)."""
    k = 0
    while True:
        with checkpoints.plan_round.get(run=run, round=k).output.plan.open() as f:
            if json.load(f)["explore"]["done"]:
                return k
        k += 1


def previous_round(wildcards):
    """Round k-1's plan, map and floor plan, for round k > 0."""
    k = int(wildcards.round)
    if k == 0:
        return {}
    prev = f"results/{wildcards.run}/rounds/{k - 1}"
    return {
        "previous_plan": f"{prev}/plan/plan.json",
        "previous_stations": f"{prev}/plan/stations.json",
        "previous_stations_gt": f"{prev}/plan/stations_gt.json",
        "previous_state": f"{prev}/plan/mission.npz",
        "previous_map": f"{prev}/map/integrate.json",
        "previous_cloud": f"{prev}/map/global.ply",
        "previous_floorplan": f"{prev}/floorplan/traversable.npz",
    }


def round_station_files(pattern):
    """Input function: ``pattern`` (with ``{station}``) for every station of the round's plan."""

    def files(wildcards):
        stations = station_ids(
            checkpoints.plan_round.get(run=wildcards.run, round=wildcards.round).output.stations
        )
        return expand(declared(pattern), run=wildcards.run, station=stations)

    files.pattern = pattern
    return files


def last_round_plan(wildcards):
    """The plan of the round that ended the exploration."""
    out = checkpoints.plan_round.get(run=wildcards.run, round=explored_rounds(wildcards.run)).output
    return {"stations": out.stations, "stations_gt": out.stations_gt, "plan": out.plan}


def explore_round_maps(wildcards):
    """The maps and floor plans of an exploring mission's rounds before its last mapped one."""
    if wildcards.run not in EXPLORING:
        return []
    with checkpoints.explore_plan.get(run=wildcards.run).output.plan.open() as f:
        rounds = json.load(f)["explore"]["rounds"]
    mapped = [r["round"] for r in rounds if r["stations"] or r["round"] == 0][:-1]
    names = ("map/integrate.json", "map/global.ply", "floorplan/floorplan.json")
    return [f"results/{wildcards.run}/rounds/{k}/{name}" for k in mapped for name in names]
