"""Studies: variants of missions in one Snakemake DAG, sharing every job whose inputs agree.

A study file (``configs/studies/<name>.yaml``) names missions and what to vary::

    study: dense_window                # results/<study>/, reports/<study>/
    missions: [configs/worlds]         # mission configs, or folders of them
    world_seeds: [2026, 31]            # optional: each mission in each of these buildings
    grid:                              # every combination of these values ...
      dense.block_size: [3, 5, 7]
    variants:                          # ... or a list of settings, each optionally named
      - {name: alone, failures.robots: []}

``snakemake --configfile <study file>`` (``make study STUDY=<name>``, ``colony study
--config <study file>``) runs every variant of every building in one DAG. A variant is
the mission with ``run: <study>[-<mission run>][-w<seed>][-<setting>]`` (the mission's
run where the study has several) and the setting's keys set.

The workflow gives each job a key (`sources`): the config sections its stage reads and
the keys of the jobs it reads from. A variant whose job has the key of an earlier
variant's copies that job's outputs instead of running it (workflow/rules/share.smk), so
the settings of a later stage share the earlier stages' jobs.

`write_report` then reads each variant's metrics: every key score (`study_columns`)
against every varied key, with its spread over the buildings and the other settings, the
best setting per score, a link to each variant's report, and what the sharing saved (the
jobs' seconds against those of every variant run on its own, from the jobs' benchmarks).

The evaluations are each variant's own: their metrics name the run and the paths of its
figures, which its report reads.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import logging
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from html import escape
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from pipeline import config as config_mod
from pipeline.config import REPO_ROOT, SAFE_LOADER, ConfigError
from pipeline.evaluate.summary import read_benchmarks
from pipeline.io import InputError, read_json, staged_outputs, write_json

log = logging.getLogger(__name__)

_NAME = "^[A-Za-z0-9_.-]+$"
SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "required": ["study", "missions"],
    "properties": {
        "study": {"type": "string", "pattern": _NAME},
        "missions": {"type": "array", "items": {"type": "string"}, "minItems": 1},
        "world_seeds": {
            "type": "array",
            "items": {"type": "integer"},
            "minItems": 1,
            "uniqueItems": True,
        },
        "grid": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": {"type": "array", "minItems": 1},
        },
        "variants": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "properties": {"name": {"type": "string", "pattern": _NAME}},
            },
        },
    },
}


@dataclass(frozen=True)
class Variant:
    """One mission of the study: a building and a setting."""

    run: str  #: its run name (results/<run>/, reports/<run>/)
    mission: str  #: the mission config it varies
    building: str  #: the mission's run name, with the world seed where the study sets one
    setting: str  #: the setting's name (its index where it has none); "" without settings
    settings: dict  #: the keys it sets, dotted ("dense.block_size": 5)
    effective: dict = field(repr=False)  #: its whole config, validated and defaults filled


@dataclass(frozen=True)
class Study:
    """A study file, expanded to its variants."""

    name: str
    path: str
    params: tuple[str, ...]  #: the varied keys, in the file's order
    variants: tuple[Variant, ...]

    @property
    def runs(self) -> dict[str, dict]:
        """Run name -> effective config, in study order."""
        return {v.run: v.effective for v in self.variants}


def is_study(data: object) -> bool:
    """Whether a parsed config file is a study (it names one) rather than a mission."""
    return isinstance(data, dict) and "study" in data


#: keys a study may not set: the variants' run names are its own, and each stage config's
#: sections are the workflow's
UNSETTABLE = ("run", "sections")


def _check_key(key: str, source: str) -> None:
    """A dotted key must name a config key of the schema that a study may set."""
    if key in UNSETTABLE:
        raise ConfigError(f"{source}: {key}: a study does not set it (it names the variants)")
    node = config_mod.load_schema()
    for part in key.split("."):
        props = node.get("properties", {})
        if part not in props:
            raise ConfigError(f"{source}: {key}: no such config key ({part!r} unknown)")
        node = props[part]


def _get(data: dict, key: str):
    for part in key.split("."):
        data = data.get(part) if isinstance(data, dict) else None
    return data


def _param_values(effective: dict, params) -> dict:
    """Each key's value in a config: its own, else the typed config's.

    A key the schema leaves without a default has one there (render.denoiser: none).
    """
    typed = config_mod.from_dict(effective)
    out = {}
    for key in params:
        value = _get(effective, key)
        if value is None:
            value = typed
            for part in key.split("."):
                value = getattr(value, part, None)
        out[key] = list(value) if isinstance(value, tuple) else value
    return out


def _set(data: dict, key: str, value) -> None:
    *parents, last = key.split(".")
    for part in parents:
        data = data.setdefault(part, {})
    data[last] = copy.deepcopy(value)


def _missions(entries: list[str], source: str) -> list[Path]:
    paths = []
    for entry in entries:
        p = Path(entry)
        if p.is_dir():
            found = sorted(p.glob("*.yaml"))
            if not found:
                raise ConfigError(f"{source}: missions: {entry}: no mission configs (*.yaml)")
            paths += found
        elif p.is_file():
            paths.append(p)
        else:
            raise ConfigError(f"{source}: missions: {entry}: no such file or folder")
    return paths


def _settings(data: dict, source: str) -> list[tuple[str, dict]]:
    """(name, dotted settings) of every setting: the grid's combinations, or the list."""
    if "grid" in data:
        keys = list(data["grid"])
        combos = itertools.product(*(data["grid"][k] for k in keys))
        out = [(f"{i:02d}", dict(zip(keys, c, strict=True))) for i, c in enumerate(combos)]
    elif "variants" in data:
        out = []
        for i, v in enumerate(data["variants"]):
            settings = {k: val for k, val in v.items() if k != "name"}
            out.append((str(v.get("name", f"{i:02d}")), settings))
    else:
        return [("", {})]
    for _, settings in out:
        for key in settings:
            _check_key(key, source)
    names = [n for n, _ in out]
    if len(set(names)) != len(names):
        raise ConfigError(f"{source}: variants: two settings named alike ({names})")
    return out


def load(data: object, source: str) -> Study:
    """Expand a parsed study file to its variants, each a valid mission config.

    Raises:
        ConfigError: naming what is wrong (the study's own keys, a mission, a key set, a
            variant's config that the schema refuses, two variants of one run name).
    """
    if isinstance(data, dict) and "grid" in data and "variants" in data:
        raise ConfigError(f"{source}: give grid or variants, not both")
    try:
        jsonschema.validate(data, SCHEMA)
    except jsonschema.ValidationError as exc:
        where = ".".join(str(p) for p in exc.absolute_path) or "study file"
        raise ConfigError(f"{source}: {where}: {exc.message}") from None
    name = data["study"]
    settings = _settings(data, source)
    seeds = data.get("world_seeds", [None])
    if "world_seeds" in data and any("world.seed" in values for _, values in settings):
        raise ConfigError(f"{source}: world.seed: set by world_seeds; vary it there")
    variants, seen = [], {}
    paths = _missions(data["missions"], source)
    for path in paths:
        try:
            base = yaml.load(path.read_text(), Loader=SAFE_LOADER)
        except yaml.YAMLError as exc:
            raise ConfigError(f"{source}: missions: {path}: not YAML: {exc}") from None
        mission = config_mod.validate(base, str(path))["run"]
        for seed, (setting, values) in itertools.product(seeds, settings):
            building = mission if seed is None else f"{mission}-w{seed}"
            parts = [
                name,
                mission if len(paths) > 1 or (seed is None and not setting) else "",
                "" if seed is None else f"w{seed}",
                setting,
            ]
            run = "-".join(p for p in parts if p)
            if run in seen:
                raise ConfigError(f"{source}: run {run!r} twice ({seen[run]} and {path})")
            seen[run] = path
            mission_data = copy.deepcopy(base)
            mission_data["run"] = run
            if seed is not None:
                _set(mission_data, "world.seed", seed)
            for key, value in values.items():
                _set(mission_data, key, value)
            effective = config_mod.validate(mission_data, f"{source}: variant {run}")
            variants.append(Variant(run, str(path), building, setting, values, effective))
    if name in seen:
        raise ConfigError(f"{source}: study {name!r} is also a variant's run name")
    params = tuple(dict.fromkeys(k for _, s in settings for k in s))
    return Study(name, source, params, tuple(variants))


def load_file(path: str | Path) -> Study:
    """`load` a study file.

    Raises:
        ConfigError: unreadable, not a study, or refused by `load`.
    """
    try:
        data = yaml.load(Path(path).read_text(), Loader=SAFE_LOADER)
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read the study file: {exc}") from None
    if not is_study(data):
        raise ConfigError(f"{path}: not a study file (it has no 'study' key)")
    return load(data, str(path))


# ---------------------------------------------------------------- running


def find_snakefile(what: str) -> Path:
    """The workflow's Snakefile: the working directory's, else the one beside the package.

    Raises:
        ConfigError: none (not in a checkout of the repository).
    """
    snakefile = next((p for p in (Path("Snakefile"), REPO_ROOT / "Snakefile") if p.is_file()), None)
    if snakefile is None:
        raise ConfigError(
            f"{what} runs the workflow: no Snakefile in the working directory or beside "
            "the installed package (run it in a checkout of the repository, or pass --workdir)"
        )
    return snakefile


def run_workflow(config: Path, cores: int, what: str, capture: bool = True) -> None:
    """Run the whole workflow on one config (a mission or a study) with Snakemake.

    The repository's profile; ``capture=False``: Snakemake's progress on this stderr.

    Raises:
        ConfigError: no Snakefile to run (`find_snakefile`).
        RuntimeError: the workflow failed (its last lines of stderr in the message).
    """
    snakefile = find_snakefile(what)
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(snakefile.resolve()),
        "--workflow-profile",
        str(snakefile.resolve().parent / "workflow" / "profiles" / "default"),
        "--cores",
        str(cores),
        "--configfile",
        str(config),
    ]
    # the workflow's rules call `colony`: the one beside this interpreter
    env = {
        **os.environ,
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
    }
    proc = subprocess.run(cmd, capture_output=capture, text=True, env=env)
    if proc.returncode != 0:
        tail = f":\n{proc.stderr[-3000:]}" if capture else " (its log above)"
        raise RuntimeError(f"{what}: the workflow failed{tail}")


# ---------------------------------------------------------------- shared jobs


#: rules that read another stage's config (``stage_config(...)`` in their rule), by name
RULE_STAGE = {"viewpoints": "view", "render_views": "render"}


def stage_key(effective: dict, stage: str) -> str:
    """What a stage's job depends on in the config: its sections, not the run's name.

    ``stage`` is a rule's name: a stage of `pipeline.config.STAGE_SECTIONS`, or a rule of
    `RULE_STAGE` that reads that stage's config.
    """
    part = config_mod.stage_config(effective, RULE_STAGE.get(stage, stage))
    part.pop("run")
    return config_mod.dump(part)


def sources(runs: dict[str, dict], reads: dict[str, list[str]]) -> dict[str, dict[str, str]]:
    """Per run and rule of ``reads``, the run whose job of that rule this run's stands for.

    A job's key is its stage's config sections (`stage_key`) and the keys of the jobs of
    ``reads[rule]``, the rules whose outputs it reads; a job stands for the first run's
    (in study order) with its key.
    """
    keys: dict[tuple[str, str], str] = {}

    def key(run: str, rule: str) -> str:
        if (run, rule) not in keys:
            parts = [stage_key(runs[run], rule), *(key(run, up) for up in sorted(reads[rule]))]
            keys[run, rule] = hashlib.sha1("\n".join(parts).encode()).hexdigest()
        return keys[run, rule]

    out: dict[str, dict[str, str]] = {run: {} for run in runs}
    for rule in reads:
        first: dict[str, str] = {}
        for run in runs:
            out[run][rule] = first.setdefault(key(run, rule), run)
    return out


# ---------------------------------------------------------------- the study's report


def variants_record(study: Study, by_run: dict[str, dict[str, str]]) -> dict:
    """The study as the workflow runs it (``results/<study>/variants.json``)."""
    return {
        "schema": 1,
        "study": study.name,
        "file": study.path,
        "params": list(study.params),
        "variants": [
            {
                "run": v.run,
                "mission": v.mission,
                "building": v.building,
                "setting": v.setting,
                "settings": v.settings,
                # each varied key's value in this variant, set or the mission's own
                "param_values": _param_values(v.effective, study.params),
                "shared_from": {r: s for r, s in by_run[v.run].items() if s != v.run},
            }
            for v in study.variants
        ],
    }


def job_seconds(results: Path, record: dict) -> dict:
    """What the study's jobs took, and what they would have taken unshared.

    ``run_s``: the seconds of every job that ran (a shared job: its copy); ``unshared_s``:
    the same jobs, a shared one counted at the seconds of the job it copied, which is what
    running every variant on its own would have cost. Per rule: jobs run and copied.
    """
    seconds = {  # run -> job (rule[/station]) -> seconds
        v["run"]: {
            b["job"]: b["seconds"] for b in read_benchmarks(results / v["run"] / "benchmarks")
        }
        for v in record["variants"]
    }
    run_s = unshared_s = 0.0
    per_rule: dict[str, dict[str, int]] = {}
    for v in record["variants"]:
        for job, s in seconds[v["run"]].items():
            rule = job.split("/")[0]
            source = v["shared_from"].get(rule)
            count = per_rule.setdefault(rule, {"run": 0, "copied": 0})
            run_s += s
            if source is None:
                unshared_s += s
                count["run"] += 1
            else:
                unshared_s += seconds[source][job]
                count["copied"] += 1
    return {
        "job_seconds_run": run_s,
        "job_seconds_unshared": unshared_s,
        "saved_share": None if unshared_s == 0 else 1 - run_s / unshared_s,
        "jobs": per_rule,
    }


def _value_label(value) -> str:
    return json.dumps(value)


def study_columns():
    """The key scores a study compares: the evaluation table's, less the mission runtime.

    A variant's jobs run among every other variant's, and its shared ones are copies.
    """
    from pipeline.worlds import COLUMNS

    return tuple(c for c in COLUMNS if c.key != "runtime_min")


def by_parameter(rows: list[dict], params: list[str]) -> dict:
    """Per varied key and value: each score's median, least and most over the variants.

    A variant counts for a key where its setting sets the key (a grid: every variant), or
    sets nothing (the missions as they are, at their own value: the baseline of settings
    that each change one key). ``{key: {value: {"settings": [names], "scores": {score:
    {median, min, max, n, no_value} or None}}}}``, the value written as JSON.
    """
    out = {}
    for param in params:
        groups: dict[str, list[dict]] = {}
        for r in rows:
            if param in r["settings"] or not r["settings"]:
                groups.setdefault(_value_label(r["param_values"][param]), []).append(r)
        if all(isinstance(json.loads(lb), int | float) for lb in groups):  # in order of value
            groups = dict(sorted(groups.items(), key=lambda kv: json.loads(kv[0])))
        table = {}
        for label, members in groups.items():
            cells = {}
            for c in study_columns():
                vals = [m["values"][c.key] for m in members if m["values"][c.key] is not None]
                cells[c.key] = (
                    None
                    if not vals
                    else {
                        "median": float(np.median(vals)),
                        "min": min(vals),
                        "max": max(vals),
                        "n": len(vals),
                        "no_value": len(members) - len(vals),
                    }
                )
            names = list(dict.fromkeys(m["setting"] for m in members))
            table[label] = {"settings": names, "scores": cells}
        out[param] = table
    return out


def best_settings(rows: list[dict]) -> dict:
    """Per score: the setting with the best median over its buildings (None: no values).

    ``tied``: the other settings with that same median, in study order.
    """
    settings = {}
    for r in rows:
        settings.setdefault(r["setting"], []).append(r)
    out = {}
    for c in study_columns():
        medians = []
        for name, members in settings.items():
            vals = [m["values"][c.key] for m in members]
            if vals and None not in vals:  # a building without a value: not comparable
                medians.append((float(np.median(vals)), name))
        if not medians:
            out[c.key] = None
            continue
        value = (max if c.higher_is_better else min)(v for v, _ in medians)
        names = [n for v, n in medians if v == value]
        out[c.key] = {
            "setting": names[0],
            "median": value,
            "settings": settings[names[0]][0]["settings"],
            "tied": names[1:],
        }
    return out


def _figure_name(param: str) -> str:
    """The file of the figure of a varied key."""
    return f"param_{re.sub(r'[^A-Za-z0-9_.-]', '_', param)}.png"


def draw_parameters(table: dict, path: Path) -> None:
    """Each key score against one varied key: median over the variants, bars least to most."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = study_columns()
    labels = list(table)
    # a long value (a list of failed robots) is shown by the settings that have it
    ticks = [lb if len(lb) <= 14 else "+".join(table[lb]["settings"]) for lb in labels]
    rows = -(-len(cols) // 4)
    fig, axes = plt.subplots(rows, 4, figsize=(10.5, 2.4 * rows))
    for ax, c in zip(axes.flat, cols, strict=False):
        x, med, lo, hi = [], [], [], []
        for i, label in enumerate(labels):
            cell = table[label]["scores"][c.key]
            if cell is not None:
                x.append(i)
                med.append(cell["median"])
                lo.append(cell["median"] - cell["min"])
                hi.append(cell["max"] - cell["median"])
        ax.errorbar(x, med, yerr=[lo, hi], fmt="o-", capsize=3, ms=4)
        if c.target is not None:
            ax.axhline(c.target, color="tab:red", lw=0.8, ls="--")
        ax.set_title(c.label, fontsize=7)
        ax.set_xticks(range(len(labels)), ticks, fontsize=6, rotation=30)
        ax.tick_params(axis="y", labelsize=6)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(cols) :]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def exploration(results: Path, rows: list[dict]) -> dict[str, list[dict]]:
    """Per building, each variant's rounds (``metrics/explore.json``) and final scores.

    ``over_oracle``: its wall completeness and distance over those of the building's one
    variant planned on the GT in one round (None where the building has not one).
    """
    out: dict[str, list[dict]] = {}
    for r in rows:
        path = results / r["run"] / "metrics" / "explore.json"
        if r["status"] != "ok" or not path.is_file():
            continue
        e = read_json(path)
        if e.get("status") != "ok":
            continue
        out.setdefault(r["building"], []).append(
            {
                "run": r["run"],
                "setting": r["setting"],
                "knowledge": e["knowledge"],
                "rounds": e["rounds"],
                "stop": e.get("stop"),
                **{k: e[k] for k in ("wall_completeness_10cm", "wall_f1_10cm", "driven_m")},
            }
        )
    for variants in out.values():
        oracle = [v for v in variants if v["knowledge"] == "oracle" and len(v["rounds"]) == 1]
        ref = oracle[0] if len(oracle) == 1 else None
        for v in variants:
            v["over_oracle"] = (
                None
                if ref is None
                else {
                    k: (v[k] / ref[k] if v[k] is not None and ref[k] else None)
                    for k in ("wall_completeness_10cm", "driven_m")
                }
            )
    return out


def draw_exploration(curves: dict[str, list[dict]], path: Path) -> None:
    """Per building, each variant's wall completeness against the distance, round by round."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(curves), figsize=(5 * len(curves), 3.4), squeeze=False)
    for ax, (building, variants) in zip(axes[0], curves.items(), strict=True):
        for v in variants:
            d = [r["driven_m"] for r in v["rounds"]]
            c = [r["wall_completeness_10cm"] for r in v["rounds"]]
            ax.plot(d, c, "-o", ms=4, label=f"{v['setting']} ({v['knowledge']})")
        ax.set_title(building, fontsize=9)
        ax.set_xlabel("distance driven by the team (m)")
        ax.set_ylabel("the building's walls in the map")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def exploration_html(curves: dict[str, list[dict]]) -> str:
    """The page's section on the exploration: the figure and the final scores."""
    if not curves:
        return ""

    def ratio(v, key):
        r = (v["over_oracle"] or {}).get(key)
        return "–" if r is None else f"{r:.2f}"

    body = "".join(
        f"<tr><th>{escape(b)}</th><td style='text-align:left'>{escape(v['setting'])}</td>"
        f"<td style='text-align:left'>{escape(v['knowledge'])}</td><td>{len(v['rounds'])}</td>"
        f"<td>{v['wall_completeness_10cm']:.3f}</td><td>{ratio(v, 'wall_completeness_10cm')}</td>"
        f"<td>{'–' if v['wall_f1_10cm'] is None else format(v['wall_f1_10cm'], '.3f')}</td>"
        f"<td>{v['driven_m']:.1f}</td><td>{ratio(v, 'driven_m')}</td>"
        f"<td style='text-align:left'>{escape(v['stop'] or '')}</td></tr>"
        for b, variants in curves.items()
        for v in variants
    )
    return (
        "<h2>The building in the map, against the distance driven</h2>"
        "<p>Each variant's rounds (<code>metrics/explore.json</code>): the share of the "
        "building's GT walls within 10 cm of a map point, over the whole building; "
        '"/ oracle": over the building\'s variant planned on the GT in one round.</p>'
        '<p><img src="exploration.png" alt="wall completeness against distance"></p>'
        "<table><tr><th>building</th><th>variant</th><th>knowledge</th><th>rounds</th>"
        "<th>walls in the map</th><th>/ oracle</th><th>wall F1</th><th>driven (m)</th>"
        f"<th>/ oracle</th><th>ended by</th></tr>{body}</table>"
    )


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>colony study — {name}</title>
<style>body {{ font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; }}
table {{ border-collapse: collapse; margin-bottom: 1em; }}
td, th {{ border: 1px solid #ddd; padding: 3px 6px; }} td {{ text-align: right; }}
td.miss {{ background: #fdd; }} code {{ font-size: 90%; }}</style></head><body>
<h1>Study — {name}</h1>
<p>{n_variants} variants: {n_buildings} buildings × {n_settings} settings of
<code>{file}</code>, run as one workflow. Every number comes from the variants' own
metrics files ({metrics}). A red cell misses its evaluation target.</p>
<h2>Cost</h2>
<p>{cost}</p>
{jobs}
{params}
{exploration}
<h2>Best setting per score</h2>
<p>The setting with the best median over its buildings; a setting with a building
without a value is left out of that score.</p>
{best}
<h2>Every variant</h2>
{variants}
</body></html>
"""


def _fmt(c, v) -> str:
    return "–" if v is None else format(v, c.fmt)


def _td(c, v) -> str:
    cls = ' class="miss"' if c.met(v) is False else ""
    return f"<td{cls}>{_fmt(c, v)}</td>"


def html(record: dict, rows: list[dict], params: dict, best: dict, cost: dict, curves=None) -> str:
    """The study's page (``curves``: `exploration`'s)."""
    heads = "".join(f"<th>{escape(c.label)}</th>" for c in study_columns())
    sections = []
    for param, table in params.items():
        body = []
        for label, group in table.items():
            cells = group["scores"]
            tds = []
            for c in study_columns():
                cell = cells[c.key]
                if cell is None:
                    tds.append("<td>–</td>")
                    continue
                spread = (
                    f" [{_fmt(c, cell['min'])}–{_fmt(c, cell['max'])}]" if cell["n"] > 1 else ""
                )
                missing = f", {cell['no_value']} without" if cell["no_value"] else ""
                cls = ' class="miss"' if c.met(cell["median"]) is False else ""
                tds.append(f"<td{cls}>{_fmt(c, cell['median'])}{spread}{missing}</td>")
            names = escape(", ".join(group["settings"]))
            body.append(
                f"<tr><th>{escape(label)}<br><small>{names}</small></th>{''.join(tds)}</tr>"
            )
        figure = _figure_name(param)
        sections.append(
            f"<h2><code>{escape(param)}</code></h2><p>Median over the variants with each "
            "value (every building, every other setting), [least–most].</p>"
            f"<table><tr><th>value</th>{heads}</tr>{''.join(body)}</table>"
            f'<p><img src="{figure}" alt="the scores against {escape(param)}"></p>'
        )
    best_rows = "".join(
        f"<tr><th>{escape(c.label)}</th>"
        + (
            "<td>–</td><td></td>"
            if best[c.key] is None
            else f"<td>{escape(best[c.key]['setting'])}"
            + (f" (tied: {escape(', '.join(best[c.key]['tied']))})" if best[c.key]["tied"] else "")
            + "</td><td style='text-align:left'>"
            f"<code>{escape(_value_label(best[c.key]['settings']))}</code> → "
            f"{_fmt(c, best[c.key]['median'])}</td>"
        )
        + "</tr>"
        for c in study_columns()
    )
    variant_rows = "".join(
        f'<tr><th><a href="../{r["run"]}/index.html">{escape(r["run"])}</a></th>'
        f"<td>{escape(r['building'])}</td><td style='text-align:left'>"
        f"<code>{escape(_value_label(r['settings']))}</code></td>"
        + (
            "".join(_td(c, r["values"][c.key]) for c in study_columns())
            if r["status"] == "ok"
            else f"<td colspan='{len(study_columns())}'>{escape(r['reason'])}</td>"
        )
        + "</tr>"
        for r in rows
    )
    jobs = "".join(
        f"<tr><th>{escape(rule)}</th><td>{n['run']}</td><td>{n['copied']}</td></tr>"
        for rule, n in sorted(cost["jobs"].items())
    )
    saved = cost["saved_share"]
    return PAGE.format(
        name=escape(record["study"]),
        n_variants=len(rows),
        n_buildings=len({r["building"] for r in rows}),
        n_settings=len({r["setting"] for r in rows}),
        file=escape(record["file"]),
        metrics=f"results/&lt;run&gt;/metrics/, this page's numbers in results/{record['study']}"
        "/metrics/study.json",
        cost=(
            f"The jobs took {cost['job_seconds_run'] / 60:.1f} min (the sum of their "
            f"wall-clock seconds); every variant run on its own would have taken "
            f"{cost['job_seconds_unshared'] / 60:.1f} min"
            + ("" if saved is None else f": the shared jobs saved {saved:.0%}")
            + ". A shared job's outputs are copied from the variant that ran it."
        ),
        jobs=f"<table><tr><th>rule</th><th>jobs run</th><th>jobs copied</th></tr>{jobs}</table>",
        params="".join(sections),
        exploration=exploration_html(curves or {}),
        best=f"<table><tr><th>score</th><th>setting</th><th>its keys → median</th></tr>"
        f"{best_rows}</table>",
        variants=f"<table><tr><th>variant</th><th>building</th><th>settings</th>{heads}</tr>"
        f"{variant_rows}</table>",
    )


def write_report(record_path: Path) -> Path:
    """The study's metrics and page, from ``results/<study>/variants.json`` and the variants.

    Raises:
        InputError: the record, or a variant's metrics, missing.
    """
    from pipeline.worlds import mission_row

    record = read_json(record_path)
    results = record_path.parent.parent
    rows = []
    for v in record["variants"]:
        row = mission_row(results / v["run"])
        keys = ("building", "setting", "settings", "param_values")
        rows.append({**row, **{k: v[k] for k in keys}})
    params = by_parameter(rows, record["params"])
    best = best_settings(rows)
    cost = job_seconds(results, record)
    curves = exploration(results, rows)
    name = record["study"]
    write_json(
        results / name / "metrics" / "study.json",
        {
            "schema": 1,
            "study": name,
            "variants": rows,
            "by_parameter": params,
            "best": best,
            "cost": cost,
            "exploration": curves,
        },
    )
    report_dir = results.parent / "reports" / name
    with staged_outputs(report_dir, replace_dir=True) as tmp:
        for param, table in params.items():
            draw_parameters(table, tmp / _figure_name(param))
        if curves:
            draw_exploration(curves, tmp / "exploration.png")
        (tmp / "index.html").write_text(html(record, rows, params, best, cost, curves))
    log.info("study %s: %s", name, report_dir / "index.html")
    return report_dir / "index.html"


__all__ = [
    "InputError",
    "Study",
    "Variant",
    "is_study",
    "job_seconds",
    "load",
    "load_file",
    "sources",
    "variants_record",
    "find_snakefile",
    "run_workflow",
    "write_report",
]
