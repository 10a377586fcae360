"""Failure sweep: the same mission with 0, 1, 2, ... robots lost, and what each loss costs.

``colony sweep --config F`` reads ``sweep.failed_robots`` (a list of robot lists)
and ``sweep.failure_time`` from F. For each entry it writes a variant of F
(run ``<run>-<k>failed``, those robots failing at that time) under
``results/<run>/sweep/``, runs the whole workflow on it with Snakemake, and then
collects every variant's metrics into ``results/<run>/metrics/sweep.json`` and a
page, ``reports/<run>/index.html``: the curve of map completeness and
floor-plan F1 against the number of failed robots, and a link to each variant's
full report. The paper's claim under test: the mission does not depend on any
single robot.
"""

from __future__ import annotations

import copy
import logging
import os
import subprocess
import sys
from pathlib import Path

import yaml

from pipeline.config import REPO_ROOT, Config, ConfigError, load
from pipeline.io import read_json, staged_outputs, write_json

log = logging.getLogger(__name__)


def variant_configs(cfg: Config) -> list[tuple[str, dict]]:
    """(run name, config data) of every sweep entry."""
    if not cfg.sweep.failed_robots:
        raise ConfigError(f"{cfg.path}: sweep.failed_robots: no variants to run")
    base = yaml.safe_load(Path(cfg.path).read_text())
    base.pop("sweep", None)
    out = []
    for robots in cfg.sweep.failed_robots:
        data = copy.deepcopy(base)
        data["run"] = f"{cfg.run}-{len(robots)}failed"
        fails = data.setdefault("failures", {})
        fails["robots"] = [{"robot": r, "time": cfg.sweep.failure_time} for r in robots]
        out.append((data["run"], data))
    names = [n for n, _ in out]
    if len(set(names)) != len(names):
        raise ConfigError(f"{cfg.path}: sweep.failed_robots: two variants lose as many robots")
    return out


def variant_row(run: str, robots: list[str]) -> dict:
    """The numbers the sweep compares, from one finished variant's metrics."""
    m = Path("results") / run / "metrics"
    integ, fp = read_json(m / "integrate.json"), read_json(m / "floorplan.json")
    calib, plan = read_json(m / "calibrate.json"), read_json(m / "plan.json")
    at10 = next(r for r in integ["map"]["tolerances"] if r["tolerance_m"] == 0.10)
    return {
        "run": run,
        "failed_robots": robots,
        "num_failed": len(robots),
        "stations": calib["num_stations"],
        "stations_calibrated": calib["num_ok"],
        "tasks_done": plan["num_tasks_done"],
        "tasks": plan["num_tasks_appeared"],
        "makespan_s": plan["makespan_s"],
        "map_completeness_10cm": at10["completeness"],
        "map_f1_10cm": at10["f1"],
        "ate_optimised_m": integ["ate_optimised_m"],
        "floorplan_wall_f1_10cm": fp["wall_f1_10cm"],
        "room_mean_iou": fp["room_mean_iou"],
        "report": f"../{run}/index.html",
    }


def draw_curve(rows: list[dict], path: Path) -> None:
    """Map completeness and floor-plan F1 against the number of failed robots."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = [r["num_failed"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(x, [r["map_completeness_10cm"] for r in rows], "o-", label="map completeness at 10 cm")
    ax.plot(
        x, [r["floorplan_wall_f1_10cm"] for r in rows], "s-", label="floor-plan wall F1 at 10 cm"
    )
    ax.plot(
        x,
        [r["stations_calibrated"] / max(r["stations"], 1) for r in rows],
        "^--",
        label="stations calibrated (share)",
    )
    ax.set_xticks(x)
    ax.set_xlabel("robots failed")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>colony sweep — {run}</title>
<style>body {{ font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1000px; }}
table {{ border-collapse: collapse; }} td, th {{ border: 1px solid #ddd; padding: 3px 8px; }}
td.num {{ text-align: right; }}</style></head><body>
<h1>Failure sweep — {run}</h1>
<p>The same mission losing 0 to {most} of its {robots} robots at {time:.0f} s; every number
comes from the variants' metrics files ({metrics}).</p>
<p><img src="sweep.png" alt="map completeness and floor-plan F1 against failed robots"></p>
<table><tr><th>run</th><th>failed robots</th><th>tasks done</th><th>stations calibrated</th>
<th>map completeness at 10 cm</th><th>map F1 at 10 cm</th><th>ATE (m)</th><th>wall F1 at 10 cm</th>
<th>room IoU</th><th>makespan (s)</th></tr>
{rows}
</table></body></html>
"""


def _num(v, spec=".3f") -> str:
    return "–" if v is None else format(v, spec)


def _table_row(r: dict) -> str:
    cells = [
        f'<a href="{r["report"]}">{r["run"]}</a>',
        ", ".join(r["failed_robots"]) or "none",
        f"{r['tasks_done']} / {r['tasks']}",
        f"{r['stations_calibrated']} / {r['stations']}",
        _num(r["map_completeness_10cm"]),
        _num(r["map_f1_10cm"]),
        _num(r["ate_optimised_m"]),
        _num(r["floorplan_wall_f1_10cm"]),
        _num(r["room_mean_iou"]),
        _num(r["makespan_s"], ".0f"),
    ]
    return "<tr>" + "".join(f'<td class="num">{c}</td>' for c in cells) + "</tr>"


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


def run_workflow(config: Path, cores: int, what: str) -> None:
    """Run the whole workflow on one config with Snakemake (the repository's profile).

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
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        raise RuntimeError(f"{what}: the workflow failed:\n{proc.stderr[-3000:]}")


def run(cfg: Config, cores: int) -> Path:
    """Run every variant of the sweep, then write its metrics and page."""
    find_snakefile("colony sweep")
    variants = variant_configs(cfg)
    sweep_dir = cfg.results_dir / "sweep"
    sweep_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for (name, data), robots in zip(variants, cfg.sweep.failed_robots, strict=True):
        path = sweep_dir / f"{name}.yaml"
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        load(path)  # the variant must be a valid config before minutes of work
        log.info("sweep %s: %d robots failed (%s): running the workflow", name, len(robots), robots)
        run_workflow(path, cores, "colony sweep")
        rows.append(variant_row(name, list(robots)))
    metrics = {
        "schema": 1,
        "run": cfg.run,
        "failure_time_s": cfg.sweep.failure_time,
        "variants": rows,
    }
    write_json(cfg.metrics_dir / "sweep.json", metrics)
    with staged_outputs(cfg.report_dir, replace_dir=True) as tmp:
        draw_curve(rows, tmp / "sweep.png")
        body = "\n".join(_table_row(r) for r in rows)
        (tmp / "index.html").write_text(
            PAGE.format(
                run=cfg.run,
                most=max(r["num_failed"] for r in rows),
                robots=len(cfg.plan.robots),
                time=cfg.sweep.failure_time,
                metrics=cfg.metrics_dir / "sweep.json",
                rows=body,
            )
        )
    log.info("sweep %s: %s", cfg.run, cfg.report_dir / "index.html")
    return cfg.report_dir / "index.html"
