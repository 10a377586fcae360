"""Each stage's time on a finished run, beside the previous ``make bench``'s figure.

``python -m bench.stage_times [--run default] [--previous reports/bench/stages.json]``
prints one JSON object: per rule of the run's Snakemake benchmarks
(``results/<run>/benchmarks/``) the jobs, their summed wall-clock and CPU seconds and
the largest resident memory, the mission's wall clock (``metrics/summary.json``), the
checkout's commit (the run's jobs are as old as its last ``make run``), and the same
figures of the previous record where one is given and exists, so a change's effect on
each stage shows beside it. The figures are the run's own, measured by Snakemake while it
ran: rerun the mission (``make run``) to measure a change.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
from pathlib import Path

from pipeline.evaluate.summary import read_benchmarks
from pipeline.io import read_json


def stage_rows(bench: Path) -> dict[str, dict]:
    """Per rule: jobs, summed wall and CPU seconds, largest max_rss (MB; 0 where none)."""
    rows: dict[str, dict] = {}
    for b in read_benchmarks(bench):
        rule = b["job"].split("/")[0]
        row = rows.setdefault(rule, {"jobs": 0, "wall_s": 0.0, "cpu_s": 0.0, "max_rss_mb": 0.0})
        row["jobs"] += 1
        row["wall_s"] += b["seconds"]
        row["cpu_s"] += b["cpu_s"] if math.isfinite(b["cpu_s"]) else 0.0
        if math.isfinite(b["max_rss_mb"]):
            row["max_rss_mb"] = max(row["max_rss_mb"], b["max_rss_mb"])
    return rows


def _commit() -> str | None:
    proc = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return proc.stdout.strip() if proc.returncode == 0 else None


def measure(run: str, previous: Path | None) -> dict:
    """The run's stage times, with the previous record's beside them."""
    results = Path("results") / run
    if not (results / "benchmarks").is_dir():
        raise SystemExit(f"{results}/benchmarks: no finished run; run `make run` first")
    summary = results / "metrics" / "summary.json"
    record = {
        "run": run,
        "commit": _commit(),
        "wall_clock_s": read_json(summary)["wall_clock_s"] if summary.is_file() else None,
        "stages": stage_rows(results / "benchmarks"),
    }
    if previous is not None and previous.is_file():
        old = json.loads(previous.read_text()).get("stages", {})
        record["previous"] = {k: old.get(k) for k in ("run", "commit", "wall_clock_s", "stages")}
    return record


def _change(now: float, before: float | None) -> str:
    if not before:
        return "–"
    return f"{now - before:+.0f} s ({(now - before) / before:+.0%})"


def table(rec: dict) -> str:
    """The record as Markdown: per rule now, before and the change."""
    prev = rec.get("previous") or {}
    before = prev.get("stages") or {}
    lines = [
        f"Stage times of the `{rec['run']}` run, checkout at {rec['commit']} (summed over each "
        "rule's jobs, wall clock), beside the previous record's"
        + (f" (checkout at {prev.get('commit')})" if prev else " (none)"),
        "",
        "| rule | jobs | s | previous s | change | CPU s | max RSS (MB) |",
        "|---|---|---|---|---|---|---|",
    ]
    for rule, r in sorted(rec["stages"].items(), key=lambda kv: -kv[1]["wall_s"]):
        b = before.get(rule) or {}
        lines.append(
            f"| {rule} | {r['jobs']} | {r['wall_s']:.0f} | "
            + (f"{b['wall_s']:.0f}" if b else "–")
            + f" | {_change(r['wall_s'], b.get('wall_s'))} | {r['cpu_s']:.0f} "
            f"| {r['max_rss_mb']:.0f} |"
        )
    wall, old = rec["wall_clock_s"], prev.get("wall_clock_s")
    if wall is not None:
        lines += [
            "",
            f"Mission wall clock {wall / 60:.1f} min"
            + (f", previous {old / 60:.1f} min ({_change(wall, old)})" if old else ""),
        ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--run", default="default")
    parser.add_argument("--previous", type=Path, default=Path("reports/bench/stages.json"))
    args = parser.parse_args()
    print(json.dumps(measure(args.run, args.previous)))


if __name__ == "__main__":
    main()
