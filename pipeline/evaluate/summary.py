"""The mission's summary: the scorecard against the run's targets, the casualties, runtimes.

``colony evaluate --stage summary`` reads the other stages' metrics
(``results/<run>/metrics/<stage>.json``) and the Snakemake benchmark files, and writes
``metrics/summary.json``: one scorecard row per key number with its target
(``targets:`` of the run config, so a small mission is judged by its own) and whether
it is met, every casualty and the stations it touched, and each job's runtime with the
mission's wall-clock time. The report renders these; it computes nothing.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from pipeline.config import Config, TargetsConfig
from pipeline.io import InputError, read_json

#: the metrics the summary reads
STAGES = ("world", "plan", "render", "calibrate", "sparse", "dense", "integrate", "floorplan")


def read_benchmarks(bench_dir: Path) -> list[dict]:
    """Rows of Snakemake ``benchmark:`` TSV files: job, seconds, max RSS (MB)."""
    rows = []
    for path in sorted(bench_dir.rglob("*.tsv")):
        with open(path) as f:
            records = list(csv.DictReader(f, delimiter="\t"))
        if not records:
            continue
        rec = records[-1]
        job = str(path.relative_to(bench_dir).with_suffix(""))

        def _num(key, rec=rec):
            try:
                return float(rec.get(key, "nan"))
            except ValueError:
                return float("nan")

        rows.append(
            {
                "job": job,
                "seconds": _num("s"),
                "max_rss_mb": _num("max_rss"),
                "end": path.stat().st_mtime,
            }
        )
    return rows


def mission_wall_clock(benchmarks: list[dict]) -> float | None:
    """Seconds from the first job's start to the last job's end (``read_benchmarks`` rows).

    A benchmark file is written when its job ends, and its ``s`` is the job's length.
    """
    spans = [(b["end"] - b["seconds"], b["end"]) for b in benchmarks if np.isfinite(b["seconds"])]
    if not spans:
        return None
    return max(e for _, e in spans) - min(s for s, _ in spans)


def casualties(m: dict) -> dict:
    """Every casualty of the mission and what became of the stations it touched."""
    robots = [r for r in m["plan"].get("robots", []) if r.get("failed_at") is not None]
    calib = {s["id"]: s["methods"]["colony"] for s in m["calibrate"]["stations"]}
    dense = {s["id"]: s for s in m["dense"]["stations"]}
    cameras = []
    for st in m["render"]["stations"]:
        for side, fault in (st.get("degraded") or {}).items():
            c = calib.get(st["id"], {})
            cameras.append(
                {
                    "station": st["id"],
                    "side": side,
                    "robot": st[side]["robot"],
                    "fault": fault,
                    "calibration": c.get("status"),
                    "reason": c.get("reason"),
                    "dense": dense.get(st["id"], {}).get("status"),
                }
            )
    failed = [
        {"station": sid, "stage": "calibrate", "reason": c["reason"]}
        for sid, c in calib.items()
        if c["status"] != "ok"
    ] + [
        {"station": sid, "stage": "dense", "reason": d["reason"]}
        for sid, d in dense.items()
        if d["status"] != "ok" and calib.get(sid, {}).get("status") == "ok"
    ]
    return {"robots": robots, "cameras": cameras, "failed_stations": failed}


def scorecard(m: dict, t: TargetsConfig) -> list[dict]:
    """One line per stage: its key error against GT, its target, and whether it is met."""

    def row(stage, quantity, value, target, ok, fmt=".3f"):
        return {
            "stage": stage,
            "quantity": quantity,
            "value": value,
            "fmt": fmt,
            "target": target,
            "ok": None if value is None else ok,
        }

    r, c, d, i, f = (m[k] for k in ("render", "calibrate", "dense", "integrate", "floorplan"))
    p = m["plan"]
    plan_row = row(
        "plan",
        "tasks done of tasks appeared",
        p["num_tasks_done"] / max(p["num_tasks_appeared"], 1),
        "all" if t.plan_all_tasks_done else "–",
        p["num_tasks_done"] == p["num_tasks_appeared"] if t.plan_all_tasks_done else None,
        ".2f",
    )
    if i["status"] == "skipped":  # a planning-only mission: no stereo rows
        return [plan_row]
    rows = [
        row(
            "render",
            "GT depth self-check: worst image's share within 1 cm of the mesh",
            r["backprojection_within_tolerance_min"],
            f"≥ {t.render_within_tolerance_min:g}",
            (r["backprojection_within_tolerance_min"] or 0) >= t.render_within_tolerance_min,
            ".4f",
        ),
        plan_row,
        row(
            "calibrate",
            "median rotation error (deg)",
            c["rotation_error_deg_median"],
            f"≤ {t.calibrate_rotation_deg:g}",
            (c["rotation_error_deg_median"] or 1e9) <= t.calibrate_rotation_deg,
        ),
        row(
            "calibrate",
            "median translation direction error (deg)",
            c["direction_error_deg_median"],
            f"≤ {t.calibrate_direction_deg:g}",
            (c["direction_error_deg_median"] or 1e9) <= t.calibrate_direction_deg,
        ),
        row(
            "calibrate",
            "median scale error (%)",
            c["scale_error_pct_median"],
            f"≤ {t.calibrate_scale_pct:g}",
            (c["scale_error_pct_median"] or 1e9) <= t.calibrate_scale_pct,
            ".2f",
        ),
        row(
            "sparse",
            "share of points within 5 % of GT depth",
            m["sparse"]["within_5pct"],
            "–",
            None,
        ),
        row(
            "dense",
            "completeness on stereo surfaces (pooled over the pairs with depth; the floor apart)",
            d["completeness"],
            f"≥ {t.dense_completeness:g}",
            (d["completeness"] or 0) >= t.dense_completeness,
        ),
        row(
            "dense",
            f"RMS / theory at σd = {d['reference_sigma_d_px']} px, worst 1-m bin "
            f"(≥ {d['min_bin_pixels']} px, worst {100 * d['trim_share']:.0f} % left out)",
            d["rms_over_theory_trimmed_max"],
            f"≤ {t.dense_rms_over_theory_max:g}",
            (d["rms_over_theory_trimmed_max"] or 1e9) <= t.dense_rms_over_theory_max,
            ".2f",
        ),
        row(
            "dense",
            "RMS / theory, median of those bins",
            d["rms_over_theory_trimmed_median"],
            f"≤ {t.dense_rms_over_theory_median:g}",
            (d["rms_over_theory_trimmed_median"] or 1e9) <= t.dense_rms_over_theory_median,
            ".2f",
        ),
        row(
            "dense",
            "RMS / theory, worst bin with every pixel (gross mismatches included)",
            d["rms_over_theory_max"],
            "–",
            None,
            ".2f",
        ),
        row(
            "dense",
            "floor pixels within 5 % of GT (median over pairs; mostly the floor-plane test)",
            d["floor_within_5pct_median"],
            "–",
            None,
        ),
        row(
            "integrate",
            "ATE optimised / ATE odometry (rigidly aligned)",
            i["ate_ratio"],
            f"≤ {t.integrate_ate_ratio:g}",
            (i["ate_ratio"] or 1e9) <= t.integrate_ate_ratio,
            ".2f",
        ),
        row(
            "integrate",
            "global map F1 at 10 cm",
            i["map_f1_10cm"],
            f"≥ {t.integrate_map_f1:g}",
            i["map_f1_10cm"] >= t.integrate_map_f1,
        ),
        row(
            "floorplan",
            "wall-face F1 at 10 cm",
            f["wall_f1_10cm"],
            f"≥ {t.floorplan_wall_f1:g}",
            f["wall_f1_10cm"] >= t.floorplan_wall_f1,
        ),
    ]
    return rows


def runtime_row(wall_clock_s: float | None, t: TargetsConfig) -> dict:
    """The scorecard's runtime line."""
    return {
        "stage": "all",
        "quantity": "mission runtime, first job's start to last job's end, min (Snakemake "
        "benchmark files; stages re-run later by hand stretch it)",
        "value": None if wall_clock_s is None else wall_clock_s / 60.0,
        "fmt": ".1f",
        "target": f"≤ {t.runtime_min:g} min",
        "ok": None if wall_clock_s is None else wall_clock_s <= 60.0 * t.runtime_min,
    }


def summary_metrics(cfg: Config) -> dict:
    """The scorecard, the casualties and the runtimes of a run."""
    metrics = {}
    for stage in STAGES:
        path = cfg.metrics_dir / f"{stage}.json"
        if not path.is_file():
            raise InputError(f"{path}: metrics not found; run `colony evaluate --stage {stage}`")
        metrics[stage] = read_json(path)
    benchmarks = [b for b in read_benchmarks(cfg.benchmarks_dir) if b["job"] != "evaluate_summary"]
    wall_clock = mission_wall_clock(benchmarks)
    rows = scorecard(metrics, cfg.targets) + [runtime_row(wall_clock, cfg.targets)]
    return {
        "scorecard": rows,
        "targets_met": sum(r["ok"] is True for r in rows),
        "targets_missed": sum(r["ok"] is False for r in rows),
        "casualties": casualties(metrics),
        "wall_clock_s": wall_clock,
        "benchmarks": [{k: v for k, v in b.items() if k != "end"} for b in benchmarks],
    }
