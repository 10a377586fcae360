"""Evaluation missions: run every mission of a folder, and one table of their key scores.

``colony worlds --configs configs/worlds --cores N`` (``make bench-worlds``) runs the
workflow on each config of the folder, one after another, then
reads each run's metrics and writes ``results/worlds/table.json``, ``table.md`` and
``reports/worlds/index.html``: per mission the key score of every stage, then the
median and the worst over the missions, each against its evaluation target (the
worst is the one furthest on the wrong side), and under the table why each missed
target is missed (`pipeline.evaluate.summary.diagnoses`). A mission whose workflow
fails is counted, with the failing rules, and the others still run; the command then
exits non-zero. ``--table-only`` tabulates finished runs without running anything.

No default was tuned on the missions of ``configs/worlds/``; the tuning missions are
``configs/default.yaml`` (world seed 2026) and ``configs/tune.yaml`` (7101).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
from html import escape
from pathlib import Path

import numpy as np

from pipeline.config import ConfigError, load
from pipeline.evaluate.summary import diagnoses, rooms_found
from pipeline.io import InputError, read_json, staged_outputs, write_json

log = logging.getLogger(__name__)

#: the table's folders: results/worlds/, reports/worlds/
TABLE_RUN = "worlds"


@dataclass(frozen=True)
class Column:
    """One key score: how to read it from a run's metrics, and its target."""

    key: str
    label: str
    read: Callable[[dict], float | None]
    target: float | None
    higher_is_better: bool
    fmt: str = ".3f"

    def met(self, value: float | None) -> bool | None:
        """Whether ``value`` meets the target (None: no value or no target)."""
        if value is None or self.target is None:
            return None
        return value >= self.target if self.higher_is_better else value <= self.target


def _share(num, den):
    return None if not den else num / den


COLUMNS = (
    Column(
        "tasks_done",
        "tasks done (share)",
        lambda m: _share(m["plan"]["num_tasks_done"], m["plan"]["num_tasks_appeared"]),
        None,
        True,
        ".2f",
    ),
    Column("driven_m", "driven (m)", lambda m: m["plan"].get("team_cost_m"), None, False, ".1f"),
    Column("makespan_s", "makespan (s)", lambda m: m["plan"].get("makespan_s"), None, False, ".0f"),
    Column(
        "calibrated",
        "stations calibrated (share)",
        lambda m: _share(m["calibrate"].get("num_ok"), m["calibrate"].get("num_stations")),
        0.9,
        True,
        ".2f",
    ),
    Column(
        "rotation_deg",
        "median rotation error (deg)",
        lambda m: m["calibrate"].get("rotation_error_deg_median"),
        0.05,
        False,
    ),
    Column(
        "direction_deg",
        "median direction error (deg)",
        lambda m: m["calibrate"].get("direction_error_deg_median"),
        0.5,
        False,
    ),
    Column(
        "scale_pct",
        "median scale error (%)",
        lambda m: m["calibrate"].get("scale_error_pct_median"),
        1.0,
        False,
        ".2f",
    ),
    Column(
        "floor_up_deg",
        "median floor-normal error (deg)",
        lambda m: m["calibrate"].get("floor_up_error_deg_median"),
        None,
        False,
    ),
    Column(
        "dense",
        "dense completeness, stereo surfaces of the pairs with depth",
        lambda m: m["dense"].get("completeness"),
        0.8,
        True,
    ),
    Column(
        "dense_all",
        "dense completeness, every pair (those without depth count missing)",
        lambda m: m["dense"].get("completeness_all_pairs"),
        None,
        True,
    ),
    Column(
        "dense_rms",
        "dense RMS / theory, median of the judged 1-m bins (trimmed)",
        lambda m: m["dense"].get("rms_over_theory_trimmed_median"),
        1.2,
        False,
    ),
    Column("ate_ratio", "ATE / odometry's", lambda m: m["integrate"].get("ate_ratio"), 0.25, False),
    Column(
        "map_completeness",
        "map completeness at 10 cm",
        lambda m: next(
            (
                r["completeness"]
                for r in m["integrate"].get("map", {}).get("tolerances", [])
                if r["tolerance_m"] == 0.1
            ),
            None,
        ),
        None,
        True,
    ),
    Column("map_f1", "map F1 at 10 cm", lambda m: m["integrate"].get("map_f1_10cm"), 0.85, True),
    Column("wall_f1", "wall F1 at 10 cm", lambda m: m["floorplan"].get("wall_f1_10cm"), 0.85, True),
    Column(
        "wall_completeness",
        "the building's walls in the map at 10 cm (share)",
        lambda m: m.get("explore", {}).get("wall_completeness_10cm"),
        None,
        True,
    ),
    Column(
        "rooms_found",
        "rooms found (share)",
        lambda m: rooms_found(m["floorplan"]),
        1.0,
        True,
        ".2f",
    ),
    Column("room_iou", "mean room IoU", lambda m: m["floorplan"].get("room_mean_iou"), 0.85, True),
    Column(
        "runtime_min",
        "mission runtime (min)",
        lambda m: (
            None if m["summary"]["wall_clock_s"] is None else m["summary"]["wall_clock_s"] / 60
        ),
        None,
        False,
        ".1f",
    ),
)

STAGES = ("plan", "calibrate", "dense", "integrate", "floorplan", "summary")


def mission_row(results_dir: Path) -> dict:
    """A finished run's key scores (``results/<run>/``), and why each is where it is."""
    metrics = {}
    for stage in STAGES:
        path = results_dir / "metrics" / f"{stage}.json"
        if not path.is_file():
            raise InputError(f"{path}: not found (the mission has not finished)")
        metrics[stage] = read_json(path)
    explore = results_dir / "metrics" / "explore.json"  # absent from runs before it existed
    if explore.is_file():
        metrics["explore"] = read_json(explore)
    values = {}
    for c in COLUMNS:
        v = c.read(metrics)
        values[c.key] = None if v is None or not math.isfinite(v) else float(v)
    why = diagnoses(metrics, metrics["summary"].get("benchmarks", []))
    return {"run": results_dir.name, "status": "ok", "values": values, "why": why}


def failed_row(run: str, reason: str) -> dict:
    """A mission whose workflow failed: no values, the reason."""
    return {
        "run": run,
        "status": "failed",
        "reason": reason,
        "values": {c.key: None for c in COLUMNS},
        "why": {},
    }


def failing_rules(stderr: str) -> str:
    """The ``Error in rule`` lines of a Snakemake log, else its last line."""
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    errors = sorted({ln.rstrip(":") for ln in lines if ln.startswith("Error in rule")})
    return "; ".join(errors) if errors else (lines[-1] if lines else "no output")


def aggregate(rows: list[dict]) -> dict:
    """Per column: the median and the worst over the missions with a value, and the misses.

    ``missed``: the missions whose value misses the target; ``no_value``: those without
    one (a failed mission, a stage that did not run its job), which miss it too.
    """
    out = {}
    for c in COLUMNS:
        vals = [(r["values"][c.key], r["run"]) for r in rows if r["values"][c.key] is not None]
        no_value = [r["run"] for r in rows if r["values"][c.key] is None]
        if not vals:
            out[c.key] = {
                "median": None,
                "worst": None,
                "worst_run": None,
                "missed": [],
                "no_value": no_value,
            }
            continue
        worst = min(vals) if c.higher_is_better else max(vals)
        out[c.key] = {
            "median": float(np.median([v for v, _ in vals])),
            "worst": worst[0],
            "worst_run": worst[1],
            "missed": [run for v, run in vals if c.met(v) is False],
            "no_value": no_value,
        }
    return out


def misses(rows: list[dict]) -> list[tuple[str, list[str]]]:
    """Per mission, each missed target with its value and why: ``(run, [line, ...])``."""
    out = []
    for r in rows:
        if r["status"] != "ok":
            out.append((r["run"], [f"the workflow failed: {r['reason']}"]))
            continue
        lines = []
        for c in COLUMNS:
            v = r["values"][c.key]
            if c.target is not None and (v is None or c.met(v) is False):
                value = "no value" if v is None else format(v, c.fmt)
                why = r["why"].get(c.key)
                lines.append(f"{c.label} {value}" + (f": {why}" if why else ""))
        if lines:
            out.append((r["run"], lines))
    return out


def _cell(c: Column, v) -> str:
    if v is None:
        return "–"
    mark = {True: "", False: " ✗", None: ""}[c.met(v)]
    return f"{format(v, c.fmt)}{mark}"


def markdown(rows: list[dict], agg: dict) -> str:
    """The table as Markdown: missions, then median and worst; ✗ marks a missed target."""
    head = "| mission | " + " | ".join(c.label for c in COLUMNS) + " |"
    rule = "|---" * (len(COLUMNS) + 1) + "|"
    target = (
        "| target | "
        + " | ".join(
            "–"
            if c.target is None
            else ("≥ " if c.higher_is_better else "≤ ") + format(c.target, "g")
            for c in COLUMNS
        )
        + " |"
    )
    lines = [head, rule, target]
    for r in rows:
        lines.append(
            f"| {r['run']} | " + " | ".join(_cell(c, r["values"][c.key]) for c in COLUMNS) + " |"
        )
    for what in ("median", "worst"):
        lines.append(
            f"| **{what}** | " + " | ".join(_cell(c, agg[c.key][what]) for c in COLUMNS) + " |"
        )
    lines.append(
        "| **no value** | " + " | ".join(str(len(agg[c.key]["no_value"])) for c in COLUMNS) + " |"
    )
    why = misses(rows)
    if why:
        lines += ["", "Why targets were missed (each mission's own metrics):", ""]
        for run, items in why:
            lines.append(f"- **{run}**: " + "; ".join(items) + ".")
    return "\n".join(lines) + "\n"


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>colony — evaluation missions</title>
<style>body {{ font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; }}
table {{ border-collapse: collapse; }} td, th {{ border: 1px solid #ddd; padding: 3px 6px; }}
td {{ text-align: right; }} td.miss {{ background: #fdd; }}</style></head><body>
<h1>Evaluation missions</h1>
<p>{n} missions of <code>{folder}</code>, none of which any default was tuned on. Every
number comes from the missions' own metrics files; a red cell misses its target. The
worst is the mission furthest on the wrong side of the target.</p>
<table><tr><th>mission</th>{heads}</tr>
<tr><th>target</th>{targets}</tr>
{rows}
</table>
<h2>Why targets were missed</h2>
<p>Read off each mission's own metrics; a failed mission misses every target.</p>
<ul>{why}</ul></body></html>
"""


def html(rows: list[dict], agg: dict, folder: str) -> str:
    """The table as a page, each mission linking to its own report."""

    def td(c, v):
        cls = ' class="miss"' if c.met(v) is False else ""
        return f"<td{cls}>{'–' if v is None else format(v, c.fmt)}</td>"

    body = [
        f'<tr><th><a href="../{r["run"]}/index.html">{r["run"]}</a></th>'
        + "".join(td(c, r["values"][c.key]) for c in COLUMNS)
        + "</tr>"
        for r in rows
    ]
    for what in ("median", "worst"):
        body.append(
            f"<tr><th>{what}</th>" + "".join(td(c, agg[c.key][what]) for c in COLUMNS) + "</tr>"
        )
    body.append(
        "<tr><th>no value</th>"
        + "".join(f"<td>{len(agg[c.key]['no_value'])}</td>" for c in COLUMNS)
        + "</tr>"
    )
    why = "".join(
        f'<li><a href="../{run}/index.html">{run}</a>: '
        + "; ".join(escape(x) for x in items)
        + "</li>"
        for run, items in misses(rows)
    )
    return PAGE.format(
        why=why or "<li>none: every mission meets every target</li>",
        n=len(rows),
        folder=folder,
        heads="".join(f"<th>{c.label}</th>" for c in COLUMNS),
        targets="".join(
            "<td>–</td>"
            if c.target is None
            else f"<td>{'≥' if c.higher_is_better else '≤'} {c.target:g}</td>"
            for c in COLUMNS
        ),
        rows="\n".join(body),
    )


def mission_configs(folder: Path) -> list[Path]:
    """The folder's mission configs, each checked before any runs."""
    paths = sorted(Path(folder).glob("*.yaml"))
    if not paths:
        raise ConfigError(f"{folder}: no mission configs (*.yaml)")
    runs = {}
    for p in paths:
        cfg = load(p)
        if cfg.run == TABLE_RUN:
            raise ConfigError(f"{p}: run {TABLE_RUN!r} is the table's own folder; rename it")
        if cfg.run in runs:
            raise ConfigError(f"{p}: run {cfg.run!r} is also {runs[cfg.run]}'s")
        runs[cfg.run] = p
    return paths


def run(folder: Path, cores: int, table_only: bool = False) -> list[str]:
    """Run (unless ``table_only``) and tabulate every mission of ``folder``.

    Returns the missions whose workflow failed (they are in the table, counted).
    """
    from pipeline.study import find_snakefile, run_workflow

    if not table_only:
        find_snakefile("colony worlds")
    paths = mission_configs(folder)
    rows = []
    for p in paths:
        cfg = load(p)
        if not table_only:
            log.info("worlds %s: running the workflow", cfg.run)
            try:
                run_workflow(p, cores, f"colony worlds ({cfg.run})")
            except RuntimeError as exc:
                log.error("worlds %s: %s", cfg.run, exc)
                rows.append(failed_row(cfg.run, failing_rules(str(exc))))
                continue
        rows.append(mission_row(cfg.results_dir))
    agg = aggregate(rows)
    out_dir, report_dir = Path("results") / TABLE_RUN, Path("reports") / TABLE_RUN
    with staged_outputs(out_dir, replace_dir=True) as tmp:
        write_json(
            tmp / "table.json",
            {
                "schema": 1,
                "folder": str(folder),
                "columns": [
                    {
                        "key": c.key,
                        "label": c.label,
                        "target": c.target,
                        "higher_is_better": c.higher_is_better,
                    }
                    for c in COLUMNS
                ],
                "missions": rows,
                "aggregate": agg,
            },
        )
        (tmp / "table.md").write_text(markdown(rows, agg))
    with staged_outputs(report_dir, replace_dir=True) as tmp:
        (tmp / "index.html").write_text(html(rows, agg, str(folder)))
    log.info("worlds: %s", report_dir / "index.html")
    return [r["run"] for r in rows if r["status"] != "ok"]
