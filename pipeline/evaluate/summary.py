"""The mission's summary: the scorecard against the run's targets, the casualties, runtimes.

``colony evaluate --stage summary`` reads the other stages' metrics
(``results/<run>/metrics/<stage>.json``) and the Snakemake benchmark files, and writes
``metrics/summary.json``: one scorecard row per key number with its target
(``targets:`` of the run config, so a small mission is judged by its own), whether it
is met and why it is where it is (`diagnoses`: read off the same metrics), every
casualty and the stations it touched, and each job's runtime with the mission's
wall-clock time. The report renders these; it computes nothing.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from pipeline.config import Config, TargetsConfig
from pipeline.evaluate.measure import MATCH_IOU
from pipeline.evaluate.stage import STAGES as EVALUATED
from pipeline.io import InputError, read_json

#: the metrics the summary reads: every stage's
STAGES = tuple(s for s in EVALUATED if s != "summary")
#: a GT room counts as found when an estimated room overlaps it by this IoU
ROOM_FOUND_IOU = 0.5
#: how many of the worst stations, views or rooms a diagnosis names
NAMED = 3


def read_benchmarks(bench_dir: Path, skip: tuple[str, ...] = ()) -> list[dict]:
    """Rows of Snakemake ``benchmark:`` TSV files: job, seconds, CPU seconds, max RSS (MB).

    ``skip``: jobs whose files are left unread (a job's name is its file's path in
    ``bench_dir`` without ``.tsv``).
    """
    rows = []
    for path in sorted(bench_dir.rglob("*.tsv")):
        job = str(path.relative_to(bench_dir).with_suffix(""))
        if job in skip:
            continue
        with open(path) as f:
            records = list(csv.DictReader(f, delimiter="\t"))
        if not records:
            continue
        rec = records[-1]

        def _num(key, rec=rec):
            try:
                return float(rec.get(key, "nan"))
            except ValueError:
                return float("nan")

        rows.append(
            {
                "job": job,
                "seconds": _num("s"),
                "cpu_s": _num("cpu_time"),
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


def rooms_found(floorplan: dict) -> float | None:
    """The share of the GT rooms an estimated room overlaps by `ROOM_FOUND_IOU` or more."""
    rooms = floorplan.get("rooms")
    if not rooms or not rooms["num_gt"]:
        return None
    return sum(r["iou"] >= ROOM_FOUND_IOU for r in rooms["rooms"]) / rooms["num_gt"]


def _worst(items, fmt: str, higher_is_worse: bool = True) -> str:
    """``id value, ...`` of the `NAMED` worst ``(id, value)`` items."""
    ranked = sorted(items, key=lambda kv: kv[1], reverse=higher_is_worse)[:NAMED]
    return ", ".join(f"{k} {format(v, fmt)}" for k, v in ranked)


def _tolerance(rows: list[dict], tol: float = 0.1) -> dict:
    return next((r for r in rows if abs(r["tolerance_m"] - tol) < 1e-9), {})


def _calibrate_why(c: dict) -> dict[str, str]:
    colony = [(s["id"], s["methods"]["colony"]) for s in c.get("stations", [])]
    if not colony:
        return {}
    failed: dict[str, list[str]] = {}
    for sid, r in colony:
        if r["status"] != "ok":
            failed.setdefault((r.get("reason") or "no reason").split(" (")[0], []).append(sid)
    out = {
        "calibrated": (
            f"{sum(map(len, failed.values()))} of {len(colony)} failed: "
            + "; ".join(f"{why} ({', '.join(ids)})" for why, ids in failed.items())
            if failed
            else f"all {len(colony)} calibrated"
        )
    }
    if c.get("fallback_stations"):
        ids = c["fallback_stations"]
        out["calibrated"] += f"; {len(ids)} by the fallback descriptor ({', '.join(ids)})"
    for key, field, fmt in (
        ("rotation_deg", "rotation_error_deg", ".3f"),
        ("direction_deg", "direction_error_deg", ".3f"),
        ("scale_pct", "scale_error_pct", ".2f"),
    ):
        errs = [(sid, r[field]) for sid, r in colony if r.get(field) is not None]
        out[key] = f"worst of {len(errs)} calibrated: {_worst(errs, fmt)}" if errs else "none"
    return out


def _dense_why(d: dict) -> dict[str, str]:
    out = {}
    if d.get("stations"):
        done = [
            (s["id"], s["colony"]["completeness"]) for s in d["stations"] if s["status"] == "ok"
        ]
        text = f"lowest of {len(done)} pairs: {_worst(done, '.2f', False)}" if done else "no pair"
        if d.get("missing_on_ceiling_share") is not None:
            text += (
                f"; {100 * d['missing_on_ceiling_share']:.0f} % of the missing pixels are ceiling"
            )
        none = [s["id"] for s in d["stations"] if s["status"] != "ok"]
        if none:
            text += f"; {len(none)} without depth ({', '.join(none)})"
        out["dense"] = text
    several = len(d.get("baselines", [])) > 1
    bins = [
        (f"{b['z_m']:g} m" + (f" at B {bl['baseline_m']:g} m" if several else ""), b)
        for bl in d.get("baselines", [])
        for b in bl["bins"]
        if b.get("judged")
    ]
    if bins:
        ranked = sorted(bins, key=lambda kb: kb[1]["rms_over_theory_trimmed"], reverse=True)
        out["dense_rms"] = "worst judged 1-m bins, RMS / theory: " + ", ".join(
            f"{k} {b['rms_over_theory_trimmed']:.2f} ({b['count']} px)" for k, b in ranked[:NAMED]
        )
    return out


def _integrate_why(i: dict, wall_coverage: float | None) -> dict[str, str]:
    if i.get("status") != "ok":
        reason = f"integration {i.get('status')}: {i.get('reason')}"
        return {"ate_ratio": reason, "map_f1": reason}
    out = {}
    if "trajectory" in i:
        views = [(v["view"], v["optimised_error_m"]) for v in i["trajectory"]["per_view"]]
        out["ate_ratio"] = (
            f"ATE {i['ate_optimised_m']:.3f} m against the odometry's "
            f"{i['ate_odometry_m']:.3f} m; largest view errors: {_worst(views, '.3f')} m"
        )
        if i.get("stations_failed"):
            out["ate_ratio"] += f"; {len(i['stations_failed'])} stations left out (not calibrated)"
    if "map" in i:
        at = _tolerance(i["map"]["tolerances"])
        out["map_f1"] = (
            f"accuracy {at['accuracy']:.3f}, completeness {at['completeness']:.3f} at 10 cm"
        )
        if wall_coverage is not None:
            out["map_f1"] += f"; the planned stations see {wall_coverage:.2f} of the walls"
    return out


def _floorplan_why(f: dict) -> dict[str, str]:
    if f.get("status", "ok") != "ok":
        reason = f"floor plan {f.get('status')}: {f.get('reason')}"
        return {"wall_f1": reason, "rooms_found": reason, "room_iou": reason}
    out = {}
    if "walls" in f:
        at = _tolerance(f["walls"]["tolerances"])
        out["wall_f1"] = (
            f"precision {at['precision']:.3f}, recall {at['recall']:.3f} at 10 cm; "
            f"{f['walls']['estimated_length_m']:.1f} m of walls found of "
            f"{f['walls']['gt_length_m']:.1f} m"
        )
    rooms = (f.get("rooms") or {}).get("rooms", [])
    if rooms:
        missed = [(r["gt_room"], r["iou"]) for r in rooms if r["iou"] < ROOM_FOUND_IOU]
        more = f" and {len(missed) - NAMED} more" if len(missed) > NAMED else ""
        out["rooms_found"] = (
            f"not found (IoU): {_worst(missed, '.2f', False)}{more}"
            if missed
            else f"all {len(rooms)} found"
        )
        ious = [(r["gt_room"], r["iou"]) for r in rooms]
        out["room_iou"] = f"lowest IoU: {_worst(ious, '.2f', False)}"
    return out


def _measure_why(mm: dict) -> dict[str, str]:
    if mm.get("status", "ok") != "ok":
        reason = f"measure {mm.get('status')}: {mm.get('reason')}"
        return {"furniture_found": reason, "furniture_size": reason}
    kinds = ", ".join(f"{k} {v:.2f}" for k, v in mm["found_share_by_kind"].items())
    axes = mm["size_error_median_by_axis_m"]
    return {
        "furniture_found": f"found by kind: {kinds}; {mm['unmatched_objects']} objects match "
        "no piece",
        "furniture_size": "median by axis (width, depth, height): "
        + ("–" if axes is None else ", ".join(f"{a:.3f}" for a in axes))
        + " m",
    }


def diagnoses(m: dict, benchmarks: list[dict] = ()) -> dict[str, str]:
    """Per key score (the scorecard rows' ``key``), why it is where it is.

    Read off the stages' own metrics ``m`` (those present), nothing new measured: the
    stations that failed and why, the worst stations, pairs, bins, views and rooms,
    which half of an F1 is short, the rules that took the time (``benchmarks``,
    `read_benchmarks` rows). A stage that did not do its job gives its reason.
    """
    out = {}
    p = m.get("plan", {})
    if "num_tasks_appeared" in p:
        left = p["num_tasks_appeared"] - p["num_tasks_done"]
        out["tasks"] = f"{left} of {p['num_tasks_appeared']} tasks not done"
    if "calibrate" in m:
        out |= _calibrate_why(m["calibrate"])
    if "dense" in m:
        out |= _dense_why(m["dense"])
    if "integrate" in m:
        out |= _integrate_why(m["integrate"], p.get("wall_coverage"))
    if "floorplan" in m:
        out |= _floorplan_why(m["floorplan"])
    if "measure" in m:
        out |= _measure_why(m["measure"])
    if "view" in m and m["view"].get("status", "ok") != "ok":
        reason = f"view {m['view']['status']}: {m['view']['reason']}"
        out |= dict.fromkeys(("view_covered", "view_psnr", "view_ssim", "view_depth"), reason)
    elif m.get("view", {}).get("views"):
        views = m["view"]["views"]
        for key, name, fmt, worse in (
            ("view_covered", "covered_share", ".2f", False),
            ("view_psnr", "psnr_db", ".1f", False),
            ("view_ssim", "ssim", ".2f", False),
            ("view_depth", "depth_error_median_m", ".3f", True),
        ):
            scored = [(v["id"], v[name]) for v in views if v[name] is not None]
            out[key] = f"worst views: {_worst(scored, fmt, worse)}"
    per_rule: dict[str, float] = {}
    for b in benchmarks:
        if np.isfinite(b["seconds"]):
            rule = b["job"].split("/")[0]
            per_rule[rule] = per_rule.get(rule, 0.0) + b["seconds"]
    if per_rule:
        out["runtime_min"] = f"job time by rule: {_worst(per_rule.items(), '.0f')} s"
    return out


def scorecard(m: dict, t: TargetsConfig) -> list[dict]:
    """One line per key score: its error against GT, its target, whether it is met, why.

    ``why`` (`diagnoses`) is given on every row that has one; the report shows it where
    the target is missed.
    """
    why = diagnoses(m)

    def row(stage, quantity, value, target, ok, fmt=".3f", key=None):
        return {
            "stage": stage,
            "key": key,
            "quantity": quantity,
            "value": value,
            "fmt": fmt,
            "target": target,
            "ok": None if value is None or target == "–" else ok,
            "why": why.get(key),
        }

    r, c, d, i, f = (m[k] for k in ("render", "calibrate", "dense", "integrate", "floorplan"))
    mm = m["measure"]
    p = m["plan"]
    plan_row = row(
        "plan",
        "tasks done of tasks appeared",
        p["num_tasks_done"] / max(p["num_tasks_appeared"], 1),
        "all" if t.plan_all_tasks_done else "–",
        p["num_tasks_done"] == p["num_tasks_appeared"] if t.plan_all_tasks_done else None,
        ".2f",
        "tasks",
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
            "stations calibrated (share)",
            c["num_ok"] / c["num_stations"] if c.get("num_stations") else None,
            f"≥ {t.calibrate_calibrated_share:g}",
            c.get("num_stations")
            and c["num_ok"] / c["num_stations"] >= t.calibrate_calibrated_share,
            ".2f",
            "calibrated",
        ),
        row(
            "calibrate",
            "median rotation error (deg)",
            c["rotation_error_deg_median"],
            f"≤ {t.calibrate_rotation_deg:g}",
            (c["rotation_error_deg_median"] or 1e9) <= t.calibrate_rotation_deg,
            key="rotation_deg",
        ),
        row(
            "calibrate",
            "median translation direction error (deg)",
            c["direction_error_deg_median"],
            f"≤ {t.calibrate_direction_deg:g}",
            (c["direction_error_deg_median"] or 1e9) <= t.calibrate_direction_deg,
            key="direction_deg",
        ),
        row(
            "calibrate",
            "median scale error (%)",
            c["scale_error_pct_median"],
            f"≤ {t.calibrate_scale_pct:g}",
            (c["scale_error_pct_median"] or 1e9) <= t.calibrate_scale_pct,
            ".2f",
            "scale_pct",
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
            key="dense",
        ),
        row(
            "dense",
            f"RMS / theory at σd = {d['reference_sigma_d_px']} px, worst 1-m bin "
            f"(≥ {d['min_bin_pixels']} px, worst {100 * d['trim_share']:.0f} % left out)",
            d["rms_over_theory_trimmed_max"],
            f"≤ {t.dense_rms_over_theory_max:g}",
            (d["rms_over_theory_trimmed_max"] or 1e9) <= t.dense_rms_over_theory_max,
            ".2f",
            "dense_rms",
        ),
        row(
            "dense",
            "RMS / theory, median of those bins",
            d["rms_over_theory_trimmed_median"],
            f"≤ {t.dense_rms_over_theory_median:g}",
            (d["rms_over_theory_trimmed_median"] or 1e9) <= t.dense_rms_over_theory_median,
            ".2f",
            "dense_rms",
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
            "ate_ratio",
        ),
        row(
            "integrate",
            "global map F1 at 10 cm",
            i["map_f1_10cm"],
            f"≥ {t.integrate_map_f1:g}",
            (i["map_f1_10cm"] or 0) >= t.integrate_map_f1,
            key="map_f1",
        ),
        row(
            "floorplan",
            "wall-face F1 at 10 cm",
            f.get("wall_f1_10cm"),
            f"≥ {t.floorplan_wall_f1:g}",
            (f.get("wall_f1_10cm") or 0) >= t.floorplan_wall_f1,
            key="wall_f1",
        ),
        row(
            "floorplan",
            f"GT rooms found (an estimated room overlaps by IoU ≥ {ROOM_FOUND_IOU:g}; share)",
            rooms_found(f),
            "–" if t.floorplan_rooms_found is None else f"≥ {t.floorplan_rooms_found:g}",
            (rooms_found(f) or 0) >= (t.floorplan_rooms_found or 0),
            ".2f",
            "rooms_found",
        ),
        row(
            "floorplan",
            "mean room IoU (a room not found counts 0)",
            f.get("room_mean_iou"),
            "–" if t.floorplan_room_iou is None else f"≥ {t.floorplan_room_iou:g}",
            (f.get("room_mean_iou") or 0) >= (t.floorplan_room_iou or 0),
            key="room_iou",
        ),
        row(
            "measure",
            f"GT furniture found (an object's footprint overlaps by IoU ≥ {MATCH_IOU:g}; share)",
            mm.get("found_share"),
            "–" if t.measure_found_share is None else f"≥ {t.measure_found_share:g}",
            (mm.get("found_share") or 0) >= (t.measure_found_share or 0),
            ".2f",
            "furniture_found",
        ),
        row(
            "measure",
            "median size error of the furniture found (width, depth, height), m",
            mm.get("size_error_median_m"),
            "–" if t.measure_size_error_m is None else f"≤ {t.measure_size_error_m:g}",
            (mm.get("size_error_median_m") or 1e9) <= (t.measure_size_error_m or 1e9),
            key="furniture_size",
        ),
        *view_rows(m["view"], t, row),
    ]
    return rows


def view_rows(v: dict, t: TargetsConfig, row) -> list[dict]:
    """The scorecard's lines of the views from new viewpoints (medians over the views)."""
    specs = (  # quantity, metric, target, at least (else at most), format, key
        ("pixels the map covers (median share, viewpoints inside a space)",
         "covered_share_in_spaces_median", t.view_covered_share, True, ".2f", "view_covered"),
        ("PSNR on the covered pixels (median), dB", "psnr_median", t.view_psnr_db, True, ".1f",
         "view_psnr"),
        ("SSIM on the covered pixels (median)", "ssim_median", t.view_ssim, True, ".2f",
         "view_ssim"),
        ("depth error on the covered pixels (median), m", "depth_error_median_m",
         t.view_depth_error_m, False, ".3f", "view_depth"),
    )  # fmt: skip
    rows = []
    for quantity, metric, target, at_least, fmt, key in specs:
        value = v.get(metric)
        if target is None:
            text, ok = "–", None
        elif at_least:
            text, ok = f"≥ {target:g}", (value or 0) >= target
        else:
            text, ok = f"≤ {target:g}", (value if value is not None else 1e9) <= target
        rows.append(row("view", quantity, value, text, ok, fmt, key))
    return rows


def runtime_row(wall_clock_s: float | None, t: TargetsConfig, benchmarks=()) -> dict:
    """The scorecard's runtime line."""
    return {
        "stage": "all",
        "key": "runtime_min",
        "quantity": "mission runtime, first job's start to last job's end, min (Snakemake "
        "benchmark files; stages re-run later by hand stretch it)",
        "value": None if wall_clock_s is None else wall_clock_s / 60.0,
        "fmt": ".1f",
        "target": f"≤ {t.runtime_min:g} min",
        "ok": None if wall_clock_s is None else wall_clock_s <= 60.0 * t.runtime_min,
        "why": diagnoses({}, benchmarks).get("runtime_min"),
    }


def summary_metrics(cfg: Config) -> dict:
    """The scorecard, the casualties and the runtimes of a run."""
    metrics = {}
    for stage in STAGES:
        path = cfg.metrics_dir / f"{stage}.json"
        if not path.is_file():
            raise InputError(f"{path}: metrics not found; run `colony evaluate --stage {stage}`")
        metrics[stage] = read_json(path)
    # the jobs the summary waits for: not itself, nor what runs beside or after it (a file
    # of theirs may be there from an earlier run, and is not the summary's declared input)
    beside = ("evaluate_summary", "export", "report")
    benchmarks = read_benchmarks(cfg.benchmarks_dir, skip=beside)
    wall_clock = mission_wall_clock(benchmarks)
    rows = scorecard(metrics, cfg.targets) + [runtime_row(wall_clock, cfg.targets, benchmarks)]
    return {
        "scorecard": rows,
        "targets_met": sum(r["ok"] is True for r in rows),
        "targets_missed": sum(r["ok"] is False for r in rows),
        "casualties": casualties(metrics),
        "wall_clock_s": wall_clock,
        "benchmarks": [
            {k: v for k, v in b.items() if k not in ("end", "cpu_s")} for b in benchmarks
        ],
    }
